"""What every section of the report shares: the record's files, numbers in
their units, status words and key-value tables.

Values come from the study's summary record, which is SI; each function
returns the text (or spans) a table cell or a sentence shows.
"""

from __future__ import annotations

import math
import os
from pathlib import Path

from aerotail.report.blocks import Code, Flag, Link, MissingPicture, Picture, Span, Spans, Tone, spans
from aerotail.stages.designs import DesignStatus
from aerotail.stages.ranking import CdStatus
from geomtools.units import to_unit
from cfd_cases.records import CaseState

__all__ = [
    "SKIPPED", "StudyFiles", "case_cell", "count", "degrees_range", "duration", "hours_minutes",
    "is_number", "items", "plural", "num", "percent", "quantity", "reason_and_log", "row_tone", "scalar",
    "section", "status_flag", "unit_suffix", "yes_no",
]

#: How a unit the conversions spell (``geomtools.units``) is written for a reader.
_UNIT_TEXT = {"mNm": "mN m", "cm2": "cm²", "cm3": "cm³", "deg": "°", "m2": "m²", "m3": "m³"}

#: File signatures of the pictures the page can embed.
_PICTURE_TYPES = ((b"\x89PNG\r\n\x1a\n", "image/png"), (b"GIF87a", "image/gif"), (b"GIF89a", "image/gif"))

# Raw status word of the study's records that the report compares (a string
# in the records, not yet an enum of the study).

#: The status of a CFD case entry the study did not run.
SKIPPED = "skipped"


# --------------------------------------------------------------------------- files


class StudyFiles:
    """Resolves the record's relative paths; remembers the ones that are absent."""

    def __init__(self, root: Path):
        self.root = root
        self.missing: list[str] = []

    def _found(self, rel) -> Path | None:
        if not isinstance(rel, str) or not rel:
            return None
        path = self.root / rel
        if path.is_file():
            return path
        if rel not in self.missing:
            self.missing.append(rel)
        return None

    def _href(self, path: Path) -> str:
        return Path(os.path.relpath(path, self.root)).as_posix()

    def link(self, rel, label: str | None = None) -> Spans:
        """A link to ``rel``, or its name marked missing, or a dash if none is given."""
        if not isinstance(rel, str) or not rel:
            return ("–",)
        path = self._found(rel)
        if path is None:
            return (Code(label or rel), " ", Flag("missing", "bad"))
        return (Link(label or rel, self._href(path)),)

    def link_if_present(self, rel, label: str, fallback: str) -> Spans:
        """A link to ``rel`` when it exists, else ``fallback`` as code: for
        files the record does not name itself (a folder's ``design.json``)."""
        path = self.root / rel
        return (Link(label, self._href(path)),) if path.is_file() else (Code(fallback),)

    def picture(self, rel, caption: str) -> Picture | MissingPicture:
        if not isinstance(rel, str) or not rel:
            return MissingPicture(caption, "", "no picture in the record")
        path = self._found(rel)
        if path is None:
            return MissingPicture(caption, rel, "file missing")
        data = path.read_bytes()
        for signature, mime in _PICTURE_TYPES:
            if data.startswith(signature):
                return Picture(caption, self._href(path), mime, data)
        return MissingPicture(caption, rel, "not a PNG or GIF file")


def case_cell(files: StudyFiles, case) -> Spans:
    """A case folder linked to its ``case.json`` when that exists; a dash without a folder."""
    return files.link_if_present(f"{case}/case.json", str(case), str(case)) if case else ("–",)


def reason_and_log(files: StudyFiles, reason: str | None, log) -> Spans:
    """``reason — log: <link>``, or either part alone, or ``none``."""
    detail: list[Span | Spans] = [] if reason is None else [reason]
    if log:
        detail += [" — log: " if detail else "log: ", files.link(log)]
    return spans(*detail) or ("none",)


# --------------------------------------------------------------------------- numbers


def is_number(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def num(value, unit: str | None = None, decimals: int = 2) -> str:
    """An SI value in ``unit`` with fixed ``decimals``; ``–`` when absent."""
    if value is None:
        return "–"
    if not is_number(value):
        return str(value)
    if not math.isfinite(value):
        return str(value)
    shown = to_unit(value, unit) if unit else float(value)
    text = f"{shown:,.{decimals}f}"
    return text[1:] if text.startswith("-") and float(text.replace(",", "")) == 0 else text


def unit_suffix(unit: str) -> str:
    """The unit after a number as a reader writes it: ``" mN m"``, ``"°"``."""
    text = _UNIT_TEXT.get(unit, unit)
    return text if text == "°" else " " + text


def quantity(value, unit: str, decimals: int = 2) -> str:
    """``num`` followed by the unit."""
    if not is_number(value) or not math.isfinite(value):
        return num(value)
    return num(value, unit, decimals) + unit_suffix(unit)


def percent(fraction) -> str:
    if not is_number(fraction) or not math.isfinite(fraction):
        return num(fraction)
    return f"{fraction * 100:+.1f} %"


def plural(n: int, word: str, words: str | None = None) -> str:
    """``1 warning``, ``2 warnings``: the count and its noun in the right number."""
    return f"{n:,d} {word if n == 1 else (words or word + 's')}"


def count(value) -> str:
    return f"{value:,d}" if isinstance(value, int) and not isinstance(value, bool) else num(value, decimals=0)


def hours_minutes(seconds) -> str:
    """``h:mm`` of a duration in seconds, to the nearest minute."""
    if not is_number(seconds) or not math.isfinite(seconds):
        return num(seconds)
    minutes = round(seconds / 60.0)
    return f"{minutes // 60}:{minutes % 60:02d}"


def duration(seconds) -> str:
    if not is_number(seconds) or not math.isfinite(seconds):
        return num(seconds)
    if seconds < 60:
        return f"{seconds:.1f} s"
    if seconds < 3600:
        minutes, rest = divmod(round(seconds), 60)
        return f"{minutes} min {rest:02d} s"
    minutes = round(seconds / 60.0)
    return f"{minutes // 60} h {minutes % 60:02d} min"


def degrees_range(pair) -> str:
    """``a° to b° (span c°)`` of an angle pair in radians."""
    if not isinstance(pair, (list, tuple)) or len(pair) != 2 or not all(is_number(v) for v in pair):
        return "–" if pair is None else str(pair)
    a, b = (math.degrees(v) for v in pair)
    return f"{a:.1f}° to {b:.1f}° (span {b - a:.1f}°)"


def yes_no(value, bad_when_false: Tone = "bad") -> Span:
    if value is None:
        return "–"
    return Flag("yes", "ok") if value else Flag("no", bad_when_false)


def scalar(value) -> str:
    """A plain value as the study file would spell it."""
    if isinstance(value, str):
        return value
    if isinstance(value, bool):
        return "true" if value else "false"
    if value is None:
        return "none"
    if isinstance(value, float):
        return format(value, ".10g")
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(scalar(v) for v in value) + "]"
    return str(value)


# --------------------------------------------------------------------------- record


def section(summary: dict, key: str):
    """``summary[key]`` if it is a dict, else ``{}``: an absent section reads as empty."""
    value = summary.get(key)
    return value if isinstance(value, dict) else {}


def items(value) -> list:
    """The dicts of a record list; anything else reads as an empty list."""
    return [v for v in value if isinstance(v, dict)] if isinstance(value, list) else []


# --------------------------------------------------------------------------- status


def status_flag(status) -> Span:
    """A status word flagged in its tone; ``failed`` reads ``FAILED``."""
    tones = {DesignStatus.BUILT: "ok", DesignStatus.CURRENT: "ok", CaseState.CONVERGED: "ok", CdStatus.OK: "ok",
             CaseState.NOT_CONVERGED: "warn", SKIPPED: "muted", DesignStatus.FAILED: "bad"}
    if status is None:
        return "–"
    text = str(status).replace("_", " ")
    tone = tones.get(str(status), "warn")
    return Flag("FAILED" if status == DesignStatus.FAILED else text, tone)


def row_tone(status) -> Tone | None:
    """The tone of a table row whose item has ``status``."""
    return {DesignStatus.FAILED: "bad", CaseState.NOT_CONVERGED: "warn", SKIPPED: "muted"}.get(status)
