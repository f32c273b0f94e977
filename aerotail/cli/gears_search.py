"""``aerotail gears search``: the transmission and the teeth searched together for the highest as-cut jump.

A thin layer over :mod:`design_search.gear_search`: it reads the options,
opens (or resumes) the search in ``--out``, runs the trials, writes the
tables and the best pair, and prints the best.  Run the same command on the
same folder again to carry on, or with a larger ``--trials`` to go further.
"""

from __future__ import annotations

import math
import threading

import click

from aerotail.cli._common import (OUT_FOLDER, ItemLog, claimed, design_errors, emit, error_line, fail,
                                  json_option, option_given, progress, quantity_option)
from aerotail.cli.gears_common import REQUIREMENT_FIELDS, help_length, help_span, parse_bore
from design_search.gear_outputs import write_best, write_tables
from design_search.gear_search import GEAR_SEARCH_OUTPUT, GearSearch, open_gear_search, run_search
from design_search.gear_space import GearSpace
from design_search.optimiser import Sampler, SearchError
from gears import limits
from gears.candidates import DEFAULT_PRESSURE_ANGLES_DEG
from gears.requirements import JumpRequirements
from gears.strength import PrintLayers
from geomtools.cores import machine_cores
from geomtools.materials import MATERIALS, get_material
from geomtools.units import UnitError, parse_quantity

__all__ = ["search_command"]

FIELD_TO_OPTION = {
    **REQUIREMENT_FIELDS,
    "max_centre_distance_m": "--max-centre-distance",
    "thickness_max_m": "--thickness-max",
    "margin_rad": "--margins",
    "turn_rad": "--turns",
    "centre_distance_m": "--centre-distances",
    "teeth": "--teeth",
    "addendum_coef": "--addenda",
    "hub_wall_m": "--hub-walls",
    "pressure_angle_rad": "--pressure-angles",
    "bore": "--bore",
    "chamfer_m": "--thickness-max",
    "material": "--material",
    "min_safety_factor": "--min-safety",
    "actuator_mass_kg": "--actuator-mass",
    "motor_damping_N_s_per_m": "--motor-damping",
    "samples": "--resolution",
    "placements_per_pitch": "--resolution",
    "mesh_samples_per_pitch": "--resolution",
}

#: ``--NAME LOW:HIGH`` options of the numeric variables: option, variable, kind, bare unit.
RANGE_OPTIONS = (
    ("--margins", "margin_rad", "angle", "rad"),
    ("--turns", "turn_rad", "angle", "deg"),
    ("--centre-distances", "centre_distance_m", "length", "mm"),
    ("--teeth", "teeth", None, ""),
    ("--addenda", "addendum_coef", "dimensionless", ""),
    ("--hub-walls", "hub_wall_m", "length", "mm"),
)


def _span(option: str, text: str, kind: str | None, unit: str) -> tuple[float, float]:
    """``LOW:HIGH`` (or one value, held there) in SI; refused in one line against ``option``."""
    low, colon, high = str(text).partition(":")
    parts = [low.strip(), (high if colon else low).strip()]
    values = []
    for part in parts:
        if not part:
            fail(option, text, "expected LOW:HIGH (or one value)")
        try:
            values.append(int(part) if kind is None else parse_quantity(part, kind, unit))
        except (ValueError, UnitError) as exc:
            fail(option, text, f"{part!r} is not {'a whole number' if kind is None else 'a ' + kind}"
                               + (f" ({exc})" if kind is not None else ""))
    if values[0] > values[1]:
        fail(option, text, "the range is inverted (give LOW:HIGH)")
    return values[0], values[1]


def _angles(text: str) -> tuple[float, ...]:
    values = []
    for item in str(text).split(","):
        try:
            values.append(math.degrees(parse_quantity(item.strip(), "angle", "deg")))
        except UnitError as exc:
            fail("--pressure-angles", text, str(exc))
    return tuple(values)


def _resolution(items) -> dict:
    out = {}
    for item in items:
        name, sep, value = item.partition("=")
        try:
            out[name.strip()] = int(value)
        except ValueError:
            fail("--resolution", item, "expected NAME=WHOLE_NUMBER (samples, placements_per_pitch, "
                                       "mesh_samples_per_pitch)")
        if not sep:
            fail("--resolution", item, "expected NAME=WHOLE_NUMBER")
    return out


@click.command("search", help="""Search transmission and teeth together for the highest as-cut jump.

Each trial draws a margin rho (G0 and R as gears design derives them), a
driving turn, a centre distance up to --max-centre-distance, a tooth count,
a pressure angle, an addendum and a hub wall; builds the pair as gears build
does; checks that it meshes with its backlash; rates its teeth under the jump
spring (the thinnest face width reaching --min-safety, at most
--thickness-max); and simulates the stroke through the cut teeth's measured
phi(theta), as 'aerotail gears simulate --pair' does.  The objective is that as-cut jump
height (Optuna, journal in --out, resumable).

Writes candidates.csv (one row per trial: every variable, verdict, safety
factor, designed and as-cut jump, what ends the working range and where,
seconds), search.json and the best feasible pair in best/ (as gears build).
Exit status 0 when a feasible pair was found, 3 when none was, 2 for bad input.
""")
@quantity_option("--body-mass", "body_mass_kg", kind="mass", unit="g", positive=True, required=True,
                 example="100g", help="Body mass M.")
@quantity_option("--jump-height", "jump_height_m", kind="length", unit="m", positive=True, required=True,
                 example="1m", help="Target apex height h.")
@quantity_option("--stroke", "stroke_m", kind="length", unit="m", positive=True, required=True,
                 example="0.2m", help="Spring and leg stroke x_max.")
@click.option("--actuator", type=click.Choice(["ideal", "linear"]), default="ideal", show_default=True,
              help="ideal (constant force F0) or linear (F0 - k_m v).")
@quantity_option("--actuator-mass", "actuator_mass_kg", kind="mass", unit="g", positive=True, default="10g",
                 show_default=True, help="Actuator moving mass m2.")
@quantity_option("--motor-damping", "motor_damping_N_s_per_m", kind="damping", unit="N*s/m", positive=True,
                 default=None, example="2N*s/m", help="k_m of the linear motor (with --actuator linear only).")
@click.option("--material", default="pla", show_default=True,
              help=f"Print material of both gears: {', '.join(MATERIALS)}.")
@click.option("--layers", type=click.Choice([str(v) for v in PrintLayers]), default="flat", show_default=True,
              help="How the gears lie on the print bed (as for gears choose).")
@quantity_option("--max-centre-distance", "max_centre_distance_m", kind="length", unit="mm", positive=True,
                 required=True, example="3cm",
                 help=f"Largest centre distance the envelope allows, {help_span(limits.CENTRE_DISTANCE_RANGE_M)}.")
@quantity_option("--thickness-max", "thickness_max_m", kind="length", unit="mm", positive=True, required=True,
                 example="8mm", maximum=limits.MAX_BODY_LENGTH_M, help="Largest face width.")
@quantity_option("--min-face-width", "min_face_width_m", kind="length", unit="mm", positive=True,
                 default="1mm", show_default=True, help="Thinnest face width a candidate may be given.")
@quantity_option("--min-safety", "min_safety", kind="dimensionless", unit="", positive=True, default=2.0,
                 show_default=True, help="Minimum safety factor of the weakest tooth.")
@click.option("--margins", "margins_text", default=None, metavar="LOW:HIGH",
              help="Margin rho range, rad [default: the least the longest turn allows to min(3 rad, the "
                   "shortest turn)].")
@click.option("--turns", "turns_text", default="180:360", show_default=True, metavar="LOW:HIGH",
              help="Driving turn range, deg (bare numbers), at most 360.")
@click.option("--centre-distances", "centres_text", default=None, metavar="LOW:HIGH",
              help="Centre distance range, mm (bare numbers) [default: half the largest to the largest].")
@click.option("--teeth", "teeth_text", default="12:40", show_default=True, metavar="LOW:HIGH",
              help=f"Tooth count range, whole numbers {limits.MIN_TEETH} to {limits.MAX_TEETH}.")
@click.option("--pressure-angles", "angles_text", default=",".join(f"{a:g}" for a in DEFAULT_PRESSURE_ANGLES_DEG),
              show_default=True, metavar="LIST", help="Pressure angles to try, deg (bare numbers).")
@click.option("--addenda", "addenda_text", default="0.8:1", show_default=True, metavar="LOW:HIGH",
              help="Addendum coefficient range (1 full depth, 0.8 stub).")
@click.option("--hub-walls", "walls_text", default="1:3", show_default=True, metavar="LOW:HIGH",
              help=f"Hub wall range around the bore, mm (bare numbers), from {help_length(limits.MIN_HUB_WALL_M)}.")
@quantity_option("--backlash", "backlash_m", kind="length", unit="mm", nonnegative=True, default="0.1mm",
                 show_default=True, help="Backlash and print clearance j of the pair.")
@click.option("--bore", "bore_text", default="hex:5.5mm", show_default=True,
              help="Shaft hole the shaft needs: hex:ACROSS_FLATS or round:DIAMETER.")
@quantity_option("--bore-clearance", "bore_clearance_m", kind="length", unit="mm", nonnegative=True,
                 default=None, example="0.2mm", help="Print clearance each side of the bore [default: the "
                                                     "material's fit clearance].")
@click.option("--resolution", "resolution_items", multiple=True, metavar="NAME=N",
              help="Coarser pairs for quick runs: samples=, placements_per_pitch=, mesh_samples_per_pitch= "
                   "[default: gears build's, the finest].")
@click.option("--trials", type=click.IntRange(1, 10000), default=60, show_default=True,
              help="Budget: trials that finish; interrupted trials run again and are not counted.")
@click.option("--jobs", type=click.IntRange(1, 256), default=None,
              help="Trials at once, each in a worker process of its own [default: the machine's cores].")
@click.option("--sampler", type=click.Choice([str(s) for s in Sampler if s is not Sampler.NSGA2]), default="tpe",
              show_default=True, help="Optuna's sampler (gp needs PyTorch).")
@click.option("--seed", type=int, default=None, help="The sampler's seed.")
@click.option("--storage", default=None, metavar="URL", help="A database URL in place of the journal in --out.")
@click.option("--pictures/--no-pictures", default=False, show_default=True,
              help="Also write the best pair's pictures (slower).")
@click.option("--overwrite", is_flag=True, help="Start the search in --out afresh, or replace another command's "
                                                         "output there.")
@click.option("--out", "out_dir", type=OUT_FOLDER, required=True,
              help="Search folder: new, empty, or this search's own folder (to resume it).")
@json_option
def search_command(body_mass_kg, jump_height_m, stroke_m, actuator, actuator_mass_kg, motor_damping_N_s_per_m,
                   material, layers, max_centre_distance_m, thickness_max_m, min_face_width_m, min_safety,
                   margins_text, turns_text, centres_text, teeth_text, angles_text, addenda_text, walls_text,
                   backlash_m, bore_text, bore_clearance_m, resolution_items, trials, jobs, sampler, seed, storage,
                   pictures, overwrite, out_dir, json_out):
    if actuator == "linear" and motor_damping_N_s_per_m is None:
        fail("--motor-damping", None, "required with --actuator linear")
    if actuator == "ideal" and motor_damping_N_s_per_m is not None:
        fail("--motor-damping", None, "applies to --actuator linear only")
    texts = {"--margins": margins_text, "--turns": turns_text, "--centre-distances": centres_text,
             "--teeth": teeth_text, "--addenda": addenda_text, "--hub-walls": walls_text}
    ranges = {variable: _span(option, texts[option], kind, unit)
              for option, variable, kind, unit in RANGE_OPTIONS if texts[option] is not None}
    angles = _angles(angles_text)
    resolution = _resolution(resolution_items)
    with design_errors(FIELD_TO_OPTION):
        mat = get_material(material)
        clearance = bore_clearance_m if option_given("bore_clearance_m") else mat.fit_clearance_m
        space = GearSpace(max_centre_distance_m=max_centre_distance_m, thickness_max_m=thickness_max_m,
                          bore=parse_bore(bore_text, clearance, allow_none=False), ranges=ranges,
                          choices={"pressure_angle_deg": angles}, min_face_width_m=min_face_width_m,
                          backlash_m=backlash_m)
        search = GearSearch(space=space, requirements=JumpRequirements(body_mass_kg, jump_height_m, stroke_m),
                            actuator_mass_kg=actuator_mass_kg, actuator=actuator,
                            motor_damping_N_s_per_m=motor_damping_N_s_per_m or 0.0, material=material,
                            layers=layers, min_safety=min_safety, resolution=resolution, sampler=sampler, seed=seed)
    # A search refused as it opens leaves no folder behind.
    with claimed(out_dir, GEAR_SEARCH_OUTPUT, overwrite) as out:
        try:
            found = open_gear_search(search, out, storage=storage)
        except SearchError as exc:
            fail("--storage" if storage else "--out", storage or str(out_dir), str(exc))
    workers = jobs or machine_cores()
    log = ItemLog(json_out)
    lock = threading.Lock()
    with progress(json_out) as bar:
        task = bar.add_task(f"gear search: {found.counted()} of {trials} trials", total=trials,
                            completed=found.counted())

        def done(trial) -> None:
            with lock:
                write_tables(search, found, trials, out)
                counted = found.counted()
            bar.update(task, completed=counted, description=f"gear search: {counted} of {trials} trials")
            log(_trial_line(trial))

        try:
            run_search(search, found, trials, jobs=workers, on_done=done, storage=storage)
        finally:
            with lock:
                write_tables(search, found, trials, out)
        bar.add_task("building the best pair into best/", total=None)
        with design_errors(FIELD_TO_OPTION):
            record = write_best(search, found, trials, out, pictures=pictures)
    summary = _summary(record, out)
    emit(summary, json_out, render=_render)
    if record["best"] is None:
        click.echo(error_line(f"no trial gave a feasible pair ({_verdicts(record)}); see "
                              f"{out / 'candidates.csv'}"), err=True)
        raise SystemExit(3)


def _verdicts(record: dict) -> str:
    return ", ".join(f"{n} {v}" for v, n in sorted(record["verdicts"].items())) or "no trial finished"


def _trial_line(trial) -> str:
    attrs = trial.user_attrs
    what = ", ".join(f"{k} {v:.4g}" if isinstance(v, float) else f"{k} {v}" for k, v in trial.params.items())
    if trial.values:
        result = (f"{attrs.get('verdict')}: as-cut jump {attrs.get('jump_as_cut_m', 0.0):.4f} m of "
                  f"{attrs.get('jump_designed_m', 0.0):.4f} m designed, safety {attrs.get('min_safety_factor', 0.0):.3g}"
                  f", working range ends at {attrs.get('range_end_deg', 0.0):.1f} deg ({attrs.get('range_end_cause')})")
    else:
        result = attrs.get("reason") or trial.state.name.lower()
    seconds = attrs.get("seconds")
    return f"trial {trial.number}: {result} ({what})" + (f", {seconds:.1f} s" if seconds else "")


def _summary(record: dict, out) -> dict:
    best = record.get("best") or {}
    return {"search": str(out), "trials": record["trials"], "verdicts": record["verdicts"],
            "counted": record["counted"], "budget": record["budget"], "best_trial": best.get("trial"),
            "best_params": best.get("params"), "jump_as_cut_m": best.get("jump_as_cut_m"),
            "jump_designed_m": best.get("jump_designed_m"), "jump_as_cut_rel": best.get("jump_as_cut_rel"),
            "min_safety_factor": best.get("min_safety_factor"), "face_width_m": best.get("face_width_m"),
            "g0": best.get("g0"), "slope_per_rad": best.get("slope_per_rad"),
            "working_range_deg": best.get("working_range_deg"), "range_end_cause": best.get("range_end_cause"),
            "range_end_deg": best.get("range_end_deg"), "best_folder": record.get("best_folder"),
            "trial_seconds_total": record.get("trial_seconds_total")}


def _render(console, summary: dict) -> None:
    from rich.table import Table

    table = Table(title=f"gear search {summary['search']}")
    table.add_column("")
    table.add_column("value", justify="right")
    counts = ", ".join(f"{n} {state}" for state, n in sorted(summary["trials"].items()))
    table.add_row("trials", f"{summary['counted']} of {summary['budget']} counted ({counts})")
    table.add_row("verdicts", ", ".join(f"{n} {v}" for v, n in sorted(summary["verdicts"].items())) or "-")
    if summary["best_trial"] is None:
        table.add_row("best", "none feasible")
    else:
        params = summary["best_params"] or {}
        table.add_row("best", f"trial {summary['best_trial']}: " + ", ".join(
            f"{k} {v:.4g}" if isinstance(v, float) else f"{k} {v}" for k, v in params.items()))
        table.add_row("transmission", f"G0 {summary['g0']:.4g}, R {summary['slope_per_rad']:.4g}/rad")
        table.add_row("jump as cut / designed", f"{summary['jump_as_cut_m']:.4f} m / {summary['jump_designed_m']:.4f} m"
                      f" ({summary['jump_as_cut_rel']:+.2%})")
        table.add_row("safety factor", f"{summary['min_safety_factor']:.3g} at "
                                       f"{summary['face_width_m'] * 1e3:.3g} mm face width")
        table.add_row("working range", f"{summary['working_range_deg']:.1f} deg, ends at "
                                       f"{summary['range_end_deg']:.1f} deg: {summary['range_end_cause']}")
        table.add_row("best pair", str(summary["best_folder"]))
    console.print(table)
