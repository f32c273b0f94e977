"""The main job interrupted for real: SIGTERM to `aerotail study run` while
a case's 2-rank solver runs ends it at once with status 143, records the
case as interrupted and leaves no OpenFOAM or MPI process."""

import json
import os
import re
import signal
import subprocess
import sys
import time

import pytest

from cfd_cases.runner import openfoam_available
from process_table import processes_in

_available, _note = openfoam_available(2)
needs_openfoam = pytest.mark.skipif(not _available and not os.environ.get("CI"), reason=_note)

STUDY = """
name = "interrupted"

[[design]]
name = "d2"
ribs = 4
film = "dome"
style = 2

[cfd]
run = true
np = 2
set = { max_iterations = 60, cd_rule_start = 5, cd_window = 5, cd_tolerance = 1e-12, surface_level = 2, wake_level = 2 }

[prints]
run = false
"""


@needs_openfoam
def test_sigterm_to_the_study_ends_its_case_and_leaves_no_process(tmp_path):
    study = tmp_path / "study.toml"
    study.write_text(STUDY)
    out = tmp_path / "out"
    command = [sys.executable, "-m", "aerotail.cli", "study", "run", str(study), "--out", str(out), "--no-preview"]
    proc = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True)
    log = out / "cases" / "d2" / "log.simpleFoam"
    deadline = time.monotonic() + 300
    while not (log.is_file() and re.search(r"^Time = 3$", log.read_text(), re.M)):
        assert proc.poll() is None, proc.communicate()
        assert time.monotonic() < deadline, "the solver did not start"
        time.sleep(0.05)
    # np = 2 is the most a case may take: its cells pay for one rank (cfd_cases.ranks).
    assert len([pid for pid, name in processes_in(out) if name == "simpleFoam"]) == 1
    status = json.loads((out / "cases" / "d2" / "status.json").read_text())
    assert status["n_procs"] == 1 and status["ranks_reason"].startswith("1 core: ")
    os.kill(proc.pid, signal.SIGTERM)
    t0 = time.monotonic()
    _, err = proc.communicate(timeout=30)
    assert proc.returncode == 143, err
    assert time.monotonic() - t0 < 15  # the ranks' grace, not the rest of the study
    assert err.strip().splitlines()[-1] == "aerotail: error: interrupted by SIGTERM"
    assert not processes_in(out)
    status = json.loads((out / "cases" / "d2" / "status.json").read_text())
    assert status["state"] == "failed"
    assert status["reason"].startswith("interrupted by SIGTERM during simpleFoam at iteration ")

    # The study's record keeps the case for the next run, which takes it up
    # again (a failed case is not finished: tests/aerotail/test_study.py
    # shows a killed study resuming to the same results).
    assert not (out / "cases" / "d2" / "stop-request").exists()
