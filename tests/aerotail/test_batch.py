"""Many designs to part sets and ci cases: the same files on two workers as
one after another, in order, and a design that fails does not stop the rest."""

import filecmp
import json
from pathlib import Path

from aerotail.batch import write_designs
from drag_inducers.optimise import optimise_frames
from drag_inducers.rig import PUBLISHED_LIMITS, rig_designs


def _designs(names):
    designs = {item.name: item.design for item in rig_designs(optimise_frames(PUBLISHED_LIMITS))}
    return [(name, designs[name]) for name in names]


def _files(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


def test_two_workers_write_the_same_files_as_one(tmp_path):
    designs = _designs(["a.1", "c.2", "e.1"])
    serial = list(write_designs(designs, tmp_path / "serial", jobs=1))
    pooled = list(write_designs(designs, tmp_path / "pooled", jobs=2))
    assert [row.name for row in pooled] == ["a.1", "c.2", "e.1"]
    assert all(row.written for row in serial + pooled), [row.error for row in serial + pooled]
    one, two = _files(tmp_path / "serial"), _files(tmp_path / "pooled")
    assert one.keys() == two.keys() and one == two
    for name in ("a.1", "c.2", "e.1"):
        assert {"design.json", "di.stl", "frame.stl", "tail.stl"} <= set(p.name for p in (tmp_path / "pooled" /
                                                                                          "designs" / name).iterdir())
        case = json.loads((tmp_path / "pooled" / "cases" / name / "case.json").read_text())
        assert case["inputs"]["preset"] == "ci" and case["design"]["inputs"]["style"] == int(name[-1])


def test_a_design_that_cannot_be_written_has_its_error_and_the_others_go_on(tmp_path):
    (tmp_path / "designs").mkdir()
    (tmp_path / "designs" / "c.2").write_text("not a folder")
    rows = list(write_designs(_designs(["a.1", "c.2", "e.1"]), tmp_path, jobs=2))
    assert [row.name for row in rows] == ["a.1", "c.2", "e.1"]
    assert rows[0].written and rows[2].written
    assert not rows[1].written and "InvalidDesign" in rows[1].error and "c.2" in rows[1].error
    assert rows[1].case_folder is None and not (tmp_path / "cases" / "c.2").exists()
    assert filecmp.cmp(rows[0].case_folder / "case.json", tmp_path / "cases" / "a.1" / "case.json")
