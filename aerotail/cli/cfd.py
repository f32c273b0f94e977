"""``aerotail cfd``: OpenFOAM wind-tunnel cases: write, run, read back."""

from __future__ import annotations

import json
import os
import re
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import click
from rich.console import Console
from rich.table import Table

from aerotail.cli._common import ItemLog, design_errors, emit, fail, json_option, option_label, progress, quantity_option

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


def _parse_settings(settings) -> dict:
    values = {}
    for item in settings:
        key, sep, text = item.partition("=")
        if not sep or not key.strip():
            fail("--set", item, "expected NAME=VALUE")
        name = key.strip().replace("-", "_")
        try:
            number = float(text)
        except ValueError:
            values[name] = text.strip()
            continue
        values[name] = int(number) if number.is_integer() and "." not in text and "e" not in text.lower() else number
    return values


@cfd_group.command("case")
@click.option("--design", "design_path", type=click.Path(dir_okay=False, path_type=Path),
              help="design.json of a DI or catalogue shape; its di.stl is the body.")
@click.option("--stl", "stl_path", type=click.Path(dir_okay=False, path_type=Path),
              help="Any closed body STL instead of a design (flow along +z into its open side).")
@click.option("--stl-unit", type=click.Choice(["mm", "m"]), default="mm", show_default=True,
              help="Unit of --stl's coordinates.")
@quantity_option("--frontal-area", "frontal_area_m2", kind="area", unit="cm2", positive=True, default=None,
                 help="Reference area of C_d (required with --stl).")
@quantity_option("--ref-length", "ref_length_m", kind="length", unit="mm", positive=True, default=None,
                 help="Reference length D, sets the cell sizes (required with --stl).")
@quantity_option("--speed", "speed_m_per_s", kind="speed", unit="m/s", positive=True, default="16m/s",
                 show_default=True, help="Inlet speed.")
@click.option("--preset", default="ci", show_default=True, help="Mesh preset: ci, standard or accurate.")
@click.option("--set", "settings", multiple=True, metavar="NAME=VALUE",
              help="Override a preset number (e.g. max_iterations=300, wake_level=4); repeatable.")
@click.option("--np", "n_procs", type=int, default=1, show_default=True, help="Cores of the solver run.")
@click.option("--name", default=None, help="Case name (default: the output folder's name).")
@click.option("--out", "out_dir", type=click.Path(file_okay=False, path_type=Path), required=True,
              help="Case folder to write.")
@click.option("--overwrite", is_flag=True, help="Replace an existing case folder.")
@json_option
def case_command(design_path, stl_path, stl_unit, frontal_area_m2, ref_length_m, speed_m_per_s, preset,
                 settings, n_procs, name, out_dir, overwrite, json_out):
    """Write a complete OpenFOAM case for a design's body or any closed STL."""
    from cfd_cases.spec import CfdCaseSpec
    from cfd_cases.spec import preset as make_preset
    from cfd_cases.writer import write_case
    from geomtools.export import read_stl

    if (design_path is None) == (stl_path is None):
        fail("--design", None, "give exactly one of --design and --stl")
    design = None
    if design_path is not None:
        if not design_path.is_file():
            fail("--design", str(design_path), "no such file")
        design = json.loads(design_path.read_text())
        body_path = design_path.parent / design["files"]["di"]["file"]
        body = read_stl(body_path, design["files"]["di"]["unit"])
        frontal_area_m2 = frontal_area_m2 or design["reference_area_m2"]
        ref_length_m = ref_length_m or design["reference_length_m"]
    else:
        if not stl_path.is_file():
            fail("--stl", str(stl_path), "no such file")
        if frontal_area_m2 is None or ref_length_m is None:
            fail("--frontal-area" if frontal_area_m2 is None else "--ref-length", None,
                 "required with --stl")
        body = read_stl(stl_path, stl_unit)
    overrides = _parse_settings(settings)
    with design_errors({**FIELD_TO_OPTION, **{k: f"--set {k}" for k in overrides}}):
        mesh = make_preset(preset, **overrides)
        spec = CfdCaseSpec(name=name or out_dir.name, frontal_area_m2=frontal_area_m2,
                           ref_length_m=ref_length_m, speed_m_per_s=speed_m_per_s, mesh=mesh,
                           preset_name=preset, n_procs=n_procs, design=design)
        write_case(spec, body, out_dir, overwrite=overwrite)
    record = json.loads((out_dir / "case.json").read_text())
    emit({"case": str(out_dir), **record["inputs"], "tunnel": record["tunnel"]}, json_out,
         title=f"case {out_dir}")


def _render_results(console: Console, record: dict) -> None:
    table = Table(title="CFD cases")
    for col in ("case", "status", "C_d", "std", "drag N", "iterations", "cells", "wall s", "note"):
        table.add_column(col)
    for r in record["cases"]:
        table.add_row(r["name"], r["status"], f"{r['cd']:.4f}" if r.get("cd") is not None else "-",
                      f"{r['cd_window_std']:.2g}" if r.get("cd_window_std") is not None else "-",
                      f"{r['drag_N']:.4g}" if r.get("drag_N") is not None else "-",
                      str(r.get("iterations") or "-"), str(r.get("cells") or "-"),
                      f"{r['wall_time_s']:.0f}" if r.get("wall_time_s") else "-",
                      r.get("reason") or ("" if not r.get("skipped") else "unchanged, not rerun"))
    console.print(table)


@cfd_group.command("run")
@click.argument("cases", nargs=-1, required=True, type=click.Path(file_okay=False, path_type=Path))
@click.option("--np", "n_procs", type=int, default=None, help="Cores per case (default: each case's own).")
@click.option("--jobs", type=int, default=1, show_default=True, help="Cases run at the same time.")
@click.option("--force", is_flag=True, help="Run cases again even if they finished with the same inputs.")
@json_option
def run_command(cases, n_procs, jobs, force, json_out):
    """Mesh, check and solve cases, with a progress bar; failures are reported, not fatal."""
    from cfd_cases.results import case_result, summary_line
    from cfd_cases.runner import openfoam_environment, run_case

    for case in cases:
        if not (case / "case.json").is_file():
            fail("CASES", str(case), "is not a case folder (no case.json)")
    if jobs < 1:
        fail("--jobs", jobs, "must be at least 1")
    if n_procs is not None and n_procs < 1:
        fail("--np", n_procs, "must be at least 1")
    cores = os.cpu_count() or 1
    width = n_procs or max(json.loads((c / "case.json").read_text())["inputs"]["n_procs"] for c in cases)
    if jobs * width > cores:
        fail("--jobs", jobs, f"{jobs} cases x {width} cores exceed this machine's {cores} cores")
    openfoam_environment()
    outcomes = {}
    log = ItemLog(json_out)
    with progress(json_out) as bar:
        overall = bar.add_task(f"{len(cases)} case(s)", total=len(cases))
        tasks = {case: bar.add_task(f"{case.name}: waiting", total=None) for case in cases}

        def one(case):
            def report(step, iteration, cap):
                text = f"{case.name}: {step}" + (f" iteration {iteration}/{cap}" if iteration else "")
                bar.update(tasks[case], description=text, total=cap if iteration else None,
                           completed=iteration or 0)
            outcome = run_case(case, n_procs=n_procs, force=force, on_progress=report)
            bar.update(tasks[case], description=f"{case.name}: {outcome.status}")
            bar.update(overall, advance=1)
            log(summary_line(case_result(case), f"case {case.name}")
                + (" (finished before with the same inputs, not rerun)" if outcome.skipped else ""))
            return outcome

        with ThreadPoolExecutor(max_workers=jobs) as pool:
            for outcome in pool.map(one, cases):
                outcomes[outcome.case] = outcome
    results = []
    for case in cases:
        result = case_result(case)
        result["skipped"] = outcomes[case].skipped
        results.append(result)
    emit({"cases": results}, json_out, render=_render_results)


@cfd_group.command("forces")
@click.argument("case", type=click.Path(file_okay=False, path_type=Path))
@json_option
def forces_command(case, json_out):
    """Status, drag and C_d of a case (means over the stopping window)."""
    from cfd_cases.results import case_result

    if not (case / "case.json").is_file():
        fail("CASE", str(case), "is not a case folder (no case.json)")
    emit(case_result(case), json_out, title=f"case {case}")


@cfd_group.command("mesh-study")
@click.argument("case", type=click.Path(file_okay=False, path_type=Path))
@click.option("--levels", type=int, default=3, show_default=True, help="Meshes in the study (>= 3).")
@click.option("--ratio", type=float, default=1.5, show_default=True,
              help="Cell-size ratio between neighbouring levels; CASE is the finest.")
@click.option("--np", "n_procs", type=int, default=None, help="Cores per case (default: the case's own).")
@json_option
def mesh_study_command(case, levels, ratio, n_procs, json_out):
    """Run CASE on coarser copies of its mesh and report C_d, observed order and GCI."""
    from cfd_cases.mesh_study import run_mesh_study
    from cfd_cases.results import summary_line
    from cfd_cases.runner import openfoam_environment

    if not (case / "case.json").is_file():
        fail("CASE", str(case), "is not a case folder (no case.json)")
    openfoam_environment()
    with design_errors({"levels": "--levels", "ratio": "--ratio"}), progress(json_out) as bar:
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


# ---------------------------------------------------------------------------
# Batches on a cluster: submit, status, collect


class TimeLimitType(click.ParamType):
    """A wall-time limit in seconds: Slurm's ``HH:MM:SS`` (``D-HH:MM:SS``,
    ``MM:SS``...) or a time with a unit (``90min``, ``2h``); a bare number is
    in minutes, as for ``sbatch --time``."""

    name = "time"

    def convert(self, value, param, ctx):
        from aerotail.units import UnitError, parse_quantity
        from cfd_cases.slurm import parse_time_limit

        text = str(value).strip()
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            seconds = float(value)
        elif re.fullmatch(r"[0-9:-]+", text):
            try:
                seconds = parse_time_limit(text)
            except ValueError as exc:
                fail(option_label(param), None, str(exc))
        else:
            try:
                seconds = parse_quantity(text, "time", "min")
            except UnitError as exc:
                fail(option_label(param), value, f"{exc} (or give Slurm's HH:MM:SS)")
        if not seconds > 0:
            fail(option_label(param), value, "must be positive")
        return seconds


def _task_command(ntasks: int) -> list[str]:
    """What an array task runs before the case folder: this interpreter's
    ``aerotail cfd run`` with the task's MPI width."""
    return [sys.executable, "-m", "aerotail.cli", "cfd", "run", "--np", str(ntasks)]


def _names(paths) -> str:
    return ", ".join(Path(p).name for p in paths) or "-"


def _render_submit(console: Console, record: dict) -> None:
    if record["dry_run"]:
        head = f"dry run: wrote {record['script']}, submitted nothing" if record["script"] else "dry run"
    elif record["job_id"]:
        head = f"submitted job array {record['job_id']} ({len(record['submitted'])} task(s)), script {record['script']}"
    else:
        head = "nothing to submit"
    console.print(head)
    console.print(f"to run: {_names(record['submitted'])}")
    console.print(f"finished, not rerun: {_names(record['finished'])}")
    if record["in_flight"]:
        console.print(f"still queued or running, not resubmitted: {_names(record['in_flight'])}")
    console.print(f"batch folder: {record['batch_dir']} (aerotail cfd status {record['batch_dir']})")


@cfd_group.command("submit")
@click.argument("cases", nargs=-1, type=click.Path(file_okay=False, path_type=Path))
@click.option("--slurm", "use_slurm", is_flag=True, help="Submit to Slurm (the only scheduler so far).")
@click.option("--partition", default=None, help="Slurm partition (default: the cluster's default).")
@click.option("--ntasks-per-case", type=int, default=1, show_default=True,
              help="MPI ranks of each case's solver, on one node.")
@click.option("--max-parallel", type=int, default=None, help="Cases running at once (default: no limit).")
@click.option("--time", "time_limit_s", type=TimeLimitType(), default="1h", show_default=True,
              help="Wall-time limit of each case's task: HH:MM:SS, D-HH:MM:SS or a time with a unit "
                   "(90min, 2h); a bare number is in minutes.")
@click.option("--batch-dir", type=click.Path(file_okay=False, path_type=Path), default=None,
              help="Folder of batch.json, submit.sbatch and the task logs (default: the cases' common folder).")
@click.option("--dry-run", is_flag=True, help="Write the job script, submit nothing.")
@json_option
def submit_command(cases, use_slurm, partition, ntasks_per_case, max_parallel, time_limit_s, batch_dir,
                   dry_run, json_out):
    """Submit cases as one Slurm job array; again, only the cases not yet finished.

    Each array task runs one case with `aerotail cfd run` (this Python, so its
    virtual environment must be visible on the nodes) and leaves the case's
    status.json consistent: a task cancelled or out of time marks it failed.
    With only --batch-dir, the cases recorded there are submitted again.
    """
    from cfd_cases.slurm import BatchOptions, batch_cases, default_batch_dir, submit

    if not use_slurm:
        fail("--slurm", None, "give --slurm: Slurm is the only scheduler 'cfd submit' supports")
    for case in cases:
        if not (case / "case.json").is_file():
            fail("CASES", str(case), "is not a case folder (no case.json)")
    if not cases and batch_dir is None:
        fail("CASES", None, "give case folders, or --batch-dir of an earlier batch to submit again")
    if not cases and not (batch_dir / "batch.json").is_file():
        fail("--batch-dir", str(batch_dir), "holds no batch.json; give the case folders")
    if ntasks_per_case < 1:
        fail("--ntasks-per-case", ntasks_per_case, "must be at least 1")
    if max_parallel is not None and max_parallel < 1:
        fail("--max-parallel", max_parallel, "must be at least 1")
    field_to_option = {"partition": "--partition", "batch_dir": "--batch-dir", "cases": "CASES",
                       "time_limit_s": "--time"}
    with design_errors(field_to_option):
        options = BatchOptions(ntasks_per_case=ntasks_per_case, max_parallel=max_parallel,
                               time_limit_s=time_limit_s, partition=partition)
        folder = batch_dir if batch_dir is not None else default_batch_dir(cases)
        if not cases:
            cases = tuple(batch_cases(folder))
        record = submit(folder, cases, options, _task_command(ntasks_per_case), dry_run=dry_run)
    emit(record, json_out, render=_render_submit)


def _render_status(console: Console, record: dict) -> None:
    counts = record["counts"]
    table = Table(title=f"batch {record['batch_dir']} ({record['scheduler']}): "
                        + ", ".join(f"{n} {state}" for state, n in counts.items()))
    for col in ("case", "state", "status file", "Slurm task", "Slurm state", "step / reason"):
        table.add_column(col)
    for c in record["cases"]:
        table.add_row(c["name"], c["state"], c["status"], c["slurm_task"] or "-", c["slurm_state"] or "-",
                      c["reason"] or (c["step"] if c["state"] == "running" else "") or "")
    console.print(table)
    for c in record["cases"]:
        if c["state"] == "failed" and c["log_tail"]:
            console.print(f"{c['name']}: last lines of {c['log']}")
            for line in c["log_tail"]:
                console.print(f"    {line}", markup=False, highlight=False)


@cfd_group.command("status")
@click.argument("batch_dir", type=click.Path(file_okay=False, path_type=Path))
@json_option
def status_command(batch_dir, json_out):
    """Each case of a submitted batch: pending, running, done or failed (with its log's tail)."""
    from cfd_cases.slurm import batch_status

    if not (batch_dir / "batch.json").is_file():
        fail("BATCH_DIR", str(batch_dir), "holds no batch.json: not a submitted batch")
    with design_errors({"batch_dir": "BATCH_DIR"}):
        record = batch_status(batch_dir)
    emit(record, json_out, render=_render_status)


#: Columns of ``cfd collect``'s full table.
COLLECT_COLUMNS = ("design", "status", "cd", "cd_window_std", "cd_source", "frontal_area_m2", "iterations",
                   "cells", "wall_time_s", "reason", "case")


def _frame_cells(design: dict | None) -> dict:
    """The frame columns of ``aerotail rank``'s CSV from a T-frame DI's design record, else empty."""
    try:
        if design.get("kind") != "t-frame-di":
            return {}
        frame = design["inputs"]["frame"]
        return {"ribs": frame["n_ribs"], "rim_m": frame["rim_m"], "frame_length_m": frame["frame_length_m"],
                "section_diameter_m": frame["section_diameter_m"], "style": design["inputs"]["style"]}
    except (AttributeError, KeyError, TypeError):
        return {}


def _csv_cell(value) -> str:
    if value is None:
        return ""
    if isinstance(value, float):
        return repr(value)
    return str(value)


def _results_csv(rows: list[dict], table_format: str) -> str:
    import csv
    import io

    from aerotail.rank_inputs import RESULTS_COLUMNS

    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    if table_format == "rank":
        writer.writerow(RESULTS_COLUMNS)
        for row in rows:
            frame = _frame_cells(row["design_record"])
            # rank checks frontal_area_m2 against the frame's own area: give it only with the frame.
            cells = {"design": row["design"], "cd": row["cd"], **frame,
                     "frontal_area_m2": row["frontal_area_m2"] if frame else None}
            writer.writerow([_csv_cell(cells.get(c)) for c in RESULTS_COLUMNS])
    else:
        writer.writerow(COLLECT_COLUMNS)
        for row in rows:
            writer.writerow([_csv_cell(row.get(c)) for c in COLLECT_COLUMNS])
    return buffer.getvalue()


def _render_collect(console: Console, record: dict) -> None:
    table = Table(title=f"{len(record['rows'])} case(s) of {record['batch_dir']} -> {record['out']}")
    for col in ("design", "status", "C_d", "iterations", "cells", "note"):
        table.add_column(col)
    for r in record["rows"]:
        table.add_row(r["design"], r["status"], f"{r['cd']:.4f}" if r["cd"] is not None else "-",
                      str(r["iterations"] or "-"), str(r["cells"] or "-"), r["reason"] or "")
    console.print(table)


@cfd_group.command("collect")
@click.argument("batch_dir", type=click.Path(file_okay=False, path_type=Path))
@click.option("--out", "out_path", type=click.Path(dir_okay=False, path_type=Path), default=None,
              help="CSV to write (default: BATCH_DIR/results.csv).")
@click.option("--format", "table_format", type=click.Choice(["full", "rank"]), default="full", show_default=True,
              help="full: design, status, cd, cd_source, frontal_area_m2, iterations, cells, case...; "
                   "rank: only the columns 'aerotail rank' reads (it refuses any other).")
@json_option
def collect_command(batch_dir, out_path, table_format, json_out):
    """Read every case of a batch into one results table; unfinished cases keep their state, no C_d.

    'aerotail rank' refuses the full table's extra columns: give it the
    --format rank table, or the batch folder itself when it holds the cases.
    """
    from cfd_cases.slurm import collect
    from geomtools.export import atomic_write_text

    if not (batch_dir / "batch.json").is_file():
        fail("BATCH_DIR", str(batch_dir), "holds no batch.json: not a submitted batch")
    with design_errors({"batch_dir": "BATCH_DIR"}):
        rows = collect(batch_dir)
    out_path = out_path or batch_dir / "results.csv"
    atomic_write_text(out_path, _results_csv(rows, table_format))
    emit({"batch_dir": str(batch_dir.resolve()), "out": str(out_path), "format": table_format,
          "rows": [{k: v for k, v in r.items() if k != "design_record"} for r in rows]},
         json_out, render=_render_collect)
