"""Reading what the ranking stage ranks: CFD results or a table of C_d values.

``RESULTS`` is one of

* a CFD case folder (it holds ``case.json``), or a folder whose direct
  sub-folders are case folders.  Each case's C_d and status come from
  :func:`cfd_cases.results.case_result`; its frame and connection style from
  the design record that ``aerotail cfd case --design`` stores under the
  top-level ``"design"`` key of ``case.json``; its name is the case name.
  Failed and unfinished cases keep their status and are not ranked.
* a CSV file with the columns ``design`` and ``cd`` and, optionally,
  ``ribs``, ``rim_m``, ``frame_length_m``, ``style``, ``section_diameter_m``
  and ``frontal_area_m2``.  A rig design (``a.1`` .. ``e.2``) gets its
  frame from the published frame optimisation when its frame cells are
  empty; any other design must give ``ribs``, ``rim_m``, ``frame_length_m``
  and ``style``.  An empty ``cd`` cell makes a row of status ``no_cd``, kept
  but not ranked.  ``frontal_area_m2``, when given, is the area the C_d
  refers to and must be the frame's.

A measured-torque CSV has the columns ``design`` and ``torque_Nm``; given
the designs being ranked, a measurement of any other design is refused.

What is refused, always with the file (and line) at fault:

* a C_d that is not a finite number in ``(0, 10]``
  (``geomtools.validate.MAX_CD``) and a measured torque that is not a
  positive finite number;
* a file that is not text, a header without ``design`` and ``cd`` (or
  ``torque_Nm``), unknown or repeated columns, a row of the wrong length, a
  repeated design name, a file with no design rows;
* in a case folder, a ``case.json`` or ``status.json`` that is not a JSON
  object of the expected fields and types (a truncated file, a list, a
  missing key), a case state that is none of :data:`CASE_STATES`, and force
  files that give no C_d for a finished case.

Numbers in a CSV are SI, as the column names say; a cell may also carry its
unit (``3.5cm``, ``24.98mNm``).  Blank lines and lines starting with ``#``
are skipped.  Every error raises :class:`~geomtools.errors.InvalidDesign`
with the field ``"results"`` or ``"measured"`` and a message that starts
with the file and line (or the case folder) at fault.
"""

from __future__ import annotations

import csv
import json
import math
import numbers
import re
from collections.abc import Collection
from functools import lru_cache
from pathlib import Path

from aerotail.units import UnitError, parse_quantity
from drag_inducers.frame import FrameDesign
from drag_inducers.layout import ConnectionStyle
from drag_inducers.ranking import RankRow
from geomtools.errors import AerotailError, InvalidDesign
from geomtools.validate import MAX_CD

__all__ = [
    "CASE_STATES",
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
                   "frontal_area_m2")
_REQUIRED = ("design", "cd")
_FRAME_COLUMNS = ("ribs", "rim_m", "frame_length_m", "style")
MEASURED_COLUMNS = ("design", "torque_Nm")

#: The design-record kind that holds a T frame.
_T_FRAME_KIND = "t-frame-di"

#: The states a case's ``status.json`` may record (no file: ``pending``).
CASE_STATES = ("pending", "running", "failed", "converged", "not_converged")

#: Optional ``status.json`` fields and the JSON types they may hold (or null).
_STATUS_FIELDS = {"step": str, "iterations": int, "wall_time_s": numbers.Real, "openfoam_time_s": numbers.Real,
                  "openfoam_version": str, "n_procs": int, "reason": str, "log": str, "inputs_sha256": str}

#: How many unknown names a message lists before it says "and N more".
_SHOWN = 5


def _error(field: str, where, message: str) -> InvalidDesign:
    return InvalidDesign(field, f"{where}: {message}")


def _names(names) -> str:
    """The first few of ``names``, quoted, and how many more."""
    names = list(names)
    shown = ", ".join(repr(n) for n in names[:_SHOWN])
    return shown + (f" and {len(names) - _SHOWN:,} more" if len(names) > _SHOWN else "")


def _type_name(value) -> str:
    """How a JSON value's type reads in a message."""
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "a boolean"
    return {dict: "an object", list: "a list", str: "a string", int: "a number",
            float: "a number"}.get(type(value), type(value).__name__)


@lru_cache(maxsize=1)
def _rig_frames() -> tuple[tuple[str, FrameDesign, ConnectionStyle], ...]:
    from aerotail.study import PUBLISHED_LIMITS, rig_designs
    from drag_inducers.optimise import optimise_frames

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


def _cd(where: str, name: str, text: str) -> float:
    """The C_d of a results cell, in ``(0, MAX_CD]``."""
    cd = _quantity(RESULTS_FIELD, where, "cd", text, "dimensionless", "")
    if not cd > 0:
        raise _error(RESULTS_FIELD, where, f"design {name}: cd {text!r} must be positive")
    if cd > MAX_CD:
        raise _error(RESULTS_FIELD, where, f"design {name}: cd {text!r} is above {MAX_CD:g}, beyond any "
                                           "drag coefficient")
    return cd


def read_results_csv(path) -> list[RankRow]:
    """Rows of a results CSV (see the module notes), in file order, ``cd_source`` ``"csv"``."""
    path = Path(path)

    def rows():
        for line, cells in _csv_rows(path, RESULTS_FIELD, RESULTS_COLUMNS, _REQUIRED):
            where = f"{path}:{line}"
            name = cells["design"]
            if not name:
                raise _error(RESULTS_FIELD, where, "empty design name")
            frame, style = _csv_frame(path, line, name, cells)
            cd = None
            if cells["cd"]:
                cd = _cd(where, name, cells["cd"])
            area = None
            if cells.get("frontal_area_m2", ""):
                area = _quantity(RESULTS_FIELD, where, "frontal_area_m2", cells["frontal_area_m2"], "area", "m2")
            try:
                row = RankRow(design=name, frame=frame, style=style, cd=cd, cd_source="csv",
                              status="ok" if cd is not None else "no_cd", reference_area_m2=area,
                              reason=None if cd is not None else "no C_d in the table", origin=where)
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
        for line, cells in _csv_rows(path, MEASURED_FIELD, MEASURED_COLUMNS, MEASURED_COLUMNS):
            where = f"{path}:{line}"
            name = cells["design"]
            if not name:
                raise _error(MEASURED_FIELD, where, "empty design name")
            if known is not None and name not in known:
                raise _error(MEASURED_FIELD, where,
                             f"design {name!r} is not among the {len(known):,} designs being ranked "
                             f"({_names(sorted(known))}); a measurement must name one of them")
            if not cells["torque_Nm"]:
                raise _error(MEASURED_FIELD, where, f"design {name}: empty torque_Nm")
            torque = _quantity(MEASURED_FIELD, where, "torque_Nm", cells["torque_Nm"], "torque", "Nm")
            if not torque > 0:
                raise _error(MEASURED_FIELD, where,
                             f"design {name}: torque_Nm {cells['torque_Nm']!r} must be positive")
            yield line, where, name, (name, torque)

    found = dict(_unique(rows(), MEASURED_FIELD))
    if not found:
        raise _error(MEASURED_FIELD, path, "no design rows under the header")
    return found


# ---------------------------------------------------------------------------
# CFD case folders


def _design_frame(case: Path, name: str, record: dict) -> tuple[FrameDesign, ConnectionStyle]:
    design = record.get("design")
    if not isinstance(design, dict):
        raise _error(RESULTS_FIELD, case,
                     f"case {name} has no design record in case.json (written from an STL, not with "
                     "'aerotail cfd case --design'), so its frame and connection style are unknown")
    if design.get("kind") != _T_FRAME_KIND:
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


def _read_json_object(path: Path, what: str) -> dict:
    """The JSON object in ``path``; any other content is an error naming the file."""
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise _error(RESULTS_FIELD, path, f"the {what} cannot be read ({exc.strerror or exc})") from exc
    except UnicodeDecodeError as exc:
        raise _error(RESULTS_FIELD, path, f"the {what} is not text (byte {exc.start} is not UTF-8)") from exc
    if not text.strip():
        raise _error(RESULTS_FIELD, path, f"the {what} is empty; expected a JSON object")
    try:
        record = json.loads(text)
    except json.JSONDecodeError as exc:
        raise _error(RESULTS_FIELD, f"{path}:{exc.lineno}",
                     f"the {what} is not valid JSON ({exc.msg}, column {exc.colno})") from exc
    except RecursionError:
        raise _error(RESULTS_FIELD, path, f"the {what} is nested too deeply to be a case record") from None
    if not isinstance(record, dict):
        raise _error(RESULTS_FIELD, path, f"the {what} holds {_type_name(record)}, not a JSON object")
    return record


def _require(path: Path, record: dict, key: str, check, expected: str, prefix: str = ""):
    """``record[key]`` if ``check`` accepts it, else an error naming the key and the value."""
    if key not in record:
        raise _error(RESULTS_FIELD, path, f"no {prefix}{key} (expected {expected}); "
                                          "not a record 'aerotail cfd' wrote")
    value = record[key]
    if not check(value):
        shown = json.dumps(value)
        shown = shown if len(shown) <= 60 else shown[:57] + "..."
        raise _error(RESULTS_FIELD, path, f"{prefix}{key} is {shown}, expected {expected}")
    return value


def _is_number(value) -> bool:
    return isinstance(value, numbers.Real) and not isinstance(value, bool) and math.isfinite(value)


def _is_name(value) -> bool:
    return isinstance(value, str) and bool(value.strip())


def _case_record(case: Path) -> dict:
    """``case.json`` of a case folder, checked for what the ranking reads."""
    path = case / "case.json"
    record = _read_json_object(path, "case record")
    inputs = _require(path, record, "inputs", lambda v: isinstance(v, dict), "an object")
    _require(path, inputs, "name", _is_name, "a design name", "inputs.")
    _require(path, inputs, "preset", _is_name, "a preset name", "inputs.")
    _require(path, inputs, "frontal_area_m2", lambda v: _is_number(v) and v > 0, "a positive number",
             "inputs.")
    _require(path, inputs, "speed_m_per_s", _is_number, "a number", "inputs.")
    mesh = _require(path, inputs, "mesh", lambda v: isinstance(v, dict), "an object", "inputs.")
    _require(path, mesh, "cd_window", lambda v: isinstance(v, int) and not isinstance(v, bool) and v >= 1,
             "a whole number >= 1", "inputs.mesh.")
    _require(path, record, "flow_direction",
             lambda v: isinstance(v, list) and len(v) == 3 and all(map(_is_number, v)) and any(v),
             "a non-zero list of 3 numbers")
    return record


def _case_status(case: Path) -> dict:
    """``status.json`` of a case folder (``pending`` without one), checked."""
    path = case / "status.json"
    if not path.exists() and not path.is_symlink():
        return {"state": "pending"}
    if not path.is_file():
        raise _error(RESULTS_FIELD, path, "the case status is not a regular file")
    status = _read_json_object(path, "case status")
    _require(path, status, "state", lambda v: v in CASE_STATES, f"one of {', '.join(CASE_STATES)}")
    for key, kind in _STATUS_FIELDS.items():
        if status.get(key) is None:
            continue
        _require(path, status, key,
                 lambda v, kind=kind: isinstance(v, kind) and not isinstance(v, bool)
                 and (not isinstance(v, float) or math.isfinite(v)),
                 f"{'a string' if kind is str else 'a number'} or null")
    return status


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
    from cfd_cases.results import case_result

    case = Path(case_dir)
    record = _case_record(case)
    name = record["inputs"]["name"]
    preset = record["inputs"]["preset"]
    frame, style = _design_frame(case, name, record)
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
                       origin=str(case))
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
