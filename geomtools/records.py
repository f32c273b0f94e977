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

Every refusal carries its parts as attributes (:class:`RecordFileError`:
``path``, ``fault``, ``key``, ``expected``, ``got``), so a caller that words
a refusal its own way builds its message from them, never from the text.

A record type that is read again has a ``from_record`` class method built
on these.
"""

from __future__ import annotations

import hashlib
import json
import math
import numbers
from dataclasses import dataclass
from enum import StrEnum
from pathlib import Path, PurePath, PurePosixPath

from geomtools.errors import InvalidDesign
from geomtools.atomic import atomic_write_text, json_ready
from geomtools.files import FileRefused, read_regular_file

__all__ = ["MAX_RECORD_BYTES", "Fields", "RecordFault", "RecordFileError", "Schema", "file_digest", "json_digest",
           "read_json", "read_record", "record_text", "shown", "type_name", "write_record"]


#: The longest record file :func:`read_json` reads, bytes.  The largest
#: record aerotail writes, a gear pair's ``mesh_check.json`` with every sample
#: of its mesh check, stays under a few megabytes.
MAX_RECORD_BYTES = 50_000_000


class RecordFault(StrEnum):
    """What kind of fault a :class:`RecordFileError` reports."""

    #: The file cannot be read: missing, no regular file (``got`` says what
    #: it is, ``"a folder"``), too long, refused by the system.
    UNREADABLE = "unreadable"
    #: The file is empty.
    EMPTY = "empty"
    #: The bytes are not UTF-8 text (``got``: the first bad byte, in words).
    NOT_TEXT = "not_text"
    #: The text is not JSON (``got``: the parser's message; ``line``, ``column``).
    NOT_JSON = "not_json"
    #: The file or ``key`` holds no object (``got``: the type it holds, in words).
    NOT_OBJECT = "not_object"
    #: The record has no ``key``.
    MISSING = "missing"
    #: ``key`` holds ``got`` where it must be ``expected`` (words): the refusal
    #: ``"'<key>' must be <expected>, got <got>"`` of :meth:`Fields.invalid`.
    VALUE = "value"
    #: ``key`` holds ``got``, refused by the check of the object it sets up
    #: (``expected``: that check's own words).
    SETTING = "setting"
    #: The record is of another schema or kind (``expected`` and ``got``: the two).
    SCHEMA = "schema"
    #: Anything else; the reason says it (``key`` and ``got`` set where known).
    OTHER = "other"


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
    fault : RecordFault
        The kind of fault.
    key : str, optional
        The key at fault, dotted (``"inputs.name"``); ``""`` for the whole file.
    expected : str, optional
        What the key must hold, in words (``"a non-empty string"``).
    got : object, optional
        What it holds: the JSON value for :attr:`RecordFault.VALUE`, else words.
    line, column : int, optional
        Where in the file a JSON syntax error is.

    Notes
    -----
    The message is ``"<path>: <reason>"``; every parameter is also an
    attribute, for a caller that words the refusal its own way.
    """

    def __init__(self, path, reason: str, field: str = "record", *, fault: RecordFault = RecordFault.OTHER,
                 key: str | None = None, expected: str | None = None, got=None, line: int | None = None,
                 column: int | None = None):
        self.path = Path(path)
        self.reason = reason
        self.fault = RecordFault(fault)
        self.key = key
        self.expected = expected
        self.got = got
        self.line = line
        self.column = column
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


def _numpy_or_path(value):
    """What the JSON encoder cannot take itself, made plain (numpy, paths)."""
    if hasattr(value, "tolist"):
        return value.tolist()
    if isinstance(value, PurePath):
        return str(value)
    raise TypeError(f"{type(value).__name__} is not JSON data")


def _rows_per_line(plain: dict, encode) -> str:
    """``plain`` with each top-level list of objects one object a line: readable
    at any size, and written by the C encoder (indenting goes through the
    pure-Python one, some 20 times slower on 10,000 rows)."""
    lines = []
    for key, value in plain.items():
        if isinstance(value, list) and value and all(isinstance(item, dict) for item in value):
            body = ",\n".join(f"    {encode(item)}" for item in value)
            lines.append(f"  {encode(key)}: [\n{body}\n  ]")
        else:
            lines.append(f"  {encode(key)}: {encode(value)}")
    return "{\n" + ",\n".join(lines) + "\n}\n"


def record_text(schema: Schema, record: dict, name: str = "record", rows_per_line: bool = False) -> str:
    """The JSON text of ``record`` under ``schema``, as :func:`write_record` writes it.

    ``rows_per_line`` puts each object of a top-level list on one line (a
    ranking of thousands of rows) instead of indenting everything.

    Raises
    ------
    ValueError
        For a NaN or infinity anywhere in the record (naming ``name``), or a
        record that already holds another ``schema``.
    """
    if "schema" in record and record["schema"] != schema.tag:
        raise ValueError(f"{name}: the record says schema {record['schema']!r}, not {schema.tag!r}")
    tagged = {"schema": schema.tag, **{k: v for k, v in record.items() if k != "schema"}}
    try:
        if rows_per_line:
            return _rows_per_line(tagged, json.JSONEncoder(allow_nan=False, default=_numpy_or_path).encode)
        return json.dumps(tagged, indent=2, allow_nan=False, default=_numpy_or_path) + "\n"
    except (TypeError, ValueError):
        # A NaN (refused, naming where), or keys the encoder cannot take: the
        # slow conversion says which, or makes the record plain.
        plain = json_ready(tagged, what=f"record {name}")
        if rows_per_line:
            return _rows_per_line(plain, json.JSONEncoder(allow_nan=False).encode)
        return json.dumps(plain, indent=2, allow_nan=False) + "\n"


def write_record(path, schema: Schema, record: dict, rows_per_line: bool = False) -> dict:
    """Write ``record`` as JSON at ``path``, atomically, under ``schema``
    (:func:`record_text`; indented, or one row a line).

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
    text = record_text(schema, record, path.name, rows_per_line)
    atomic_write_text(path, text)
    return json.loads(text)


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
        raise RecordFileError(path, exc.reason, field, fault=RecordFault.UNREADABLE, expected="a regular file",
                              got="a folder" if path.is_dir() else None) from None
    if not data.strip():
        raise RecordFileError(path, f"is empty ({len(data)} bytes), not a JSON record", field,
                              fault=RecordFault.EMPTY)
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        bad = f"byte {exc.start} is not UTF-8"
        raise RecordFileError(path, f"is not a text file ({bad}), not a JSON record", field,
                              fault=RecordFault.NOT_TEXT, expected="UTF-8 text", got=bad) from None

    def no_constant(name):
        raise RecordFileError(path, f"holds {name}, which is not a number a record may hold", field,
                              got=name)

    try:
        return json.loads(text, parse_constant=no_constant)
    except json.JSONDecodeError as exc:
        raise RecordFileError(path, f"is not valid JSON ({exc.msg}: line {exc.lineno} column {exc.colno}; "
                                    "cut short or edited?)", field, fault=RecordFault.NOT_JSON, expected="JSON",
                              got=exc.msg, line=exc.lineno, column=exc.colno) from None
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
                        "release or by hand: make it anew", fault=RecordFault.SCHEMA, key="schema",
                        expected=schema.tag)
        fields.fail(f"is a record of schema {shown(found)}, not \"{schema.tag}\"", fault=RecordFault.SCHEMA,
                    key="schema", expected=schema.tag, got=found)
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

    def fail(self, reason: str, *, fault: RecordFault = RecordFault.OTHER, key: str | None = None,
             expected: str | None = None, got=None):
        """Raise :class:`RecordFileError` for this file, with the parts of the fault."""
        raise RecordFileError(self.path, reason, self.field, fault=fault, key=key, expected=expected, got=got)

    def invalid(self, key: str, expected: str, got):
        """Refuse ``got`` at ``key``, which must be ``expected`` (words)."""
        self.fail(f"'{key}' must be {expected}, got {shown(got)}", fault=RecordFault.VALUE, key=key,
                  expected=expected, got=got)

    def mapping(self, value, key: str) -> dict:
        """``value`` if it is an object; ``key`` empty for the whole file."""
        if not isinstance(value, dict):
            what = "the file" if key == "" else f"'{key}'"
            self.fail(f"{what} holds {type_name(value)} where an object is expected"
                      + ("" if key else " (not an aerotail record)"), fault=RecordFault.NOT_OBJECT, key=key,
                      expected="an object", got=type_name(value))
        return value

    def entry(self, record: dict, key: str, where: str = ""):
        """``record[key]``, refusing a missing key (named ``where.key``)."""
        full = f"{where}.{key}" if where else key
        if key not in record:
            self.fail(f"has no '{full}'", fault=RecordFault.MISSING, key=full)
        return record[key]

    def text(self, value, key: str, optional: bool = False, nonempty: bool = True) -> str | None:
        """``value`` if it is a string (non-empty unless told); None when optional and null."""
        if value is None and optional:
            return None
        if not isinstance(value, str) or (nonempty and not value):
            self.invalid(key, f"{'a non-empty' if nonempty else 'a'} string", value)
        return value

    def choice(self, value, key: str, allowed) -> str:
        """``value`` if it is one of the strings ``allowed``."""
        allowed = [str(a) for a in allowed]
        if not isinstance(value, str) or value not in allowed:
            self.invalid(key, f"one of {', '.join(allowed)}", value)
        return value

    def flag(self, value, key: str, optional: bool = False) -> bool | None:
        """``value`` if it is true or false."""
        if value is None and optional:
            return None
        if not isinstance(value, bool):
            self.invalid(key, "true or false", value)
        return value

    def number(self, value, key: str, optional: bool = False, positive: bool = False,
               nonnegative: bool = False) -> float | None:
        """``value`` as a float if it is a finite number (in the range asked)."""
        if value is None and optional:
            return None
        if isinstance(value, bool) or not isinstance(value, numbers.Real) or not math.isfinite(value):
            self.invalid(key, "a finite number", value)
        if positive and not value > 0:
            self.invalid(key, "positive", value)
        if nonnegative and value < 0:
            self.fail(f"'{key}' must not be negative, got {shown(value)}", key=key, got=value)
        return float(value)

    def whole(self, value, key: str, low: int, high: int, optional: bool = False) -> int | None:
        """``value`` if it is an integer in ``[low, high]``."""
        if value is None and optional:
            return None
        if isinstance(value, bool) or not isinstance(value, int) or not low <= value <= high:
            self.invalid(key, f"a whole number from {low} to {high}", value)
        return value

    def file_name(self, value, key: str, optional: bool = True) -> str | None:
        """A path relative to the record's folder that stays inside it."""
        if value is None and optional:
            return None
        self.text(value, key)
        parts = PurePosixPath(value).parts
        if PurePosixPath(value).is_absolute() or ".." in parts or "\\" in value:
            self.fail(f"'{key}' must name a file inside the folder, got {shown(value)}", key=key, got=value)
        return value


def json_digest(payload) -> str:
    """SHA-256 (hex) of ``payload`` as sorted-key JSON: the content hash that
    tells a record's inputs from another's.  Values JSON cannot hold (a path,
    an enum) are hashed by their ``str``."""
    return hashlib.sha256(json.dumps(payload, sort_keys=True, default=str).encode()).hexdigest()


def file_digest(path) -> str:
    """SHA-256 (hex) of a file's bytes."""
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()
