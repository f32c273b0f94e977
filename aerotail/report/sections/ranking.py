"""The ranking section: the designs in rank order with their C_d, their
torques by each model, the uncertainty columns when a C_d has one, and the
measured torques when the study has them."""

from __future__ import annotations

from aerotail.report.blocks import Block, Link, Para, Table, row
from aerotail.report.formatting import (StudyFiles, count, is_number, items, num, percent, quantity, row_tone,
                                        section, status_flag)
from drag_inducers.ranking.torque import TorqueModel

__all__ = ["METRIC_TEXT", "ranking_section", "separation_text"]

#: How a table names each torque model.
_MODEL_LABEL = {TorqueModel.POINT: "point", TorqueModel.DISTRIBUTED: "distributed", TorqueModel.AMV: "AMV"}

#: Ranking metric key -> how the summary names its torque.
METRIC_TEXT = {**{model.metric: f"τ {label}" for model, label in _MODEL_LABEL.items()},
               "tau_cfd": "τ CFD (spinning tail)"}

#: Names a "not separated from" cell spells out before "N more".
_SEPARATION_NAMES = 4


def _separation_cell(ranked: dict) -> str:
    """The designs a ranking row is not separated from: ``none``, names, or ``–``
    when its C_d has no uncertainty (or it is not ranked)."""
    total = ranked.get("not_separated_count")
    if not is_number(total):
        return "–"
    if not total:
        return "none"
    names = [str(n) for n in (ranked.get("not_separated_from") or [])][:_SEPARATION_NAMES]
    more = int(total) - len(names)
    return ", ".join(names) + (f" and {more:,} more" if more > 0 else "")


def separation_text(separation) -> str:
    """One sentence on the pairs the uncertainty leaves unseparated, or nothing."""
    if not isinstance(separation, dict) or not separation.get("designs_with_uncertainty"):
        return ""
    return (f"Within the torque uncertainty, {count(separation.get('not_separated_pairs'))} of "
            f"{count(separation.get('pairs'))} pairs of the {count(separation.get('designs_with_uncertainty'))} "
            "designs with one are not separated (their intervals overlap).")


#: Optional columns, shown when some row has the key: (key, title, how a cell reads).
_RANK_OPTIONAL = (
    ("tau_cfd_Nm", "τ CFD (mN m)", lambda v: num(v, "mNm")),
    ("tau_cfd_uncertainty_Nm", "± τ CFD (mN m)", lambda v: num(v, "mNm")),
    ("measured_torque_Nm", "measured (mN m)", lambda v: num(v, "mNm")),
    ("cd_effective", "C_dE", lambda v: num(v, decimals=2)),
    *((f"error_{model}", f"error {label}", percent) for model, label in _MODEL_LABEL.items()),
    ("error_cfd", "error CFD", percent),
)


def ranking_section(summary: dict, files: StudyFiles) -> list[Block]:
    """The ranking table with its operating point, its CSV and the uncertainty it states."""
    ranking = section(summary, "ranking")
    rows = items(ranking.get("rows"))
    if not rows:
        return [Para(("No ranking in this study.",), "muted")]
    point = []
    if ranking.get("omega_rad_per_s") is not None:
        point.append(f"ω = {quantity(ranking['omega_rad_per_s'], 'rad/s', 1)}")
    if ranking.get("tail_radius_m") is not None:
        point.append(f"tail radius L = {quantity(ranking['tail_radius_m'], 'cm', 1)}")
    if ranking.get("speed_m_per_s") is not None:
        point.append(f"tip speed {quantity(ranking['speed_m_per_s'], 'm/s', 2)}")
    blocks: list[Block] = [Para((f"Ranked by {ranking.get('metric', 'an unrecorded metric')}"
                                 + (f" at {', '.join(point)}" if point else "") + ".",)),
                           Para(("Table as CSV: ",) + files.link(ranking.get("csv")))]
    optional = [spec for spec in _RANK_OPTIONAL if any(r.get(spec[0]) is not None for r in rows)]
    # The uncertainty columns when some C_d has one; "–" where a C_d has none.
    # Ranked by the CFD, the torque's uncertainty is among the CFD's columns
    # (optional ones) and the separation is the tail torques'.
    by_cfd = ranking.get("metric") == "tau_cfd"
    spread = any(is_number(r.get("cd_uncertainty")) for r in rows)
    metric_text = METRIC_TEXT.get(str(ranking.get("metric") or "").removesuffix("_Nm"), "τ")

    def order(ranked):
        rank = ranked.get("rank")
        return (0, rank) if is_number(rank) else (1, 0)

    table_rows = []
    for r in sorted(rows, key=order):
        status = r.get("status")
        uncertain = ((num(r.get("cd_uncertainty"), decimals=3),) if spread else ())
        if spread and not by_cfd:
            uncertain += (num(r.get("torque_uncertainty_Nm"), "mNm"),)
        if spread or by_cfd:
            uncertain += (_separation_cell(r),)
        table_rows.append(row(count(r.get("rank")), str(r.get("design", "?")),
                              status_flag(status) if status else "–", num(r.get("frontal_area_m2"), "cm2"),
                              num(r.get("cd"), decimals=3), str(r.get("cd_source") or "–"),
                              num(r.get("tau_point_Nm"), "mNm"), num(r.get("tau_distributed_Nm"), "mNm"),
                              num(r.get("tau_amv_Nm"), "mNm"), *uncertain,
                              num(r.get("max_balance_angle_deg"), decimals=1),
                              *(fmt(r.get(key)) for key, _, fmt in optional), tone=row_tone(status)))
    uncertain_titles = ((("± C_d",) if spread else ())
                        + ((f"± {metric_text} (mN m)",) if spread and not by_cfd else ())
                        + (("not separated from",) if spread or by_cfd else ()))
    blocks.append(Table(("rank", "design", "status", "frontal area (cm²)", "C_d", "C_d source", "τ point (mN m)",
                         "τ distributed (mN m)", "τ AMV (mN m)", *uncertain_titles, "max balance angle (°)",
                         *(title for _, title, _ in optional)), tuple(table_rows)))
    if by_cfd:
        blocks.append(Para((separation_text(ranking.get("separation"))
                            + " Ranked by the CFD torque of each design's tail spinning in still air (its tail "
                              "case); ± τ CFD is that case's numerical uncertainty.",), "muted"))
    elif spread:
        blocks.append(Para((separation_text(ranking.get("separation"))
                            + " ± is the numerical uncertainty of a CFD C_d (its mesh study's grid convergence "
                              "index, or its preset's band, with the solver's window scatter in quadrature) and "
                              "of the torques, which are linear in C_d; – where a C_d has none stated "
                              "(catalogue or supplied values).",), "muted"))
    if ranking.get("plot"):
        blocks.append(Para(("The ranking chart is in the ", Link("summary", "#summary"), " above.",)))
    else:
        blocks.append(Para(("No ranking chart was drawn.",), "muted"))
    return blocks
