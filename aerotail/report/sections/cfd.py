"""The CFD section: why CFD did not run, or its uniform-flow cases with their
convergence, then the spinning tail's cases."""

from __future__ import annotations

from aerotail.report.blocks import Block, Flag, Gallery, Heading, Para, Table, row
from aerotail.report.formatting import (SKIPPED, StudyFiles, case_cell, count, duration, items, num,
                                        reason_and_log, row_tone, section, status_flag)
from aerotail.report.sections.tail import tail_case_blocks
from aerotail.stages.cfd import CaseEntryStatus
from cfd_cases.records import CaseState

__all__ = ["cfd_section"]


def _cd_sources(summary: dict) -> list[str]:
    rows = items(section(summary, "ranking").get("rows"))
    sources: list[str] = []
    for r in rows:
        source = str(r.get("cd_source") or "unknown")
        if source not in sources:
            sources.append(source)
    return sources


def cfd_section(summary: dict, files: StudyFiles) -> list[Block]:
    """Why CFD did not run, or the cases it ran: C_d, uncertainty, cost and convergence."""
    cfd = section(summary, "cfd")
    cases = items(cfd.get("cases"))
    tails = items(cfd.get("tail_cases"))
    sources = _cd_sources(summary)
    uses = (f"the ranking uses {' / '.join(sources)} C_d values instead" if sources
            else "there is no ranking to feed")
    note = str(cfd.get("note") or "")
    if not cfd:
        reason = "CFD is not part of this study"
    elif not cfd.get("enabled"):
        reason = "CFD is disabled in this study"
    elif not cfd.get("available"):
        reason = "OpenFOAM not installed"
    elif not cases and not tails:
        reason = "no CFD cases were set up"
    else:
        reason = ""
    blocks: list[Block] = []
    if reason:
        blocks.append(Para((Flag("CFD did not run", "warn"), f" — {reason}: {uses}."), "warn"))
        if note:
            blocks.append(Para((note,)))
    elif cases:
        ran = [c for c in cases if c.get("status") in (CaseState.CONVERGED, CaseState.NOT_CONVERGED)]
        preset = f", preset {cfd['preset']}" if cfd.get("preset") else ""
        text = (f"{len(ran)} of {len(cases)} cases ran{preset}. "
                f"C_d sources used by the ranking: {', '.join(sources) or 'none'}.")
        blocks.append(Para((text,)))
        if note:
            blocks.append(Para((note,)))
    else:
        preset = f" (preset {cfd['preset']})" if cfd.get("preset") else ""
        blocks.append(Para((f"No uniform-flow case in this study ([cfd] mode = {cfd.get('mode', 'tail')}); the "
                            f"ranking's C_d values are {' / '.join(sources) or 'none'}. The tail cases{preset} "
                            "are below.",)))
        if note:
            blocks.append(Para((note,)))
    if not cases:
        return blocks + (tail_case_blocks(summary, files) if cfd.get("enabled") and cfd.get("available") is not False
                         else [])
    rows = []
    for c in cases:
        status = c.get("status")
        explained = status in (CaseEntryStatus.FAILED, SKIPPED, CaseState.NOT_CONVERGED) or c.get("reason")
        fallback = ("stopped at the iteration cap without meeting the C_d rule"
                    if status == CaseState.NOT_CONVERGED else "no reason recorded")
        reason = str(c.get("reason") or fallback) if explained else None
        rows.append(row(str(c.get("design", "?")), case_cell(files, c.get("case")), status_flag(status),
                        num(c.get("cd"), decimals=3), num(c.get("cd_uncertainty"), decimals=3),
                        str(c.get("cd_uncertainty_source") or "–"), count(c.get("iterations")),
                        count(c.get("cells")), duration(c.get("wall_time_s")),
                        reason_and_log(files, reason, c.get("log")), tone=row_tone(status)))
    not_run = "the case did not run far enough to record it; the last column says why"
    blocks.append(Table(("design", "case", "status", "C_d", "± C_d", "uncertainty from", "iterations", "cells",
                         "wall time", "reason / log"), tuple(rows),
                        dashes=(("case", "no case folder: the case was not set up"), ("status", "no status recorded"),
                                ("C_d", "no C_d: the case failed or did not run; the last column says why"),
                                ("± C_d", "the case states no uncertainty of its C_d"),
                                ("uncertainty from", "the case states no uncertainty of its C_d"),
                                *((t, not_run) for t in ("iterations", "cells", "wall time")))))
    plots = [c for c in cases if c.get("convergence_plot")]
    if plots:
        blocks += [Heading(3, "Convergence"),
                   Gallery(tuple(files.picture(c["convergence_plot"], f"convergence of {c.get('design', '?')}")
                                 for c in plots))]
    return blocks + tail_case_blocks(summary, files)
