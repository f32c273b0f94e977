"""Batches of cases on a Slurm cluster: one job array, status, read-back.

A batch is a folder holding ``batch.json`` (the cases and every submission,
written atomically), the job script ``submit.sbatch`` of the latest
submission and ``slurm-logs/<job>_<task>.out``, the output of each array
task.  :func:`submit` writes the script and hands it to ``sbatch``; nothing
of aerotail stays alive after that.  Array task ``i`` of a submission runs
its ``i``-th case.

What a task runs is the caller's choice, ``run_command`` followed by the
case folder.  ``aerotail cfd submit`` gives it ``python -m aerotail.cli cfd
run --np N``: the local runner (:func:`cfd_cases.runner.run_case`), which
writes ``status.json`` atomically at every step and detects failed steps,
rather than the case's raw ``Allrun``, which records no status.  The Python
is the absolute path of the submitting interpreter, so on a real cluster the
virtual environment (and the case folders) must be on a file system every
node mounts, at the same path.  A task with N tasks runs on one node
(``--nodes=1``); the runner's ``mpirun -np N`` starts the solver ranks on
that node inside the task's allocation (Open MPI reads the allocation from
the SLURM_* variables).

The script wraps the run in a small status wrapper (``python -m
cfd_cases.slurm mark``): it marks the case running when the task starts
(with the task's id), and the outcome when the run ends; a ``trap`` on TERM
(scancel, the time limit, preemption) stops the run and marks the case
``failed`` with the reason.  Only the runner writes ``converged`` or
``not_converged``, last, after every result file: a killed task never leaves
a case half-written as done.  A task killed without a chance to run its trap
(SIGKILL, a lost node) leaves ``running`` in the status file;
:func:`batch_status` reports such a case as failed when its task is no
longer alive in ``squeue``.

``sacct`` needs Slurm's accounting storage, which many small clusters lack:
the status works from ``squeue`` (which remembers finished tasks for
``MinJobAge``) and the cases' own status files, and asks ``sacct`` only for
tasks ``squeue`` no longer knows.

Re-submitting a batch submits only the cases that have not finished from
their current inputs (see :func:`cfd_cases.runner.inputs_hash`) and whose
latest task is not still queued or running: a finished case never runs twice.
"""

from __future__ import annotations

import argparse
import math
import os
import re
import shlex
import shutil
import subprocess
import sys
import time
from collections.abc import Sequence
from dataclasses import asdict, dataclass, replace
from enum import StrEnum
from pathlib import Path

from cfd_cases.records import CASE_FILE, BatchRecord, CaseState, CaseStatus, RotorRecord, read_case_record
from cfd_cases.rotor_results import any_case_result
from cfd_cases.slurm_states import ALIVE, BatchState, case_state, finished_from_inputs
from cfd_cases.spec import N_PROCS_RANGE
from geomtools.errors import AerotailError, InvalidDesign, MissingComponent
from geomtools.atomic import atomic_write_text
from geomtools.validate import require_count

__all__ = [
    "BATCH_FILE",
    "SCRIPT_FILE",
    "BatchOptions",
    "BatchState",
    "Plan",
    "SlurmError",
    "batch_cases",
    "batch_status",
    "collect",
    "default_batch_dir",
    "format_time_limit",
    "parse_time_limit",
    "plan_submission",
    "queue_states",
    "require_slurm",
    "sbatch",
    "submit",
    "write_script",
]

BATCH_FILE = "batch.json"
SCRIPT_FILE = "submit.sbatch"
LOG_DIR = "slurm-logs"
INSTALL_HINT = ("Slurm's commands are not installed: on Debian, `apt-get install slurm-client` "
                "(or slurm-wlm for a whole single-node cluster; scripts/setup.sh installs it)")


class SlurmError(AerotailError, RuntimeError):
    """A Slurm command refused or failed; the message quotes its error line."""


# ---------------------------------------------------------------------------
# Options


_TIME = re.compile(r"^(?:(\d+)-)?(\d+)(?::(\d+))?(?::(\d+))?$")

#: The forms of a Slurm time limit, for messages and help texts.
TIME_FORMS = "MM, MM:SS, HH:MM:SS, D-HH, D-HH:MM or D-HH:MM:SS"
#: Time limits a command line may ask for, seconds: at least a minute (Slurm
#: counts limits in minutes, rounding a shorter one up) and at most a year.
#: :class:`BatchOptions` takes any positive limit up to a year.
TIME_LIMIT_RANGE_S = (60.0, 365 * 86400.0)


def parse_time_limit(text: str) -> float:
    """Seconds of a Slurm time limit: ``MM``, ``MM:SS``, ``HH:MM:SS``, ``D-HH``,
    ``D-HH:MM`` or ``D-HH:MM:SS`` (as ``sbatch --time`` reads them).

    The first field may be any count (``90`` minutes, ``36:00:00``); the
    fields after it are refused out of their range: minutes and seconds
    from 0 to 59, and hours from 0 to 23 after a day count.

    Raises
    ------
    InvalidDesign
        On field ``time_limit_s``, for text of another form or a field out of
        its range.
    """
    shown = str(text).strip()
    match = _TIME.match(shown)
    if not match:
        raise InvalidDesign("time_limit_s", f"time limit {text!r} is not of Slurm's forms {TIME_FORMS}")
    days, a, b, c = match.groups()
    a, b, c = int(a), int(b) if b else None, int(c) if c else None
    if days is not None:
        form = "D-HH" + (":MM" if b is not None else "") + (":SS" if c is not None else "")
        named = [("hours", a, 24), ("minutes", b, 60), ("seconds", c, 60)]
    elif c is not None:
        form, named = "HH:MM:SS", [("minutes", b, 60), ("seconds", c, 60)]
    elif b is not None:
        form, named = "MM:SS", [("seconds", b, 60)]
    else:
        form, named = "MM", []
    for what, value, limit in named:
        if value is not None and value >= limit:
            raise InvalidDesign("time_limit_s", f"time limit {text!r}: the {what} ({value}) must be below "
                                                f"{limit} in {form}")
    if days is not None:
        seconds = int(days) * 86400 + a * 3600 + (b or 0) * 60 + (c or 0)
    elif c is not None:
        seconds = a * 3600 + b * 60 + c
    elif b is not None:
        seconds = a * 60 + b
    else:
        seconds = a * 60
    return float(seconds)


def format_time_limit(seconds: float) -> str:
    """``D-HH:MM:SS`` of a time limit, whole seconds rounded up."""
    total = math.ceil(seconds)
    days, rest = divmod(total, 86400)
    hours, rest = divmod(rest, 3600)
    minutes, secs = divmod(rest, 60)
    return f"{days}-{hours:02d}:{minutes:02d}:{secs:02d}"


#: Ranges of the counts of a batch: MPI ranks of a case (as ``cfd run
#: --np``), and array tasks running at once.
COUNT_RANGES = {"ntasks_per_case": N_PROCS_RANGE, "max_parallel": (1, 100_000)}


@dataclass(frozen=True)
class BatchOptions:
    """How a batch is submitted.

    Parameters
    ----------
    ntasks_per_case : int
        MPI ranks of each case's solver, all on one node (``--ntasks``).
    max_parallel : int, optional
        Array tasks running at once (``--array=0-(n-1)%K``); no limit by
        default.  Ranges of both counts: :data:`COUNT_RANGES`.
    time_limit_s : float
        Wall-time limit of each array task, seconds (``--time``): positive,
        at most a year.
    partition : str, optional
        Slurm partition; the cluster's default partition otherwise.
    job_name : str
        Name of the job array in ``squeue``.
    """

    ntasks_per_case: int = 1
    max_parallel: int | None = None
    time_limit_s: float = 3600.0
    partition: str | None = None
    job_name: str = "aerotail-cfd"

    def __post_init__(self):
        for name, (low, high) in COUNT_RANGES.items():
            value = getattr(self, name)
            if not (name == "max_parallel" and value is None):  # no limit
                require_count(name, value, name, low, high)
        high = TIME_LIMIT_RANGE_S[1]
        if isinstance(self.time_limit_s, bool) or not isinstance(self.time_limit_s, (int, float)) or \
                not 0 < self.time_limit_s <= high:
            raise InvalidDesign("time_limit_s", f"the time limit must be positive and at most "
                                f"{format_time_limit(high)}, got {self.time_limit_s!r} s")
        for name in ("partition", "job_name"):
            value = getattr(self, name)
            if value is not None and not (isinstance(value, str) and re.fullmatch(r"[A-Za-z0-9._-]+", value)):
                raise InvalidDesign(name, f"{name} {value!r} may hold only letters, digits and ._-")


# ---------------------------------------------------------------------------
# The batch record


def _now() -> float:
    return time.time()


def default_batch_dir(cases: Sequence[Path]) -> Path:
    """The folder the cases have in common (their parent for one case)."""
    if not cases:
        raise InvalidDesign("cases", "a batch needs at least one case folder")
    parents = [str(Path(c).resolve().parent) for c in cases]
    common = Path(os.path.commonpath(parents))
    if common == Path(common.anchor):
        raise InvalidDesign("batch_dir", f"the cases share no folder but {common}; choose a batch folder")
    return common


def _read_batch(batch_dir: Path) -> BatchRecord:
    """The batch's record; an empty one where none was written yet."""
    path = batch_dir / BATCH_FILE
    return BatchRecord.from_record(path) if path.exists() else BatchRecord()


def batch_cases(batch_dir) -> list[Path]:
    """The case folders recorded in a batch, in the order they were added."""
    batch_dir = Path(batch_dir)
    if not (batch_dir / BATCH_FILE).is_file():
        raise InvalidDesign("batch_dir", f"{batch_dir} holds no {BATCH_FILE}: not a submitted batch")
    return [Path(c) for c in _read_batch(batch_dir).cases]


# ---------------------------------------------------------------------------
# Slurm's commands


def _run(cmd: list[str]) -> subprocess.CompletedProcess:
    return subprocess.run(cmd, capture_output=True, text=True, timeout=60)


def _first_error_line(done: subprocess.CompletedProcess) -> str:
    lines = [line.strip() for line in (done.stderr + done.stdout).splitlines() if line.strip()]
    return lines[0] if lines else f"exit status {done.returncode}"


def queue_states(job_ids: Sequence[str]) -> dict[str, dict] | None:
    """Slurm's view of the array tasks of ``job_ids``: ``"JOB_TASK"`` ->
    ``{"state": ..., "reason": ...}``.

    ``squeue`` answers for the tasks the controller still holds (pending,
    running, and finished ones for ``MinJobAge``); ``sacct`` is asked for
    the others where accounting is on.  None when ``squeue`` is not installed
    or the controller does not answer: the caller then has only the cases'
    status files.
    """
    if shutil.which("squeue") is None:
        return None
    wanted = {str(j) for j in job_ids}
    done = _run(["squeue", "--noheader", "--array", "--states=all", "--me", "--format=%i|%T|%r"])
    if done.returncode != 0:
        return None
    states = {}
    for line in done.stdout.splitlines():
        parts = line.strip().split("|")
        if len(parts) != 3 or "_" not in parts[0]:
            continue
        job, _, task = parts[0].partition("_")
        if job in wanted and task.isdigit():
            states[parts[0]] = {"state": parts[1], "reason": parts[2]}
    known_jobs = {key.partition("_")[0] for key in states}
    forgotten = sorted(wanted - known_jobs)
    if forgotten and shutil.which("sacct") is not None:
        acct = _run(["sacct", "--noheader", "--parsable2", "--allocations", "--jobs", ",".join(forgotten),
                     "--format=JobID,State"])
        if acct.returncode == 0:
            for line in acct.stdout.splitlines():
                key, _, state = line.strip().partition("|")
                if "_" in key and key.partition("_")[2].isdigit():
                    states.setdefault(key, {"state": state.split()[0] if state else "UNKNOWN", "reason": "sacct"})
    return states


def require_slurm() -> None:
    """MissingComponent unless ``sbatch`` and ``squeue`` are on PATH."""
    missing = [c for c in ("sbatch", "squeue") if shutil.which(c) is None]
    if missing:
        raise MissingComponent(f"{INSTALL_HINT}; missing: {', '.join(missing)}")


# ---------------------------------------------------------------------------
# Submission


@dataclass(frozen=True)
class Plan:
    """Which cases a submission would run, and why the others are left out."""

    submit: list[Path]
    finished: list[Path]
    in_flight: list[Path]


def plan_submission(batch_dir, cases: Sequence[Path], queue: dict[str, dict] | None = None) -> Plan:
    """Split ``cases`` into those to submit, those finished from their current
    inputs, and those whose latest task of this batch is still queued or running."""
    batch_dir = Path(batch_dir)
    latest = _read_batch(batch_dir).latest_tasks()
    submit_, finished, in_flight = [], [], []
    for case in cases:
        case = Path(case)
        task = latest.get(str(case))
        alive = (queue is not None and task is not None
                 and queue.get(f"{task[0]}_{task[1]}", {}).get("state") in ALIVE)
        if finished_from_inputs(case):
            finished.append(case)
        elif alive:
            in_flight.append(case)
        else:
            submit_.append(case)
    return Plan(submit_, finished, in_flight)


def write_script(batch_dir, cases: Sequence[Path], options: BatchOptions, run_command: Sequence[str]) -> Path:
    """Write ``submit.sbatch``: one array task per case, each running
    ``run_command CASE`` inside the status wrapper (see the module notes)."""
    batch_dir = Path(batch_dir).resolve()
    if not cases:
        raise InvalidDesign("cases", "a job array needs at least one case")
    python = shlex.quote(sys.executable)
    throttle = f"%{options.max_parallel}" if options.max_parallel else ""
    lines = [
        "#!/usr/bin/env bash",
        f"# Written by aerotail: {len(cases)} OpenFOAM case(s) of the batch {batch_dir},",
        "# one array task per case.  Each task marks its case running, runs it, and",
        "# marks the outcome; a TERM (scancel, the time limit) marks it failed.",
        f"#SBATCH --job-name={options.job_name}",
        f"#SBATCH --array=0-{len(cases) - 1}{throttle}",
        "#SBATCH --nodes=1",
        f"#SBATCH --ntasks={options.ntasks_per_case}",
        f"#SBATCH --time={format_time_limit(options.time_limit_s)}",
        f"#SBATCH --chdir={batch_dir}",
        f"#SBATCH --output={batch_dir / LOG_DIR}/%A_%a.out",
    ]
    if options.partition:
        lines.append(f"#SBATCH --partition={options.partition}")
    lines += [
        "set -uo pipefail",
        f"python={python}",
        "cases=(",
        *[f"    {shlex.quote(str(Path(c).resolve()))}" for c in cases],
        ")",
        'case_dir=${cases[$SLURM_ARRAY_TASK_ID]}',
        'task="${SLURM_ARRAY_JOB_ID}_${SLURM_ARRAY_TASK_ID}"',
        'mark() { "$python" -m cfd_cases.slurm mark "$case_dir" --task "$task" "$@"; }',
        'child=""',
        "stopped() {",
        "    trap - TERM INT",
        '    if [ -n "$child" ]; then kill -TERM "$child" 2>/dev/null; wait "$child" 2>/dev/null; fi',
        '    mark stopped --signal "$1"',
        "    exit 143",
        "}",
        "trap 'stopped TERM' TERM",
        "trap 'stopped INT' INT",
        'echo "task $task: case $case_dir on $(hostname) at $(date -Is)"',
        "mark start || exit 1",
        f"{' '.join(shlex.quote(str(part)) for part in run_command)} \"$case_dir\" &",
        "child=$!",
        'wait "$child"',
        "rc=$?",
        'child=""',
        'mark end --exit-status "$rc"',
    ]
    script = batch_dir / SCRIPT_FILE
    atomic_write_text(script, "\n".join(lines) + "\n")
    script.chmod(0o755)
    return script


def sbatch(script: Path) -> str:
    """Submit ``script`` with ``sbatch``; the job id.

    Raises
    ------
    SlurmError
        When ``sbatch`` refuses (quoting its error line) or answers no job id.
    """
    done = _run(["sbatch", "--parsable", str(script)])
    if done.returncode != 0:
        raise SlurmError(f"sbatch refused {script}: {_first_error_line(done)}")
    job_id = done.stdout.strip().split(";")[0]
    if not job_id.isdigit():
        raise SlurmError(f"sbatch answered {done.stdout.strip()!r}, not a job id")
    return job_id


def submit(batch_dir, cases: Sequence[Path], options: BatchOptions, run_command: Sequence[str],
           dry_run: bool = False) -> dict:
    """Submit the cases of ``cases`` that need a run as one job array.

    Parameters
    ----------
    batch_dir : path-like
        The batch folder; ``batch.json`` there gains the cases and, unless
        ``dry_run``, the submission.
    cases : sequence of path-like
        Case folders (``case.json`` in each); with the cases the batch
        already holds, the batch's cases.
    options : BatchOptions
    run_command : sequence of str
        What an array task runs, followed by the case folder.
    dry_run : bool
        Write the script, submit nothing and record nothing.

    Returns
    -------
    dict
        ``job_id`` (None for a dry run or when nothing needed a run),
        ``script``, and the case lists ``submitted``, ``finished``, ``in_flight``.
    """
    batch_dir = Path(batch_dir).resolve()
    if not dry_run:
        require_slurm()
    record = _read_batch(batch_dir)
    known = list(record.cases)
    for case in cases:
        path = str(Path(case).resolve())
        if path not in known:
            known.append(path)
    for case in known:
        if not (Path(case) / CASE_FILE).is_file():
            raise InvalidDesign("cases", f"{case} is not a case folder (no {CASE_FILE})")
    jobs = sorted({t[0] for t in record.latest_tasks().values()})
    queue = queue_states(jobs) if jobs else None
    plan = plan_submission(batch_dir, [Path(c) for c in known], queue)
    result = {"batch_dir": str(batch_dir), "job_id": None, "script": None, "dry_run": dry_run,
              "submitted": [str(c) for c in plan.submit], "finished": [str(c) for c in plan.finished],
              "in_flight": [str(c) for c in plan.in_flight], "options": asdict(options)}
    if not plan.submit:
        if not dry_run and tuple(known) != record.cases:
            replace(record, cases=tuple(known)).write(batch_dir / BATCH_FILE)
        return result
    batch_dir.mkdir(parents=True, exist_ok=True)
    script = write_script(batch_dir, plan.submit, options, run_command)
    result["script"] = str(script)
    if dry_run:
        return result
    (batch_dir / LOG_DIR).mkdir(exist_ok=True)
    job_id = sbatch(script)
    submission = {"job_id": job_id, "submitted": _now(), "script": SCRIPT_FILE, "options": asdict(options),
                  "run_command": list(run_command), "cases": [str(c) for c in plan.submit],
                  "log_pattern": f"{LOG_DIR}/%A_%a.out"}
    replace(record, cases=tuple(known), submissions=(*record.submissions, submission)).write(batch_dir / BATCH_FILE)
    result["job_id"] = job_id
    return result


# ---------------------------------------------------------------------------
# Status and read-back


def batch_status(batch_dir) -> dict:
    """Each case of a batch: pending, running, done or failed, from ``squeue``
    (``sacct`` where accounting is on) and the cases' status files.

    A case whose status file says running but whose task Slurm no longer runs
    is failed: its task was killed before it could record that.  Without
    ``squeue`` (``scheduler`` ``"files"``) the status files alone decide.

    Returns
    -------
    dict
        ``cases`` (one entry each), ``counts`` of each :class:`BatchState`,
        ``complete`` (no case pending or running), ``scheduler`` and ``jobs``.
    """
    batch_dir = Path(batch_dir).resolve()
    if not (batch_dir / BATCH_FILE).is_file():
        raise InvalidDesign("batch_dir", f"{batch_dir} holds no {BATCH_FILE}: not a submitted batch")
    record = _read_batch(batch_dir)
    latest = record.latest_tasks()
    jobs = [str(s["job_id"]) for s in record.submissions]
    queue = queue_states(jobs)
    cases = [case_state(Path(c), latest.get(c), queue, batch_dir) for c in record.cases]
    counts = {str(state): sum(1 for c in cases if c["state"] is state) for state in BatchState}
    return {"batch_dir": str(batch_dir), "scheduler": "slurm" if queue is not None else "files",
            "jobs": jobs, "counts": counts, "cases": cases,
            "complete": counts[BatchState.PENDING] == 0 and counts[BatchState.RUNNING] == 0}


def collect(batch_dir) -> list[dict]:
    """One results row per case of a batch, in the batch's order.

    A done case has the figures of :func:`cfd_cases.results.case_result`
    (``cd`` the mean over the stopping window) and its design record; any
    other case only its ``state``, ``status`` and ``reason``.
    """
    report = batch_status(batch_dir)
    rows = []
    for entry in report["cases"]:
        case = Path(entry["case"])
        record = read_case_record(case) if (case / CASE_FILE).is_file() else None
        rotor = isinstance(record, RotorRecord)
        row = {"design": record.name if record else case.name, "state": entry["state"], "status": entry["state"],
               "cd": None, "cd_window_std": None,
               "cd_source": f"cfd ({record.preset} preset)" if record else None,
               "frontal_area_m2": record.frontal_area_m2 if record and not rotor else None, "iterations": None,
               "cells": None, "wall_time_s": None, "reason": entry["reason"], "case": str(case),
               "design_record": record.design if record else None}
        if rotor:
            row.update(kind="rotor", torque_Nm=None, torque_uncertainty_Nm=None)
        if entry["state"] is BatchState.DONE:
            result = any_case_result(case)
            row.update({"status": result["status"], "cd": result.get("cd"),
                        "cd_window_std": result.get("cd_window_std"), "iterations": result.get("iterations"),
                        "cells": result.get("cells"), "wall_time_s": result.get("wall_time_s")})
            if rotor:
                row.update({key: result.get(key) for key in ("torque_Nm", "torque_uncertainty_Nm",
                                                             "torque_window_std_Nm", "parts", "power_W")})
        rows.append(row)
    return rows


# ---------------------------------------------------------------------------
# The status wrapper an array task runs


class TaskEvent(StrEnum):
    """What the status wrapper of an array task records."""

    START = "start"
    END = "end"
    STOPPED = "stopped"


def _mark(case: Path, event: TaskEvent, task: str | None, exit_status: int | None, signal_name: str | None) -> int:
    """Record an array task's start, end or stop in the case's status file.

    Returns the exit status the task should end with: 0 when the case
    finished, 1 otherwise.
    """
    status = CaseStatus.from_record(case)
    slurm = {"task": task, "node": os.uname().nodename}
    if event is TaskEvent.START:
        if finished_from_inputs(case):
            return 0  # the runner will skip it; its results stay as they are
        CaseStatus(CaseState.RUNNING, step="starting", started=_now(), slurm=slurm).write(case)
        return 0
    if status.state.finished:
        return 0
    # The runner records an interrupt itself (it ended the step first); the
    # task's stop still says who sent it.
    interrupted = status.state is CaseState.FAILED and (status.reason or "").startswith("interrupted by ")
    if status.state is CaseState.FAILED and not (event is TaskEvent.STOPPED and interrupted):
        return 1
    step = status.step
    log = f"log.{step}" if step and (case / f"log.{step}").is_file() else None
    if event is TaskEvent.STOPPED:
        where = f" ({status.reason})" if interrupted else ""
        reason = (f"stopped by Slurm (SIG{signal_name}: scancel, the time limit or a preemption) "
                  f"during step {step}{where}; submit the batch again to rerun it")
    else:
        reason = (f"the run ended with exit status {exit_status} without recording an outcome "
                  f"(step {step}); see the task's Slurm log")
    # What the run recorded (inputs, cores, version, start, step times) stays.
    replace(status, state=CaseState.FAILED, reason=reason, log=log,
            wall_time_s=_now() - status.started if status.started else None,
            slurm={**slurm, "signal": signal_name}).write(case)
    return 1


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m cfd_cases.slurm mark CASE {start,end,stopped}``: the status
    wrapper of an array task (see the module notes)."""
    parser = argparse.ArgumentParser(prog="python -m cfd_cases.slurm", description=main.__doc__)
    commands = parser.add_subparsers(dest="command", required=True)
    mark = commands.add_parser("mark", help="record an array task's start, end or stop")
    mark.add_argument("case", type=Path)
    mark.add_argument("event", type=TaskEvent, choices=list(TaskEvent))
    mark.add_argument("--task", default=None, help="JOB_TASK id of the array task")
    mark.add_argument("--exit-status", type=int, default=None)
    mark.add_argument("--signal", dest="signal_name", default=None)
    args = parser.parse_args(argv)
    if not (args.case / CASE_FILE).is_file():
        parser.error(f"{args.case} is not a case folder (no {CASE_FILE})")
    return _mark(args.case, args.event, args.task, args.exit_status, args.signal_name)


if __name__ == "__main__":
    sys.exit(main())
