"""scripts/setup.sh says what it installs and why, and --geometry-only leaves the programs out."""

import subprocess
from pathlib import Path

SETUP = Path(__file__).resolve().parents[1] / "scripts" / "setup.sh"
PROGRAMS = {"openfoam", "prusa-slicer", "chromium", "slurm-wlm", "munge"}


def listed(*args: str) -> dict[str, str]:
    done = subprocess.run(["bash", str(SETUP), *args, "--list"], capture_output=True, text=True, timeout=60)
    assert done.returncode == 0, done.stderr
    rows = [line.split(None, 1) for line in done.stdout.splitlines() if line.strip()]
    assert all(len(row) == 2 and row[1].strip() for row in rows), done.stdout  # every one has its reason
    return {name: why for name, why in rows}


def test_the_whole_set_up_lists_every_program_with_what_needs_it():
    full = listed()
    assert PROGRAMS <= set(full)
    assert "CFD" in full["openfoam"] and "slices" in full["prusa-slicer"]
    assert ".venv" in full


def test_geometry_only_installs_the_rendering_runtime_and_the_venv_but_no_program():
    lean = listed("--geometry-only")
    assert not PROGRAMS & set(lean), lean
    assert "libegl1" in lean and ".venv" in lean


def test_an_unknown_option_is_refused_before_anything_is_done():
    done = subprocess.run(["bash", str(SETUP), "--geometry"], capture_output=True, text=True, timeout=60)
    assert done.returncode == 2
    assert "unknown option --geometry" in done.stderr and "--geometry-only" in done.stderr
