"""write_record: the schema first, numpy and paths made plain, NaN refused, and the one-row-a-line layout."""

import json
from pathlib import Path

import numpy as np
import pytest

from geomtools.records import Schema, read_record, record_text, write_record

SCHEMA = Schema("aerotail-test", 1)


def test_numpy_and_paths_are_written_as_plain_json(tmp_path):
    record = {"n": np.int64(3), "x": np.float64(0.5), "points": np.arange(3.0), "where": Path("a/b"),
              "nested": [{"k": np.int32(7)}]}
    written = write_record(tmp_path / "r.json", SCHEMA, record)
    assert written == {"schema": "aerotail-test/1", "n": 3, "x": 0.5, "points": [0.0, 1.0, 2.0], "where": "a/b",
                       "nested": [{"k": 7}]}
    assert read_record(tmp_path / "r.json", SCHEMA) == written
    assert next(iter(json.loads((tmp_path / "r.json").read_text()))) == "schema"


@pytest.mark.parametrize("bad", [float("nan"), np.float64("inf"), np.array([1.0, np.nan])])
def test_a_non_finite_number_is_refused_naming_the_file_and_nothing_is_written(tmp_path, bad):
    with pytest.raises(ValueError, match=r"non-finite number .* record r\.json"):
        write_record(tmp_path / "r.json", SCHEMA, {"rows": [{"value": bad}]})
    assert not (tmp_path / "r.json").exists()


def test_rows_per_line_puts_each_row_on_its_own_line_and_reads_back_the_same(tmp_path):
    record = {"results": "cds.csv", "rows": [{"design": f"d{i}", "cd": 1.0 + i, "rank": i + 1} for i in range(3)],
              "agreement": {"spearman": 1.0}}
    text = record_text(SCHEMA, record, rows_per_line=True)
    lines = text.splitlines()
    assert lines[1] == '  "schema": "aerotail-test/1",'
    assert [line.strip().rstrip(",") for line in lines[4:7]] == [json.dumps(row) for row in record["rows"]]
    written = write_record(tmp_path / "r.json", SCHEMA, record, rows_per_line=True)
    assert written == json.loads(text) == {"schema": "aerotail-test/1", **record}


def test_a_record_of_another_schema_is_refused():
    with pytest.raises(ValueError, match="says schema 'other/2'"):
        record_text(SCHEMA, {"schema": "other/2"}, "r.json")
