"""The records of a case folder and of a batch: written under a schema, read back checked.

``case.json`` (written by :func:`cfd_cases.writer.write_case`),
``status.json`` (by the runner and the Slurm task wrapper) and
``batch.json`` (by :func:`cfd_cases.slurm.submit`) are written through
:func:`geomtools.records.write_record` and read here and only here, into
:class:`CaseRecord`, :class:`CaseStatus` and :class:`BatchRecord`.  Every
field the code relies on is checked before it is used: a file that is
empty, cut short, not JSON, of another schema, of the wrong shape or
holding a value of the wrong type is refused with a
:class:`~geomtools.records.RecordFileError` that names the file and what is
wrong with it, never a ``KeyError`` or ``TypeError`` deep inside a command.

A record without a ``schema`` key was written before records carried one
(or by hand): it is read as version 1 of its schema, known by its ``kind``
(case and batch) or by its fields (status).  A record of another schema or
version is refused by name.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass, fields
from enum import StrEnum
from pathlib import Path

import numpy as np

from cfd_cases.spec import N_PROCS_RANGE, PRESETS, CfdCaseSpec, MeshPreset, is_case_name
from geomtools.errors import InvalidDesign
from geomtools.records import Fields, RecordFault, Schema, read_json, read_record, shown, write_record

__all__ = [
    "BATCH_KIND",
    "BATCH_SCHEMA",
    "CASE_KIND",
    "CASE_SCHEMA",
    "MESH_STUDY_FILE",
    "MESH_STUDY_SCHEMA",
    "STATUS_SCHEMA",
    "BatchRecord",
    "CaseRecord",
    "ROTOR_KIND",
    "ROTOR_SCHEMA",
    "RotorRecord",
    "di_placement",
    "read_case_record",
    "CaseState",
    "CaseStatus",
    "StopRule",
]

#: ``kind`` of a case record (kept beside its schema: readers of older releases look for it).
CASE_KIND = "aerotail-cfd-case"
#: ``kind`` of a batch record.
BATCH_KIND = "aerotail-cfd-batch"

CASE_SCHEMA = Schema("aerotail-cfd-case", 1, untagged_is_v1=True)
STATUS_SCHEMA = Schema("aerotail-cfd-status", 1, untagged_is_v1=True)
BATCH_SCHEMA = Schema("aerotail-cfd-batch", 1, untagged_is_v1=True)
MESH_STUDY_SCHEMA = Schema("aerotail-cfd-mesh-study", 1)
#: ``kind`` and schema of a rotor case (:mod:`cfd_cases.rotor`, :mod:`cfd_cases.couette`).
ROTOR_KIND = "aerotail-cfd-rotor-case"
ROTOR_SCHEMA = Schema(ROTOR_KIND, 1)

#: File names of the records in a case folder.
CASE_FILE = "case.json"
STATUS_FILE = "status.json"
#: The record of a mesh study, in the folder of its finest case
#: (:func:`cfd_cases.mesh_study.run_mesh_study`).
MESH_STUDY_FILE = "mesh_study.json"

#: Iterations a status may record.
ITERATIONS_RANGE = (0, 10_000_000)


class CaseState(StrEnum):
    """Where a case is: its ``status.json`` ``state``."""

    PENDING = "pending"
    RUNNING = "running"
    CONVERGED = "converged"
    NOT_CONVERGED = "not_converged"
    FAILED = "failed"

    @property
    def finished(self) -> bool:
        """The run ended with a result (the stopping rule or the iteration cap)."""
        return self in (CaseState.CONVERGED, CaseState.NOT_CONVERGED)


class StopRule(StrEnum):
    """What ended a finished run: its ``status.json`` ``stop_rule``.

    ``cd_settled``: the C_d window statistic of :mod:`cfd_cases.stopping` was
    met (the runner stopped the solver, or the last window met it at the cap);
    ``residual_control``: the steady solver reached its residual targets;
    ``iteration_cap``: the cap came first and the last window does not meet
    the rule; ``solver_end``: the solver ended before the cap for none of
    these reasons (a hand-edited ``controlDict``, say).
    """

    CD_SETTLED = "cd_settled"
    RESIDUAL_CONTROL = "residual_control"
    ITERATION_CAP = "iteration_cap"
    SOLVER_END = "solver_end"


def _read_object(path: Path, schema: Schema, field: str) -> tuple[dict, Fields]:
    """The JSON object of a record file and its checker, refusing another schema.

    A record without ``schema`` reads as version 1 (see the module notes and
    :attr:`geomtools.records.Schema.untagged_is_v1`).
    """
    return read_record(path, schema, field), Fields(path, field)


def _case_folders(value, key: str, check: Fields) -> tuple[str, ...]:
    if not isinstance(value, list) or not all(isinstance(c, str) and c for c in value):
        check.fail(f"'{key}' must be a list of case folders, got {shown(value)}")
    return tuple(value)


# ---------------------------------------------------------------------------
# case.json


@dataclass(frozen=True)
class CaseRecord:
    """What a case folder's ``case.json`` says about the case.

    Attributes
    ----------
    folder : Path
        The case folder.
    name, preset : str
        Case name and the mesh preset it came from.
    frontal_area_m2, ref_length_m, speed_m_per_s : float
        Reference area and length of C_d, inlet speed.
    n_procs : int
        Cores of the solver run.
    mesh : MeshPreset
        Mesh and stopping settings.
    flow_direction : tuple of 3 float
        The drag direction (non-zero).
    inputs : dict
        The ``inputs`` object as recorded (what a case's result depends on).
    design : dict or None
        The design record the body came from.
    tunnel : dict or None
        The tunnel's box, cell counts and wake box, as recorded.
    """

    folder: Path
    name: str
    frontal_area_m2: float
    ref_length_m: float
    speed_m_per_s: float
    preset: str
    n_procs: int
    mesh: MeshPreset
    flow_direction: tuple[float, float, float]
    inputs: dict
    design: dict | None
    tunnel: dict | None

    @classmethod
    def from_record(cls, case_dir) -> CaseRecord:
        """The checked ``case.json`` of a case folder.

        Checked are the fields the runner, the read-back, a mesh study and a
        batch use: ``kind``; ``inputs`` with ``name``, ``frontal_area_m2``,
        ``ref_length_m``, ``speed_m_per_s``, ``preset``, ``n_procs`` and
        ``mesh`` (a valid :class:`~cfd_cases.spec.MeshPreset`);
        ``flow_direction``; ``design`` and ``tunnel`` (objects or null).

        Raises
        ------
        RecordFileError
            On field ``case``, naming ``case.json`` and the fault.
        """
        folder = Path(case_dir)
        record, check = _read_object(folder / CASE_FILE, CASE_SCHEMA, "case")
        if record.get("kind") != CASE_KIND:
            check.fail(f"is not an aerotail case record ('kind' is {shown(record.get('kind'))}, not "
                       f"\"{CASE_KIND}\")", fault=RecordFault.SCHEMA, key="kind", expected=CASE_KIND,
                       got=record.get("kind"))
        inputs = check.mapping(check.entry(record, "inputs"), "inputs")
        name = check.text(check.entry(inputs, "name", "inputs"), "inputs.name")
        if not is_case_name(name):
            check.fail(f"'inputs.name' {shown(name)} may hold only letters, digits and ._-")
        sizes = {key: check.number(check.entry(inputs, key, "inputs"), f"inputs.{key}", positive=True)
                 for key in ("frontal_area_m2", "ref_length_m", "speed_m_per_s")}
        preset = _preset(check, inputs, PRESETS)
        n_procs = check.whole(check.entry(inputs, "n_procs", "inputs"), "inputs.n_procs", *N_PROCS_RANGE)
        mesh = _mesh(check.mapping(check.entry(inputs, "mesh", "inputs"), "inputs.mesh"), check)
        direction = check.entry(record, "flow_direction")
        if not (isinstance(direction, list) and len(direction) == 3
                and all(isinstance(x, numbers.Real) and not isinstance(x, bool) and math.isfinite(x)
                        for x in direction)
                and abs(math.hypot(*direction) - 1.0) <= 1e-9):
            # The writer records the unit vector along the tunnel's axis; a
            # vector of another length (1e-300 underflows) is an edited record.
            check.invalid("flow_direction", "a unit vector of three numbers", direction)
        design, tunnel = record.get("design"), record.get("tunnel")
        for key, value in (("design", design), ("tunnel", tunnel)):
            if value is not None:
                check.mapping(value, key)
        return cls(folder=folder, name=name, preset=preset, n_procs=n_procs, mesh=mesh,
                   flow_direction=tuple(float(x) for x in direction), inputs=inputs, design=design,
                   tunnel=tunnel, **sizes)

    def spec(self) -> CfdCaseSpec:
        """The case's specification, as :func:`~cfd_cases.writer.write_case` took it."""
        return CfdCaseSpec(name=self.name, frontal_area_m2=self.frontal_area_m2, ref_length_m=self.ref_length_m,
                           speed_m_per_s=self.speed_m_per_s, mesh=self.mesh, preset_name=self.preset,
                           n_procs=self.n_procs, design=self.design)


@dataclass(frozen=True)
class RotorRecord:
    """What a rotor case's ``case.json`` says (:mod:`cfd_cases.rotor`).

    Attributes
    ----------
    folder : Path
    name, preset : str
    n_procs : int
    mesh : MeshPreset
        Its stopping settings apply to the torque.
    inputs : dict
    design : dict or None
    axis : tuple of 3 float
        Unit vector of the spin axis (through ``origin_m``).
    origin_m : tuple of 3 float
    omega_rad_per_s : float
        Non-zero; right-handed about ``axis``.
    rho_kg_per_m3 : float
        Density of the air the case ran in (``inputs.rho_kg_per_m3``): the
        solver is kinematic and its forces are this times its own.
    tip_radius_m : float
    parts : dict
        Part name: its ``forces`` object name.
    steps : list of (name, command)
        As written (serial or on the case's ``n_procs``).
    rotor : dict
        The whole ``rotor`` object.
    """

    folder: Path
    name: str
    preset: str
    n_procs: int
    mesh: MeshPreset
    inputs: dict
    design: dict | None
    axis: tuple[float, float, float]
    origin_m: tuple[float, float, float]
    omega_rad_per_s: float
    rho_kg_per_m3: float
    tip_radius_m: float
    parts: dict
    steps: list
    rotor: dict

    @classmethod
    def from_record(cls, case_dir) -> RotorRecord:
        """The checked ``case.json`` of a rotor case.

        Raises
        ------
        RecordFileError
            On field ``case``, naming ``case.json`` and the fault.
        """
        folder = Path(case_dir)
        record, check = _read_object(folder / CASE_FILE, ROTOR_SCHEMA, "case")
        if record.get("kind") != ROTOR_KIND:
            check.fail(f"is not an aerotail rotor case record ('kind' is {shown(record.get('kind'))})")
        inputs = check.mapping(check.entry(record, "inputs"), "inputs")
        name = check.text(check.entry(inputs, "name", "inputs"), "inputs.name")
        if not is_case_name(name):
            check.fail(f"'inputs.name' {shown(name)} may hold only letters, digits and ._-")
        # A Taylor-Couette check case (cfd_cases.couette) names its own mesh.
        preset = _preset(check, inputs, (*PRESETS, COUETTE_PRESET) if "couette" in inputs else PRESETS)
        n_procs = check.whole(check.entry(inputs, "n_procs", "inputs"), "inputs.n_procs", *N_PROCS_RANGE)
        mesh = _mesh(check.mapping(check.entry(inputs, "mesh", "inputs"), "inputs.mesh"), check)
        rho = check.number(check.entry(inputs, "rho_kg_per_m3", "inputs"), "inputs.rho_kg_per_m3", positive=True)
        rotor = check.mapping(check.entry(record, "rotor"), "rotor")
        vectors = {}
        for key in ("axis", "origin_m"):
            value = check.entry(rotor, key, "rotor")
            if not (isinstance(value, list) and len(value) == 3
                    and all(isinstance(x, numbers.Real) and not isinstance(x, bool) and math.isfinite(x)
                            for x in value)):
                check.invalid(f"rotor.{key}", "a list of three numbers", value)
            vectors[key] = tuple(float(x) for x in value)
        if abs(math.hypot(*vectors["axis"]) - 1.0) > 1e-9:
            check.invalid("rotor.axis", "a unit vector", list(vectors["axis"]))
        omega = check.number(check.entry(rotor, "omega_rad_per_s", "rotor"), "rotor.omega_rad_per_s")
        if omega == 0:
            check.fail("'rotor.omega_rad_per_s' must not be 0")
        tip = check.number(check.entry(rotor, "tip_radius_m", "rotor"), "rotor.tip_radius_m", positive=True)
        centres = rotor.get("di_centres_m", [])
        if not (isinstance(centres, list) and all(
                isinstance(c, list) and len(c) == 3
                and all(isinstance(x, numbers.Real) and not isinstance(x, bool) and math.isfinite(x) for x in c)
                for c in centres)):
            check.invalid("rotor.di_centres_m", "a list of points [x, y, z] of finite numbers", centres)
        parts = check.mapping(check.entry(rotor, "parts", "rotor"), "rotor.parts")
        names = {}
        for part, entry in parts.items():
            entry = check.mapping(entry, f"rotor.parts.{part}")
            names[part] = check.text(check.entry(entry, "forces", f"rotor.parts.{part}"),
                                     f"rotor.parts.{part}.forces")
        steps = check.entry(record, "steps")
        if not (isinstance(steps, list) and steps and all(
                isinstance(s, list) and len(s) == 2 and isinstance(s[0], str)
                and isinstance(s[1], list) and all(isinstance(w, str) for w in s[1]) for s in steps)):
            check.invalid("steps", "a list of [name, [command...]] pairs", steps)
        design = record.get("design")
        if design is not None:
            check.mapping(design, "design")
        return cls(folder=folder, name=name, preset=preset, n_procs=n_procs, mesh=mesh, inputs=inputs,
                   design=design, axis=vectors["axis"], origin_m=vectors["origin_m"], omega_rad_per_s=omega,
                   rho_kg_per_m3=rho, tip_radius_m=tip, parts=names, steps=[(s[0], list(s[1])) for s in steps], rotor=rotor)


def read_case_record(case_dir) -> CaseRecord | RotorRecord:
    """The record of a case folder, a tunnel case's or a rotor case's by its ``kind``.

    Raises
    ------
    RecordFileError
        As :meth:`CaseRecord.from_record` and :meth:`RotorRecord.from_record`.
    """
    folder = Path(case_dir)
    try:
        kind = read_json(folder / CASE_FILE, "case").get("kind")
    except AttributeError:
        kind = None
    if kind == ROTOR_KIND:
        return RotorRecord.from_record(folder)
    return CaseRecord.from_record(folder)


def di_placement(record: RotorRecord) -> tuple[float | None, int | None]:
    """Mean distance of a rotor case's DI centres from its spin axis, m, and
    their count (None, None without any)."""
    centres = record.rotor.get("di_centres_m") or []
    if not isinstance(centres, list) or not centres:
        return None, None
    axis = np.asarray(record.axis, float)
    points = np.asarray(centres, float) - np.asarray(record.origin_m, float)
    radial = points - np.outer(points @ axis, axis)
    return float(np.mean(np.linalg.norm(radial, axis=1))), len(centres)


#: The ``preset`` a Taylor-Couette case records (:mod:`cfd_cases.couette`).
COUETTE_PRESET = "couette"


def _preset(check: Fields, inputs: dict, known) -> str:
    """``inputs.preset`` if it is one of ``known``: a case of another preset has
    no measured uncertainty band (``PRESET_CD_UNCERTAINTY``,
    ``PRESET_TORQUE_UNCERTAINTY``), and aerotail writes no such case."""
    preset = check.text(check.entry(inputs, "preset", "inputs"), "inputs.preset")
    if preset not in known:
        check.fail(f"'inputs.preset' is {shown(preset)}, no preset aerotail writes ({', '.join(known)}): "
                   "its mesh and its uncertainty band are unknown")
    return preset


def _mesh(mesh: dict, check: Fields) -> MeshPreset:
    """``inputs.mesh`` as a :class:`MeshPreset`, every setting known and the required ones there."""
    known = {item.name for item in fields(MeshPreset)}
    unknown = sorted(set(mesh) - known)
    if unknown:
        check.fail(f"'inputs.mesh' holds unknown setting(s) {', '.join(unknown)}")
    missing = sorted(name for name in ("base_cells_per_length", "surface_level", "wake_level") if name not in mesh)
    if missing:
        check.fail(f"'inputs.mesh' lacks {', '.join(missing)}")
    try:
        return MeshPreset(**mesh)
    except InvalidDesign as exc:
        check.fail(f"'inputs.mesh': {exc}", fault=RecordFault.SETTING, key=f"inputs.mesh.{exc.field}",
                   expected=str(exc), got=mesh.get(exc.field))


# ---------------------------------------------------------------------------
# status.json


@dataclass(frozen=True)
class CaseStatus:
    """A case's ``status.json``: its state and, as far as known, how it got there.

    Attributes
    ----------
    state : CaseState
    step : str or None
        The step running, or the one that failed.
    reason : str or None
        Why the case failed, or why it did not converge.
    log : str or None
        The failed step's log, relative to the case folder.
    iterations : int or None
        Solver iterations (time steps) of a finished case.
    stop_rule : StopRule or None
        What ended a finished run.
    stop_iteration : int or None
        The iteration at which the C_d rule was met, or of the last window
        judged (None when no window was judged).
    stop_window : dict or None
        The rule's figures there (:meth:`cfd_cases.stopping.RuleVerdict.to_record`:
        the latest window's ``window``, ``tolerance``, ``mean_cd``, ``drift``,
        ``spread``, ``drift_bound`` and ``settled``; ``hold``, the windows in a
        row the rule needs, ``held``, those that met it, and ``met``).
    residuals : dict or None
        Field (``Ux``, ``p``, ``k``...) to its latest initial residual where
        the run ended (at the rule's stop, or its last iteration); None for a
        residual that is not a number.
    residual_ceiling : float or None
        The largest of those residuals the stopping rule accepts.
    n_procs : int or None
        Cores the run used.
    ranks_reason : str or None
        Why the solver ran on ``n_procs`` cores (:func:`cfd_cases.ranks.solver_ranks`).
    inputs_sha256 : str or None
        :func:`cfd_cases.runner.inputs_hash` of the inputs the run started from.
    openfoam_version : str or None
    started : float or None
        Start of the run, seconds since the epoch.
    wall_time_s, openfoam_time_s : float or None
        Seconds the run took, in all and in OpenFOAM's utilities.
    step_seconds : dict or None
        Seconds of each step run.
    plot : str or None
        The convergence plot, relative to the case folder.
    slurm : dict or None
        The Slurm task that ran the case (``task``, ``node``, ``signal``).
    """

    state: CaseState
    step: str | None = None
    reason: str | None = None
    log: str | None = None
    iterations: int | None = None
    stop_rule: StopRule | None = None
    stop_iteration: int | None = None
    stop_window: dict | None = None
    residuals: dict | None = None
    residual_ceiling: float | None = None
    n_procs: int | None = None
    ranks_reason: str | None = None
    inputs_sha256: str | None = None
    openfoam_version: str | None = None
    started: float | None = None
    wall_time_s: float | None = None
    openfoam_time_s: float | None = None
    step_seconds: dict | None = None
    plot: str | None = None
    slurm: dict | None = None

    @classmethod
    def from_record(cls, case_dir) -> CaseStatus:
        """The checked ``status.json`` of a case; ``pending`` without one.

        Raises
        ------
        RecordFileError
            On field ``case``, naming ``status.json`` and the fault: a state
            other than those of :class:`CaseState`, or a field of the wrong type.
        """
        path = Path(case_dir) / STATUS_FILE
        if not path.exists():
            return cls(CaseState.PENDING)
        status, check = _read_object(path, STATUS_SCHEMA, "case")
        state = CaseState(check.choice(check.entry(status, "state"), "state", CaseState))
        texts = {key: check.text(status.get(key), key, optional=True, nonempty=False)
                 for key in ("step", "reason", "inputs_sha256", "openfoam_version", "plot",
                              "ranks_reason")}
        times = {key: check.number(status.get(key), key, optional=True, nonnegative=True)
                 for key in ("wall_time_s", "openfoam_time_s", "started")}
        objects = {key: None if status.get(key) is None else dict(check.mapping(status[key], key))
                   for key in ("step_seconds", "slurm", "stop_window")}
        rule = status.get("stop_rule")
        residuals = None if status.get("residuals") is None else {
            str(name): check.number(value, f"residuals.{name}", optional=True, nonnegative=True)
            for name, value in check.mapping(status["residuals"], "residuals").items()}
        return cls(state=state, residuals=residuals,
                   residual_ceiling=check.number(status.get("residual_ceiling"), "residual_ceiling", optional=True,
                                                 positive=True), log=check.file_name(status.get("log"), "log"),
                   iterations=check.whole(status.get("iterations"), "iterations", *ITERATIONS_RANGE, optional=True),
                   stop_rule=None if rule is None else StopRule(check.choice(rule, "stop_rule", StopRule)),
                   stop_iteration=check.whole(status.get("stop_iteration"), "stop_iteration", *ITERATIONS_RANGE,
                                              optional=True),
                   n_procs=check.whole(status.get("n_procs"), "n_procs", *N_PROCS_RANGE, optional=True),
                   **texts, **times, **objects)

    def to_record(self) -> dict:
        """The status as ``status.json`` holds it (every key, null where unknown)."""
        return {item.name: getattr(self, item.name) for item in fields(self)}

    def write(self, case_dir) -> None:
        """Write the status as the case's ``status.json``, atomically."""
        write_record(Path(case_dir) / STATUS_FILE, STATUS_SCHEMA, self.to_record())


# ---------------------------------------------------------------------------
# batch.json


@dataclass(frozen=True)
class BatchRecord:
    """A batch's ``batch.json``: its cases and every submission.

    Attributes
    ----------
    cases : tuple of str
        The case folders, in the order they were added.
    submissions : tuple of dict
        Each submission: ``job_id``, ``cases`` (array task ``i`` runs the
        ``i``-th), ``log_pattern`` (``%A`` the job, ``%a`` the task), and what
        was submitted (``submitted``, ``script``, ``options``, ``run_command``).
    scheduler : str
    """

    cases: tuple[str, ...] = ()
    submissions: tuple[dict, ...] = ()
    scheduler: str = "slurm"

    @classmethod
    def from_record(cls, path) -> BatchRecord:
        """The checked ``batch.json`` at ``path``.

        Raises
        ------
        RecordFileError
            On field ``batch_dir``, naming ``batch.json`` and the fault.
        """
        path = Path(path)
        record, check = _read_object(path, BATCH_SCHEMA, "batch_dir")
        if record.get("kind") != BATCH_KIND:
            check.fail(f"is not an aerotail batch record ('kind' is {shown(record.get('kind'))}, not "
                       f"\"{BATCH_KIND}\")")
        cases = _case_folders(check.entry(record, "cases"), "cases", check)
        submissions = check.entry(record, "submissions")
        if not isinstance(submissions, list):
            check.fail(f"'submissions' must be a list, got {shown(submissions)}")
        for index, sub in enumerate(submissions):
            where = f"submissions[{index}]"
            check.mapping(sub, where)
            job = check.entry(sub, "job_id", where)
            if isinstance(job, bool) or not (isinstance(job, int) or (isinstance(job, str) and job.isdigit())):
                check.fail(f"'{where}.job_id' must be a Slurm job id (digits), got {shown(job)}")
            _case_folders(check.entry(sub, "cases", where), f"{where}.cases", check)
            check.file_name(check.entry(sub, "log_pattern", where), f"{where}.log_pattern", optional=False)
        scheduler = check.text(record.get("scheduler", "slurm"), "scheduler")
        return cls(cases=cases, submissions=tuple(submissions), scheduler=scheduler)

    def to_record(self) -> dict:
        """The batch as ``batch.json`` holds it."""
        return {"kind": BATCH_KIND, "scheduler": self.scheduler, "cases": list(self.cases),
                "submissions": list(self.submissions)}

    def write(self, path) -> None:
        """Write the batch as ``batch.json`` at ``path``, atomically."""
        write_record(path, BATCH_SCHEMA, self.to_record())

    def latest_tasks(self) -> dict[str, tuple[str, int, str]]:
        """Case folder -> (job id, array index, log file) of its latest submission."""
        latest = {}
        for sub in self.submissions:
            job = str(sub["job_id"])
            for index, case in enumerate(sub["cases"]):
                latest[case] = (job, index, sub["log_pattern"].replace("%A", job).replace("%a", str(index)))
        return latest
