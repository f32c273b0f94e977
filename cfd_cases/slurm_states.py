"""Where each case of a Slurm batch is: its status file and Slurm's view, read together.

:func:`case_state` is what ``aerotail cfd status`` shows for one case; it
reads the case's ``status.json`` (written by the runner and by the array
task's wrapper, :mod:`cfd_cases.slurm`) beside what ``squeue``/``sacct``
say of the case's latest task.
"""

from __future__ import annotations

import os
import time
from enum import StrEnum
from pathlib import Path

from cfd_cases.records import CASE_FILE, STATUS_FILE, CaseState, CaseStatus, read_case_record
from cfd_cases.runner import inputs_hash

__all__ = ["ALIVE", "LOG_TAIL_LINES", "SLURM_STOPS", "STOP_RECORD_GRACE_S", "BatchState", "case_state",
           "finished_from_inputs", "log_tail"]

#: Slurm job states in which a task may still run or write its case's status.
ALIVE = frozenset({"PENDING", "CONFIGURING", "RUNNING", "COMPLETING", "SUSPENDED", "REQUEUED",
                   "REQUEUE_HOLD", "REQUEUE_FED", "RESIZING", "SIGNALING", "STAGE_OUT", "STOPPED"})
#: Lines of a log shown for a failed case.
LOG_TAIL_LINES = 12
#: Ends of a task by a signal Slurm sent (scancel, the time limit, a
#: preemption): its trap then records the stop in the case's status file.
SLURM_STOPS = frozenset({"CANCELLED", "TIMEOUT", "PREEMPTED"})
#: Seconds a stopped task's trap is given to record the stop, after the
#: runner recorded its own interrupt.  Slurm reports the task ended as soon
#: as it sends the signal, while the trap may still be writing; past this the
#: runner's words are the case's reason.
STOP_RECORD_GRACE_S = 30.0


class BatchState(StrEnum):
    """Where a case of a batch is, from Slurm and its status file together."""

    PENDING = "pending"
    RUNNING = "running"
    DONE = "done"
    FAILED = "failed"


def finished_from_inputs(case: Path) -> bool:
    """The case finished from its current inputs (the runner would skip it).

    A case folder without ``case.json`` has not; a broken ``case.json`` or
    ``status.json`` raises :class:`~geomtools.records.RecordFileError`.
    """
    if not (case / CASE_FILE).is_file():
        return False
    status = CaseStatus.from_record(case)
    return status.state.finished and status.inputs_sha256 == inputs_hash(case)


def log_tail(path: Path, lines: int = LOG_TAIL_LINES) -> list[str]:
    """The last non-blank ``lines`` of a log (read from its last 16 kB)."""
    if not path.is_file():
        return []
    with path.open("rb") as handle:
        handle.seek(0, os.SEEK_END)
        handle.seek(max(0, handle.tell() - 16384))
        text = handle.read().decode(errors="replace")
    return [line.rstrip() for line in text.splitlines() if line.strip()][-lines:]


def _stop_unrecorded(case: Path, status: CaseStatus, slurm: dict | None) -> bool:
    """Whether Slurm stopped the case's task, the runner recorded its interrupt
    and the task's trap has not yet recorded the stop (within
    :data:`STOP_RECORD_GRACE_S` of the runner's record)."""
    if slurm is None or slurm["state"] not in SLURM_STOPS:
        return False
    if not (status.reason or "").startswith("interrupted by ") or (status.slurm or {}).get("signal"):
        return False
    try:
        age_s = time.time() - (case / STATUS_FILE).stat().st_mtime
    except OSError:
        return False
    return age_s < STOP_RECORD_GRACE_S


def case_state(case: Path, task: tuple[str, int, str] | None, queue: dict | None, batch_dir: Path) -> dict:
    """One case of a batch: its :class:`BatchState` and why.

    ``task`` is the case's latest array task (job id, task index, Slurm log
    relative to ``batch_dir``) or ``None``; ``queue`` is :func:`queue_states`.
    """
    status = CaseStatus.from_record(case)
    file_state = status.state
    key = f"{task[0]}_{task[1]}" if task else None
    slurm = queue.get(key) if (queue is not None and key) else None
    slurm_log = batch_dir / task[2] if task else None
    entry = {"case": str(case), "name": case.name, "status": file_state, "step": status.step,
             "slurm_task": key, "slurm_state": slurm["state"] if slurm else None,
             "slurm_log": str(slurm_log) if slurm_log else None, "reason": None, "log": None, "log_tail": []}
    gone = not (case / CASE_FILE).is_file()
    if not gone:
        entry["name"] = read_case_record(case).name
    alive = slurm is not None and slurm["state"] in ALIVE
    other_inputs = "finished from other inputs: the case changed since its run"
    if gone and not alive:
        entry["state"] = BatchState.FAILED
        entry["reason"] = f"{case} holds no {CASE_FILE}: the case folder was moved or deleted"
    elif finished_from_inputs(case):
        entry["state"] = BatchState.DONE
    elif alive and slurm["state"] == "PENDING":
        entry["state"] = BatchState.PENDING
        entry["reason"] = f"queued in Slurm ({slurm['reason']})"
    elif alive:
        entry["state"] = BatchState.RUNNING
    elif queue is None:
        # No scheduler to ask: the status file is all there is.
        entry["state"] = BatchState.PENDING if file_state.finished else BatchState(file_state)
        if file_state.finished:
            entry["reason"] = other_inputs
        elif file_state is CaseState.RUNNING:
            entry["reason"] = "by its status file; squeue does not answer, so whether its task lives is unknown"
    elif file_state is CaseState.FAILED and _stop_unrecorded(case, status, slurm):
        entry["state"] = BatchState.RUNNING
        entry["reason"] = (f"stopping: Slurm ended task {key} ({slurm['state']}) and its trap has yet to "
                           f"record the stop ({status.reason})")
    elif file_state is CaseState.FAILED:
        entry["state"] = BatchState.FAILED
        entry["reason"] = status.reason
    elif file_state is CaseState.RUNNING:
        entry["state"] = BatchState.FAILED
        lost = f"its Slurm task {key} is no longer alive ({slurm['state'] if slurm else 'unknown to Slurm'})"
        entry["reason"] = (f"the status says running (step {status.step}) but {lost}" if key else
                           "the status says running but no Slurm task of this batch runs it")
    elif key is not None and file_state is CaseState.PENDING:
        entry["state"] = BatchState.FAILED
        entry["reason"] = (f"its Slurm task {key} ended ({slurm['state'] if slurm else 'unknown to Slurm'}) "
                           "before the case started")
    else:
        entry["state"] = BatchState.PENDING
        entry["reason"] = other_inputs if file_state.finished else "not submitted"
    if entry["state"] is BatchState.FAILED:
        entry["reason"] = entry["reason"] or status.reason
        # The failed step's log; for a task lost while running, the log of the step it ran.
        name = status.log or (f"log.{status.step}" if status.step else None)
        log = case / name if name else None
        if log is not None and log.is_file():
            entry["log"] = str(log)
            entry["log_tail"] = log_tail(log)
        elif slurm_log is not None:
            entry["log"] = str(slurm_log)
            entry["log_tail"] = log_tail(slurm_log)
    return entry
