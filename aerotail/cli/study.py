"""``aerotail study``: run a whole design study from one file (or the built-in one)."""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import click
from rich.console import Console
from rich.markup import escape
from rich.table import Table

from aerotail.cli._common import OUT_FOLDER, ItemLog, claimed, emit, fail, json_option, overwrite_option, progress
from aerotail.cli.rank import METRIC_HEADS
from aerotail.study import STUDY_OUTPUT, run_study, write_study_report
from aerotail.studyfile import StudyFileError, default_study, load_study
from geomtools.errors import AerotailError

__all__ = ["study_group"]


@click.group("study")
def study_group():
    """Whole design studies: limits to ranked designs, CFD, gears, prints and a report."""


def _words(status) -> str:
    """A design's or a case's status in words (``no_cd`` -> ``no C_d``, ``-`` for none)."""
    if not status:
        return "-"
    return {"no_cd": "no C_d"}.get(str(status), str(status).replace("_", " "))


def _render(console: Console, record: dict) -> None:
    best = record["frame_optimisation"].get("best")
    if best:
        console.print(f"best frame: n = {best['n_ribs']}, b = {best['rim_m'] * 100:.3f} cm, "
                      f"A = {best['area_m2'] * 1e4:.2f} cm^2")
    ranking = record.get("ranking") or {}
    metric = ranking.get("metric")
    table = Table(title=f"ranking by {METRIC_HEADS.get(metric, metric or '-')} torque")
    # The CFD torque of the spinning tail when the study ran tail cases.
    tails = bool((record.get("cfd") or {}).get("tail_cases"))
    for col in ("rank", "design", "status", "C_d", "C_d source", "point mN m", "distributed mN m",
                "mass-avg mN m", *(("cfd mN m", "tail case") if tails else ())):
        table.add_column(col)

    def mnm(value):
        return "-" if value is None else f"{value * 1e3:.2f}"

    for row in ranking.get("rows", []):
        table.add_row("-" if row.get("rank") is None else str(row["rank"]), row["design"],
                      _words(row["status"]), "-" if row.get("cd") is None else f"{row['cd']:.3f}",
                      str(row.get("cd_source") or "-"), mnm(row.get("tau_point_Nm")),
                      mnm(row.get("tau_distributed_Nm")), mnm(row.get("tau_amv_Nm")),
                      *((mnm(row.get("tau_cfd_Nm")), _words(row.get("cfd_status"))) if tails else ()))
    console.print(table)
    agreement = ranking.get("agreement")
    if agreement:
        console.print(escape(agreement.get("text", "")))
    cfd = record.get("cfd", {})
    console.print(escape(f"CFD: {cfd.get('note', '-')}"))
    gears = record.get("gears", {})
    if gears.get("enabled"):
        wr = gears.get("working_range_rad")
        span = "-" if not wr else f"{math.degrees(wr[0]):.1f} to {math.degrees(wr[1]):.1f} deg"
        console.print(f"gear pair: {gears.get('status')}, working range {span}")
    prints = record.get("prints", {})
    if prints.get("parts"):
        sliced = sum(1 for p in prints["parts"] if p.get("sliced"))
        console.print(f"prints: {sliced} of {len(prints['parts'])} parts sliced")
    for line in record.get("warnings", []):
        console.print(f"[yellow]warning:[/yellow] {escape(line)}")
    console.print(f"report: {record['report']['html']}")


class _Bars:
    """Study progress: rich bars on a terminal, one per running stage, and one
    line per finished item in a log (:class:`aerotail.cli._common.ItemLog`);
    silent with --json.  Stages report from threads of their own."""

    def __init__(self, bar, log):
        self.bar = bar
        self.log = log

    def stage(self, name, total):
        return _StageBar(self, self.bar.add_task(name, total=total), name, total)


class _StageBar:
    """One stage's bar, hidden after its last step."""

    def __init__(self, bars: _Bars, task, name: str, total: int | None):
        self.bars, self.task, self.name, self.left = bars, task, name, total

    def step(self, description):
        self.bars.bar.update(self.task, advance=1, description=f"{self.name}: {description}")
        if self.left is not None:
            self.left -= 1
            if self.left <= 0:
                self.bars.bar.update(self.task, visible=False)
        self.bars.log(description)

    def detail(self, description):
        self.bars.bar.update(self.task, description=f"{self.name}: {description}")


@study_group.command("run")
@click.argument("study_file", required=False, type=click.Path(dir_okay=False, path_type=Path))
@click.option("--out", "out_dir", type=OUT_FOLDER, default=Path("study-out"),
              show_default=True, help="Folder for the study's results: new, empty, or an earlier run's "
                                      "of a study (re-run: only what changed is redone).")
@click.option("--no-preview", is_flag=True, help="Skip the rendered previews of the designs.")
@click.option("--no-cfd", is_flag=True, help="Do not run CFD cases, even when OpenFOAM is installed.")
@overwrite_option
@json_option
def run_command(study_file, out_dir, no_preview, no_cfd, overwrite, json_out):
    """Run a study file, or the built-in published study without one.

    Every stage runs into OUT: frame optimisation, design geometry, CFD cases
    (when OpenFOAM is installed), ranking, the gear pair, print parts and
    their slicer checks, and report.html / report.md.  A re-run does only the
    work whose inputs changed; a killed run resumes.
    """
    try:
        spec = default_study() if study_file is None else load_study(study_file)
    except StudyFileError as exc:
        fail(None, None, str(exc))
    if no_cfd:
        spec = replace(spec, cfd=replace(spec.cfd, run=False))
    try:
        with claimed(out_dir, STUDY_OUTPUT, overwrite), progress(json_out) as bar:
            summary = run_study(spec, out_dir, preview=not no_preview,
                                    progress=_Bars(bar, ItemLog(json_out)))
    except AerotailError as exc:
        fail(None, None, str(exc))
    emit(summary, json_out, render=_render)


@study_group.command("report")
@click.argument("out_dir", metavar="STUDY_FOLDER", type=click.Path(file_okay=False, path_type=Path))
@json_option
def report_command(out_dir, json_out):
    """Write report.html and report.md of a finished study again, from its study.json.

    No stage runs: the report is made from the study's record, its pictures
    and files, so it takes seconds (after an upgrade, for instance).
    """
    try:
        paths = write_study_report(out_dir)
    except AerotailError as exc:
        fail(None, None, str(exc))
    emit({"html": str(paths["html"]), "markdown": str(paths["markdown"])}, json_out,
         render=lambda console, record: console.print(f"report: {record['html']}\nmarkdown: {record['markdown']}"))
