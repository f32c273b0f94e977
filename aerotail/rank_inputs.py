"""Reading what the ranking stage ranks: CFD results or a table of C_d values.

``RESULTS`` is one of

* a CFD case folder (it holds ``case.json``), or a folder whose direct
  sub-folders are case folders.  Each case's C_d and status come from
  :func:`cfd_cases.results.case_result`, and so its C_d uncertainty (a
  mesh study's GCI or the preset's band); its frame and connection style from
  the design record that ``aerotail cfd case --design`` stores under the
  top-level ``"design"`` key of ``case.json``; its name is the case name.
  Failed and unfinished cases keep their status and are not ranked.
* a CSV file with the columns ``design`` and ``cd`` and, optionally,
  ``ribs``, ``rim_m``, ``frame_length_m``, ``style``, ``section_diameter_m``,
  ``frontal_area_m2`` and ``cd_uncertainty`` (in C_d's units, a finite
  number >= 0; an empty cell, or no such column, leaves it unknown).  A
  rig design (``a.1`` .. ``e.2``) gets its
  frame from the published frame optimisation when its frame cells are
  empty; any other design must give ``ribs``, ``rim_m``, ``frame_length_m``
  and ``style``.  An empty ``cd`` cell makes a row of status ``no_cd``, kept
  but not ranked.  ``frontal_area_m2``, when given, is the area the C_d
  refers to and must be the frame's.

A measured-torque CSV has the columns ``design`` and ``torque_Nm``; given
the designs being ranked, a measurement of any other design is refused.

What is refused, always with the file (and line) at fault:

* a C_d that is not a finite number in ``(0, 10]``
  (``geomtools.validate.MAX_CD``), a C_d uncertainty that is negative, not
  finite or given without a C_d, and a measured torque that is not a
  positive finite number;
* a file that is not text, a header without ``design`` and ``cd`` (or
  ``torque_Nm``), unknown or repeated columns, a row of the wrong length, a
  repeated design name, a file with no design rows;
* in a case folder, a ``case.json`` or ``status.json`` that is not a JSON
  object of the expected fields and types (a truncated file, a list, a
  missing key, a case state that is none of
  :class:`cfd_cases.records.CaseState`), and force files that give no C_d
  for a finished case.  These records are read and checked by
  ``cfd_cases.records``; this module only puts its refusals in the words
  the ranking has always used (:data:`_RECORD_WORDS`).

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
from functools import lru_cache
from pathlib import Path

from aerotail.units import UnitError, parse_quantity
from cfd_cases.records import CaseRecord, CaseStatus
from cfd_cases.results import case_result
from drag_inducers.agreement import listing
from drag_inducers.design_record import DesignKind
from drag_inducers.frame import FrameDesign
from drag_inducers.layout import ConnectionStyle
from drag_inducers.optimise import optimise_frames
from drag_inducers.rank_rows import RankRow
from drag_inducers.rig import PUBLISHED_LIMITS, rig_designs
from geomtools.errors import AerotailError, InvalidDesign
from geomtools.records import read_json
from geomtools.validate import require_cd, require_positive

__all__ = [
    "MEASURED_COLUMNS",
    "MEASURED_FIELD",
    "RESULTS_COLUMNS",
    "RESULTS_FIELD",
    "read_case",
    "read_cfd_results",
    "read_measured_csv",
    "read_results",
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


def _error(field: str, where, message: str) -> InvalidDesign:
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
        raise _error(field, path, "no such file")
    if not path.is_file():
        raise _error(field, path, "is not a regular file")
    try:
        text = path.read_text(encoding="utf-8-sig")
    except OSError as exc:
        raise _error(field, path, f"cannot be read ({exc.strerror or exc})") from exc
    except UnicodeDecodeError as exc:
        raise _error(field, path, f"is not a text file: byte {exc.start} is not UTF-8 "
                                  f"({exc.object[exc.start:exc.start + 1]!r}); expected a CSV file") from exc
    if "\0" in text:
        raise _error(field, path, f"is not a text file: it holds a NUL byte at offset {text.index(chr(0))}; "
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
            raise _error(field, f"{path}:{reader.line_num}", f"not readable as CSV ({exc})") from exc
        line = reader.line_num
        if not cells or not "".join(cells).strip() or cells[0].lstrip().startswith("#"):
            continue
        cells = [c.strip() for c in cells]
        if header is None:
            header, header_line = cells, line
            missing = [c for c in required if c not in header]
            if missing:
                raise _error(field, f"{path}:{line}",
                             f"the header lacks the required column(s) {', '.join(missing)} "
                             f"(found {', '.join(header)})")
            repeated = sorted({c for c in header if header.count(c) > 1})
            if repeated:
                raise _error(field, f"{path}:{line}", f"column(s) {', '.join(repeated)} appear twice")
            unknown = [c for c in header if c not in columns]
            if unknown:
                raise _error(field, f"{path}:{line}",
                             f"unknown column(s) {', '.join(repr(c) for c in unknown)}; "
                             f"the columns are {', '.join(columns)}")
            continue
        if len(cells) != len(header):
            raise _error(field, f"{path}:{line}",
                         f"{len(cells)} cells, but the header (line {header_line}) names {len(header)} columns")
        yield line, dict(zip(header, cells))
    if header is None:
        raise _error(field, path, f"empty: expected a header with the columns {', '.join(required)}")


#: A bare decimal number, as ``aerotail.units.parse_quantity`` reads one.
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
        raise _error(field, where, f"{column} {text!r}: {exc}") from exc


def _unique(rows, field: str) -> list:
    """The items of ``(line, where, name, item)`` rows; a repeated name is an error."""
    seen = {}
    items = []
    for line, where, name, item in rows:
        if name in seen:
            raise _error(field, where, f"design {name} appears twice (first at line {seen[name]})")
        seen[name] = line
        items.append(item)
    return items


def _csv_frame(path: Path, line: int, name: str, cells: dict) -> tuple[FrameDesign, ConnectionStyle]:
    where = f"{path}:{line}"
    given = [c for c in (*_FRAME_COLUMNS, "section_diameter_m") if cells.get(c, "")]
    if not given:
        frames = rig_frames()
        if name not in frames:
            raise _error(RESULTS_FIELD, where,
                         f"design {name!r} is not a rig design ({', '.join(frames)}), so the row must "
                         f"give {', '.join(_FRAME_COLUMNS)}")
        return frames[name]
    missing = [c for c in _FRAME_COLUMNS if not cells.get(c, "")]
    if missing:
        raise _error(RESULTS_FIELD, where,
                     f"design {name}: gives {', '.join(given)} but not {', '.join(missing)}; a frame "
                     f"needs all of {', '.join(_FRAME_COLUMNS)}")
    try:
        ribs = int(cells["ribs"])
    except ValueError:
        raise _error(RESULTS_FIELD, where, f"ribs {cells['ribs']!r} is not a whole number") from None
    rim = _quantity(RESULTS_FIELD, where, "rim_m", cells["rim_m"], "length", "m")
    length = _quantity(RESULTS_FIELD, where, "frame_length_m", cells["frame_length_m"], "length", "m")
    extra = {}
    if cells.get("section_diameter_m", ""):
        extra["section_diameter_m"] = _quantity(RESULTS_FIELD, where, "section_diameter_m",
                                                cells["section_diameter_m"], "length", "m")
    try:
        return FrameDesign(ribs, rim, length, **extra), ConnectionStyle.parse(cells["style"])
    except InvalidDesign as exc:
        raise _error(RESULTS_FIELD, where, f"design {name}: {exc}") from exc


def _checked(field: str, where: str, name: str, check, value: float, *args) -> float:
    """``check(field, value, *args)`` (a ``geomtools.validate`` check), its
    refusal naming the file, the line and the design."""
    try:
        return check(field, value, *args)
    except InvalidDesign as exc:
        raise _error(field, where, f"design {name}: {exc}") from exc


def _named_rows(path: Path, field: str, columns: tuple[str, ...], required: tuple[str, ...]):
    """Yield ``(line, where, name, cells)`` of a CSV of designs; an empty name is an error."""
    for line, cells in _csv_rows(path, field, columns, required):
        where = f"{path}:{line}"
        if not cells["design"]:
            raise _error(field, where, "empty design name")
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
                raise _error(RESULTS_FIELD, where, str(exc)) from exc
            yield line, where, name, row

    found = _unique(rows(), RESULTS_FIELD)
    if not found:
        raise _error(RESULTS_FIELD, path, "no design rows under the header")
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
                raise _error(MEASURED_FIELD, where,
                             f"design {name!r} is not among the {len(known):,} designs being ranked "
                             f"({listing(map(repr, sorted(known)), _SHOWN)}); a measurement must name one of them")
            if not cells["torque_Nm"]:
                raise _error(MEASURED_FIELD, where, f"design {name}: empty torque_Nm")
            torque = _checked(MEASURED_FIELD, where, name, require_positive,
                              _quantity(MEASURED_FIELD, where, "torque_Nm", cells["torque_Nm"], "torque", "Nm"),
                              f"torque_Nm {cells['torque_Nm']!r}", "N m")
            yield line, where, name, (name, torque)

    found = dict(_unique(rows(), MEASURED_FIELD))
    if not found:
        raise _error(MEASURED_FIELD, path, "no design rows under the header")
    return found


# ---------------------------------------------------------------------------
# CFD case folders


def _design_frame(case: Path, name: str, design: dict | None) -> tuple[FrameDesign, ConnectionStyle]:
    if not isinstance(design, dict):
        raise _error(RESULTS_FIELD, case,
                     f"case {name} has no design record in case.json (written from an STL, not with "
                     "'aerotail cfd case --design'), so its frame and connection style are unknown")
    if design.get("kind") != DesignKind.T_FRAME:
        what = design.get("inputs", {}).get("shape") if isinstance(design.get("inputs"), dict) else None
        raise _error(RESULTS_FIELD, case,
                     f"case {name} was made from a {design.get('kind', 'design of unknown kind')}"
                     + (f" ({what})" if what else "") + ", not a T-frame DI; the torque models need a T frame")
    try:
        frame_record = design["inputs"]["frame"]
        frame = FrameDesign(frame_record["n_ribs"], frame_record["rim_m"], frame_record["frame_length_m"],
                            frame_record["section_diameter_m"])
        style = ConnectionStyle.parse(design["inputs"]["style"])
    except (KeyError, TypeError) as exc:
        raise _error(RESULTS_FIELD, case, f"case {name}: the design record lacks {exc}") from exc
    except InvalidDesign as exc:
        raise _error(RESULTS_FIELD, case, f"case {name}: the design record's frame is invalid: {exc}") from exc
    return frame, style


#: Translations of the shared case-record reader's refusals
#: (``cfd_cases.records``, built on ``geomtools.records.Fields``) into the
#: words ``aerotail rank`` has always used, which its tests and users quote:
#: ``(pattern of the reason, replacement)``, the first match applies.
_RECORD_WORDS = (
    (re.compile(r"^is not valid JSON \((?P<msg>.*): line (?P<line>\d+) column (?P<col>\d+).*$"),
     r"the {what} is not valid JSON (\g<msg>, column \g<col>)"),
    (re.compile(r"^is not a text file (?P<why>\(.*?\)).*$"), r"the {what} is not text \g<why>"),
    (re.compile(r"^is a folder.*$"), r"the {what} is not a regular file (it is a folder)"),
    (re.compile(r"^the file holds (?P<type>.+?) where an object is expected.*$"),
     r"the {what} holds \g<type>, not a JSON object"),
    (re.compile(r"^has no '(?P<key>[^']+)'$"), r"no \g<key>; not a record 'aerotail cfd' wrote"),
    (re.compile(r"^'(?P<key>[^']+)' must be (?P<expected>.+), got (?P<value>.+)$"),
     r"\g<key> is \g<value>, expected \g<expected>"),
    (re.compile(r"^'(?P<key>[^']+)': (?P<key2>\w+) must be (?P<expected>.+), got (?P<value>.+)$"),
     r"\g<key>.\g<key2> is \g<value>, expected \g<expected>"),
)


def _results_error(exc: InvalidDesign, what: str) -> InvalidDesign:
    """A case-record refusal (``RecordFileError``) as a ``results`` error in rank's words.

    The checks are those of ``cfd_cases.records``; only the wording is
    translated (:data:`_RECORD_WORDS`), and a JSON syntax error is placed at
    ``file:line``.
    """
    path = getattr(exc, "path", None)
    reason = getattr(exc, "reason", str(exc))
    where = path if path is not None else "case"
    for pattern, replacement in _RECORD_WORDS:
        match = pattern.match(reason)
        if match:
            if "line" in match.groupdict():
                where = f"{path}:{match['line']}"
            reason = match.expand(replacement.replace("{what}", what))
            break
    return _error(RESULTS_FIELD, where, reason)


#: A case record of no T-frame design (``design`` not an object), in the shared reader's words.
_NOT_A_DESIGN = re.compile(r"^'design' holds (?P<type>.+?) where an object is expected")


def _case_record(case: Path) -> CaseRecord:
    """``case.json`` of a case folder, checked by ``cfd_cases.records``.

    Two refusals are put as the ranking sees them, which needs a look at the
    record as it is: one that is no case record at all names the keys it
    lacks, and one whose ``design`` is no object is a case without a design
    record (named by its case name).
    """
    try:
        return CaseRecord.from_record(case)
    except InvalidDesign as exc:
        reason = getattr(exc, "reason", "")
        raw = read_json(case / "case.json") if reason.startswith(("is not an aerotail", "'design'")) else None
        if isinstance(raw, dict) and reason.startswith("is not an aerotail"):
            missing = [key for key in ("kind", "inputs") if key not in raw]
            if missing:
                raise _error(RESULTS_FIELD, exc.path, ", ".join(f"no {key}" for key in missing)
                             + "; not a record 'aerotail cfd' wrote") from exc
        match = _NOT_A_DESIGN.match(reason)
        if isinstance(raw, dict) and match:
            inputs = raw.get("inputs")
            name = inputs.get("name") if isinstance(inputs, dict) else None
            raise _error(RESULTS_FIELD, case,
                         f"case {name if isinstance(name, str) else case.name} has no design record in "
                         f"case.json ('design' holds {match['type']}), so its frame and connection style "
                         "are unknown") from exc
        raise _results_error(exc, "case record") from exc


def _case_status(case: Path) -> CaseStatus:
    """``status.json`` of a case folder (``pending`` without one), checked by ``cfd_cases.records``."""
    try:
        return CaseStatus.from_record(case)
    except InvalidDesign as exc:
        raise _results_error(exc, "case status") from exc


def read_case(case_dir) -> RankRow:
    """One CFD case folder as a ranking row, ``cd_source`` ``"cfd (<preset> preset)"``.

    Raises
    ------
    InvalidDesign
        Field ``"results"``, naming the case folder or its file, for a
        ``case.json`` or ``status.json`` that is not what ``aerotail cfd``
        writes, a case of no T frame, and a finished case whose force files
        give no C_d or one outside ``(0, MAX_CD]``.
    """
    case = Path(case_dir)
    record = _case_record(case)
    name, preset = record.name, record.preset
    frame, style = _design_frame(case, name, record.design)
    _case_status(case)
    try:
        result = case_result(case)
    except (AerotailError, ValueError, IndexError, KeyError, TypeError) as exc:
        # The records were checked above, so this is the solver's output
        # (force files missing or malformed for a finished case).
        raise _error(RESULTS_FIELD, case, f"case {name}: its results cannot be read: {exc}") from exc
    try:
        return RankRow(design=name, frame=frame, style=style, cd=result.get("cd"),
                       cd_source=f"cfd ({preset} preset)", status=result["status"],
                       reference_area_m2=result["frontal_area_m2"], reason=result.get("reason"),
                       origin=str(case), cd_uncertainty=result.get("cd_uncertainty"),
                       cd_uncertainty_source=result.get("cd_uncertainty_source"))
    except InvalidDesign as exc:
        raise _error(RESULTS_FIELD, case, str(exc)) from exc


def read_cfd_results(folder) -> list[RankRow]:
    """Every case of a CFD results folder: the folder itself if it is a case,
    else its direct sub-folders that are, in name order."""
    folder = Path(folder)
    if not folder.is_dir():
        raise _error(RESULTS_FIELD, folder, "no such folder")
    if (folder / "case.json").is_file():
        cases = [folder]
    else:
        cases = sorted(p for p in folder.iterdir() if p.is_dir() and (p / "case.json").is_file())
    if not cases:
        raise _error(RESULTS_FIELD, folder,
                     "no CFD case here: neither it nor any sub-folder holds a case.json")
    rows = [read_case(case) for case in cases]
    seen = {}
    for row in rows:
        if row.design in seen:
            raise _error(RESULTS_FIELD, row.origin, f"case name {row.design} is also the name of {seen[row.design]}")
        seen[row.design] = row.origin
    return rows


def read_results(path) -> list[RankRow]:
    """Rows from ``path``: a CFD results folder, or a results CSV file."""
    if not str(path).strip():
        raise InvalidDesign(RESULTS_FIELD, "'': empty; name a results CSV file or a CFD results folder")
    path = Path(path)
    if path.is_dir():
        return read_cfd_results(path)
    if not path.exists():
        raise _error(RESULTS_FIELD, path, "no such file or folder")
    if not path.is_file():
        raise _error(RESULTS_FIELD, path, "is neither a regular file nor a folder; name a results CSV file "
                                          "or a CFD results folder")
    return read_results_csv(path)
