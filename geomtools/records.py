"""Records on disk: JSON files written atomically with a schema tag, read back checked.

Every package writes its results as JSON records (SI values, units in the
keys).  This module is the one way to do it:

- :func:`write_record` puts a ``schema`` key (``"<name>/<version>"``) first,
  refuses NaN and infinity (naming the key that holds one), and writes
  through a temporary file and a rename, so a crash never leaves half a
  record under the final name;
- :func:`read_record` reads one back, refusing a file that is missing,
  empty, cut short, not JSON, not an object or of another schema with a
  :class:`RecordFileError` that names the file and the fault;
- :class:`Fields` checks the keys a reader relies on, each refusal naming
  the file and the key (``"'inputs.name' must be a non-empty string, got 3"``).

A record type that is read again has a ``from_record`` class method built
on these.
"""

from __future__ import annotations

import hashlib
import json
import math
import numbers
from dataclasses import dataclass
from pathlib import Path, PurePosixPath

from geomtools.errors import InvalidDesign
from geomtools.atomic import atomic_write_text, json_ready
from geomtools.files import FileRefused, read_regular_file

__all__ = ["MAX_RECORD_BYTES", "Fields", "RecordFileError", "Schema", "file_digest", "json_digest", "read_json", "read_record",
           "write_record"]


#: The longest record file :func:`read_json` reads, bytes.  The largest
#: record aerotail writes, a gear pair's ``mesh_check.json`` with every sample
#: of its mesh check, stays under a few megabytes.
MAX_RECORD_BYTES = 50_000_000


class RecordFileError(InvalidDesign):
    """A record file that cannot be used.

    Parameters
    ----------
    path : path-like
        The file at fault.
    reason : str
        What is wrong with it, quoting the value at fault.
    field : str
        The input the file came from (``"case"``, ``"batch_dir"``, ``"record"``).

    Notes
    -----
    The message is ``"<path>: <reason>"``; both are also attributes.
    """

    def __init__(self, path, reason: str, field: str = "record"):
        self.path = Path(path)
        self.reason = reason
        super().__init__(field, f"{path}: {reason}")


@dataclass(frozen=True)
class Schema:
    """The name and version of one record type.

    The version is raised when a key changes meaning; a reader accepts only
    its own version, so a record from another release is refused by name
    rather than misread.
    """

    name: str
    version: int
    #: Whether a record without a ``schema`` key is read as version 1: true
    #: for the records that existed, and were written by hand in case
    #: folders, before records carried the key; a reader of version 2 or
    #: later, or of a record type that always had it, refuses one.
    untagged_is_v1: bool = False

    @property
    def tag(self) -> str:
        """The value of the ``schema`` key, ``"<name>/<version>"``."""
        return f"{self.name}/{self.version}"


def write_record(path, schema: Schema, record: dict) -> dict:
    """Write ``record`` as indented JSON at ``path``, atomically, under ``schema``.

    Numpy scalars and arrays become numbers and lists, paths strings.

    Returns
    -------
    dict
        The record as written, ``schema`` key first.

    Raises
    ------
    ValueError
        For a NaN or infinity anywhere in the record (naming the file), or a
        record that already holds another ``schema``.
    """
    path = Path(path)
    if "schema" in record and record["schema"] != schema.tag:
        raise ValueError(f"{path.name}: the record says schema {record['schema']!r}, not {schema.tag!r}")
    plain = json_ready({"schema": schema.tag, **{k: v for k, v in record.items() if k != "schema"}},
                       what=f"record {path.name}")
    atomic_write_text(path, json.dumps(plain, indent=2, allow_nan=False) + "\n")
    return plain


def read_json(path, field: str = "record"):
    """The JSON value of a record file, whatever its shape.

    Raises
    ------
    RecordFileError
        For a file that cannot be read, is no regular file (a folder, a
        device, a pipe), is longer than :data:`MAX_RECORD_BYTES`, is empty,
        is not UTF-8 text or is not JSON (with the line and column of the fault).  NaN and
        infinity, which Python's reader would let through, are refused.
    """
    path = Path(path)
    try:
        data = read_regular_file(path, MAX_RECORD_BYTES, "a record file")
    except FileRefused as exc:
        raise RecordFileError(path, exc.reason, field) from None
    if not data.strip():
        raise RecordFileError(path, f"is empty ({len(data)} bytes), not a JSON record", field)
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise RecordFileError(path, f"is not a text file (byte {exc.start} is not UTF-8), not a JSON "
                                    "record", field) from None

    def no_constant(name):
        raise RecordFileError(path, f"holds {name}, which is not a number a record may hold", field)

    try:
        return json.loads(text, parse_constant=no_constant)
    except json.JSONDecodeError as exc:
        raise RecordFileError(path, f"is not valid JSON ({exc.msg}: line {exc.lineno} column {exc.colno}; "
                                    "cut short or edited?)", field) from None
    except RecursionError:
        raise RecordFileError(path, "is not a JSON record (nested too deeply)", field) from None


def read_record(path, schema: Schema, field: str = "record") -> dict:
    """The JSON object at ``path``, checked to be a record of ``schema``.

    Raises
    ------
    RecordFileError
        As :func:`read_json` does, and for a value that is not an object or
        a ``schema`` other than ``schema.tag`` (quoting both).
    """
    path = Path(path)
    record = read_json(path, field)
    fields = Fields(path, field)
    fields.mapping(record, "")
    found = record.get("schema")
    if found is None and schema.untagged_is_v1 and schema.version == 1:
        return record
    if found != schema.tag:
        if found is None:
            fields.fail(f"has no 'schema' (expected \"{schema.tag}\"); it was written by an older "
                        "release or by hand: make it anew")
        fields.fail(f"is a record of schema {shown(found)}, not \"{schema.tag}\"")
    return record


def type_name(value) -> str:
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


def shown(value) -> str:
    """``value`` as a message quotes it: JSON, cut at 40 characters."""
    text = json.dumps(value) if not isinstance(value, float) or math.isfinite(value) else repr(value)
    return text if len(text) <= 40 else text[:37] + "..."


class Fields:
    """Checks of one record's keys, each refusal naming the file and the key.

    Parameters
    ----------
    path : path-like
        The record's file, quoted in every refusal.
    field : str
        The input the file came from, as :class:`RecordFileError` takes it.
    """

    def __init__(self, path, field: str = "record"):
        self.path = Path(path)
        self.field = field

    def fail(self, reason: str):
        """Raise :class:`RecordFileError` for this file."""
        raise RecordFileError(self.path, reason, self.field)

    def mapping(self, value, key: str) -> dict:
        """``value`` if it is an object; ``key`` empty for the whole file."""
        if not isinstance(value, dict):
            what = "the file" if key == "" else f"'{key}'"
            self.fail(f"{what} holds {type_name(value)} where an object is expected"
                      + ("" if key else " (not an aerotail record)"))
        return value

    def entry(self, record: dict, key: str, where: str = ""):
        """``record[key]``, refusing a missing key (named ``where.key``)."""
        full = f"{where}.{key}" if where else key
        if key not in record:
            self.fail(f"has no '{full}'")
        return record[key]

    def text(self, value, key: str, optional: bool = False, nonempty: bool = True) -> str | None:
        """``value`` if it is a string (non-empty unless told); None when optional and null."""
        if value is None and optional:
            return None
        if not isinstance(value, str) or (nonempty and not value):
            self.fail(f"'{key}' must be {'a non-empty' if nonempty else 'a'} string, got {shown(value)}")
        return value

    def choice(self, value, key: str, allowed) -> str:
        """``value`` if it is one of the strings ``allowed``."""
        allowed = [str(a) for a in allowed]
        if not isinstance(value, str) or value not in allowed:
            self.fail(f"'{key}' must be one of {', '.join(allowed)}, got {shown(value)}")
        return value

    def flag(self, value, key: str, optional: bool = False) -> bool | None:
        """``value`` if it is true or false."""
        if value is None and optional:
            return None
        if not isinstance(value, bool):
            self.fail(f"'{key}' must be true or false, got {shown(value)}")
        return value

    def number(self, value, key: str, optional: bool = False, positive: bool = False,
               nonnegative: bool = False) -> float | None:
        """``value`` as a float if it is a finite number (in the range asked)."""
        if value is None and optional:
            return None
        if isinstance(value, bool) or not isinstance(value, numbers.Real) or not math.isfinite(value):
            self.fail(f"'{key}' must be a finite number, got {shown(value)}")
        if positive and not value > 0:
            self.fail(f"'{key}' must be positive, got {shown(value)}")
        if nonnegative and value < 0:
            self.fail(f"'{key}' must not be negative, got {shown(value)}")
        return float(value)

    def whole(self, value, key: str, low: int, high: int, optional: bool = False) -> int | None:
        """``value`` if it is an integer in ``[low, high]``."""
        if value is None and optional:
            return None
        if isinstance(value, bool) or not isinstance(value, int) or not low <= value <= high:
            self.fail(f"'{key}' must be a whole number from {low} to {high}, got {shown(value)}")
        return value

    def file_name(self, value, key: str, optional: bool = True) -> str | None:
        """A path relative to the record's folder that stays inside it."""
        if value is None and optional:
            return None
        self.text(value, key)
        parts = PurePosixPath(value).parts
        if PurePosixPath(value).is_absolute() or ".." in parts or "\\" in value:
            self.fail(f"'{key}' must name a file inside the folder, got {shown(value)}")
        return value


def json_digest(payload) -> str:
    """SHA-256 (hex) of ``payload`` as sorted-key JSON: the content hash that
    tells a record's inputs from another's.  Values JSON cannot hold (a path,
    an enum) are hashed by their ``str``."""
    return hashlib.sha256(json.dumps(payload, sort_keys=True, default=str).encode()).hexdigest()


def file_digest(path) -> str:
    """SHA-256 (hex) of a file's bytes."""
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()
