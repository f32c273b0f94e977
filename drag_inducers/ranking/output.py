"""The files of a ranking: ``ranking.csv`` and ``ranking.png`` (``ranking.json``
is a record, written by :func:`geomtools.records.write_record`).

:func:`ranking_csv` is the table's text (the command writes it atomically
beside the record); :func:`plot_ranking`
draws the top :data:`PLOT_MAX_DESIGNS` designs, :func:`chart_record` says
which.  Only :func:`write_ranking_csv` and :func:`plot_ranking` write.
"""

from __future__ import annotations

import csv
import io
from pathlib import Path

import numpy as np

from drag_inducers.ranking.agreement import listing
from drag_inducers.ranking.rows import CFD_METRIC, CFD_WORDS, METRICS
from drag_inducers.ranking.rank import Ranking
from drag_inducers.ranking.torque import MEASURED_KEY, TorqueModel
from geomtools.atomic import atomic_write_bytes, atomic_write_text
from geomtools.validate import require_count

__all__ = [
    "CSV_COLUMNS",
    "PLOT_MAX_DESIGNS",
    "chart_record",
    "plot_ranking",
    "ranking_csv",
    "write_ranking_csv",
]

#: Columns of ``ranking.csv``, in order.  The uncertainty columns come last
#: (older readers keep their positions): ``cd_uncertainty`` in C_d's units,
#: ``torque_uncertainty_Nm`` of the ranking metric's torque, and the ranked
#: designs whose torque intervals overlap this one's: how many
#: (``not_separated_count``) and which (``not_separated_from``, names joined
#: by ``;``, see :attr:`~drag_inducers.ranking.rank.RankedDesign.not_separated_from`).
#: All empty for a C_d without an uncertainty.  After them, the design's
#: tail case: its CFD torque (``tau_cfd_Nm``, the whole tail), that torque's
#: uncertainty, its split by part (both DIs, and rod and hub) and the
#: case's status; all empty for a design without a tail case.
CSV_COLUMNS = ("design", "status", "frontal_area_m2", "cd", "cd_source",
               *(model.torque_key for model in TorqueModel), "max_balance_angle_deg", "rank",
               "cd_uncertainty", "cd_uncertainty_source", "torque_uncertainty_Nm", "not_separated_count",
               "not_separated_from", "tau_cfd_Nm", "tau_cfd_uncertainty_Nm", "tau_cfd_di_Nm", "tau_cfd_rod_hub_Nm",
               "cfd_status")

#: Most designs :func:`plot_ranking` draws (the top ones by rank): four bars
#: each stay readable on one chart, and a chart of thousands would take
#: minutes to draw and show nothing.
PLOT_MAX_DESIGNS = 20


def _csv_value(value) -> str:
    if value is None:
        return ""
    if isinstance(value, float):
        return repr(value)
    if isinstance(value, (list, tuple)):
        return ";".join(map(str, value))
    return str(value)


def ranking_csv(ranking: Ranking, records: list[dict] | None = None) -> str:
    """The text of ``ranking.csv``: :data:`CSV_COLUMNS`, one row per design in
    the ranking's order, SI numbers written round-trip exact, empty cells for
    missing values.

    ``records`` are the designs' records if already made (the ``rows`` of
    :meth:`Ranking.to_record`), to save making them twice.
    """
    if records is None:
        records = [item.to_record() for item in ranking.designs]
    elif len(records) != len(ranking.designs):
        raise ValueError(f"{len(records)} records for a ranking of {len(ranking.designs)} designs")
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(CSV_COLUMNS)
    writer.writerows([_csv_value(record[column]) for column in CSV_COLUMNS] for record in records)
    return buffer.getvalue()


def write_ranking_csv(ranking: Ranking, path) -> Path:
    """Write :func:`ranking_csv` to ``path`` atomically."""
    path = Path(path)
    atomic_write_text(path, ranking_csv(ranking))
    return path


#: Bar colours per metric, and the measurement's; bar labels likewise.
_COLOURS = {TorqueModel.POINT.metric: "#4c72b0", TorqueModel.DISTRIBUTED.metric: "#dd8452",
            TorqueModel.AMV.metric: "#55a868", CFD_METRIC: "#8172b3", MEASURED_KEY: "#555555"}
_LABELS = {**{model.metric: model.words for model in TorqueModel}, CFD_METRIC: CFD_WORDS,
           MEASURED_KEY: MEASURED_KEY}


def chart_record(ranking: Ranking, max_designs: int = PLOT_MAX_DESIGNS) -> dict:
    """What :func:`plot_ranking` draws of ``ranking``: ``designs_shown`` (the
    top ones by rank), ``designs_ranked``, ``max_designs`` and whether the
    chart is ``capped``."""
    max_designs = require_count("max_designs", max_designs, "designs on the chart", 1, 10 ** 6)
    ranked = sum(1 for d in ranking.designs if d.ranked)
    return {"designs_shown": min(ranked, max_designs), "designs_ranked": ranked,
            "max_designs": max_designs, "capped": ranked > max_designs}


def plot_ranking(ranking: Ranking, out_png, title: str | None = None,
                 max_designs: int = PLOT_MAX_DESIGNS) -> Path:
    """Grouped bar chart of torque by design and model, written as PNG.

    Three bars per ranked design (point, distributed, mass-averaged
    velocity), a fourth for the CFD torque of its spinning tail when the
    ranking has tail cases, and, where a design was measured, one more,
    hatched, for the measurement; designs in rank order, torques in mN m.  A
    bar a design has no torque for is left out.  The ranking metric's bars
    carry error bars of their torque uncertainty where it is known, and the
    CFD's always do; a design whose interval overlaps another's has its
    label marked ``~`` (not separated).  Only the top
    ``max_designs`` designs are drawn; the title then says so ("top 20 of
    10,000 ranked designs").  Unranked designs are listed under the chart
    with their status (the first few, and how many more).  Drawn on a
    :class:`matplotlib.figure.Figure` with an Agg canvas (no pyplot), and
    written atomically.
    """
    # Deferred: matplotlib takes a second to import and only the chart needs it.
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    extent = chart_record(ranking, max_designs)
    ranked = ranking.ranked[:extent["designs_shown"]]
    # The models' bars where some design shown has a C_d (every model then),
    # the CFD's where some has a tail torque, the measurement's where measured.
    models = list(METRICS) if not ranked or any(d.torques is not None for d in ranked) else []
    series = (models + ([CFD_METRIC] if any(d.row.tail_torque_Nm is not None for d in ranked) else [])
              + ([MEASURED_KEY] if any(d.measured_torque_Nm is not None for d in ranked) else []))
    width = 0.8 / len(series)
    width_in, height_in = max(6.0, 1.0 + 0.9 * len(ranked)), 4.8
    figure = Figure(figsize=(width_in, height_in))
    FigureCanvasAgg(figure)
    axes = figure.add_subplot(1, 1, 1)
    x = np.arange(len(ranked))
    tallest = 0.0
    for k, name in enumerate(series):
        if name == MEASURED_KEY:
            values = [np.nan if d.measured_torque_Nm is None else d.measured_torque_Nm * 1e3 for d in ranked]
        else:
            values = [np.nan if d.torque_Nm(name) is None else d.torque_Nm(name) * 1e3 for d in ranked]
        label = _LABELS[name] + (" (ranked by)" if name == ranking.metric else "")
        # Error bars on the metric's bars and the CFD's where the torque has
        # an uncertainty (NaN draws none: an unknown uncertainty is not a zero one).
        spread = ([d.torque_uncertainty_Nm(name) for d in ranked] if name in (ranking.metric, CFD_METRIC)
                  else [])
        errors = None
        if any(s is not None for s in spread):
            errors = np.array([np.nan if s is None else s * 1e3 for s in spread])
            label += " ± uncertainty"
        tops = np.asarray(values, float) + (0.0 if errors is None else np.nan_to_num(errors))
        tallest = max([tallest, *(v for v in tops if np.isfinite(v))])
        axes.bar(x + (k - (len(series) - 1) / 2) * width, values, width, label=label, color=_COLOURS[name],
                 hatch="//" if name == MEASURED_KEY else None, edgecolor="white" if name == MEASURED_KEY else None,
                 yerr=errors, capsize=3, error_kw={"elinewidth": 1.0, "ecolor": "#222222"})
    axes.set_xticks(x, [f"{d.design}{' ~' if d.not_separated_count else ''}\n#{d.rank}" for d in ranked])
    axes.set_ylabel("torque of all DIs (mN m)")
    p = ranking.point
    text = title or (f"torque by design and model: omega = {p.omega_rad_per_s:g} rad/s, "
                     f"L = {p.tail_radius_m * 100:g} cm, {p.count} DIs")
    if extent["capped"]:
        text += f" (top {extent['designs_shown']:,} of {extent['designs_ranked']:,} ranked designs)"
    axes.set_title(text, fontsize="medium")
    axes.grid(axis="y", alpha=0.3)
    axes.set_axisbelow(True)
    if ranked:
        # Head room above the tallest bar for the legend.
        axes.set_ylim(0.0, 1.3 * tallest)
        axes.legend(loc="upper right", fontsize="small", ncol=2)
    else:
        axes.text(0.5, 0.5, "no design could be ranked", ha="center", va="center", transform=axes.transAxes)
    unranked = ranking.unranked
    notes = []
    if any(d.not_separated_count for d in ranked):
        notes.append("~ not separated from another design (torque intervals overlap)")
    if unranked:
        notes.append(f"not ranked: {listing((f'{d.design} ({d.status})' for d in unranked), 8)}")
    if notes:
        figure.text(0.01, 0.01, "; ".join(notes), fontsize="small", ha="left", va="bottom")
    # Fixed margins in inches (tick labels of two lines, the y label, the
    # title, the note of unranked designs): tight_layout would draw the
    # figure once more to measure them.
    bottom_in = 0.75 + (0.3 if notes else 0.0)
    figure.subplots_adjust(left=0.9 / width_in, right=1.0 - 0.25 / width_in, bottom=bottom_in / height_in,
                           top=1.0 - 0.45 / height_in)
    buffer = io.BytesIO()
    figure.savefig(buffer, format="png", dpi=110)
    out = Path(out_png)
    atomic_write_bytes(out, buffer.getvalue())
    return out
