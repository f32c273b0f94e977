"""`aerotail cfd run` interrupted by real signals: Ctrl-C to the process
group (as a terminal sends it) and SIGTERM to the command (as a batch system
sends it) end the run at once, exit 130 and 143, record how the case ended,
and leave no OpenFOAM or MPI process behind; neither does a normal end or a
failed step."""

import json
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from cfd_cases.runner import openfoam_available
from process_table import alive, processes_in
from plate_cases import EARLY, plate_case

_available, _note = openfoam_available(2)
needs_openfoam = pytest.mark.skipif(not _available and not os.environ.get("CI"), reason=_note)

AEROTAIL = [sys.executable, "-m", "aerotail.cli"]
#: The rule is never judged before the runs here are interrupted.
LONG = {**EARLY, "cd_rule_start": 280}


def _start(case: Path, *args: str) -> subprocess.Popen:
    return subprocess.Popen([*AEROTAIL, "cfd", "run", str(case), *args], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, start_new_session=True)


def _wait_until(test, timeout_s: float, proc: subprocess.Popen) -> None:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if test():
            return
        assert proc.poll() is None, proc.communicate()
        time.sleep(0.02)
    raise AssertionError("the run did not get there in time")


def _step(case: Path) -> str | None:
    try:
        return json.loads((case / "status.json").read_text()).get("step")
    except (OSError, ValueError):
        return None


def _finish(proc: subprocess.Popen, timeout_s: float = 30) -> tuple[int, str, float]:
    t0 = time.monotonic()
    _, err = proc.communicate(timeout=timeout_s)
    return proc.returncode, err, time.monotonic() - t0


@needs_openfoam
def test_ctrl_c_during_meshing_ends_the_run_at_once(tmp_path):
    case = plate_case(tmp_path / "plate", 1, **LONG)
    proc = _start(case)
    _wait_until(lambda: _step(case) == "snappyHexMesh" and processes_in(case), 120, proc)
    os.killpg(proc.pid, signal.SIGINT)
    code, err, took = _finish(proc)
    assert code == 130, err
    assert err.strip().splitlines()[-1] == "aerotail: error: interrupted by SIGINT"
    assert took < 10  # not after meshing and the solver
    status = json.loads((case / "status.json").read_text())
    assert status["state"] == "failed" and status["reason"] == "interrupted by SIGINT during snappyHexMesh"
    assert not (case / "log.simpleFoam").exists()
    assert not processes_in(case)


@needs_openfoam
def test_sigterm_during_a_parallel_solve_ends_mpirun_and_its_ranks(tmp_path):
    case = plate_case(tmp_path / "plate", 2, **LONG)
    proc = _start(case, "--np", "2")  # asked for: the rank rule would solve so small a case serial
    log = case / "log.simpleFoam"
    _wait_until(lambda: log.is_file() and re.search(r"^Time = 5$", log.read_text(), re.M), 180, proc)
    ranks = [pid for pid, name in processes_in(case) if name == "simpleFoam"]
    assert len(ranks) == 2
    os.kill(proc.pid, signal.SIGTERM)
    code, err, took = _finish(proc)
    assert code == 143, err
    assert err.strip().splitlines()[-1] == "aerotail: error: interrupted by SIGTERM"
    status = json.loads((case / "status.json").read_text())
    assert status["state"] == "failed"
    assert re.fullmatch(r"interrupted by SIGTERM during simpleFoam at iteration \d+", status["reason"])
    assert not processes_in(case)
    assert not [pid for pid in ranks if alive(pid)]


@needs_openfoam
def test_a_run_that_ends_or_fails_leaves_no_process(tmp_path):
    done = plate_case(tmp_path / "done", 2, **EARLY)
    broken = plate_case(tmp_path / "broken", 2, **EARLY)
    (broken / "constant" / "triSurface" / "body.eMesh").unlink(missing_ok=True)
    (broken / "system" / "snappyHexMeshDict").write_text("FoamFile { version 2.0; format ascii; class dictionary; "
                                                         "object snappyHexMeshDict; }\ncastellatedMesh yes;\n")
    code, err, _ = _finish(_start(done, "--json"), 300)
    assert code == 0, err
    assert not processes_in(done)
    run = _start(broken, "--json")
    out, err = run.communicate(timeout=300)
    assert run.returncode == 0, err  # a failed case is reported, not fatal
    assert json.loads(out)["cases"][0]["status"] == "failed"
    assert json.loads((broken / "status.json").read_text())["state"] == "failed"
    assert not processes_in(broken)
