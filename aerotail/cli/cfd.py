"""``aerotail cfd``: OpenFOAM wind-tunnel cases: write, run, read back.

Every input is checked before anything is written or run, and refused in one
line naming the option and the value (exit status 2):

- counts have ranges (:data:`COUNT_RANGES`, stated in each option's help);
- ``--set`` values are typed by the setting they override and checked
  against :data:`cfd_cases.spec.SETTING_RANGES`;
- ``--design`` must be a design record whose body STL exists; ``--stl`` and
  the body of a design must be a readable STL of one closed, consistently
  oriented solid that does not pass through itself;
- the case folders, ``status.json``, ``case.json`` and ``batch.json`` a
  command reads are checked field by field
  (:mod:`cfd_cases.records`), and a broken one is named;
- ``--out`` follows the output-folder rule (:mod:`geomtools.outdir`).
"""

from __future__ import annotations

import json
import math
import os
import re
import stat
import sys
from collections.abc import Iterator
from concurrent.futures import ThreadPoolExecutor
from contextlib import contextmanager
from pathlib import Path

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
    option_label,
    progress,
    quantity_option,
)
from geomtools.errors import InvalidDesign, MeshDefect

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

#: Ranges of the count options, ends included.  Cores of a case: the
#: decomposition's limit (``cfd_cases.spec.CfdCaseSpec``); cases at once:
#: bounded again by this machine's cores; meshes of a study:
#: ``cfd_cases.mesh_study.LEVELS_RANGE``; Slurm counts:
#: ``cfd_cases.slurm.COUNT_RANGES``.
COUNT_RANGES = {"--np": (1, 256), "--jobs": (1, 256), "--levels": (3, 6), "--ntasks-per-case": (1, 256),
                "--max-parallel": (1, 100_000)}


class CountType(click.types.IntParamType):
    """A whole number within a range, refused in one line otherwise."""

    def __init__(self, low: int, high: int):
        self.low = low
        self.high = high

    def convert(self, value, param, ctx):
        if isinstance(value, int) and not isinstance(value, bool):
            number = value
        else:
            text = str(value).strip()
            if not re.fullmatch(r"[+-]?[0-9]+", text):
                fail(option_label(param), value, f"must be a whole number from {self.low} to {self.high}")
            number = int(text)
        if not self.low <= number <= self.high:
            fail(option_label(param), value, f"must be from {self.low} to {self.high}")
        return number


class PathText(click.ParamType):
    """A path as given, refused when empty (click would read ``''`` as the
    current directory); whether it exists is for the command to say."""

    def __init__(self, what: str):
        self.name = what

    def convert(self, value, param, ctx):
        if isinstance(value, Path):
            return value
        if not str(value).strip():
            fail(option_label(param), value, f"is empty; name a {self.name}")
        return Path(value)


def _count(option: str) -> CountType:
    return CountType(*COUNT_RANGES[option])


def _count_help(option: str, text: str) -> str:
    low, high = COUNT_RANGES[option]
    return f"{text} [{low} to {high}]"


@click.group("cfd")
def cfd_group():
    """OpenFOAM cases of drag inducers in a wind tunnel."""


@contextmanager
def _record_errors(label: str) -> Iterator[None]:
    """Refuse a broken record file or body STL in the block as one line against ``label``."""
    from cfd_cases.records import RecordFileError
    from geomtools.export import StlFileError

    try:
        yield
    except (RecordFileError, StlFileError) as exc:
        fail(label, str(exc.path), exc.reason)


def _path_kind(label: str, path: Path) -> str:
    """``"folder"``, ``"file"`` or ``"missing"`` for ``path``; a path the system
    refuses to look at (a name too long, a folder without permission) is
    refused against ``label``."""
    try:
        mode = path.stat().st_mode
    except (FileNotFoundError, NotADirectoryError):
        return "missing"
    except OSError as exc:
        fail(label, str(path), f"cannot be used ({(exc.strerror or str(exc)).lower()})")
    return "folder" if stat.S_ISDIR(mode) else "file"


def _case_folder(label: str, case: Path) -> Path:
    """``case`` if it is a case folder (it holds ``case.json``), else refused against ``label``."""
    kind = _path_kind(label, case)
    if kind == "missing":
        fail(label, str(case), "no such folder")
    if kind == "file":
        fail(label, str(case), "is a file, not a case folder")
    if _path_kind(label, case / "case.json") != "file":
        fail(label, str(case), "is not a case folder (no case.json)")
    return case


def _batch_folder(label: str, batch_dir: Path) -> Path:
    """``batch_dir`` if it holds a ``batch.json``, else refused against ``label``."""
    kind = _path_kind(label, batch_dir)
    if kind != "folder":
        fail(label, str(batch_dir), "no such folder" if kind == "missing" else "is a file, not a folder")
    if _path_kind(label, batch_dir / "batch.json") != "file":
        fail(label, str(batch_dir), "holds no batch.json: not a submitted batch")
    return batch_dir


def _output_file(label: str, path: Path) -> Path:
    """``path`` if a file can be written there: not a folder, in a folder that is one (or can be made)."""
    if _path_kind(label, path) == "folder":
        fail(label, str(path), "is a folder; name the file to write")
    for parent in path.parents:
        kind = _path_kind(label, parent)
        if kind == "file":
            fail(label, str(path), f"cannot be written: {parent} is a file, not a folder")
        if kind == "folder":
            break
    return path


def _parse_settings(settings) -> dict:
    """``--set NAME=VALUE`` items as typed overrides (the last of a name wins)."""
    from cfd_cases.spec import parse_setting

    values = {}
    for item in settings:
        key, sep, text = item.partition("=")
        if not sep or not key.strip():
            fail("--set", item, "expected NAME=VALUE")
        name = key.strip().replace("-", "_")
        with design_errors({name: f"--set {name}"}):
            values[name] = parse_setting(name, text)
    return values


def _is_stl_bytes(data: bytes) -> bool:
    """Whether ``data`` looks like an STL file (a binary one by its size, an ASCII one by its start)."""
    if len(data) >= 84 and len(data) == 84 + 50 * int.from_bytes(data[80:84], "little"):
        return True
    return data.lstrip()[:5].lower() == b"solid"


def _reject_constant(name: str):
    """Refuse the ``NaN`` and ``Infinity`` Python's JSON reader would accept."""
    raise ValueError(f"{name} is not a JSON number")


def _read_design(path: Path, frontal_area_m2, ref_length_m):
    """The design record at ``path``, its body (metres) and the reference area and length.

    Options given on the command line win over the record's values.  Every
    fault is refused against ``--design``, naming the file.
    """
    from geomtools.export import StlFileError, read_stl

    option = "--design"
    shown = str(path)
    kind = _path_kind(option, path)
    if kind == "folder":
        hint = f"; give {path / 'design.json'}" if _path_kind(option, path / "design.json") == "file" else ""
        fail(option, shown, f"is a folder, not a design record (design.json){hint}")
    if kind == "missing":
        fail(option, shown, "no such file")
    try:
        data = path.read_bytes()
    except OSError as exc:
        fail(option, shown, f"cannot be read ({(exc.strerror or str(exc)).lower()})")
    if not data.strip():
        fail(option, shown, f"is empty ({len(data)} bytes), not a design record (design.json)")
    if _is_stl_bytes(data):
        fail(option, shown, "is an STL file, not a design record: give it with --stl "
                            "(with --frontal-area and --ref-length)")
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        fail(option, shown, f"is not a text file (byte {exc.start} is not UTF-8), not a design record (design.json)")
    try:
        design = json.loads(text, parse_constant=_reject_constant)
    except json.JSONDecodeError as exc:
        fail(option, shown, f"is not valid JSON ({exc.msg}: line {exc.lineno} column {exc.colno})")
    except ValueError as exc:
        fail(option, shown, f"is not valid JSON ({exc})")
    except RecursionError:
        fail(option, shown, "is not valid JSON (nested too deeply)")
    if not isinstance(design, dict):
        held = {list: "a list", str: "a string", bool: "a boolean", int: "a number", float: "a number"}.get(
            type(design), "null")
        fail(option, shown, f"holds {held}, not a design record (an object with 'files' and the reference "
                            "area and length)")
    files = design.get("files")
    body_record = files.get("di") if isinstance(files, dict) else None
    if not isinstance(body_record, dict):
        fail(option, shown, "is not a design record with a CFD body: it has no 'files.di' entry "
                            "(aerotail di build and di shape write one)")
    body_file, unit = body_record.get("file"), body_record.get("unit")
    if not isinstance(body_file, str) or not body_file.strip():
        fail(option, shown, f"'files.di.file' must name the body STL, got {json.dumps(body_file)}")
    if unit not in ("mm", "m"):
        fail(option, shown, f"'files.di.unit' must be \"mm\" or \"m\", got {json.dumps(unit)}")
    given = {"reference_area_m2": frontal_area_m2, "reference_length_m": ref_length_m}
    values = {}
    for key, value in given.items():
        if value is None:
            value = design.get(key)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not (
                    math.isfinite(value) and value > 0):
                what = "missing" if key not in design else f"{json.dumps(value)}, not a positive number"
                option_for = "--frontal-area" if key == "reference_area_m2" else "--ref-length"
                fail(option, shown, f"'{key}' is {what}; give {option_for}")
        values[key] = float(value)
    body_path = path.parent / body_file
    if _path_kind(option, body_path) == "missing":
        fail(option, shown, f"names the body {body_file!r}, but {body_path} does not exist")
    try:
        body = read_stl(body_path, unit, field="design")
    except StlFileError as exc:
        fail(option, shown, f"its body {body_path}: {exc.reason}")
    return design, body, body_path, values["reference_area_m2"], values["reference_length_m"]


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
                   "2 to 10000, surface_level 0 to 7, wake_level 0 to 6, base_cells_per_length 0.25 to 64, "
                   "cells_between_levels 1 to 10, relaxation_u and relaxation_turbulence below 2, "
                   "turbulence_intensity up to 1, cd_tolerance up to 1.")
@click.option("--np", "n_procs", type=_count("--np"), default=1, show_default=True,
              help=_count_help("--np", "Cores of the solver run."))
@click.option("--name", default=None,
              help="Case name: letters, digits and ._- (default: the output folder's name).")
@click.option("--out", "out_dir", type=OUT_FOLDER, required=True,
              help="Case folder to write: new, empty, or a case folder (with --overwrite).")
@click.option("--overwrite", is_flag=True,
              help="Replace the case in --out; a folder holding anything but a case is never emptied.")
@json_option
def case_command(design_path, stl_path, stl_unit, frontal_area_m2, ref_length_m, speed_m_per_s, preset,
                 settings, n_procs, name, out_dir, overwrite, json_out):
    """Write a complete OpenFOAM case for a design's body or any closed STL."""
    from cfd_cases.spec import CfdCaseSpec
    from cfd_cases.spec import preset as make_preset
    from cfd_cases.writer import write_case
    from geomtools.export import StlFileError, read_stl

    if (design_path is None) == (stl_path is None):
        fail("--design", None, "give exactly one of --design and --stl")
    overrides = _parse_settings(settings)
    fields = {**FIELD_TO_OPTION, **{k: f"--set {k}" for k in overrides}}
    design = None
    if design_path is not None:
        # Sizes taken from the design record are the record's fault, not an option's.
        if frontal_area_m2 is None:
            fields["frontal_area_m2"] = "--design"
        if ref_length_m is None:
            fields["ref_length_m"] = "--design"
        design, body, body_path, frontal_area_m2, ref_length_m = _read_design(
            design_path, frontal_area_m2, ref_length_m)
        body_option, body_shown, body_prefix = "--design", str(design_path), f"its body {body_path}: "
    else:
        kind = _path_kind("--stl", stl_path)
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
        if not name or any(not (c.isalnum() or c in "._-") for c in name):
            fail("--out", str(out_dir), f"the folder's name {name!r} is no case name (letters, digits and ._- "
                                        "only); give --name")
    with design_errors(fields):
        mesh = make_preset(preset, **overrides)
        spec = CfdCaseSpec(name=name, frontal_area_m2=frontal_area_m2, ref_length_m=ref_length_m,
                           speed_m_per_s=speed_m_per_s, mesh=mesh, preset_name=preset, n_procs=n_procs,
                           design=design)
        try:
            write_case(spec, body, out_dir, overwrite=overwrite)
        except MeshDefect as exc:
            fail(body_option, body_shown, body_prefix + str(exc).removeprefix("body STL: "))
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
@click.argument("cases", nargs=-1, required=True, type=PathText("folder"))
@click.option("--np", "n_procs", type=_count("--np"), default=None,
              help=_count_help("--np", "Cores per case (default: each case's own)."))
@click.option("--jobs", type=_count("--jobs"), default=1, show_default=True,
              help=_count_help("--jobs", "Cases run at the same time; cases times cores may not exceed "
                                         "this machine's cores."))
@click.option("--force", is_flag=True, help="Run cases again even if they finished with the same inputs.")
@json_option
def run_command(cases, n_procs, jobs, force, json_out):
    """Mesh, check and solve cases, with a progress bar; failures are reported, not fatal."""
    from cfd_cases.records import read_case_record, read_status
    from cfd_cases.results import case_result, summary_line
    from cfd_cases.runner import inputs_hash, openfoam_environment, run_case

    seen = {}
    for case in cases:
        _case_folder("CASES", case)
        key = case.resolve()
        if key in seen:
            fail("CASES", str(case), f"is given twice (also as '{seen[key]}')")
        seen[key] = case
    records = {}
    with _record_errors("CASES"):
        for case in cases:
            records[case] = read_case_record(case)
            read_status(case)
            inputs_hash(case)
    cores = os.cpu_count() or 1
    width = n_procs or max(record["inputs"]["n_procs"] for record in records.values())
    if jobs * width > cores:
        fail("--jobs", jobs, f"{jobs} cases x {width} cores exceed this machine's {cores} cores")
    openfoam_environment()
    outcomes = {}
    log = ItemLog(json_out)
    with progress(json_out) as bar, _record_errors("CASES"):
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
@click.argument("case", type=PathText("folder"))
@json_option
def forces_command(case, json_out):
    """Status, drag and C_d of a case (means over the stopping window)."""
    from cfd_cases.results import case_result

    _case_folder("CASE", case)
    with _record_errors("CASE"):
        result = case_result(case)
    emit(result, json_out, title=f"case {case}")


@cfd_group.command("mesh-study")
@click.argument("case", type=PathText("folder"))
@click.option("--levels", type=_count("--levels"), default=3, show_default=True,
              help=_count_help("--levels", "Meshes in the study, CASE the finest."))
@click.option("--ratio", type=float, default=1.5, show_default=True,
              help="Cell-size ratio between neighbouring levels, above 1.1 and at most 2; CASE is the "
                   "finest, each coarser level a sibling folder CASE-mesh<level>.")
@click.option("--np", "n_procs", type=_count("--np"), default=None,
              help=_count_help("--np", "Cores per case (default: the case's own)."))
@json_option
def mesh_study_command(case, levels, ratio, n_procs, json_out):
    """Run CASE on coarser copies of its mesh and report C_d, observed order and GCI."""
    from cfd_cases.mesh_study import RATIO_RANGE, level_cases, run_mesh_study
    from cfd_cases.records import read_case_record, read_status
    from cfd_cases.results import summary_line
    from cfd_cases.runner import openfoam_environment

    _case_folder("CASE", case)
    low, high = RATIO_RANGE
    if not (math.isfinite(ratio) and low < ratio <= high):
        fail("--ratio", ratio, f"must be above {low:g} and at most {high:g}")
    with _record_errors("CASE"):
        read_case_record(case)
        read_status(case)
    openfoam_environment()
    with design_errors({"levels": "--levels", "ratio": "--ratio", "out": "CASE"}), _record_errors("CASE"):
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


# ---------------------------------------------------------------------------
# Batches on a cluster: submit, status, collect


class TimeLimitType(click.ParamType):
    """A wall-time limit in seconds: one of Slurm's forms (``MM``, ``MM:SS``,
    ``HH:MM:SS``, ``D-HH``, ``D-HH:MM``, ``D-HH:MM:SS``) or a time with a unit
    (``90min``, ``2h``); a bare number is in minutes, as for ``sbatch
    --time``.  From a minute to 365 days
    (``cfd_cases.slurm.TIME_LIMIT_RANGE_S``)."""

    name = "time"

    def convert(self, value, param, ctx):
        from aerotail.units import UnitError, parse_quantity
        from cfd_cases.slurm import TIME_FORMS, TIME_LIMIT_RANGE_S, format_time_limit, parse_time_limit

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
    console.print(f"to run: {_names(record['submitted'])}")
    console.print(f"finished, not rerun: {_names(record['finished'])}")
    if record["in_flight"]:
        console.print(f"still queued or running, not resubmitted: {_names(record['in_flight'])}")
    console.print(f"batch folder: {record['batch_dir']} (aerotail cfd status {record['batch_dir']})")


@cfd_group.command("submit")
@click.argument("cases", nargs=-1, type=PathText("folder"))
@click.option("--slurm", "use_slurm", is_flag=True, help="Submit to Slurm (the only scheduler so far).")
@click.option("--partition", default=None,
              help="Slurm partition: letters, digits and ._- (default: the cluster's default).")
@click.option("--ntasks-per-case", type=_count("--ntasks-per-case"), default=1, show_default=True,
              help=_count_help("--ntasks-per-case", "MPI ranks of each case's solver, on one node."))
@click.option("--max-parallel", type=_count("--max-parallel"), default=None,
              help=_count_help("--max-parallel", "Cases running at once (default: no limit)."))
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
    from cfd_cases.records import read_case_record, read_status
    from cfd_cases.slurm import BatchOptions, batch_cases, default_batch_dir, submit

    if not use_slurm:
        fail("--slurm", None, "give --slurm: Slurm is the only scheduler 'cfd submit' supports")
    for case in cases:
        _case_folder("CASES", case)
    if batch_dir is not None and _path_kind("--batch-dir", batch_dir) == "file":
        fail("--batch-dir", str(batch_dir), "is a file, not a folder")
    if not cases and batch_dir is None:
        fail("CASES", None, "give case folders, or --batch-dir of an earlier batch to submit again")
    if not cases:
        _batch_folder("--batch-dir", batch_dir)
    with _record_errors("CASES"):
        for case in cases:
            read_case_record(case)
            read_status(case)
    field_to_option = {"partition": "--partition", "batch_dir": "--batch-dir", "cases": "CASES",
                       "time_limit_s": "--time", "ntasks_per_case": "--ntasks-per-case",
                       "max_parallel": "--max-parallel"}
    with design_errors(field_to_option), _record_errors("--batch-dir"):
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
        table.add_row(c["name"], c["state"], c["status"], c["slurm_task"] or "-", c["slurm_state"] or "-",
                      c["reason"] or (c["step"] if c["state"] == "running" else "") or "")
    console.print(table)
    for c in record["cases"]:
        if c["state"] == "failed" and c["log_tail"]:
            console.print(f"{c['name']}: last lines of {c['log']}")
            for line in c["log_tail"]:
                console.print(f"    {line}", markup=False, highlight=False)


@cfd_group.command("status")
@click.argument("batch_dir", type=PathText("folder"))
@json_option
def status_command(batch_dir, json_out):
    """Each case of a submitted batch: pending, running, done or failed (with its log's tail)."""
    from cfd_cases.slurm import batch_status

    _batch_folder("BATCH_DIR", batch_dir)
    with design_errors({"batch_dir": "BATCH_DIR"}), _record_errors("BATCH_DIR"):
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
    from cfd_cases.slurm import collect
    from geomtools.export import atomic_write_text

    _batch_folder("BATCH_DIR", batch_dir)
    if out_path is not None:
        _output_file("--out", out_path)
    with design_errors({"batch_dir": "BATCH_DIR"}), _record_errors("BATCH_DIR"):
        rows = collect(batch_dir)
    out_path = out_path or batch_dir / "results.csv"
    try:
        atomic_write_text(out_path, _results_csv(rows, table_format))
    except OSError as exc:
        fail("--out", str(out_path), f"cannot be written ({(exc.strerror or str(exc)).lower()})")
    emit({"batch_dir": str(batch_dir.resolve()), "out": str(out_path), "format": table_format,
          "rows": [{k: v for k, v in r.items() if k != "design_record"} for r in rows]},
         json_out, render=_render_collect)
