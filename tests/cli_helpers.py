"""Helpers shared by the command-line tests."""

import os
import subprocess
import sys
from pathlib import Path

from aerotail.cli import main

ROOT = Path(__file__).resolve().parents[1]


def run(*args: str) -> subprocess.CompletedProcess:
    """Run ``python -m aerotail.cli ARGS`` in a subprocess of this checkout, as a shell sees it.

    Output is captured as text; the run may take 5 minutes at most.
    """
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT), env.get("PYTHONPATH", "")]).rstrip(os.pathsep)
    return subprocess.run([sys.executable, "-m", "aerotail.cli", *args], cwd=ROOT, env=env,
                          capture_output=True, text=True, timeout=300)


def run_error(capsys, args: list[str]) -> str:
    """Run ``aerotail ARGS`` in process; it must refuse with one error line and status 2."""
    status = main(args)
    captured = capsys.readouterr()
    assert status == 2
    assert captured.out == ""
    lines = captured.err.splitlines()
    assert len(lines) == 1, captured.err
    assert lines[0].startswith("aerotail: error: ")
    return lines[0]
