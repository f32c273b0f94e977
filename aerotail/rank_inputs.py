"""Reading what the ranking stage ranks: CFD results or a table of C_d values.

``RESULTS`` is one or more of

* a CFD case folder (it holds ``case.json``), or a folder whose direct
  sub-folders are case folders.  A uniform-flow (tunnel) case gives its
  design's C_d and status, from :func:`cfd_cases.results.case_result`, and
  so its C_d uncertainty (a mesh study's GCI or the preset's band).  A tail
  case (``aerotail cfd tail-case``: kind ``aerotail-cfd-rotor-case``) gives
  its design's CFD torque, from :func:`cfd_cases.rotor_results.rotor_result`:
  the torque of the whole tail opposing the spin, its uncertainty, its split
  by part, and the case's omega, DI radius and DI count
  (:class:`~drag_inducers.rank_rows.TailTorque`).  Either kind takes its
  frame and connection style from the design record ``aerotail cfd case
  --design`` and ``aerotail cfd tail-case --design`` store under the
  top-level ``"design"`` key of ``case.json``, and its name from the case
  name.  Failed and unfinished cases keep their status and are not ranked.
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
  the ranking has always used (:data:`_RECORD_WORDS`);
* a finished tail case whose moment files cannot be read or whose torque
  does not oppose the spin, a design given two C_d or two tail cases, and a
  tail case of another frame or connection style than its design's C_d.

Several ``RESULTS`` are read into one row per design, matched by name: a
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

import numpy as np

from geomtools.units import UnitError, parse_quantity
from cfd_cases.records import ROTOR_KIND, CaseRecord, CaseStatus, RotorRecord
from cfd_cases.results import case_result
from cfd_cases.rotor_results import rotor_result
from drag_inducers.agreement import listing
from drag_inducers.design_record import DesignKind
from drag_inducers.frame import FrameDesign
from drag_inducers.layout import ConnectionStyle
from drag_inducers.optimise import optimise_frames
from drag_inducers.rank_rows import RankRow, TailTorque
from drag_inducers.rig import PUBLISHED_LIMITS, rig_designs
from geomtools.errors import AerotailError, InvalidDesign
from geomtools.records import RecordFileError, read_json
from geomtools.validate import require_cd, require_positive

__all__ = [
    "MEASURED_COLUMNS",
    "MEASURED_FIELD",
    "RESULTS_COLUMNS",
    "RESULTS_FIELD",
    "TailCase",
    "di_placement",
    "read_case",
    "read_cfd_results",
    "read_measured_csv",
    "read_results",
    "read_results_csv",
    "read_tail_case",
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


def _design_frame(case: Path, name: str, design: dict | None,
                  command: str = "aerotail cfd case --design") -> tuple[FrameDesign, ConnectionStyle]:
    if not isinstance(design, dict):
        raise _error(RESULTS_FIELD, case,
                     f"case {name} has no design record in case.json (written from an STL, not with "
                     f"'{command}'), so its frame and connection style are unknown")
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


def _is_tail_case(case: Path) -> bool:
    """``case.json`` names a rotor case.  A file that cannot be read as JSON is
    left to the tunnel case's reader, whose refusals the ranking has always used."""
    try:
        raw = read_json(case / "case.json", "case")
    except RecordFileError:
        return False
    return isinstance(raw, dict) and raw.get("kind") == ROTOR_KIND


def di_placement(record: RotorRecord) -> tuple[float | None, int | None]:
    """Mean distance of the DI centres from the axis, m, and their count (None, None without any)."""
    centres = record.rotor.get("di_centres_m") or []
    if not isinstance(centres, list) or not centres:
        return None, None
    axis = np.asarray(record.axis, float)
    points = np.asarray(centres, float) - np.asarray(record.origin_m, float)
    radial = points - np.outer(points @ axis, axis)
    return float(np.mean(np.linalg.norm(radial, axis=1))), len(centres)


def read_tail_case(case_dir) -> TailCase:
    """One tail case folder (``aerotail cfd tail-case``): its design and CFD torque.

    Raises
    ------
    InvalidDesign
        Field ``"results"``, naming the case folder or its file, for a
        ``case.json`` or ``status.json`` that is not what ``aerotail cfd``
        writes, a case of no T frame, a finished case whose moment files
        cannot be read, and a torque that does not oppose the spin.
    """
    case = Path(case_dir)
    try:
        record = RotorRecord.from_record(case)
    except InvalidDesign as exc:
        raise _results_error(exc, "case record") from exc
    name = record.name
    frame, style = _design_frame(case, name, record.design, "aerotail cfd tail-case --design")
    _case_status(case)
    try:
        result = rotor_result(case)
    except (AerotailError, ValueError, IndexError, KeyError, TypeError) as exc:
        raise _error(RESULTS_FIELD, case, f"tail case {name}: its results cannot be read: {exc}") from exc
    radius, count = di_placement(record)
    parts = {part: value["torque_Nm"] for part, value in (result.get("parts") or {}).items()}
    try:
        tail = TailTorque(status=str(result["status"]), torque_Nm=result.get("torque_Nm"),
                          uncertainty_Nm=result.get("torque_uncertainty_Nm"),
                          uncertainty_source=result.get("torque_uncertainty_source"), parts_Nm=parts,
                          omega_rad_per_s=record.omega_rad_per_s, di_radius_m=radius, di_count=count,
                          origin=str(case), reason=result.get("reason"), preset=record.preset,
                          rho_kg_per_m3=record.rho_kg_per_m3)
    except InvalidDesign as exc:
        raise _error(RESULTS_FIELD, case, f"tail case {name}: {exc.args[0] if exc.args else exc}") from exc
    return TailCase(name=name, frame=frame, style=style, tail=tail)


def _folder_cases(folder: Path) -> tuple[list[RankRow], list[TailCase]]:
    """The tunnel cases (as rows) and the tail cases of a CFD results folder:
    the folder itself if it is a case, else its direct sub-folders that are,
    in name order."""
    if not folder.is_dir():
        raise _error(RESULTS_FIELD, folder, "no such folder")
    if (folder / "case.json").is_file():
        cases = [folder]
    else:
        cases = sorted(p for p in folder.iterdir() if p.is_dir() and (p / "case.json").is_file())
    if not cases:
        raise _error(RESULTS_FIELD, folder,
                     "no CFD case here: neither it nor any sub-folder holds a case.json")
    rows, tails = [], []
    for case in cases:
        if _is_tail_case(case):
            tails.append(read_tail_case(case))
        else:
            rows.append(read_case(case))
    return rows, tails


def _same_frame(a: FrameDesign, b: FrameDesign) -> bool:
    """Two frames are the same design (lengths equal to a part in 10^9, as a
    JSON round trip of one frame keeps them)."""
    if a.n_ribs != b.n_ribs:
        return False
    return all(math.isclose(x, y, rel_tol=1e-9, abs_tol=0.0)
               for x, y in ((a.rim_m, b.rim_m), (a.frame_length_m, b.frame_length_m),
                            (a.section_diameter_m, b.section_diameter_m)))


def _merged(rows: list[RankRow], tails: list[TailCase]) -> list[RankRow]:
    """One row per design: each C_d row with its design's tail case, then a
    row of status ``no_cd`` for each tail case without a C_d row."""
    by_name: dict[str, RankRow] = {}
    for row in rows:
        first = by_name.get(row.design)
        if first is not None:
            if first.cd_source != "csv" and row.cd_source != "csv":
                raise _error(RESULTS_FIELD, row.origin, f"case name {row.design} is also the name of {first.origin}")
            raise _error(RESULTS_FIELD, row.origin, f"design {row.design} has a C_d here and at {first.origin}; "
                                                    "give each design's C_d once")
        by_name[row.design] = row
    tail_of: dict[str, TailCase] = {}
    for item in tails:
        if item.name in tail_of:
            raise _error(RESULTS_FIELD, item.origin,
                         f"tail case {item.name} is also the name of the tail case {tail_of[item.name].origin}; "
                         "a design has one tail case")
        tail_of[item.name] = item
        row = by_name.get(item.name)
        if row is not None and not (_same_frame(row.frame, item.frame) and row.style is item.style):
            raise _error(RESULTS_FIELD, item.origin,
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


def read_cfd_results(folder) -> list[RankRow]:
    """Every case of a CFD results folder (the folder itself if it is a case,
    else its direct sub-folders that are, in name order), one row per design
    (module notes)."""
    return _merged(*_folder_cases(Path(folder)))


def _read_one(path) -> tuple[list[RankRow], list[TailCase]]:
    if not str(path).strip():
        raise InvalidDesign(RESULTS_FIELD, "'': empty; name a results CSV file or a CFD results folder")
    path = Path(path)
    if path.is_dir():
        return _folder_cases(path)
    if not path.exists():
        raise _error(RESULTS_FIELD, path, "no such file or folder")
    if not path.is_file():
        raise _error(RESULTS_FIELD, path, "is neither a regular file nor a folder; name a results CSV file "
                                          "or a CFD results folder")
    return read_results_csv(path), []


def read_results(*paths) -> list[RankRow]:
    """Rows from each of ``paths`` (CFD results folders and results CSV
    files), one per design, matched by name (module notes)."""
    if not paths:
        raise InvalidDesign(RESULTS_FIELD, "no results given; name a results CSV file or a CFD results folder")
    rows, tails = [], []
    for path in paths:
        found, tail_cases = _read_one(path)
        rows += found
        tails += tail_cases
    return _merged(rows, tails)
