"""The design record, design.json: read back as written, and refused, naming the
file and the key, when it lacks what later stages read."""

import json
import re
from pathlib import Path

import pytest

from drag_inducers.build import DIDesign, ShapeDesign, build_di_set, build_shape_set, write_di_set, write_shape_set
from drag_inducers.design_record import DESIGN_SCHEMA, DesignKind, DesignRecord
from drag_inducers.films import FilmDesign
from drag_inducers.frame import FrameDesign
from geomtools.errors import InvalidDesign
from geomtools.records import RecordFileError


@pytest.fixture(scope="module")
def plate_folder(tmp_path_factory) -> Path:
    """A catalogue plate's part set, design.json written by write_shape_set."""
    folder = tmp_path_factory.mktemp("plate")
    write_shape_set(build_shape_set(ShapeDesign("plate", segments=16)), folder, preview=False)
    return folder


def test_a_design_record_reads_back_what_was_written(plate_folder, tmp_path):
    written = json.loads((plate_folder / "design.json").read_text())
    assert next(iter(written)) == "schema" and written["schema"] == DESIGN_SCHEMA.tag == "aerotail-design/1"
    read = DesignRecord.from_record(plate_folder / "design.json")
    assert read == DesignRecord.from_record(plate_folder)          # the folder names its record
    assert read.record == written and read.kind is DesignKind.CATALOGUE_SHAPE
    assert (read.name, read.body_file, read.body_unit) == (plate_folder.name, "di.stl", "mm")
    assert read.frontal_area_m2 == written["frontal_area_m2"] == read.reference_area_m2
    assert read.reference_length_m == written["reference_length_m"]
    assert read.inputs_sha256 is None and read.preview is None and read.frame_mass_kg is None
    assert read.body_path == plate_folder / "di.stl"
    assert read.read_body().volume == pytest.approx(written["files"]["di"]["volume_m3"], rel=1e-6)
    # A T-frame set as a study writes it: stamped, with its preview and frame mass.
    design = DIDesign(frame=FrameDesign(3, 0.0155, 0.12), film=FilmDesign("dome"), segments=12)
    di_set = build_di_set(design)
    di_set.record["inputs_sha256"] = "ab" * 32
    write_di_set(di_set, tmp_path / "c.2")
    framed = DesignRecord.from_record(tmp_path / "c.2")
    assert framed.record == json.loads((tmp_path / "c.2" / "design.json").read_text())
    assert (framed.name, framed.kind, framed.inputs_sha256, framed.preview) == (
        "c.2", DesignKind.T_FRAME, "ab" * 32, "preview.png")
    assert framed.frame_mass_kg == pytest.approx(di_set.record["frame_mass_kg"], rel=1e-12)
    assert framed.record["inputs"]["material"] == {"name": "tough-2000", "density_kg_per_m3": 1110.0}
    massless = dict(framed.record)
    massless.pop("frame_mass_kg")
    (tmp_path / "c.2" / "design.json").write_text(json.dumps(massless))
    with pytest.raises(RecordFileError, match="has no 'frame_mass_kg'"):
        DesignRecord.from_record(tmp_path / "c.2")
    # Values given for the references stand for the record's.
    given = DesignRecord.from_record(plate_folder, reference_area_m2=5e-4, reference_length_m=0.03)
    assert (given.reference_area_m2, given.reference_length_m) == (5e-4, 0.03)


def _changed(plate: Path, folder: Path, change, text=None) -> Path:
    folder.mkdir()
    record = json.loads((plate / "design.json").read_text())
    change(record)
    (folder / "di.stl").write_bytes((plate / "di.stl").read_bytes())
    (folder / "design.json").write_text(text(record) if text else json.dumps(record))
    return folder / "design.json"


@pytest.mark.parametrize("change, field, words", [
    (lambda r: r.pop("schema"), "design", ["has no 'schema'", "aerotail-design/1"]),
    (lambda r: r.update(schema="aerotail-prints/1"), "design", ['"aerotail-prints/1"', '"aerotail-design/1"']),
    (lambda r: r.pop("files"), "design", ["files.di"]),
    (lambda r: r["files"].update(di=[]), "design", ["files.di"]),
    (lambda r: r["files"]["di"].update(file=3), "design", ["'files.di.file'", "got 3"]),
    (lambda r: r["files"]["di"].update(file="../di.stl"), "design", ["'files.di.file'", "inside the folder"]),
    (lambda r: r["files"]["di"].update(unit="inch"), "design", ["'files.di.unit'", '"inch"']),
    (lambda r: r.update(kind="boat"), "design", ["'kind'", '"boat"']),
    (lambda r: r.pop("frontal_area_m2"), "design", ["has no 'frontal_area_m2'"]),
    (lambda r: r.pop("reference_area_m2"), "reference_area_m2", ["'reference_area_m2' is missing"]),
    (lambda r: r.update(reference_area_m2="big"), "reference_area_m2", ["'reference_area_m2'", '"big"']),
    (lambda r: r.update(reference_length_m=-1), "reference_length_m", ["'reference_length_m'", "positive", "-1"]),
    (lambda r: r.update(frame_mass_kg=True), "design", ["'frame_mass_kg'", "true"]),
])
def test_a_design_record_without_what_later_stages_read_is_refused(plate_folder, tmp_path, change, field, words):
    path = _changed(plate_folder, tmp_path / "d", change)
    with pytest.raises(RecordFileError) as info:
        DesignRecord.from_record(path)
    assert info.value.field == field and info.value.path == path
    assert str(info.value).startswith(f"{path}: ")
    for word in words:
        assert word in str(info.value)


def test_a_design_record_file_that_is_no_record_is_refused(plate_folder, tmp_path):
    nan = _changed(plate_folder, tmp_path / "nan", lambda r: None,
                   text=lambda r: json.dumps(r).replace(f'"reference_area_m2": {r["reference_area_m2"]!r}',
                                                         '"reference_area_m2": NaN'))
    assert "NaN" in nan.read_text()
    cases = {nan: "NaN", tmp_path / "absent.json": "no such file", plate_folder / "di.stl": "is an STL file",
             tmp_path: "is a folder without a design record"}
    (tmp_path / "cut.json").write_text('{"schema": "aerotail-design/1", "files": {"di')
    cases[tmp_path / "cut.json"] = "not valid JSON"
    (tmp_path / "object.json").write_text("{}")
    cases[tmp_path / "object.json"] = "it has no 'files.di' entry"
    (tmp_path / "list.json").write_text("[1, 2]")
    cases[tmp_path / "list.json"] = "holds a list"
    for path, words in cases.items():
        with pytest.raises(RecordFileError, match=re.escape(words)) as info:
            DesignRecord.from_record(path)
        assert isinstance(info.value, InvalidDesign) and info.value.field == "design"
    gone = _changed(plate_folder, tmp_path / "gone", lambda r: None)
    (gone.parent / "di.stl").unlink()
    record = DesignRecord.from_record(gone)
    with pytest.raises(RecordFileError, match="names the body 'di.stl', but .* does not exist"):
        record.read_body()
    (gone.parent / "di.stl").write_bytes(b"")
    with pytest.raises(RecordFileError, match=r"its body .*di\.stl: .*empty"):
        record.read_body()
