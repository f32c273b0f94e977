"""The study pipeline: chains the domain stages and decides what is stale.

A study (:mod:`aerotail.studyfile`) runs these stages into one folder:

1. frame optimisation of the study's limits (``frame_optimisation.json``);
2. every design's part set (``designs/NAME/``, its ``design.json`` last);
3. a CFD case per design, run when OpenFOAM is installed (``cases/NAME/``);
4. the ranking by the rotating-tail torque models (``ranking.csv``,
   ``ranking.json``, ``ranking.png``), on the CFD C_d or, where the CFD did
   not run, on supplied or catalogue C_d values labelled as such;
5. the gear pair and its checks (``gears/``);
6. the print parts and their slicer checks (``prints/manifest.json``);
7. ``study.json`` and the report (``report.html``, ``report.md``).

Every stage writes its records atomically and last, stamped with a content
hash of its inputs; a re-run redoes only what is missing or stale, so a study
killed at any moment (even SIGKILL) loses nothing finished and completes on
the next run.  A design, case or stage that fails is recorded with its
reason and log and left out of the ranking, never ranked silently.
"""

from __future__ import annotations

import hashlib
import json
import math
from dataclasses import dataclass
from pathlib import Path

from cfd_cases.results import summary_line
from drag_inducers.build import DESIGN_OUTPUT, DIDesign, build_di_set, write_di_set
from drag_inducers.films import FilmDesign
from drag_inducers.layout import ConnectionStyle
from drag_inducers.optimise import FrameLimits, FrameOptimisation, optimise_frames
from geomtools.errors import InfeasibleDesign
from geomtools.export import atomic_write_text, json_ready
from geomtools.outdir import OutputKind, claim_folder, remove_stale

#: The rig's limits (spec, drag_inducers section 3).
PUBLISHED_LIMITS = FrameLimits(frame_length_m=0.12, max_width_m=0.05, max_reach_m=0.05,
                               min_rim_m=0.002, max_ribs=8)

#: Rig operating point and measured torques of the two DIs, N m (section 7).
RIG_OMEGA_RAD_PER_S = 150.0
RIG_TAIL_RADIUS_M = 0.05
RIG_TORQUE_NM = {
    "a.1": 24.98e-3, "a.2": 29.82e-3, "b.1": 20.56e-3, "b.2": 23.02e-3, "c.1": 14.78e-3,
    "c.2": 15.46e-3, "d.1": 17.25e-3, "d.2": 17.93e-3, "e.1": 11.72e-3, "e.2": 12.49e-3,
}

#: Design letter -> (rib count, film, arch) of the rig designs.
RIG_FAMILIES = {
    "a": (2, "semi-cylinder", "short"),
    "b": (2, "semi-cylinder", "long"),
    "c": (3, "dome", "short"),
    "d": (4, "dome", "short"),
    "e": (5, "dome", "short"),
}


@dataclass(frozen=True)
class StudyDesign:
    name: str
    design: DIDesign


def rig_designs(optimisation: FrameOptimisation) -> list[StudyDesign]:
    """The ten rig designs from the optimal frame of each rib count."""
    frames = {c.n_ribs: c for c in optimisation.candidates if c.feasible}
    designs = []
    for letter, (n_ribs, film, arch) in RIG_FAMILIES.items():
        if n_ribs not in frames:
            raise ValueError(f"design {letter} needs a feasible frame with n = {n_ribs}")
        frame = frames[n_ribs].design()
        for style in (ConnectionStyle.BETWEEN_RIBS, ConnectionStyle.ALONG_RIB):
            designs.append(StudyDesign(f"{letter}.{int(style)}",
                                       DIDesign(frame=frame, film=FilmDesign(film, arch), style=style)))
    return designs


def inputs_hash(record: dict) -> str:
    """Content hash of a design's inputs, to tell whether its folder is stale."""
    text = json.dumps(record, sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()


def _is_current(folder: Path, digest: str) -> bool:
    record_path = folder / "design.json"
    if not record_path.is_file():
        return False
    try:
        record = json.loads(record_path.read_text())
    except json.JSONDecodeError:
        return False
    return record.get("inputs_sha256") == digest



#: C_d used when a design has no CFD result and none was supplied: the
#: published uniform-flow CFD of the film's shape (spec drag_inducers section
#: 7): the hemispherical cup for a dome, the plate for a flat film, the middle
#: of the semi-cylinders' 1.37 to 1.40.
CATALOGUE_CD = {"dome": 1.43, "flat": 1.23, "semi-cylinder": 1.385}

#: Catalogue shape each film's C_d comes from, for the label.
CATALOGUE_SHAPE = {"dome": "hemisphere cup", "flat": "flat plate", "semi-cylinder": "semi-cylinders"}


#: What a study folder holds at its top level (``geomtools.outdir``); the
#: frame optimisation is written first, so a study killed before its summary
#: is still recognised as one.
STUDY_OUTPUT = OutputKind(
    "study folder", ("study.json", "frame_optimisation.json"),
    ("study.json", "frame_optimisation.json", "report.html", "report.md", "ranking.csv",
     "ranking.json", "ranking.png", "designs", "cases", "gears", "prints"))


class StudyProgress:
    """What a study tells its caller while it runs (the CLI draws bars from it)."""

    def stage(self, name: str, total: int | None) -> None:
        """A stage starts, with ``total`` steps (None: unknown)."""

    def step(self, description: str) -> None:
        """One step of the current stage is done."""

    def detail(self, description: str) -> None:
        """What the current step is doing (CFD iterations)."""


def _digest(payload) -> str:
    return hashlib.sha256(json.dumps(payload, sort_keys=True, default=str).encode()).hexdigest()


def _file_digest(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _write_json(path: Path, record) -> None:
    atomic_write_text(path, json.dumps(json_ready(record, what=path.name), indent=2, allow_nan=False)
                      + "\n")


def _stage_current(stamp: Path, digest: str) -> dict | None:
    """The stage record at ``stamp`` if it was made from ``digest``."""
    try:
        record = json.loads(stamp.read_text())
    except (OSError, json.JSONDecodeError):
        return None
    return record if record.get("inputs_sha256") == digest else None


def _design_material(name: str):
    from drag_inducers.materials import MATERIALS

    return MATERIALS.get(name, MATERIALS["tough-2000"])


def resolve_designs(spec, optimisation: FrameOptimisation) -> list[tuple[str, DIDesign | None, str | None]]:
    """Every design of the study as ``(name, DIDesign, None)`` or, when it
    cannot be made, ``(name, None, reason)``."""
    from geomtools.errors import AerotailError
    from drag_inducers.frame import FrameDesign
    from drag_inducers.build import DIDesign as _DIDesign
    material = _design_material(spec.prints.material)
    out = []
    frames = {c.n_ribs: c for c in optimisation.candidates if c.feasible}
    if spec.rig_designs:
        for letter, (n_ribs, film, arch) in RIG_FAMILIES.items():
            for style in (ConnectionStyle.BETWEEN_RIBS, ConnectionStyle.ALONG_RIB):
                name = f"{letter}.{int(style)}"
                if n_ribs not in frames:
                    out.append((name, None, f"no feasible optimal frame with {n_ribs} ribs under "
                                            f"the study's limits"))
                    continue
                try:
                    design = _DIDesign(frame=frames[n_ribs].design(), film=FilmDesign(film, arch),
                                       style=style, material=material)
                except AerotailError as exc:
                    out.append((name, None, str(exc)))
                    continue
                out.append((name, design, None))
    for entry in spec.designs:
        try:
            if entry.rim_m is not None:
                frame = FrameDesign(entry.ribs, entry.rim_m, optimisation.limits.frame_length_m)
            elif entry.ribs in frames:
                frame = frames[entry.ribs].design()
            else:
                raise InfeasibleDesign(f"no feasible optimal frame with {entry.ribs} ribs under the "
                                       f"study's limits; give a rim")
            design = _DIDesign(frame=frame, film=FilmDesign(entry.film, entry.arch),
                               style=ConnectionStyle.parse(entry.style), material=material)
        except AerotailError as exc:
            out.append((entry.name, None, str(exc)))
            continue
        out.append((entry.name, design, None))
    return out


def _design_stage(spec, optimisation, out: Path, preview: bool, progress: StudyProgress) -> list[dict]:
    from geomtools.errors import AerotailError

    resolved = resolve_designs(spec, optimisation)
    progress.stage("building designs", len(resolved))
    rows = []
    for name, design, reason in resolved:
        folder = out / "designs" / name
        row = {"name": name, "folder": f"designs/{name}", "status": "failed", "preview": None}
        if design is not None:
            digest = inputs_hash({"inputs": design.to_record(), "preview": preview})
            try:
                row["status"] = "current"
                if not _is_current(folder, digest):
                    di_set = build_di_set(design)
                    di_set.record["inputs_sha256"] = digest
                    write_di_set(di_set, folder, preview=preview)
                    row["status"] = "built"
            except AerotailError as exc:
                reason = str(exc)
                row["status"] = "failed"
        if row["status"] == "failed":
            folder.mkdir(parents=True, exist_ok=True)
            atomic_write_text(folder / "error.txt", f"design {name} could not be built:\n{reason}\n")
            # An earlier build's parts do not belong beside this failure.
            remove_stale(folder, DESIGN_OUTPUT, {"error.txt"})
            row.update(error=reason, log=f"designs/{name}/error.txt")
        else:
            record = json.loads((folder / "design.json").read_text())
            frame = design.frame
            row.update(n_ribs=frame.n_ribs, rim_m=frame.rim_m, film=design.film.kind.value,
                       arch=design.film.arch.value, style=int(design.style),
                       frontal_area_m2=frame.frontal_area_m2,
                       frame_mass_kg=record["frame_mass_kg"],
                       reference_length_m=record["reference_length_m"],
                       preview=f"designs/{name}/preview.png" if record.get("preview") else None)
            row["_design"] = design
        rows.append(row)
        progress.step(f"design {name} {row['status']}"
                      + (f": {row['error']}" if row["status"] == "failed" else ""))
    return rows


def openfoam_available() -> tuple[bool, str]:
    """Whether the OpenFOAM tools a case needs are on PATH, and what is missing."""
    import shutil

    missing = [tool for tool in ("blockMesh", "surfaceFeatureExtract", "snappyHexMesh", "checkMesh",
                                 "simpleFoam") if shutil.which(tool) is None]
    if missing:
        return False, (f"OpenFOAM is not installed ({', '.join(missing)} not on PATH; on Debian "
                       f"apt-get install openfoam)")
    return True, "OpenFOAM found"


def _cfd_stage(spec, designs: list[dict], out: Path, progress: StudyProgress) -> dict:
    from cfd_cases.runner import run_case
    from geomtools.errors import AerotailError

    section = {"enabled": spec.cfd.run, "preset": spec.cfd.preset, "cases": []}
    if not spec.cfd.run:
        section.update(available=None, note="CFD switched off in the study ([cfd] run = false)")
        return section
    built = [row for row in designs if row["status"] != "failed"]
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
        entry = {"design": name, "case": f"cases/{name}", "status": "failed", "cd": None,
                 "convergence_plot": None}
        try:
            _write_study_case(spec, row, out, case)

            def told(step, iteration, total, name=name):
                if iteration is not None:
                    progress.detail(f"{name}: {step} {iteration}/{total}")
                else:
                    progress.detail(f"{name}: {step}")

            run_case(case, on_progress=told)
            entry = _case_entry(name, case, out)
        except (AerotailError, OSError, KeyError, json.JSONDecodeError) as exc:
            entry.update(status="failed", reason=f"{type(exc).__name__}: {exc}")
        section["cases"].append(entry)
        progress.step(summary_line(entry, f"case {entry['design']}"))
    return section


def _write_study_case(spec, row: dict, out: Path, case: Path) -> None:
    """Write (or keep, when its inputs are unchanged) the CFD case of a built design."""
    from cfd_cases.spec import CfdCaseSpec
    from cfd_cases.spec import preset as make_preset
    from cfd_cases.writer import write_case
    from geomtools.export import read_stl

    name = row["name"]
    design_dir = out / row["folder"]
    record = json.loads((design_dir / "design.json").read_text())
    body_file = design_dir / record["files"]["di"]["file"]
    mesh = make_preset(spec.cfd.preset, **dict(spec.cfd.settings))
    case_spec = CfdCaseSpec(name=name, frontal_area_m2=record["reference_area_m2"],
                            ref_length_m=record["reference_length_m"],
                            speed_m_per_s=spec.operating.speed_m_per_s, mesh=mesh,
                            preset_name=spec.cfd.preset, n_procs=spec.cfd.n_procs, design=record)
    digest = _digest({"case": case_spec.to_record(), "body": _file_digest(body_file)})
    stamp = case / "study_inputs.json"
    if _stage_current(stamp, digest) is None:
        write_case(case_spec, read_stl(body_file, record["files"]["di"]["unit"]), case,
                   overwrite=True)
        _write_json(stamp, {"inputs_sha256": digest})


def _case_entry(name: str, case: Path, out: Path) -> dict:
    """The study's record of one case, from its own files."""
    import os

    from cfd_cases.results import case_result

    result = case_result(case)
    entry = {"design": name, "case": f"cases/{name}", "status": result["status"],
             "cd": result.get("cd"), "cd_window_std": result.get("cd_window_std"),
             "iterations": result.get("iterations"), "cells": result.get("cells"),
             "wall_time_s": result.get("wall_time_s"), "convergence_plot": None}
    if result["status"] == "failed":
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
    import sys

    from cfd_cases.slurm import BatchOptions, SlurmError, submit
    from geomtools.errors import AerotailError, MissingComponent

    section.update(available=None, note="CFD cases submitted to Slurm")
    cases = []
    for row in built:
        case = out / "cases" / row["name"]
        try:
            _write_study_case(spec, row, out, case)
            cases.append((row["name"], case))
        except (AerotailError, OSError, KeyError, json.JSONDecodeError) as exc:
            section["cases"].append({"design": row["name"], "case": f"cases/{row['name']}",
                                     "status": "failed", "cd": None, "convergence_plot": None,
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
        if entry["status"] in ("pending", "running"):
            entry["status"] = "submitted" if entry["status"] == "pending" else "running"
            entry["reason"] = "on Slurm; run the study again when the batch has finished"
        section["cases"].append(entry)
        progress.step(summary_line(entry, f"case {entry['design']}"))
    return section


def _gear_stage(spec, out: Path, progress: StudyProgress) -> dict:
    from aerotail.studyfile import gear_design
    from gears.pair import build_pair, write_pair
    from geomtools.errors import AerotailError
    from prints.partset import gear_design_for

    if spec.gears is None:
        return {"enabled": False, "status": "not in the study"}
    g = spec.gears
    folder = out / "gears"
    section = {"enabled": True, "folder": "gears", "status": "failed"}
    progress.stage("gear pair", None)
    try:
        table_digest = None
        if g.ratio_table is not None:
            table_digest = _file_digest(Path(g.ratio_table))
        digest = _digest({"gears": g.to_record(), "table": table_digest,
                          "material": spec.prints.material})
        section["inputs_sha256"] = digest
        stamp = folder / "stage.json"
        current = _stage_current(stamp, digest)
        if current is None:
            design = gear_design_for(gear_design(g), spec.prints.material)
            built = build_pair(design)
            section["_built"] = built
            record = write_pair(built, folder, pictures=True)
            current = {"inputs_sha256": digest, "record": record}
            _write_json(stamp, current)
        record = current["record"]
        files = record["files"]
        section.update(
            status=record["verdict"], verdict=record["verdict"],
            working_range_rad=record["working_range_rad"],
            pitch_working_range_rad=record["pitch_working_range_rad"],
            module_m=record["module_m"], teeth={k: v["teeth"] for k, v in record["teeth"].items()},
            warnings=record["warnings"], reasons=record["reasons"], mesh=record["mesh"],
            tooth_limits=record["tooth_limits"],
            pictures={key: f"gears/{files[name]}" for key, name in
                      (("pair", "pair_picture"), ("ratio", "ratio_picture"),
                       ("torque", "torque_picture"), ("animation", "animation")) if name in files},
            parts={name: f"gears/{files[name]}" for name in ("driving", "driven") if name in files})
    except AerotailError as exc:
        section.update(status="failed", reason=str(exc))
        folder.mkdir(parents=True, exist_ok=True)
        atomic_write_text(folder / "error.txt", f"the gear pair could not be built:\n{exc}\n")
        section["log"] = "gears/error.txt"
    progress.step(_gear_line(section))
    return section


def _gear_line(section: dict) -> str:
    """One line on the finished gear stage."""
    if section.get("status") == "failed":
        return f"gear pair failed: {section.get('reason')}"
    line = f"gear pair {section.get('status')}"
    wr = section.get("working_range_rad")
    if wr:
        line += f", working range {math.degrees(wr[0]):.1f} to {math.degrees(wr[1]):.1f} deg"
    teeth = section.get("teeth") or {}
    if teeth:
        line += ", teeth " + " + ".join(str(v) for v in teeth.values())
    if section.get("reasons"):
        line += f": {'; '.join(section['reasons'])}"
    return line


def _cd_for(spec, row: dict, cases: dict) -> tuple[str, float | None, str, str | None]:
    """``(status, cd, cd_source, reason)`` the ranking uses for a built design."""
    name = row["name"]
    case = cases.get(name)
    if case is not None:
        if case["status"] in ("converged", "not_converged") and case.get("cd") is not None:
            label = "converged" if case["status"] == "converged" else "not converged: iteration cap"
            return case["status"], case["cd"], f"cfd ({spec.cfd.preset} preset, {label})", None
        if case["status"] in ("submitted", "running"):
            return case["status"], None, "cfd", case.get("reason")
        return "failed", None, "cfd", case.get("reason") or f"CFD case {case['status']}"
    supplied = dict(spec.cfd.supplied_cd)
    if name in supplied:
        return "ok", supplied[name], "supplied in the study file", None
    film = row["film"]
    return ("ok", CATALOGUE_CD[film],
            f"catalogue: published CFD of the {CATALOGUE_SHAPE[film]} ({CATALOGUE_CD[film]:g})", None)


def _rank_stage(spec, designs: list[dict], cfd: dict, out: Path) -> dict:
    from drag_inducers.ranking import (
        CSV_COLUMNS,
        OperatingPoint,
        RankRow,
        plot_ranking,
        rank_designs,
        ranking_csv,
    )

    op = spec.operating
    point = OperatingPoint(omega_rad_per_s=op.omega_rad_per_s, tail_radius_m=op.tail_radius_m,
                           pendulum_moment_Nm=op.pendulum_moment_Nm)
    cases = {c["design"]: c for c in cfd.get("cases", [])}
    rows = []
    for row in designs:
        if row["status"] == "failed":
            continue
        status, cd, source, reason = _cd_for(spec, row, cases)
        design = row["_design"]
        rows.append(RankRow(design=row["name"], frame=design.frame, style=design.style, cd=cd,
                            cd_source=source, status=status, reason=reason,
                            origin=cases[row["name"]]["case"] if row["name"] in cases else None))
    measured = {k: v for k, v in spec.measured_Nm if any(r.design == k for r in rows)}
    if rows:
        ranking = rank_designs(rows, point, metric=op.metric, measured_torques_Nm=measured or None)
        record = ranking.to_record()
        csv_text = ranking_csv(ranking)
    else:
        ranking = None
        record = {"rows": [], "agreement": None}
        csv_text = ",".join(CSV_COLUMNS) + "\n"
    # Designs that could not be built have no frame: they are listed, unranked.
    for row in designs:
        if row["status"] == "failed":
            cells = {"design": row["name"], "status": "failed"}
            csv_text += ",".join(cells.get(column, "") for column in CSV_COLUMNS) + "\n"
            record["rows"].append({"design": row["name"], "status": "failed", "rank": None,
                                   "cd": None, "cd_source": None, "reason": row.get("error")})
    atomic_write_text(out / "ranking.csv", csv_text)
    _write_json(out / "ranking.json", record)
    plot = None
    if ranking is not None and ranking.ranked:
        plot_ranking(ranking, out / "ranking.png",
                     title=f"{spec.name}: torque at {op.omega_rad_per_s:g} rad/s, L = "
                           f"{op.tail_radius_m * 100:g} cm")
        plot = "ranking.png"
    for item in record["rows"]:
        for model in ("point", "distributed", "amv"):
            if f"rel_error_{model}" in item:
                item[f"error_{model}"] = item[f"rel_error_{model}"]
    agreement = None
    if record.get("agreement"):
        a = record["agreement"]
        agreement = {"text": "Against the measured torques: " + a["text"],
                     "spearman": a["spearman_rho"], "agrees": a["same_place"],
                     "disagrees": a["moved"], "discordant_pairs": a["discordant_pairs"]}
    return {"metric": op.metric, "omega_rad_per_s": op.omega_rad_per_s,
            "tail_radius_m": op.tail_radius_m, "speed_m_per_s": op.speed_m_per_s,
            "csv": "ranking.csv", "json": "ranking.json", "plot": plot, "rows": record["rows"],
            "agreement": agreement, "agreement_by_metric": record.get("agreement_by_metric"),
            "mean_abs_rel_error": record.get("mean_abs_rel_error")}


def run_study(spec, out_dir, preview: bool = True, progress: StudyProgress | None = None) -> dict:
    """Run every stage of ``spec`` into ``out_dir`` (module notes) and return the summary.

    Raises
    ------
    InvalidDesign
        For limits the frame optimisation refuses.
    """
    import time

    from aerotail.report import write_report

    progress = progress or StudyProgress()
    out = claim_folder(out_dir, STUDY_OUTPUT)
    timing = {}
    warnings: list[str] = []

    started = time.perf_counter()
    progress.stage("optimising frames", 1)
    optimisation = optimise_frames(FrameLimits(**spec.limits))
    _write_json(out / "frame_optimisation.json", optimisation.to_record())
    best = optimisation.to_record().get("best")
    progress.step("frame optimisation done" + (
        f": best n = {best['n_ribs']}, rim {best['rim_m'] * 100:.3f} cm, "
        f"area {best['area_m2'] * 1e4:.2f} cm^2" if best else ": no feasible frame"))
    timing["frame optimisation"] = time.perf_counter() - started

    started = time.perf_counter()
    designs = _design_stage(spec, optimisation, out, preview, progress)
    timing["designs"] = time.perf_counter() - started
    for row in designs:
        if row["status"] == "failed":
            warnings.append(f"design {row['name']} failed and is not ranked: {row['error']}")

    started = time.perf_counter()
    cfd = _cfd_stage(spec, designs, out, progress)
    timing["cfd"] = time.perf_counter() - started
    if spec.cfd.run and not cfd.get("available"):
        warnings.append(f"{cfd['note']}: the ranking uses supplied or catalogue C_d values, "
                        f"labelled as such")
    for case in cfd.get("cases", []):
        if case["status"] == "failed":
            warnings.append(f"CFD case {case['design']} failed and is not ranked: "
                            f"{case.get('reason')}")
        elif case["status"] in ("submitted", "running"):
            warnings.append(f"CFD case {case['design']} is {case['status']} on Slurm and not "
                            f"ranked yet: run the study again when the batch has finished")
        elif case["status"] == "not_converged":
            warnings.append(f"CFD case {case['design']} stopped at the iteration cap without "
                            f"meeting the C_d rule; its C_d is used, labelled as such")

    started = time.perf_counter()
    ranking = _rank_stage(spec, designs, cfd, out)
    timing["ranking"] = time.perf_counter() - started

    started = time.perf_counter()
    gears = _gear_stage(spec, out, progress)
    timing["gears"] = time.perf_counter() - started
    if gears.get("enabled") and gears.get("status") != "meshes":
        warnings.append(f"gear pair: {gears.get('status')}: "
                        f"{'; '.join(gears.get('reasons') or [gears.get('reason', '')])}")

    started = time.perf_counter()
    prints = _prints_stage(spec, designs, gears, out, progress)
    timing["prints"] = time.perf_counter() - started
    for part in prints.get("parts", []):
        if part.get("problems"):
            warnings.append(f"print part {part['part']}: {'; '.join(part['problems'])}")
    if prints.get("note") and prints.get("enabled"):
        warnings.append(prints["note"])
    if prints.get("status") == "failed":
        warnings.append(f"print parts failed: {prints.get('reason')}")

    for row in designs:
        row.pop("_design", None)
    gears.pop("_built", None)
    summary = {
        "study": {"name": spec.name, "source": spec.source, "inputs": spec.to_record()},
        "frame_optimisation": optimisation.to_record(),
        "designs": designs,
        "cfd": cfd,
        "ranking": ranking,
        "gears": gears,
        "prints": prints,
        "warnings": warnings,
        "timing": timing,
    }
    progress.stage("writing the report", 1)
    paths = write_report(summary, out)
    summary["report"] = {"html": str(paths["html"]), "markdown": str(paths["markdown"])}
    summary["out_dir"] = str(out)
    _write_json(out / "study.json", summary)
    progress.step(f"report written: {paths['html']}")
    return summary


def _print_parts(spec, built, gears: dict, gear_ok: bool, material) -> list:
    """Every part the study prints: DI frames, moulds and tails, the gear bodies,
    and the pinion and rack when asked for."""
    from prints.partset import di_parts, gear_parts

    parts = di_parts(built, material) if built else []
    if gear_ok:
        pair = gears.get("_built")
        if pair is None:
            from aerotail.studyfile import gear_design
            from gears.pair import build_pair
            from prints.partset import gear_design_for

            pair = build_pair(gear_design_for(gear_design(spec.gears), material))
        parts += gear_parts(pair, material, rebuild=False)
    if spec.prints.pinion_teeth is not None and spec.gears is not None:
        from aerotail.units import parse_quantity
        from gears.body import Bore
        from prints.partset import spur_rack_parts

        bore = Bore.parse(spec.gears.bore, lambda text: parse_quantity(text, "length", "mm"))
        parts += spur_rack_parts(spec.prints.pinion_teeth, spec.prints.pinion_module_m,
                                 spec.gears.pressure_angle_rad, spec.gears.thickness_m, bore,
                                 spec.prints.rack_teeth, material,
                                 backlash_m=spec.gears.backlash_m, prefix="leg")
    return parts


def _prints_stage(spec, designs: list[dict], gears: dict, out: Path, progress: StudyProgress) -> dict:
    from geomtools.errors import AerotailError, MissingComponent
    from prints.manifest import write_prints
    from prints.materials import get_material

    if not spec.prints.run:
        return {"enabled": False, "note": "print parts switched off in the study ([prints] run = false)",
                "parts": []}
    material = get_material(spec.prints.material)
    built = [(row["name"], row["_design"]) for row in designs if row["status"] != "failed"]
    gear_ok = gears.get("enabled") and gears.get("status") == "meshes"
    digest = _digest({"designs": [(name, design.to_record()) for name, design in built],
                      "gears": gears.get("inputs_sha256") if gear_ok else None,
                      "material": material.name, "slice": spec.prints.slice,
                      "pinion": [spec.prints.pinion_teeth, spec.prints.pinion_module_m,
                                 spec.prints.rack_teeth]})
    folder = out / "prints"
    stamp = folder / "stage.json"
    section = {"enabled": True, "manifest": "prints/manifest.json", "material": material.name}
    current = _stage_current(stamp, digest)
    if current is None:
        try:
            parts = _print_parts(spec, built, gears, gear_ok, material)
        except AerotailError as exc:
            return {**section, "status": "failed", "reason": str(exc), "parts": []}
        progress.stage("print parts and slicer checks", len(parts))
        note = None
        try:
            write_prints(parts, folder, slice=spec.prints.slice,
                         progress=progress.step)
        except MissingComponent as exc:
            note = f"{exc}: the parts are written and checked but not sliced"
            write_prints(parts, folder, slice=False)
        except AerotailError as exc:
            return {**section, "status": "failed", "reason": str(exc), "parts": []}
        current = {"inputs_sha256": digest, "note": note}
        _write_json(stamp, current)
    manifest = json.loads((folder / "manifest.json").read_text())
    section.update(status="done", note=current.get("note"), printer=manifest.get("printers"),
                   slicer=manifest.get("slicer"),
                   parts=[{**part, "file": f"prints/{part['file']}"} for part in manifest["parts"]])
    return section
