"""The CFD stage: per built design, a uniform-flow case in ``cases/NAME/``
and/or a case of its tail spinning in still air in ``tail-cases/NAME/``
(``[cfd] mode``), run here or on Slurm.

A tail case is written by :func:`cfd_cases.rotor.write_tail_case` (the
design's ``rotor.stl``, split into its DIs and its rod and hub) at the
study's ``[operating] omega`` with the study's preset and settings, and run
by :func:`cfd_cases.runner.run_case` as a uniform case is; when it has
finished, its two velocity slices (:func:`cfd_cases.pictures.rotor_pictures`)
are drawn into its ``plots/`` folder, and drawn again only when the case ran
again.  A case whose pictures cannot be drawn keeps its torque; its entry
says why in ``pictures_note``.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Mapping
from dataclasses import asdict, dataclass
from enum import StrEnum
from pathlib import Path

from aerotail.stages.common import StageInputs, StageProgress, StudyProgress, frozen, plain, stage_current, write_stamp
from aerotail.stages.designs import DesignRow, DesignsResult
from aerotail.study_spec import CfdMode, Executor, StudySpec
from cfd_cases.pictures import ACROSS_DI_PNG, ROTATION_PLANE_PNG, rotor_pictures
from cfd_cases.records import CaseState, RotorRecord, di_placement
from cfd_cases.rotor import write_tail_case
from cfd_cases.results import case_result, summary_line
from cfd_cases.rotor_results import rotor_result
from cfd_cases.runner import openfoam_available, run_case
from cfd_cases.slurm import BatchOptions, SlurmError, submit
from cfd_cases.spec import CfdCaseSpec
from cfd_cases.spec import preset as make_preset
from cfd_cases.writer import write_case
from geomtools.cores import CorePool, side_by_side
from geomtools.errors import AerotailError, MissingComponent
from geomtools.records import file_digest, json_digest

__all__ = ["TAIL_CASES", "CaseEntry", "CaseEntryStatus", "CfdStageResult", "cfd_stage"]

#: The folder of the tail cases, beside ``cases/``.
TAIL_CASES = "tail-cases"


class CaseEntryStatus(StrEnum):
    """Where a study's case is: the case's own state, or handed to Slurm."""

    CONVERGED = CaseState.CONVERGED.value
    NOT_CONVERGED = CaseState.NOT_CONVERGED.value
    FAILED = CaseState.FAILED.value
    RUNNING = CaseState.RUNNING.value
    PENDING = CaseState.PENDING.value
    #: Queued on Slurm, not started yet.
    SUBMITTED = "submitted"

    @property
    def finished(self) -> bool:
        return self in (CaseEntryStatus.CONVERGED, CaseEntryStatus.NOT_CONVERGED)

    @property
    def on_slurm(self) -> bool:
        return self in (CaseEntryStatus.SUBMITTED, CaseEntryStatus.RUNNING)


@dataclass(frozen=True)
class CaseEntry:
    """One case of the study (``cases/NAME`` or ``tail-cases/NAME``): its
    status and the figures read from its own files."""

    design: str
    case: str
    status: CaseEntryStatus
    values: Mapping

    def get(self, key: str, default=None):
        return self.values.get(key, default)

    @property
    def reason(self) -> str | None:
        return self.values.get("reason")

    def to_record(self) -> dict:
        return {"design": self.design, "case": self.case, "status": self.status, **plain(self.values)}

    @classmethod
    def from_record(cls, record: Mapping) -> "CaseEntry":
        values = {k: v for k, v in record.items() if k not in ("design", "case", "status")}
        return cls(record["design"], record["case"], CaseEntryStatus(str(record["status"])), frozen(values))

    def warning(self, tail: bool) -> str | None:
        """What the study says of this case, if anything."""
        kind = "tail case" if tail else "CFD case"
        if self.status == CaseEntryStatus.FAILED:
            gives = "gives no CFD torque" if tail else "is not ranked"
            return f"{kind} {self.design} failed and {gives}: {self.reason}"
        if self.status.on_slurm:
            gives = "gives no CFD torque" if tail else "not ranked"
            return (f"{kind} {self.design} is {self.status} on Slurm and {gives} yet: run the study again "
                    f"when the batch has finished")
        if self.status == CaseEntryStatus.NOT_CONVERGED:
            used = ("its torque is the mean of the last window" if tail else "its C_d is used, labelled as such")
            if self.reason:  # "stopped at the iteration cap of 600: ..."
                return f"{kind} {self.design} {self.reason}; {used}"
            return (f"{kind} {self.design} stopped at the iteration cap without meeting the "
                    + ("torque rule; " if tail else "C_d rule; ") + used)
        return None


@dataclass(frozen=True)
class CfdStageResult:
    """The study's ``cfd`` section: its settings, whether OpenFOAM (or Slurm)
    was there, and every case."""

    enabled: bool
    preset: str
    mode: CfdMode
    cases: tuple[CaseEntry, ...] = ()
    #: The tail cases; None when the mode asks for none.
    tail_cases: tuple[CaseEntry, ...] | None = None
    available: bool | None = None
    note: str | None = None
    #: Where the cases ran; None when the CFD is switched off.
    executor: Executor | None = None
    slurm: Mapping | None = None
    tail_slurm: Mapping | None = None

    def to_record(self) -> dict:
        record = {"enabled": self.enabled, "preset": self.preset, "mode": self.mode,
                  "cases": [c.to_record() for c in self.cases]}
        if self.tail_cases is not None:
            record["tail_cases"] = [c.to_record() for c in self.tail_cases]
        if self.executor is not None:
            record["executor"] = self.executor
        record.update(available=self.available, note=self.note)
        for key in ("slurm", "tail_slurm"):
            if getattr(self, key) is not None:
                record[key] = plain(getattr(self, key))
        return record

    @classmethod
    def from_record(cls, record: Mapping) -> "CfdStageResult":
        tails = record.get("tail_cases")
        executor = record.get("executor")
        return cls(enabled=bool(record.get("enabled")), preset=record.get("preset"),
                   mode=CfdMode(record.get("mode", CfdMode.UNIFORM)),
                   cases=tuple(CaseEntry.from_record(c) for c in record.get("cases", [])),
                   tail_cases=None if tails is None else tuple(CaseEntry.from_record(c) for c in tails),
                   available=record.get("available"), note=record.get("note"),
                   executor=None if executor is None else Executor(executor),
                   slurm=None if record.get("slurm") is None else frozen(record["slurm"]),
                   tail_slurm=None if record.get("tail_slurm") is None else frozen(record["tail_slurm"]))

    def warnings(self) -> list[str]:
        out = []
        if self.enabled and not self.available:
            out.append(f"{self.note}: the ranking uses supplied or catalogue C_d values, labelled as such")
        out += [w for w in (c.warning(tail=False) for c in self.cases) if w]
        for case in self.tail_cases or ():
            if case.warning(tail=True):
                out.append(case.warning(tail=True))
            if case.get("pictures_note"):
                out.append(f"tail case {case.design}: {case.get('pictures_note')}")
        return out


def cfd_stage(inputs: StageInputs, designs: DesignsResult) -> CfdStageResult:
    """Write and run the cases of every built design; the study's ``cfd`` section.

    ``cases`` lists the uniform-flow cases, ``tail_cases`` (with ``mode``
    ``"tail"`` or ``"both"``) the tail cases.
    """
    return CfdStageResult.from_record(_cfd_section(inputs.spec, designs.built, inputs.out, inputs.progress,
                                                   inputs.cores))


def _cfd_section(spec: StudySpec, built: tuple[DesignRow, ...], out: Path, progress: StudyProgress,
                 cores: CorePool) -> dict:
    """The ``cfd`` section as plain data, the cases written and run on the way."""
    uniform, tails = spec.cfd.mode.uniform, spec.cfd.mode.tails
    section = {"enabled": spec.cfd.run, "preset": spec.cfd.preset, "mode": spec.cfd.mode, "cases": []}
    if tails:
        section["tail_cases"] = []
    if not spec.cfd.run:
        section.update(available=None, note="CFD switched off in the study ([cfd] run = false)")
        return section
    section["executor"] = spec.cfd.executor
    if spec.cfd.executor == Executor.SLURM:
        return _slurm_cfd_stage(spec, built, out, section, progress)
    available, note = openfoam_available()
    section.update(available=available, note=note)
    if not available:
        return section
    jobs = ([(row, True) for row in built] if tails else []) + ([(row, False) for row in built] if uniform else [])
    bar = progress.stage("running CFD cases", len(jobs))
    # Tail cases first: they are the larger, and the last to start should be short.
    entries = side_by_side(jobs, lambda job: _run_study_case(spec, out, job[0], job[1], bar, cores),
                           workers=cores.cores, on_done=lambda job, entry: bar.step(
                               summary_line(entry, f"{'tail case' if job[1] else 'case'} {entry['design']}")))
    section["cases"] = [entry for (_, tail), entry in zip(jobs, entries) if not tail]
    if tails:
        section["tail_cases"] = [entry for (_, tail), entry in zip(jobs, entries) if tail]
    return section


def _run_study_case(spec: StudySpec, out: Path, row: DesignRow, tail: bool, bar: StageProgress,
                    cores: CorePool) -> dict:
    """Write (when stale) and run one case of the study; its entry."""
    name = row.name
    if tail:
        case, entry = out / TAIL_CASES / name, _failed_tail_entry(name)
    else:
        case, entry = out / "cases" / name, _failed_case_entry(name)
    try:
        (_write_study_tail if tail else _write_study_case)(spec, row, case)
        run_case(case, on_progress=_told(bar, f"{name} (tail)" if tail else name), pool=cores)
        entry = _tail_entry(name, case, out, bar) if tail else _case_entry(name, case, out)
    except (AerotailError, OSError) as exc:
        entry.update(status=CaseEntryStatus.FAILED, reason=f"{type(exc).__name__}: {exc}")
    return entry


def _told(progress: StageProgress, label: str):
    """The runner's progress, as the study's detail line."""
    def told(step, iteration, total):
        progress.detail(f"{label}: {step}" + (f" {iteration}/{total}" if iteration is not None else ""))
    return told


def _write_study_case(spec: StudySpec, row: DesignRow, case: Path) -> None:
    """Write (or keep, when its inputs are unchanged) the CFD case of a built design."""
    name = row.name
    design = row.record
    mesh = make_preset(spec.cfd.preset, **dict(spec.cfd.settings))
    case_spec = CfdCaseSpec(name=name, frontal_area_m2=design.reference_area_m2,
                            ref_length_m=design.reference_length_m,
                            speed_m_per_s=spec.operating.speed_m_per_s, mesh=mesh,
                            preset_name=spec.cfd.preset, n_procs=spec.cfd.n_procs, design=design.record)
    digest = json_digest({"case": case_spec.to_record(), "body": file_digest(design.body_path)})
    stamp = case / "study_inputs.json"
    if stage_current(stamp, digest) is None:
        write_case(case_spec, design.read_body(), case, overwrite=True)
        write_stamp(stamp, {"inputs_sha256": digest})


def _add_ending(entry: dict, result: dict) -> None:
    """Why a case failed or did not converge, and its latest residuals, into its study entry."""
    if result["status"] in (CaseState.FAILED, CaseState.NOT_CONVERGED):
        entry["reason"] = result.get("reason")
    if result.get("residuals") is not None:
        entry.update(residuals=result["residuals"], residual_ceiling=result.get("residual_ceiling"))


def _case_entry(name: str, case: Path, out: Path) -> dict:
    """The study's record of one case, from its own files."""
    result = case_result(case)
    entry = {"design": name, "case": f"cases/{name}", "status": result["status"],
             "cd": result.get("cd"), "cd_window_std": result.get("cd_window_std"),
             "cd_uncertainty": result.get("cd_uncertainty"),
             "cd_uncertainty_source": result.get("cd_uncertainty_source"),
             "iterations": result.get("iterations"), "cells": result.get("cells"),
             "y_plus": result.get("y_plus"), "wall_time_s": result.get("wall_time_s"), "convergence_plot": None}
    _add_ending(entry, result)
    if result["status"] == CaseState.FAILED:
        if result.get("log"):
            entry["log"] = os.path.relpath(result["log"], out)
    plot = case / "plots" / "convergence.png"
    if plot.is_file():
        entry["convergence_plot"] = f"cases/{name}/plots/convergence.png"
    return entry


def _write_study_tail(spec: StudySpec, row: DesignRow, case: Path) -> None:
    """Write (or keep, when its inputs are unchanged) the tail case of a built design."""
    design = row.record
    mesh = make_preset(spec.cfd.preset, **dict(spec.cfd.settings))
    options = {"name": row.name, "omega_rad_per_s": spec.operating.omega_rad_per_s, "mesh": mesh,
               "preset_name": spec.cfd.preset, "n_procs": spec.cfd.n_procs}
    files = design.record.get("files") if isinstance(design.record.get("files"), dict) else {}
    rotor = files.get("rotor") if isinstance(files.get("rotor"), dict) else {}
    stl = design.folder / str(rotor.get("file", ""))
    digest = json_digest({"tail": {**options, "mesh": asdict(mesh)}, "rotor": design.record.get("rotor"),
                          "design": design.record.get("inputs_sha256"),
                          "stl": file_digest(stl) if rotor.get("file") and stl.is_file() else None})
    stamp = case / "study_inputs.json"
    if stage_current(stamp, digest) is None:
        write_tail_case(design, options, case, overwrite=True)
        write_stamp(stamp, {"inputs_sha256": digest})


def _failed_case_entry(name: str) -> dict:
    """A uniform-flow case's study entry before (or without) a result."""
    return {"design": name, "case": f"cases/{name}", "status": CaseEntryStatus.FAILED, "cd": None,
            "convergence_plot": None}


def _failed_tail_entry(name: str) -> dict:
    """A tail case's study entry before (or without) a result."""
    return {"design": name, "case": f"{TAIL_CASES}/{name}", "status": CaseEntryStatus.FAILED, "torque_Nm": None,
            "convergence_plot": None, "pictures": []}


def _pictures(case: Path, progress: StageProgress | None) -> tuple[list[Path], str | None]:
    """The two velocity slices of a finished tail case, drawn when missing or
    older than its ``status.json``; with why they are not there when they
    cannot be drawn."""
    wanted = [case / "plots" / ROTATION_PLANE_PNG, case / "plots" / ACROSS_DI_PNG]
    status = case / "status.json"
    if all(p.is_file() and p.stat().st_mtime >= status.stat().st_mtime for p in wanted):
        return wanted, None
    if progress is not None:
        progress.detail(f"{case.name}: drawing the velocity slices")
    try:
        return rotor_pictures(case), None  # drawn one at a time (cfd_cases.pictures)
    except (AerotailError, OSError) as exc:
        return [p for p in wanted if p.is_file()], f"the velocity slices cannot be drawn: {exc}"


def _tail_entry(name: str, case: Path, out: Path, progress: StageProgress | None = None) -> dict:
    """The study's record of one tail case, from its own files; its pictures
    drawn when it has finished."""
    result = rotor_result(case)
    radius, count = di_placement(RotorRecord.from_record(case))
    rel = f"{TAIL_CASES}/{name}"
    entry = {"design": name, "case": rel, "status": result["status"], "preset": result.get("preset"),
             "omega_rad_per_s": result.get("omega_rad_per_s"), "di_radius_m": radius, "di_count": count,
             "torque_Nm": result.get("torque_Nm"), "torque_uncertainty_Nm": result.get("torque_uncertainty_Nm"),
             "torque_uncertainty_source": result.get("torque_uncertainty_source"),
             "torque_window_std_Nm": result.get("torque_window_std_Nm"), "power_W": result.get("power_W"),
             "parts": {part: value["torque_Nm"] for part, value in (result.get("parts") or {}).items()},
             "iterations": result.get("iterations"), "cells": result.get("cells"),
             "y_plus": result.get("y_plus"), "wall_time_s": result.get("wall_time_s"),
             "convergence_plot": None, "pictures": []}
    _add_ending(entry, result)
    if result["status"] == CaseState.FAILED:
        if result.get("log"):
            entry["log"] = os.path.relpath(result["log"], out)
    if (case / "plots" / "convergence.png").is_file():
        entry["convergence_plot"] = f"{rel}/plots/convergence.png"
    if result["status"] in (CaseState.CONVERGED, CaseState.NOT_CONVERGED):
        drawn, note = _pictures(case, progress)
        entry["pictures"] = [f"{rel}/plots/{p.name}" for p in drawn]
        if note:
            entry["pictures_note"] = note
    return entry


def _submit(folder: Path, cases: list[Path], spec: StudySpec, section: dict, key: str, what: str) -> None:
    """Hand ``cases`` to Slurm as one job array in the batch folder ``folder``."""
    options = BatchOptions(ntasks_per_case=spec.cfd.n_procs, max_parallel=spec.cfd.max_parallel,
                           time_limit_s=spec.cfd.time_limit_s, partition=spec.cfd.partition)
    command = [sys.executable, "-m", "aerotail.cli", "cfd", "run", "--np", str(spec.cfd.n_procs)]
    try:
        record = submit(folder, cases, options, command)
    except (SlurmError, MissingComponent) as exc:
        section.update(available=False, note=f"Slurm submission failed: {exc}")
        return
    section[key] = {"job_id": record["job_id"], "batch_dir": folder.name,
                    "submitted": [Path(c).name for c in record["submitted"]]}
    text = (f"{what} on Slurm (job {record['job_id']}, {len(record['submitted'])} submitted now)"
            if record["job_id"] else f"{what} on Slurm: none needed a run")
    if section.get("available") is not False:
        notes = [n for n in (section.get("note"), text) if n and n != "CFD cases submitted to Slurm"]
        section["note"] = "; ".join(notes)


def _on_slurm(entry: dict) -> dict:
    """An entry of a case not finished yet: queued (``submitted``) or running."""
    if entry["status"] in (CaseState.PENDING, CaseState.RUNNING):
        entry["status"] = (CaseEntryStatus.SUBMITTED if entry["status"] == CaseState.PENDING
                           else CaseEntryStatus.RUNNING)
        entry["reason"] = "on Slurm; run the study again when the batch has finished"
    return entry


def _slurm_cfd_stage(spec: StudySpec, built: tuple[DesignRow, ...], out: Path, section: dict,
                     progress: StudyProgress) -> dict:
    """Write every case and hand the unfinished ones to Slurm, one job array
    per kind (``cases/`` and ``tail-cases/`` are the batch folders).

    Nothing waits for the cluster: cases still queued or running are
    recorded as such (not ranked), and the next run of the study reads back
    what has finished and submits only what has not.
    """
    section.update(available=None, note="CFD cases submitted to Slurm")
    cases, tail_cases = [], []
    for row in built if spec.cfd.mode.uniform else []:
        case = out / "cases" / row.name
        try:
            _write_study_case(spec, row, case)
            cases.append((row.name, case))
        except (AerotailError, OSError) as exc:
            section["cases"].append({**_failed_case_entry(row.name), "reason": f"{type(exc).__name__}: {exc}"})
    for row in built if spec.cfd.mode.tails else []:
        case = out / TAIL_CASES / row.name
        try:
            _write_study_tail(spec, row, case)
            tail_cases.append((row.name, case))
        except (AerotailError, OSError) as exc:
            section["tail_cases"].append({**_failed_tail_entry(row.name),
                                          "reason": f"{type(exc).__name__}: {exc}"})
    if cases:
        _submit(out / "cases", [case for _, case in cases], spec, section, "slurm", "CFD cases")
    if tail_cases:
        _submit(out / TAIL_CASES, [case for _, case in tail_cases], spec, section, "tail_slurm", "tail cases")
    bar = progress.stage("CFD cases on Slurm", len(cases) + len(tail_cases))
    for name, case in cases:
        entry = _on_slurm(_case_entry(name, case, out))
        section["cases"].append(entry)
        bar.step(summary_line(entry, f"case {entry['design']}"))
    for name, case in tail_cases:
        try:
            entry = _on_slurm(_tail_entry(name, case, out, bar))
        except (AerotailError, OSError) as exc:
            entry = {**_failed_tail_entry(name), "reason": f"{type(exc).__name__}: {exc}"}
        section["tail_cases"].append(entry)
        bar.step(summary_line(entry, f"tail case {entry['design']}"))
    return section
