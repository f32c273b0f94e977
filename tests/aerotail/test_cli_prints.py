"""``aerotail prints`` end to end: a real ``di build`` and ``gears build`` folder, laid flat, checked and sliced.

The builds and the first print sets are made once per module (a DI of
three ribs and a small elliptical pair, the fast ones of the interrupted
rebuild tests), each by the real entry point in a subprocess; PrusaSlicer
slices for real.  The refusals run in process (:func:`cli_helpers.run_error`).
"""

import json
import math
import shutil
from pathlib import Path

import pytest

from aerotail.cli import main
from cli_helpers import run, run_error
from geomtools.export import read_stl
from geomtools.materials import get_material

DI_BUILD = ["di", "build", "--ribs", "3", "--rim", "1cm", "--film", "dome", "--no-preview"]
GEARS_BUILD = ["gears", "build", "--ellipse", "0.2", "--centre-distance", "3cm", "--teeth", "12",
               "--pressure-angle", "20deg", "--no-pictures"]
DI_PARTS = ["di-frame", "di-mould", "di-tail"]
PAIR_PARTS = ["gear-driving", "gear-driven"]
PLA = get_material("pla")


def prints_json(*args):
    proc = run("prints", *args, "--json")
    assert proc.returncode == 0, proc.stderr
    lines = proc.stdout.splitlines()
    assert len(lines) == 1, proc.stdout  # one JSON object and nothing else
    return json.loads(lines[0]), proc


@pytest.fixture(scope="module")
def made(tmp_path_factory):
    root = tmp_path_factory.mktemp("prints")
    shape = ["di", "shape", "plate", "--perimeter", "8cm", "--no-preview"]
    for args, out in ((DI_BUILD, "di"), (GEARS_BUILD, "pair"), (shape, "plate")):
        proc = run(*args, "--out", str(root / out), "--json")
        assert proc.returncode == 0, proc.stderr
    di, _ = prints_json(str(root / "di"), "--out", str(root / "di-prints"))
    pair, _ = prints_json(str(root / "pair"), "--out", str(root / "pair-prints"), "--formats", "stl,dxf")
    return root, di, pair


def manifest(folder: Path) -> dict:
    return json.loads((folder / "manifest.json").read_text())


def files_of(folder: Path) -> dict[str, bytes]:
    return {p.relative_to(folder).as_posix(): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


def assert_checked_and_sliced(folder: Path, entry: dict) -> None:
    """One manifest entry: every check passed, sliced, its files there; the STL in millimetres."""
    assert entry["problems"] == [], entry["problems"]
    assert entry["watertight"] and entry["fits_bed"] and entry["thin_wall_ok"]
    assert entry["min_wall_m"] >= entry["required_wall_m"] > 0
    assert entry["sliced"] is True
    assert entry["print_time_s"] > 60 and entry["filament_g"] > 0.1
    gcode = folder / entry["slicer_output"]
    assert gcode.suffix == ".gcode" and gcode.stat().st_size > 10_000
    assert (folder / entry["slicer_config"]).is_file()
    stl = read_stl(folder / entry["file"], "mm")
    assert stl.is_watertight
    # The STL holds millimetres: read as such it has the manifest's volume (m^3) and bounding box (mm).
    assert stl.volume == pytest.approx(entry["volume_m3"], rel=1e-6)
    assert (stl.bounds[1] - stl.bounds[0]) * 1e3 == pytest.approx(entry["bbox_mm"], abs=1e-3)
    assert stl.bounds[0][2] == pytest.approx(0.0, abs=1e-9)  # laid flat on the bed
    assert entry["mass_kg"] == pytest.approx(entry["volume_m3"] * PLA.density_kg_per_m3, rel=1e-12)


def test_a_di_folder_prints_its_frame_mould_and_tail_checked_and_sliced(made):
    root, record, _ = made
    out = root / "di-prints"
    m = manifest(out)
    assert [e["part"] for e in m["parts"]] == DI_PARTS
    assert [e["kind"] for e in m["parts"]] == ["di-frame", "di-mould", "di-tail"]
    for entry in m["parts"]:
        assert_checked_and_sliced(out, entry)
    assert m["printer"]["name"] == "prusa-mk3s-like" and m["slicer"]["version"].startswith("PrusaSlicer")
    assert m["totals"]["parts"] == 3 and m["totals"]["sliced"] == 3 and m["totals"]["with_problems"] == 0
    # The parts are the design's own: PLA's fit clearance (0.2 mm) is the design's, so the
    # frame and the tail hold the volumes di build measured on them.
    design = json.loads((root / "di" / "design.json").read_text())
    volumes = {e["kind"]: e["volume_m3"] for e in m["parts"]}
    assert volumes["di-frame"] == pytest.approx(design["frame_volume_m3"], rel=1e-6)
    assert volumes["di-tail"] == pytest.approx(design["tail_volume_m3"], rel=1e-6)
    # --json: the same parts in SI (kilograms of filament, metres of bounding box).
    assert [p["part"] for p in record["parts"]] == DI_PARTS
    for part, entry in zip(record["parts"], m["parts"]):
        assert part["filament_kg"] == pytest.approx(entry["filament_g"] * 1e-3)
        assert part["bbox_m"] == pytest.approx([v * 1e-3 for v in entry["bbox_mm"]])
        assert part["kept"] is False
    assert record["kept"] == [] and record["note"] is None


def _keys(value):
    if isinstance(value, dict):
        for key, item in value.items():
            yield key
            yield from _keys(item)
    elif isinstance(value, list):
        for item in value:
            yield from _keys(item)


def test_json_is_si(made):
    _, record, pair = made
    for rec in (record, pair):
        stray = [key for key in _keys(rec) if key.endswith(("_mm", "_g", "_ml"))]
        assert stray == []


def test_a_gear_pair_folder_prints_both_bodies_with_the_bores_opened_for_the_material(made):
    root, _, record = made
    out = root / "pair-prints"
    m = manifest(out)
    assert [e["part"] for e in m["parts"]] == PAIR_PARTS
    for entry in m["parts"]:
        assert_checked_and_sliced(out, entry)
        assert entry["source"]["design"]["bore_clearance_m"] == pytest.approx(PLA.fit_clearance_m)
        assert [f["format"] for f in entry["files"]] == ["stl", "dxf"]
        assert (out / f"{entry['part']}.dxf").stat().st_size > 1000
    built = json.loads((root / "pair" / "mesh_check.json").read_text())
    assert built["design"]["bore_clearance_m"] == pytest.approx(0.1e-3)  # gears build's own, replaced above
    assert record["source"] == f"the gear pair in {root / 'pair'}"


def test_a_rerun_keeps_every_slice_and_every_file_byte_for_byte(made, tmp_path):
    root, _, _ = made
    out = tmp_path / "again"
    shutil.copytree(root / "di-prints", out)
    (out / "notes.txt").write_text("my notes\n")
    before = files_of(out)
    record, _ = prints_json(str(root / "di"), "--out", str(out))
    assert record["kept"] == DI_PARTS
    after = files_of(out)
    assert sorted(after) == sorted(before)
    changed = sorted(name for name in after if after[name] != before[name])
    assert changed == ["manifest.json"]  # its last_run and each entry's "reused" say what was kept
    old, new = json.loads(before["manifest.json"]), json.loads(after["manifest.json"])
    assert new["last_run"] == {"sliced": [], "reused": DI_PARTS}
    for a, b in zip(old["parts"], new["parts"], strict=True):
        assert {**a, "reused": True} == b
    assert ({k: v for k, v in old.items() if k not in ("parts", "last_run")}
            == {k: v for k, v in new.items() if k not in ("parts", "last_run")})


def test_overwrite_slices_again_and_a_smaller_set_leaves_no_file_of_the_earlier_one(made, tmp_path):
    root, _, _ = made
    out = tmp_path / "over"
    shutil.copytree(root / "pair-prints", out)
    record, _ = prints_json(str(root / "di"), "--out", str(out), "--no-slice", "--overwrite")
    assert record["sliced"] is False and record["kept"] == []
    assert sorted(files_of(out)) == ["di-frame.stl", "di-mould.stl", "di-tail.stl", "manifest.json",
                                     "profiles/prusa-mk3s-like+pla.ini"]
    for part in record["parts"]:
        assert part["sliced"] is False and part["print_time_s"] is None and part["problems"] == []


def test_the_summary_is_worded(made, tmp_path):
    root, _, _ = made
    out = tmp_path / "worded"
    shutil.copytree(root / "di-prints", out)
    proc = run("prints", str(root / "di"), "--out", str(out))
    assert proc.returncode == 0, proc.stderr
    text = proc.stdout
    for words in ("part", "material", "mass g", "filament g", "print time", "checks passed", *DI_PARTS,
                  "all 3 parts", "3 of 3", "prusa-mk3s-like", "mass is the solid part"):
        assert words in text, words
    for raw in ("None", "null", "_kg", "_m3", "filament_g", "print_time_s", "True", "False"):
        assert raw not in text, raw
    # Print times in words: the mould, the largest part, takes an hour or more.
    mould = next(e for e in manifest(out)["parts"] if e["part"] == "di-mould")
    minutes = round(mould["print_time_s"] / 60)
    assert f"{minutes // 60} h {minutes % 60:02d} min" in text if minutes >= 60 else f"{minutes} min" in text


def test_a_pinion_and_rack_come_with_a_pair_only(made, tmp_path):
    root, _, _ = made
    record, _ = prints_json(str(root / "pair"), "--out", str(tmp_path / "leg"), "--no-slice",
                            "--pinion-teeth", "12", "--pinion-module", "1.5mm", "--rack-teeth", "10")
    parts = {p["part"]: p for p in record["parts"]}
    assert list(parts) == [*PAIR_PARTS, "leg-pinion", "leg-rack"]
    assert all(p["problems"] == [] for p in parts.values())
    entry = next(e for e in manifest(tmp_path / "leg")["parts"] if e["part"] == "leg-rack")
    assert entry["source"]["rack_length_m"] == pytest.approx(10 * math.pi * 1.5e-3)
    assert entry["source"]["thickness_m"] == pytest.approx(6e-3)  # the pair's face width


@pytest.mark.parametrize("name, words", [
    ("empty", "DESIGN_OR_PAIR_DIR '{root}/empty': is no DI or gear pair folder: it holds neither design.json "
              "(aerotail di build) nor mesh_check.json (aerotail gears build)"),
    ("missing", "DESIGN_OR_PAIR_DIR '{root}/missing': no such folder"),
    ("afile.txt", "DESIGN_OR_PAIR_DIR '{root}/afile.txt': is a file, not a DI or gear pair folder"),
    ("di-prints", "is no DI or gear pair folder"),
    ("plate", "DESIGN_OR_PAIR_DIR '{root}/plate': is a catalogue-shape part set (aerotail di shape), not a T-frame "
              "DI (aerotail di build) or a gear pair (aerotail gears build): it has no print set"),
])
def test_a_folder_that_is_no_di_or_pair_is_refused_in_one_line(made, capsys, name, words):
    root, _, _ = made
    (root / "empty").mkdir(exist_ok=True)
    (root / "afile.txt").write_text("a file\n")
    out = root / "never"
    line = run_error(capsys, ["prints", str(root / name), "--out", str(out)])
    assert words.format(root=root) in line
    assert not out.exists()


def test_an_edited_design_record_is_refused(made, tmp_path, capsys):
    root, _, _ = made
    shutil.copytree(root / "di", tmp_path / "di")
    path = tmp_path / "di" / "design.json"
    record = json.loads(path.read_text())
    record["inputs"]["frame"]["rib_m"] = 0.05
    path.write_text(json.dumps(record))
    line = run_error(capsys, ["prints", str(tmp_path / "di"), "--out", str(tmp_path / "out")])
    assert f"{path}: 'inputs.frame.rib_m' is 0.05, but the design it describes writes 0.03" in line
    assert not (tmp_path / "out").exists()


def test_another_commands_folder_is_refused_and_left_as_it_was_unless_overwrite(made, capsys, tmp_path):
    root, _, _ = made
    before = files_of(root / "pair")
    line = run_error(capsys, ["prints", str(root / "di"), "--out", str(root / "pair")])
    assert line == (f"aerotail: error: --out: {root / 'pair'} holds a gear pair of 'aerotail gears build' "
                    f"(mesh_check.json), not a print set folder; choose another folder or overwrite it (--overwrite)")
    assert files_of(root / "pair") == before
    out = tmp_path / "pair"
    shutil.copytree(root / "pair", out)
    assert main(["prints", str(root / "di"), "--out", str(out), "--no-slice", "--overwrite", "--json"]) == 0
    assert sorted(files_of(out)) == ["di-frame.stl", "di-mould.stl", "di-tail.stl", "manifest.json",
                                     "profiles/prusa-mk3s-like+pla.ini"]


def test_a_print_set_is_refused_by_another_command(made, capsys, tmp_path):
    root, _, _ = made
    out = tmp_path / "set"
    shutil.copytree(root / "di-prints", out)
    line = run_error(capsys, [*DI_BUILD, "--out", str(out)])
    assert f"--out: {out} holds a print set of 'aerotail prints' (manifest.json), not a T-frame DI" in line
    assert (out / "manifest.json").is_file() and not (out / "design.json").exists()


@pytest.mark.parametrize("args, words", [
    (["--pinion-teeth", "12"], "--pinion-teeth: {root}/di is a DI's folder: a pinion and rack are printed with "
                               "a gear pair"),
    (["--rack-teeth", "5"], "--rack-teeth: applies with --pinion-teeth only"),
    (["--material", "wood"], "--material 'wood': unknown print material 'wood'"),
    (["--formats", "iges"], "--formats 'iges'"),
])
def test_options_are_refused_in_one_line(made, capsys, args, words):
    root, _, _ = made
    line = run_error(capsys, ["prints", str(root / "di"), "--out", str(root / "never"), *args])
    assert words.format(root=root) in line
    assert not (root / "never").exists()
