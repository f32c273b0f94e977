"""The summary section, what a designer came for: which design to build and
how sure that is (the designs the uncertainty cannot tell apart, the models'
gap to the rig), the top three with their torque and C_d, the ranking chart,
failures and warnings, the gear verdict and the prints."""

from __future__ import annotations

from aerotail.report.blocks import Block, Bullets, Flag, Gallery, Heading, Link, Para, Picture, MissingPicture, Span
from aerotail.report.blocks import Table, row
from aerotail.report.formatting import (StudyFiles, count, degrees_range, is_number, items, num, plural, section,
                                        status_flag)
from aerotail.report.sections.ranking import METRIC_TEXT
from aerotail.report.sections.verdict import gap_sentence, metric_key, recommendation, separability_sentence
from aerotail.report.sections.warnings import WarningEntry
from aerotail.stages.gears import GearStageStatus

__all__ = ["ranking_chart", "summary_section"]


def ranking_chart(summary: dict, files: StudyFiles) -> Picture | MissingPicture | None:
    """The ranking chart, looked up (so that a missing one is listed among the warnings)."""
    plot = section(summary, "ranking").get("plot")
    return files.picture(plot, "ranking: each design's torque by every model") if plot else None


def _top_table(ranking: dict, ranked: list[dict], metric_text: str) -> list[Block]:
    metric = metric_key(ranking)
    top = []
    for r in ranked[:3]:
        cd = num(r.get("cd"), decimals=3)
        if is_number(r.get("cd")) and is_number(r.get("cd_uncertainty")):
            cd += f" ± {num(r['cd_uncertainty'], decimals=3)}"
        torque = num(r.get(f"{metric}_Nm"), "mNm")
        if is_number(r.get("torque_uncertainty_Nm")):
            torque += f" ± {num(r['torque_uncertainty_Nm'], 'mNm')}"
        top.append(row(count(r.get("rank")), str(r.get("design", "?")), torque, cd, str(r.get("cd_source") or "–")))
    notes = []
    if any("±" in line.cells[3][0] for line in top):
        notes.append(("± is the numerical uncertainty of the CFD C_d: its mesh study's grid convergence index or "
                      "its preset's band, with the scatter over the solver's stopping window added in quadrature; "
                      "the torque's follows, the models being linear in C_d.",))
    return [Heading(3, "Top designs"),
            Table(("rank", "design", f"{metric_text} (mN m)", "C_d", "C_d source"), tuple(top),
                  dashes=(("C_d source", "the record names no source for this C_d"),), notes=tuple(notes))]


def summary_section(summary: dict, files: StudyFiles, entries: list[WarningEntry],
                    chart: Picture | MissingPicture | None) -> list[Block]:
    """The first screen: the choice and how sure it is, the top three, the
    chart, failures and warnings (``entries``, the warnings section's own
    list), gears, prints."""
    blocks: list[Block] = []
    ranking = section(summary, "ranking")
    rows = items(ranking.get("rows"))
    ranked = sorted((r for r in rows if is_number(r.get("rank"))), key=lambda r: r["rank"])
    metric_text = METRIC_TEXT.get(metric_key(ranking), "the study's torque")
    designs = items(summary.get("designs"))
    if ranked:
        blocks.append(Para((f"{len(ranked)} of {len(rows)} designs ranked by {metric_text}"
                            + (f" ({len(designs)} in the study)." if designs else "."),)))
        choice, why = recommendation(ranking)
        blocks.append(Para((Flag("Recommendation" if choice else "No recommendation", "ok" if choice else "warn"),
                            ": " + why), None if choice else "warn"))
        for sentence in (separability_sentence(ranking), gap_sentence(ranking)):
            if sentence:
                blocks.append(Para((sentence,)))
        blocks += _top_table(ranking, ranked, metric_text)
    else:
        blocks.append(Para(("No design was ranked.",), "warn"))
    if chart is not None:
        blocks.append(Gallery((chart,)))
    elif ranked:
        blocks.append(Para(("No ranking chart was drawn.",), "muted"))

    failed = [e for e in entries if e.failed]
    warned = len(entries) - len(failed)
    blocks.append(Heading(3, "Failures and warnings"))
    if failed:
        blocks.append(Bullets(tuple(e.spans for e in failed)))
    if warned:
        blocks.append(Para((f"{plural(warned, 'warning')}" + (" besides the failures" if failed else "") + "; see ",
                            Link("Warnings", "#warnings"), "."), "warn"))
    else:
        blocks.append(Para(("No failures and no warnings.",) if not failed else ("No other warnings.",),
                           "warn" if failed else "ok"))

    gears = section(summary, "gears")
    blocks.append(Heading(3, "Gear pair"))
    if gears.get("enabled"):
        status = gears.get("status")
        verdict = gears.get("verdict")
        if status == GearStageStatus.FAILED or not verdict:
            text: list[Span] = [status_flag(status)]
        else:
            text = [Flag(str(verdict), "ok" if verdict == GearStageStatus.MESHES else "warn")]
        if gears.get("working_range_rad"):
            text.append(f" over {degrees_range(gears['working_range_rad'])}")
        if isinstance(gears.get("teeth"), dict) and gears["teeth"]:
            counts = [str(v) for k, v in gears["teeth"].items() if k in ("driving", "driven")]
            if counts:
                text.append(f"; teeth {' + '.join(counts)}")
        if gears.get("reasons") or gears.get("reason"):
            text.append("; " + "; ".join(str(v) for v in gears.get("reasons") or [gears.get("reason")]))
        text += [" (", Link("details", "#gears"), ")"]
        blocks.append(Para(tuple(text)))
    else:
        blocks.append(Para(("No gear pair in this study.",), "muted"))

    parts = items(section(summary, "prints").get("parts"))
    if parts:
        sliced = sum(1 for p in parts if p.get("sliced"))
        problems = sum(1 for p in parts if p.get("problems"))
        blocks += [Heading(3, "Prints"),
                   Para((f"{sliced} of {len(parts)} parts sliced, {problems} with problems (",
                         Link("slicer figures", "#prints"), ")."), "ok" if not problems else "warn")]
    return blocks
