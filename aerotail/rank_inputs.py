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

A measured-torque CSV has the columns ``design`` and ``torque_Nm``.

Numbers in a CSV are SI, as the column names say; a cell may also carry its
unit (``3.5cm``, ``24.98mNm``).  Blank lines and lines starting with ``#``
are skipped.  Every error raises :class:`~geomtools.errors.InvalidDesign`
with the field ``"results"`` or ``"measured"`` and a message that starts
with the file and line (or the case folder) at fault.
"""

from __future__ import annotations

import csv
import json
from functools import lru_cache
from pathlib import Path

from aerotail.units import UnitError, parse_quantity
from drag_inducers.frame import FrameDesign
from drag_inducers.layout import ConnectionStyle
from drag_inducers.ranking import RankRow
from geomtools.errors import InvalidDesign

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
                   "frontal_area_m2")
_REQUIRED = ("design", "cd")
_FRAME_COLUMNS = ("ribs", "rim_m", "frame_length_m", "style")
MEASURED_COLUMNS = ("design", "torque_Nm")

#: The design-record kind that holds a T frame.
_T_FRAME_KIND = "t-frame-di"


def _error(field: str, where, message: str) -> InvalidDesign:
    return InvalidDesign(field, f"{where}: {message}")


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
    if not path.is_file():
        raise _error(field, path, "no such file")
    try:
        text = path.read_text(encoding="utf-8-sig")
    except (OSError, UnicodeDecodeError) as exc:
        raise _error(field, path, f"cannot be read ({exc})") from exc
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


def _quantity(field: str, where: str, column: str, text: str, kind: str, unit: str) -> float:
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
                cd = _quantity(RESULTS_FIELD, where, "cd", cells["cd"], "dimensionless", "")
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


def read_measured_csv(path) -> dict[str, float]:
    """Design name -> measured torque of all DIs, N m, from a ``design, torque_Nm`` CSV."""
    path = Path(path)

    def rows():
        for line, cells in _csv_rows(path, MEASURED_FIELD, MEASURED_COLUMNS, MEASURED_COLUMNS):
            where = f"{path}:{line}"
            name = cells["design"]
            if not name:
                raise _error(MEASURED_FIELD, where, "empty design name")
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


def read_case(case_dir) -> RankRow:
    """One CFD case folder as a ranking row, ``cd_source`` ``"cfd (<preset> preset)"``."""
    from cfd_cases.results import case_result

    case = Path(case_dir)
    path = case / "case.json"
    try:
        record = json.loads(path.read_text())
    except OSError as exc:
        raise _error(RESULTS_FIELD, case, f"no readable case.json ({exc.strerror})") from exc
    except json.JSONDecodeError as exc:
        raise _error(RESULTS_FIELD, f"{path}:{exc.lineno}", f"not JSON ({exc.msg})") from exc
    try:
        name = record["inputs"]["name"]
        preset = record["inputs"]["preset"]
    except (KeyError, TypeError) as exc:
        raise _error(RESULTS_FIELD, path, f"not an aerotail case record (no inputs {exc})") from exc
    frame, style = _design_frame(case, name, record)
    result = case_result(case)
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
    path = Path(path)
    if path.is_dir():
        return read_cfd_results(path)
    if not path.exists():
        raise _error(RESULTS_FIELD, path, "no such file or folder")
    return read_results_csv(path)
