"""The part sets (prints.partset): drag-inducer and gear parts in the print material.

Slicing costs about a second per part, so each part set is built and sliced
once per module.
"""

from __future__ import annotations

import math
from dataclasses import replace

import pytest

from geomtools.errors import InvalidDesign
from geomtools.materials import MATERIALS
from geomtools.meshcheck import as_stored, inspect_mesh
from print_cases import HAVE_SLICER, PLA, c_design, entry, needs_slicer
from prints.manifest import write_prints
from prints.partset import di_design_for, di_parts, gear_design_for, gear_parts, print_mesh


def test_a_di_design_takes_its_material_from_the_table():
    design = di_design_for(c_design(), "PETG")
    assert design.material is MATERIALS["petg"] and design.tail.fit_clearance_m == pytest.approx(0.25e-3)
    assert design.to_record()["material"] == {"name": "petg", "density_kg_per_m3": 1270.0}
    assert c_design().material is MATERIALS["tough-2000"]
    with pytest.raises(InvalidDesign, match="must be a Material") as info:
        replace(c_design(), material="pla")
    assert info.value.field == "material"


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
