"""The warnings section: the study's warnings, every failed design, CFD case,
ranking row and gear pair, print problems and the files the record names
that are absent, each listed once.

A stage writes a warning for most of these into the record's ``warnings``
(``design a.1 failed ...``, ``CFD case e.2 stopped ...``, ``print part ...``);
the entry built from the item itself (its status, its log) takes that
warning's words instead of standing beside it, so nothing is counted twice.
The summary counts the same list (:func:`warning_entries`).
"""

from __future__ import annotations

from dataclasses import dataclass

from aerotail.report.blocks import Block, Bullets, Code, Flag, Link, Para, Spans, spans
from aerotail.report.formatting import StudyFiles, items, section
from aerotail.stages.designs import DesignStatus
from aerotail.stages.gears import GearStageStatus
from aerotail.stages.ranking import CdStatus
from cfd_cases.records import CaseState

__all__ = ["WarningEntry", "warning_entries", "warnings_section"]


@dataclass(frozen=True)
class WarningEntry:
    """One line of the warnings section; ``failed`` for a failure, else a warning."""

    spans: Spans
    failed: bool


class _StudyWarnings:
    """The record's warnings, each taken at most once by the item it is about."""

    def __init__(self, lines):
        self.lines = [str(w) for w in lines or []]
        self.taken: set[int] = set()

    def take(self, prefix: str) -> str | None:
        for index, line in enumerate(self.lines):
            if index not in self.taken and line.startswith(prefix):
                self.taken.add(index)
                return line
        return None

    def rest(self) -> list[str]:
        return [line for index, line in enumerate(self.lines) if index not in self.taken]


def _log(files: StudyFiles, log) -> Spans:
    return spans(" — log: ", files.link(log)) if log else ()


def warning_entries(summary: dict, files: StudyFiles) -> list[WarningEntry]:
    """Every warning and failure of the study, once each; missing files last
    (call it after every other section has looked its files up)."""
    study = _StudyWarnings(summary.get("warnings"))
    entries: list[WarningEntry] = []
    for d in items(summary.get("designs")):
        if d.get("status") == DesignStatus.FAILED:
            name = d.get("name", "?")
            said = study.take(f"design {name} failed")
            text = said or f"design {name}: {d.get('error') or 'failed, no reason recorded'}"
            entries.append(WarningEntry(spans(Flag("FAILED", "bad"), " " + text, _log(files, d.get("log"))), True))
    cfd = section(summary, "cfd")
    for kind, key in (("CFD case", "cases"), ("tail case", "tail_cases")):
        for c in items(cfd.get(key)):
            status = c.get("status")
            if status not in (CaseState.FAILED, CaseState.NOT_CONVERGED):
                continue
            design = c.get("design", "?")
            said = study.take(f"{kind} {design} ")
            failed = status == CaseState.FAILED
            text = said or (f"{kind} {design}: " + str(c.get("reason") or (
                "failed, no reason recorded" if failed else "stopped at the iteration cap")))
            flag = Flag("FAILED", "bad") if failed else Flag("not converged", "warn")
            entries.append(WarningEntry(spans(flag, " " + text, _log(files, c.get("log"))), failed))
    for r in items(section(summary, "ranking").get("rows")):
        if r.get("status") == CdStatus.FAILED and not any(
                d.get("name") == r.get("design") and d.get("status") == DesignStatus.FAILED
                for d in items(summary.get("designs"))):
            reason = f": {r['reason']}" if r.get("reason") else ""
            entries.append(WarningEntry((Flag("FAILED", "bad"), f" ranking of {r.get('design', '?')}{reason}"), True))
    gears = section(summary, "gears")
    for line in gears.get("warnings") or [] if gears.get("enabled") else []:
        entries.append(WarningEntry((Flag("gear pair", "warn"), " " + str(line), " (", Link("details", "#gears"),
                                     ")"), False))
    if gears.get("enabled") and gears.get("status") == GearStageStatus.FAILED:
        said = study.take("gear pair:")
        reasons = "; ".join(str(v) for v in gears.get("reasons") or []) or "no reason recorded"
        entries.append(WarningEntry((Flag("FAILED", "bad"), " " + (said or f"gear pair: {reasons}")), True))
    for p in items(section(summary, "prints").get("parts")):
        if p.get("problems"):
            said = study.take(f"print part {p.get('part', '?')}:")
            text = said or f"print part {p.get('part', '?')}: " + "; ".join(map(str, p["problems"]))
            entries.append(WarningEntry((Flag("print", "warn"), " " + text), False))
    entries = [WarningEntry((Flag("warning", "warn"), ": " + line), False) for line in study.rest()] + entries
    # Last: every file looked up while building the other sections is known now.
    for rel in files.missing:
        entries.append(WarningEntry((Flag("missing", "bad"), " file named in the record is absent: ", Code(rel)),
                                    False))
    return entries


def warnings_section(entries: list[WarningEntry]) -> list[Block]:
    """The section's list, or that there is nothing to report."""
    return [Bullets(tuple(e.spans for e in entries))] if entries else [Para(("No warnings.",), "ok")]
