"""``aerotail cfd``: OpenFOAM wind-tunnel cases: write, run, read back.

Every input is checked before anything is written or run, and refused in one
line naming the option and the value (exit status 2):

- counts have ranges (:data:`aerotail.cli.cfd_options.COUNT_RANGES`, stated
  in each option's help);
- ``--set`` values are typed by the setting they override and checked
  against :data:`cfd_cases.spec.SETTING_RANGES`;
- ``--design`` must be a design record whose body STL exists; ``--stl`` and
  the body of a design must be a readable STL of one closed, consistently
  oriented solid that does not pass through itself;
- the case folders, ``status.json``, ``case.json`` and ``batch.json`` a
  command reads are checked field by field
  (:mod:`cfd_cases.records`), and a broken one is named;
- ``--out`` follows the output-folder rule (:mod:`geomtools.outdir`).

The commands on cases are here; the batch commands (``submit``, ``status``,
``collect``) are in :mod:`aerotail.cli.cfd_batch`, the ``--design`` reader in
:mod:`aerotail.cli.cfd_design` and what they share in
:mod:`aerotail.cli.cfd_options`.
"""

from __future__ import annotations

import math
import shlex

import click
from rich.console import Console
from rich.table import Table

from aerotail.cli._common import (
    OUT_FOLDER,
    ItemLog,
    design_errors,
    emit,
    fail,
    json_option,
    progress,
    quantity_option,
    stdout_console,
)
from aerotail.cli.cfd_batch import collect_command, status_command, submit_command
from aerotail.cli.cfd_design import read_design
from aerotail.cli.cfd_rotor import rotor_case_command, tail_case_command
from aerotail.cli.cfd_options import (PathText, case_folder, claimed_case, count_help, count_type, parse_settings,
                                      path_kind, preset_default, record_errors)
from cfd_cases.mesh_study import RATIO_RANGE, level_cases, run_mesh_study
from cfd_cases.pictures import rotor_pictures
from cfd_cases.records import CaseRecord, CaseState, CaseStatus, RotorRecord, read_case_record
from cfd_cases.rotor_results import any_case_result
from cfd_cases.results import largest_residual, summary_line
from cfd_cases.runner import (POLL_S, STALL_FLOOR_MAX_S, STALL_FLOOR_MIN_S, inputs_hash, openfoam_environment)
from cfd_cases.side_by_side import run_cases
from geomtools.cores import CorePool, machine_cores
from geomtools.processes import StallBound
from cfd_cases.spec import CfdCaseSpec, is_case_name
from cfd_cases.symmetry import SYMMETRY_SETTINGS
from cfd_cases.spec import preset as make_preset
from cfd_cases.writer import write_case
from geomtools.errors import AerotailError, MeshDefect
from geomtools.export import StlFileError, read_stl

__all__ = ["cfd_group"]

FIELD_TO_OPTION = {
    "frontal_area_m2": "--frontal-area",
    "ref_length_m": "--ref-length",
    "speed_m_per_s": "--speed",
    "preset": "--preset",
    "n_procs": "--np",
    "name": "--name",
    "out": "--out",
}


@click.group("cfd")
def cfd_group():
    """OpenFOAM cases of drag inducers in a wind tunnel."""


@cfd_group.command("case")
@click.option("--design", "design_path", type=PathText("file"),
              help="design.json of a DI or catalogue shape; its di.stl is the body.")
@click.option("--stl", "stl_path", type=PathText("file"),
              help="Any closed body STL (binary or ASCII) instead of a design (flow along +z into its "
                   "open side); one solid, closed, consistently oriented, not passing through itself.")
@click.option("--stl-unit", type=click.Choice(["mm", "m"]), default="mm", show_default=True,
              help="Unit of --stl's coordinates.")
@quantity_option("--frontal-area", "frontal_area_m2", kind="area", unit="cm2", positive=True, default=None,
                 help="Reference area of C_d (required with --stl; within a factor 1.5 of the body's "
                      "outline along the flow).")
@quantity_option("--ref-length", "ref_length_m", kind="length", unit="mm", positive=True, default=None,
                 help="Reference length D, sets the cell sizes (required with --stl; within a factor 1.5 "
                      "of the body's width across the flow).")
@quantity_option("--speed", "speed_m_per_s", kind="speed", unit="m/s", positive=True, default="16m/s",
                 show_default=True, help="Inlet speed, from 0.1 to 100 m/s.")
@click.option("--preset", default="ci", show_default=True, help="Mesh preset: ci, standard or accurate.")
@click.option("--set", "settings", multiple=True, metavar="NAME=VALUE",
              help="Override a preset number (e.g. max_iterations=300, wake_level=4); repeatable. "
                   "Ranges: max_iterations up to 100000 and above cd_rule_start + cd_window, cd_window "
                   "3 to 10000, surface_level 0 to 7, wake_level 0 to 6, base_cells_per_length 0.25 to 64, "
                   "cells_between_levels 1 to 10, relaxation_u and relaxation_turbulence below 2, "
                   "turbulence_intensity up to 1, cd_tolerance (relative) up to 1, residual_ceiling (the largest latest "
                   "initial residual of a converged run) up to 1; turbulence_model kOmegaSST with "
                   "wall_layers 0 to 10, solver pimpleFoam with courant up to 20.")
@click.option("--symmetry", type=click.Choice(sorted(SYMMETRY_SETTINGS)), default=None,
              help="auto: cut the tunnel at the body's mirror planes through the flow axis (half or a quarter "
                   f"of the cells); off: the whole tunnel (default: {preset_default('symmetry')}).")
@click.option("--np", "n_procs", type=count_type("--np"), default=1, show_default=True,
              help=count_help("--np", "Cores of the solver run."))
@click.option("--name", default=None,
              help="Case name: letters, digits and ._- (default: the output folder's name).")
@click.option("--out", "out_dir", type=OUT_FOLDER, required=True,
              help="Case folder to write: new, empty, or a case folder or another command's folder "
                   "(with --overwrite).")
@click.option("--overwrite", is_flag=True,
              help="Replace the case in --out; a folder holding anything but a case is never emptied.")
@json_option
def case_command(design_path, stl_path, stl_unit, frontal_area_m2, ref_length_m, speed_m_per_s, preset,
                 settings, symmetry, n_procs, name, out_dir, overwrite, json_out):
    """Write a complete OpenFOAM case for a design's body or any closed STL."""
    if (design_path is None) == (stl_path is None):
        fail("--design", None, "give exactly one of --design and --stl")
    overrides = parse_settings(settings)
    fields = {**FIELD_TO_OPTION, **{k: f"--set {k}" for k in overrides}}
    if symmetry is not None:
        overrides["symmetry"] = symmetry
        fields["symmetry"] = "--symmetry"
    design = None
    if design_path is not None:
        # Sizes taken from the design record are the record's fault, not an option's.
        if frontal_area_m2 is None:
            fields["frontal_area_m2"] = "--design"
        if ref_length_m is None:
            fields["ref_length_m"] = "--design"
        design, body, body_path, frontal_area_m2, ref_length_m = read_design(
            design_path, frontal_area_m2, ref_length_m)
        body_option, body_shown, body_prefix = "--design", str(design_path), f"its body {body_path}: "
    else:
        kind = path_kind("--stl", stl_path)
        if kind != "file":
            fail("--stl", str(stl_path), "is a folder, not an STL file" if kind == "folder" else "no such file")
        if frontal_area_m2 is None or ref_length_m is None:
            fail("--frontal-area" if frontal_area_m2 is None else "--ref-length", None,
                 "required with --stl")
        try:
            body = read_stl(stl_path, stl_unit)
        except StlFileError as exc:
            fail("--stl", str(stl_path), exc.reason)
        body_option, body_shown, body_prefix = "--stl", str(stl_path), ""
    if name is None:
        name = out_dir.resolve().name
        if not is_case_name(name):
            fail("--out", str(out_dir), f"the folder's name {name!r} is no case name (letters, digits and ._- "
                                        "only); give --name")
    with design_errors(fields):
        mesh = make_preset(preset, **overrides)
        spec = CfdCaseSpec(name=name, frontal_area_m2=frontal_area_m2, ref_length_m=ref_length_m,
                           speed_m_per_s=speed_m_per_s, mesh=mesh, preset_name=preset, n_procs=n_procs,
                           design=design)
        with claimed_case(out_dir, overwrite):
            try:
                write_case(spec, body, out_dir, overwrite=overwrite)
            except MeshDefect as exc:
                fail(body_option, body_shown, body_prefix + str(exc).removeprefix("body STL: "))
    record = CaseRecord.from_record(out_dir)
    emit({"case": str(out_dir), **record.inputs, "tunnel": record.tunnel}, json_out, title=f"case {out_dir}")


def _draw_rotor(case) -> str:
    """The velocity slices of a finished rotor case (:func:`cfd_cases.pictures.rotor_pictures`), as a log line."""
    try:
        written = rotor_pictures(case)
    except (AerotailError, OSError) as exc:
        return f"case {case.name}: no pictures drawn: {exc}"
    return f"case {case.name}: pictures {', '.join(str(p) for p in written)}"


def _render_results(console: Console, record: dict) -> None:
    table = Table(title="CFD cases")
    for col in ("case", "status", "C_d", "std", "drag N", "torque mN m", "iterations", "cells", "wall s",
                "largest residual", "note"):
        table.add_column(col)
    for r in record["cases"]:
        table.add_row(r["name"], str(r["status"]).replace("_", " "), f"{r['cd']:.4f}" if r.get("cd") is not None else "-",
                      f"{r['cd_window_std']:.2g}" if r.get("cd_window_std") is not None else "-",
                      f"{r['drag_N']:.4g}" if r.get("drag_N") is not None else "-",
                      f"{r['torque_Nm'] * 1e3:.4g}" if r.get("torque_Nm") is not None else "-",
                      str(r.get("iterations") or "-"), str(r.get("cells") or "-"),
                      f"{r['wall_time_s']:.0f}" if r.get("wall_time_s") else "-",
                      largest_residual(r) or "-",
                      r.get("reason") or ("" if not r.get("skipped") else "unchanged, not rerun"))
    console.print(table)


@cfd_group.command("run")
@click.argument("cases", nargs=-1, required=True, type=PathText("folder"))
@click.option("--np", "n_procs", type=count_type("--np"), default=None,
              help=count_help("--np", "Cores of every case's solver, exactly (default: each case's own count "
                                       "at most, as many as its cells pay for, when cores are free)."))
@click.option("--jobs", type=count_type("--jobs"), default=None,
              help=count_help("--jobs", "Cases run at the same time (default: as many as the cores hold); "
                                         "cases times --np may not exceed this machine's cores."))
@click.option("--force", is_flag=True, help="Run cases again even if they finished with the same inputs.")
@quantity_option("--stall-floor", "stall_floor_s", kind="time", unit="s", positive=True, default="120s",
                 maximum=STALL_FLOOR_MAX_S,
                 help="A step whose log does not grow for this long, or for 10 times its longest silence "
                      "so far if that is longer, is ended as hung and its case failed.")
@json_option
def run_command(cases, n_procs, jobs, force, stall_floor_s, json_out):
    """Mesh, check and solve cases, with a progress bar; failures are reported, not fatal."""
    if stall_floor_s < STALL_FLOOR_MIN_S:
        fail("--stall-floor", f"{stall_floor_s:g}s", f"must be at least {STALL_FLOOR_MIN_S:g} s: the runner "
                                                      f"looks at a step every {POLL_S:g} s")
    stall = StallBound(floor_s=stall_floor_s)
    seen = {}
    for case in cases:
        case_folder("CASES", case)
        key = case.resolve()
        if key in seen:
            fail("CASES", str(case), f"is given twice (also as '{seen[key]}')")
        seen[key] = case
    records = {}
    with record_errors("CASES"):
        for case in cases:
            records[case] = read_case_record(case)
            CaseStatus.from_record(case)
            inputs_hash(case)
    cores = machine_cores()
    width = n_procs or 1
    if width > cores:
        fail("--np", width, f"exceeds this machine's {cores} cores")
    jobs = jobs or max(1, cores // width)
    if jobs * width > cores:
        fail("--jobs", jobs, f"{jobs} cases x {width} cores exceed this machine's {cores} cores")
    openfoam_environment(n_procs or max(record.n_procs for record in records.values()))
    outcomes = {}
    log = ItemLog(json_out)
    with progress(json_out) as bar, record_errors("CASES"):
        overall = bar.add_task(f"{len(cases)} case(s)", total=len(cases))
        tasks = {case: bar.add_task(f"{case.name}: waiting", total=None) for case in cases}

        def report(case, step, iteration, cap):
            text = f"{case.name}: {step}" + (f" iteration {iteration}/{cap}" if iteration else "")
            bar.update(tasks[case], description=text, total=cap if iteration else None,
                       completed=iteration or 0)

        def done(case, outcome):
            bar.update(tasks[case], description=f"{case.name}: {outcome.status}")
            bar.update(overall, advance=1)
            log(summary_line(any_case_result(case), f"case {case.name}")
                + (" (finished before with the same inputs, not rerun)" if outcome.skipped else ""))
            if isinstance(records[case], RotorRecord) and outcome.status in ("converged", "not_converged"):
                log(_draw_rotor(case))

        for outcome in run_cases(cases, CorePool(jobs * width), n_procs=n_procs, force=force, stall=stall,
                                 on_progress=report, on_done=done):
            outcomes[outcome.case] = outcome
        results = []
        for case in cases:
            result = any_case_result(case)
            result["skipped"] = outcomes[case].skipped
            results.append(result)
    emit({"cases": results}, json_out, render=_render_results)


@cfd_group.command("forces")
@click.argument("case", type=PathText("folder"))
@json_option
def forces_command(case, json_out):
    """Status, drag and C_d of a case, or a rotor case's torque (means over the stopping window), with
    its uncertainty.

    A case that has not run yet, or is still running, has none: it is refused
    (exit status 2) in one line saying so.
    """
    case_folder("CASE", case)
    with record_errors("CASE"):
        result = any_case_result(case)
    state = result.get("status")
    if state in (CaseState.PENDING, CaseState.RUNNING):
        shown = shlex.quote(str(case))
        fail("CASE", str(case), "has not run yet: no forces to report; run it with 'aerotail cfd run "
                                f"{shown}'" if state is CaseState.PENDING else
                                "is still running: its forces are reported when it has finished")
    emit(result, json_out, title=f"case {case}")
    if not json_out and result.get("cd") is not None:
        stdout_console().print(cd_line(result), markup=False)


def cd_line(result: dict) -> str:
    """``C_d 1.398 ± 0.07 (preset ci)`` of a finished case's :func:`~cfd_cases.results.case_result`."""
    spread = result.get("cd_uncertainty")
    shown = "unknown" if spread is None else f"{spread:.2g}"
    return f"C_d {result['cd']:.4g} ± {shown} ({result.get('cd_uncertainty_source') or 'no source recorded'})"


@cfd_group.command("mesh-study")
@click.argument("case", type=PathText("folder"))
@click.option("--levels", type=count_type("--levels"), default=3, show_default=True,
              help=count_help("--levels", "Meshes in the study, CASE the finest."))
@click.option("--ratio", type=float, default=1.5, show_default=True,
              help="Cell-size ratio between neighbouring levels, above 1.1 and at most 2; CASE is the "
                   "finest, each coarser level a sibling folder CASE-mesh<level>.")
@click.option("--np", "n_procs", type=count_type("--np"), default=None,
              help=count_help("--np", "Cores per case (default: the case's own)."))
@json_option
def mesh_study_command(case, levels, ratio, n_procs, json_out):
    """Run CASE on coarser copies of its mesh and report C_d, observed order and GCI."""
    case_folder("CASE", case)
    low, high = RATIO_RANGE
    if not (math.isfinite(ratio) and low < ratio <= high):
        fail("--ratio", ratio, f"must be above {low:g} and at most {high:g}")
    with record_errors("CASE"):
        record = CaseRecord.from_record(case)
        CaseStatus.from_record(case)
    openfoam_environment(n_procs or record.n_procs)
    with design_errors({"levels": "--levels", "ratio": "--ratio", "out": "CASE"}), record_errors("CASE"):
        try:
            level_cases(case, levels=levels, ratio=ratio)
        except MeshDefect as exc:
            fail("CASE", str(case), f"its body STL: {str(exc).removeprefix('body STL: ')}")
        with progress(json_out) as bar:
            task = bar.add_task("mesh study", total=None)

            def report(level, step, iteration, cap):
                text = f"level {level}: {step}" + (f" iteration {iteration}/{cap}" if iteration else "")
                bar.update(task, description=text)

            log = ItemLog(json_out)
            study = run_mesh_study(case, levels=levels, ratio=ratio, n_procs=n_procs, on_progress=report,
                                   on_level=lambda row: log(summary_line(row, f"level {row['level']}")))
    emit(study, json_out, render=_render_study)


def _render_study(console: Console, study: dict) -> None:
    table = Table(title=f"mesh study of {study['case']} (cell ratio {study['ratio']:g})")
    for col in ("level", "cells", "C_d", "std", "iterations", "wall s", "status"):
        table.add_column(col)
    for r in study["levels"]:
        table.add_row(str(r["level"]), str(r["cells"] or "-"), f"{r['cd']:.4f}" if r["cd"] else "-",
                      f"{r['cd_window_std']:.2g}" if r["cd_window_std"] is not None else "-",
                      str(r["iterations"] or "-"), f"{r['wall_time_s']:.0f}" if r["wall_time_s"] else "-",
                      r["status"] + (f": {r['reason']}" if r.get("reason") else ""))
    console.print(table)
    gci = study.get("grid_convergence")
    if gci and gci["valid"]:
        console.print(f"observed order p = {gci['observed_order']:.3g} ({gci['convergence']}), "
                      f"extrapolated C_d = {gci['cd_extrapolated']:.4f}, GCI fine = {100 * gci['gci_fine']:.2f} %")
    elif gci:
        console.print(f"warning: {gci['note']}")
    else:
        console.print(study.get("note", ""))


# Batches on a cluster (aerotail.cli.cfd_batch).
cfd_group.add_command(tail_case_command)
cfd_group.add_command(rotor_case_command)
cfd_group.add_command(submit_command)
cfd_group.add_command(status_command)
cfd_group.add_command(collect_command)
