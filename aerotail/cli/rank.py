"""``aerotail rank``: rank DI designs by their torque on the spinning tail."""

from __future__ import annotations

import json
from pathlib import Path

import click
from rich.console import Console
from rich.table import Table

from aerotail.cli._common import design_errors, emit, fail, json_option, quantity_option
from drag_inducers.ranking import DEFAULT_METRIC, METRICS
from drag_inducers.torque import RHO_AIR_KG_PER_M3

__all__ = ["rank_command"]

#: Files the command writes into --out.
OUTPUTS = {"csv": "ranking.csv", "json": "ranking.json", "plot": "ranking.png"}

#: Record field -> the option (or argument) that sets it.
FIELD_TO_OPTION = {
    "results": "RESULTS",
    "measured": "--measured",
    "measured_torque_Nm": "--measured",
    "omega_rad_per_s": "--omega",
    "tail_radius_m": "--tail-radius",
    "count": "--count",
    "rho_kg_per_m3": "--rho",
    "pendulum_moment_Nm": "--pendulum-moment",
    "metric": "--metric",
}

_HEADS = {"tau_point": "point", "tau_distributed": "distributed", "tau_amv": "mass-avg"}


def _number(value, scale: float = 1.0, digits: str = ".2f") -> str:
    return "-" if value is None else format(value * scale, digits)


def _render(console: Console, record: dict) -> None:
    ranking = record["ranking"]
    point = ranking["operating_point"]
    metric = ranking["metric"]
    measured = ranking["measured"]
    angle = point["pendulum_moment_Nm"] is not None
    table = Table(title=f"ranking by {metric} at omega = {point['omega_rad_per_s']:g} rad/s, "
                        f"L = {point['tail_radius_m'] * 100:g} cm, {point['count']} DIs",
                  caption=f"torques of all DIs in mN m; * ranked by the {ranking['metric_model']} model, "
                          "rank 1 = largest torque")
    columns = ["rank", "design", "status", "A cm^2", "C_d", "C_d source"]
    columns += [_HEADS[m] + (" *" if m == metric else "") for m in METRICS]
    if angle:
        columns.append("theta_max deg")
    if measured:
        columns += ["measured", "C_dE", f"{_HEADS[metric]} err %"]
    for col in columns:
        left = col in ("design", "status", "C_d source")
        table.add_column(col, justify="left" if left else "right", no_wrap=left)
    error_key = {"tau_point": "rel_error_point", "tau_distributed": "rel_error_distributed",
                 "tau_amv": "rel_error_amv"}[metric]
    for row in ranking["rows"]:
        cells = ["-" if row["rank"] is None else str(row["rank"]), row["design"], row["status"],
                 _number(row["frontal_area_m2"], 1e4), _number(row["cd"], 1, ".3f"), row["cd_source"]]
        cells += [_number(row[f"{m}_Nm"], 1e3) for m in METRICS]
        if angle:
            cells.append(_number(row["max_balance_angle_deg"], 1, ".1f"))
        if measured:
            cells += [_number(row["measured_torque_Nm"], 1e3), _number(row["cd_effective"], 1, ".2f"),
                      _number(row[error_key], 100, "+.1f")]
        table.add_row(*cells)
    console.print(table)
    for row in ranking["rows"]:
        if row["rank"] is None:
            console.print(f"not ranked: {row['design']} ({row['status']}"
                          + (f": {row['reason']}" if row.get("reason") else "") + ")")
        elif row["status"] == "not_converged":
            console.print(f"note: {row['design']}: the CFD reached its iteration cap without meeting the "
                          "stopping rule; its C_d is the mean of the last window")
    if ranking["mean_abs_rel_error"]:
        errors = ", ".join(f"{_HEADS[m]} {100 * e:.1f} %" for m, e in ranking["mean_abs_rel_error"].items())
        console.print(f"mean |error| against the measurement: {errors}")
    if ranking["agreement"]:
        console.print(ranking["agreement"]["text"])
    console.print(f"written to {record['out_dir']} ({', '.join(OUTPUTS.values())})")


@click.command("rank")
@click.argument("results", type=click.Path(path_type=Path))
@quantity_option("--omega", "omega_rad_per_s", kind="angular_speed", unit="rad/s", positive=True,
                 required=True, example="150rad/s", help="Tail speed.")
@quantity_option("--tail-radius", "tail_radius_m", kind="length", unit="cm", positive=True,
                 default="5cm", show_default=True, help="Distance L of each DI centre from the axis.")
@click.option("--count", type=int, default=2, show_default=True, help="Number of DIs on the tail.")
@quantity_option("--rho", "rho_kg_per_m3", kind="density", unit="kg/m3", positive=True,
                 default=f"{RHO_AIR_KG_PER_M3:g}kg/m3", show_default=True, help="Air density.")
@click.option("--metric", type=click.Choice(METRICS), default=DEFAULT_METRIC, show_default=True,
              help="Torque model the designs are ranked by (mass-averaged velocity by default).")
@quantity_option("--pendulum-moment", "pendulum_moment_Nm", kind="torque", unit="mNm", positive=True,
                 default=None, example="48mNm",
                 help="Gravity moment of the pendulum at horizontal; adds each design's balancing angle.")
@click.option("--measured", "measured_path", type=click.Path(dir_okay=False, path_type=Path), default=None,
              help="CSV of measured torques (columns design, torque_Nm) to compare the ranking with.")
@click.option("--measured-rig", is_flag=True,
              help="Compare with the rig's published torques of designs a.1 .. e.2 (spec section 7).")
@click.option("--out", "out_dir", type=click.Path(file_okay=False, path_type=Path), required=True,
              help="Folder for ranking.csv, ranking.json and ranking.png.")
@json_option
def rank_command(results, omega_rad_per_s, tail_radius_m, count, rho_kg_per_m3, metric,
                 pendulum_moment_Nm, measured_path, measured_rig, out_dir, json_out):
    """Rank DI designs by their drag torque on the spinning tail.

    RESULTS is a CFD results folder (a case folder, or a folder of case
    folders, made with 'aerotail cfd case --design') or a CSV with the
    columns design and cd, plus ribs, rim_m, frame_length_m and style for
    designs other than the rig's a.1 .. e.2 (optional: section_diameter_m,
    frontal_area_m2).  Failed or unfinished cases are listed, not ranked.
    """
    from aerotail.rank_inputs import read_measured_csv, read_results
    from drag_inducers.ranking import OperatingPoint, plot_ranking, rank_designs, write_ranking_csv
    from geomtools.export import atomic_write_text

    if not results.exists():
        fail("RESULTS", str(results), "no such file or folder")
    if measured_path is not None and measured_rig:
        fail("--measured-rig", None, "give at most one of --measured and --measured-rig")
    if measured_path is not None and not measured_path.is_file():
        fail("--measured", str(measured_path), "no such file")
    if out_dir.exists() and not out_dir.is_dir():
        fail("--out", str(out_dir), "exists and is not a folder")
    with design_errors(FIELD_TO_OPTION):
        point = OperatingPoint(omega_rad_per_s=omega_rad_per_s, tail_radius_m=tail_radius_m, count=count,
                               rho_kg_per_m3=rho_kg_per_m3, pendulum_moment_Nm=pendulum_moment_Nm)
        rows = read_results(results)
        measured = None
        source = None
        if measured_path is not None:
            measured = read_measured_csv(measured_path)
            source = str(measured_path)
        elif measured_rig:
            from aerotail.study import RIG_TORQUE_NM

            measured = dict(RIG_TORQUE_NM)
            source = "rig (spec section 7)"
        ranking = rank_designs(rows, point, metric=metric, measured_torques_Nm=measured)
    out_dir.mkdir(parents=True, exist_ok=True)
    files = {key: str(out_dir / name) for key, name in OUTPUTS.items()}
    record = {"results": str(results), "measured_source": source, **ranking.to_record()}
    write_ranking_csv(ranking, out_dir / OUTPUTS["csv"])
    plot_ranking(ranking, out_dir / OUTPUTS["plot"])
    atomic_write_text(out_dir / OUTPUTS["json"], json.dumps(record, indent=2, allow_nan=False) + "\n")
    emit({"out_dir": str(out_dir), "files": files, "ranking": record}, json_out, render=_render)
