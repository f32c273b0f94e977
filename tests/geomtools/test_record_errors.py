"""Record refusals carry their parts (file, fault, key, expected, got), and the
record module loads no mesh library."""

import subprocess
import sys
from pathlib import Path

import pytest

from geomtools.records import Fields, RecordFault, RecordFileError, Schema, read_json, read_record

ROOT = Path(__file__).resolve().parents[2]
SCHEMA = Schema("test-record", 1)


def test_importing_the_records_loads_no_mesh_library():
    code = ("import geomtools.records, sys; "
            "assert 'trimesh' not in sys.modules and 'manifold3d' not in sys.modules, "
            "sorted(m for m in sys.modules if m in ('trimesh', 'manifold3d'))")
    subprocess.run([sys.executable, "-c", code], check=True, cwd=ROOT, env={"PYTHONPATH": str(ROOT)})


def refusal(call) -> RecordFileError:
    with pytest.raises(RecordFileError) as err:
        call()
    return err.value


@pytest.mark.parametrize("content, fault, got", [
    (b"", RecordFault.EMPTY, None),
    (b"\xff\xfe{}", RecordFault.NOT_TEXT, "byte 0 is not UTF-8"),
    (b'{"a": ', RecordFault.NOT_JSON, "Expecting value"),
    (b'{"a": NaN}', RecordFault.OTHER, "NaN"),
])
def test_a_file_that_is_no_json_says_why_in_parts(tmp_path, content, fault, got):
    path = tmp_path / "r.json"
    path.write_bytes(content)
    exc = refusal(lambda: read_json(path, "case"))
    assert exc.path == path and exc.fault is fault and exc.got == got and exc.field == "case"
    assert str(exc).startswith(f"{path}: ")


def test_a_json_syntax_error_carries_its_line_and_column(tmp_path):
    path = tmp_path / "r.json"
    path.write_text('{"a": 1,\n "b": }')
    exc = refusal(lambda: read_json(path))
    assert (exc.line, exc.column) == (2, 7)
    assert exc.reason == "is not valid JSON (Expecting value: line 2 column 7; cut short or edited?)"


def test_a_folder_is_unreadable_and_says_it_is_a_folder(tmp_path):
    exc = refusal(lambda: read_json(tmp_path))
    assert exc.fault is RecordFault.UNREADABLE and exc.got == "a folder" and exc.expected == "a regular file"


def test_a_file_of_no_object_or_another_schema(tmp_path):
    path = tmp_path / "r.json"
    path.write_text("[1]")
    exc = refusal(lambda: read_record(path, SCHEMA))
    assert (exc.fault, exc.key, exc.expected, exc.got) == (RecordFault.NOT_OBJECT, "", "an object", "a list")
    path.write_text('{"schema": "other/2"}')
    exc = refusal(lambda: read_record(path, SCHEMA))
    assert (exc.fault, exc.key, exc.expected, exc.got) == (RecordFault.SCHEMA, "schema", "test-record/1", "other/2")
    assert exc.reason == 'is a record of schema "other/2", not "test-record/1"'


@pytest.mark.parametrize("check, key, expected, got, reason", [
    (lambda f: f.text(3, "inputs.name"), "inputs.name", "a non-empty string", 3,
     "'inputs.name' must be a non-empty string, got 3"),
    (lambda f: f.choice("done", "state", ["a", "b"]), "state", "one of a, b", "done",
     "'state' must be one of a, b, got \"done\""),
    (lambda f: f.flag(1, "ok"), "ok", "true or false", 1, "'ok' must be true or false, got 1"),
    (lambda f: f.number("big", "area"), "area", "a finite number", "big", "'area' must be a finite number, got \"big\""),
    (lambda f: f.number(-1, "tip", positive=True), "tip", "positive", -1, "'tip' must be positive, got -1"),
    (lambda f: f.whole(0, "n", 1, 4), "n", "a whole number from 1 to 4", 0,
     "'n' must be a whole number from 1 to 4, got 0"),
    (lambda f: f.invalid("axis", "a unit vector", [0, 2]), "axis", "a unit vector", [0, 2],
     "'axis' must be a unit vector, got [0, 2]"),
])
def test_a_wrong_value_carries_its_key_what_was_expected_and_what_came(tmp_path, check, key, expected, got, reason):
    exc = refusal(lambda: check(Fields(tmp_path / "r.json", "case")))
    assert (exc.fault, exc.key, exc.expected, exc.got, exc.reason) == (RecordFault.VALUE, key, expected, got, reason)


def test_a_missing_key_and_a_key_of_no_object(tmp_path):
    fields = Fields(tmp_path / "r.json")
    exc = refusal(lambda: fields.entry({}, "name", "inputs"))
    assert (exc.fault, exc.key, exc.reason) == (RecordFault.MISSING, "inputs.name", "has no 'inputs.name'")
    exc = refusal(lambda: fields.mapping("x", "design"))
    assert (exc.fault, exc.key, exc.got) == (RecordFault.NOT_OBJECT, "design", "a string")
    assert exc.reason == "'design' holds a string where an object is expected"


def test_other_refusals_keep_their_key_and_value(tmp_path):
    fields = Fields(tmp_path / "r.json")
    exc = refusal(lambda: fields.number(-1, "wall_time_s", nonnegative=True))
    assert (exc.fault, exc.key, exc.got) == (RecordFault.OTHER, "wall_time_s", -1)
    exc = refusal(lambda: fields.file_name("../x", "log"))
    assert (exc.fault, exc.key, exc.got) == (RecordFault.OTHER, "log", "../x")
