"""The blocks a report is made of, and the constants both renderers share."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Literal
from urllib.parse import quote

#: Anchor and title of each section, in the order the report shows them.
SECTIONS = (
    ("summary", "Summary"),
    ("frames", "Frame optimisation"),
    ("designs", "Designs"),
    ("cfd", "CFD"),
    ("ranking", "Ranking"),
    ("comparison", "Comparison with the published ranking"),
    ("gears", "Gear pair"),
    ("prints", "Slicer figures"),
    ("warnings", "Warnings"),
    ("timing", "Timing"),
    ("inputs", "Study inputs"),
)

#: How a unit the conversions spell (``aerotail.units``) is written for a reader.
_UNIT_TEXT = {"mNm": "mN m", "cm2": "cm²", "cm3": "cm³", "deg": "°", "m2": "m²", "m3": "m³"}

#: Key suffix of an SI record field -> the unit to show it in (compound suffixes first).
_SI_SUFFIXES = (
    ("_rad_per_s", "rad/s"),
    ("_per_rad", "1/rad"),
    ("_m_per_s", "m/s"),
    ("_kg_per_m3", "kg/m3"),
    ("_m2", "cm2"),
    ("_m3", "cm3"),
    ("_Nm", "mNm"),
    ("_rad", "deg"),
    ("_kg", "g"),
    ("_m", "mm"),
    ("_s", "s"),
)

#: Key suffix of a field already in a non-SI unit -> that unit, shown unconverted.
_NAMED_SUFFIXES = (("_deg", "deg"), ("_mm", "mm"), ("_g", "g"), ("_pct", "%"))

#: File signatures of the pictures the page can embed.
_PICTURE_TYPES = ((b"\x89PNG\r\n\x1a\n", "image/png"), (b"GIF87a", "image/gif"), (b"GIF89a", "image/gif"))

Tone = Literal["ok", "warn", "bad", "muted"]


# --------------------------------------------------------------------------- blocks


@dataclass(frozen=True)
class Link:
    """A link to a file that exists; ``href`` is relative to the study folder, posix."""

    label: str
    href: str


@dataclass(frozen=True)
class Flag:
    """A status word that must stand out (FAILED, infeasible, best)."""

    text: str
    tone: Tone


@dataclass(frozen=True)
class Code:
    """Literal text: a key, a file name, a path."""

    text: str


Span = str | Link | Flag | Code
Spans = tuple[Span, ...]


@dataclass(frozen=True)
class Heading:
    level: int
    text: str
    anchor: str | None = None


@dataclass(frozen=True)
class Para:
    spans: Spans
    tone: Tone | None = None


@dataclass(frozen=True)
class Bullets:
    items: tuple[Spans, ...]


@dataclass(frozen=True)
class Row:
    cells: tuple[Spans, ...]
    tone: Tone | None = None


@dataclass(frozen=True)
class Table:
    header: tuple[str, ...]
    rows: tuple[Row, ...]


@dataclass(frozen=True)
class Picture:
    """A picture file that exists and is a PNG or GIF."""

    caption: str
    href: str
    mime: str
    data: bytes


@dataclass(frozen=True)
class MissingPicture:
    caption: str
    path: str
    why: str


@dataclass(frozen=True)
class Gallery:
    pictures: tuple[Picture | MissingPicture, ...]


Block = Heading | Para | Bullets | Table | Gallery


def _spans(*parts: Span | Spans) -> Spans:
    out: list[Span] = []
    for part in parts:
        out.extend(part if isinstance(part, tuple) else (part,))
    return tuple(out)


def write_spans(spans: Spans, link: Callable[[str, str], str], flag: Callable[["Flag"], str],
                code: Callable[[str], str], text: Callable[[str], str]) -> str:
    """``spans`` in one output format, each span written by the function for its kind.

    ``link(label, href)`` gets the href as the page uses it: a section anchor
    (``#gears``) as it is, a file path percent-encoded.
    """
    out = []
    for span in spans:
        if isinstance(span, Link):
            out.append(link(span.label, span.href if span.href.startswith("#") else quote(span.href)))
        elif isinstance(span, Flag):
            out.append(flag(span))
        elif isinstance(span, Code):
            out.append(code(span.text))
        else:
            out.append(text(span))
    return "".join(out)


def _row(*cells: Span | Spans, tone: Tone | None = None) -> Row:
    return Row(tuple(_spans(cell) for cell in cells), tone)


