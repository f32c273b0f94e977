"""``aerotail rank``: rank DI designs by their torque on the spinning tail."""

from __future__ import annotations

import json
from pathlib import Path

import click
from rich.console import Console
from rich.table import Table

from aerotail.cli._common import (OUT_FOLDER, claimed, design_errors, emit, fail, json_option, overwrite_option,
                                  quantity_option)
from cfd_cases.rank_cases import read_results
from cfd_cases.records import CaseState
from drag_inducers.ranking.inputs import read_measured_csv
from drag_inducers.ranking.output import PLOT_MAX_DESIGNS, chart_record, plot_ranking, ranking_csv
from drag_inducers.ranking.rank import error_key, rank_designs
from drag_inducers.ranking.rows import CFD_METRIC, DEFAULT_METRIC, METRICS, RANK_METRICS, OperatingPoint
from drag_inducers.ranking.torque import MEASURED_KEY, TorqueModel
from drag_inducers.rig import RIG_OMEGA_RAD_PER_S, RIG_TAIL_RADIUS_M, RIG_TORQUE_NM
from geomtools.air import RHO_AIR_KG_PER_M3
from geomtools.atomic import atomic_write_text
from geomtools.outdir import OutputKind, staged_folder
from geomtools.records import Schema, write_record
from geomtools.validate import MAX_CD

__all__ = ["METRIC_HEADS", "RANK_OUTPUT", "rank_command"]

#: Files the command writes into --out.
OUTPUTS = {"csv": "ranking.csv", "json": "ranking.json", "plot": "ranking.png"}

#: Schema of the command's ``ranking.json``.
RANK_SCHEMA = Schema("aerotail-rank", 1)

#: The --out folder of a ranking: recognised by its ranking.json.
RANK_OUTPUT = OutputKind("ranking folder", records=(OUTPUTS["json"],), owned=tuple(OUTPUTS.values()),
                         staged=True, marks=((OUTPUTS["json"], "schema", RANK_SCHEMA.name),))

#: Most designs the chart may be asked to show (--plot-top).
PLOT_TOP_MAX = 200

#: Rows of the human table, and notes of each kind, printed before "N more".
TABLE_MAX_ROWS = 40
NOTES_MAX = 10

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
    "tail_case": "RESULTS",
}

#: Column heads per metric, the torque's model in a word (the tables' titles too).
METRIC_HEADS = {TorqueModel.POINT.metric: "point", TorqueModel.DISTRIBUTED.metric: "distributed",
          TorqueModel.AMV.metric: "mass-avg", CFD_METRIC: "cfd"}


def _number(value, scale: float = 1.0, digits: str = ".2f") -> str:
    return "-" if value is None else format(value * scale, digits)


def _more(count: int, what: str) -> str:
    return f"... and {count:,} more {what}"


def _render(console: Console, record: dict) -> None:
    ranking = record["ranking"]
    point = ranking["operating_point"]
    metric = ranking["metric"]
    measured = ranking["measured"]
    rows = ranking["rows"]
    angle = point["pendulum_moment_Nm"] is not None
    shown = rows[:TABLE_MAX_ROWS]
    tails = ranking.get("tail_cfd") is not None
    by = (f"the {ranking['metric_model']}" if metric == CFD_METRIC
          else f"the {ranking['metric_model']} model")
    caption = f"torques of all DIs in mN m; * ranked by {by}, rank 1 = largest torque"
    if tails:
        caption += "; cfd: the whole tail (DIs, rod and hub) spinning in still air"
    if len(rows) > len(shown):
        caption += f"; the first {len(shown)} of {len(rows):,} designs (all in ranking.csv)"
    table = Table(title=f"ranking by {METRIC_HEADS[metric]} torque at omega = {point['omega_rad_per_s']:g} rad/s, "
                        f"L = {point['tail_radius_m'] * 100:g} cm, {point['count']} DIs",
                  caption=caption)
    # The uncertainty columns only when some C_d has one (a table of C_d
    # alone keeps its width); "-" where a C_d has none.
    spread = any(row.get("cd_uncertainty") is not None for row in rows)
    # The C_d and the models' columns unless no design has a C_d (tail cases alone).
    models = not tails or any(row.get("cd") is not None for row in rows)
    # Ranked by the CFD, the status shown is the tail case's.
    status_key = "cfd_status" if metric == CFD_METRIC else "status"
    columns = ["rank", "design", "tail case" if metric == CFD_METRIC else "status", "A cm^2"]
    columns += ["C_d", "C_d source"] if models else []
    if spread:
        columns.insert(5, "± C_d")
    if models:
        columns += [METRIC_HEADS[m] + (" *" if m == metric else "") for m in METRICS]
    if tails:
        columns += ["cfd" + (" *" if metric == CFD_METRIC else ""), "± cfd"]
    model_spread = spread and metric != CFD_METRIC
    if model_spread:
        columns.append(f"± {METRIC_HEADS[metric]}")
    if model_spread or (tails and metric == CFD_METRIC):
        columns.append("not separated from")
    if angle:
        columns.append("theta_max deg")
    cfd_error = measured and tails and metric != CFD_METRIC
    if measured:
        columns += ["measured", "C_dE", f"{METRIC_HEADS[metric]} err %"] + (["cfd err %"] if cfd_error else [])
    for col in columns:
        left = col in ("design", "status", "tail case", "C_d source", "not separated from")
        table.add_column(col, justify="left" if left else "right", no_wrap=left and col != "not separated from")
    metric_error = error_key(metric)
    for row in shown:
        cells = ["-" if row["rank"] is None else str(row["rank"]), row["design"], _status_words(row[status_key]),
                 _number(row["frontal_area_m2"], 1e4)]
        if models:
            cells += [_number(row["cd"], 1, ".3f"), row["cd_source"]]
        if spread:
            cells.insert(5, _number(row["cd_uncertainty"], 1, ".3f"))
        if models:
            cells += [_number(row[f"{m}_Nm"], 1e3) for m in METRICS]
        if tails:
            cells += [_number(row["tau_cfd_Nm"], 1e3), _number(row["tau_cfd_uncertainty_Nm"], 1e3)]
        if model_spread:
            cells.append(_number(row["torque_uncertainty_Nm"], 1e3))
        if model_spread or (tails and metric == CFD_METRIC):
            cells.append(_separation_cell(row))
        if angle:
            cells.append(_number(row["max_balance_angle_deg"], 1, ".1f"))
        if measured:
            cells += [_number(row["measured_torque_Nm"], 1e3), _number(row["cd_effective"], 1, ".2f"),
                      _number(row[metric_error], 100, "+.1f")]
            if cfd_error:
                cells.append(_number(row[error_key(CFD_METRIC)], 100, "+.1f"))
        table.add_row(*cells)
    console.print(table)
    separation = ranking.get("separation") or {}
    # Ranked by the CFD, the tail line below names the pairs as well.
    if separation.get("designs_with_uncertainty") and metric != CFD_METRIC:
        console.print(f"within the torque uncertainty, {separation['not_separated_pairs']:,} of "
                      f"{separation['pairs']:,} pairs of the {separation['designs_with_uncertainty']:,} designs "
                      "with one are not separated (their intervals overlap)", markup=False)
    unranked = [row for row in rows if row["rank"] is None]
    for row in unranked[:NOTES_MAX]:
        console.print(f"not ranked: {row['design']} ({_unranked_why(row, metric)})", markup=False)
    if len(unranked) > NOTES_MAX:
        console.print(_more(len(unranked) - NOTES_MAX, "designs not ranked (ranking.csv lists them)"))
    capped = [row for row in rows if row["rank"] is not None and row["status"] == CaseState.NOT_CONVERGED]
    for row in capped[:NOTES_MAX]:
        console.print(f"note: {row['design']}: the CFD reached its iteration cap without meeting the "
                      "stopping rule; its C_d is the mean of the last window", markup=False)
    if len(capped) > NOTES_MAX:
        console.print(_more(len(capped) - NOTES_MAX, "designs whose CFD reached its iteration cap"))
    if metric != CFD_METRIC:
        lost = [row for row in rows if row.get("cfd_status") and row.get("tau_cfd_Nm") is None]
        for row in lost[:NOTES_MAX]:
            console.print(f"note: {row['design']}: its tail case gave no torque ({_status_words(row['cfd_status'])}"
                          + (f": {row['cfd_reason']}" if row.get("cfd_reason") else "") + ")", markup=False)
        if len(lost) > NOTES_MAX:
            console.print(_more(len(lost) - NOTES_MAX, "tail cases that gave no torque"))
    if ranking["mean_abs_rel_error"]:
        errors = ", ".join(f"{METRIC_HEADS[m]} {100 * e:.1f} %" for m, e in ranking["mean_abs_rel_error"].items())
        console.print(f"mean |error| against the measurement: {errors}")
    if ranking["agreement"]:
        console.print(ranking["agreement"]["text"], markup=False)
    tail_agreement = (ranking.get("agreement_by_metric") or {}).get(CFD_METRIC)
    if tail_agreement and metric != CFD_METRIC:
        console.print(tail_agreement["text"], markup=False)
    for line in _tail_lines(ranking):
        console.print(line, markup=False)
    chart = ranking["plot"]
    if chart is not None and chart["capped"]:
        console.print(f"the chart shows the top {chart['designs_shown']} of {chart['designs_ranked']:,} "
                      "ranked designs")
    names = ", ".join(Path(path).name for path in record["files"].values())
    console.print(f"written to {record['out_dir']} ({names})", markup=False)


#: Names the table's "not separated from" cell spells out before "N more".
SEPARATION_NAMES = 3

#: Frames the style line spells out before "N more".
STYLE_FRAMES_SHOWN = 10


def _unranked_why(row: dict, metric: str) -> str:
    """Why a row is not ranked: its tail case's status when ranked by the CFD,
    else its C_d's."""
    if metric == CFD_METRIC:
        if not row.get("cfd_status"):
            return "no tail case"
        return (f"tail case {_status_words(row['cfd_status'])}"
                + (f": {row['cfd_reason']}" if row.get("cfd_reason") else ""))
    return _status_words(row["status"]) + (f": {row['reason']}" if row.get("reason") else "")


def _status_words(status) -> str:
    """A row's or a case's status in words (``no_cd`` -> ``no C_d``)."""
    if not status:
        return "none"
    return {"no_cd": "no C_d"}.get(str(status), str(status).replace("_", " "))


def _tail_lines(ranking: dict) -> list[str]:
    """The lines on the tail cases: the pairs their torques cannot separate,
    and style 2 against style 1 per frame by the CFD and the measurement."""
    lines = []
    tail = ranking.get("tail_cfd")
    if tail and tail["designs_with_uncertainty"] > 1:
        pairs = ", ".join("/".join(pair) for pair in tail["not_separated"]) or "none"
        if tail["not_separated_pairs"] > len(tail["not_separated"]):
            pairs += f" and {tail['not_separated_pairs'] - len(tail['not_separated']):,} more"
        lines.append(f"CFD of the spinning tail: {tail['not_separated_pairs']:,} of {tail['pairs']:,} pairs of the "
                     f"{tail['designs_with_uncertainty']:,} tail torques are not separated by their uncertainty "
                     f"({pairs})")
    styles = ranking.get("style_pairs")
    if not styles:
        return lines
    sources = [key for key in (CFD_METRIC, MEASURED_KEY) if key in styles["summary"]]
    if not sources:
        return lines
    cells = []
    for item in styles["frames"][:STYLE_FRAMES_SHOWN]:
        gains = [item["by_source"][key]["gain"] if key in item["by_source"] else None for key in sources]
        cells.append(f"{item['frame']} " + " / ".join("-" if g is None else f"{100 * g:+.1f} %" for g in gains))
    if len(styles["frames"]) > STYLE_FRAMES_SHOWN:
        cells.append(f"and {len(styles['frames']) - STYLE_FRAMES_SHOWN:,} more")
    counts = "; ".join(f"{'by the CFD' if key == CFD_METRIC else 'measured'}: style 2 beats style 1 for "
                       f"{styles['summary'][key]['style_2_beats']} of {styles['summary'][key]['frames']} frames"
                       + (f" ({styles['summary'][key]['separated_and_beats']} beyond the uncertainty)"
                          if key == CFD_METRIC else "")
                       for key in sources)
    names = " / ".join("cfd" if key == CFD_METRIC else "measured" for key in sources)
    lines.append(f"style 2 against style 1 per frame ({names}): {', '.join(cells)}; {counts}")
    return lines


def _separation_cell(row: dict) -> str:
    """The designs a row is not separated from: ``none``, a few names and how many
    more, or ``-`` when its C_d has no uncertainty (or it is not ranked)."""
    count = row.get("not_separated_count")
    if count is None:
        return "-"
    if not count:
        return "none"
    names = row["not_separated_from"][:SEPARATION_NAMES]
    more = count - len(names)
    return ", ".join(names) + (f" +{more:,}" if more else "")


def _check_effective_cd(ranking, option: str, value) -> None:
    """Refuse a measurement whose effective C_d is above ``MAX_CD``.

    Such a torque is no drag the operating point can give: most often one in
    mN m written as N m, or a measurement at another tail speed or radius.
    """
    point = ranking.point
    for item in ranking.designs:
        if item.cd_effective is not None and item.cd_effective > MAX_CD:
            if option == "--measured-rig":
                hint = f"the rig ran at omega = {RIG_OMEGA_RAD_PER_S:g} rad/s, L = {RIG_TAIL_RADIUS_M * 100:g} cm"
            else:
                hint = "is it in mN m rather than N m, or measured at another speed?"
            fail(option, value,
                 f"design {item.design}: a measured torque of {item.measured_torque_Nm:g} N m gives an "
                 f"effective C_d of {item.cd_effective:.4g} at omega = {point.omega_rad_per_s:g} rad/s, "
                 f"L = {point.tail_radius_m * 100:g} cm: above {MAX_CD:g}, beyond any drag coefficient; "
                 f"{hint}")


@click.command("rank")
@click.argument("results", nargs=-1, required=True, type=click.Path())
@quantity_option("--omega", "omega_rad_per_s", kind="angular_speed", unit="rad/s", positive=True,
                 required=True, example="150rad/s", help="Tail speed.")
@quantity_option("--tail-radius", "tail_radius_m", kind="length", unit="cm", positive=True,
                 default="5cm", show_default=True, help="Distance L of each DI centre from the axis.")
@click.option("--count", type=int, default=2, show_default=True, help="Number of DIs on the tail (1 to 16).")
@quantity_option("--rho", "rho_kg_per_m3", kind="density", unit="kg/m3", positive=True,
                 default=f"{RHO_AIR_KG_PER_M3:g}kg/m3", show_default=True, help="Air density.")
@click.option("--metric", type=click.Choice(RANK_METRICS), default=DEFAULT_METRIC, show_default=True,
              help="Torque the designs are ranked by: a model's (mass-averaged velocity by default) or "
                   "tau_cfd, the CFD torque of their tail cases.")
@quantity_option("--pendulum-moment", "pendulum_moment_Nm", kind="torque", unit="mNm", positive=True,
                 default=None, example="48mNm",
                 help="Gravity moment of the pendulum at horizontal; adds each design's balancing angle.")
@click.option("--measured", "measured_path", type=click.Path(dir_okay=False), default=None,
              help="CSV of measured torques (columns design, torque_Nm) to compare the ranking with; "
                   "every design in it must be among RESULTS.")
@click.option("--measured-rig", is_flag=True,
              help="Compare with the rig's published torques of designs a.1 .. e.2 (spec section 7).")
@click.option("--out", "out_dir", type=OUT_FOLDER, required=True,
              help="Folder for ranking.csv, ranking.json and ranking.png: new, empty, or one a ranking wrote.")
@overwrite_option
@click.option("--no-plot", is_flag=True, help="Do not draw ranking.png (an older one is removed).")
@click.option("--plot-top", type=click.IntRange(1, PLOT_TOP_MAX), default=PLOT_MAX_DESIGNS, show_default=True,
              help=f"Designs the chart shows, the top ones by rank (at most {PLOT_TOP_MAX}).")
@json_option
def rank_command(results, omega_rad_per_s, tail_radius_m, count, rho_kg_per_m3, metric,
                 pendulum_moment_Nm, measured_path, measured_rig, out_dir, overwrite, no_plot, plot_top, json_out):
    """Rank DI designs by their drag torque on the spinning tail.

    Each RESULTS is a CFD results folder (a case folder, or a folder of case
    folders, made with 'aerotail cfd case --design' or 'aerotail cfd
    tail-case --design') or a CSV with the columns design and cd, plus ribs,
    rim_m, frame_length_m and style for designs other than the rig's a.1 ..
    e.2 (optional: section_diameter_m, frontal_area_m2, cd_uncertainty).
    Several are matched by design name: a tunnel case or CSV row gives a
    design's C_d, a tail case its CFD torque (tau_cfd, with the case's
    uncertainty), shown beside the models' torques.  Failed or unfinished
    cases are listed, not ranked.  A C_d must lie in (0, 10].  A C_d's
    uncertainty (a CFD case's, or the CSV's cd_uncertainty) gives the
    torque's; designs whose torque intervals overlap are marked not
    separated.  The chart shows the top --plot-top designs.
    """

    for path in results:
        if not path.strip():
            fail("RESULTS", path, "empty; name a results CSV file or a CFD results folder")
        if not Path(path).exists():
            fail("RESULTS", path, "no such file or folder")
    results = [Path(path) for path in results]
    if measured_path is not None and measured_rig:
        fail("--measured-rig", None, "give at most one of --measured and --measured-rig")
    if measured_path is not None:
        if not measured_path.strip():
            fail("--measured", measured_path, "empty; name a CSV file of measured torques")
        measured_path = Path(measured_path)
        if not measured_path.exists():
            fail("--measured", str(measured_path), "no such file")
    with design_errors(FIELD_TO_OPTION):
        point = OperatingPoint(omega_rad_per_s=omega_rad_per_s, tail_radius_m=tail_radius_m, count=count,
                               rho_kg_per_m3=rho_kg_per_m3, pendulum_moment_Nm=pendulum_moment_Nm)
        rows = read_results(*results)
        if metric == CFD_METRIC and not any(row.tail is not None for row in rows):
            fail("--metric", metric, "ranks by the CFD torque of tail cases, but RESULTS holds none; give a "
                                     "folder of cases written by 'aerotail cfd tail-case'")
        measured = None
        source = None
        if measured_path is not None:
            measured = read_measured_csv(measured_path, designs=[row.design for row in rows])
            source = str(measured_path)
        elif measured_rig:
            measured = dict(RIG_TORQUE_NM)
            source = "rig (spec section 7)"
        ranking = rank_designs(rows, point, metric=metric, measured_torques_Nm=measured)
    if measured is not None:
        _check_effective_cd(ranking, "--measured-rig" if measured_rig else "--measured",
                            None if measured_rig else str(measured_path))
    chart = None if no_plot else {"file": OUTPUTS["plot"], **chart_record(ranking, plot_top)}
    # One RESULTS is recorded as its path, several as the list of them.
    given = str(results[0]) if len(results) == 1 else [str(path) for path in results]
    record = {"schema": RANK_SCHEMA.tag, "results": given, "measured_source": source, "plot": chart,
              **ranking.to_record()}
    csv_text = ranking_csv(ranking, records=record["rows"])

    produced = {"csv": OUTPUTS["csv"]}
    # Written beside the folder and swapped in whole (geomtools.outdir): never a mix of two rankings.
    with claimed(out_dir, RANK_OUTPUT, overwrite), staged_folder(out_dir, RANK_OUTPUT) as build:
        atomic_write_text(build / OUTPUTS["csv"], csv_text)
        if not no_plot:
            plot_ranking(ranking, build / OUTPUTS["plot"], max_designs=plot_top)
            produced["plot"] = OUTPUTS["plot"]
        write_record(build / OUTPUTS["json"], RANK_SCHEMA, record, rows_per_line=True)
        produced["json"] = OUTPUTS["json"]
    files = {key: str(out_dir / name) for key, name in OUTPUTS.items() if key in produced}
    result = {"out_dir": str(out_dir), "files": files, "ranking": record}
    if json_out:
        # The record is plain JSON data already (ranking.json was written from
        # it, NaN refused), so emit's conversion, slow on 10,000
        # rows, has nothing to do: print the same one object directly.
        click.echo(json.dumps(result, allow_nan=False))
        return
    emit(result, json_out, render=_render)
