"""``aerotail gears``: ratio profiles, stroke simulation, spur gears and checked non-circular pairs."""

from __future__ import annotations

import math
from pathlib import Path

import click
from rich.console import Console
from rich.table import Table

from aerotail.cli._common import (
    ItemLog,
    design_errors,
    emit,
    fail,
    json_option,
    progress,
    quantity_option,
)

__all__ = ["gears_group"]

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
                        required=True, example="100g", help="Body mass M."),
        quantity_option("--jump-height", "jump_height_m", kind="length", unit="m", positive=True,
                        required=True, example="1m", help="Target apex height h."),
        quantity_option("--stroke", "stroke_m", kind="length", unit="m", positive=True,
                        required=True, example="0.2m", help="Spring and leg stroke x_max."),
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
                 default="0.13", show_default=True, help="Ratio margin rho of the gear pair.")
@quantity_option("--turn", "turn_rad", kind="angle", unit="deg", positive=True,
                 default="360deg", show_default=True, help="Driving-gear turn Theta.")
@json_option
def design_command(body_mass_kg, jump_height_m, stroke_m, margin_rad, turn_rad, json_out):
    """Spring, take-off speed and ratio profiles (linear and gear pair) for a jump."""
    from gears.requirements import JumpRequirements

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


def write_plot(results: dict, path: Path) -> None:
    """Forces and speeds against time of both variants, as an image at ``path``."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    figure = Figure(figsize=(8, 7), layout="constrained")
    FigureCanvasAgg(figure)
    forces, speeds = figure.subplots(2, 1, sharex=True)
    styles = {"csea": ("C0", "C-SEA (CVT)"), "sea": ("C1", "SEA")}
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
    figure.savefig(path, dpi=120)


@gears_group.command("simulate")
@requirement_options
@quantity_option("--actuator-mass", "actuator_mass_kg", kind="mass", unit="g", positive=True,
                 default="10g", show_default=True, help="Actuator moving mass m2.")
@quantity_option("--slope", "slope_per_m", kind="per_length", unit="1/m", required=True,
                 example="9.9/m", help="Slope R of the ratio Gr = G0 - R x_in.")
@quantity_option("--g0", "g0", kind="dimensionless", unit="", positive=True, default=2.0,
                 show_default=True, help="Ratio G0 at the start of the stroke.")
@click.option("--actuator", default="ideal", show_default=True,
              help="ideal (constant force F0) or linear (F0 - k_m v).")
@quantity_option("--motor-damping", "motor_damping_N_s_per_m", kind="damping", unit="N*s/m",
                 positive=True, default=None, example="2N*s/m",
                 help="k_m of the linear motor (required with --actuator linear).")
@click.option("--method", default="events", show_default=True,
              help="events (adaptive, located events) or rk4 (fixed step).")
@quantity_option("--step", "step_s", kind="time", unit="ms", positive=True, default="0.1ms",
                 show_default=True, help="RK4 step; sampling of the time series.")
@click.option("--plot", "plot_path", type=click.Path(dir_okay=False, path_type=Path), default=None,
              help="Write forces and speeds against time to this image (PNG).")
@json_option
def simulate_command(body_mass_kg, jump_height_m, stroke_m, actuator_mass_kg, slope_per_m, g0,
                     actuator, motor_damping_N_s_per_m, method, step_s, plot_path, json_out):
    """Simulate the stroke with the CVT (csea) and without it (sea), rest to lift-off."""
    from gears.requirements import JumpRequirements
    from gears.simulate import StrokeModel, simulate_variants

    if actuator == "linear" and motor_damping_N_s_per_m is None:
        fail("--motor-damping", None, "required with --actuator linear")
    if actuator == "ideal" and motor_damping_N_s_per_m is not None:
        fail("--motor-damping", None, "applies to --actuator linear only")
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
        record["plot"] = str(plot_path)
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


def tooth_options(command):
    """Rack and body options shared by ``spur`` and ``build``."""
    for decorator in reversed((
        quantity_option("--addendum", "addendum_coef", kind="dimensionless", unit="", positive=True,
                        default=1.0, show_default=True, help="Addendum coefficient ha (tips ha m proud)."),
        quantity_option("--clearance", "clearance_coef", kind="dimensionless", unit="",
                        nonnegative=True, default=0.25, show_default=True,
                        help="Root clearance coefficient c (roots (ha + c) m deep)."),
        quantity_option("--tip-radius", "tip_radius_coef", kind="dimensionless", unit="",
                        nonnegative=True, default=0.25, show_default=True,
                        help="Cutter tip radius over the module (the root fillet)."),
        quantity_option("--thickness", "thickness_m", kind="length", unit="mm", positive=True,
                        default="6mm", show_default=True, help="Face width of the gear body."),
        click.option("--bore", "bore_text", default="hex:5.5mm", show_default=True,
                     help="Shaft hole: hex:ACROSS_FLATS (the nut glued in), round:DIAMETER, or none."),
        quantity_option("--bore-clearance", "bore_clearance_m", kind="length", unit="mm",
                        nonnegative=True, default="0.1mm", show_default=True,
                        help="Print clearance added to each side of the bore."),
        quantity_option("--hub-wall", "hub_wall_m", kind="length", unit="mm", positive=True,
                        default="2mm", show_default=True, help="Material around the bore's corners."),
        quantity_option("--hub-length", "hub_length_m", kind="length", unit="mm", nonnegative=True,
                        default="2mm", show_default=True, help="Hub boss above the top face (0: none)."),
        quantity_option("--chamfer", "chamfer_m", kind="length", unit="mm", nonnegative=True,
                        default="0.3mm", show_default=True, help="Chamfer of the body's outer edges."),
        click.option("--out", "out_dir", required=True,
                     type=click.Path(file_okay=False, path_type=Path), help="Output folder."),
    )):
        command = decorator(command)
    return command


def _body_spec(thickness_m, bore_text, bore_clearance_m, hub_wall_m, hub_length_m, chamfer_m,
               allow_none: bool):
    from aerotail.units import UnitError, parse_quantity
    from gears.body import BodySpec, Bore

    def length(text):
        try:
            return parse_quantity(text, "length", "mm")
        except UnitError as exc:
            fail("--bore", bore_text, str(exc))

    if bore_text.strip().lower() == "none":
        if not allow_none:
            fail("--bore", bore_text, "a gear pair needs a bore on each shaft (hex:SIZE or round:SIZE)")
        bore = None
    else:
        bore = Bore.parse(bore_text, length, bore_clearance_m)
    return BodySpec(thickness_m, bore, hub_wall_m=hub_wall_m, hub_length_m=hub_length_m,
                    chamfer_m=chamfer_m)


def _write_outline_csv(points, path: Path) -> None:
    from geomtools.export import atomic_write_text

    rows = ["x_mm,y_mm"] + [f"{x * 1e3:.9g},{y * 1e3:.9g}" for x, y in points]
    atomic_write_text(path, "\n".join(rows) + "\n")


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
@click.option("--teeth", type=int, required=True, help="Number of teeth z.")
@quantity_option("--module", "module_m", kind="length", unit="mm", positive=True, required=True,
                 example="2mm", help="Module m (pitch diameter z m).")
@quantity_option("--pressure-angle", "pressure_angle_rad", kind="angle", unit="deg", positive=True,
                 default="20deg", show_default=True, help="Pressure angle of the rack.")
@quantity_option("--backlash", "backlash_m", kind="length", unit="mm", nonnegative=True,
                 default="0mm", show_default=True,
                 help="Backlash allowance j of a pair (each gear thinned by j/2).")
@click.option("--rack-teeth", type=int, default=0, show_default=True,
              help="Also write the mating rack with this many teeth (0: none).")
@tooth_options
@json_option
def spur_command(teeth, module_m, pressure_angle_rad, backlash_m, rack_teeth, addendum_coef,
                 clearance_coef, tip_radius_coef, thickness_m, bore_text, bore_clearance_m,
                 hub_wall_m, hub_length_m, chamfer_m, out_dir, json_out):
    """An involute spur gear cut by its rack: profile.csv and gear.stl (mm)."""
    from gears.rack import RackCutter
    from gears.spur import spur_gear
    from geomtools.export import write_stl
    from geomtools.meshcheck import to_trimesh
    from geomtools.solids import extrude

    if rack_teeth < 0:
        fail("--rack-teeth", rack_teeth, "must not be negative")
    with design_errors(TOOTH_FIELDS):
        cutter = RackCutter(module_m, pressure_angle_rad, addendum_coef, clearance_coef,
                            backlash_m, tip_radius_coef)
        body = _body_spec(thickness_m, bore_text, bore_clearance_m, hub_wall_m, hub_length_m,
                          chamfer_m, allow_none=True)
        with progress(json_out) as bar:
            bar.add_task("cutting the gear", total=None)
            gear = spur_gear(teeth, cutter, body)
            solid = gear.body()
            rack = cutter.mating_rack_outline(rack_teeth) if rack_teeth else None
    out_dir.mkdir(parents=True, exist_ok=True)
    record = gear.to_record()
    _write_outline_csv(gear.outline_points(), out_dir / "profile.csv")
    report = write_stl(to_trimesh(solid), out_dir / "gear.stl", unit="mm")
    files = {"profile": "profile.csv", "gear": "gear.stl"}
    record.update(volume_m3=report.volume, watertight=report.watertight)
    if rack is not None:
        # In the rack's own frame: pitch line on y = 0, teeth pointing to +y,
        # the first tooth centred on x = 0.
        _write_outline_csv(rack, out_dir / "rack_profile.csv")
        write_stl(to_trimesh(extrude(rack, 0.0, thickness_m)), out_dir / "rack.stl", unit="mm")
        files.update(rack_profile="rack_profile.csv", rack="rack.stl")
    record["files"] = {key: str(out_dir / name) for key, name in files.items()}
    import json as _json

    from geomtools.export import atomic_write_text

    atomic_write_text(out_dir / "gear.json", _json.dumps(record, indent=2) + "\n")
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


@gears_group.command("build")
@quantity_option("--g0", "g0", kind="dimensionless", unit="", positive=True, default=None,
                 example="1.96", help="Linear ratio Gr = G0 - R theta: G0.")
@quantity_option("--slope", "slope_per_rad", kind="per_angle", unit="1/rad", default=None,
                 example="0.306/rad", help="Linear ratio: slope R.")
@quantity_option("--turn", "turn_rad", kind="angle", unit="deg", positive=True, default="360deg",
                 show_default=True, help="Driving turn of a linear or expression ratio.")
@quantity_option("--ellipse", "eccentricity", kind="dimensionless", unit="", nonnegative=True,
                 default=None, example="0.3",
                 help="Closed pair of identical ellipses of this eccentricity about their foci.")
@click.option("--ratio-table", "ratio_table", type=click.Path(dir_okay=False, path_type=Path),
              default=None, help="CSV with columns theta_rad,ratio.")
@click.option("--expression", default=None, help="Ratio as an expression in theta, e.g. '1 + 0.2*sin(theta)'.")
@quantity_option("--centre-distance", "centre_distance_m", kind="length", unit="mm", required=True,
                 example="3cm", help="Distance A between the gear axes.")
@click.option("--teeth", type=int, required=True,
              help="Circular pitches along the driving pitch curve (its whole domain).")
@quantity_option("--pressure-angle", "pressure_angle_rad", kind="angle", unit="deg", positive=True,
                 default="14.5deg", show_default=True, help="Pressure angle of the rack.")
@quantity_option("--backlash", "backlash_m", kind="length", unit="mm", nonnegative=True,
                 default="0.1mm", show_default=True,
                 help="Backlash and print clearance j of the pair (each gear thinned by j/2).")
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
    not (mesh_check.json and the pictures are written, the STLs are not),
    2 for bad input or a pair on which no teeth fit.
    """
    from gears.pair import GearPairDesign, build_pair, write_pair
    from gears.pitch import read_ratio_table

    sources = [name for name, value in (("--g0/--slope", g0 if g0 is not None else slope_per_rad),
                                        ("--ellipse", eccentricity), ("--ratio-table", ratio_table),
                                        ("--expression", expression)) if value is not None]
    if len(sources) != 1:
        fail(None, None, "give exactly one ratio: --g0 with --slope, --ellipse, --ratio-table or "
                         f"--expression (got {', '.join(sources) if sources else 'none'})")
    with design_errors(TOOTH_FIELDS):
        table = read_ratio_table(ratio_table) if ratio_table is not None else None
        design = GearPairDesign(
            centre_distance_m=centre_distance_m, teeth=teeth, pressure_angle_rad=pressure_angle_rad,
            body=_body_spec(thickness_m, bore_text, bore_clearance_m, hub_wall_m, hub_length_m,
                            chamfer_m, allow_none=False),
            g0=g0, slope_per_rad=slope_per_rad, turn_rad=turn_rad, eccentricity=eccentricity,
            ratio_table=None if table is None else (tuple(table[0]), tuple(table[1])),
            expression=expression, addendum_coef=addendum_coef, clearance_coef=clearance_coef,
            backlash_m=backlash_m, tip_radius_coef=tip_radius_coef)
        log = ItemLog(json_out)
        with progress(json_out) as bar:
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
        from aerotail.cli._common import error_line

        click.echo(error_line(f"the pair does not mesh: {'; '.join(record['reasons'])}; "
                              f"no STLs written, see {out_dir / 'mesh_check.json'}"), err=True)
        raise SystemExit(3)
