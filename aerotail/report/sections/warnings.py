"""The warnings section: the study's warnings, every failed design, CFD case,
ranking row and gear pair, print problems and the files the record names
that are absent."""

from __future__ import annotations

from aerotail.report.blocks import Block, Bullets, Code, Flag, Para, Spans, spans
from aerotail.report.formatting import StudyFiles, items, section
from aerotail.stages.designs import DesignStatus
from aerotail.stages.gears import GearStageStatus
from aerotail.stages.ranking import CdStatus
from cfd_cases.records import CaseState

__all__ = ["warnings_section"]


def warnings_section(summary: dict, files: StudyFiles) -> list[Block]:
    """Every warning and failure of the study; built last, so that it lists every missing file."""
    entries: list[Spans] = [(Flag("warning", "warn"), ": " + str(w)) for w in summary.get("warnings") or []]
    for d in items(summary.get("designs")):
        if d.get("status") == DesignStatus.FAILED:
            entries.append(spans(Flag("FAILED", "bad"), f" design {d.get('name', '?')}: "
                               f"{d.get('error') or 'no reason recorded'} — log: ", files.link(d.get("log"))))
    for c in items(section(summary, "cfd").get("cases")):
        if c.get("status") in (CaseState.FAILED, CaseState.NOT_CONVERGED):
            flag = Flag("FAILED", "bad") if c["status"] == CaseState.FAILED else Flag("not converged", "warn")
            entries.append(spans(flag, f" CFD case of {c.get('design', '?')}: "
                               f"{c.get('reason') or 'no reason recorded'} — log: ", files.link(c.get("log"))))
    for r in items(section(summary, "ranking").get("rows")):
        if r.get("status") == CdStatus.FAILED:
            entries.append((Flag("FAILED", "bad"), f" ranking of {r.get('design', '?')}"))
    gears = section(summary, "gears")
    if gears.get("enabled") and gears.get("status") == GearStageStatus.FAILED:
        reasons = "; ".join(str(v) for v in gears.get("reasons") or []) or "no reason recorded"
        entries.append((Flag("FAILED", "bad"), f" gear pair: {reasons}"))
    for p in items(section(summary, "prints").get("parts")):
        if p.get("problems"):
            entries.append((Flag("print", "warn"), f" {p.get('part', '?')}: " + "; ".join(map(str, p["problems"]))))
    # Last: every file looked up while building the other sections is known now.
    for rel in files.missing:
        entries.append((Flag("missing", "bad"), " file named in the record is absent: ", Code(rel)))
    return [Bullets(tuple(entries))] if entries else [Para(("No warnings.",), "ok")]
