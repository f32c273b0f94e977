"""The solver's stop under MPI, and the watchdog, with the real OpenFOAM.

- Early stops on 2 ranks while both cores are kept busy by other work: every
  one ends, and both ranks write the same last time.
- A rank that stops responding (SIGSTOP): the runner ends the step within
  the stated bound, records the case as hung at the iteration it reached,
  and leaves no process behind.
"""

import json
import os
import random
import re
import shutil
import signal
import sys
import threading
import time
from pathlib import Path

import pytest

from cfd_cases.records import CaseState, read_case_record
from cfd_cases.runner import (mpi_command, openfoam_available, openfoam_environment, request_stop, run_case,
                              steps_of)
from geomtools import processes
from geomtools.processes import StallBound, Supervised
from process_table import alive, processes_in
from plate_cases import EARLY, time_folders
from plate_cases import plate_case as _plate

_available, _note = openfoam_available(2)
needs_openfoam = pytest.mark.skipif(not _available and not os.environ.get("CI"), reason=_note)

#: Early stops of the stress test.
STOPS = 20
#: A case whose rule is never judged before the runs here end.
NEVER = {**EARLY, "cd_rule_start": 280}


class Load:
    """Both cores kept busy by CPU-bound work for the duration of a block."""

    def __init__(self, folder: Path, n: int = 2):
        self.folder, self.n, self.burners = folder, n, []

    def __enter__(self):
        self.folder.mkdir(parents=True, exist_ok=True)
        for i in range(self.n):
            self.burners.append(Supervised([sys.executable, "-c", "while True: pass"], self.folder / f"burn{i}.log",
                                           bound=StallBound(floor_s=3600)))
        return self

    def __exit__(self, *exc):
        for burner in self.burners:
            burner.end()


def _wait_for_line(log: Path, pattern: str, timeout_s: float) -> re.Match:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        match = re.search(pattern, log.read_text(errors="replace"), re.M) if log.is_file() else None
        if match:
            return match
        time.sleep(0.02)
    raise AssertionError(f"{log.name}: no {pattern!r} within {timeout_s} s")


@needs_openfoam
def test_early_stops_on_two_ranks_under_load_all_end_on_one_iteration(tmp_path):
    case = _plate(tmp_path / "plate", 2, **NEVER)
    record = read_case_record(case)
    env = openfoam_environment(2)
    steps = steps_of(record, 2)
    solver = [cmd for name, cmd in steps if name == "simpleFoam"][0]
    for name, cmd in steps[:steps.index(("simpleFoam", solver))]:  # mesh and decompose once
        proc = Supervised(mpi_command(cmd), case / f"log.{name}", cwd=case, env=env)
        assert proc.wait(0.1) == 0, name
    rng = random.Random(21)
    outcomes = []
    with Load(tmp_path / "load"):
        for run in range(STOPS):
            for rank in ("processor0", "processor1"):
                for folder in time_folders(case / rank):
                    shutil.rmtree(case / rank / folder)
            log = case / f"log.run{run}"
            t0 = time.monotonic()
            proc = Supervised(mpi_command(solver), log, cwd=case, env=env, bound=StallBound(floor_s=60))
            at = rng.randint(2, 8)
            _wait_for_line(log, rf"^Time = {at}$", 120)
            time.sleep(rng.uniform(0.0, 0.1))  # anywhere inside the iteration
            request_stop(case)
            code = proc.wait(0.05)
            text = log.read_text(errors="replace")
            taken = re.search(r"USER REQUESTED ABORT \(timeIndex=(\d+)\)", text)
            last = {rank: time_folders(case / rank) for rank in ("processor0", "processor1")}
            outcomes.append((run, at, code, proc.hung_after_s, taken and int(taken.group(1)), last,
                             time.monotonic() - t0))
            assert code == 0 and proc.hung_after_s is None, (run, text[-2000:])
            assert taken, text[-2000:]
            written = str(int(taken.group(1)) + 1)  # the request's iteration, then one more, written
            assert last["processor0"] == last["processor1"] == {written}, outcomes[-1]
            assert (case / "processor1" / written / "U").is_file()
            assert re.search(r"^End$", text, re.M)  # the solver finished its loop, on every rank
    assert len(outcomes) == STOPS
    assert not processes_in(case)


@needs_openfoam
def test_a_rank_that_stops_responding_is_ended_and_recorded_hung(tmp_path):
    case = _plate(tmp_path / "plate", 2, **NEVER)
    bound = StallBound(floor_s=3.0, pace_factor=3.0)
    stopped: dict = {}

    def freeze_a_rank():
        _wait_for_line(case / "log.simpleFoam", r"^Time = 15$", 300)
        ranks = [pid for pid, name in processes_in(case) if name == "simpleFoam"]
        stopped["pids"] = ranks
        os.kill(max(ranks), signal.SIGSTOP)
        stopped["at"] = time.monotonic()

    thread = threading.Thread(target=freeze_a_rank, daemon=True)
    thread.start()
    outcome = run_case(case, n_procs=2, stall=bound)  # asked for: the rank rule would run it serial
    ended = time.monotonic()
    thread.join(timeout=5)
    assert len(stopped["pids"]) == 2
    assert outcome.status == CaseState.FAILED
    assert outcome.reason.startswith("hung: no progress for "), outcome.reason
    iteration = int(re.search(r"after iteration (\d+)", outcome.reason).group(1))
    assert iteration >= 14
    # The bound from the step's pace (the solver's start-up silence counts), a look, and the grace.
    longest = float(re.search(r"bound ([\d.]+) s", outcome.reason).group(1))
    assert longest >= bound.floor_s
    assert ended - stopped["at"] < longest + 1 + processes.TERM_GRACE_S + 2
    status = json.loads((case / "status.json").read_text())
    assert status["state"] == "failed" and status["reason"] == outcome.reason
    assert status["step"] == "simpleFoam" and status["iterations"] == iteration
    assert not processes_in(case)
    assert not [pid for pid in stopped["pids"] if alive(pid)]
