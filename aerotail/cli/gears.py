"""``aerotail gears``: ratio profiles, stroke simulation, spur gears and checked non-circular pairs.

Every input is held to the ranges of :mod:`gears.limits` (each option's help
states its own); a value outside them, or an option that does not apply to
the chosen variant, is refused with one line before any work.  This module
holds the group and the ``design`` and ``simulate`` commands; the commands
that cut teeth are in :mod:`aerotail.cli.gears_build` (``spur``, ``build``),
:mod:`aerotail.cli.gears_strength`, :mod:`aerotail.cli.gears_choose` and
:mod:`aerotail.cli.gears_search`.
"""

from __future__ import annotations

import math
from io import BytesIO
from pathlib import Path

import click
from rich.console import Console
from rich.table import Table

from aerotail.cli._common import (
    design_errors,
    emit,
    fail,
    json_option,
    option_given,
    option_group,
    os_reason,
    progress,
    quantity_option,
)
from aerotail.cli.gears_build import build_command, spur_command
from aerotail.cli.gears_choose import choose_command
from aerotail.cli.gears_search import search_command
from aerotail.cli.gears_common import (
    PLOT_SUFFIXES,
    RATIO_SPAN,
    REQUIREMENT_FIELDS,
    help_mass,
    help_span,
    plot_target,
)
from aerotail.cli.gears_strength import strength_command
from gears import limits
from gears.requirements import JumpRequirements
from gears.simulate import simulate_variants
from gears.stroke import StrokeModel
from geomtools import export

__all__ = ["gears_group"]

#: Design-record field -> the option that sets it.
FIELD_TO_OPTION = {
    **REQUIREMENT_FIELDS,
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


#: The jump-requirement options shared by ``design`` and ``simulate``.
requirement_options = option_group(
    quantity_option("--body-mass", "body_mass_kg", kind="mass", unit="g", positive=True,
                    required=True, example="100g",
                    help=f"Body mass M, {help_span(limits.BODY_MASS_RANGE_KG, help_mass)}."),
    quantity_option("--jump-height", "jump_height_m", kind="length", unit="m", positive=True,
                    required=True, example="1m",
                    help=f"Target apex height h, {help_span(limits.JUMP_HEIGHT_RANGE_M)}."),
    quantity_option("--stroke", "stroke_m", kind="length", unit="m", positive=True,
                    required=True, example="0.2m",
                    help=f"Spring and leg stroke x_max, {help_span(limits.STROKE_RANGE_M)}."),
)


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
        fail(option, str(path), f"cannot be written: {os_reason(exc)}")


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
                 help=f"Actuator moving mass m2, {help_span(limits.ACTUATOR_MASS_RANGE_KG, help_mass)}, "
                      f"lighter than its force F0 can lift.")
@quantity_option("--slope", "slope_per_m", kind="per_length", unit="1/m", default=None,
                 example="9.9/m",
                 help=f"Slope R of the ratio Gr = G0 - R x_in; Gr stays within {RATIO_SPAN} over "
                      f"the stroke.  Required unless --pair is given.")
@quantity_option("--g0", "g0", kind="dimensionless", unit="", positive=True, default=2.0,
                 show_default=True, help=f"Ratio G0 at the start of the stroke, {RATIO_SPAN}.")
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
    if pair_dir is not None and (slope_per_m is not None or option_given("g0")):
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


for command in (spur_command, build_command, strength_command, choose_command, search_command):
    gears_group.add_command(command)
