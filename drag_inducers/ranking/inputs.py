"""Reading what the ranking ranks from tables: results and measured-torque
CSV files, and one row per design from several sources.

A results CSV has the columns ``design`` and ``cd`` and, optionally,
``ribs``, ``rim_m``, ``frame_length_m``, ``style``, ``section_diameter_m``,
``frontal_area_m2`` and ``cd_uncertainty`` (in C_d's units, a finite number
>= 0; an empty cell, or no such column, leaves it unknown).  A rig design
(``a.1`` .. ``e.2``) gets its frame from the published frame optimisation
when its frame cells are empty; any other design must give ``ribs``,
``rim_m``, ``frame_length_m`` and ``style``.  An empty ``cd`` cell makes a
row of status ``no_cd``, kept but not ranked.  ``frontal_area_m2``, when
given, is the area the C_d refers to and must be the frame's.

A measured-torque CSV has the columns ``design`` and ``torque_Nm``; given
the designs being ranked, a measurement of any other design is refused.

What is refused, always with the file and line at fault: a C_d that is not
a finite number in ``(0, 10]`` (``geomtools.validate.MAX_CD``), a C_d
uncertainty that is negative, not finite or given without a C_d, a measured
torque that is not a positive finite number; a file that is not text, a
header without ``design`` and ``cd`` (or ``torque_Nm``), unknown or repeated
columns, a row of the wrong length, a repeated design name, a file with no
design rows.

Case folders are read by :mod:`cfd_cases.rank_cases`, which builds on
:func:`design_frame`, :class:`TailCase` and :func:`merge_rows`: rows from
several sources are merged into one per design, matched by name.  A
design's C_d comes from one tunnel case or CSV row at most and its CFD
torque from one tail case at most; the two must be of the same frame and
connection style.  A design with a tail case and no C_d is a row of status
``no_cd`` that only ``tau_cfd`` ranks.

Numbers in a CSV are SI, as the column names say; a cell may also carry its
unit (``3.5cm``, ``24.98mNm``).  Blank lines and lines starting with ``#``
are skipped.  Every error raises :class:`~geomtools.errors.InvalidDesign`
with the field ``"results"`` or ``"measured"`` and a message that starts
with the file and line (or the case folder) at fault.
"""

from __future__ import annotations

import csv
import math
import re
from collections.abc import Collection
from dataclasses import dataclass, replace
from functools import lru_cache
from pathlib import Path

from drag_inducers.design_record import DesignKind
from drag_inducers.frame import FrameDesign
from drag_inducers.layout import ConnectionStyle
from drag_inducers.optimise import optimise_frames
from drag_inducers.ranking.agreement import listing
from drag_inducers.ranking.rows import RankRow, TailTorque
from drag_inducers.rig import PUBLISHED_LIMITS, rig_designs
from geomtools.errors import InvalidDesign
from geomtools.units import UnitError, parse_quantity
from geomtools.validate import require_cd, require_positive

__all__ = [
    "MEASURED_COLUMNS",
    "MEASURED_FIELD",
    "RESULTS_COLUMNS",
    "RESULTS_FIELD",
    "TailCase",
    "design_frame",
    "input_error",
    "merge_rows",
    "read_measured_csv",
    "read_results_csv",
    "rig_frames",
]

#: Fields of the errors raised here (the CLI maps them to its RESULTS and --measured).
RESULTS_FIELD = "results"
MEASURED_FIELD = "measured"

#: Columns of a results CSV: required, then optional.
RESULTS_COLUMNS = ("design", "cd", "ribs", "rim_m", "frame_length_m", "style", "section_diameter_m",
                   "frontal_area_m2", "cd_uncertainty")
_REQUIRED = ("design", "cd")
_FRAME_COLUMNS = ("ribs", "rim_m", "frame_length_m", "style")
MEASURED_COLUMNS = ("design", "torque_Nm")

#: How many unknown names a message lists before it says "and N more".
_SHOWN = 5


def input_error(field: str, where, message: str) -> InvalidDesign:
    """The refusal of an input: ``"<where>: <message>"`` on ``field``."""
    return InvalidDesign(field, f"{where}: {message}")


@lru_cache(maxsize=1)
def _rig_frames() -> tuple[tuple[str, FrameDesign, ConnectionStyle], ...]:
    return tuple((item.name, item.design.frame, item.design.style)
                 for item in rig_designs(optimise_frames(PUBLISHED_LIMITS)))


def rig_frames() -> dict[str, tuple[FrameDesign, ConnectionStyle]]:
    """Rig design name -> (frame, style), from the published frame optimisation."""
    return {name: (frame, style) for name, frame, style in _rig_frames()}


# ---------------------------------------------------------------------------
# CSV files


def _csv_rows(path: Path, field: str, columns: tuple[str, ...], required: tuple[str, ...]):
    """Yield ``(line, {column: text})`` of a CSV whose header names columns.

    Raises for a missing file, a header without the required columns or with
    unknown or repeated ones, and rows of the wrong length.
    """
    if not path.exists():
        raise input_error(field, path, "no such file")
    if not path.is_file():
        raise input_error(field, path, "is not a regular file")
    try:
        text = path.read_text(encoding="utf-8-sig")
    except OSError as exc:
        raise input_error(field, path, f"cannot be read ({exc.strerror or exc})") from exc
    except UnicodeDecodeError as exc:
        raise input_error(field, path, f"is not a text file: byte {exc.start} is not UTF-8 "
                                  f"({exc.object[exc.start:exc.start + 1]!r}); expected a CSV file") from exc
    if "\0" in text:
        raise input_error(field, path, f"is not a text file: it holds a NUL byte at offset {text.index(chr(0))}; "
                                  "expected a CSV file")
    reader = csv.reader(text.splitlines(keepends=True))
    header = None
    header_line = None
    while True:
        try:
            cells = next(reader)
        except StopIteration:
            break
        except csv.Error as exc:
            raise input_error(field, f"{path}:{reader.line_num}", f"not readable as CSV ({exc})") from exc
        line = reader.line_num
        if not cells or not "".join(cells).strip() or cells[0].lstrip().startswith("#"):
            continue
        cells = [c.strip() for c in cells]
        if header is None:
            header, header_line = cells, line
            missing = [c for c in required if c not in header]
            if missing:
                raise input_error(field, f"{path}:{line}",
                             f"the header lacks the required column(s) {', '.join(missing)} "
                             f"(found {', '.join(header)})")
            repeated = sorted({c for c in header if header.count(c) > 1})
            if repeated:
                raise input_error(field, f"{path}:{line}", f"column(s) {', '.join(repeated)} appear twice")
            unknown = [c for c in header if c not in columns]
            if unknown:
                raise input_error(field, f"{path}:{line}",
                             f"unknown column(s) {', '.join(repr(c) for c in unknown)}; "
                             f"the columns are {', '.join(columns)}")
            continue
        if len(cells) != len(header):
            raise input_error(field, f"{path}:{line}",
                         f"{len(cells)} cells, but the header (line {header_line}) names {len(header)} columns")
        yield line, dict(zip(header, cells))
    if header is None:
        raise input_error(field, path, f"empty: expected a header with the columns {', '.join(required)}")


#: A bare decimal number, as ``geomtools.units.parse_quantity`` reads one.
_BARE_NUMBER = re.compile(r"[+-]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?")

#: SI units of the CSV columns: a bare number in them is its own SI value.
_SI_UNITS = frozenset({"", "m", "m2", "Nm"})


def _quantity(field: str, where: str, column: str, text: str, kind: str, unit: str) -> float:
    """A CSV cell as an SI value: a bare number (read directly, which gives
    the very float ``parse_quantity`` would, at a fraction of its cost) or a
    number with its unit."""
    if unit in _SI_UNITS and _BARE_NUMBER.fullmatch(text):
        value = float(text)
        if math.isfinite(value):
            return value
    try:
        return parse_quantity(text, kind, unit)
    except UnitError as exc:
        raise input_error(field, where, f"{column} {text!r}: {exc}") from exc


def _unique(rows, field: str) -> list:
    """The items of ``(line, where, name, item)`` rows; a repeated name is an error."""
    seen = {}
    items = []
    for line, where, name, item in rows:
        if name in seen:
            raise input_error(field, where, f"design {name} appears twice (first at line {seen[name]})")
        seen[name] = line
        items.append(item)
    return items


def _csv_frame(path: Path, line: int, name: str, cells: dict) -> tuple[FrameDesign, ConnectionStyle]:
    where = f"{path}:{line}"
    given = [c for c in (*_FRAME_COLUMNS, "section_diameter_m") if cells.get(c, "")]
    if not given:
        frames = rig_frames()
        if name not in frames:
            raise input_error(RESULTS_FIELD, where,
                         f"design {name!r} is not a rig design ({', '.join(frames)}), so the row must "
                         f"give {', '.join(_FRAME_COLUMNS)}")
        return frames[name]
    missing = [c for c in _FRAME_COLUMNS if not cells.get(c, "")]
    if missing:
        raise input_error(RESULTS_FIELD, where,
                     f"design {name}: gives {', '.join(given)} but not {', '.join(missing)}; a frame "
                     f"needs all of {', '.join(_FRAME_COLUMNS)}")
    try:
        ribs = int(cells["ribs"])
    except ValueError:
        raise input_error(RESULTS_FIELD, where, f"ribs {cells['ribs']!r} is not a whole number") from None
    rim = _quantity(RESULTS_FIELD, where, "rim_m", cells["rim_m"], "length", "m")
    length = _quantity(RESULTS_FIELD, where, "frame_length_m", cells["frame_length_m"], "length", "m")
    extra = {}
    if cells.get("section_diameter_m", ""):
        extra["section_diameter_m"] = _quantity(RESULTS_FIELD, where, "section_diameter_m",
                                                cells["section_diameter_m"], "length", "m")
    try:
        return FrameDesign(ribs, rim, length, **extra), ConnectionStyle.parse(cells["style"])
    except InvalidDesign as exc:
        raise input_error(RESULTS_FIELD, where, f"design {name}: {exc}") from exc


def _checked(field: str, where: str, name: str, check, value: float, *args) -> float:
    """``check(field, value, *args)`` (a ``geomtools.validate`` check), its
    refusal naming the file, the line and the design."""
    try:
        return check(field, value, *args)
    except InvalidDesign as exc:
        raise input_error(field, where, f"design {name}: {exc}") from exc


def _named_rows(path: Path, field: str, columns: tuple[str, ...], required: tuple[str, ...]):
    """Yield ``(line, where, name, cells)`` of a CSV of designs; an empty name is an error."""
    for line, cells in _csv_rows(path, field, columns, required):
        where = f"{path}:{line}"
        if not cells["design"]:
            raise input_error(field, where, "empty design name")
        yield line, where, cells["design"], cells


def read_results_csv(path) -> list[RankRow]:
    """Rows of a results CSV (see the module notes), in file order, ``cd_source`` ``"csv"``."""
    path = Path(path)

    def rows():
        for line, where, name, cells in _named_rows(path, RESULTS_FIELD, RESULTS_COLUMNS, _REQUIRED):
            frame, style = _csv_frame(path, line, name, cells)
            cd = None
            if cells["cd"]:
                cd = _checked(RESULTS_FIELD, where, name, require_cd,
                              _quantity(RESULTS_FIELD, where, "cd", cells["cd"], "dimensionless", ""),
                              f"cd {cells['cd']!r}")
            area = None
            if cells.get("frontal_area_m2", ""):
                area = _quantity(RESULTS_FIELD, where, "frontal_area_m2", cells["frontal_area_m2"], "area", "m2")
            spread = None
            if cells.get("cd_uncertainty", ""):
                spread = _quantity(RESULTS_FIELD, where, "cd_uncertainty", cells["cd_uncertainty"],
                                   "dimensionless", "")
            try:
                row = RankRow(design=name, frame=frame, style=style, cd=cd, cd_source="csv",
                              status="ok" if cd is not None else "no_cd", reference_area_m2=area,
                              reason=None if cd is not None else "no C_d in the table", origin=where,
                              cd_uncertainty=spread, cd_uncertainty_source=None if spread is None else "csv")
            except InvalidDesign as exc:
                raise input_error(RESULTS_FIELD, where, str(exc)) from exc
            yield line, where, name, row

    found = _unique(rows(), RESULTS_FIELD)
    if not found:
        raise input_error(RESULTS_FIELD, path, "no design rows under the header")
    return found


def read_measured_csv(path, designs: Collection[str] | None = None) -> dict[str, float]:
    """Design name -> measured torque of all DIs, N m, from a ``design, torque_Nm`` CSV.

    Parameters
    ----------
    path : path-like
    designs : collection of str, optional
        The designs being ranked; a measurement of any other is refused (a
        misspelt name would otherwise drop out of the comparison unseen).

    Raises
    ------
    InvalidDesign
        Field ``"measured"``, naming the file and line (module notes).
    """
    path = Path(path)
    known = None if designs is None else set(designs)

    def rows():
        for line, where, name, cells in _named_rows(path, MEASURED_FIELD, MEASURED_COLUMNS, MEASURED_COLUMNS):
            if known is not None and name not in known:
                raise input_error(MEASURED_FIELD, where,
                             f"design {name!r} is not among the {len(known):,} designs being ranked "
                             f"({listing(map(repr, sorted(known)), _SHOWN)}); a measurement must name one of them")
            if not cells["torque_Nm"]:
                raise input_error(MEASURED_FIELD, where, f"design {name}: empty torque_Nm")
            torque = _checked(MEASURED_FIELD, where, name, require_positive,
                              _quantity(MEASURED_FIELD, where, "torque_Nm", cells["torque_Nm"], "torque", "Nm"),
                              f"torque_Nm {cells['torque_Nm']!r}", "N m")
            yield line, where, name, (name, torque)

    found = dict(_unique(rows(), MEASURED_FIELD))
    if not found:
        raise input_error(MEASURED_FIELD, path, "no design rows under the header")
    return found



# ---------------------------------------------------------------------------
# Design records and merged rows


def design_frame(case: Path, name: str, design: dict | None,
                 command: str = "aerotail cfd case --design") -> tuple[FrameDesign, ConnectionStyle]:
    """The frame and connection style of the T-frame design record a case
    folder ``case`` of case ``name`` holds; refused, naming the case, without one."""
    if not isinstance(design, dict):
        raise input_error(RESULTS_FIELD, case,
                     f"case {name} has no design record in case.json (written from an STL, not with "
                     f"'{command}'), so its frame and connection style are unknown")
    if design.get("kind") != DesignKind.T_FRAME:
        what = design.get("inputs", {}).get("shape") if isinstance(design.get("inputs"), dict) else None
        raise input_error(RESULTS_FIELD, case,
                     f"case {name} was made from a {design.get('kind', 'design of unknown kind')}"
                     + (f" ({what})" if what else "") + ", not a T-frame DI; the torque models need a T frame")
    try:
        frame_record = design["inputs"]["frame"]
        frame = FrameDesign(frame_record["n_ribs"], frame_record["rim_m"], frame_record["frame_length_m"],
                            frame_record["section_diameter_m"])
        style = ConnectionStyle.parse(design["inputs"]["style"])
    except (KeyError, TypeError) as exc:
        raise input_error(RESULTS_FIELD, case, f"case {name}: the design record lacks {exc}") from exc
    except InvalidDesign as exc:
        raise input_error(RESULTS_FIELD, case, f"case {name}: the design record's frame is invalid: {exc}") from exc
    return frame, style



@dataclass(frozen=True)
class TailCase:
    """A tail case as the ranking reads it: the design's name, frame and
    connection style (from the case's design record) and its CFD torque."""

    name: str
    frame: FrameDesign
    style: ConnectionStyle
    tail: TailTorque

    @property
    def origin(self) -> str:
        return self.tail.origin



def _same_frame(a: FrameDesign, b: FrameDesign) -> bool:
    """Two frames are the same design (lengths equal to a part in 10^9, as a
    JSON round trip of one frame keeps them)."""
    if a.n_ribs != b.n_ribs:
        return False
    return all(math.isclose(x, y, rel_tol=1e-9, abs_tol=0.0)
               for x, y in ((a.rim_m, b.rim_m), (a.frame_length_m, b.frame_length_m),
                            (a.section_diameter_m, b.section_diameter_m)))


def merge_rows(rows: list[RankRow], tails: list[TailCase]) -> list[RankRow]:
    """One row per design: each C_d row with its design's tail case, then a
    row of status ``no_cd`` for each tail case without a C_d row."""
    by_name: dict[str, RankRow] = {}
    for row in rows:
        first = by_name.get(row.design)
        if first is not None:
            if first.cd_source != "csv" and row.cd_source != "csv":
                raise input_error(RESULTS_FIELD, row.origin, f"case name {row.design} is also the name of {first.origin}")
            raise input_error(RESULTS_FIELD, row.origin, f"design {row.design} has a C_d here and at {first.origin}; "
                                                    "give each design's C_d once")
        by_name[row.design] = row
    tail_of: dict[str, TailCase] = {}
    for item in tails:
        if item.name in tail_of:
            raise input_error(RESULTS_FIELD, item.origin,
                         f"tail case {item.name} is also the name of the tail case {tail_of[item.name].origin}; "
                         "a design has one tail case")
        tail_of[item.name] = item
        row = by_name.get(item.name)
        if row is not None and not (_same_frame(row.frame, item.frame) and row.style is item.style):
            raise input_error(RESULTS_FIELD, item.origin,
                         f"tail case {item.name} is of another design than the C_d of {item.name} "
                         f"({row.origin}): its frame is n = {item.frame.n_ribs}, rim "
                         f"{item.frame.rim_m * 1e3:.4g} mm, style {int(item.style)}, the C_d's n = "
                         f"{row.frame.n_ribs}, rim {row.frame.rim_m * 1e3:.4g} mm, style {int(row.style)}")
    out = [row if row.design not in tail_of else replace(row, tail=tail_of[row.design].tail)
           for row in by_name.values()]
    for name, item in tail_of.items():
        if name not in by_name:
            out.append(RankRow(design=name, frame=item.frame, style=item.style, cd=None, cd_source="none",
                               status="no_cd", reason="no C_d given: a tail case only", origin=item.origin,
                               tail=item.tail))
    return out

