"""``aerotail gears``: ratio profiles, stroke simulation, spur gears and checked non-circular pairs.

Every input is held to the ranges of :mod:`gears.limits` (each option's help
states its own); a value outside them, or an option that does not apply to
the chosen variant, is refused with one line before any work.  ``spur`` and
``build`` write into an ``--out`` folder under the output-folder rule
(:mod:`geomtools.outdir`): a folder holding anything but an earlier result
of the same command is refused, and a result never stands beside files of
an earlier run that this one did not write.
"""

from __future__ import annotations

import math
from io import BytesIO
from pathlib import Path

import click
from rich.console import Console
from rich.table import Table

from aerotail.cli._common import (
    OUT_FOLDER,
    ItemLog,
    design_errors,
    emit,
    error_line,
    fail,
    json_option,
    progress,
    quantity_option,
)
from aerotail.cli.gears_choose import choose_command
from aerotail.cli.gears_common import (
    _RATIOS,
    PLOT_SUFFIXES,
    _given,
    _length,
    _mass,
    _os_reason,
    _span,
    claimed,
    plot_target,
)
from aerotail.cli.gears_strength import strength_command
from geomtools.units import UnitError, parse_quantity
from gears import limits
from gears.body import BodySpec, Bore
from gears.pair import PAIR_OUTPUT, GearPairDesign, build_pair, write_pair
from gears.rack import PRESSURE_ANGLE_RANGE_DEG, RackCutter
from gears.requirements import JumpRequirements
from gears.simulate import simulate_variants
from gears.spur import SPUR_OUTPUT, check_spur, spur_gear, write_spur
from gears.stroke import StrokeModel
from gears.tables import read_ratio_table
from geomtools import export
from geomtools.errors import InvalidDesign

__all__ = ["PLOT_SUFFIXES", "gears_group"]

#: Design-record field -> the option that sets it.
FIELD_TO_OPTION = {
    "body_mass_kg": "--body-mass",
    "jump_height_m": "--jump-height",
    "stroke_m": "--stroke",
    "turn_rad": "--turn",
    "margin_rad": "--margin",
    "actuator_mass_kg": "--actuator-mass",
    "slope_per_m": "--slope",
    "g0": "--g0",
    "actuator": "--actuator",
    "motor_damping_N_s_per_m": "--motor-damping",
    "step_s": "--step",
    "method": "--method",
}


@click.group("gears")
def gears_group():
    """Non-circular gear ratio profiles for a CVT series-elastic leg."""


def requirement_options(command):
    """The jump-requirement options shared by ``design`` and ``simulate``."""
    for decorator in reversed((
        quantity_option("--body-mass", "body_mass_kg", kind="mass", unit="g", positive=True,
                        required=True, example="100g",
                        help=f"Body mass M, {_span(limits.BODY_MASS_RANGE_KG, _mass)}."),
        quantity_option("--jump-height", "jump_height_m", kind="length", unit="m", positive=True,
                        required=True, example="1m",
                        help=f"Target apex height h, {_span(limits.JUMP_HEIGHT_RANGE_M)}."),
        quantity_option("--stroke", "stroke_m", kind="length", unit="m", positive=True,
                        required=True, example="0.2m",
                        help=f"Spring and leg stroke x_max, {_span(limits.STROKE_RANGE_M)}."),
    )):
        command = decorator(command)
    return command


def _render_design(console: Console, record: dict) -> None:
    table = Table(title="jump requirements and ratio profiles")
    table.add_column("quantity")
    table.add_column("value", justify="right")
    table.add_column("unit")
    rot = record["rotational"]
    rows = [
        ("spring rate k", record["spring_rate_N_per_m"], "N/m"),
        ("take-off speed", record["takeoff_speed_m_per_s"], "m/s"),
        ("full spring force F0", record["spring_force_N"], "N"),
        ("linear G0", record["g0"], ""),
        ("linear slope R", record["slope_per_m"], "1/m"),
        ("rotational G0", rot["g0"], ""),
        ("rotational slope R", rot["slope_per_rad"], "1/rad"),
        ("margin rho", rot["margin_rad"], "rad"),
        ("turn Theta", rot["turn_rad"], "rad"),
    ]
    for name, value, unit in rows:
        table.add_row(name, f"{value:.4g}", unit)
    console.print(table)


@gears_group.command("design")
@requirement_options
@quantity_option("--margin", "margin_rad", kind="angle", unit="rad", positive=True,
                 default="0.13", show_default=True,
                 help="Ratio margin rho of the gear pair, G0 = (Theta + rho) R: from the margin that ends "
                      "the ratio at 0.01 (0.0317 rad over a whole turn) to the turn itself.")
@quantity_option("--turn", "turn_rad", kind="angle", unit="deg", positive=True,
                 default="360deg", show_default=True,
                 help="Driving-gear turn Theta, at most one revolution (as for gears build).")
@json_option
def design_command(body_mass_kg, jump_height_m, stroke_m, margin_rad, turn_rad, json_out):
    """Spring, take-off speed and ratio profiles (linear and gear pair) for a jump."""
    with design_errors(FIELD_TO_OPTION):
        record = JumpRequirements(body_mass_kg, jump_height_m, stroke_m).to_record(
            turn_rad=turn_rad, margin_rad=margin_rad)
    emit(record, json_out, render=_render_design)


_ROWS = (
    ("lift-off time", "liftoff_time_s", 1e3, "ms"),
    ("take-off speed", "takeoff_speed_m_per_s", 1.0, "m/s"),
    ("jump height", "jump_height_m", 1e2, "cm"),
    ("peak output force", "peak_output_force_N", 1.0, "N"),
    ("peak actuator speed", "peak_actuator_speed_m_per_s", 1.0, "m/s"),
)


def _render_simulation(console: Console, record: dict) -> None:
    table = Table(title="simulated stroke")
    table.add_column("quantity")
    table.add_column("C-SEA (CVT)", justify="right")
    table.add_column("SEA", justify="right")
    table.add_column("unit")
    for name, key, scale, unit in _ROWS:
        table.add_row(name, f"{record['csea'][key] * scale:.4g}", f"{record['sea'][key] * scale:.4g}",
                      unit)
    console.print(table)
    if "plot" in record:
        console.print(f"plot: {record['plot']}")


#: Image formats ``--plot`` writes, named by the file's suffix.
#: Colour and label of each run a plot may show: the variants, and a pair's two strokes.
PLOT_STYLES = {"csea": ("C0", "C-SEA (CVT)"), "sea": ("C1", "SEA")}
PAIR_PLOT_STYLES = {"ideal": ("C0", "pair as designed"), "as_cut": ("C3", "pair as cut")}


def write_plot(results: dict, path: Path, option: str = "--plot", styles: dict | None = None) -> None:
    """Forces and speeds against time of every run in ``results``, as an image at ``path``.

    ``styles`` gives each run's colour and label (:data:`PLOT_STYLES` by default).

    The format is the one ``path``'s suffix names (:data:`PLOT_SUFFIXES`);
    the file is written whole or not at all.

    Raises
    ------
    UsageFailure
        When the file cannot be written (one line against ``option``).
    """
    # Deferred: matplotlib is loaded only when a plot is asked for.
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    figure = Figure(figsize=(8, 7), layout="constrained")
    FigureCanvasAgg(figure)
    forces, speeds = figure.subplots(2, 1, sharex=True)
    styles = PLOT_STYLES if styles is None else styles
    for variant, result in results.items():
        colour, label = styles[variant]
        s = result.series
        t_ms = s["t_s"] * 1e3
        forces.plot(t_ms, s["F_out_N"], color=colour, label=f"{label}: output force")
        forces.plot(t_ms, s["F_in_N"], color=colour, linestyle="--", label=f"{label}: spring force")
        speeds.plot(t_ms, s["v_out_m_per_s"], color=colour, label=f"{label}: body")
        speeds.plot(t_ms, s["v_u_m_per_s"], color=colour, linestyle="--", label=f"{label}: actuator")
    forces.set_ylabel("force (N)")
    forces.legend(fontsize="small")
    forces.grid(alpha=0.3)
    speeds.set_ylabel("speed (m/s)")
    speeds.set_xlabel("time (ms)")
    speeds.legend(fontsize="small")
    speeds.grid(alpha=0.3)
    buffer = BytesIO()
    figure.savefig(buffer, format=path.suffix[1:].lower(), dpi=120)
    try:
        export.atomic_write_bytes(path, buffer.getvalue())
    except OSError as exc:
        fail(option, str(path), f"cannot be written: {_os_reason(exc)}")


def _render_pair_simulation(console: Console, record: dict) -> None:
    table = Table(title=f"simulated stroke of the pair in {record['pair']}")
    table.add_column("quantity")
    table.add_column("ideal (designed)", justify="right")
    table.add_column("as cut", justify="right")
    table.add_column("difference", justify="right")
    table.add_column("unit")
    for name, key, scale, unit in _ROWS:
        ideal, cut = record["ideal"][key] * scale, record["as_cut"][key] * scale
        table.add_row(name, f"{ideal:.4g}", f"{cut:.4g}", f"{cut - ideal:+.3g}", unit)
    console.print(table)
    diff = record["difference"]
    for name in ("ideal", "as_cut"):
        run = record[name]
        lo, hi = run["theta_range_rad"]
        console.print(f"{name}: driving turn {math.degrees(lo):.1f} to {math.degrees(hi):.1f} deg, "
                      f"leg leaves {run['liftoff']} ({run['output_travel_m'] * 1e3:.4g} mm)")
    console.print(
        f"jump height as cut minus ideal: {diff['jump_height_m'] * 1e2:+.3g} cm "
        f"({diff['jump_height_rel']:+.2%}), of which the working range "
        f"{diff['from_working_range']['jump_height_m'] * 1e2:+.3g} cm and the as-cut ratio "
        f"{diff['from_as_cut_ratio']['jump_height_m'] * 1e2:+.3g} cm")
    if "plot" in record:
        console.print(f"plot: {record['plot']}")


@gears_group.command("simulate")
@requirement_options
@quantity_option("--actuator-mass", "actuator_mass_kg", kind="mass", unit="g", positive=True,
                 default="10g", show_default=True,
                 help=f"Actuator moving mass m2, {_span(limits.ACTUATOR_MASS_RANGE_KG, _mass)}, "
                      f"lighter than its force F0 can lift.")
@quantity_option("--slope", "slope_per_m", kind="per_length", unit="1/m", default=None,
                 example="9.9/m",
                 help=f"Slope R of the ratio Gr = G0 - R x_in; Gr stays within {_RATIOS} over "
                      f"the stroke.  Required unless --pair is given.")
@quantity_option("--g0", "g0", kind="dimensionless", unit="", positive=True, default=2.0,
                 show_default=True, help=f"Ratio G0 at the start of the stroke, {_RATIOS}.")
@click.option("--pair", "pair_dir", default=None, metavar="PAIR_DIR",
              help="Instead of --slope and --g0: the folder of a pair built by 'gears build' that "
                   "meshes.  The stroke is run with its designed ratio over the whole turn (ideal) "
                   "and with the ratio its cut teeth transmit over the working range (as_cut), "
                   "a drum and a pinion tying the turns to the spring and leg strokes.")
@click.option("--actuator", default="ideal", show_default=True,
              help="ideal (constant force F0) or linear (F0 - k_m v).")
@quantity_option("--motor-damping", "motor_damping_N_s_per_m", kind="damping", unit="N*s/m",
                 positive=True, default=None, example="2N*s/m",
                 help="k_m of the linear motor (required with --actuator linear, refused "
                      "otherwise); refused when its no-load speed F0 / k_m cannot carry the "
                      "actuator through its travel within the simulated time, or its damping "
                      "time m2 / k_m is too short to resolve in that many steps.")
@click.option("--method", default="events", show_default=True,
              help="events (adaptive, located events) or rk4 (fixed step).")
@quantity_option("--step", "step_s", kind="time", unit="ms", positive=True, default="0.1ms",
                 show_default=True,
                 help=f"RK4 step; sampling of the time series.  A stroke is simulated for at "
                      f"most {limits.MAX_STROKE_STEPS:,} steps (and 10 s): the step must lie "
                      f"between 2 x 2 sqrt(M / k) / {limits.MAX_STROKE_STEPS:,} and "
                      f"2 sqrt(M / k) / {limits.MIN_STROKE_STEPS} (9 us to 9 ms for the "
                      f"published jump).")
@click.option("--plot", "plot_text", default=None, metavar="FILE",
              help=f"Write forces and speeds against time to this image file, exactly as "
                   f"named: its suffix names the format ({', '.join(PLOT_SUFFIXES)}); its folder "
                   f"must exist.")
@json_option
def simulate_command(body_mass_kg, jump_height_m, stroke_m, actuator_mass_kg, slope_per_m, g0,
                     pair_dir, actuator, motor_damping_N_s_per_m, method, step_s, plot_text,
                     json_out):
    """Simulate the stroke with the CVT (csea) and without it (sea), rest to lift-off.

    With --pair, the CVT is a built gear pair, simulated as designed (ideal)
    and as its teeth are cut (as_cut), and the difference is reported.
    """
    if pair_dir is not None and (slope_per_m is not None or _given("g0")):
        fail(None, None, "--pair replaces --slope and --g0: give either --pair or --slope "
                         "(with --g0), not both")
    if pair_dir is None and slope_per_m is None:
        fail("--slope", None, "required (or --pair PAIR_DIR)")
    if pair_dir is not None and not pair_dir.strip():
        fail("--pair", pair_dir, "names no folder")
    if actuator == "linear" and motor_damping_N_s_per_m is None:
        fail("--motor-damping", None, "required with --actuator linear")
    if actuator == "ideal" and motor_damping_N_s_per_m is not None:
        fail("--motor-damping", None, "applies to --actuator linear only")
    plot_path = plot_target(plot_text) if plot_text is not None else None
    if pair_dir is not None:
        # Deferred: only a pair's stroke reads pair folders.
        from gears.as_cut import read_cut_pair, simulate_pair

        with design_errors({**FIELD_TO_OPTION, "pair": "--pair"}):
            requirements = JumpRequirements(body_mass_kg, jump_height_m, stroke_m)
            pair = read_cut_pair(pair_dir)
            with progress(json_out) as bar:
                bar.add_task("simulating the stroke, ideal and as cut", total=None)
                stroke = simulate_pair(pair, requirements, actuator_mass_kg, actuator=actuator,
                                       motor_damping_N_s_per_m=motor_damping_N_s_per_m or 0.0,
                                       method=method, step_s=step_s)
        record = stroke.to_record()
        if plot_path is not None:
            write_plot({name: stroke.results[name] for name in ("ideal", "as_cut")}, plot_path,
                       styles=PAIR_PLOT_STYLES)
            record["plot"] = plot_text
        emit(record, json_out, render=_render_pair_simulation)
        return
    with design_errors(FIELD_TO_OPTION):
        model = StrokeModel.from_requirements(
            JumpRequirements(body_mass_kg, jump_height_m, stroke_m), actuator_mass_kg,
            slope_per_m, g0=g0, actuator=actuator,
            motor_damping_N_s_per_m=motor_damping_N_s_per_m or 0.0)
        with progress(json_out) as bar:
            bar.add_task("simulating the stroke", total=None)
            results = simulate_variants(model, method=method, step_s=step_s)
    record = {variant: result.to_record() for variant, result in results.items()}
    if plot_path is not None:
        write_plot(results, plot_path)
        record["plot"] = plot_text
    emit(record, json_out, render=_render_simulation)


# ---------------------------------------------------------------------------
# Teeth: spur gears and non-circular pairs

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
    options = (
        quantity_option("--pressure-angle", "pressure_angle_rad", kind="angle", unit="deg",
                        positive=True, default=pressure_angle, show_default=True,
                        help=f"Pressure angle of the rack, {low:g} to {high:g} deg."),
        quantity_option("--backlash", "backlash_m", kind="length", unit="mm", nonnegative=True,
                        default=backlash, show_default=True,
                        help=f"{backlash_what} (each gear thinned by j/2), up to a quarter pitch."),
    )

    def decorate(command):
        for decorator in reversed(options):
            command = decorator(command)
        return command

    return decorate


def tooth_options(command):
    """Rack and body options shared by ``spur`` and ``build``."""
    body_lengths = _span((limits.MIN_THICKNESS_M, limits.MAX_BODY_LENGTH_M))
    for decorator in reversed((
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
                        help=f"Face width of the gear body, {body_lengths}."),
        click.option("--bore", "bore_text", default="hex:5.5mm", show_default=True,
                     help=f"Shaft hole: hex:ACROSS_FLATS (the nut glued in), round:DIAMETER, or "
                          f"none; the size {_span(limits.BORE_SIZE_RANGE_M)}."),
        quantity_option("--bore-clearance", "bore_clearance_m", kind="length", unit="mm",
                        nonnegative=True, default="0.1mm", show_default=True,
                        help=f"Print clearance added to each side of the bore, up to "
                             f"{_length(limits.MAX_BORE_CLEARANCE_M)}."),
        quantity_option("--hub-wall", "hub_wall_m", kind="length", unit="mm", positive=True,
                        default="2mm", show_default=True,
                        help=f"Material around the bore's corners, "
                             f"{_span((limits.MIN_HUB_WALL_M, limits.MAX_BODY_LENGTH_M))}."),
        quantity_option("--hub-length", "hub_length_m", kind="length", unit="mm", nonnegative=True,
                        default="2mm", show_default=True,
                        help=f"Hub boss above the top face, 0 (none) to "
                             f"{_length(limits.MAX_BODY_LENGTH_M)}."),
        quantity_option("--chamfer", "chamfer_m", kind="length", unit="mm", nonnegative=True,
                        default="0.3mm", show_default=True,
                        help="Chamfer of the body's outer edges, under a third of the thickness."),
        click.option("--out", "out_dir", required=True, type=OUT_FOLDER,
                     help="Output folder: new, empty, or the folder of an earlier run of the "
                          "same command (its files are replaced)."),
    )):
        command = decorator(command)
    return command


def _body_spec(thickness_m, bore_text, bore_clearance_m, hub_wall_m, hub_length_m, chamfer_m,
               allow_none: bool):
    """The :class:`gears.body.BodySpec` of the body options.

    ``--bore none`` (where ``allow_none``) makes a solid body: then the
    hub options, which shape the hub around a bore, are refused if given.
    """
    def length(text):
        try:
            return parse_quantity(text, "length", "mm")
        except UnitError as exc:
            fail("--bore", bore_text, str(exc))

    if bore_text.strip().lower() == "none":
        if not allow_none:
            fail("--bore", bore_text, "a gear pair needs a bore on each shaft (hex:SIZE or round:SIZE)")
        for name, option in (("bore_clearance_m", "--bore-clearance"), ("hub_wall_m", "--hub-wall"),
                             ("hub_length_m", "--hub-length")):
            if _given(name):
                fail(option, None, f"applies to a bore; --bore {bore_text} makes a solid body "
                                   f"without hub")
        bore = None
    else:
        bore = Bore.parse(bore_text, length, bore_clearance_m)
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


@gears_group.command("spur")
@click.option("--teeth", type=int, required=True,
              help=f"Number of teeth z, {limits.MIN_SPUR_TEETH} to {limits.MAX_SPUR_TEETH}.")
@quantity_option("--module", "module_m", kind="length", unit="mm", positive=True, required=True,
                 example="2mm",
                 help=f"Module m (pitch diameter z m), {_span(limits.MODULE_RANGE_M)}; the gear "
                      f"at most {_length(limits.MAX_SPUR_DIAMETER_M)} across its tips.")
@rack_options(pressure_angle="20deg", backlash="0mm", backlash_what="Backlash allowance j of a pair")
@click.option("--rack-teeth", type=int, default=0, show_default=True,
              help=f"Also write the mating rack with this many teeth: 0 (none) or 1 to "
                   f"{limits.MAX_RACK_TEETH}, the rack at most {_length(limits.MAX_RACK_LENGTH_M)} "
                   f"long.")
@tooth_options
@json_option
def spur_command(teeth, module_m, pressure_angle_rad, backlash_m, rack_teeth, addendum_coef,
                 clearance_coef, tip_radius_coef, thickness_m, bore_text, bore_clearance_m,
                 hub_wall_m, hub_length_m, chamfer_m, out_dir, json_out):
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
        with claimed(out_dir, SPUR_OUTPUT), progress(json_out) as bar:
            bar.add_task("cutting the gear", total=None)
            gear = spur_gear(teeth, cutter, body)
            record = write_spur(gear, out_dir, rack_teeth=rack_teeth)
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


def _ratio_table(text: str | None):
    """The rows of ``--ratio-table`` (None without one)."""
    if text is None:
        return None
    if not text.strip():
        fail("--ratio-table", text, "names no file")
    theta, ratio = read_ratio_table(text)
    return tuple(theta), tuple(ratio)


@gears_group.command("build")
@quantity_option("--g0", "g0", kind="dimensionless", unit="", positive=True, default=None,
                 example="1.96", help=f"Linear ratio Gr = G0 - R theta: G0, {_RATIOS}.")
@quantity_option("--slope", "slope_per_rad", kind="per_angle", unit="1/rad", default=None,
                 example="0.306/rad",
                 help=f"Linear ratio: slope R; Gr stays within {_RATIOS} over the turn.")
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
                   f"increasing over at most one turn, ratios {_RATIOS}; at most "
                   f"{limits.MAX_TABLE_BYTES // 1_000_000} MB.")
@click.option("--expression", default=None,
              help=f"Ratio as an expression in theta, e.g. '1 + 0.2*sin(theta)', {_RATIOS} over "
                   f"the turn.")
@quantity_option("--centre-distance", "centre_distance_m", kind="length", unit="mm", required=True,
                 example="3cm",
                 help=f"Distance A between the gear axes, {_span(limits.CENTRE_DISTANCE_RANGE_M)}.")
@click.option("--teeth", type=int, required=True,
              help=f"Circular pitches along the driving pitch curve (its whole domain), "
                   f"{limits.MIN_TEETH} to {limits.MAX_TEETH} on either gear (a closed pair's "
                   f"driven gear carries them times the driving turns it takes to close); the "
                   f"module they make must be {_span(limits.MODULE_RANGE_M)}.")
@rack_options(pressure_angle="14.5deg", backlash="0.1mm",
              backlash_what="Backlash and print clearance j of the pair")
@click.option("--pictures/--no-pictures", default=True, show_default=True,
              help="Write pair.png, ratio.png, torque.png and animation.gif.")
@tooth_options
@json_option
def build_command(g0, slope_per_rad, turn_rad, eccentricity, ratio_table, expression,
                  centre_distance_m, teeth, pressure_angle_rad, backlash_m, pictures,
                  addendum_coef, clearance_coef, tip_radius_coef, thickness_m, bore_text,
                  bore_clearance_m, hub_wall_m, hub_length_m, chamfer_m, out_dir, json_out):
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
    if sources[0] in ("--ellipse", "--ratio-table") and _given("turn_rad"):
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
        with claimed(out_dir, PAIR_OUTPUT), progress(json_out) as bar:
            state = {}

            def step(stage, total):
                if stage is not None:
                    if "stage" in state:
                        log(f"{state['stage']}: done")
                    state["task"] = bar.add_task(stage, total=total)
                    state["stage"] = stage
                else:
                    bar.advance(state["task"], total)

            built = build_pair(design, progress=step)
            if "stage" in state:
                log(f"{state.pop('stage')}: done")
            log(_pair_line(built))
            record = write_pair(built, out_dir, pictures=pictures, progress=step)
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


gears_group.add_command(strength_command)
gears_group.add_command(choose_command)
