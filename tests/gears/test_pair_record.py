"""A built pair's folder and its record read back (gears.pair_record)."""

import json
import math

import pytest

from gears.meshing import MeshingVerdict
from gears.pair import MESH_CHECK_SCHEMA
from gears.pair_record import MeshingRecord
from geomtools.records import RecordFileError

def test_mesh_check_record_round_trip(published, published_files):
    out, record = published_files
    on_disk = json.loads((out / "mesh_check.json").read_text())
    assert next(iter(on_disk)) == "schema" and on_disk["schema"] == MESH_CHECK_SCHEMA.tag
    assert record == on_disk  # write_pair returns the record as written
    expected = MeshingRecord(
        verdict=MeshingVerdict.MESHES, meshes=True,
        working_range_rad=tuple(published.mesh.working_range_rad),
        pitch_working_range_rad=tuple(published.pitch_working_range_rad),
        driving_teeth=len(published.driving_teeth), driven_teeth=len(published.driven_teeth),
        module_m=published.cutter.module_m, closed=False, reasons=(), warnings=tuple(record["warnings"]),
        files=record["files"])
    assert MeshingRecord.from_record(out / "mesh_check.json") == expected


def _edited(published_files, tmp_path, edit):
    """The published record, changed in place by ``edit``, written under ``tmp_path``."""
    out, _ = published_files
    record = json.loads((out / "mesh_check.json").read_text())
    edit(record)
    path = tmp_path / "mesh_check.json"
    path.write_text(json.dumps(record))
    return path


@pytest.mark.parametrize("edit, words", [
    (lambda r: r.pop("verdict"), "has no 'verdict'"),
    (lambda r: r.update(meshes="yes"), "'meshes' must be true or false"),
    (lambda r: r.update(meshes=False), "'meshes' is false but the verdict is 'meshes'"),
    (lambda r: r.update(verdict="maybe"), "'verdict' must be one of meshes, does not mesh"),
    (lambda r: r.update(schema="aerotail-gear-mesh-check/0"), "is a record of schema"),
    (lambda r: r.pop("schema"), "has no 'schema'"),
    (lambda r: r.update(working_range_rad=None), "is null, but the pair is said to mesh"),
    (lambda r: r.update(working_range_rad=[1.0]), "'working_range_rad' must be a list"),
    (lambda r: r["teeth"]["driven"].pop("teeth"), "has no 'teeth.driven.teeth'"),
    (lambda r: r["teeth"]["driving"].update(teeth=2.5), "'teeth.driving.teeth' must be a whole"),
    (lambda r: r["files"].update(pair_picture="../pair.png"), "must name a file inside the folder"),
    (lambda r: r.update(module_m=math.nan), "holds NaN"),
])
def test_mesh_check_record_refusals(published_files, tmp_path, edit, words):
    path = _edited(published_files, tmp_path, edit)
    with pytest.raises(RecordFileError) as info:
        MeshingRecord.from_record(path)
    assert words in str(info.value)
    assert str(path) in str(info.value)
