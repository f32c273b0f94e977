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
from dataclasses import asdict
from pathlib import Path

from aerotail.stages.common import Outcome, StudyProgress, stage_current, write_stamp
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
from geomtools.errors import AerotailError, MissingComponent
from geomtools.records import file_digest, json_digest

__all__ = ["TAIL_CASES", "cfd_stage"]

#: The folder of the tail cases, beside ``cases/``.
TAIL_CASES = "tail-cases"

#: ``[cfd] mode`` -> (uniform cases, tail cases).
_KINDS = {"uniform": (True, False), "tail": (False, True), "both": (True, True)}


def cfd_stage(spec, designs: list[dict], out: Path, progress: StudyProgress) -> dict:
    """Write and run the cases of every built design; the study's ``cfd`` section.

    ``cases`` lists the uniform-flow cases, ``tail_cases`` (with ``mode``
    ``"tail"`` or ``"both"``) the tail cases.
    """
    uniform, tails = _KINDS[spec.cfd.mode]
    section = {"enabled": spec.cfd.run, "preset": spec.cfd.preset, "mode": spec.cfd.mode, "cases": []}
    if tails:
        section["tail_cases"] = []
    if not spec.cfd.run:
        section.update(available=None, note="CFD switched off in the study ([cfd] run = false)")
        return section
    built = [row for row in designs if row["status"] != Outcome.FAILED]
    section["executor"] = spec.cfd.executor
    if spec.cfd.executor == "slurm":
        return _slurm_cfd_stage(spec, built, out, section, progress, uniform, tails)
    available, note = openfoam_available()
    section.update(available=available, note=note)
    if not available:
        return section
    if uniform:
        progress.stage("running CFD cases", len(built))
        for row in built:
            name = row["name"]
            case = out / "cases" / name
            entry = {"design": name, "case": f"cases/{name}", "status": Outcome.FAILED, "cd": None,
                     "convergence_plot": None}
            try:
                _write_study_case(spec, row, case)
                run_case(case, on_progress=_told(progress, name))
                entry = _case_entry(name, case, out)
            except (AerotailError, OSError) as exc:
                entry.update(status=Outcome.FAILED, reason=f"{type(exc).__name__}: {exc}")
            section["cases"].append(entry)
            progress.step(summary_line(entry, f"case {entry['design']}"))
    if tails:
        progress.stage("running tail cases", len(built))
        for row in built:
            name = row["name"]
            case = out / TAIL_CASES / name
            entry = _failed_tail_entry(name)
            try:
                _write_study_tail(spec, row, case)
                run_case(case, on_progress=_told(progress, f"{name} (tail)"))
                entry = _tail_entry(name, case, out, progress)
            except (AerotailError, OSError) as exc:
                entry.update(reason=f"{type(exc).__name__}: {exc}")
            section["tail_cases"].append(entry)
            progress.step(summary_line(entry, f"tail case {entry['design']}"))
    return section


def _told(progress: StudyProgress, label: str):
    """The runner's progress, as the study's detail line."""
    def told(step, iteration, total):
        progress.detail(f"{label}: {step}" + (f" {iteration}/{total}" if iteration is not None else ""))
    return told


def _write_study_case(spec, row: dict, case: Path) -> None:
    """Write (or keep, when its inputs are unchanged) the CFD case of a built design."""
    name = row["name"]
    design = row["_record"]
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


def _case_entry(name: str, case: Path, out: Path) -> dict:
    """The study's record of one case, from its own files."""
    result = case_result(case)
    entry = {"design": name, "case": f"cases/{name}", "status": result["status"],
             "cd": result.get("cd"), "cd_window_std": result.get("cd_window_std"),
             "cd_uncertainty": result.get("cd_uncertainty"),
             "cd_uncertainty_source": result.get("cd_uncertainty_source"),
             "iterations": result.get("iterations"), "cells": result.get("cells"),
             "y_plus": result.get("y_plus"), "wall_time_s": result.get("wall_time_s"), "convergence_plot": None}
    if result["status"] == CaseState.FAILED:
        entry["reason"] = result.get("reason")
        if result.get("log"):
            entry["log"] = os.path.relpath(result["log"], out)
    plot = case / "plots" / "convergence.png"
    if plot.is_file():
        entry["convergence_plot"] = f"cases/{name}/plots/convergence.png"
    return entry


def _write_study_tail(spec, row: dict, case: Path) -> None:
    """Write (or keep, when its inputs are unchanged) the tail case of a built design."""
    design = row["_record"]
    mesh = make_preset(spec.cfd.preset, **dict(spec.cfd.settings))
    options = {"name": row["name"], "omega_rad_per_s": spec.operating.omega_rad_per_s, "mesh": mesh,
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


def _failed_tail_entry(name: str) -> dict:
    return {"design": name, "case": f"{TAIL_CASES}/{name}", "status": Outcome.FAILED, "torque_Nm": None,
            "convergence_plot": None, "pictures": []}


def _pictures(case: Path, progress: StudyProgress | None) -> tuple[list[Path], str | None]:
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
        return rotor_pictures(case), None
    except (AerotailError, OSError) as exc:
        return [p for p in wanted if p.is_file()], f"the velocity slices cannot be drawn: {exc}"


def _tail_entry(name: str, case: Path, out: Path, progress: StudyProgress | None = None) -> dict:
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
    if result["status"] == CaseState.FAILED:
        entry["reason"] = result.get("reason")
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


def _submit(folder: Path, cases: list[Path], spec, section: dict, key: str, what: str) -> None:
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
        entry["status"] = Outcome.SUBMITTED if entry["status"] == CaseState.PENDING else CaseState.RUNNING
        entry["reason"] = "on Slurm; run the study again when the batch has finished"
    return entry


def _slurm_cfd_stage(spec, built: list[dict], out: Path, section: dict, progress: StudyProgress,
                     uniform: bool = True, tails: bool = False) -> dict:
    """Write every case and hand the unfinished ones to Slurm, one job array
    per kind (``cases/`` and ``tail-cases/`` are the batch folders).

    Nothing waits for the cluster: cases still queued or running are
    recorded as such (not ranked), and the next run of the study reads back
    what has finished and submits only what has not.
    """
    section.update(available=None, note="CFD cases submitted to Slurm")
    cases, tail_cases = [], []
    for row in built if uniform else []:
        case = out / "cases" / row["name"]
        try:
            _write_study_case(spec, row, case)
            cases.append((row["name"], case))
        except (AerotailError, OSError) as exc:
            section["cases"].append({"design": row["name"], "case": f"cases/{row['name']}",
                                     "status": Outcome.FAILED, "cd": None, "convergence_plot": None,
                                     "reason": f"{type(exc).__name__}: {exc}"})
    for row in built if tails else []:
        case = out / TAIL_CASES / row["name"]
        try:
            _write_study_tail(spec, row, case)
            tail_cases.append((row["name"], case))
        except (AerotailError, OSError) as exc:
            section["tail_cases"].append({**_failed_tail_entry(row["name"]),
                                          "reason": f"{type(exc).__name__}: {exc}"})
    if cases:
        _submit(out / "cases", [case for _, case in cases], spec, section, "slurm", "CFD cases")
    if tail_cases:
        _submit(out / TAIL_CASES, [case for _, case in tail_cases], spec, section, "tail_slurm", "tail cases")
    for name, case in cases:
        entry = _on_slurm(_case_entry(name, case, out))
        section["cases"].append(entry)
        progress.step(summary_line(entry, f"case {entry['design']}"))
    for name, case in tail_cases:
        try:
            entry = _on_slurm(_tail_entry(name, case, out, progress))
        except (AerotailError, OSError) as exc:
            entry = {**_failed_tail_entry(name), "reason": f"{type(exc).__name__}: {exc}"}
        section["tail_cases"].append(entry)
        progress.step(summary_line(entry, f"tail case {entry['design']}"))
    return section
