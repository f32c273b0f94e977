"""``aerotail cfd submit``, ``status`` and ``collect``: batches of cases on a Slurm cluster."""

from __future__ import annotations

import csv
import io
import re
import shlex
import sys
from pathlib import Path

import click
from rich.console import Console
from rich.table import Table

from aerotail.cli._common import design_errors, emit, fail, json_option, option_label
from aerotail.cli.cfd_options import (
    PathText,
    batch_folder,
    case_folder,
    count_help,
    count_type,
    output_file,
    path_kind,
    record_errors,
)
from cfd_cases.records import CaseStatus, read_case_record
from cfd_cases.slurm import (
    BATCH_FILE,
    TIME_FORMS,
    TIME_LIMIT_RANGE_S,
    BatchOptions,
    BatchState,
    batch_cases,
    batch_status,
    collect,
    default_batch_dir,
    format_time_limit,
    parse_time_limit,
    submit,
)
from drag_inducers.ranking.inputs import RESULTS_COLUMNS
from geomtools.atomic import atomic_write_text
from geomtools.errors import InvalidDesign
from geomtools.units import UnitError, parse_quantity

__all__ = ["collect_command", "status_command", "submit_command"]


class TimeLimitType(click.ParamType):
    """A wall-time limit in seconds: one of Slurm's forms (``MM``, ``MM:SS``,
    ``HH:MM:SS``, ``D-HH``, ``D-HH:MM``, ``D-HH:MM:SS``) or a time with a unit
    (``90min``, ``2h``); a bare number is in minutes, as for ``sbatch
    --time``.  From a minute to 365 days
    (``cfd_cases.slurm.TIME_LIMIT_RANGE_S``)."""

    name = "time"

    def convert(self, value, param, ctx):
        option = option_label(param)
        text = str(value).strip()
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            seconds = float(value)
        elif re.fullmatch(r"[0-9:-]+", text):
            try:
                seconds = parse_time_limit(text)
            except InvalidDesign as exc:
                fail(option, value, str(exc).removeprefix(f"time limit {text!r}: ").removeprefix(
                    f"time limit {text!r} "))
        else:
            try:
                seconds = parse_quantity(text, "time", "min")
            except UnitError as exc:
                fail(option, value, f"{exc} (or give one of Slurm's forms {TIME_FORMS})")
        low, high = TIME_LIMIT_RANGE_S
        if not seconds > 0:
            fail(option, value, "must be positive")
        if not low <= seconds <= high:
            fail(option, value, f"must be from {format_time_limit(low)} (a minute) to "
                                f"{format_time_limit(high)} (365 days)")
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
    console.print(f"{'would run' if record['dry_run'] else 'to run'}: {_names(record['submitted'])}")
    console.print(f"finished, not rerun: {_names(record['finished'])}")
    if record["in_flight"]:
        console.print(f"still queued or running, not resubmitted: {_names(record['in_flight'])}")
    folder = record["batch_dir"]
    status = f"aerotail cfd status {shlex.quote(folder)}"
    if (Path(folder) / BATCH_FILE).is_file():
        console.print(f"batch folder: {folder} ({status})", markup=False)
    else:
        # A dry run records no batch: the status command would find none.
        console.print(f"batch folder: {folder}, no batch recorded yet: the same command without --dry-run "
                      f"submits it, and then '{status}' follows it", markup=False)


@click.command("submit")
@click.argument("cases", nargs=-1, type=PathText("folder"))
@click.option("--slurm", "use_slurm", is_flag=True, help="Submit to Slurm (the only scheduler so far).")
@click.option("--partition", default=None,
              help="Slurm partition: letters, digits and ._- (default: the cluster's default).")
@click.option("--ntasks-per-case", type=count_type("--ntasks-per-case"), default=1, show_default=True,
              help=count_help("--ntasks-per-case", "MPI ranks of each case's solver, on one node."))
@click.option("--max-parallel", type=count_type("--max-parallel"), default=None,
              help=count_help("--max-parallel", "Cases running at once (default: no limit)."))
@click.option("--time", "time_limit_s", type=TimeLimitType(), default="1h", show_default=True,
              help="Wall-time limit of each case's task, from 1 minute to 365 days: Slurm's MM, MM:SS, "
                   "HH:MM:SS, D-HH, D-HH:MM or D-HH:MM:SS (minutes and seconds below 60 after the first "
                   "field, hours below 24 after a day count; 90 and 36:00:00 are fine), or a time with a "
                   "unit (90min, 2h); a bare number is in minutes.")
@click.option("--batch-dir", type=PathText("folder"), default=None,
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
    if not use_slurm:
        fail("--slurm", None, "give --slurm: Slurm is the only scheduler 'cfd submit' supports")
    for case in cases:
        case_folder("CASES", case)
    if batch_dir is not None and path_kind("--batch-dir", batch_dir) == "file":
        fail("--batch-dir", str(batch_dir), "is a file, not a folder")
    if not cases and batch_dir is None:
        fail("CASES", None, "give case folders, or --batch-dir of an earlier batch to submit again")
    if not cases:
        batch_folder("--batch-dir", batch_dir)
    with record_errors("CASES"):
        for case in cases:
            read_case_record(case)
            CaseStatus.from_record(case)
    field_to_option = {"partition": "--partition", "batch_dir": "--batch-dir", "cases": "CASES",
                       "time_limit_s": "--time", "ntasks_per_case": "--ntasks-per-case",
                       "max_parallel": "--max-parallel"}
    with design_errors(field_to_option), record_errors("--batch-dir"):
        options = BatchOptions(ntasks_per_case=ntasks_per_case, max_parallel=max_parallel,
                               time_limit_s=time_limit_s, partition=partition)
        folder = batch_dir if batch_dir is not None else default_batch_dir(cases)
        if not cases:
            cases = tuple(batch_cases(folder))
        try:
            record = submit(folder, cases, options, _task_command(ntasks_per_case), dry_run=dry_run)
        except OSError as exc:
            fail("--batch-dir", str(folder), f"cannot be written ({(exc.strerror or str(exc)).lower()})")
    emit(record, json_out, render=_render_submit)


def _render_status(console: Console, record: dict) -> None:
    counts = record["counts"]
    table = Table(title=f"batch {record['batch_dir']} ({record['scheduler']}): "
                        + ", ".join(f"{n} {state}" for state, n in counts.items()))
    for col in ("case", "state", "status file", "Slurm task", "Slurm state", "step / reason"):
        table.add_column(col)
    for c in record["cases"]:
        table.add_row(c["name"], str(c["state"]).replace("_", " "), str(c["status"]).replace("_", " "),
                      c["slurm_task"] or "-", c["slurm_state"] or "-",
                      c["reason"] or (c["step"] if c["state"] == BatchState.RUNNING else "") or "")
    console.print(table)
    for c in record["cases"]:
        if c["state"] == BatchState.FAILED and c["log_tail"]:
            console.print(f"{c['name']}: last lines of {c['log']}")
            for line in c["log_tail"]:
                console.print(f"    {line}", markup=False, highlight=False)


@click.command("status")
@click.argument("batch_dir", type=PathText("folder"))
@json_option
def status_command(batch_dir, json_out):
    """Each case of a submitted batch: pending, running, done or failed (with its log's tail)."""
    batch_folder("BATCH_DIR", batch_dir)
    with design_errors({"batch_dir": "BATCH_DIR"}), record_errors("BATCH_DIR"):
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


@click.command("collect")
@click.argument("batch_dir", type=PathText("folder"))
@click.option("--out", "out_path", type=PathText("file"), default=None,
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
    batch_folder("BATCH_DIR", batch_dir)
    if out_path is not None:
        output_file("--out", out_path)
    with design_errors({"batch_dir": "BATCH_DIR"}), record_errors("BATCH_DIR"):
        rows = collect(batch_dir)
    out_path = out_path or batch_dir / "results.csv"
    try:
        atomic_write_text(out_path, _results_csv(rows, table_format))
    except OSError as exc:
        fail("--out", str(out_path), f"cannot be written ({(exc.strerror or str(exc)).lower()})")
    emit({"batch_dir": str(batch_dir.resolve()), "out": str(out_path), "format": table_format,
          "rows": [{k: v for k, v in r.items() if k != "design_record"} for r in rows]},
         json_out, render=_render_collect)
