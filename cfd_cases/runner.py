"""Run a written case with OpenFOAM: meshing, mesh check, solver.

Each step of ``case.json`` runs as its own process with its output in
``log.<step>`` inside the case; ``status.json`` (written atomically) says at
every moment which step runs and, at the end, how the case ended:

- ``converged``: the C_d stopping rule ended the run before the cap;
- ``not_converged``: the solver reached the iteration cap;
- ``failed``: a step failed (its exit status, a FOAM FATAL ERROR, a floating
  point exception, checkMesh's failed checks) or the solver diverged (C_d not
  finite, or beyond ``CD_LIMIT``), with the reason and the log.

A case whose status says it finished from the same inputs (a hash of
``case.json``'s inputs and the body STL) is not run again.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import re
import shutil
import signal
import subprocess
import time
from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path

from foamlib import FoamFile

from cfd_cases.plots import convergence_plot
from cfd_cases.records import CaseRecord, CaseState, CaseStatus
from cfd_cases.spec import decomposition
from cfd_cases.writer import COEFFS, case_steps
from geomtools.errors import MissingComponent
from geomtools.records import RecordFileError

__all__ = ["CD_LIMIT", "RunOutcome", "inputs_hash", "openfoam_available", "openfoam_environment",
           "openfoam_version", "run_case"]

#: |C_d| beyond this is divergence, not drag.
CD_LIMIT = 100.0
#: Debian's OpenFOAM needs this in every utility's environment.
DEBIAN_PROJECT_DIR = "/usr/share/openfoam"
#: How to get OpenFOAM, for messages.
OPENFOAM_HINT = "on Debian, `apt-get install openfoam` (scripts/setup.sh installs it)"
#: Seconds between looks at a running step.
POLL_S = 0.5


@dataclass(frozen=True)
class RunOutcome:
    """How one run of a case ended.

    Attributes
    ----------
    case : Path
    status : CaseState
        Converged, not converged or failed.
    reason : str or None
        Why it failed.
    skipped : bool
        It had finished from the same inputs and was not run again.
    wall_time_s : float
    """

    case: Path
    status: CaseState
    reason: str | None
    skipped: bool
    wall_time_s: float


def _executables(n_procs: int) -> list[str]:
    """The programs the steps of a case on ``n_procs`` cores run (``mpirun``'s solver too)."""
    names = []
    for _, cmd in case_steps(n_procs):
        names.append(cmd[0])
        if cmd[0] == "mpirun":
            names.append(cmd[3])
    return list(dict.fromkeys(names))


def openfoam_available(n_procs: int = 1) -> tuple[bool, str]:
    """Whether every program a case on ``n_procs`` cores runs is on PATH.

    Returns
    -------
    (bool, str)
        True and ``"OpenFOAM found"``, or False and a sentence naming the
        missing programs and how to install them.
    """
    missing = [name for name in _executables(n_procs) if shutil.which(name) is None]
    if missing:
        return False, f"OpenFOAM is not installed ({', '.join(missing)} not on PATH): {OPENFOAM_HINT}"
    return True, "OpenFOAM found"


def openfoam_environment(n_procs: int = 1) -> dict:
    """The environment OpenFOAM's utilities run in.

    Raises
    ------
    MissingComponent
        When :func:`openfoam_available` finds a program missing.
    """
    available, note = openfoam_available(n_procs)
    if not available:
        raise MissingComponent(note)
    env = dict(os.environ)
    if not env.get("WM_PROJECT_DIR") and Path(DEBIAN_PROJECT_DIR).is_dir():
        env["WM_PROJECT_DIR"] = DEBIAN_PROJECT_DIR
    return env


def openfoam_version(env: dict | None = None) -> str:
    """The OpenFOAM version, read from ``foamVersion``-free sources: the etc files."""
    project = Path((env or os.environ).get("WM_PROJECT_DIR") or DEBIAN_PROJECT_DIR)
    bashrc = project / "etc" / "bashrc"
    if bashrc.is_file():
        match = re.search(r"^export WM_PROJECT_VERSION=(\S+)", bashrc.read_text(errors="replace"), re.M)
        if match:
            return match.group(1)
    return "unknown"


def inputs_hash(case: Path) -> str:
    """Hash of what defines a case's result: its inputs record and its body.

    Raises
    ------
    RecordFileError
        For a broken ``case.json`` or a missing or unreadable body STL.
    """
    record = CaseRecord.from_record(case)
    digest = hashlib.sha256(json.dumps(record.inputs, sort_keys=True).encode())
    body = Path(case) / "constant" / "triSurface" / "body.stl"
    try:
        digest.update(body.read_bytes())
    except OSError as exc:
        raise RecordFileError(body, f"the case's body cannot be read ({(exc.strerror or str(exc)).lower()}); "
                                    "write the case again", "case") from None
    return digest.hexdigest()


def _mpi_command(cmd: list[str]) -> list[str]:
    if cmd[0] != "mpirun":
        return cmd
    extra = ["--oversubscribe", "-x", "WM_PROJECT_DIR"]
    if os.geteuid() == 0:
        extra.insert(0, "--allow-run-as-root")
    return ["mpirun", *extra, *cmd[1:]]


#: Signs of a crash in a log.  The banner every utility prints ("Floating
#: point exception trapping enabled", "sigFpe : Enabling ...") is no crash.
_FATAL = re.compile(r"FOAM FATAL (IO )?ERROR|Floating point exception(?! trapping)|"
                    r"Foam::sigFpe::sigHandler|Segmentation fault|MPI_ABORT")


def _log_failure(log: Path) -> str | None:
    """The first sign of a crash in a log, as a short reason, or None."""
    text = log.read_text(errors="replace") if log.is_file() else ""
    match = _FATAL.search(text)
    if not match:
        return None
    times = re.findall(r"^Time = (\S+)", text[:match.start()], re.M)
    where = f" at iteration {times[-1]}" if times else ""
    found = match.group(0)
    if "FATAL" in found:
        lines = [line.strip() for line in text[match.end():match.end() + 600].splitlines() if line.strip()]
        detail = " ".join(line for line in lines[:3] if not line.startswith(("From ", "in file")))
        return f"FOAM FATAL ERROR{where}: {detail[:240]}"
    if "sigFpe" in found or "Floating point" in found:
        return f"floating point exception{where}: the solution diverged"
    if "Segmentation" in found:
        return f"segmentation fault{where}"
    return f"MPI abort{where}"


def _latest_cd(case: Path) -> tuple[int, float] | None:
    """(iteration, C_d) of the last row of the running coefficient file."""
    folder = case / "postProcessing" / COEFFS
    files = sorted(folder.glob("*/coefficient*.dat"), key=lambda p: p.stat().st_mtime)
    if not files:
        return None
    try:
        with files[-1].open("rb") as handle:
            head = handle.read(4096).decode(errors="replace").splitlines()
            handle.seek(0, os.SEEK_END)
            handle.seek(max(0, handle.tell() - 4096))
            lines = handle.read().decode(errors="replace").splitlines()
    except OSError:
        return None
    header = None
    for line in head:
        if line.startswith("#") and "Cd" in line.split():
            header = line.lstrip("#").split()
    for line in reversed(lines):
        parts = line.split()
        if not parts or line.startswith("#"):
            continue
        try:
            column = header.index("Cd") if header else 1
            return int(float(parts[0])), float(parts[column])
        except (ValueError, IndexError):
            continue
    return None


def _kill(process: subprocess.Popen) -> None:
    try:
        os.killpg(process.pid, signal.SIGTERM)
        process.wait(timeout=10)
    except (ProcessLookupError, subprocess.TimeoutExpired):
        try:
            os.killpg(process.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        process.wait()


def _set_procs(case: Path, n_procs: int) -> None:
    with FoamFile(case / "system" / "decomposeParDict") as d:
        d["numberOfSubdomains"] = n_procs
        d["coeffs"] = {"n": list(decomposition(n_procs)), "order": "xyz"}


def run_case(case_dir, n_procs: int | None = None, force: bool = False,
             on_progress: Callable[[str, int | None, int], None] | None = None) -> RunOutcome:
    """Run one case to its end and record how it ended.

    Parameters
    ----------
    case_dir : path-like
        A case written by :func:`cfd_cases.writer.write_case`.
    n_procs : int, optional
        Cores for the solver; the case's own count by default.
    force : bool
        Run even if the status says it finished from the same inputs.
    on_progress : callable(step, iteration, max_iterations), optional
        Told the running step and, for the solver, the latest iteration.

    Returns
    -------
    RunOutcome
        A failed case is an outcome, not an exception: batches go on.

    Raises
    ------
    RecordFileError
        For a broken ``case.json`` or ``status.json`` (before anything runs).
    """
    case = Path(case_dir)
    record = CaseRecord.from_record(case)
    procs = n_procs or record.n_procs
    env = openfoam_environment(procs)
    digest = inputs_hash(case)
    status = CaseStatus.from_record(case)
    if not force and status.state.finished and status.inputs_sha256 == digest:
        return RunOutcome(case, status.state, None, True, status.wall_time_s or 0.0)
    if procs != record.n_procs and procs > 1:
        _set_procs(case, procs)
    max_iterations = record.mesh.max_iterations
    started = time.time()
    # A rerun starts clean: stale processor folders or force files would mix
    # an earlier run's history into this one's.
    for old in [*case.glob("processor*"), case / "postProcessing"]:
        if old.exists():
            shutil.rmtree(old)
    openfoam_seconds = 0.0
    step_seconds: dict[str, float] = {}
    base = CaseStatus(CaseState.RUNNING, inputs_sha256=digest, n_procs=procs, openfoam_version=openfoam_version(env),
                      started=started)
    for name, cmd in case_steps(procs):
        replace(base, step=name, step_seconds=dict(step_seconds)).write(case)
        if on_progress:
            on_progress(name, None, max_iterations)
        log = case / f"log.{name}"
        t0 = time.time()
        with log.open("w") as out:
            process = subprocess.Popen(_mpi_command(cmd), cwd=case, env=env, stdout=out,
                                       stderr=subprocess.STDOUT, start_new_session=True)
            reason = None
            while process.poll() is None:
                time.sleep(POLL_S)
                if name == "simpleFoam":
                    latest = _latest_cd(case)
                    if latest is not None:
                        iteration, cd = latest
                        if on_progress:
                            on_progress(name, iteration, max_iterations)
                        if not math.isfinite(cd) or abs(cd) > CD_LIMIT:
                            reason = f"the solver diverged: C_d = {cd:g} at iteration {iteration}"
                            _kill(process)
                            break
        step_seconds[name] = time.time() - t0
        openfoam_seconds += step_seconds[name]
        reason = reason or _step_failure(name, cmd, log, process.returncode)
        if reason is not None:
            wall = time.time() - started
            replace(base, state=CaseState.FAILED, step=name, reason=reason, log=log.name, wall_time_s=wall,
                    openfoam_time_s=openfoam_seconds, step_seconds=step_seconds).write(case)
            return RunOutcome(case, CaseState.FAILED, reason, False, wall)
    latest = _latest_cd(case)
    iterations = latest[0] if latest else 0
    state = CaseState.CONVERGED if 0 < iterations < max_iterations else CaseState.NOT_CONVERGED
    plot = _convergence_plot(case, record.mesh.cd_window)
    wall = time.time() - started
    replace(base, state=state, iterations=iterations, wall_time_s=wall, openfoam_time_s=openfoam_seconds,
            plot=plot, step_seconds=step_seconds).write(case)
    return RunOutcome(case, state, None, False, wall)


def _step_failure(name: str, cmd: list[str], log: Path, returncode: int) -> str | None:
    """Why a step that ended failed (its exit status, a crash in its log, failed
    mesh checks, unfinished meshing), or None when it did not."""
    reason = _log_failure(log)
    if returncode != 0 and reason is None:
        reason = f"{' '.join(cmd)} exited with status {returncode}"
    if reason is not None:
        return f"{name} failed: {reason}"
    if name == "checkMesh":
        failed = re.search(r"Failed (\d+) mesh checks", log.read_text(errors="replace"))
        if failed and int(failed.group(1)) > 0:
            return f"checkMesh failed {failed.group(1)} mesh checks"
    if name == "snappyHexMesh":
        return _check_snappy(log)
    return None


def _convergence_plot(case: Path, window: int) -> str:
    """Residuals and C_d against iteration, in ``plots/convergence.png``."""
    out = case / "plots" / "convergence.png"
    out.parent.mkdir(exist_ok=True)
    convergence_plot(case, out, window=window)
    return str(out.relative_to(case))


def _check_snappy(log: Path) -> str | None:
    text = log.read_text(errors="replace")
    if "Finished meshing without any errors" in text:
        return None
    if "Finished meshing" in text:
        return "snappyHexMesh finished with mesh errors (see log.snappyHexMesh)"
    return "snappyHexMesh did not finish meshing"
