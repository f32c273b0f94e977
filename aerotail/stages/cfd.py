"""The CFD stage: a case per built design in ``cases/NAME/``, run here or on Slurm."""

from __future__ import annotations

import os
import sys
from pathlib import Path

from aerotail.stages.common import Outcome, StudyProgress, stage_current, write_stamp
from cfd_cases.results import case_result, summary_line
from cfd_cases.records import CaseState
from cfd_cases.runner import openfoam_available, run_case
from cfd_cases.slurm import BatchOptions, SlurmError, submit
from cfd_cases.spec import CfdCaseSpec
from cfd_cases.spec import preset as make_preset
from cfd_cases.writer import write_case
from geomtools.errors import AerotailError, MissingComponent
from geomtools.records import file_digest, json_digest

__all__ = ["cfd_stage"]


def cfd_stage(spec, designs: list[dict], out: Path, progress: StudyProgress) -> dict:
    """Write and run the case of every built design; the study's ``cfd`` section."""
    section = {"enabled": spec.cfd.run, "preset": spec.cfd.preset, "cases": []}
    if not spec.cfd.run:
        section.update(available=None, note="CFD switched off in the study ([cfd] run = false)")
        return section
    built = [row for row in designs if row["status"] != Outcome.FAILED]
    section["executor"] = spec.cfd.executor
    if spec.cfd.executor == "slurm":
        return _slurm_cfd_stage(spec, built, out, section, progress)
    available, note = openfoam_available()
    section.update(available=available, note=note)
    if not available:
        return section
    progress.stage("running CFD cases", len(built))
    for row in built:
        name = row["name"]
        case = out / "cases" / name
        entry = {"design": name, "case": f"cases/{name}", "status": Outcome.FAILED, "cd": None,
                 "convergence_plot": None}
        try:
            _write_study_case(spec, row, case)

            def told(step, iteration, total, name=name):
                if iteration is not None:
                    progress.detail(f"{name}: {step} {iteration}/{total}")
                else:
                    progress.detail(f"{name}: {step}")

            run_case(case, on_progress=told)
            entry = _case_entry(name, case, out)
        except (AerotailError, OSError) as exc:
            entry.update(status=Outcome.FAILED, reason=f"{type(exc).__name__}: {exc}")
        section["cases"].append(entry)
        progress.step(summary_line(entry, f"case {entry['design']}"))
    return section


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


def _slurm_cfd_stage(spec, built: list[dict], out: Path, section: dict,
                     progress: StudyProgress) -> dict:
    """Write every case and hand the unfinished ones to Slurm as one job array.

    Nothing waits for the cluster: cases still queued or running are
    recorded as such (not ranked), and the next run of the study reads back
    what has finished and submits only what has not.
    """
    section.update(available=None, note="CFD cases submitted to Slurm")
    cases = []
    for row in built:
        case = out / "cases" / row["name"]
        try:
            _write_study_case(spec, row, case)
            cases.append((row["name"], case))
        except (AerotailError, OSError) as exc:
            section["cases"].append({"design": row["name"], "case": f"cases/{row['name']}",
                                     "status": Outcome.FAILED, "cd": None, "convergence_plot": None,
                                     "reason": f"{type(exc).__name__}: {exc}"})
    if cases:
        options = BatchOptions(ntasks_per_case=spec.cfd.n_procs, max_parallel=spec.cfd.max_parallel,
                               time_limit_s=spec.cfd.time_limit_s, partition=spec.cfd.partition)
        command = [sys.executable, "-m", "aerotail.cli", "cfd", "run", "--np", str(spec.cfd.n_procs)]
        try:
            record = submit(out / "cases", [case for _, case in cases], options, command)
        except (SlurmError, MissingComponent) as exc:
            section.update(available=False, note=f"Slurm submission failed: {exc}")
            record = None
        if record is not None:
            section["slurm"] = {"job_id": record["job_id"], "batch_dir": "cases",
                                "submitted": [Path(c).name for c in record["submitted"]]}
            section["note"] = (f"CFD cases on Slurm (job {record['job_id']}, "
                               f"{len(record['submitted'])} submitted now)"
                               if record["job_id"] else "CFD cases on Slurm: none needed a run")
    for name, case in cases:
        entry = _case_entry(name, case, out)
        if entry["status"] in (CaseState.PENDING, CaseState.RUNNING):
            entry["status"] = Outcome.SUBMITTED if entry["status"] == CaseState.PENDING else CaseState.RUNNING
            entry["reason"] = "on Slurm; run the study again when the batch has finished"
        section["cases"].append(entry)
        progress.step(summary_line(entry, f"case {entry['design']}"))
    return section
