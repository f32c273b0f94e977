"""STEP solids and DXF outlines of the gear parts (gears.cad, gears.cad_files, the writers).

Every STEP file is read back by gmsh's OpenCASCADE import (``cad_readers``),
not by the writer; every DXF file by ``read_dxf_loops``.  The parts are the
short non-circular pair of ``conftest.py`` (an open pair: the hub shows
round its teeth's fan, so its solids take the boolean path) and an
18-tooth spur gear of module 1 mm with a round bore and its 4-tooth rack
(the hub inside the teeth: every face made directly).

Recurring numbers in the tolerances:

- 0.5 %: :data:`geomtools.cad.STEP_VOLUME_TOL`, what the writers hold a
  solid to.  gmsh integrates volumes with OCCT's default rule, which strays
  on spline faces (measured 0.02 % on these parts); the writers' own
  volume is integrated over each span and is within 0.03 % of the STL's;
- 10 um on bounding boxes: the splines stray at most 5 um from the STL's
  polylines, the true circles 2.8 um from its 96-gons, and gmsh boxes a
  spline by its control polygon;
- 5 um: :data:`geomtools.cad.SPLINE_TOL_M` and :data:`geomtools.dxf.DXF_TOL_M`.
"""

import functools
import math
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import trimesh
from manifold3d import CrossSection

from cad_readers import curve_points_gmsh, distances_to_loop, read_step_gmsh
from gears import cad
from gears.body import BodySpec, Bore, BoreKind, gear_body
from gears.cad_files import GEAR_FORMATS
from gears.pair import PAIR_OUTPUT, write_pair
from gears.rack import RackCutter
from gears.spur import SPUR_OUTPUT, spur_gear, write_spur
from geomtools.cad import SPLINE_TOL_M, STEP_VOLUME_TOL, solid_report, solid_volume_m3
from geomtools.dxf import DXF_TOL_M, read_dxf_loops
from geomtools.errors import InvalidDesign
from geomtools.formats import FileFormat
from geomtools.records import file_digest
from geomtools.solids import placed, rotation_z

MM = 1e-3
DEG = math.pi / 180.0
#: The pair's files as written before STEP and DXF existed (pictures off).
PAIR_STL_FILES = {"driving.stl", "driven.stl", "pitch_curves.csv", "driving_profile.csv",
                  "driven_profile.csv", "mesh_check.json"}
SPUR_STL_FILES = {"profile.csv", "gear.stl", "rack_profile.csv", "rack.stl", "gear.json"}
RACK_TEETH = 4
BOX_TOL_M = 10e-6


def inv(x):
    """Involute function."""
    return np.tan(x) - x


@functools.cache
def gmsh_read(path):
    """``read_step_gmsh``, once per file."""
    return read_step_gmsh(path)


def stl_mesh(path):
    """An STL (millimetres) as a trimesh in metres."""
    mesh = trimesh.load(path, force="mesh")
    mesh.apply_scale(MM)
    return mesh


def gmsh_cylinders(path):
    """Radii (m) of the cylindrical surfaces of a STEP file, as gmsh sees them:
    the distance of each surface's points from the z axis (min, max)."""
    import gmsh

    gmsh.initialize(interruptible=False)
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.option.setString("Geometry.OCCTargetUnit", "MM")
        gmsh.model.occ.importShapes(str(path))
        gmsh.model.occ.synchronize()
        radii = []
        for _, tag in gmsh.model.getEntities(2):
            if gmsh.model.getType(2, tag) != "Cylinder":
                continue
            low, high = gmsh.model.getParametrizationBounds(2, tag)
            uv = np.array([(u, v) for u in np.linspace(low[0], high[0], 7)
                           for v in np.linspace(low[1], high[1], 3)]).ravel()
            xyz = np.array(gmsh.model.getValue(2, tag, uv)).reshape(-1, 3) * MM
            r = np.hypot(xyz[:, 0], xyz[:, 1])
            radii.append((float(r.min()), float(r.max())))
    finally:
        gmsh.finalize()
    return radii


@pytest.fixture(scope="module")
def pair_files(short_pair, tmp_path_factory):
    """The short pair written with every format: (folder, record, seconds)."""
    out = tmp_path_factory.mktemp("pair_cad") / "pair"
    start = time.perf_counter()
    record = write_pair(short_pair, out, pictures=False, formats="stl,step,dxf")
    return out, record, time.perf_counter() - start


@pytest.fixture(scope="module")
def spur():
    cutter = RackCutter(1 * MM, 20 * DEG, backlash_m=0.1 * MM)
    return spur_gear(18, cutter, BodySpec(4 * MM, Bore(BoreKind.ROUND, 3 * MM)))


@pytest.fixture(scope="module")
def spur_files(spur, tmp_path_factory):
    """The spur gear and its rack written with every format: (folder, record)."""
    out = tmp_path_factory.mktemp("spur_cad") / "gear"
    return out, write_spur(spur, out, rack_teeth=RACK_TEETH, formats=["step", "dxf"])


def entries(record):
    return {entry["file"]: entry for entry in record["part_files"]}


# -- the solids ------------------------------------------------------------------------------------
PARTS = [("pair", "driving"), ("pair", "driven"), ("spur", "gear"), ("spur", "rack")]


@pytest.mark.parametrize("folder, name", PARTS, ids=[name for _, name in PARTS])
def test_step_solid_is_its_stl_body(folder, name, request):
    out, record = request.getfixturevalue(f"{folder}_files")[:2]
    entry = entries(record)[f"{name}.step"]
    assert entry["valid"] and entry["closed"] and entry["solids"] == 1
    assert entry["deviation_m"] <= SPLINE_TOL_M
    stl = stl_mesh(out / f"{name}.stl")
    assert stl.is_watertight
    # The writer's volume (integrated over each span) and the gap it records.
    assert entry["volume_m3"] / stl.volume - 1.0 == pytest.approx(entry["volume_gap"], abs=1e-6)
    assert abs(entry["volume_gap"]) <= 3e-4
    # A second reader: one solid, the STL's volume and box.
    seen = gmsh_read(out / f"{name}.step")
    assert seen.solids == 1
    assert seen.volume_m3 == pytest.approx(stl.volume, rel=STEP_VOLUME_TOL)
    np.testing.assert_allclose(seen.bbox_min_m, stl.bounds[0], atol=BOX_TOL_M)
    np.testing.assert_allclose(seen.bbox_max_m, stl.bounds[1], atol=BOX_TOL_M)


def test_pair_assembly_places_both_gears_as_they_mesh(short_pair, pair_files):
    out, record, _ = pair_files
    entry = entries(record)["pair.step"]
    assert entry["valid"] and entry["closed"] and entry["solids"] == 2
    seen = gmsh_read(out / "pair.step")
    assert seen.solids == 2
    volumes = {name: stl_mesh(out / f"{name}.stl").volume for name in ("driving", "driven")}
    np.testing.assert_allclose(sorted(seen.volumes_m3), sorted(volumes.values()), rtol=STEP_VOLUME_TOL)
    # The poses are GearPair.pose's at theta = 0 (the pictures' and the mesh check's).
    poses = cad.pair_poses(short_pair)
    drive, driven = short_pair.pose(0.0)
    np.testing.assert_allclose(poses["driving"].apply(single(short_pair.driving_outline)), drive, atol=1e-12)
    np.testing.assert_allclose(poses["driven"].apply(single(short_pair.driven_outline)), driven, atol=1e-12)
    assert poses["driven"].centre_m == (pytest.approx(0.03, abs=1e-15), 0.0)
    # The assembly's box is the union of the STLs posed so.
    boxes = []
    for name in ("driving", "driven"):
        mesh = stl_mesh(out / f"{name}.stl")
        pose = poses[name]
        c, s = math.cos(pose.angle_rad), math.sin(pose.angle_rad)
        mesh.apply_transform([[c, -s, 0, pose.centre_m[0]], [s, c, 0, pose.centre_m[1]], [0, 0, 1, 0],
                              [0, 0, 0, 1]])
        boxes.append(mesh.bounds)
    np.testing.assert_allclose(seen.bbox_min_m, np.min([box[0] for box in boxes], axis=0), atol=BOX_TOL_M)
    np.testing.assert_allclose(seen.bbox_max_m, np.max([box[1] for box in boxes], axis=0), atol=BOX_TOL_M)
    # Posed so, the bodies touch nowhere (the pair meshes with backlash).
    bodies = short_pair.bodies()
    posed = [placed(body, rotation_z(poses[name].angle_rad), np.array([*poses[name].centre_m, 0.0]), name)
             for name, body in zip(("driving", "driven"), bodies)]
    assert (posed[0] ^ posed[1]).volume() == 0.0
    with pytest.raises(InvalidDesign, match="'driving' and 'driven', not 'idler'"):
        cad.pair_solid(short_pair, "idler")


def single(section):
    from gears.teeth import single_contour

    return single_contour(section, "outline")


def test_round_parts_are_true_cylinders(short_pair, spur, pair_files, spur_files):
    hub = short_pair.design.body.hub_radius_m
    # The pair's hub shows round its teeth's fan: the boss and those
    # stretches of the outline are one cylinder of the hub's radius.
    radii = gmsh_cylinders(pair_files[0] / "driving.step")
    assert radii and all(r == pytest.approx((hub, hub), abs=1e-9) for r in radii)
    bore = spur.body_spec.bore.size_m / 2.0 + spur.body_spec.bore.clearance_m
    radii = sorted(gmsh_cylinders(spur_files[0] / "gear.step"))
    assert [r[0] for r in radii] == pytest.approx([bore, spur.body_spec.hub_radius_m], abs=1e-9)
    assert all(low == pytest.approx(high, abs=1e-9) for low, high in radii)


def test_spur_step_flank_is_the_involute(spur, spur_files):
    """The flanks of the gear's outline (the edges at z = c, where the
    chamfer stair reaches the full outline) against the textbook involute
    at three radii between the form circle and the tip."""
    out, record = spur_files
    m, alpha, z = record["module_m"], record["pressure_angle_rad"], record["teeth"]
    r, rb = record["pitch_radius_m"], record["base_radius_m"]
    tp = record["tooth_thickness_at_pitch_m"]
    c = spur.body_spec.chamfer_m
    curves = [p[:, :2] for p in curve_points_gmsh(out / "gear.step", samples=60)
              if np.all(np.abs(p[:, 2] - c) < 1e-9)]
    for R in np.linspace(r - 0.25 * m, r + 0.9 * m, 3):
        expected = tp / (2 * r) + inv(alpha) - inv(math.acos(rb / R))
        # Where each curve crosses the circle of radius R (between samples,
        # a few micrometres apart), as the half angle from its tooth's centre.
        half = {}
        for points in curves:
            radius = np.hypot(*points.T)
            for i in np.flatnonzero((radius[:-1] - R) * (radius[1:] - R) < 0.0):
                w = (R - radius[i]) / (radius[i + 1] - radius[i])
                x, y = (1 - w) * points[i] + w * points[i + 1]
                angle = math.atan2(y, x)
                tooth = round(angle * z / (2 * math.pi))
                side = (tooth % z, angle > tooth * 2 * math.pi / z)
                # The outermost crossing of each flank is the outline's (the
                # stair's inner step meets the same plane a third of a chamfer inside).
                half[side] = max(half.get(side, 0.0), abs(angle - tooth * 2 * math.pi / z))
        assert len(half) == 2 * z
        error_m = (np.array(list(half.values())) - expected) * R
        assert error_m.min() >= -0.05e-6 and error_m.max() <= SPLINE_TOL_M, (R, error_m.min(), error_m.max())


def test_rack_step_is_the_extruded_rack(spur, spur_files):
    out, _ = spur_files
    cutter = spur.cutter
    seen = gmsh_read(out / "rack.step")
    outline = cutter.mating_rack_outline(RACK_TEETH)
    x, y = outline.T
    area = 0.5 * abs(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))
    # Straight lines only: exact, to the reader's integration.
    assert seen.volume_m3 == pytest.approx(area * spur.body_spec.thickness_m, rel=1e-9)
    p = cutter.pitch_m
    np.testing.assert_allclose(seen.bbox_min_m, [-p / 2, -cutter.dedendum_m - 2 * cutter.module_m, 0.0], atol=1e-9)
    np.testing.assert_allclose(seen.bbox_max_m, [(RACK_TEETH - 0.5) * p, cutter.addendum_m,
                                                 spur.body_spec.thickness_m], atol=1e-9)


TOY_CASES = {
    # hub wall under the chamfer: the bore lies outside the innermost layer and is cut
    "bore cut": dict(bore_mm=3.0, hub_wall_m=0.25 * MM, hub_length_m=2 * MM),
    # the bore made with the stair, the boss joined as a tube
    "boss tube": dict(bore_mm=3.0, hub_wall_m=2 * MM, hub_length_m=2 * MM),
    # no boss: no boolean at all
    "no boss": dict(bore_mm=3.0, hub_wall_m=2 * MM, hub_length_m=0.0),
    # a hub of 10.1 mm: its STL's 96-gon strays 5.4 um from the true circle
    "large hub": dict(bore_mm=16.0, hub_wall_m=2 * MM, hub_length_m=2 * MM),
}


@pytest.mark.parametrize("case", TOY_CASES)
def test_body_solid_where_the_hub_shows_in_the_outline(case):
    """A toy outline whose hub disk shows round a sector of teeth, as on
    an open pair, through each path of body_solid."""
    kw = dict(TOY_CASES[case])
    bore_mm = kw.pop("bore_mm")
    spec = BodySpec(3 * MM, Bore(BoreKind.ROUND, bore_mm * MM), chamfer_m=0.3 * MM, **kw)
    hub = spec.hub_radius_m
    angles = np.linspace(-0.6, 0.6, 40)
    tip = 25 * MM * np.column_stack([np.cos(angles), np.sin(angles)])
    outline = CrossSection([np.vstack([[0.0, 0.0], tip])]) + CrossSection.circle(hub, 96)
    shape, deviation = cad.body_solid(outline, spec, case)
    report = solid_report(shape, case)
    assert report.valid and report.closed and report.solids == 1
    assert solid_volume_m3(shape) == pytest.approx(gear_body(outline, spec).volume(), rel=1e-3)
    # The boss and the hub arcs are true circles: the deviation counts the
    # STL's 96-gon, which stays within the splines' 5 um up to a 9.3 mm hub.
    sagitta = hub * (1.0 - math.cos(math.pi / 96))
    assert deviation >= sagitta * (1.0 - 1e-9)
    if case == "large hub":
        assert deviation == pytest.approx(sagitta, rel=1e-6) and deviation > SPLINE_TOL_M
    else:
        assert deviation <= SPLINE_TOL_M


# -- the outlines ----------------------------------------------------------------------------------
def check_outline(drawn, cut):
    """A DXF loop against the cut outline it was reduced from."""
    assert np.all(distances_to_loop(cut, drawn) <= DXF_TOL_M * (1 + 1e-9))
    assert np.all(distances_to_loop(drawn, cut) <= 1e-12)


def test_pair_dxf_outlines_are_the_cut_outlines(short_pair, pair_files):
    out, record, _ = pair_files
    bore = short_pair.design.body.bore
    for name, section in (("driving", short_pair.driving_outline), ("driven", short_pair.driven_outline)):
        entry = entries(record)[f"{name}.dxf"]
        assert entry["tolerance_m"] == DXF_TOL_M and entry["layers"] == {name: 2}
        assert entry["points_out"] < entry["points_in"]
        loops = read_dxf_loops(out / f"{name}.dxf")  # every entity a closed polyline, in mm
        assert list(loops) == [name] and len(loops[name]) == 2
        outline, hole = loops[name]
        check_outline(outline, single(section))
        # The hexagon's corners on the bore's circumradius, opened by the clearance.
        assert len(hole) == 6
        np.testing.assert_allclose(np.hypot(*hole.T), bore.circumradius_m, rtol=1e-12)
    # pair.dxf: both layers, posed as they mesh.
    loops = read_dxf_loops(out / "pair.dxf")
    drive, driven = short_pair.pose(0.0)
    check_outline(loops["driving"][0], drive)
    check_outline(loops["driven"][0], driven)
    np.testing.assert_allclose(np.hypot(loops["driven"][1][:, 0] - 0.03, loops["driven"][1][:, 1]),
                               bore.circumradius_m, rtol=1e-9)


def test_spur_and_rack_dxf_outlines(spur, spur_files):
    out, record = spur_files
    loops = read_dxf_loops(out / "gear.dxf")
    assert list(loops) == ["gear"]
    outline, hole = loops["gear"]
    check_outline(outline, spur.outline_points())
    # The round bore: vertices on the circle, chords within half the tolerance of it.
    radius = spur.body_spec.bore.size_m / 2.0 + spur.body_spec.bore.clearance_m
    np.testing.assert_allclose(np.hypot(*hole.T), radius, rtol=1e-12)
    chord_mid = 0.5 * (hole + np.roll(hole, -1, axis=0))
    assert np.all(radius - np.hypot(*chord_mid.T) <= DXF_TOL_M / 2)
    rack = read_dxf_loops(out / "rack.dxf")
    assert list(rack) == ["rack"] and len(rack["rack"]) == 1
    check_outline(rack["rack"][0], spur.cutter.mating_rack_outline(RACK_TEETH))
    assert entries(record)["rack.dxf"]["points_out"] == entries(record)["rack.dxf"]["points_in"]


# -- the writers -----------------------------------------------------------------------------------
def test_records_list_every_part_file_with_its_digest(pair_files, spur_files):
    for out, record, kind, files in ((pair_files[0], pair_files[1], PAIR_OUTPUT,
                                      {"driving", "driven", "pair"}),
                                     (spur_files[0], spur_files[1], SPUR_OUTPUT, {"gear", "rack"})):
        assert record["formats"] == ["stl", "step", "dxf"]
        listed = entries(record)
        names = {p.name for p in out.iterdir()}
        for name, entry in listed.items():
            assert kind.is_own(name) and name in names
            assert entry["format"] == name.rsplit(".", 1)[1]
            assert entry["sha256"] == file_digest(out / name)
        expected = {f"{stem}.{fmt}" for stem in files for fmt in ("step", "dxf")} \
            | {f"{stem}.stl" for stem in files - {"pair"}}
        assert set(listed) == expected
        assert expected <= set(kind.owned)
        assert {Path(v).name for v in record["files"].values()} >= expected


def test_default_formats_write_what_they_wrote_before(short_pair, spur, tmp_path):
    record = write_pair(short_pair, tmp_path / "pair", pictures=False)
    assert {p.name for p in (tmp_path / "pair").iterdir()} == PAIR_STL_FILES
    assert "part_files" not in record and "formats" not in record
    record = write_spur(spur, tmp_path / "gear", rack_teeth=RACK_TEETH)
    assert {p.name for p in (tmp_path / "gear").iterdir()} == SPUR_STL_FILES
    assert "part_files" not in record and "formats" not in record


def test_stl_only_rewrite_drops_an_earlier_runs_step_and_dxf(short_pair, pair_files, tmp_path):
    folder = tmp_path / "pair"
    shutil.copytree(pair_files[0], folder)
    write_pair(short_pair, folder, pictures=False, formats="stl")
    assert {p.name for p in folder.iterdir()} == PAIR_STL_FILES


@pytest.mark.parametrize("formats, words", [("3mf", "cannot write 3mf; it writes stl,step,dxf"),
                                            ("stl,iges", "'iges' is not a file format")])
def test_writers_refuse_formats_they_do_not_write(short_pair, spur, tmp_path, formats, words):
    assert GEAR_FORMATS == (FileFormat.STL, FileFormat.STEP, FileFormat.DXF)
    with pytest.raises(InvalidDesign, match=words) as info:
        write_pair(short_pair, tmp_path / "pair", pictures=False, formats=formats)
    assert info.value.field == "formats"
    with pytest.raises(InvalidDesign, match=words):
        write_spur(spur, tmp_path / "gear", formats=formats)
    assert list(tmp_path.iterdir()) == []


def test_importing_the_gears_does_not_load_the_cad_kernel():
    code = ("import sys, gears, gears.pair, gears.spur, gears.cad, gears.cad_files; "
            "print(sorted(m for m in ('build123d', 'OCP', 'ezdxf') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120, check=True)
    assert out.stdout.strip() == "[]"
