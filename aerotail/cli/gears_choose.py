"""``aerotail gears choose``: try tooth counts, pressure angles, addenda and face widths; build the best.

The search itself is :func:`gears.choose.choose_pair`; this module reads the
options, applies the output-folder rule (:mod:`geomtools.outdir`) to
``--out`` and to its ``best/`` folder before any work, and shows the table.
"""

from __future__ import annotations

import math

import click
from rich.console import Console
from rich.table import Table

from aerotail.cli._common import (
    OUT_FOLDER,
    ItemLog,
    claimed,
    claim_out,
    design_errors,
    emit,
    error_line,
    fail,
    json_option,
    overwrite_option,
    option_given,
    progress,
    quantity_option,
)
from aerotail.cli.gears_common import (
    REQUIREMENT_FIELDS,
    centre_distance_option,
    help_length,
    help_mass,
    help_span,
    linear_ratio_options,
    parse_bore,
)
from geomtools.units import UnitError, parse_quantity
from gears import limits
from gears.body import BodySpec
from gears.candidates import (
    DEFAULT_ADDENDA,
    DEFAULT_PRESSURE_ANGLES_DEG,
    DEFAULT_TEETH,
    DEFAULT_WIDTH_SHARES,
    MAX_GEOMETRIES,
    RANKING_RULE,
    CandidateGrid,
)
from gears.choose import CHOICE_OUTPUT, choose_pair, write_choice
from gears.pair import PAIR_OUTPUT
from gears.pitch import pitch_pair
from gears.rack import PRESSURE_ANGLE_RANGE_DEG
from gears.requirements import JumpRequirements
from gears.strength import PrintLayers
from gears.transmission import linear_ratio
from geomtools.materials import MATERIALS, get_material

__all__ = ["choose_command"]

#: Design fields -> the options of ``gears choose`` that set them.
CHOOSE_FIELDS = {
    "g0": "--g0",
    "slope_per_rad": "--slope",
    "turn_rad": "--turn",
    "centre_distance_m": "--centre-distance",
    "teeth": "--teeth",
    "pressure_angle_rad": "--pressure-angles",
    "addendum_coef": "--addenda",
    "thickness_m": "--face-widths",
    "chamfer_m": "--face-widths",  # the chamfer must stay under a third of each width
    "backlash_m": "--backlash",
    "bore": "--bore",
    "bore_clearance_m": "--bore-clearance",
    "min_safety_factor": "--min-safety",
    "material": "--material",
    **REQUIREMENT_FIELDS,
    "torque_N_m": "--torque",
    "layers": "--layers",
}

_RULE_HELP = "; ".join(f"({i}) {step}" for i, step in enumerate(RANKING_RULE, start=1))


def _items(option: str, text: str) -> list[str]:
    """The comma-separated items of ``text``; an empty item is refused."""
    items = [item.strip() for item in str(text).split(",")]
    if not any(items) or not all(items):
        fail(option, text, "must be a comma-separated list of values, none empty")
    return items


def _counts(option: str, text: str) -> tuple[int, ...]:
    values = []
    for item in _items(option, text):
        try:
            values.append(int(item))
        except ValueError:
            fail(option, text, f"{item!r} is not a whole number")
    return tuple(values)


def _quantities(option: str, text: str, kind: str, unit: str) -> tuple[float, ...]:
    values = []
    for item in _items(option, text):
        try:
            values.append(parse_quantity(item, kind, unit))
        except UnitError as exc:
            fail(option, text, str(exc))
    return tuple(values)


def _render_choice(console: Console, record: dict) -> None:
    table = Table(title=f"gear pair candidates (minimum safety factor "
                        f"{record['min_safety_factor_required']:g}, {record['material']})")
    for name, justify in (("rank", "right"), ("teeth", "right"), ("alpha", "right"),
                          ("ha", "right"), ("width", "right"), ("module", "right"),
                          ("working range", "right"), ("safety", "right"), ("weakest", "left"),
                          ("undercut", "right"), ("reason", "left")):
        table.add_column(name, justify=justify)
    rows = sorted(record["candidates"], key=lambda c: (c["rank"] is None, c["rank"] or 0))
    for c in rows:
        wr = c["working_range_rad"]
        weakest = c["weakest_tooth"]
        under = c["undercut_teeth"]
        table.add_row(
            "-" if c["rank"] is None else str(c["rank"]), str(c["teeth"]),
            f"{math.degrees(c['pressure_angle_rad']):.4g}", f"{c['addendum_coef']:g}",
            f"{c['face_width_m'] * 1e3:.3g} mm",
            "-" if c["module_m"] is None else f"{c['module_m'] * 1e3:.3f} mm",
            "-" if wr is None else f"{math.degrees(wr[1] - wr[0]):.1f} deg",
            "-" if c["min_safety_factor"] is None else f"{c['min_safety_factor']:.3g}",
            "-" if weakest is None else f"{weakest['gear']} {weakest['index']}",
            "-" if under["driving"] is None else f"{under['driving']} + {under['driven']}",
            c["reason"])
    console.print(table)
    console.print(record["why"])
    console.print("files: " + ", ".join(record["files"].values()))


@click.command("choose", help=f"""Try tooth counts, pressure angles, addenda, face widths; build the best.

Every tooth geometry (count x pressure angle x addendum, at most
{MAX_GEOMETRIES}) is cut and mesh-checked once; every face width is rated
on that build (the width changes no 2D geometry).  The load is the jump
spring (--body-mass, --jump-height, --stroke) or a constant driving torque
(--torque).  The candidates that mesh are ranked: {_RULE_HELP}.  Strength first, as
the pair must hold; then the turn it drives, which is the stroke it
delivers; then the least material and inertia; then the cleanest teeth.
Candidates refused, not buildable or not meshing stay in the table with the
reason.

Writes candidates.csv (one row per candidate, mm and deg), choice.json (the
records, the best and why) and the best pair in best/ (as gears build).
Exit status 0 when a best pair exists, 3 when no candidate meshes (the table
is written, best/ is not), 2 for bad input.
""")
@linear_ratio_options(required=True)
@quantity_option("--turn", "turn_rad", kind="angle", unit="deg", positive=True, default="360deg",
                 show_default=True, help="Driving turn, at most one revolution.")
@centre_distance_option
@click.option("--material", default="pla", show_default=True,
              help=f"Print material of both gears: {', '.join(MATERIALS)}.")
@quantity_option("--thickness-max", "thickness_max_m", kind="length", unit="mm", positive=True,
                 required=True, example="8mm", maximum=limits.MAX_BODY_LENGTH_M,
                 help="Largest face width the gears may have.")
@click.option("--face-widths", "face_widths_text", default=None, metavar="LIST",
              help=f"Face widths to try, comma-separated lengths (bare numbers in mm), each at "
                   f"most --thickness-max [default: "
                   f"{', '.join(f'{s:g}' for s in DEFAULT_WIDTH_SHARES)} of --thickness-max].")
@quantity_option("--body-mass", "body_mass_kg", kind="mass", unit="g", positive=True, default=None,
                 example="100g",
                 help=f"Jump spring load: body mass M, {help_span(limits.BODY_MASS_RANGE_KG, help_mass)}.")
@quantity_option("--jump-height", "jump_height_m", kind="length", unit="m", positive=True,
                 default=None, example="1m",
                 help=f"Jump spring load: apex height h, {help_span(limits.JUMP_HEIGHT_RANGE_M)}.")
@quantity_option("--stroke", "stroke_m", kind="length", unit="m", positive=True, default=None,
                 example="0.2m",
                 help=f"Jump spring load: stroke x_max, {help_span(limits.STROKE_RANGE_M)}.")
@quantity_option("--torque", "torque_N_m", kind="torque", unit="N*m", positive=True, default=None,
                 example="0.3N*m",
                 help="Constant driving torque instead of the jump spring.")
@click.option("--teeth", "teeth_text", default=",".join(str(z) for z in DEFAULT_TEETH),
              show_default=True, metavar="LIST",
              help=f"Tooth counts to try (pitches along the driving curve), each "
                   f"{limits.MIN_TEETH} to {limits.MAX_TEETH}.")
@click.option("--pressure-angles", "angles_text",
              default=",".join(f"{a:g}" for a in DEFAULT_PRESSURE_ANGLES_DEG), show_default=True,
              metavar="LIST",
              help=f"Pressure angles to try (bare numbers in deg), each "
                   f"{PRESSURE_ANGLE_RANGE_DEG[0]:g} to {PRESSURE_ANGLE_RANGE_DEG[1]:g} deg.")
@click.option("--addenda", "addenda_text", default=",".join(f"{a:g}" for a in DEFAULT_ADDENDA),
              show_default=True, metavar="LIST",
              help="Addendum coefficients to try (1 full depth, 0.8 stub), each up to 2.")
@quantity_option("--min-safety", "min_safety", kind="dimensionless", unit="", positive=True,
                 default=2.0, show_default=True,
                 help="Minimum safety factor of the weakest tooth a candidate should reach.")
@quantity_option("--backlash", "backlash_m", kind="length", unit="mm", nonnegative=True,
                 default="0.1mm", show_default=True,
                 help="Backlash and print clearance j of the pair, up to a quarter pitch.")
@click.option("--bore", "bore_text", default="hex:5.5mm", show_default=True,
              help=f"Shaft hole: hex:ACROSS_FLATS or round:DIAMETER, the size "
                   f"{help_span(limits.BORE_SIZE_RANGE_M)}.")
@quantity_option("--bore-clearance", "bore_clearance_m", kind="length", unit="mm",
                 nonnegative=True, default=None, example="0.2mm",
                 help=f"Print clearance on each side of the bore, up to "
                      f"{help_length(limits.MAX_BORE_CLEARANCE_M)} [default: the material's fit "
                      f"clearance].")
@click.option("--layers", type=click.Choice([str(v) for v in PrintLayers]), default="flat",
              show_default=True,
              help="How the gears lie on the print bed: flat (root stress along the layers) or "
                   "edge (across them, the material's knockdown applies).")
@click.option("--pictures/--no-pictures", default=False, show_default=True,
              help="Also write the best pair's pictures (slower).")
@click.option("--out", "out_dir", required=True, type=OUT_FOLDER,
              help="Output folder: new, empty, or the folder of an earlier gears choose (its "
                   "files are replaced).")
@overwrite_option
@json_option
def choose_command(g0, slope_per_rad, turn_rad, centre_distance_m, material, thickness_max_m,
                   face_widths_text, body_mass_kg, jump_height_m, stroke_m, torque_N_m, teeth_text,
                   angles_text, addenda_text, min_safety, backlash_m, bore_text, bore_clearance_m,
                   layers, pictures, out_dir, overwrite, json_out):
    spring = {"--body-mass": body_mass_kg, "--jump-height": jump_height_m, "--stroke": stroke_m}
    given = [name for name, value in spring.items() if value is not None]
    if torque_N_m is not None and given:
        fail("--torque", None, f"give either --torque or the jump spring, not both (got "
                               f"{', '.join(given)} too)")
    if torque_N_m is None and len(given) != len(spring):
        missing = [name for name in spring if name not in given]
        fail(None, None, "give the load: --torque, or the jump spring --body-mass, --jump-height "
                         f"and --stroke (missing {', '.join(missing)})")
    teeth = _counts("--teeth", teeth_text)
    angles = _quantities("--pressure-angles", angles_text, "angle", "deg")
    addenda = _quantities("--addenda", addenda_text, "dimensionless", "")
    widths = (None if face_widths_text is None
              else _quantities("--face-widths", face_widths_text, "length", "mm"))
    with design_errors(CHOOSE_FIELDS):
        mat = get_material(material)
        load = (torque_N_m if torque_N_m is not None
                else JumpRequirements(body_mass_kg, jump_height_m, stroke_m))
        grid = CandidateGrid.default(thickness_max_m, teeth=teeth,
                                     pressure_angles_deg=tuple(math.degrees(a) for a in angles),
                                     addendum_coefs=addenda, face_widths_m=widths)
        # The ratio and the centre distance are checked now, before any pair is cut.
        pitch_pair(linear_ratio(g0, slope_per_rad, turn_rad), centre_distance_m)
        clearance = bore_clearance_m if option_given("bore_clearance_m") else mat.fit_clearance_m
        body = BodySpec(grid.face_widths_m[-1], parse_bore(bore_text, clearance, allow_none=False))
        for width in grid.face_widths_m:
            BodySpec(width, body.bore)  # a width the body refuses (its chamfer) is bad input
        base = dict(centre_distance_m=centre_distance_m, g0=g0, slope_per_rad=slope_per_rad,
                    turn_rad=turn_rad, backlash_m=backlash_m, body=body)
        log = ItemLog(json_out)
        with claimed(out_dir, CHOICE_OUTPUT, overwrite), progress(json_out) as bar:
            if (out_dir / "best").exists():
                claim_out(out_dir / "best", PAIR_OUTPUT)
            state = {}

            def step(stage, total):
                if stage is not None:
                    state["task"] = bar.add_task(stage, total=total)
                else:
                    bar.advance(state["task"], total)

            result = choose_pair(base, grid, load, mat, min_safety, layers=layers, progress=step,
                                 log=log)
            log(result.why)
            record = write_choice(result, out_dir, pictures=pictures)
            log(f"{len(record['files'])} files written in {out_dir}")
    record["files"] = {key: str(out_dir / name) for key, name in record["files"].items()}
    emit(record, json_out, render=_render_choice)
    if record["best"] is None:
        click.echo(error_line(f"{record['why']} See {out_dir / 'candidates.csv'}"), err=True)
        raise SystemExit(3)
