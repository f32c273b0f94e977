"""The blocks a report is made of, and the list of its sections."""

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
    ("search", "Design search"),
    ("gears", "Gear pair"),
    ("prints", "Slicer figures"),
    ("warnings", "Warnings"),
    ("timing", "Timing"),
    ("inputs", "Study inputs"),
)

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


#: What a table cell shows when it has no value; every column that shows it
#: says why in a note under the table (:attr:`Table.dashes`).
DASH = "–"


@dataclass(frozen=True)
class Table:
    """A table; ``dashes`` says, per column title, why a cell of that column
    shows :data:`DASH`, and ``notes`` are sentences under the table."""

    header: tuple[str, ...]
    rows: tuple[Row, ...]
    dashes: tuple[tuple[str, str], ...] = ()
    notes: tuple[Spans, ...] = ()

    def dash_columns(self) -> list[str]:
        """The titles of the columns that show a dash somewhere, in table order."""
        return [title for index, title in enumerate(self.header)
                if any(index < len(r.cells) and r.cells[index] == (DASH,) for r in self.rows)]

    def footnotes(self) -> tuple[Spans, ...]:
        """The lines under the table: why each column with a dash has one, then the notes.

        A column with a dash and no reason given is named as such, so that a
        missing reason shows in the report (and fails its tests) rather than
        leaving a bare dash.
        """
        why = dict(self.dashes)
        lines = [(f"{DASH} under “{title}”: {why.get(title, 'no value recorded')}.",)
                 for title in self.dash_columns()]
        return tuple(lines) + self.notes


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


def spans(*parts: Span | Spans) -> Spans:
    """The spans of ``parts``, each a span or a tuple of them, in one flat tuple."""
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


def row(*cells: Span | Spans, tone: Tone | None = None) -> Row:
    """A table row, each cell a span or a tuple of them."""
    return Row(tuple(spans(cell) for cell in cells), tone)
