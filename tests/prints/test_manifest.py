"""The prints folder and its manifest (prints.manifest), with the real slicer.

Slicing costs about a second per part, so the small part set is built and
sliced once per module.
"""

from __future__ import annotations

import json
from dataclasses import replace

import numpy as np
import pytest

from geomtools.errors import InvalidDesign
from geomtools.export import read_stl
from geomtools.records import write_record
from print_cases import MK3S, PLA, box, entry, needs_slicer, thin_tube
from prints.manifest import ENTRY_KEYS, MANIFEST, SCHEMA, read_manifest, write_prints
from prints.partset import make_part
from prints.slicer import read_gcode_estimates


@pytest.fixture(scope="module")
def small_run(tmp_path_factory):
    """A 10 mm cube, a 40 x 30 x 3 mm plate, a thin tube and a bar too long for the bed."""
    out = tmp_path_factory.mktemp("small-prints")
    parts = [make_part("cube", "test", box((10, 10, 10)), PLA),
             make_part("plate", "test", box((40, 30, 3)), PLA),
             make_part("tube", "test", thin_tube(), PLA),
             make_part("bar", "test", box((300, 20, 10)), PLA)]
    seen = []
    manifest = write_prints(parts, out, progress=seen.append)
    return out, parts, manifest, seen


@needs_slicer
def test_cube_slices_to_a_plausible_estimate(small_run):
    out, _, manifest, _ = small_run
    cube = entry(manifest, "cube")
    assert cube["sliced"] and cube["problems"] == []
    assert (out / cube["slicer_output"]).is_file()
    assert 60.0 < cube["print_time_s"] < 3600.0
    # Filament of a 1 cm^3 cube in PLA (1.24 g solid).  Bounds: more than if
    # it were all 15 % infill, less than solid (plus a 1 % skirt allowance).
    # Tighter, a shell model: 2 perimeters ~0.45 mm wide, 5 top and 4 bottom
    # 0.2 mm layers solid, the core at 15 %: 449 mm^3 + 0.15 * 551 mm^3 =
    # 532 mm^3, 0.66 g; PrusaSlicer's overlaps, rounding and skirt stay within 25 %.
    solid_g = 1.24
    assert 0.15 * solid_g < cube["filament_g"] < 1.01 * solid_g + 0.05
    assert cube["filament_g"] == pytest.approx(0.532 * 1.24, rel=0.25)
    assert cube["mass_kg"] == pytest.approx(1.24e-3, rel=1e-6)


@needs_slicer
def test_manifest_keys_and_units(small_run):
    out, parts, manifest, seen = small_run
    # One line per finished part, in order, saying how it ended.
    assert [line.split()[1] for line in seen] == [p.name for p in parts]
    assert seen[0].startswith("part cube sliced, ") and seen[0].endswith(" g")
    assert seen[3].startswith("part bar sliced") is False and "problem" in seen[3]
    on_disk = json.loads((out / MANIFEST).read_text())
    assert on_disk == manifest
    assert [e["part"] for e in manifest["parts"]] == ["cube", "plate", "tube", "bar"]
    for e in manifest["parts"]:
        assert set(ENTRY_KEYS) <= set(e), set(ENTRY_KEYS) - set(e)
        assert (out / e["file"]).is_file()
    plate = entry(manifest, "plate")
    # Millimetres at the boundary: the 40 mm plate reads 40, not 0.04.
    np.testing.assert_allclose(plate["bbox_mm"], [40.0, 30.0, 3.0], atol=1e-6)
    assert plate["volume_m3"] == pytest.approx(3.6e-6, rel=1e-6)
    assert plate["min_wall_m"] == pytest.approx(3e-3, abs=1e-6)
    stl = read_stl(out / plate["file"], "mm")
    np.testing.assert_allclose(stl.extents, [0.040, 0.030, 0.003], atol=1e-8)
    assert stl.bounds[0, 2] == pytest.approx(0.0, abs=1e-9)
    assert manifest["printer"]["name"] == "prusa-mk3s-like"
    assert manifest["printer"]["config"] == "profiles/prusa-mk3s-like+pla.ini"
    assert (out / manifest["printer"]["config"]).read_text() == MK3S.slicer_config(PLA)
    assert manifest["slicer"]["version"].startswith("PrusaSlicer-")


@needs_slicer
def test_failing_parts_are_recorded_not_dropped(small_run):
    _, _, manifest, _ = small_run
    bar = entry(manifest, "bar")
    assert bar["fits_bed"] is False and bar["sliced"] is False
    assert bar["print_time_s"] is None and bar["filament_g"] is None
    assert any("does not fit" in p for p in bar["problems"])
    tube = entry(manifest, "tube")
    assert tube["thin_wall_ok"] is False and any("walls too thin" in p for p in tube["problems"])
    assert manifest["totals"]["with_problems"] == 2


@needs_slicer
def test_every_config_key_reaches_prusaslicer(small_run):
    # PrusaSlicer ignores unknown keys silently: each key written must come
    # back, with its value, in the configuration it prints into the G-code.
    out, _, manifest, _ = small_run
    gcode = (out / entry(manifest, "cube")["slicer_output"]).read_text()
    echoed = dict(line[2:].split(" = ", 1) for line in gcode.splitlines()
                  if line.startswith("; ") and " = " in line)
    for key, value in MK3S.slicer_settings(PLA):
        assert echoed.get(key) == value, (key, value, echoed.get(key))
    assert read_gcode_estimates(out / entry(manifest, "cube")["slicer_output"])[0] > 0


@needs_slicer
def test_rerun_does_not_reslice_but_a_new_profile_does(tmp_path):
    part = make_part("cube", "test", box((10, 10, 10)), PLA)
    first = write_prints([part], tmp_path)
    gcode = tmp_path / entry(first, "cube")["slicer_output"]
    stamp = gcode.stat().st_mtime_ns
    again = write_prints([part], tmp_path)
    assert again["last_run"] == {"sliced": [], "reused": ["cube"]}
    assert gcode.stat().st_mtime_ns == stamp
    assert entry(again, "cube")["print_time_s"] == entry(first, "cube")["print_time_s"]
    denser = replace(MK3S, fill_density=0.4)
    third = write_prints([part], tmp_path, printer=denser)
    assert third["last_run"]["sliced"] == ["cube"]
    assert entry(third, "cube")["filament_g"] > entry(first, "cube")["filament_g"]


def test_printer_must_print_the_material(tmp_path):
    part = make_part("cube", "test", box((10, 10, 10)), PLA)
    with pytest.raises(InvalidDesign, match="choose an FFF printer"):
        write_prints([part], tmp_path, printer="sla-145-like", slice=False)


def test_without_slicing_the_checks_still_run(tmp_path):
    part = make_part("plate", "test", box((40, 30, 3)), PLA)
    manifest = write_prints([part], tmp_path, slice=False)
    plate = entry(manifest, "plate")
    assert plate["sliced"] is False and plate["watertight"] and plate["thin_wall_ok"]
    assert manifest["slicer"] is None


def test_the_manifest_is_a_record_read_back_only_when_usable(tmp_path):
    part = make_part("plate", "test", box((40, 30, 3)), PLA)
    manifest = write_prints([part], tmp_path, slice=False)
    text = (tmp_path / MANIFEST).read_text()
    assert text.startswith('{\n  "schema": "aerotail-prints/1",') and SCHEMA.tag == "aerotail-prints/1"
    assert read_manifest(tmp_path) == manifest == json.loads(text)
    # Anything unusable reads as no manifest: every part is then made anew.
    for bad in ("", '{"schema": "aerotail-prints/1", "parts": [', "[]", '{"parts": []}',
                '{"schema": "aerotail-prints/2", "parts": []}', '{"schema": "aerotail-prints/1", "parts": 3}',
                '{"schema": "aerotail-prints/1", "parts": [], "x": NaN}'):
        (tmp_path / MANIFEST).write_text(bad)
        assert read_manifest(tmp_path) is None, bad
    assert read_manifest(tmp_path / "absent") is None
    write_record(tmp_path / MANIFEST, SCHEMA, {"parts": []})
    assert read_manifest(tmp_path) == {"schema": "aerotail-prints/1", "parts": []}
    again = write_prints([part], tmp_path, slice=False)
    assert entry(again, "plate")["inputs_sha256"] == entry(manifest, "plate")["inputs_sha256"]
