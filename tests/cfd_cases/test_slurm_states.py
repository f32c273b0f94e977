"""How a batch reads a case whose Slurm task was stopped, without a cluster.

Slurm reports a task CANCELLED as soon as it sends the signal; the runner in
the task records its own interrupt and the task's trap then records the stop.
Between the two records the case is still stopping, for at most
:data:`cfd_cases.slurm.STOP_RECORD_GRACE_S`.
"""

import os
import time

import pytest

from cfd_cases.records import STATUS_FILE, CaseState, CaseStatus
from cfd_cases.slurm_states import STOP_RECORD_GRACE_S, BatchState, case_state
from cfd_cases.spec import CfdCaseSpec, preset
from cfd_cases.writer import write_case
from drag_inducers.build import ShapeDesign, build_shape_set

TASK = ("7", 1, "slurm-logs/7_1.log")
INTERRUPTED = "interrupted by SIGTERM during snappyHexMesh"


@pytest.fixture(scope="module")
def plate():
    return build_shape_set(ShapeDesign("plate", perimeter_m=0.08))


def _case(tmp_path, plate, status: CaseStatus):
    record = plate.record
    spec = CfdCaseSpec("p", record["frontal_area_m2"], record["reference_length_m"], mesh=preset("ci"),
                       preset_name="ci", n_procs=1, design=record)
    case = write_case(spec, plate.parts["di"], tmp_path / "p")
    status.write(case)
    return case


def _queue(state):
    return {"7_1": {"state": state, "reason": None}}


def test_an_interrupt_the_trap_has_not_yet_marked_is_still_stopping(tmp_path, plate):
    case = _case(tmp_path, plate, CaseStatus(CaseState.FAILED, step="snappyHexMesh", reason=INTERRUPTED,
                                             slurm={"task": "7_1", "node": "n"}))
    entry = case_state(case, TASK, _queue("CANCELLED"), tmp_path)
    assert entry["state"] is BatchState.RUNNING
    assert entry["reason"].startswith("stopping: Slurm ended task 7_1 (CANCELLED)")
    assert INTERRUPTED in entry["reason"]


def test_past_the_grace_the_runners_interrupt_is_the_reason(tmp_path, plate):
    case = _case(tmp_path, plate, CaseStatus(CaseState.FAILED, step="snappyHexMesh", reason=INTERRUPTED,
                                             slurm={"task": "7_1", "node": "n"}))
    old = time.time() - STOP_RECORD_GRACE_S - 1
    os.utime(case / STATUS_FILE, (old, old))
    entry = case_state(case, TASK, _queue("CANCELLED"), tmp_path)
    assert entry["state"] is BatchState.FAILED and entry["reason"] == INTERRUPTED


@pytest.mark.parametrize("state, slurm, reason", [
    ("CANCELLED", {"task": "7_1", "node": "n", "signal": "TERM"}, "stopped by Slurm (SIGTERM ...)"),
    ("FAILED", {"task": "7_1", "node": "n"}, INTERRUPTED),
    ("NODE_FAIL", {"task": "7_1", "node": "n"}, INTERRUPTED),
    ("CANCELLED", {"task": "7_1", "node": "n"}, "simpleFoam failed (exit status 1)"),
])
def test_a_recorded_stop_or_another_end_is_failed_at_once(tmp_path, plate, state, slurm, reason):
    case = _case(tmp_path, plate, CaseStatus(CaseState.FAILED, step="snappyHexMesh", reason=reason, slurm=slurm))
    entry = case_state(case, TASK, _queue(state), tmp_path)
    assert entry["state"] is BatchState.FAILED and entry["reason"] == reason
