"""An interrupt that a library swallows, and that then fails the command in
some other way, is reported as the interrupt: one line, exit 128 + signal.

trimesh (among others) wraps many calls in ``except BaseException``, so an
interrupt arriving inside one becomes a wrong value that fails later (a
TypeError, a bad mesh).  The user asked the command to stop; it stopped.
"""

import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]

#: A command added to the real ``aerotail`` group: it signals itself, swallows
#: the interrupt as such a library does, and fails on the value it lost.
CHILD = textwrap.dedent("""
    import os, signal, sys
    sys.path.insert(0, {root!r})
    import click
    from geomtools.errors import AerotailError
    from aerotail.cli import cli, main

    @cli.command("swallow")
    @click.argument("how")
    def swallow(how):
        try:
            os.kill(os.getpid(), signal.{signal})
            value = 3
        except BaseException:
            value = None
        if how == "type":
            return 2 * value
        if how == "design":
            raise AerotailError(f"the design is wrong: {{value}}")
        raise OSError(2, "No such file or directory", "missing.csv")

    sys.exit(main(["swallow", {how!r}]))
""")


@pytest.mark.parametrize("how", ["type", "design", "file"])
@pytest.mark.parametrize("signal_name, status", [("SIGINT", 130), ("SIGTERM", 143)])
def test_an_error_after_a_swallowed_interrupt_is_the_interrupt(how, signal_name, status):
    done = subprocess.run([sys.executable, "-c", CHILD.format(root=str(ROOT), signal=signal_name, how=how)],
                          capture_output=True, text=True, timeout=120)
    lines = [line for line in done.stderr.splitlines() if line.strip()]
    assert done.returncode == status, done.stderr
    assert lines == [f"aerotail: error: interrupted by {signal_name}"], done.stderr


def test_the_same_error_without_an_interrupt_is_reported_as_itself():
    child = CHILD.format(root=str(ROOT), signal="SIGINT", how="type").replace(
        "os.kill(os.getpid(), signal.SIGINT)\n        value = 3", "value = None")
    assert "value = None\n    except" in child
    done = subprocess.run([sys.executable, "-c", child], capture_output=True, text=True, timeout=120)
    assert done.returncode == 1
    assert "internal error (TypeError: unsupported operand" in done.stderr
