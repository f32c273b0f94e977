"""``aerotail di torque``: drag torque of a T-frame DI pair on a spinning tail."""

from __future__ import annotations

import click
from rich.console import Console
from rich.table import Table

from aerotail.cli._common import design_errors, emit, json_option, quantity_option
from drag_inducers.frame import FrameDesign
from drag_inducers.layout import ConnectionStyle
from drag_inducers.limits import MAX_DI_COUNT
from drag_inducers.ranking.torque import tail_torques
from geomtools.air import RHO_AIR_KG_PER_M3
from geomtools.validate import MAX_CD

__all__ = ["frame_options", "torque_command"]


def frame_options(command):
    """The options that define a T frame: --ribs, --rim, --frame-length and
    --section-diameter (parameters n_ribs, rim_m, frame_length_m,
    section_diameter_m)."""
    decorators = [
        click.option("--ribs", "n_ribs", type=int, required=True, help="Number of T shapes n (>= 2)."),
        quantity_option("--rim", "rim_m", kind="length", unit="cm", positive=True, required=True,
                        help="Rim segment length b."),
        quantity_option("--frame-length", "frame_length_m", kind="length", unit="cm", positive=True,
                        default="12cm", show_default=True, help="Frame centre-line length l."),
        quantity_option("--section-diameter", "section_diameter_m", kind="length", unit="mm",
                        positive=True, default="2mm", show_default=True,
                        help="Diameter of the round frame section."),
    ]
    for decorator in reversed(decorators):
        command = decorator(command)
    return command

#: Design-record field -> the option that sets it.
FIELD_TO_OPTION = {
    "n_ribs": "--ribs",
    "rim_m": "--rim",
    "frame_length_m": "--frame-length",
    "section_diameter_m": "--section-diameter",
    "style": "--style",
    "cd": "--cd",
    "omega_rad_per_s": "--omega",
    "tail_radius_m": "--tail-radius",
    "count": "--count",
    "rho_kg_per_m3": "--rho",
    "measured_torque_Nm": "--measured-torque",
    "pendulum_moment_Nm": "--pendulum-moment",
}


def _render(console: Console, record: dict) -> None:
    """The human table: the record's figures in the units the rig quotes."""
    table = Table(title=f"DI torque, n = {record['frame']['n_ribs']}, "
                        f"style {record['connection_style']}, {record['count']} DIs")
    table.add_column("quantity")
    table.add_column("value", justify="right")
    table.add_column("unit")
    inner, outer = record["radial_extent_m"]
    rows = [
        ("frontal area A", record["area_m2"] * 1e4, "cm^2"),
        ("inner radius L1", inner * 1e2, "cm"),
        ("outer radius L0", outer * 1e2, "cm"),
        ("point model", record["tau_point_Nm"] * 1e3, "mN m"),
        ("distributed model", record["tau_distributed_Nm"] * 1e3, "mN m"),
        ("mass-averaged velocity U_avg", record["u_mass_avg_m_per_s"], "m/s"),
        ("lever arm R (from axis)", record["lever_arm_m"] * 1e2, "cm"),
        ("lever arm R - L1 (from inner edge)", record["lever_arm_from_inner_edge_m"] * 1e2, "cm"),
        ("mass-averaged velocity model", record["tau_amv_Nm"] * 1e3, "mN m"),
    ]
    if "cd_effective" in record:
        rows.append(("effective Cd of the measured torque", record["cd_effective"], ""))
    if "max_balance_angle_deg" in record:
        rows.append(("max balance angle (mass-averaged model)", record["max_balance_angle_deg"], "deg"))
    for name, value, unit in rows:
        table.add_row(name, f"{value:.4g}", unit)
    console.print(table)
    if record.get("rights_from_any_angle"):
        console.print("The torque exceeds the pendulum's gravity moment: it rights it from any angle.")


@click.command("torque")
@frame_options
@click.option("--style", default="2", show_default=True,
              help="Connection style: 1 (between-ribs) or 2 (along-rib).")
@quantity_option("--cd", "cd", kind="dimensionless", unit="", positive=True, required=True,
                 maximum=MAX_CD,
                 help="Drag coefficient of the DI.")
@quantity_option("--omega", "omega_rad_per_s", kind="angular_speed", unit="rad/s", positive=True,
                 required=True, help="Tail speed.")
@quantity_option("--tail-radius", "tail_radius_m", kind="length", unit="cm", positive=True,
                 default="5cm", show_default=True, help="Distance L of each DI centre from the axis.")
@click.option("--count", type=int, default=2, show_default=True,
              help=f"Number of DIs on the tail, 1 to {MAX_DI_COUNT}.")
@quantity_option("--rho", "rho_kg_per_m3", kind="density", unit="kg/m3", positive=True,
                 default=f"{RHO_AIR_KG_PER_M3:g}kg/m3", show_default=True, help="Air density.")
@quantity_option("--measured-torque", "measured_torque_Nm", kind="torque", unit="mNm", positive=True,
                 default=None, help="Measured torque of all DIs; adds the effective Cd.")
@quantity_option("--pendulum-moment", "pendulum_moment_Nm", kind="torque", unit="mNm", positive=True,
                 default=None, help="Gravity moment of the pendulum at horizontal; adds the "
                                    "largest angle it can be righted from.")
@json_option
def torque_command(n_ribs, rim_m, frame_length_m, section_diameter_m, style, cd, omega_rad_per_s,
                   tail_radius_m, count, rho_kg_per_m3, measured_torque_Nm, pendulum_moment_Nm,
                   json_out):
    """Drag torque of DIs on a spinning tail by the point, distributed and
    mass-averaged-velocity models, with the effective Cd of a measured torque
    and the balancing angle of a pendulum."""
    with design_errors(FIELD_TO_OPTION):
        frame = FrameDesign(n_ribs, rim_m, frame_length_m, section_diameter_m)
        connection = ConnectionStyle.parse(style)
        result = tail_torques(
            frame, connection, cd=cd, omega_rad_per_s=omega_rad_per_s, tail_radius_m=tail_radius_m,
            count=count, rho_kg_per_m3=rho_kg_per_m3, measured_torque_Nm=measured_torque_Nm,
            pendulum_moment_Nm=pendulum_moment_Nm)
    record = {"frame": frame.to_record(), "connection_style": int(connection), **result.to_record()}
    emit(record, json_out, render=_render)
