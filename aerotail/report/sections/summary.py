"""The summary section, what a designer came for: the ranking chart, the top
three designs with their torque and C_d, failures and warnings, the gear
verdict and the prints."""

from __future__ import annotations

from aerotail.report.blocks import Block, Bullets, Flag, Gallery, Heading, Link, Para, Span, Table, row
from aerotail.report.formatting import (StudyFiles, count, degrees_range, is_number, items, num, section,
                                        status_flag)
from aerotail.report.sections.comparison import agreement_line
from aerotail.report.sections.ranking import METRIC_TEXT, separation_text
from aerotail.stages.cfd import CaseEntryStatus
from aerotail.stages.designs import DesignStatus
from aerotail.stages.gears import GearStageStatus

__all__ = ["summary_section"]


def summary_section(summary: dict, files: StudyFiles) -> list[Block]:
    """The first screen: ranking chart, the top three, failures, warnings, gears, prints."""
    blocks: list[Block] = []
    ranking = section(summary, "ranking")
    rows = items(ranking.get("rows"))
    ranked = sorted((r for r in rows if is_number(r.get("rank"))), key=lambda r: r["rank"])
    metric = str(ranking.get("metric") or "")
    metric_key = metric if metric.endswith("_Nm") else f"{metric}_Nm"
    metric_text = METRIC_TEXT.get(metric_key[:-3], metric or "the study's metric")
    designs = items(summary.get("designs"))
    if ranked:
        blocks.append(Para((f"{len(ranked)} of {len(rows)} designs ranked by {metric_text}"
                            + (f" ({len(designs)} in the study)." if designs else "."),)))
        top = []
        for r in ranked[:3]:
            spread = r.get("cd_uncertainty")
            cd = num(r.get("cd"), decimals=3)
            torque = num(r.get(metric_key), "mNm")
            if is_number(r.get("cd")) and is_number(spread):
                cd += f" ± {num(spread, decimals=3)}"
                if is_number(r.get("torque_uncertainty_Nm")) and metric != "tau_cfd":
                    torque += f" ± {num(r['torque_uncertainty_Nm'], 'mNm')}"
            if metric == "tau_cfd" and is_number(r.get("torque_uncertainty_Nm")):
                torque += f" ± {num(r['torque_uncertainty_Nm'], 'mNm')}"
            top.append(row(count(r.get("rank")), str(r.get("design", "?")), torque, cd,
                           str(r.get("cd_source") or "–")))
        blocks += [Heading(3, "Top designs"),
                   Table(("rank", "design", f"{metric_text} (mN m)", "C_d", "C_d source"), tuple(top))]
        if any("±" in line.cells[3][0] for line in top if line.cells[3]):
            blocks.append(Para(("± is the numerical uncertainty of the CFD C_d: its mesh study's grid convergence "
                                "index or its preset's band, with the scatter over the solver's stopping window "
                                "added in quadrature; the torque's follows, the models being linear in C_d. "
                                + separation_text(ranking.get("separation")),), "muted"))
        agreement = ranking.get("agreement")
        if isinstance(agreement, dict) and agreement:
            blocks.append(Para((agreement_line(agreement),)))
    else:
        blocks.append(Para(("No design was ranked.",), "warn"))
    if ranking.get("plot"):
        blocks.append(Gallery((files.picture(ranking["plot"], "ranking"),)))

    failed = [f"design {d.get('name', '?')}: {d.get('error') or 'no reason recorded'}"
              for d in designs if d.get("status") == DesignStatus.FAILED]
    failed += [f"CFD case {c.get('design', '?')}: {c.get('reason') or 'no reason recorded'}"
               for c in items(section(summary, "cfd").get("cases")) if c.get("status") == CaseEntryStatus.FAILED]
    warnings = [str(w) for w in summary.get("warnings") or []]
    blocks.append(Heading(3, "Failures and warnings"))
    if failed:
        blocks.append(Bullets(tuple((Flag("FAILED", "bad"), " " + text) for text in failed)))
    blocks.append(Para((f"{len(warnings)} warning(s); see ", Link("Warnings", "#warnings"), ".")
                       if warnings else ("No failures and no warnings.",) if not failed
                       else ("No other warnings.",), "warn" if warnings or failed else "ok"))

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
