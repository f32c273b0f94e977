"""What the summary concludes from the ranking: which designs the uncertainty
cannot tell apart, which design to build (or why the evidence cannot say),
and how far the models' torques sit from the rig's.

Read from the summary record's ``ranking``: each ranked row's torque by the
ranking's metric (``<metric>_Nm``), its uncertainty (``torque_uncertainty_Nm``,
propagated from the CFD C_d's, or the tail case's own for ``tau_cfd``), the
designs it is not separated from (``not_separated_from``, with
``not_separated_count``), the measured torque (``measured_torque_Nm``) and the
relative errors against it (``error_<model>``).  Two designs cannot be told
apart when their intervals ``torque ± uncertainty`` overlap, the rule the
ranking applies; a design whose C_d has no stated uncertainty is neither
separated nor not.  Nothing here is a fixed number: every figure is the
record's.
"""

from __future__ import annotations

from aerotail.report.formatting import count, is_number, items, num, section
from aerotail.stages.ranking import CdStatus
from drag_inducers.ranking.torque import TorqueModel

__all__ = ["gap_sentence", "leading_group", "metric_key", "recommendation", "separability_sentence",
           "unseparated_pairs"]

#: How a sentence names each torque model's torque, by its metric.
_MODEL_TEXT = {TorqueModel.POINT.metric: "τ point", TorqueModel.DISTRIBUTED.metric: "τ distributed",
               TorqueModel.AMV.metric: "τ AMV", "tau_cfd": "τ CFD"}

#: The key of each model's relative error against the measurement, by metric.
_ERROR_KEY = {TorqueModel.POINT.metric: "error_point", TorqueModel.DISTRIBUTED.metric: "error_distributed",
              TorqueModel.AMV.metric: "error_amv", "tau_cfd": "error_cfd"}


def metric_key(ranking: dict) -> str:
    """The ranking's metric without a unit suffix (``tau_amv``)."""
    return str(ranking.get("metric") or "").removesuffix("_Nm")


def _metric_text(metric: str) -> str:
    return _MODEL_TEXT.get(metric, "the study's torque")


def _ranked(ranking: dict) -> list[dict]:
    return sorted((r for r in items(ranking.get("rows")) if is_number(r.get("rank"))), key=lambda r: r["rank"])


def _torque(r: dict, metric: str) -> str:
    """``11.29 ± 0.30 mN m``, or without the band when it has none."""
    text = num(r.get(f"{metric}_Nm"), "mNm")
    if is_number(r.get("torque_uncertainty_Nm")):
        text += f" ± {num(r['torque_uncertainty_Nm'], 'mNm')}"
    return text + " mN m"


def unseparated_pairs(ranking: dict) -> list[tuple[str, str]]:
    """The pairs of ranked designs whose intervals overlap, each in rank order,
    the pairs in the order of their better design's rank."""
    ranked = _ranked(ranking)
    place = {str(r.get("design")): i for i, r in enumerate(ranked)}
    pairs: list[tuple[str, str]] = []
    for r in ranked:
        name = str(r.get("design"))
        for other in r.get("not_separated_from") or []:
            other = str(other)
            if other in place and place[other] > place[name]:
                pairs.append((name, other))
    return pairs


def _uncertainty_source(ranked: list[dict]) -> str:
    sources = sorted({str(r["cd_uncertainty_source"]) for r in ranked if r.get("cd_uncertainty_source")})
    return ", ".join(sources)


def separability_sentence(ranking: dict) -> str:
    """Which ranked designs the uncertainty cannot tell apart, and by which interval; '' without a ranking."""
    ranked = _ranked(ranking)
    if not ranked:
        return ""
    metric = metric_key(ranking)
    text = _metric_text(metric)
    known = [r for r in ranked if is_number(r.get("not_separated_count"))]
    if not known:
        return (f"Whether two designs can be told apart is unknown: no {text} has a stated uncertainty (their C_d "
                "are catalogue or supplied values); a CFD case per design gives one.")
    source = _uncertainty_source(known)
    interval = (f"the tail case's {text} ± its numerical uncertainty" if metric == "tau_cfd" else
                f"{text} ± the uncertainty it inherits from its CFD C_d"
                + (f" (uncertainty from: {source})" if source else ""))
    pairs = unseparated_pairs(ranking)
    separation = section(ranking, "separation")
    total = separation.get("not_separated_pairs") if is_number(separation.get("not_separated_pairs")) else len(pairs)
    n_pairs = len(known) * (len(known) - 1) // 2
    head = f"Two designs cannot be told apart when their intervals overlap, each interval {interval}. "
    if len(known) < 2:
        out = (f"Two designs cannot be told apart when their intervals overlap, each interval {interval}; only "
               f"{known[0].get('design')} states one, so no pair can be compared.")
    elif not total:
        out = head + f"Every one of the {count(n_pairs)} pairs of the {count(len(known))} designs is separated."
    else:
        listed = ", ".join(f"{a}/{b}" for a, b in pairs)
        more = total - len(pairs)
        out = (head + f"{count(total)} of the {count(n_pairs)} pairs cannot: {listed}"
               + (f" and {count(more)} more" if more > 0 else "") + "; every other pair is separated.")
    unknown = [str(r.get("design")) for r in ranked if not is_number(r.get("not_separated_count"))]
    if unknown:
        out += (f" {', '.join(unknown)} {'has' if len(unknown) == 1 else 'have'} no stated uncertainty "
                "(catalogue or supplied C_d) and cannot be placed.")
    return out


def leading_group(ranking: dict) -> list[dict] | None:
    """The top design and every design not separated from it, in rank order;
    None when the top design's uncertainty is unknown."""
    ranked = _ranked(ranking)
    if not ranked:
        return []
    top = ranked[0]
    if not is_number(top.get("not_separated_count")):
        return None
    tied = {str(n) for n in top.get("not_separated_from") or []}
    return [top] + [r for r in ranked[1:] if str(r.get("design")) in tied]


def _names(names: list[str]) -> str:
    """``a``, ``a and b``, ``a, b and c``."""
    return names[0] if len(names) == 1 else ", ".join(names[:-1]) + " and " + names[-1]


def _torques(rows: list[dict], metric: str) -> str:
    """``11.88 ± 0.78, 11.77 ± 0.77 and 10.43 ± 0.69 mN m``."""
    return _names([_torque(r, metric).removesuffix(" mN m") for r in rows]) + " mN m"


def _what_decides(names: list[str]) -> str:
    both = _names(names)
    return (f"What would decide: a finer CFD of {both} (a finer preset, or a mesh study with aerotail cfd "
            "mesh-study) to narrow the bands, or a rig measurement of each.")


def recommendation(ranking: dict) -> tuple[str | None, str]:
    """``(design, text)``: the design to build and why, or ``(None, why the
    evidence cannot decide and what would)``; the text follows
    ``Recommendation:`` (or ``No recommendation:``), so it starts in lower case."""
    ranked = _ranked(ranking)
    if not ranked:
        return None, "no design was ranked, so there is nothing to recommend."
    metric = metric_key(ranking)
    text = _metric_text(metric)
    top = ranked[0]
    name = str(top.get("design"))
    group = leading_group(ranking)
    by_cfd = metric == "tau_cfd"
    who = "the CFD" if by_cfd else "the models"
    measured = {str(r.get("design")): r["measured_torque_Nm"] for r in ranked if is_number(r.get("measured_torque_Nm"))}
    caveat = ""
    if top.get("status") == CdStatus.NOT_CONVERGED:
        caveat = " (its CFD stopped at the iteration cap, so its C_d is less sure)"
    if group is None:
        if measured:
            best = max(measured, key=measured.get)
            return best, (f"build {best}. The rig measured it highest ({num(measured[best], 'mNm')} mN m). The "
                          f"models rank {name} first, but its C_d has no stated uncertainty, so they cannot say "
                          "by how much.")
        return None, (f"the evidence cannot decide: the models rank {name} first{caveat}, but its C_d has no stated "
                      f"uncertainty (a catalogue or supplied value), so whether it is ahead of "
                      f"{ranked[1].get('design') if len(ranked) > 1 else 'the others'} is unknown. What would "
                      "decide: a CFD case of the leading designs, or a rig measurement of each.")
    names = [str(r.get("design")) for r in group]
    if measured and all(n in measured for n in names):
        best_overall = max(measured, key=measured.get)
        best = max(names, key=measured.get)
        if best_overall != best:
            return None, (f"the evidence conflicts: {who} {'puts' if by_cfd else 'put'} {_names(names)} ahead, but the rig measured "
                          f"{best_overall} highest ({num(measured[best_overall], 'mNm')} mN m, against "
                          f"{num(measured[best], 'mNm')} mN m for {best}). What would decide: a repeat rig "
                          f"measurement of {best} and {best_overall} (the rig states no spread) or a finer CFD.")
        if len(names) == 1:
            return best, (f"build {best}. {who[0].upper() + who[1:]} {'puts' if by_cfd else 'put'} its {text} ({_torque(top, metric)}) above every other "
                          f"design's beyond the uncertainty{caveat}, and the rig measured it highest too "
                          f"({num(measured[best], 'mNm')} mN m).")
        others = [n for n in names if n != best]
        runner = max(others, key=measured.get)
        lead = measured[best] / measured[runner] - 1.0
        return best, (f"build {best}. {who[0].upper() + who[1:]} cannot tell {_names(names)} apart ({text} "
                      + _torques(group, metric)
                      + f"), but the rig measured {best} at {num(measured[best], 'mNm')} mN m, {lead * 100:.1f} % "
                      f"above {runner}'s {num(measured[runner], 'mNm')} mN m, and highest of all. The rig's torques "
                      "carry no stated spread, so this rests on one measurement of each.")
    if len(names) == 1:
        runner = f" (next: {ranked[1].get('design')}, {_torque(ranked[1], metric)})" if len(ranked) > 1 else ""
        unplaced = [r for r in ranked[1:] if not is_number(r.get("not_separated_count"))]
        if unplaced:
            runner = (f"; {', '.join(str(r.get('design')) for r in unplaced)} "
                      f"{'states' if len(unplaced) == 1 else 'state'} no uncertainty, so against "
                      f"{'it' if len(unplaced) == 1 else 'them'} the margin is the bare difference ("
                      + ", ".join(f"{r.get('design')} {_torque(r, metric)}" for r in unplaced) + ")")
        return name, (f"build {name}. Its {text} ({_torque(top, metric)}) is above every other design's beyond the "
                      f"uncertainty{runner}{caveat}.")
    return None, (f"the evidence cannot decide between {_names(names)}: their {text} intervals overlap ("
                  + _torques(group, metric) + "), and the study has no "
                  f"measurement of them. Either is as good as {who} can tell. " + _what_decides(names))


def _range_text(errors: list[float]) -> str:
    low, high = min(errors), max(errors)
    if high < 0:
        return f"{-high * 100:.1f} % to {-low * 100:.1f} % below"
    if low > 0:
        return f"{low * 100:.1f} % to {high * 100:.1f} % above"
    return f"from {-low * 100:.1f} % below to {high * 100:.1f} % above"


def gap_sentence(ranking: dict) -> str:
    """One sentence on how far each model's torque sits from the rig's, from
    the rows' relative errors; '' when no design was measured."""
    rows = [r for r in items(ranking.get("rows")) if is_number(r.get("measured_torque_Nm"))]
    metric = metric_key(ranking)
    order = [metric] + [m for m in _ERROR_KEY if m != metric]
    parts = []
    for m in order:
        errors = [r[_ERROR_KEY[m]] for r in rows if m in _ERROR_KEY and is_number(r.get(_ERROR_KEY[m]))]
        if errors:
            parts.append((m, errors))
    if not parts:
        return ""
    (first, errors), rest = parts[0], parts[1:]
    below = all(e < 0 for _, es in parts for e in es)
    kind = "computed" if any(m == "tau_cfd" for m, _ in parts) else "model"
    head = f"Every {kind} torque sits below the rig's: " if below else "Against the rig: "
    text = (head + f"{_metric_text(first)} by {_range_text(errors).removesuffix(' below')}"
            if below else head + f"{_metric_text(first)} sits {_range_text(errors)} the measured torque")
    if rest:
        text += " (" + ", ".join(f"{_metric_text(m)} {_range_text(es).removesuffix(' below') if below else _range_text(es)}"
                                 for m, es in rest) + ")"
    return text + f", over the {count(len(rows))} measured designs."
