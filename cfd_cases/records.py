"""Reading the JSON records of a case folder and of a batch, checked.

``case.json`` (written by :func:`cfd_cases.writer.write_case`),
``status.json`` (by the runner and the Slurm task wrapper) and
``batch.json`` (by :func:`cfd_cases.slurm.submit`) are read here and only
here, and every field the code relies on is checked before it is used: a
file that is empty, cut short, not JSON, of the wrong shape or holding a
value of the wrong type is refused with a :class:`RecordFileError` that
names the file and what is wrong with it, never a ``KeyError`` or
``TypeError`` deep inside a command.
"""

from __future__ import annotations

import json
import math
import numbers
from dataclasses import fields
from pathlib import Path, PurePosixPath

from geomtools.errors import InvalidDesign

__all__ = [
    "CASE_KIND",
    "STATES",
    "RecordFileError",
    "read_batch_record",
    "read_case_record",
    "read_json",
    "read_status",
]

#: ``kind`` of a case record.
CASE_KIND = "aerotail-cfd-case"
#: ``kind`` of a batch record.
BATCH_KIND = "aerotail-cfd-batch"
#: States a status file may hold.
STATES = ("pending", "running", "converged", "not_converged", "failed")


class RecordFileError(InvalidDesign):
    """A record file of a case or a batch that cannot be used.

    Parameters
    ----------
    path : path-like
        The file at fault.
    reason : str
        What is wrong with it, quoting the value at fault.
    field : str
        ``"case"`` for a case's files, ``"batch_dir"`` for a batch's.

    Notes
    -----
    The message is ``"<path>: <reason>"``; both are also attributes.
    """

    def __init__(self, path, reason: str, field: str = "case"):
        self.path = Path(path)
        self.reason = reason
        super().__init__(field, f"{path}: {reason}")


def read_json(path, field: str = "case"):
    """The JSON value of a record file.

    Raises
    ------
    RecordFileError
        For a file that cannot be read, is empty, is not UTF-8 text or is
        not JSON (with the line and column of the fault).
    """
    path = Path(path)
    try:
        data = path.read_bytes()
    except IsADirectoryError:
        raise RecordFileError(path, "is a folder, not a record file", field) from None
    except FileNotFoundError:
        raise RecordFileError(path, "no such file", field) from None
    except OSError as exc:
        raise RecordFileError(path, f"cannot be read ({(exc.strerror or str(exc)).lower()})", field) from None
    if not data.strip():
        raise RecordFileError(path, f"is empty ({len(data)} bytes), not a JSON record", field)
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise RecordFileError(path, f"is not a text file (byte {exc.start} is not UTF-8), not a JSON "
                                    "record", field) from None
    try:
        return json.loads(text)
    except json.JSONDecodeError as exc:
        raise RecordFileError(path, f"is not valid JSON ({exc.msg}: line {exc.lineno} column {exc.colno}; "
                                    "cut short or edited?)", field) from None
    except RecursionError:
        raise RecordFileError(path, "is not a JSON record (nested too deeply)", field) from None


def _type_name(value) -> str:
    """How a JSON value's type reads in a message."""
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "a boolean"
    if isinstance(value, numbers.Number):
        return "a number"
    if isinstance(value, str):
        return "a string"
    if isinstance(value, list):
        return "a list"
    if isinstance(value, dict):
        return "an object"
    return type(value).__name__


def _shown(value) -> str:
    text = json.dumps(value) if not isinstance(value, float) or math.isfinite(value) else repr(value)
    return text if len(text) <= 40 else text[:37] + "..."


class _Checker:
    """Checks of one record's fields, each refusal naming the file and the key."""

    def __init__(self, path: Path, field: str):
        self.path = path
        self.field = field

    def fail(self, reason: str):
        raise RecordFileError(self.path, reason, self.field)

    def mapping(self, value, key: str) -> dict:
        if not isinstance(value, dict):
            what = "the file" if key == "" else f"'{key}'"
            self.fail(f"{what} holds {_type_name(value)} where an object is expected"
                      + ("" if key else " (not an aerotail record)"))
        return value

    def entry(self, record: dict, key: str, where: str = ""):
        full = f"{where}.{key}" if where else key
        if key not in record:
            self.fail(f"has no '{full}'")
        return record[key]

    def text(self, value, key: str, optional: bool = False, nonempty: bool = True) -> str | None:
        if value is None and optional:
            return None
        if not isinstance(value, str) or (nonempty and not value):
            self.fail(f"'{key}' must be {'a non-empty' if nonempty else 'a'} string, got {_shown(value)}")
        return value

    def number(self, value, key: str, optional: bool = False, positive: bool = False,
               nonnegative: bool = False) -> float | None:
        if value is None and optional:
            return None
        if isinstance(value, bool) or not isinstance(value, numbers.Real) or not math.isfinite(value):
            self.fail(f"'{key}' must be a finite number, got {_shown(value)}")
        if positive and not value > 0:
            self.fail(f"'{key}' must be positive, got {_shown(value)}")
        if nonnegative and value < 0:
            self.fail(f"'{key}' must not be negative, got {_shown(value)}")
        return float(value)

    def whole(self, value, key: str, low: int, high: int, optional: bool = False) -> int | None:
        if value is None and optional:
            return None
        if isinstance(value, bool) or not isinstance(value, int) or not low <= value <= high:
            self.fail(f"'{key}' must be a whole number from {low} to {high}, got {_shown(value)}")
        return value

    def file_name(self, value, key: str, optional: bool = True) -> str | None:
        """A path relative to the record's folder that stays inside it."""
        if value is None and optional:
            return None
        self.text(value, key)
        parts = PurePosixPath(value).parts
        if PurePosixPath(value).is_absolute() or ".." in parts or "\\" in value:
            self.fail(f"'{key}' must name a file inside the folder, got {_shown(value)}")
        return value


def read_case_record(case_dir) -> dict:
    """The checked ``case.json`` of a case folder.

    Checked are the fields the runner, the read-back, a mesh study and a
    batch use: ``kind``; ``inputs`` with ``name``, ``frontal_area_m2``,
    ``ref_length_m``, ``speed_m_per_s``, ``preset``, ``n_procs`` and
    ``mesh`` (a valid :class:`cfd_cases.spec.MeshPreset`);
    ``flow_direction``; and ``design`` (an object or null).

    Raises
    ------
    RecordFileError
        On field ``case``, naming ``case.json`` and the fault.
    """
    from cfd_cases.spec import MeshPreset

    path = Path(case_dir) / "case.json"
    record = read_json(path)
    check = _Checker(path, "case")
    check.mapping(record, "")
    if record.get("kind") != CASE_KIND:
        check.fail(f"is not an aerotail case record ('kind' is {_shown(record.get('kind'))}, not "
                   f"\"{CASE_KIND}\")")
    inputs = check.mapping(check.entry(record, "inputs"), "inputs")
    name = check.text(check.entry(inputs, "name", "inputs"), "inputs.name")
    if any(not (c.isalnum() or c in "._-") for c in name):
        check.fail(f"'inputs.name' {_shown(name)} may hold only letters, digits and ._-")
    for key in ("frontal_area_m2", "ref_length_m", "speed_m_per_s"):
        check.number(check.entry(inputs, key, "inputs"), f"inputs.{key}", positive=True)
    check.text(check.entry(inputs, "preset", "inputs"), "inputs.preset")
    check.whole(check.entry(inputs, "n_procs", "inputs"), "inputs.n_procs", 1, 256)
    mesh = check.mapping(check.entry(inputs, "mesh", "inputs"), "inputs.mesh")
    known = {item.name for item in fields(MeshPreset)}
    unknown = sorted(set(mesh) - known)
    if unknown:
        check.fail(f"'inputs.mesh' holds unknown setting(s) {', '.join(unknown)}")
    missing = sorted(name for name in ("base_cells_per_length", "surface_level", "wake_level") if name not in mesh)
    if missing:
        check.fail(f"'inputs.mesh' lacks {', '.join(missing)}")
    try:
        MeshPreset(**mesh)
    except InvalidDesign as exc:
        check.fail(f"'inputs.mesh': {exc}")
    direction = check.entry(record, "flow_direction")
    if not (isinstance(direction, list) and len(direction) == 3
            and all(isinstance(x, numbers.Real) and not isinstance(x, bool) and math.isfinite(x) for x in direction)
            and any(x != 0 for x in direction)):
        check.fail(f"'flow_direction' must be a non-zero list of three numbers, got {_shown(direction)}")
    design = record.get("design")
    if design is not None:
        check.mapping(design, "design")
    return record


#: Optional fields of a status file and how each is checked.
_STATUS_TEXT = ("step", "reason", "inputs_sha256", "openfoam_version", "plot")
_STATUS_TIMES = ("wall_time_s", "openfoam_time_s", "started")


def read_status(case_dir) -> dict:
    """The checked ``status.json`` of a case, or ``{"state": "pending"}`` without one.

    Raises
    ------
    RecordFileError
        On field ``case``, naming ``status.json`` and the fault: a state
        other than those of :data:`STATES`, or a field of the wrong type.
    """
    path = Path(case_dir) / "status.json"
    if not path.exists():
        return {"state": "pending"}
    status = read_json(path)
    check = _Checker(path, "case")
    check.mapping(status, "")
    state = check.entry(status, "state")
    if state not in STATES:
        check.fail(f"'state' must be one of {', '.join(STATES)}, got {_shown(state)}")
    for key in _STATUS_TEXT:
        check.text(status.get(key), key, optional=True, nonempty=False)
    for key in _STATUS_TIMES:
        check.number(status.get(key), key, optional=True, nonnegative=True)
    check.whole(status.get("iterations"), "iterations", 0, 10_000_000, optional=True)
    check.whole(status.get("n_procs"), "n_procs", 1, 256, optional=True)
    check.file_name(status.get("log"), "log")
    for key in ("step_seconds", "slurm"):
        if status.get(key) is not None:
            check.mapping(status[key], key)
    return status


def read_batch_record(path) -> dict:
    """The checked ``batch.json`` of a batch folder.

    Raises
    ------
    RecordFileError
        On field ``batch_dir``, naming ``batch.json`` and the fault.
    """
    path = Path(path)
    record = read_json(path, "batch_dir")
    check = _Checker(path, "batch_dir")
    check.mapping(record, "")
    if record.get("kind") != BATCH_KIND:
        check.fail(f"is not an aerotail batch record ('kind' is {_shown(record.get('kind'))}, not "
                   f"\"{BATCH_KIND}\")")
    cases = check.entry(record, "cases")
    if not isinstance(cases, list) or not all(isinstance(c, str) and c for c in cases):
        check.fail(f"'cases' must be a list of case folders, got {_shown(cases)}")
    submissions = check.entry(record, "submissions")
    if not isinstance(submissions, list):
        check.fail(f"'submissions' must be a list, got {_shown(submissions)}")
    for index, sub in enumerate(submissions):
        where = f"submissions[{index}]"
        check.mapping(sub, where)
        job = check.entry(sub, "job_id", where)
        if isinstance(job, bool) or not (isinstance(job, int) or (isinstance(job, str) and job.isdigit())):
            check.fail(f"'{where}.job_id' must be a Slurm job id (digits), got {_shown(job)}")
        sub_cases = check.entry(sub, "cases", where)
        if not isinstance(sub_cases, list) or not all(isinstance(c, str) and c for c in sub_cases):
            check.fail(f"'{where}.cases' must be a list of case folders, got {_shown(sub_cases)}")
        check.file_name(check.entry(sub, "log_pattern", where), f"{where}.log_pattern", optional=False)
    return record
