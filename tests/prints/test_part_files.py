"""A print set's STEP, DXF and 3MF files beside its STLs (prints.part_files).

Every STEP is read back by gmsh (not the writer's library), every 3MF by
this package's reader and by PrusaSlicer, which must slice it as it slices
the STL; each part set is written once per module.
"""

from __future__ import annotations

import numpy as np
import pytest

from cad_readers import read_step_gmsh
from geomtools.dxf import DXF_TOL_M, read_dxf_loops
from geomtools.export import read_stl
from geomtools.threemf import read_3mf
from print_cases import PLA, c_design, entry, needs_slicer
from prints.manifest import write_prints
from prints.partset import di_parts, spur_rack_parts
from prints.slicer import slice_stl

ALL = "stl,step,dxf,3mf"


def _files(e: dict) -> dict:
    return {f["format"]: f for f in e["files"]}


@pytest.fixture(scope="module")
def di_set(tmp_path_factory):
    out = tmp_path_factory.mktemp("di-files")
    parts = di_parts([("c.2", c_design(2))], PLA)
    return parts, write_prints(parts, out, slice=False, formats=ALL), out


@pytest.fixture(scope="module")
def spur_set(tmp_path_factory):
    from gears.body import Bore, BoreKind

    out = tmp_path_factory.mktemp("spur-files")
    parts = spur_rack_parts(12, 1.5e-3, np.radians(20.0), 5e-3, Bore(BoreKind.ROUND, 3e-3), 6, PLA)
    return parts, write_prints(parts, out, slice=False, formats=ALL), out


@pytest.fixture(scope="module")
def gear_set(tmp_path_factory):
    """A short non-circular pair (8 pitches over 3/4 turn) in PLA."""
    import math

    from gears.body import BodySpec, Bore, BoreKind
    from gears.pair import GearPairDesign, build_pair
    from prints.partset import gear_design_for, gear_parts

    design = GearPairDesign(0.03, 8, math.radians(20.0), BodySpec(6e-3, Bore(BoreKind.HEX, 5.5e-3)),
                            g0=1.96, slope_per_rad=0.306, turn_rad=0.75 * math.pi)
    parts = gear_parts(build_pair(gear_design_for(design, PLA)), PLA)
    out = tmp_path_factory.mktemp("gear-files")
    return parts, write_prints(parts, out, slice=False, formats=ALL), out


SETS = ["di_set", "spur_set", "gear_set"]


@pytest.mark.parametrize("which", SETS)
def test_every_part_has_each_file_beside_its_stl(which, request):
    parts, manifest, out = request.getfixturevalue(which)
    for e in manifest["parts"]:
        files = _files(e)
        assert list(files) == ["stl", "step", "dxf", "3mf"], e["part"]
        assert e["problems"] == [] and e["file_problems"] == [], e["problems"]
        for fmt, f in files.items():
            if f["file"] is None:
                assert fmt == "dxf" and "no flat outline" in f["note"]
                continue
            assert f["file"] == f"{e['part']}.{fmt}" and (out / f["file"]).is_file()
            assert len(f["sha256"]) == 64


@pytest.mark.parametrize("which", SETS)
def test_step_solids_read_back_as_the_stl_parts(which, request):
    """gmsh sees one solid per part, at the STL's place on the bed, with the
    STL's volume once the STL's facets are accounted for (its stated ratio)."""
    _, manifest, out = request.getfixturevalue(which)
    for e in manifest["parts"]:
        step = _files(e)["step"]
        seen = read_step_gmsh(out / step["file"])
        stl = read_stl(out / e["file"], "mm")
        assert seen.solids == 1 and step["valid"] and step["closed"]
        assert seen.volume_m3 == pytest.approx(step["volume_m3"], rel=1e-6)
        assert abs(seen.volume_m3 * step["stl_volume_ratio"] / stl.volume - 1.0) <= 0.005, e["part"]
        # The solid is the part on the bed: its box is the STL's, but for
        # the facets' sag on round faces (a rod lying on a facet of its STL
        # reaches below it by r (1 - cos(pi / n)): 34 um for the socket's
        # ball here, and under 0.1 mm on every part).
        np.testing.assert_allclose(seen.bbox_min_m, stl.bounds[0], atol=1e-4)
        np.testing.assert_allclose(seen.bbox_max_m, stl.bounds[1], atol=1e-4)


def test_dxf_outlines_of_gears_and_frames(di_set, spur_set, gear_set):
    for parts, manifest, out in (di_set, spur_set, gear_set):
        for e in manifest["parts"]:
            dxf = _files(e)["dxf"]
            if dxf["file"] is None:
                continue
            loops = read_dxf_loops(out / dxf["file"])
            assert list(loops) == [e["part"]] and len(loops[e["part"]]) == dxf["layers"][e["part"]]
            assert dxf["deviation_m"] <= DXF_TOL_M and dxf["points_out"] <= dxf["points_in"]
    kinds = {e["kind"]: _files(e)["dxf"]["file"] is not None
             for _, m, _ in (di_set, spur_set, gear_set) for e in m["parts"]}
    assert kinds == {"di-frame": True, "di-mould": False, "di-tail": False, "spur-pinion": True, "rack": True,
                     "gear-driving": True, "gear-driven": True}


@pytest.mark.parametrize("which", SETS)
def test_3mf_holds_the_stl_mesh_named_in_millimetres(which, request):
    _, manifest, out = request.getfixturevalue(which)
    for e in manifest["parts"]:
        unit, objects = read_3mf(out / _files(e)["3mf"]["file"])
        stl = read_stl(out / e["file"], "mm")
        assert unit == "millimeter" and [name for name, _ in objects] == [e["part"]]
        mesh = objects[0][1]
        assert mesh.volume == pytest.approx(stl.volume, rel=1e-5)
        np.testing.assert_allclose(mesh.bounds, stl.bounds, atol=1e-8)
        assert mesh.bounds[0][2] == pytest.approx(0.0, abs=1e-9)


@needs_slicer
def test_prusaslicer_slices_the_3mf_as_it_slices_the_stl(spur_set, tmp_path):
    _, manifest, out = spur_set
    e = entry(manifest, "spur-pinion")
    config = tmp_path / "pla.ini"
    from prints.printers import get_printer

    config.write_text(get_printer(PLA.printer).slicer_config(PLA))
    results = [slice_stl(out / name, config, tmp_path / f"{name}.gcode", "fff", PLA.density_g_per_cm3)
               for name in (e["file"], _files(e)["3mf"]["file"])]
    stl, threemf = results
    assert threemf.print_time_s == pytest.approx(stl.print_time_s, rel=0.01)
    assert threemf.material_g == pytest.approx(stl.material_g, rel=0.01)


def test_a_rerun_keeps_files_made_from_the_same_stl(di_set):
    parts, manifest, out = di_set
    step = out / _files(entry(manifest, "c.2-frame"))["step"]["file"]
    before = step.stat().st_mtime_ns
    again = write_prints(parts, out, slice=False, formats=ALL)
    assert step.stat().st_mtime_ns == before
    assert [e["files"] for e in again["parts"]] == [e["files"] for e in manifest["parts"]]
    # Asking for less lists less; the STL is always there.
    fewer = write_prints(parts, out, slice=False, formats="3mf")
    assert [list(_files(e)) for e in fewer["parts"]] == [["stl", "3mf"]] * 3


def test_formats_a_print_set_cannot_write_are_refused(di_set, tmp_path):
    from geomtools.errors import InvalidDesign

    parts, _, _ = di_set
    with pytest.raises(InvalidDesign, match="'iges' is not a file format"):
        write_prints(parts[:1], tmp_path, slice=False, formats="stl,iges")
