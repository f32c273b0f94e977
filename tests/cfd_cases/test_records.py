"""The typed records of a case folder: status.json and batch.json read back as written, and refused when broken."""

import json

import pytest

from cfd_cases.records import BATCH_SCHEMA, STATUS_SCHEMA, BatchRecord, CaseState, CaseStatus
from geomtools.records import RecordFileError


def test_a_status_reads_back_as_written(tmp_path):
    status = CaseStatus(CaseState.FAILED, step="snappyHexMesh", reason="snappyHexMesh did not finish meshing",
                        log="log.snappyHexMesh", n_procs=2, inputs_sha256="ab12", openfoam_version="1912",
                        started=1.7e9, wall_time_s=2.5, openfoam_time_s=2.0, step_seconds={"blockMesh": 1.25},
                        slurm={"task": "3_0", "node": "n1", "signal": "TERM"})
    status.write(tmp_path)
    written = json.loads((tmp_path / "status.json").read_text())
    assert list(written)[0] == "schema" and written["schema"] == STATUS_SCHEMA.tag
    assert written["state"] == "failed"
    assert CaseStatus.from_record(tmp_path) == status
    assert CaseStatus.from_record(tmp_path / "never-run") == CaseStatus(CaseState.PENDING)
    assert [state.finished for state in CaseState] == [False, False, True, True, False]


def test_a_batch_record_reads_back_as_written(tmp_path):
    batch = BatchRecord(cases=("/cases/a", "/cases/b"),
                        submissions=({"job_id": "12", "submitted": 1.7e9, "cases": ["/cases/b"],
                                      "log_pattern": "slurm-logs/%A_%a.out"},))
    batch.write(tmp_path / "batch.json")
    assert json.loads((tmp_path / "batch.json").read_text())["schema"] == BATCH_SCHEMA.tag
    assert BatchRecord.from_record(tmp_path / "batch.json") == batch
    assert batch.latest_tasks() == {"/cases/b": ("12", 0, "slurm-logs/12_0.out")}


@pytest.mark.parametrize("content, words", [
    ('{"schema": "aerotail-cfd-batch/1", "state": "failed"}', ["status.json", "schema", "aerotail-cfd-status/1"]),
    ('{"schema": "aerotail-cfd-status/2", "state": "failed"}', ["status.json", "aerotail-cfd-status/2"]),
    ('{"schema": "aerotail-cfd-status/1"}', ["status.json", "'state'"]),
    ('{"schema": "aerotail-cfd-status/1", "state": "converged", "wall_time_s": NaN}', ["status.json", "NaN"]),
    ('{"schema": "aerotail-cfd-status/1", "state": "failed", "n_procs": 0}', ["status.json", "'n_procs'"]),
])
def test_a_status_of_another_schema_or_with_a_bad_field_is_refused(tmp_path, content, words):
    (tmp_path / "status.json").write_text(content)
    with pytest.raises(RecordFileError) as err:
        CaseStatus.from_record(tmp_path)
    for word in words:
        assert word in str(err.value), (word, str(err.value))


@pytest.mark.parametrize("content, words", [
    ('{"schema": "aerotail-cfd-status/1", "kind": "aerotail-cfd-batch", "cases": [], "submissions": []}',
     ["aerotail-cfd-batch/1"]),
    ('{"schema": "aerotail-cfd-batch/1", "kind": "aerotail-cfd-batch", "cases": []}', ["'submissions'"]),
    ('{"schema": "aerotail-cfd-batch/1", "kind": "aerotail-cfd-batch", "cases": [Infinity], "submissions": []}',
     ["Infinity"]),
])
def test_a_batch_record_of_another_schema_or_with_a_bad_field_is_refused(tmp_path, content, words):
    (tmp_path / "batch.json").write_text(content)
    with pytest.raises(RecordFileError) as err:
        BatchRecord.from_record(tmp_path / "batch.json")
    assert err.value.field == "batch_dir"
    for word in words:
        assert word in str(err.value), (word, str(err.value))


def test_records_holding_nan_are_not_written(tmp_path):
    with pytest.raises(ValueError, match="status.json"):
        CaseStatus(CaseState.CONVERGED, wall_time_s=float("nan")).write(tmp_path)
    assert not (tmp_path / "status.json").exists()
