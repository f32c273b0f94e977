"""The ranking section: the designs in rank order with their C_d and their
torques by each model (with the uncertainty where a C_d has one, and the
designs each cannot be told apart from), then, when the study has measured
torques, a second table of the models against the rig.  Two tables keep each
narrow enough to read beside the other sections."""

from __future__ import annotations

from aerotail.report.blocks import Block, Code, Para, Table, row
from aerotail.report.formatting import (StudyFiles, count, is_number, items, num, percent, quantity, row_tone,
                                        section, status_flag)
from drag_inducers.ranking.torque import TorqueModel

__all__ = ["METRIC_TEXT", "ranking_section"]

#: How a table names each torque model.
_MODEL_LABEL = {TorqueModel.POINT: "point", TorqueModel.DISTRIBUTED: "distributed", TorqueModel.AMV: "AMV"}

#: Ranking metric key -> how the summary names its torque.
METRIC_TEXT = {**{model.metric: f"τ {label}" for model, label in _MODEL_LABEL.items()},
               "tau_cfd": "τ CFD (spinning tail)"}

#: Names a "not separated from" cell spells out before "N more".
_SEPARATION_NAMES = 4

#: Why a cell of the ranking's tables shows a dash, by column title.
_NOT_RANKED = "a design that failed (or whose CFD case failed) has no C_d and is not ranked; see Warnings"
_DASHES = {
    "rank": _NOT_RANKED, "status": "no status recorded", "frontal area (cm²)": _NOT_RANKED, "C_d": _NOT_RANKED,
    "C_d source": _NOT_RANKED,
    "not separated from": "this design's C_d has no stated uncertainty (a catalogue or supplied value), so it is "
                          "neither separated from the others nor not; a CFD case of it gives one",
    "measured τ_e (mN m)": "the study has no measured torque for this design ([measured] torques in the study file)",
    "C_dE": "no measured torque, so no effective C_d",
    "max balance angle (°)": "no pendulum moment for this design's row",
    "τ CFD (mN m)": "no tail case of this design ran ([cfd] mode = \"tail\" or \"both\")",
}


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


def _torque(r: dict, model: str) -> str:
    """A model's torque in mN m with its uncertainty when the row has one."""
    text = num(r.get(f"{model}_Nm"), "mNm")
    band = r.get(f"{model}_uncertainty_Nm")
    if model == str(r.get("metric") or "") and not is_number(band):
        band = r.get("torque_uncertainty_Nm")
    return text + (f" ± {num(band, 'mNm')}" if text != "–" and is_number(band) else "")


def _cd(r: dict) -> str:
    text = num(r.get("cd"), decimals=3)
    return text + (f" ± {num(r['cd_uncertainty'], decimals=3)}"
                   if is_number(r.get("cd")) and is_number(r.get("cd_uncertainty")) else "")


def _dashes(titles) -> tuple[tuple[str, str], ...]:
    return tuple((t, _DASHES[t]) for t in titles if t in _DASHES) + tuple(
        (t, "no torque: the design is not ranked, or this model needs a measured or tail-case value it lacks")
        for t in titles if t.startswith("τ ") and t not in _DASHES) + tuple(
        (t, "no measured torque for this design, so no error against it")
        for t in titles if t.startswith("error "))


def ranking_section(summary: dict, files: StudyFiles) -> list[Block]:
    """The ranking's tables with their operating point and CSV."""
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
    metric = str(ranking.get("metric") or "").removesuffix("_Nm")
    blocks: list[Block] = [Para((f"Ranked by {METRIC_TEXT.get(metric, 'an unrecorded metric')}"
                                 + (f" at {', '.join(point)}" if point else "") + ". Table as CSV: ",)
                                + files.link(ranking.get("csv")) + (".",))]

    def order(ranked):
        rank = ranked.get("rank")
        return (0, rank) if is_number(rank) else (1, 0)

    ordered = sorted(rows, key=order)
    spread = any(is_number(r.get("cd_uncertainty")) for r in rows) or metric == "tau_cfd"
    balance = any(is_number(r.get("max_balance_angle_deg")) for r in rows)
    cfd = any(is_number(r.get("tau_cfd_Nm")) for r in rows)
    titles = ("rank", "design", "status", "frontal area (cm²)", "C_d", "C_d source",
              *(f"τ {label} (mN m)" for label in _MODEL_LABEL.values()), *(("τ CFD (mN m)",) if cfd else ()),
              *(("not separated from",) if spread else ()), *(("max balance angle (°)",) if balance else ()))
    table = []
    for r in ordered:
        status = r.get("status")
        cells = [count(r.get("rank")), str(r.get("design", "?")), status_flag(status) if status else "–",
                 num(r.get("frontal_area_m2"), "cm2"), _cd(r), str(r.get("cd_source") or "–"),
                 *(_torque(r, model.metric) for model in _MODEL_LABEL)]
        if cfd:
            cells.append(_torque(r, "tau_cfd"))
        if spread:
            cells.append(_separation_cell(r))
        if balance:
            cells.append(num(r.get("max_balance_angle_deg"), decimals=1))
        table.append(row(*cells, tone=row_tone(status)))
    notes = []
    if spread:
        kind = ("of the tail case's torque for τ CFD; else of the CFD C_d" if cfd else "of the CFD C_d")
        notes.append((f"± is the numerical uncertainty {kind} (its mesh study's grid convergence index, or its "
                      "preset's band, with the solver's window scatter in quadrature), which the model torques "
                      "inherit, being linear in C_d. \"not separated from\" names the designs whose interval "
                      "(torque ± uncertainty, by the ranking's torque) overlaps this one's.",))
    if not balance:
        notes.append(("No balance angle: the study sets no pendulum moment. Set ",
                      Code('pendulum_moment = "48mNm"'), " (your pendulum's gravity moment M_g) under [operating] "
                      "in the study file to get each design's largest righting angle, asin(τ / M_g).",))
    blocks.append(Table(titles, tuple(table), dashes=_dashes(titles), notes=tuple(notes)))
    measured = [r for r in ordered if is_number(r.get("measured_torque_Nm"))]
    if measured:
        errors = [(f"error_{model}", f"error {label}") for model, label in _MODEL_LABEL.items()]
        if any(is_number(r.get("error_cfd")) for r in rows):
            errors.append(("error_cfd", "error CFD"))
        rig_titles = ("design", "measured τ_e (mN m)", "C_dE", *(title for _, title in errors))
        rig_rows = tuple(row(str(r.get("design", "?")), num(r.get("measured_torque_Nm"), "mNm"),
                             num(r.get("cd_effective"), decimals=2), *(percent(r.get(key)) for key, _ in errors),
                             tone=row_tone(r.get("status"))) for r in ordered)
        blocks.append(Table(rig_titles, rig_rows, dashes=_dashes(rig_titles), notes=((
            "Error: (τ model − τ measured) / τ measured. C_dE: the C_d the point model would need to give the "
            "measured torque.",),)))
    return blocks
