"""Run a written case with OpenFOAM: meshing, mesh check, solver.

Each step of ``case.json`` runs as its own process with its output in
``log.<step>`` inside the case; ``status.json`` (written atomically) says at
every moment which step runs and, at the end, how the case ended:

- ``converged``: the C_d stopping rule (:mod:`cfd_cases.stopping`) was met:
  from the preset's ``cd_rule_start`` on, the runner judges the latest
  windows of ``cd_window`` values of the solver's coefficient file at every
  look (the drift of each within ``cd_tolerance``, several windows in a row)
  and the latest initial residual of every field in the solver's log (each
  at most ``residual_ceiling``) and, when the rule is met, sends the solver
  :data:`~cfd_cases.writer.STOP_SIGNAL`, on which it writes its last time and
  ends; a last window and residuals that meet the rule at the cap count too,
  and so does a steady run that reached its residual targets;
- ``not_converged``: the solver reached the iteration cap (or ended before
  it) without meeting the rule, with the reason saying what was not met
  (C_d not settled, or the residuals above the ceiling with their levels);
- ``failed``: a step failed (its exit status, a FOAM FATAL ERROR, a floating
  point exception, checkMesh's failed checks) or the solver diverged (C_d not
  finite, or beyond ``CD_LIMIT``), with the reason and the log.

``status.json`` records what ended a finished run (``stop_rule``, a
:class:`~cfd_cases.records.StopRule`), the iteration at which the rule was
met or last judged (``stop_iteration``) and the rule's figures there
(``stop_window``: the latest window's drift, spread and drift bound as
fractions of C_d, and the windows in a row that met it), and the latest
initial residuals with the ceiling (``residuals``, ``residual_ceiling``).

The solver is whichever step of the case is neither a meshing step nor
``decomposePar`` / ``reconstructPar``, so the steady and the transient
solvers are watched alike (an "iteration" of the transient one is a time step).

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
import time
from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path
from typing import NamedTuple

from foamlib import FoamFile

from cfd_cases.plots import convergence_plot
from cfd_cases.ranks import CaseCores
from cfd_cases.records import CaseState, CaseStatus, RotorRecord, StopRule, read_case_record
from cfd_cases.results import mesh_summary
from cfd_cases.spec import SOLVERS, decomposition
from cfd_cases.residuals import LatestResiduals
from cfd_cases.step_failures import step_failure
from cfd_cases.stopping import ResidualLevels, RuleVerdict, rule_verdict, unmet
from cfd_cases.case_files import solve_steps
from cfd_cases.writer import (COEFFS, FORCES, STOP_REQUEST, STOP_REQUEST_FILE, STOP_REQUEST_TEXT, TUNNEL_MESH_STEPS,
                              case_steps)
from geomtools.cores import CorePool
from geomtools.errors import MissingComponent
from geomtools.processes import Interrupted, StallBound, Supervised
from geomtools.records import RecordFileError

__all__ = ["CD_LIMIT", "POLL_S", "STALL_FLOOR_MAX_S", "STALL_FLOOR_MIN_S", "STOP_GRACE_ITERATIONS", "RunOutcome", "inputs_hash", "is_solver_step", "meshing_steps", "openfoam_available",
           "mpi_command", "openfoam_environment", "openfoam_version", "request_stop", "run_case", "steps_of"]

#: |C_d| beyond this is divergence, not drag.
CD_LIMIT = 100.0
#: Debian's OpenFOAM needs this in every utility's environment.
DEBIAN_PROJECT_DIR = "/usr/share/openfoam"
#: How to get OpenFOAM, for messages.
OPENFOAM_HINT = "on Debian, `apt-get install openfoam` (scripts/setup.sh installs it)"
#: Seconds between looks at a running step.
POLL_S = 0.5
#: Iterations a solver may run after a stop request before it is ended as deaf to it.
STOP_GRACE_ITERATIONS = 20
#: The range of a stall bound's floor a user may set, seconds: above two
#: looks at a step, and at most a day.
STALL_FLOOR_MIN_S = 1.0
STALL_FLOOR_MAX_S = 86400.0
#: Steps around the solver that are not it (besides the meshing steps).
PARALLEL_STEPS = ("decomposePar", "reconstructPar")
#: What the steady solver prints when its residual targets are met.
_RESIDUALS_MET = re.compile(r"^\s*\S+ solution converged in \S+ iterations", re.M)


@dataclass(frozen=True)
class RunOutcome:
    """How one run of a case ended.

    Attributes
    ----------
    case : Path
    status : CaseState
        Converged, not converged or failed.
    reason : str or None
        Why it failed or did not converge.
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
    for _, cmd in [step for solver in SOLVERS for step in case_steps(n_procs, solver)]:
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
    record = read_case_record(case)
    digest = hashlib.sha256(json.dumps(record.inputs, sort_keys=True).encode())
    body = Path(case) / "constant" / "triSurface" / "body.stl"
    if isinstance(record, RotorRecord) and "couette" in record.inputs:
        return digest.hexdigest()  # a Taylor-Couette case has no body: its inputs are its geometry
    try:
        digest.update(body.read_bytes())
    except OSError as exc:
        raise RecordFileError(body, f"the case's body cannot be read ({(exc.strerror or str(exc)).lower()}); "
                                    "write the case again", "case") from None
    return digest.hexdigest()


def mpi_command(cmd: list[str]) -> list[str]:
    """A step's command as the runner starts it: ``mpirun`` with the options
    this machine needs (oversubscription, the project's environment, root)."""
    if cmd[0] != "mpirun":
        return cmd
    extra = ["--oversubscribe", "-x", "WM_PROJECT_DIR"]
    if os.geteuid() == 0:
        extra.insert(0, "--allow-run-as-root")
    return ["mpirun", *extra, *cmd[1:]]


class _CdTail:
    """C_d per iteration of the running solver, read from its coefficient file as it grows.

    Only complete lines are read (the solver may be half-way through one);
    the ``Cd`` column is found by the file's header.  A run continued into a
    new part of the file (``coefficient_0.dat``...) goes on from there.
    """

    #: What is followed, and where: the files and the header's column.
    what = "C_d"
    pattern = "*/coefficient*.dat"
    column = "Cd"

    def __init__(self, case: Path):
        self.folder = case / "postProcessing" / COEFFS
        self.values: list[float] = []
        self._path: Path | None = None
        self._offset = 0
        self._partial = b""
        self._column: int | None = None
        self._line = 0

    def read(self) -> int:
        """Read what was added since the last call; the number of new values.

        Raises
        ------
        ValueError
            For a complete line that holds no number in the ``Cd`` column.
        """
        files = sorted(self.folder.glob(self.pattern), key=lambda p: p.stat().st_mtime)
        if not files:
            return 0
        if files[-1] != self._path:
            self._path, self._offset, self._partial, self._column, self._line = files[-1], 0, b"", None, 0
        try:
            with self._path.open("rb") as handle:
                handle.seek(self._offset)
                chunk = handle.read()
        except OSError:
            return 0
        self._offset += len(chunk)
        lines = (self._partial + chunk).split(b"\n")
        self._partial = lines.pop()
        added = 0
        for raw in lines:
            self._line += 1
            line = raw.decode(errors="replace").strip()
            if not line:
                continue
            if line.startswith("#"):
                names = self._split(line.lstrip("#"))
                if self.column in names:
                    self._column = names.index(self.column)
                continue
            if self._column is None:
                raise ValueError(f"{self._path}, line {self._line}: a row before any header names the "
                                 f"{self.column} column")
            try:
                value = self._value(self._split(line))
            except (ValueError, IndexError):
                raise ValueError(f"{self._path}, line {self._line}: no {self.what} in {line[:80]!r}") from None
            self.values.append(value)
            added += 1
        return added

    def _split(self, line: str) -> list[str]:
        return line.split()

    def _value(self, parts: list[str]) -> float:
        return float(parts[self._column])


class _TorqueTail(_CdTail):
    """The torque opposing the spin per iteration of a rotor case, from its
    ``forces`` object's moment file as it grows: the total moment about the
    origin (on the axis) dotted with the axis, negated for a positive omega
    (:func:`cfd_cases.rotor_results.opposing_torque`)."""

    what = "torque"
    pattern = "*/moment*.dat"
    column = "total_x"

    def __init__(self, case: Path, record: RotorRecord):
        super().__init__(case)
        self.folder = case / "postProcessing" / FORCES
        self._axis = record.axis
        self._sense = -1.0 if record.omega_rad_per_s > 0 else 1.0

    def _split(self, line: str) -> list[str]:
        # A vector is written in brackets, "(total_x total_y total_z)", in the header and in each row.
        return line.replace("(", " ").replace(")", " ").split()

    def _value(self, parts: list[str]) -> float:
        i = self._column
        moment = sum(float(parts[i + k]) * self._axis[k] for k in range(3))
        return self._sense * moment


#: Meshing steps of any case: the tunnel's and ``topoSet`` (a zone made by hand).
MESHING = frozenset({step for step, _ in TUNNEL_MESH_STEPS} | {"topoSet"})


def is_solver_step(name: str) -> bool:
    """Whether step ``name`` of a case's ``steps`` is its solver: neither a
    meshing step nor :data:`PARALLEL_STEPS`."""
    return name not in MESHING and name not in PARALLEL_STEPS


def _divergence(values: list[float], start: int, limit: float = CD_LIMIT, what: str = "C_d") -> str | None:
    """Why the followed value (C_d, or a rotor's torque) from ``values[start]`` on is divergence
    (None when it is not): not finite, or beyond ``limit``."""
    for index in range(start, len(values)):
        value = values[index]
        if not math.isfinite(value) or abs(value) > limit:
            return f"the solver diverged: {what} = {value:g} at iteration {index + 1}"
    return None


def torque_limit_Nm(record: RotorRecord) -> float:
    """|torque| beyond this is divergence: a disc of the tip radius with a drag
    coefficient of :data:`CD_LIMIT` at tip speed, its drag at the tip."""
    r = record.tip_radius_m
    return CD_LIMIT * 0.5 * 1.225 * (record.omega_rad_per_s * r) ** 2 * math.pi * r ** 2 * r


def _judge(values: list[float], mesh) -> RuleVerdict | None:
    """The stopping rule on the C_d so far; None until a whole window lies past ``cd_rule_start``."""
    return rule_verdict(values, mesh.cd_window, mesh.cd_tolerance, mesh.cd_rule_start)


def request_stop(case: Path) -> None:
    """Ask the case's solver to write its next time and end: the request file
    of :data:`~cfd_cases.writer.STOP_REQUEST`, written whole (a temporary file
    renamed), so that the master rank never reads half of it."""
    partial = case / f".{STOP_REQUEST_FILE}.partial"
    partial.write_text(STOP_REQUEST_TEXT)
    os.replace(partial, case / STOP_REQUEST_FILE)


def _stop_request_missing(case: Path) -> str | None:
    """Why the case's controlDict cannot take a stop request (None when it can)."""
    path = case / "system" / "controlDict"
    try:
        functions = FoamFile(path).get("functions") or {}
    except (OSError, ValueError) as exc:  # FoamFileDecodeError is a ValueError
        return f"system/controlDict cannot be read: {exc}"
    entry = functions.get(STOP_REQUEST) if hasattr(functions, "get") else None
    if not hasattr(entry, "get") or entry.get("type") != "abort":
        return (f"system/controlDict has no '{STOP_REQUEST}' function object (type abort), so the C_d "
                "stopping rule could not end the solver: the case was written by an older aerotail; "
                "write it again (aerotail cfd case ... --overwrite)")
    return None


def _set_procs(case: Path, n_procs: int) -> None:
    with FoamFile(case / "system" / "decomposeParDict") as d:
        d["numberOfSubdomains"] = n_procs
        d["coeffs"] = {"n": list(decomposition(n_procs)), "order": "xyz"}


def run_case(case_dir, n_procs: int | None = None, force: bool = False,
             on_progress: Callable[[str, int | None, int], None] | None = None,
             stall: StallBound = StallBound(), pool: CorePool | None = None) -> RunOutcome:
    """Run one case to its end and record how it ended.

    Parameters
    ----------
    case_dir : path-like
        A case written by :func:`cfd_cases.writer.write_case`.
    n_procs : int, optional
        Cores for the solver, exactly.  By default the case's own count is
        the most it gets: after meshing, :func:`cfd_cases.ranks.solver_ranks`
        gives the solver as many ranks as its cells pay for, and, with a
        ``pool``, only cores free at that moment that no other work waits for.
        ``status.json`` says how many it got and why (``ranks_reason``).
    force : bool
        Run even if the status says it finished from the same inputs.
    on_progress : callable(step, iteration, max_iterations), optional
        Told the running step and, for the solver, the latest iteration.
    stall : StallBound
        How long a step may go without its log growing before it is ended as
        hung (every process it started with it) and the case failed with the
        reason ``hung: no progress for N s after iteration K``.
    pool : CorePool, optional
        The cores shared with other work running side by side: the case
        waits for one core (for ``n_procs`` when they are given) before it
        starts, and gives back all it took when it ends.

    Returns
    -------
    RunOutcome
        A failed case is an outcome, not an exception: batches go on.  A case
        whose ``controlDict`` cannot take a stop request (written before it)
        fails before anything runs.

    Raises
    ------
    RecordFileError
        For a broken ``case.json`` or ``status.json`` (before anything runs).
    Interrupted
        On SIGINT or SIGTERM (:func:`geomtools.processes.install_interrupt_handlers`):
        the running step and all it started are ended first, and the status
        says the case failed, interrupted, with the step and iteration.
    """
    case = Path(case_dir)
    record = read_case_record(case)
    most = n_procs or record.n_procs
    env = openfoam_environment(most)
    digest = inputs_hash(case)
    status = CaseStatus.from_record(case)
    if not force and status.state.finished and status.inputs_sha256 == digest:
        return RunOutcome(case, status.state, None, True, status.wall_time_s or 0.0)
    cores = CaseCores(pool)
    cores.take(min(n_procs, pool.cores) if n_procs and pool else 1)
    try:
        return _run(case, record, env, digest, n_procs, most, on_progress, stall, cores)
    finally:
        cores.give_all()


def _run(case: Path, record, env: dict, digest: str, n_procs: int | None, most: int,
         on_progress, stall: StallBound, cores: CaseCores) -> RunOutcome:
    """:func:`run_case` once the case is known to need a run (holding its first core)."""
    procs = n_procs or 1
    max_iterations = record.mesh.max_iterations
    started = time.time()
    # A rerun starts clean: stale processor folders, force files or a stop
    # request would mix an earlier run's history into this one's.
    for old in [*case.glob("processor*"), case / "postProcessing"]:
        if old.exists():
            shutil.rmtree(old)
    (case / STOP_REQUEST_FILE).unlink(missing_ok=True)
    step_seconds: dict[str, float] = {}
    base = CaseStatus(CaseState.RUNNING, inputs_sha256=digest, n_procs=procs, openfoam_version=openfoam_version(env),
                      started=started)
    unstoppable = _stop_request_missing(case)
    if unstoppable is not None:
        replace(base, state=CaseState.FAILED, reason=unstoppable, wall_time_s=0.0).write(case)
        return RunOutcome(case, CaseState.FAILED, unstoppable, False, 0.0)
    rotor = isinstance(record, RotorRecord)
    tail = _TorqueTail(case, record) if rotor else _CdTail(case)
    limit = torque_limit_Nm(record) if rotor else CD_LIMIT
    watch = _SolverWatch(tail, record.mesh, limit)
    solver_log = None

    def failed(name: str, reason: str, log: str | None) -> RunOutcome:
        wall = time.time() - started
        replace(base, state=CaseState.FAILED, step=name, reason=reason, log=log, wall_time_s=wall,
                iterations=len(tail.values) if solver_log else None,
                openfoam_time_s=sum(step_seconds.values()), step_seconds=dict(step_seconds)).write(case)
        return RunOutcome(case, CaseState.FAILED, reason, False, wall)

    steps, solving = meshing_steps(record), False
    while steps or not solving:
        if not steps:
            # The mesh is made: the solver gets the ranks its cells pay for.
            procs, why = cores.solver(mesh_summary(case)["cells"], n_procs, most)
            if procs > 1 and procs != record.n_procs:
                _set_procs(case, procs)
            base = replace(base, n_procs=procs, ranks_reason=why)
            steps, solving = solve_steps(procs, record.mesh.solver), True
        name, cmd = steps.pop(0)
        replace(base, step=name, step_seconds=dict(step_seconds)).write(case)
        if on_progress:
            on_progress(name, None, max_iterations)
        log = case / f"log.{name}"
        t0 = time.time()
        solver = is_solver_step(name)
        if solver:
            solver_log = log
        try:
            proc = Supervised(mpi_command(cmd), log, cwd=case, env=env, bound=stall)
            if solver:
                reason = watch.follow(proc, case, name, on_progress)
            else:
                proc.wait(POLL_S)
                reason = None
        except Interrupted as exc:
            step_seconds[name] = time.time() - t0
            where = f" at iteration {len(tail.values)}" if solver else ""
            failed(name, f"interrupted by {signal_name(exc.signum)} during {name}{where}", log.name)
            raise
        step_seconds[name] = time.time() - t0
        if reason is None and proc.hung_after_s is not None:
            where = f"after iteration {len(tail.values)}" if solver else f"in {name}"
            reason = (f"hung: no progress for {proc.hung_after_s:.1f} s {where} (its log did not grow; "
                      f"bound {stall.seconds(proc.longest_silence_s):.1f} s = {stall.describe()}); "
                      "every process of the step was ended")
        reason = reason or step_failure(name, cmd, log, proc.process.returncode)
        if reason is not None:
            return failed(name, reason, log.name)
    iterations = len(tail.values)
    openfoam_seconds = sum(step_seconds.values())
    try:
        ending = _ending(tail.values, record.mesh, watch.met, watch.met_at, solver_log, watch.levels, tail.what)
    except ValueError as exc:
        name = solver_log.name.removeprefix("log.") if solver_log else None
        return failed(name, f"the stopping rule cannot judge the last window: {exc}",
                      solver_log.name if solver_log else None)
    plot = _convergence_plot(case, record.mesh.cd_window, tail.values if rotor else None)
    wall = time.time() - started
    replace(base, state=ending.state, iterations=iterations, stop_rule=ending.rule, stop_iteration=ending.at,
            stop_window=ending.window.to_record() if ending.window else None, reason=ending.reason,
            **ending.levels.to_record(), wall_time_s=wall,
            openfoam_time_s=openfoam_seconds, plot=plot, step_seconds=step_seconds).write(case)
    return RunOutcome(case, ending.state, ending.reason, False, wall)


def signal_name(signum: int) -> str:
    """``SIGINT`` for 2, ``signal 99`` for a number with no name."""
    try:
        return signal.Signals(signum).name
    except ValueError:
        return f"signal {signum}"


class _SolverWatch:
    """Follows the solver to its end: C_d (or the torque) read at every look;
    divergence ends it; the stopping rule met (the windows of C_d, and the
    latest initial residuals of its log under the ceiling) asks it to stop
    (once, by the request file); a solver deaf to the request for
    :data:`STOP_GRACE_ITERATIONS` is ended.

    Attributes
    ----------
    met : RuleVerdict or None
        The rule's figures when it was met.
    met_at : int or None
        The iteration it was met at.
    levels : ResidualLevels or None
        The residuals when it was met.
    """

    def __init__(self, tail: _CdTail, mesh, limit: float):
        self.tail, self.mesh, self.limit = tail, mesh, limit
        self.met: RuleVerdict | None = None
        self.met_at: int | None = None
        self.levels: ResidualLevels | None = None

    def follow(self, proc: Supervised, case: Path, name: str, on_progress) -> str | None:
        """Why the solver failed (None when it did not): divergence, a
        coefficient file the rule cannot follow, a stop request not taken."""
        tail, checked = self.tail, 0
        residuals = LatestResiduals(case / f"log.{name}")
        while True:
            code = proc.poll()
            ended = code is not None
            if not ended:
                time.sleep(POLL_S)
            try:
                added = tail.read()
                reason = _divergence(tail.values, checked, self.limit, tail.what)
                checked = len(tail.values)
                if reason is None and added and self.met is None and not ended:
                    verdict = _judge(tail.values, self.mesh)
                    if verdict is not None and verdict.met:
                        levels = ResidualLevels(dict(residuals.read()), self.mesh.residual_ceiling)
                        if levels.under:
                            self.met, self.met_at, self.levels = verdict, len(tail.values), levels
                            request_stop(case)
                if (reason is None and not ended and self.met_at is not None
                        and len(tail.values) > self.met_at + STOP_GRACE_ITERATIONS):
                    reason = (f"the solver ran {len(tail.values) - self.met_at} iterations past the stop "
                              f"request of iteration {self.met_at} without ending")
            except ValueError as exc:
                reason = f"the stopping rule cannot follow {tail.what}: {exc}"
            if reason is not None:
                proc.end()
                return reason
            if added and on_progress:
                on_progress(name, len(tail.values), self.mesh.max_iterations)
            if ended:
                return None


class Ending(NamedTuple):
    """How a solver run that did not fail ended (:func:`_ending`)."""

    state: CaseState
    rule: StopRule
    #: The rule's figures on C_d and the iteration they are of.
    window: RuleVerdict | None
    at: int | None
    #: Why it did not converge (None when it did).
    reason: str | None
    levels: ResidualLevels


def _log_levels(solver_log: Path | None, ceiling: float) -> ResidualLevels:
    """The latest initial residuals of a whole solver log (none without one)."""
    latest = LatestResiduals(solver_log).read() if solver_log is not None else {}
    return ResidualLevels(dict(latest), ceiling)


def _ending(values: list[float], mesh, met: RuleVerdict | None, met_at: int | None,
            solver_log: Path | None, levels: ResidualLevels | None = None, what: str = "C_d") -> Ending:
    """How a solver run that did not fail ended: state, stop rule, the rule's
    figures and the iteration they are of, why it did not converge, and the
    residuals (``levels`` where the rule was met while the solver ran, else
    the last of ``solver_log``).

    Converged when the rule was met while the solver ran, or its last windows
    and the latest residuals meet it, or a steady run ended before the cap on
    its residual targets; otherwise not converged (at the cap, or ended early
    for no known reason), with a reason that says what was not met.

    Raises
    ------
    ValueError
        When the last windows cannot be judged (:func:`cfd_cases.stopping.rule_verdict`).
    """
    if met is not None:
        return Ending(CaseState.CONVERGED, StopRule.CD_SETTLED, met, met_at, None,
                      levels or _log_levels(solver_log, mesh.residual_ceiling))
    last = _judge(values, mesh)
    at = len(values) if last is not None else None
    levels = _log_levels(solver_log, mesh.residual_ceiling)
    if last is not None and last.met and levels.under:
        return Ending(CaseState.CONVERGED, StopRule.CD_SETTLED, last, at, None, levels)
    cap = mesh.max_iterations
    why = unmet(last, levels, what, mesh.cd_rule_start)
    if len(values) < cap:
        text = solver_log.read_text(errors="replace") if solver_log and solver_log.is_file() else ""
        if values and _RESIDUALS_MET.search(text):
            return Ending(CaseState.CONVERGED, StopRule.RESIDUAL_CONTROL, last, at, None, levels)
        return Ending(CaseState.NOT_CONVERGED, StopRule.SOLVER_END, last, at,
                      f"the solver ended at iteration {len(values)}, before the cap of {cap}: {why}", levels)
    return Ending(CaseState.NOT_CONVERGED, StopRule.ITERATION_CAP, last, at,
                  f"stopped at the iteration cap of {cap}: {why}", levels)


def _convergence_plot(case: Path, window: int, torque: list[float] | None = None) -> str:
    """Residuals and C_d (or a rotor's torque) against iteration, in ``plots/convergence.png``."""
    out = case / "plots" / "convergence.png"
    out.parent.mkdir(exist_ok=True)
    convergence_plot(case, out, window=window, followed=None if torque is None else ("torque, N m", torque))
    return str(out.relative_to(case))


def steps_of(record, n_procs: int) -> list[tuple[str, list[str]]]:
    """The steps a case runs on ``n_procs`` cores: a tunnel case's from its
    solver; a rotor case's meshing steps as written, then its solver."""
    if isinstance(record, RotorRecord):
        meshing = [(name, cmd) for name, cmd in record.steps if not is_solver_step(name)
                   and name not in PARALLEL_STEPS]
        return meshing + solve_steps(n_procs, record.mesh.solver)
    return case_steps(n_procs, record.mesh.solver)


def meshing_steps(record) -> list[tuple[str, list[str]]]:
    """The steps of a case before its solver's (those of :func:`steps_of` that
    are neither the solver nor :data:`PARALLEL_STEPS`)."""
    return [(name, cmd) for name, cmd in steps_of(record, 1) if not is_solver_step(name)
            and name not in PARALLEL_STEPS]
