"""The report's blocks on the spinning tail: its CFD cases with their pictures,
and the CFD torque set against the measured one (the rig table).

Read from the summary record: ``cfd.tail_cases`` (the CFD stage's entries)
and, in ``ranking``, the rows' ``tau_cfd_*`` fields, ``tail_agreement``,
``tail_cfd`` (the pairs the CFD's uncertainty cannot separate) and
``style_pairs`` (style 2 against style 1 per frame).  A study without tail
cases gets none of these blocks.
"""

from __future__ import annotations

from aerotail.report.blocks import Block, Gallery, Heading, Para, Table, row
from aerotail.report.formatting import (StudyFiles, case_cell, count, duration, is_number, items, num, percent,
                                        reason_and_log, row_tone, section, status_flag)
from cfd_cases.records import CaseState

__all__ = ["rig_blocks", "tail_case_blocks"]

#: The sources of a style comparison the rig table shows, and their names.
_CFD, _MEASURED = "tau_cfd", "measured"

#: Names a list of pairs spells out before "and N more".
_PAIRS_SHOWN = 20


def _torque(value, spread) -> str:
    """``12.34 ± 0.20`` in mN m, or the torque alone, or a dash."""
    text = num(value, "mNm")
    if is_number(value) and is_number(spread):
        text += f" ± {num(spread, 'mNm')}"
    return text


def tail_case_blocks(summary: dict, files: StudyFiles) -> list[Block]:
    """The tail cases: a table of their torques by part, their velocity slices and convergence."""
    cfd = section(summary, "cfd")
    if "tail_cases" not in cfd:
        return []
    cases = items(cfd.get("tail_cases"))
    blocks: list[Block] = [Heading(3, "Spinning tail")]
    if not cases:
        return blocks + [Para(("No tail case was set up.",), "muted")]
    ran = [c for c in cases if c.get("status") in (CaseState.CONVERGED, CaseState.NOT_CONVERGED)]
    omega = next((c["omega_rad_per_s"] for c in cases if is_number(c.get("omega_rad_per_s"))), None)
    speed = f" at ω = {num(abs(omega), decimals=1)} rad/s" if omega is not None else ""
    sources = sorted({str(c["torque_uncertainty_source"]) for c in ran if c.get("torque_uncertainty_source")})
    blocks.append(Para((f"{len(ran)} of {len(cases)} tail cases ran: each design's tail as printed (both DIs with "
                        f"their frames and films, the rod and the hub) spinning{speed} in still air, in a zone that "
                        "turns with it (a multiple reference frame). The torque is the whole tail's, positive "
                        "against the spin, the mean over the stopping window; DIs and rod and hub split it by "
                        "part. ± is the case's numerical uncertainty"
                        + (f" ({'; '.join(sources)})" if sources else "") + ".",)))
    rows = []
    for c in cases:
        status = c.get("status")
        parts = c.get("parts") if isinstance(c.get("parts"), dict) else {}
        reason = str(c["reason"]) if status not in (CaseState.CONVERGED,) and c.get("reason") else None
        rows.append(row(str(c.get("design", "?")), case_cell(files, c.get("case")), status_flag(status),
                        _torque(c.get("torque_Nm"), c.get("torque_uncertainty_Nm")), num(parts.get("di"), "mNm"),
                        num(parts.get("rod_hub"), "mNm"), num(c.get("power_W"), decimals=3),
                        count(c.get("iterations")), count(c.get("cells")), duration(c.get("wall_time_s")),
                        reason_and_log(files, reason, c.get("log")), tone=row_tone(status)))
    no_torque = "the case did not finish, so it gives no torque; the last column says why"
    blocks.append(Table(("design", "case", "status", "torque (mN m)", "DIs (mN m)", "rod and hub (mN m)",
                         "power (W)", "iterations", "cells", "wall time", "reason / log"), tuple(rows),
                        dashes=(("case", "no case folder: the case was not set up"), ("status", "no status recorded"),
                                *((t, no_torque) for t in ("torque (mN m)", "DIs (mN m)", "rod and hub (mN m)",
                                                           "power (W)")),
                                *((t, "the case did not run far enough to record it")
                                  for t in ("iterations", "cells", "wall time")))))
    captions = {"velocity_rotation_plane.png": "velocity in the plane of rotation",
                "velocity_across_di.png": "velocity across a DI"}
    pictures = []
    for c in ran:
        for rel in c.get("pictures") or []:
            name = str(rel).rsplit("/", 1)[-1]
            pictures.append(files.picture(rel, f"{c.get('design', '?')}: {captions.get(name, name)}"))
    if pictures:
        blocks += [Heading(3, "Flow round the spinning tail"), Gallery(tuple(pictures))]
    notes = [f"{c.get('design', '?')}: {c['pictures_note']}" for c in ran if c.get("pictures_note")]
    if notes:
        blocks.append(Para(("No velocity slices for " + "; ".join(notes) + ".",), "warn"))
    plots = [c for c in cases if c.get("convergence_plot")]
    if plots:
        blocks += [Heading(3, "Convergence of the tail torque"),
                   Gallery(tuple(files.picture(c["convergence_plot"], f"torque of the tail of {c.get('design', '?')}")
                                 for c in plots))]
    return blocks


def _pairs_text(tail: dict) -> str:
    pairs = ["/".join(map(str, pair)) for pair in tail.get("not_separated") or []][:_PAIRS_SHOWN]
    total = tail.get("not_separated_pairs")
    text = ", ".join(pairs) or "none"
    if is_number(total) and total > len(pairs):
        text += f" and {total - len(pairs):,} more"
    return text


def rig_blocks(summary: dict) -> list[Block]:
    """The CFD torque of the spinning tail against the measured torque: per
    design (with the split by part), Spearman, the pairs it cannot separate,
    and style 2 against style 1 per frame."""
    ranking = section(summary, "ranking")
    rows = [r for r in items(ranking.get("rows"))
            if is_number(r.get("tau_cfd_Nm")) and is_number(r.get("measured_torque_Nm"))]
    if not rows:
        return []
    agreement = ranking.get("tail_agreement") if isinstance(ranking.get("tail_agreement"), dict) else {}
    cfd_rank = agreement.get("model_rank") or {}
    rig_rank = agreement.get("measured_rank") or {}
    blocks: list[Block] = [Heading(3, "The spinning tail against the measurement")]
    table = []
    for r in sorted(rows, key=lambda r: (rig_rank.get(r["design"], len(rows) + 1), str(r["design"]))):
        di, rod = r.get("tau_cfd_di_Nm"), r.get("tau_cfd_rod_hub_Nm")
        share = di / r["tau_cfd_Nm"] if is_number(di) else None
        table.append(row(str(r["design"]), status_flag(r.get("cfd_status")),
                         _torque(r["tau_cfd_Nm"], r.get("tau_cfd_uncertainty_Nm")), num(di, "mNm"),
                         num(rod, "mNm"), "–" if share is None else f"{share * 100:.1f} %",
                         num(r["measured_torque_Nm"], "mNm"), percent(r.get("error_cfd", r.get("rel_error_cfd"))),
                         count(cfd_rank.get(r["design"])), count(rig_rank.get(r["design"])),
                         tone=row_tone(r.get("cfd_status"))))
    blocks.append(Table(("design", "tail case", "CFD torque (mN m)", "DIs (mN m)", "rod and hub (mN m)",
                         "DIs' share", "measured τ_e (mN m)", "CFD error", "CFD rank", "measured rank"),
                        tuple(table),
                        dashes=(("tail case", "no status recorded"),
                                *((t, "the case split no torque by part") for t in ("DIs (mN m)", "rod and hub (mN m)",
                                                                                    "DIs' share")),
                                ("CFD error", "no error recorded against the measurement"),
                                *((t, "the design is not in the comparison's ranking")
                                  for t in ("CFD rank", "measured rank")))))
    errors = ranking.get("mean_abs_rel_error") if isinstance(ranking.get("mean_abs_rel_error"), dict) else {}
    text = []
    if is_number(errors.get(_CFD)):
        text.append(f"Mean |error| of the CFD torque against the measurement: {errors[_CFD] * 100:.1f} % over "
                    f"{len(rows)} designs.")
    # Ranked by the CFD torque, the comparison section's sentence is this one.
    by_cfd = str(ranking.get("metric") or "").removesuffix("_Nm") == "tau_cfd"
    if agreement and not by_cfd:
        rho = agreement.get("spearman")
        text.append(f"Spearman ρ = {num(rho, decimals=3) if rho is not None else 'undefined'} "
                    f"({count(agreement.get('discordant'))} of {count(agreement.get('pairs'))} pairs ordered "
                    "differently).")
    tail = ranking.get("tail_cfd") if isinstance(ranking.get("tail_cfd"), dict) else {}
    # Ranked by the CFD torque, the summary names the pairs it cannot separate.
    if is_number(tail.get("not_separated_pairs")) and tail.get("pairs") and not by_cfd:
        text.append(f"Within its uncertainty the CFD cannot separate {count(tail['not_separated_pairs'])} of "
                    f"{count(tail.get('pairs'))} pairs of the designs with a tail torque: {_pairs_text(tail)}.")
    if text:
        blocks.append(Para((" ".join(text),)))
    blocks += _style_blocks(ranking.get("style_pairs"))
    return blocks


def _beats(entry: dict | None):
    if not isinstance(entry, dict):
        return "–"
    return "yes" if entry.get("style_2_beats") else "no"


def _style_blocks(styles) -> list[Block]:
    if not isinstance(styles, dict) or _CFD not in (styles.get("summary") or {}):
        return []
    rows = []
    for item in items(styles.get("frames")):
        by = item.get("by_source") if isinstance(item.get("by_source"), dict) else {}
        cfd, measured = by.get(_CFD), by.get(_MEASURED)
        if cfd is None:
            continue
        separated = cfd.get("separated")
        rows.append(row(str(item.get("frame", "?")), f"{item.get('style_1')} / {item.get('style_2')}",
                        num(cfd.get("style_1_Nm"), "mNm"), num(cfd.get("style_2_Nm"), "mNm"),
                        percent(cfd.get("gain")), _beats(cfd),
                        "–" if separated is None else ("yes" if separated else "no"),
                        percent(None if measured is None else measured.get("gain")), _beats(measured),
                        tone=None if cfd.get("style_2_beats") else "warn"))
    summary = styles["summary"]
    text = (f"By the CFD, style 2 beats style 1 for {summary[_CFD]['style_2_beats']} of {summary[_CFD]['frames']} "
            f"frames ({summary[_CFD]['separated_and_beats']} beyond the uncertainty)")
    if _MEASURED in summary:
        text += (f"; measured, for {summary[_MEASURED]['style_2_beats']} of {summary[_MEASURED]['frames']}")
    return [Heading(3, "Style 2 against style 1, frame by frame"),
            Table(("frame", "designs", "CFD style 1 (mN m)", "CFD style 2 (mN m)", "CFD gain", "style 2 above (CFD)",
                   "beyond the uncertainty", "measured gain", "style 2 above (measured)"), tuple(rows),
                  dashes=(("beyond the uncertainty", "a torque of the pair has no stated uncertainty"),
                          ("measured gain", "the study has no measured torque of this pair"),
                          ("style 2 above (measured)", "the study has no measured torque of this pair"),
                          *((t, "no CFD torque of this design") for t in ("CFD style 1 (mN m)", "CFD style 2 (mN m)",
                                                                          "CFD gain")))),
            Para((text + ". The gain is τ(style 2) / τ(style 1) − 1.",))]
