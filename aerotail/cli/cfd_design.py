"""The ``--design`` file of ``aerotail cfd case``: a design record and its body STL.

Every fault of the record or of its body is refused in one line against
``--design``, naming the file.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

from aerotail.cli._common import fail
from aerotail.cli.cfd_options import path_kind
from geomtools.export import StlFileError, read_stl

__all__ = ["read_design"]


def _is_stl_bytes(data: bytes) -> bool:
    """Whether ``data`` looks like an STL file (a binary one by its size, an ASCII one by its start)."""
    if len(data) >= 84 and len(data) == 84 + 50 * int.from_bytes(data[80:84], "little"):
        return True
    return data.lstrip()[:5].lower() == b"solid"


def _reject_constant(name: str):
    """Refuse the ``NaN`` and ``Infinity`` Python's JSON reader would accept."""
    raise ValueError(f"{name} is not a JSON number")


def read_design(path: Path, frontal_area_m2, ref_length_m):
    """The design record at ``path``, its body (metres) and the reference area and length.

    Options given on the command line win over the record's values.  Every
    fault is refused against ``--design``, naming the file.
    """
    option = "--design"
    shown = str(path)
    kind = path_kind(option, path)
    if kind == "folder":
        hint = f"; give {path / 'design.json'}" if path_kind(option, path / "design.json") == "file" else ""
        fail(option, shown, f"is a folder, not a design record (design.json){hint}")
    if kind == "missing":
        fail(option, shown, "no such file")
    try:
        data = path.read_bytes()
    except OSError as exc:
        fail(option, shown, f"cannot be read ({(exc.strerror or str(exc)).lower()})")
    if not data.strip():
        fail(option, shown, f"is empty ({len(data)} bytes), not a design record (design.json)")
    if _is_stl_bytes(data):
        fail(option, shown, "is an STL file, not a design record: give it with --stl "
                            "(with --frontal-area and --ref-length)")
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        fail(option, shown, f"is not a text file (byte {exc.start} is not UTF-8), not a design record (design.json)")
    try:
        design = json.loads(text, parse_constant=_reject_constant)
    except json.JSONDecodeError as exc:
        fail(option, shown, f"is not valid JSON ({exc.msg}: line {exc.lineno} column {exc.colno})")
    except ValueError as exc:
        fail(option, shown, f"is not valid JSON ({exc})")
    except RecursionError:
        fail(option, shown, "is not valid JSON (nested too deeply)")
    if not isinstance(design, dict):
        held = {list: "a list", str: "a string", bool: "a boolean", int: "a number", float: "a number"}.get(
            type(design), "null")
        fail(option, shown, f"holds {held}, not a design record (an object with 'files' and the reference "
                            "area and length)")
    files = design.get("files")
    body_record = files.get("di") if isinstance(files, dict) else None
    if not isinstance(body_record, dict):
        fail(option, shown, "is not a design record with a CFD body: it has no 'files.di' entry "
                            "(aerotail di build and di shape write one)")
    body_file, unit = body_record.get("file"), body_record.get("unit")
    if not isinstance(body_file, str) or not body_file.strip():
        fail(option, shown, f"'files.di.file' must name the body STL, got {json.dumps(body_file)}")
    if unit not in ("mm", "m"):
        fail(option, shown, f"'files.di.unit' must be \"mm\" or \"m\", got {json.dumps(unit)}")
    given = {"reference_area_m2": frontal_area_m2, "reference_length_m": ref_length_m}
    values = {}
    for key, value in given.items():
        if value is None:
            value = design.get(key)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not (
                    math.isfinite(value) and value > 0):
                what = "missing" if key not in design else f"{json.dumps(value)}, not a positive number"
                option_for = "--frontal-area" if key == "reference_area_m2" else "--ref-length"
                fail(option, shown, f"'{key}' is {what}; give {option_for}")
        values[key] = float(value)
    body_path = path.parent / body_file
    if path_kind(option, body_path) == "missing":
        fail(option, shown, f"names the body {body_file!r}, but {body_path} does not exist")
    try:
        body = read_stl(body_path, unit, field="design")
    except StlFileError as exc:
        fail(option, shown, f"its body {body_path}: {exc.reason}")
    return design, body, body_path, values["reference_area_m2"], values["reference_length_m"]
