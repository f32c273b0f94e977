"""Print-ready parts: materials, printer configs, orientation, checks and the real slicer.

Tests that slice run the real PrusaSlicer (CI installs it, scripts/setup.sh);
they are skipped, with a reason saying what to install, only where the
``prusa-slicer`` binary is absent.  Slicing costs about a second per part, so
the part sets are built and sliced once per module.
"""

from __future__ import annotations

import json
import math
import re
import shutil
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
import trimesh

import prints
from geomtools.errors import InvalidDesign, MissingComponent
from geomtools.export import read_stl
from geomtools.materials import MATERIALS, Material, PrintProcess, get_material
from geomtools.meshcheck import as_stored, inspect_mesh
from geomtools.processes import TERM_GRACE_S, StallBound
from geomtools.records import write_record
from geomtools.solids import rotation_about
from prints.checks import check_printable, min_wall_for
from prints.manifest import ENTRY_KEYS, MANIFEST, SCHEMA, read_manifest, write_prints
from prints.orient import orient_flat, place_on_bed
from prints.partset import (
    PrintPart,
    di_design_for,
    di_parts,
    gear_design_for,
    gear_parts,
    make_part,
    print_mesh,
)
from prints.printers import PRINTERS, get_printer
from prints.slicer import (
    SliceFailed,
    find_slicer,
    parse_duration_s,
    read_gcode_estimates,
    slice_stl,
)
from prints.walls import wall_thickness

HAVE_SLICER = shutil.which("prusa-slicer") is not None
needs_slicer = pytest.mark.skipif(not HAVE_SLICER, reason="PrusaSlicer is not installed "
                                                          "(apt-get install prusa-slicer; CI installs it)")

PLA = MATERIALS["pla"]
MK3S = PRINTERS["prusa-mk3s-like"]


def box(size_mm, at_mm=(0.0, 0.0, 0.0)) -> trimesh.Trimesh:
    """A box of ``size_mm`` (x, y, z), corner at ``at_mm``, returned in metres."""
    size = np.asarray(size_mm, float) * 1e-3
    mesh = trimesh.creation.box(size)
    mesh.apply_translation(size / 2 + np.asarray(at_mm, float) * 1e-3)
    return mesh


def l_shape(thickness_mm=5.0) -> trimesh.Trimesh:
    """An L of legs 40 x 10 and 10 x 30 mm (area 600 mm^2), ``thickness_mm``
    thick, standing on one edge: its L faces are vertical (normals +-y)."""
    leg_a = box((40, thickness_mm, 10))
    leg_b = box((10, thickness_mm, 30))
    return trimesh.boolean.union([leg_a, leg_b], engine="manifold")


def turned(mesh: trimesh.Trimesh, axis=(0.3, -0.5, 0.8), angle=1.1) -> trimesh.Trimesh:
    out = mesh.copy()
    matrix = np.eye(4)
    matrix[:3, :3] = rotation_about(axis, angle)
    out.apply_transform(matrix)
    return out


def c_design(style=2):
    """Rig design "c": 3 ribs, rim 1.55 cm, 12 cm of frame, dome film."""
    from drag_inducers.build import DIDesign
    from drag_inducers.films import FilmDesign
    from drag_inducers.frame import FrameDesign

    return DIDesign(frame=FrameDesign(3, 0.0155, 0.12), film=FilmDesign("dome"), style=style)


# -- materials and printers ------------------------------------------------------
def test_material_presets_carry_documented_values():
    assert PLA.process == "fdm" and PLA.density_kg_per_m3 == 1240.0
    assert PLA.min_wall_m == pytest.approx(MK3S.nozzle_diameter_m)
    assert PLA.fit_clearance_m == pytest.approx(0.2e-3)
    resin = get_material("tough-2000")
    assert resin.process == "resin" and resin.density_kg_per_m3 == 1110.0
    assert resin.fit_clearance_m == pytest.approx(0.1e-3)
    assert get_material("PETG").density_kg_per_m3 == 1270.0
    for material in MATERIALS.values():
        assert get_printer(material.printer).technology == {"fdm": "fff", "resin": "sla"}[material.process]


def test_unknown_material_lists_the_choices():
    with pytest.raises(InvalidDesign, match="petg, pla, tough-2000") as info:
        get_material("nylon")
    assert info.value.field == "material"


@pytest.mark.parametrize("change, field, quoted", [
    ({"density_kg_per_m3": -5.0}, "density_kg_per_m3", "-5.0"),
    ({"fit_clearance_m": 0.2}, "fit_clearance_m", "200 mm"),
    ({"process": "sls"}, "process", "'sls'"),
    ({"exposure_time_s": 8.0}, "exposure_time_s", "8.0"),
    ({"filament_type": None}, "filament_type", "needs filament_type"),
])
def test_material_validation_quotes_the_value(change, field, quoted):
    with pytest.raises(InvalidDesign, match=quoted) as info:
        replace(PLA, **change)
    assert info.value.field == field


def test_one_table_looked_up_by_any_case():
    assert get_material("PLA") is get_material(" pla ") is get_material("Pla") is PLA
    assert get_material("Tough-2000") is MATERIALS["tough-2000"]
    for key, material in MATERIALS.items():
        assert key == material.name == key.lower() and isinstance(material, Material)
    # The frames' own material is in the same table, printable like the others.
    abs_ = get_material("ABS")
    assert abs_.process is PrintProcess.FFF and abs_.density_kg_per_m3 == 1040.0
    assert get_printer(abs_.printer).technology == PrintProcess.FFF.technology == "fff"
    assert PrintProcess.SLA.technology == "sla"


@pytest.mark.parametrize("name", ["nylon", "", "  ", None, 3, "pla2"])
def test_an_unknown_material_is_refused_never_replaced(name):
    with pytest.raises(InvalidDesign) as info:
        get_material(name)
    assert info.value.field == "material"
    assert str(info.value) == (f"unknown print material {name!r}; choose one of abs, petg, pla, tough-2000")


def test_the_process_is_an_enum_that_reads_and_writes_its_string():
    assert replace(PLA, process="fdm") == PLA and replace(PLA, process="fdm").process is PrintProcess.FFF
    assert PLA.process == "fdm" and str(PLA.process) == "fdm"
    record = PLA.to_record()
    assert record["process"] == "fdm" and type(record["process"]) is str
    assert json.loads(json.dumps(record)) == record
    assert set(record) == {"name", "process", "density_kg_per_m3", "min_wall_m", "fit_clearance_m", "printer",
                           "filament_type", "filament_diameter_m", "nozzle_temperature_c", "bed_temperature_c",
                           "bending_strength_Pa", "layer_knockdown"}
    assert "filament_type" not in MATERIALS["tough-2000"].to_record()
    # A material without a bending strength on record leaves both out.
    assert "bending_strength_Pa" not in MATERIALS["petg"].to_record()


@pytest.mark.parametrize("change, field, quoted", [
    ({"density_kg_per_m3": math.nan}, "density_kg_per_m3", "got nan kg/m^3"),
    ({"density_kg_per_m3": "1.24"}, "density_kg_per_m3", "got '1.24'"),
    ({"density_kg_per_m3": 0}, "density_kg_per_m3", "must be positive, got 0 kg/m^3"),
    ({"min_wall_m": 8e-3}, "min_wall_m", "minimum wall 8 mm is implausible"),
    ({"min_wall_m": -4e-4}, "min_wall_m", "minimum wall must be positive, got -0.0004 m"),
    ({"fit_clearance_m": True}, "fit_clearance_m", "fit clearance must be a finite number, got True"),
    ({"nozzle_temperature_c": 0.0}, "nozzle_temperature_c", "must be positive, got 0 deg C"),
    ({"filament_type": "P L A"}, "filament_type", "'P L A'"),
    ({"printer": ""}, "printer", "got ''"),
    ({"name": " "}, "material", "got ' '"),
])
def test_material_validation_names_the_material_and_the_value(change, field, quoted):
    with pytest.raises(InvalidDesign, match=re.escape(quoted)) as info:
        replace(PLA, **change)
    assert info.value.field == field


def test_a_di_design_takes_its_material_from_the_table():
    design = di_design_for(c_design(), "PETG")
    assert design.material is MATERIALS["petg"] and design.tail.fit_clearance_m == pytest.approx(0.25e-3)
    assert design.to_record()["material"] == {"name": "petg", "density_kg_per_m3": 1270.0}
    assert c_design().material is MATERIALS["tough-2000"]
    with pytest.raises(InvalidDesign, match="must be a Material") as info:
        replace(c_design(), material="pla")
    assert info.value.field == "material"


def test_printer_validation_and_material_mismatch():
    with pytest.raises(InvalidDesign, match=r"\(250.0, 210.0, 210.0\) is implausible"):
        replace(MK3S, bed_size_m=(250.0, 210.0, 210.0))
    with pytest.raises(InvalidDesign, match="given twice"):
        replace(MK3S, settings=(("perimeters", "3"),))
    with pytest.raises(InvalidDesign, match="SLA printer"):
        MK3S.slicer_config(MATERIALS["tough-2000"])
    assert min_wall_for(PLA, replace(MK3S, nozzle_diameter_m=0.6e-3)) == pytest.approx(0.6e-3)


def test_slicer_config_is_millimetres_and_complete():
    text = MK3S.slicer_config(PLA)
    settings = dict(line.split(" = ", 1) for line in text.splitlines() if line and not line.startswith("#"))
    assert settings["bed_shape"] == "0x0,250x0,250x210,0x210"
    assert settings["max_print_height"] == "210"
    assert settings["nozzle_diameter"] == "0.4" and settings["layer_height"] == "0.2"
    assert settings["filament_density"] == "1.24" and settings["filament_diameter"] == "1.75"
    assert settings["fill_density"] == "15%"
    sla = dict(line.split(" = ", 1) for line in PRINTERS["sla-145-like"].slicer_config(MATERIALS["tough-2000"])
               .splitlines() if line and not line.startswith("#"))
    assert sla["printer_technology"] == "SLA" and sla["material_density"] == "1.11"


@pytest.mark.parametrize("text, seconds", [("6m 26s", 386), ("1d 2h 3m 4s", 93784), ("45s", 45),
                                           ("2h 0m 0s", 7200)])
def test_duration_parsing(text, seconds):
    assert parse_duration_s(text) == seconds


def test_duration_parsing_refuses_other_text():
    with pytest.raises(ValueError, match="not a PrusaSlicer duration"):
        parse_duration_s("about an hour")


# -- orientation -------------------------------------------------------------------
@pytest.mark.parametrize("pose", ["as made", "turned"])
def test_box_goes_down_on_its_biggest_face(pose):
    mesh = box((10, 20, 30))          # standing on its 10 x 20 face
    if pose == "turned":
        mesh = turned(mesh)
    placed = orient_flat(mesh, MK3S.bed_size_m)
    assert placed.rule == "flat-face"
    np.testing.assert_allclose(placed.mesh.extents, [0.030, 0.020, 0.010], atol=1e-9)
    assert placed.contact_area_m2 == pytest.approx(600e-6, rel=1e-9)
    assert placed.mesh.bounds[0, 2] == pytest.approx(0.0, abs=1e-12)
    centre = placed.mesh.bounds.mean(axis=0)
    np.testing.assert_allclose(centre[:2], [0.125, 0.105], atol=1e-9)
    # The recorded motion is the one applied.
    np.testing.assert_allclose(np.asarray(mesh.vertices) @ placed.rotation.T + placed.translation,
                               placed.mesh.vertices, atol=1e-12)
    assert np.linalg.det(placed.rotation) == pytest.approx(1.0)


@pytest.mark.parametrize("pose", ["on its edge", "turned"])
def test_l_shape_lies_on_its_l_face(pose):
    mesh = l_shape(5.0)
    if pose == "turned":
        mesh = turned(mesh, (1.0, 2.0, 0.5), 2.3)
    placed = orient_flat(mesh)
    assert placed.rule == "flat-face"
    assert placed.mesh.extents[2] == pytest.approx(0.005, abs=1e-9)
    assert placed.contact_area_m2 == pytest.approx(600e-6, rel=1e-6)
    # Long side along x; centred on the origin without a bed.
    assert placed.mesh.extents[0] >= placed.mesh.extents[1]
    np.testing.assert_allclose(placed.mesh.bounds.mean(axis=0)[:2], 0.0, atol=1e-9)


def test_orientation_is_deterministic_and_keeps_a_flat_part_as_it_is():
    mesh = turned(l_shape(), (0.2, 0.9, -0.4), 0.7)
    first, second = orient_flat(mesh), orient_flat(mesh.copy())
    np.testing.assert_array_equal(first.rotation, second.rotation)
    np.testing.assert_array_equal(first.mesh.vertices, second.mesh.vertices)
    flat = box((30, 20, 10))
    kept = orient_flat(flat)
    np.testing.assert_allclose(kept.rotation, np.eye(3), atol=1e-12)


def test_part_that_fits_only_turned_is_turned_on_the_bed():
    mesh = box((200, 240, 5))
    placed, rotation, _ = place_on_bed(mesh, np.eye(3), MK3S.bed_size_m)
    assert placed.extents[0] == pytest.approx(0.240) and placed.extents[1] == pytest.approx(0.200)
    assert MK3S.bed_problems(placed.extents) == []
    assert not np.allclose(rotation, np.eye(3))


# -- walls and the bed -----------------------------------------------------------------
@pytest.mark.parametrize("thickness_mm", [1.0, 3.0])
def test_wall_of_a_plate_is_its_thickness(thickness_mm):
    # Rays from the two 40 x 40 faces cross the plate straight; the 1 % point
    # of the samples falls among them.  1 um covers the start offset arithmetic.
    estimate = wall_thickness(box((40, 40, thickness_mm)))
    assert estimate.misses == 0
    assert estimate.wall_m == pytest.approx(thickness_mm * 1e-3, abs=1e-6)
    assert estimate.min_m == pytest.approx(thickness_mm * 1e-3, abs=1e-6)
    check = check_printable(orient_flat(box((40, 40, thickness_mm))).mesh, "plate", PLA, MK3S)
    assert check.thin_wall_ok and check.ok


def thin_tube() -> trimesh.Trimesh:
    """A 20 mm square tube with 0.3 mm walls, open at both ends."""
    outer = box((20, 20, 20))
    inner = box((19.4, 19.4, 30), at_mm=(0.3, 0.3, -5))
    return trimesh.boolean.difference([outer, inner], engine="manifold")


def test_thin_walled_part_is_flagged_against_the_nozzle():
    placed = orient_flat(thin_tube(), MK3S.bed_size_m)
    check = check_printable(placed.mesh, "tube", PLA, MK3S)
    assert check.watertight and check.fits_bed
    assert check.min_wall_m == pytest.approx(0.3e-3, rel=0.01)
    assert not check.thin_wall_ok
    assert any("walls too thin" in p and "0.4 mm minimum" in p for p in check.problems)
    assert check.wall.share_below(0.4e-3) > 0.9


def test_oversized_part_fails_the_bed_check():
    check = check_printable(orient_flat(box((300, 20, 10)), MK3S.bed_size_m).mesh, "bar", PLA, MK3S)
    assert not check.fits_bed
    assert any("300.0 x 20.0 mm does not fit the 250 x 210 mm bed" in p for p in check.problems)
    # PrusaSlicer itself slices a part taller than its max_print_height; the check does not pass it.
    too_tall = MK3S.bed_problems((0.02, 0.02, 0.25))
    assert len(too_tall) == 1 and "height 250.0 mm exceeds the 210 mm build height" in too_tall[0]
    assert MK3S.bed_problems((0.25, 0.21, 0.21)) == []


def test_sla_supports_count_in_the_height():
    sla = PRINTERS["sla-145-like"]
    assert sla.lift_m == pytest.approx(7e-3)
    assert sla.bed_problems((0.05, 0.05, 0.170)) and not sla.bed_problems((0.05, 0.05, 0.160))


# -- the slicer ----------------------------------------------------------------------
def test_missing_slicer_says_what_to_install(tmp_path):
    with pytest.raises(MissingComponent, match="apt-get install prusa-slicer"):
        find_slicer(tmp_path / "no-such" / "prusa-slicer")
    part = PrintPart("cube", "test", orient_flat(box((10, 10, 10)), MK3S.bed_size_m).mesh, PLA)
    with pytest.raises(MissingComponent, match="apt-get install prusa-slicer"):
        write_prints([part], tmp_path / "out", slicer=tmp_path / "no-such" / "prusa-slicer")
    assert not (tmp_path / "out" / MANIFEST).exists()


@needs_slicer
def test_slicer_failure_carries_its_stderr(tmp_path):
    junk = tmp_path / "junk.stl"
    junk.write_text("solid nothing\nendsolid nothing\n")
    config = tmp_path / "fff.ini"
    config.write_text(MK3S.slicer_config(PLA))
    with pytest.raises(SliceFailed, match="output ends") as info:
        slice_stl(junk, config, tmp_path / "junk.gcode", "fff", PLA.density_g_per_cm3)
    assert info.value.returncode != 0
    assert "junk.stl" in info.value.stderr_tail
    assert not (tmp_path / "junk.gcode").exists()


def test_a_slicer_that_hangs_is_ended_with_what_it_started(tmp_path):
    """A slicer that starts a child and then never writes: ended within its
    bound, reported as hung, and neither process is left."""
    fake = tmp_path / "prusa-slicer"
    pids = tmp_path / "pids"
    fake.write_text(f"#!/bin/sh\nsleep 600 &\necho $$ $! > {pids}\nwait\n")
    fake.chmod(0o755)
    stl = tmp_path / "cube.stl"
    stl.write_text("solid nothing\nendsolid nothing\n")
    t0 = time.monotonic()
    with pytest.raises(SliceFailed, match=r"PrusaSlicer hung slicing cube.stl: no progress for \d"):
        slice_stl(stl, tmp_path / "fff.ini", tmp_path / "cube.gcode", "fff", 1.24, slicer=fake,
                  stall=StallBound(floor_s=1.0, pace_factor=2.0))
    assert time.monotonic() - t0 < 1.0 + 2.0 + TERM_GRACE_S
    for pid in pids.read_text().split():
        assert not Path(f"/proc/{pid}").exists() or "Z" in Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1][:3]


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


def entry(manifest: dict, name: str) -> dict:
    return next(e for e in manifest["parts"] if e["part"] == name)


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


# -- drag-inducer part set -------------------------------------------------------------
def test_di_design_takes_the_material_clearance():
    design = di_design_for(c_design(), "tough-2000")
    assert design.tail.fit_clearance_m == pytest.approx(0.1e-3)
    assert design.material.density_kg_per_m3 == 1110.0


def test_designs_sharing_frame_and_film_share_one_mould():
    parts = di_parts([("c.1", c_design(1)), ("c.2", c_design(2))], PLA)
    assert [p.name for p in parts] == ["c.1-frame", "c.1-mould", "c.1-tail", "c.2-frame", "c.2-tail"]
    assert parts[1].source["used_by"] == ["c.1", "c.2"]


@pytest.fixture(scope="module")
def di_run(tmp_path_factory):
    parts = di_parts([("c.2", c_design(2))], PLA)
    out = tmp_path_factory.mktemp("di-prints")
    return parts, write_prints(parts, out), out


@needs_slicer
def test_di_part_set_slices(di_run):
    parts, manifest, out = di_run
    assert [e["part"] for e in manifest["parts"]] == ["c.2-frame", "c.2-mould", "c.2-tail"]
    for e in manifest["parts"]:
        assert e["sliced"] and e["watertight"] and e["fits_bed"] and e["thin_wall_ok"], e["problems"]
        assert e["problems"] == []
        assert e["print_time_s"] > 0 and e["filament_g"] > 0
        assert (out / e["slicer_output"]).stat().st_size > 0
    frame = entry(manifest, "c.2-frame")
    # The 3-rib frame with rim 1.55 cm spans about 52 x 46 mm and lies flat.
    assert 45.0 < frame["bbox_mm"][0] < 60.0 and frame["bbox_mm"][2] < 7.0
    assert frame["orientation"]["rule"] == "footprint"
    # Its socket takes the 3 mm rod with PLA's 0.2 mm radial clearance.
    assert parts[0].source["socket_bore_radius_m"] == pytest.approx(1.5e-3 + 0.2e-3)
    assert parts[0].source["inputs"]["tail"]["fit_clearance_m"] == pytest.approx(0.2e-3)
    mould = entry(manifest, "c.2-mould")
    assert mould["orientation"]["rule"] == "flat-face"
    assert mould["min_wall_m"] == pytest.approx(3e-3, rel=0.01)
    tail = entry(manifest, "c.2-tail")
    assert 130.0 < tail["bbox_mm"][0] < 160.0 and tail["bbox_mm"][2] < 10.0


@needs_slicer
def test_resin_frame_slices_in_sla_mode(tmp_path):
    frame = di_parts([("c.2", c_design(2))], "tough-2000")[0]
    manifest = write_prints([frame], tmp_path)
    e = entry(manifest, "c.2-frame")
    assert e["sliced"] and e["problems"] == [], e["problems"]
    assert e["printer_profile"] == "sla-145-like" and e["slicer_output"].endswith(".sl1")
    assert manifest["printer"]["technology"] == "sla"
    # Resin used includes supports and pad: more than the part, but not absurdly.
    assert e["mass_kg"] * 1e3 < e["filament_g"] < 20 * e["mass_kg"] * 1e3
    assert e["material_ml"] == pytest.approx(e["filament_g"] / 1.11, rel=1e-9)
    assert 60.0 < e["print_time_s"] < 6 * 3600.0


# -- gear part set -----------------------------------------------------------------
@pytest.fixture(scope="module")
def gear_run(tmp_path_factory):
    from gears.body import BodySpec, Bore, BoreKind
    from gears.pair import GearPairDesign, build_pair

    published = GearPairDesign(0.03, 20, math.radians(14.5), BodySpec(6e-3, Bore(BoreKind.HEX, 5.5e-3)),
                               g0=1.96, slope_per_rad=0.306)
    built = build_pair(gear_design_for(published, PLA))
    parts = gear_parts(built, PLA)
    out = tmp_path_factory.mktemp("gear-prints")
    return built, parts, (write_prints(parts, out) if HAVE_SLICER else None)


def test_gear_bodies_carry_the_material_bore_clearance(gear_run):
    built, parts, _ = gear_run
    assert built.design.body.bore.clearance_m == pytest.approx(PLA.fit_clearance_m)
    assert [p.name for p in parts] == ["gear-driving", "gear-driven"]
    with pytest.raises(InvalidDesign, match="gear_design_for"):
        gear_parts(built, "tough-2000", rebuild=False)


def test_gear_body_stays_closed_anywhere_on_the_bed(gear_run):
    # Regression: a body from build_pair has vertices ~1 nm apart; moved off
    # the origin they merged in the float32 STL and the mesh opened.
    built, _, _ = gear_run
    from geomtools.meshcheck import to_trimesh

    raw = to_trimesh(built.bodies()[0])
    raw.apply_translation((0.125, 0.105, 0.0))
    cleaned = print_mesh(raw, "driving gear")
    assert inspect_mesh(as_stored(cleaned, 1000.0), "driving").watertight
    assert cleaned.volume == pytest.approx(raw.volume, rel=1e-6)


@needs_slicer
def test_gear_bodies_slice(gear_run):
    _, _, manifest = gear_run
    for e in manifest["parts"]:
        assert e["sliced"] and e["watertight"] and e["problems"] == [], e["problems"]
        assert e["orientation"]["rule"] == "flat-face"
        assert e["print_time_s"] > 60 and e["filament_g"] > 0.5
        # Face width 6 mm plus the 2 mm hub boss stands on the bed.
        assert e["bbox_mm"][2] == pytest.approx(8.0, abs=1e-3)
        assert 20.0 < e["bbox_mm"][0] < 50.0


# -- public surface ------------------------------------------------------------------
@pytest.mark.parametrize("name", prints.__all__)
def test_prints_public_names_resolve(name):
    assert getattr(prints, name) is not None


def test_unknown_printer_lists_the_choices():
    with pytest.raises(InvalidDesign, match="prusa-mk3s-like, sla-145-like"):
        get_printer("ender-3")
    assert get_printer(MK3S) is MK3S and get_material(PLA) is PLA
