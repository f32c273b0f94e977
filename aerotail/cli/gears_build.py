"""``aerotail gears spur`` and ``gears build``: teeth cut by a rack, on a spur gear or a non-circular pair.

Both write into an ``--out`` folder under the output-folder rule
(:mod:`geomtools.outdir`): a folder holding anything but an earlier result
of the same command is refused, and a result never stands beside files of
an earlier run that this one did not write.  :mod:`aerotail.cli.gears` adds
the commands to its group.
"""

from __future__ import annotations

import math
import os

import click
from rich.console import Console
from rich.table import Table

from aerotail.cli._common import (
    OUT_FOLDER,
    ItemLog,
    claimed,
    design_errors,
    emit,
    error_line,
    fail,
    formats_option,
    json_option,
    option_given,
    option_group,
    overwrite_option,
    progress,
    quantity_option,
)
from aerotail.cli.gears_common import (
    RATIO_SPAN,
    centre_distance_option,
    help_length,
    help_span,
    linear_ratio_options,
    parse_bore,
)
from gears import limits
from gears.body import BodySpec
from gears.pair import GEAR_FORMATS, PAIR_OUTPUT, GearPairDesign, build_pair, write_pair
from gears.rack import PRESSURE_ANGLE_RANGE_DEG, RackCutter
from gears.spur import SPUR_OUTPUT, check_spur, spur_gear, write_spur
from gears.tables import read_ratio_table
from geomtools.errors import InvalidDesign

__all__ = ["build_command", "spur_command"]

#: Gear-record fields -> options of ``gears spur`` and ``gears build``.
TOOTH_FIELDS = {
    "teeth": "--teeth",
    "module_m": "--module",
    "pressure_angle_rad": "--pressure-angle",
    "addendum_coef": "--addendum",
    "clearance_coef": "--clearance",
    "backlash_m": "--backlash",
    "tip_radius_coef": "--tip-radius",
    "thickness_m": "--thickness",
    "bore": "--bore",
    "bore_clearance_m": "--bore-clearance",
    "hub_wall_m": "--hub-wall",
    "hub_length_m": "--hub-length",
    "chamfer_m": "--chamfer",
    "rack_teeth": "--rack-teeth",
    "g0": "--g0",
    "slope_per_rad": "--slope",
    "turn_rad": "--turn",
    "eccentricity": "--ellipse",
    "ratio_table": "--ratio-table",
    "ratio": "--ratio-table",
    "theta_rad": "--ratio-table",
    "expression": "--expression",
    "centre_distance_m": "--centre-distance",
    "samples": "--samples",
}


def rack_options(pressure_angle: str, backlash: str, backlash_what: str):
    """``--pressure-angle`` and ``--backlash`` of ``spur`` and ``build``, with their defaults.

    ``backlash_what`` opens the backlash option's help ("Backlash allowance
    j of a pair").
    """
    low, high = PRESSURE_ANGLE_RANGE_DEG
    return option_group(
        quantity_option("--pressure-angle", "pressure_angle_rad", kind="angle", unit="deg",
                        positive=True, default=pressure_angle, show_default=True,
                        help=f"Pressure angle of the rack, {low:g} to {high:g} deg."),
        quantity_option("--backlash", "backlash_m", kind="length", unit="mm", nonnegative=True,
                        default=backlash, show_default=True,
                        help=f"{backlash_what} (each gear thinned by j/2), up to a quarter pitch."),
    )


#: Rack and body options shared by ``spur`` and ``build``.
tooth_options = option_group(
    quantity_option("--addendum", "addendum_coef", kind="dimensionless", unit="", positive=True,
                    default=1.0, show_default=True,
                    help="Addendum coefficient ha (tips ha m proud), up to 2."),
    quantity_option("--clearance", "clearance_coef", kind="dimensionless", unit="",
                    nonnegative=True, default=0.25, show_default=True,
                    help="Root clearance coefficient c (roots (ha + c) m deep), 0 to 1."),
    quantity_option("--tip-radius", "tip_radius_coef", kind="dimensionless", unit="",
                    nonnegative=True, default=0.25, show_default=True,
                    help="Cutter tip radius over the module (the root fillet)."),
    quantity_option("--thickness", "thickness_m", kind="length", unit="mm", positive=True,
                    default="6mm", show_default=True,
                    help=f"Face width of the gear body, "
                         f"{help_span((limits.MIN_THICKNESS_M, limits.MAX_BODY_LENGTH_M))}."),
    click.option("--bore", "bore_text", default="hex:5.5mm", show_default=True,
                 help=f"Shaft hole: hex:ACROSS_FLATS (the nut glued in), round:DIAMETER, or "
                      f"none; the size {help_span(limits.BORE_SIZE_RANGE_M)}."),
    quantity_option("--bore-clearance", "bore_clearance_m", kind="length", unit="mm",
                    nonnegative=True, default="0.1mm", show_default=True,
                    help=f"Print clearance added to each side of the bore, up to "
                         f"{help_length(limits.MAX_BORE_CLEARANCE_M)}."),
    quantity_option("--hub-wall", "hub_wall_m", kind="length", unit="mm", positive=True,
                    default="2mm", show_default=True,
                    help=f"Material around the bore's corners, "
                         f"{help_span((limits.MIN_HUB_WALL_M, limits.MAX_BODY_LENGTH_M))}."),
    quantity_option("--hub-length", "hub_length_m", kind="length", unit="mm", nonnegative=True,
                    default="2mm", show_default=True,
                    help=f"Hub boss above the top face, 0 (none) to "
                         f"{help_length(limits.MAX_BODY_LENGTH_M)}."),
    quantity_option("--chamfer", "chamfer_m", kind="length", unit="mm", nonnegative=True,
                    default="0.3mm", show_default=True,
                    help="Chamfer of the body's outer edges, under a third of the thickness."),
    click.option("--out", "out_dir", required=True, type=OUT_FOLDER,
                 help="Output folder: new, empty, or the folder of an earlier run of the "
                      "same command (its files are replaced)."),
    overwrite_option,
)


def _body_spec(thickness_m, bore_text, bore_clearance_m, hub_wall_m, hub_length_m, chamfer_m,
               allow_none: bool):
    """The :class:`gears.body.BodySpec` of the body options.

    ``--bore none`` (where ``allow_none``) makes a solid body: then the
    hub options, which shape the hub around a bore, are refused if given.
    """
    bore = parse_bore(bore_text, bore_clearance_m, allow_none)
    if bore is None:
        for name, option in (("bore_clearance_m", "--bore-clearance"), ("hub_wall_m", "--hub-wall"),
                             ("hub_length_m", "--hub-length")):
            if option_given(name):
                fail(option, None, f"applies to a bore; --bore {bore_text} makes a solid body "
                                   f"without hub")
    return BodySpec(thickness_m, bore, hub_wall_m=hub_wall_m, hub_length_m=hub_length_m,
                    chamfer_m=chamfer_m)


def _render_spur(console: Console, record: dict) -> None:
    table = Table(title=f"spur gear, {record['teeth']} teeth")
    table.add_column("quantity")
    table.add_column("value", justify="right")
    table.add_column("unit")
    for name, key, scale, unit in (
            ("module", "module_m", 1e3, "mm"), ("pitch radius", "pitch_radius_m", 1e3, "mm"),
            ("base radius", "base_radius_m", 1e3, "mm"), ("tip radius", "tip_radius_m", 1e3, "mm"),
            ("root radius", "root_radius_m", 1e3, "mm"),
            ("tooth thickness at pitch", "tooth_thickness_at_pitch_m", 1e3, "mm"),
            ("measured thickness at pitch", "measured_thickness_at_pitch_m", 1e3, "mm"),
            ("tip land", "tip_land_m", 1e3, "mm")):
        table.add_row(name, f"{record[key] * scale:.5g}", unit)
    table.add_row("undercut", "yes" if record["undercut"] else "no",
                  f"(none from {record['min_teeth_without_undercut']} teeth)")
    table.add_row("pointed", "yes" if record["pointed"] else "no", "")
    console.print(table)
    console.print("files: " + ", ".join(record["files"].values()))
    _render_part_files(console, record)


def _render_part_files(console: Console, record: dict) -> None:
    """The STEP and DXF files beside the STLs, and what was checked on each."""
    others = [f for f in record.get("part_files", []) if f["format"] != "stl"]
    if not others:
        return
    table = Table(title="files beside the STLs (mm)")
    for column in ("file", "format", "checked"):
        table.add_column(column)
    for f in others:
        if f["format"] == "step":
            checked = (f"OCCT valid, {f['solids']} solid(s), volume {f['volume_gap'] * 100:+.3f} % of the STL's, "
                       f"flanks within {f['deviation_m'] * 1e6:.2g} um of the cut points")
        else:
            checked = f"{f['points_out']} of {f['points_in']} points, within {f['tolerance_m'] * 1e6:g} um"
        table.add_row(f["file"], f["format"], checked)
    console.print(table)


#: What ``--formats`` writes beside a gear's STL.
GEAR_FORMATS_HELP = ("step, a B-rep solid of each gear (flanks as splines through the cut points), and of a "
                     "pair also pair.step, both gears placed as they mesh; dxf, each gear's outline and bore")


@click.command("spur")
@click.option("--teeth", type=int, required=True,
              help=f"Number of teeth z, {limits.MIN_SPUR_TEETH} to {limits.MAX_SPUR_TEETH}.")
@quantity_option("--module", "module_m", kind="length", unit="mm", positive=True, required=True,
                 example="2mm",
                 help=f"Module m (pitch diameter z m), {help_span(limits.MODULE_RANGE_M)}; the gear "
                      f"at most {help_length(limits.MAX_SPUR_DIAMETER_M)} across its tips.")
@rack_options(pressure_angle="20deg", backlash="0mm", backlash_what="Backlash allowance j of a pair")
@click.option("--rack-teeth", type=int, default=0, show_default=True,
              help=f"Also write the mating rack with this many teeth: 0 (none) or 1 to "
                   f"{limits.MAX_RACK_TEETH}, the rack at most {help_length(limits.MAX_RACK_LENGTH_M)} "
                   f"long.")
@tooth_options
@formats_option(GEAR_FORMATS, GEAR_FORMATS_HELP)
@json_option
def spur_command(teeth, module_m, pressure_angle_rad, backlash_m, rack_teeth, addendum_coef,
                 clearance_coef, tip_radius_coef, thickness_m, bore_text, bore_clearance_m,
                 hub_wall_m, hub_length_m, chamfer_m, out_dir, overwrite, formats, json_out):
    """An involute spur gear cut by its rack: profile.csv, gear.stl (mm) and gear.json."""
    if rack_teeth < 0:
        fail("--rack-teeth", rack_teeth, "must not be negative")
    with design_errors(TOOTH_FIELDS):
        cutter = RackCutter(module_m, pressure_angle_rad, addendum_coef, clearance_coef,
                            backlash_m, tip_radius_coef)
        check_spur(teeth, cutter)
        if rack_teeth:
            cutter.check_rack_teeth(rack_teeth)
        body = _body_spec(thickness_m, bore_text, bore_clearance_m, hub_wall_m, hub_length_m,
                          chamfer_m, allow_none=True)
        with claimed(out_dir, SPUR_OUTPUT, overwrite), progress(json_out) as bar:
            bar.add_task("cutting the gear", total=None)
            gear = spur_gear(teeth, cutter, body)
            record = write_spur(gear, out_dir, rack_teeth=rack_teeth, formats=formats)
    emit(record, json_out, render=_render_spur)


def _pair_line(built) -> str:
    """One line on a built pair: teeth, module and the mesh check's verdict."""
    mesh = built.mesh
    line = (f"pair cut: {len(built.driving_teeth)} + {len(built.driven_teeth)} teeth, module "
            f"{built.cutter.module_m * 1e3:.4g} mm; mesh check: {mesh.verdict}")
    if mesh.working_range_rad is not None:
        lo, hi = mesh.working_range_rad
        line += f", working range {math.degrees(lo):.1f} to {math.degrees(hi):.1f} deg"
    return line


def _render_build(console: Console, record: dict) -> None:
    table = Table(title=f"gear pair: {record['verdict']}")
    table.add_column("quantity")
    table.add_column("value", justify="right")
    wr = record["working_range_rad"]
    pwr = record["pitch_working_range_rad"]
    mesh = record["mesh"]

    def mm(value):
        return "-" if value is None else f"{value * 1e3:.4g} mm"

    def deg(value):
        return "-" if value is None else f"{math.degrees(value):.4g} deg"

    table.add_row("module", mm(record["module_m"]))
    table.add_row("pitch curve length", mm(record["pitch_curve_length_m"]))
    table.add_row("teeth cut (driving, driven)",
                  f"{record['teeth']['driving']['teeth']}, {record['teeth']['driven']['teeth']}")
    table.add_row("teeth can exist (pitch)", f"{deg(pwr[0])} to {deg(pwr[1])}")
    table.add_row("pair meshes (working range)", "-" if wr is None else f"{deg(wr[0])} to {deg(wr[1])}")
    table.add_row("backlash min / max", f"{mm(mesh['backlash_min_m'])} / {mm(mesh['backlash_max_m'])}")
    table.add_row("pressure angle min / max",
                  f"{deg(mesh['pressure_angle_min_rad'])} / {deg(mesh['pressure_angle_max_rad'])}")
    table.add_row("teeth in contact", f"{mesh['teeth_in_contact_min']} to {mesh['teeth_in_contact_max']}")
    console.print(table)
    for item in record["tooth_limits"]:
        lo, hi = item["theta_rad"]
        console.print(f"no teeth on the {item['gear']} gear from {math.degrees(lo):.1f} to "
                      f"{math.degrees(hi):.1f} deg: {item['reason']}")
    for line in record["reasons"]:
        console.print(f"[red]{line}[/red]")
    for line in record["warnings"]:
        console.print(f"[yellow]warning:[/yellow] {line}")
    console.print("files: " + ", ".join(record["files"].values()))
    _render_part_files(console, record)


def _ratio_table(text: str | None):
    """The rows of ``--ratio-table`` (None without one)."""
    if text is None:
        return None
    if not text.strip():
        fail("--ratio-table", text, "names no file")
    theta, ratio = read_ratio_table(text)
    return tuple(theta), tuple(ratio)


@click.command("build")
@linear_ratio_options(required=False)
@quantity_option("--turn", "turn_rad", kind="angle", unit="deg", positive=True, default="360deg",
                 show_default=True,
                 help="Driving turn of a linear or expression ratio, at most one revolution "
                      "(refused with --ellipse and --ratio-table, which set their own).")
@quantity_option("--ellipse", "eccentricity", kind="dimensionless", unit="", nonnegative=True,
                 default=None, example="0.3",
                 help="Closed pair of identical ellipses of this eccentricity about their foci, "
                      "0 to 0.98 (ratios within 0.01 to 100).")
@click.option("--ratio-table", "ratio_table", default=None, metavar="FILE",
              help=f"CSV with the header theta_rad,ratio: at least 2 rows, angles strictly "
                   f"increasing over at most one turn, ratios {RATIO_SPAN}; at most "
                   f"{limits.MAX_TABLE_BYTES // 1_000_000} MB.")
@click.option("--expression", default=None,
              help=f"Ratio as an expression in theta, e.g. '1 + 0.2*sin(theta)', {RATIO_SPAN} over "
                   f"the turn.")
@centre_distance_option
@click.option("--teeth", type=int, required=True,
              help=f"Circular pitches along the driving pitch curve (its whole domain), "
                   f"{limits.MIN_TEETH} to {limits.MAX_TEETH} on either gear (a closed pair's "
                   f"driven gear carries them times the driving turns it takes to close); the "
                   f"module they make must be {help_span(limits.MODULE_RANGE_M)}.")
@rack_options(pressure_angle="14.5deg", backlash="0.1mm",
              backlash_what="Backlash and print clearance j of the pair")
@click.option("--pictures/--no-pictures", default=True, show_default=True,
              help="Write pair.png, ratio.png, torque.png and animation.gif.")
@tooth_options
@formats_option(GEAR_FORMATS, GEAR_FORMATS_HELP)
@json_option
def build_command(g0, slope_per_rad, turn_rad, eccentricity, ratio_table, expression,
                  centre_distance_m, teeth, pressure_angle_rad, backlash_m, pictures,
                  addendum_coef, clearance_coef, tip_radius_coef, thickness_m, bore_text,
                  bore_clearance_m, hub_wall_m, hub_length_m, chamfer_m, out_dir, overwrite, formats,
                  json_out):
    """A checked non-circular gear pair: STLs (mm), profiles, pitch curves, mesh check, pictures.

    Exit status 0 when the pair meshes over its working range, 3 when it does
    not (mesh_check.json and the pictures are written, the STLs are not, and
    those of an earlier run are removed), 2 for bad input or a pair on which
    no teeth fit.
    """
    sources = [name for name, value in (("--g0/--slope", g0 if g0 is not None else slope_per_rad),
                                        ("--ellipse", eccentricity), ("--ratio-table", ratio_table),
                                        ("--expression", expression)) if value is not None]
    if len(sources) != 1:
        fail(None, None, "give exactly one ratio: --g0 with --slope, --ellipse, --ratio-table or "
                         f"--expression (got {', '.join(sources) if sources else 'none'})")
    if sources[0] in ("--ellipse", "--ratio-table") and option_given("turn_rad"):
        fail("--turn", None, f"applies to --g0/--slope and --expression only; {sources[0]} sets "
                             f"its own turn")
    with design_errors(TOOTH_FIELDS):
        table = _ratio_table(ratio_table)
        try:
            design = GearPairDesign(
                centre_distance_m=centre_distance_m, teeth=teeth,
                pressure_angle_rad=pressure_angle_rad,
                body=_body_spec(thickness_m, bore_text, bore_clearance_m, hub_wall_m, hub_length_m,
                                chamfer_m, allow_none=False),
                g0=g0, slope_per_rad=slope_per_rad, turn_rad=turn_rad, eccentricity=eccentricity,
                ratio_table=table, expression=expression, addendum_coef=addendum_coef,
                clearance_coef=clearance_coef, backlash_m=backlash_m,
                tip_radius_coef=tip_radius_coef)
        except InvalidDesign as exc:
            if table is not None and exc.field in ("ratio", "theta_rad"):
                fail("--ratio-table", ratio_table, str(exc))
            raise
        log = ItemLog(json_out)
        with claimed(out_dir, PAIR_OUTPUT, overwrite), progress(json_out) as bar:
            state = {}

            def step(stage, total):
                if stage is not None:
                    if "stage" in state:
                        log(f"{state['stage']}: done")
                    state["task"] = bar.add_task(stage, total=total)
                    state["stage"] = stage
                else:
                    bar.advance(state["task"], total)

            built = build_pair(design, progress=step, bodies=True, workers=min(2, os.cpu_count() or 1))
            if "stage" in state:
                log(f"{state.pop('stage')}: done")
            log(_pair_line(built))
            record = write_pair(built, out_dir, pictures=pictures, progress=step, formats=formats)
            if "stage" in state:
                log(f"{state.pop('stage')}: done")
            log(f"{len(record['files'])} files written in {out_dir}"
                + ("" if record["meshes"] else " (no STLs: the pair does not mesh)"))
    record["files"] = {key: str(out_dir / name) for key, name in record["files"].items()}
    emit(record, json_out, render=_render_build)
    if not record["meshes"]:
        click.echo(error_line(f"the pair does not mesh: {'; '.join(record['reasons'])}; "
                              f"no STLs written, see {out_dir / 'mesh_check.json'}"), err=True)
        raise SystemExit(3)
