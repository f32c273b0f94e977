"""STEP solids and DXF drawings of the drag-inducer parts (drag_inducers.cad, cad_files).

One T-frame design is written with every format once per module: three ribs
whose neighbouring rim tips are joined by a rod, so that its plan view has
windows, under a dome film (the Bezier-patch construction fused with the
rods); and one catalogue shape, the hemisphere at 16 segments (a dome over a
sampled outline, a rim ring of 16 rods).  Every STEP file is read back by
gmsh's OpenCASCADE import, the drawing by ezdxf.
"""

import hashlib
import json
import math
import subprocess
import sys

import numpy as np
import pytest
from manifold3d import Manifold

from cad_readers import distances_to_loop, read_step_gmsh, segment_distances
from drag_inducers.build import (DESIGN_OUTPUT, DI_SET_FORMATS, PART_FILES, SHAPE_SET_FORMATS, DIDesign, ShapeDesign,
                                 build_di_set, build_shape_set, write_di_set, write_shape_set)
from drag_inducers.cad import (DI_PARTS, PLANFORM_TOL_M, SHAPE_PARTS, di_parts, frame_outline_loops,
                               ring_outline_loops, shape_parts)
from drag_inducers.cad_files import DXF_FILE, READ_BACK_TOL, STEP_FILES, check_read_back
from drag_inducers.cad_films import dome_share
from drag_inducers.cad_solids import (ball_volume_ratio, cylinder, facet_area_ratio, fused, round_facet_deficit_m3,
                                     sphere)
from drag_inducers.cups import MOULD_BASE_MARGIN_M
from drag_inducers.films import FilmDesign, frame_cup
from drag_inducers.design_record import DesignRecord
from drag_inducers.frame import FrameDesign
from drag_inducers.limits import RIM_RING_SEGMENTS
from drag_inducers.parts import TIP_MERGE_SHARE, frame_network, rim_tips_fused, socket
from geomtools import profiles
from geomtools.cad import STEP_VOLUME_TOL, b3d, solid_report, step_bytes, write_step
from geomtools.dxf import DXF_TOL_M, read_dxf_loops
from geomtools.errors import InvalidDesign
from geomtools.export import read_stl
from geomtools.formats import FileFormat
from geomtools.records import file_digest
from geomtools.solids import DEFAULT_SEGMENTS, JOINT_BALL_SCALE

#: Three ribs, rims 30 mm on a 120 mm frame: tips 2.3 mm apart, bridged.
DESIGN = DIDesign(frame=FrameDesign(3, 0.030, 0.12), film=FilmDesign("dome"))
SHAPE = ShapeDesign("hemisphere", segments=16)
MM = 1000.0
#: gmsh and the writer read the same B-rep: their boxes agree far within 10 um.
BOX_TOL_M = 10e-6
#: Residual of the volume check measured on this design and shape (at most
#: 2e-4, the DI body's, where the film buries some of the rods' facets).
MEASURED_RESIDUAL = 1e-3


def _entries(record: dict, fmt: str) -> dict:
    return {e["part"]: e for e in record["part_files"] if e["format"] == fmt}


@pytest.fixture(scope="module")
def di_written(tmp_path_factory):
    """(folder, part set, record) of DESIGN written as STL, STEP and DXF."""
    folder = tmp_path_factory.mktemp("cad") / "c"
    part_set = build_di_set(DESIGN)
    write_di_set(part_set, folder, preview=False, formats="stl,step,dxf")
    return folder, part_set, json.loads((folder / "design.json").read_text())


@pytest.fixture(scope="module")
def shape_written(tmp_path_factory):
    folder = tmp_path_factory.mktemp("cad") / "hemisphere"
    part_set = build_shape_set(SHAPE)
    write_shape_set(part_set, folder, preview=False, formats=[FileFormat.STEP, FileFormat.DXF])
    return folder, part_set, json.loads((folder / "design.json").read_text())


def _written(request, which):
    return request.getfixturevalue("di_written" if which == "di" else "shape_written")


PARTS = [("di", name) for name in DI_PARTS] + [("shape", name) for name in SHAPE_PARTS]


def test_the_design_joins_its_rim_tips_by_rods():
    frame = DESIGN.frame
    assert rim_tips_fused(frame) and frame.tip_gap_m > TIP_MERGE_SHARE * frame.section_diameter_m / 2
    assert DI_PARTS == tuple(PART_FILES) and set(SHAPE_PARTS) <= set(PART_FILES)
    assert DI_SET_FORMATS == SHAPE_SET_FORMATS == (FileFormat.STL, FileFormat.STEP, FileFormat.DXF, FileFormat.THREEMF)
    assert {*STEP_FILES.values(), DXF_FILE} <= set(DESIGN_OUTPUT.owned)


def test_importing_the_writers_loads_no_cad_kernel():
    code = ("import sys, drag_inducers, drag_inducers.build, drag_inducers.cad, drag_inducers.cad_files; "
            "print(sorted(m for m in ('build123d', 'OCP', 'ezdxf', 'gmsh') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120, check=True)
    assert out.stdout.strip() == "[]"


# -- the facet deficit ---------------------------------------------------------------------------
@pytest.mark.parametrize("n", [8, 24, 96])
def test_the_facet_ratios_are_those_of_the_meshes_rods_and_balls(n):
    x = 2 * math.pi / n
    rod = Manifold.cylinder(0.01, 0.001, 0.001, n).volume() / (math.pi * 1e-6 * 0.01)
    assert facet_area_ratio(n) == pytest.approx(rod, rel=1e-12) == pytest.approx(math.sin(x) / x, rel=1e-15)
    assert ball_volume_ratio(n) == pytest.approx(Manifold.sphere(0.002, n).volume() / (4 / 3 * math.pi * 8e-9),
                                                 rel=1e-12)
    # A lone rod's and a lone ball's deficit, spread over their round faces,
    # is the whole of what their meshes lack; a bore's is as much the other way.
    brep_rod = cylinder((0, 0, 0), (0.01, 0.002, 0.0), 0.001)
    assert round_facet_deficit_m3(brep_rod, n) == pytest.approx(
        math.pi * 1e-6 * math.hypot(0.01, 0.002) * (1 - facet_area_ratio(n)), rel=1e-9)
    brep_ball = sphere((0.003, 0.0, 0.001), 0.002, pole_m=(1.0, 1.0, 0.0))
    assert round_facet_deficit_m3(brep_ball, n) == pytest.approx(
        4 / 3 * math.pi * 8e-9 * (1 - ball_volume_ratio(n)), rel=1e-9)
    block = b3d().Solid.make_box(10.0, 10.0, 10.0)
    bored = block.cut(cylinder((0.005, 0.005, -0.001), (0.005, 0.005, 0.011), 0.002))
    assert round_facet_deficit_m3(bored, n) == pytest.approx(-math.pi * 4e-6 * 0.01 * (1 - facet_area_ratio(n)),
                                                             rel=1e-9)


def test_a_joint_ball_reads_back_from_step_whole(tmp_path):
    """Regression: a ball at a T joint 10 mm from the origin, its poles up and
    down (on the fused solid's face), read back from its STEP file with the
    area of its complement, 12 % of the joint's volume lost.  With its pole
    inside a rod it reads back as written."""
    centre = np.array([-0.005, -0.00866, 0.0])
    rib, rim = np.array([0.5, 0.866025403784, 0.0]), np.array([0.866025403784, -0.5, 0.0])
    r = 0.001
    rods = [cylinder(centre + d * 0.3 * r, centre + d * 0.01, r) for d in (rib, rim, -rim)]
    joint = fused([*rods, sphere(centre, JOINT_BALL_SCALE * r, pole_m=rim)], "T joint")
    report = write_step(joint, tmp_path / "joint.step", "T joint")
    assert abs(check_read_back(tmp_path / "joint.step", report)) <= READ_BACK_TOL
    assert read_step_gmsh(tmp_path / "joint.step").volume_m3 == pytest.approx(report.volume_m3, rel=1e-9)


# -- every STEP file -------------------------------------------------------------------------------
@pytest.mark.parametrize("which, name", PARTS)
def test_every_step_file_is_one_closed_solid_of_its_stls_volume_and_deficit(request, which, name):
    folder, part_set, record = _written(request, which)
    entry = _entries(record, "step")[name]
    assert entry["file"] == STEP_FILES[name] and (folder / entry["file"]).is_file()
    assert (entry["valid"], entry["closed"], entry["solids"], entry["unit"]) == (True, True, 1, "mm")
    stl_volume = read_stl(folder / PART_FILES[name], "mm").volume
    assert entry["stl_volume_m3"] == pytest.approx(stl_volume, rel=1e-9)
    expected = stl_volume + entry["stl_facet_deficit_m3"]
    gap = entry["volume_m3"] / expected - 1
    assert entry["volume_gap"] == pytest.approx(gap, abs=1e-12)
    assert abs(gap) <= STEP_VOLUME_TOL and abs(gap) <= MEASURED_RESIDUAL
    assert entry["volume_tolerance"] == STEP_VOLUME_TOL and abs(entry["read_back_volume_gap"]) <= READ_BACK_TOL
    if name in ("frame", "tail") or (which, name) == ("shape", "frame"):
        # All round at the design's facets: without the deficit the solid is
        # larger than its STL by more than the tolerance.
        assert entry["volume_gap_to_stl"] > 2 * STEP_VOLUME_TOL


@pytest.mark.parametrize("which, name", PARTS)
def test_gmsh_reads_every_step_file_as_written(request, which, name):
    folder, part_set, record = _written(request, which)
    entry = _entries(record, "step")[name]
    seen = read_step_gmsh(folder / entry["file"])
    assert seen.solids == 1
    assert seen.volume_m3 == pytest.approx(entry["volume_m3"], rel=STEP_VOLUME_TOL)
    assert seen.volume_m3 == pytest.approx(entry["volume_m3"], rel=1e-6)
    low, high = np.array(entry["bbox_min_m"]), np.array(entry["bbox_max_m"])
    assert np.abs(seen.bbox_min_m - low).max() <= BOX_TOL_M and np.abs(seen.bbox_max_m - high).max() <= BOX_TOL_M
    # The STL's vertices lie on the true surfaces: its box is inside the
    # solid's, short of it by at most a facet's sag on the largest round
    # feature at the box (a facet 2 pi/n wide, r (1 - cos(2 pi/n))).
    stl = read_stl(folder / PART_FILES[name], "mm")
    assert np.all(stl.bounds[0] >= low - 1e-9) and np.all(stl.bounds[1] <= high + 1e-9)
    assert np.abs(stl.bounds - [low, high]).max() <= _facet_sag_m(which, name)


def _facet_sag_m(which: str, name: str) -> float:
    """The most a part's STL box falls short of its solid's (see the test):
    the domes' boxes are their polygons' corners and crests, which the
    meshes share; the moulds' base plates are rounded with 48 facets a turn."""
    def sag(radius_m, n):
        return radius_m * (1 - math.cos(2 * math.pi / n))

    exact, base = 1e-9, sag(MOULD_BASE_MARGIN_M, DEFAULT_SEGMENTS)
    if which == "shape":
        return {"frame": sag(JOINT_BALL_SCALE * SHAPE.section_diameter_m / 2, RIM_RING_SEGMENTS),
                "mould": base}.get(name, exact)
    n, tail = DESIGN.segments, DESIGN.tail
    frame = sag(socket(DESIGN.frame, DESIGN.style, tail).ball_radius_m, n)
    hub = sag(tail.hub_diameter_m / 2, n)
    return {"frame": frame, "di": frame, "film": exact, "mould": base, "tail": hub, "rotor": hub}[name]


def _surfaces(path):
    """(kind, radius mm) of every face of a STEP file."""
    from OCP.BRepAdaptor import BRepAdaptor_Surface

    b = b3d()
    out = []
    for face in b.import_step(str(path)).faces():
        kind = face.geom_type
        surface = BRepAdaptor_Surface(face.wrapped)
        radius = (surface.Cylinder().Radius() if kind == b.GeomType.CYLINDER else
                  surface.Sphere().Radius() if kind == b.GeomType.SPHERE else None)
        out.append((kind.name, None if radius is None else round(radius, 9)))
    return out


def _off_dome_m(polygon, depth_m, points):
    """How far ``points`` (k, 3) lie from the dome z = H sqrt(1 - g^2) over a
    convex polygon, m: in each edge's wedge g = n.p/d, and the distance to the
    surface F = g^2 + (z/H)^2 - 1 = 0 is |F| / |grad F| to first order."""
    p = np.asarray(polygon, float)
    q = np.roll(p, -1, axis=0)
    normal = np.column_stack([q[:, 1] - p[:, 1], p[:, 0] - q[:, 0]])
    normal /= np.linalg.norm(normal, axis=1)[:, None]
    distance = np.sum(normal * p, axis=1)            # signed: either way round
    ratios = points[:, :2] @ normal.T / distance
    edge = np.argmax(ratios, axis=1)
    g, d, z = ratios[np.arange(len(points)), edge], np.abs(distance[edge]), points[:, 2]
    f = g ** 2 + (z / depth_m) ** 2 - 1.0
    return np.abs(f) / np.hypot(2 * g / d, 2 * z / depth_m ** 2)


def test_the_solids_are_made_of_true_surfaces(di_written, shape_written):
    folder, _, _ = di_written
    frame, tail = DESIGN.frame, DESIGN.tail
    mount = socket(frame, DESIGN.style, tail)
    r_mm = frame.section_diameter_m / 2 * MM
    faces = _surfaces(folder / "frame.step")
    kinds = {kind for kind, _ in faces}
    assert kinds == {"CYLINDER", "SPHERE", "PLANE"}
    assert {r for k, r in faces if k == "CYLINDER"} == {round(x, 9) for x in (
        r_mm, mount.radius_m * MM, mount.bore_radius_m * MM)}
    assert {r for k, r in faces if k == "SPHERE"} == {round(x, 9) for x in (
        JOINT_BALL_SCALE * r_mm, mount.ball_radius_m * MM)}
    points, edges = frame_network(frame)
    # A rod of the section along every edge but rib 0, inside the socket (style 2).
    assert sum(k == "CYLINDER" and r == round(r_mm, 9) for k, r in faces) >= len(edges) - 1
    film = _surfaces(folder / "film.step")
    assert sorted({k for k, _ in film}) == ["BSPLINE", "PLANE"]
    assert sum(k == "BSPLINE" for k, _ in film) == 2 * len(frame.polygon())
    # Each patch, as the file holds it, lies on the dome z = H sqrt(1 - g^2)
    # over the polygon's gauge g, outside or inside.
    form = frame_cup(frame, DESIGN.film).form
    b = b3d()
    for face in b.import_step(str(folder / "film.step")).faces():
        if face.geom_type != b.GeomType.BSPLINE:
            continue
        points = np.array([tuple(face.position_at(u, v)) for u in np.linspace(0, 1, 5)
                           for v in np.linspace(0, 0.95, 5)]) / MM
        worst = min(_off_dome_m(polygon, depth, points).max()
                    for polygon, depth in ((form.polygon, form.depth_m), (form.inner_polygon, form.inner_depth_m)))
        assert worst <= 1e-9
    ring = _surfaces(shape_written[0] / "frame.step")
    assert {k for k, _ in ring} == {"CYLINDER", "SPHERE"}


# -- films and moulds of every kind ----------------------------------------------------------------
def _half_ellipse_prism(r, depth, length):
    return math.pi * r * depth / 2 * length


FILMS = {
    "short arch": FilmDesign("semi-cylinder", "short"),
    "long deep arch": FilmDesign("semi-cylinder", "long", arch_depth_ratio=1.4, segments=16),
    "flat": FilmDesign("flat"),
    "dome": FilmDesign("dome", segments=12),
}


@pytest.mark.parametrize("label", FILMS)
def test_films_and_moulds_of_every_kind_are_their_true_shells(label):
    film = FILMS[label]
    frame = FrameDesign(2, 0.035, 0.12) if film.kind.value == "semi-cylinder" else FrameDesign(4, 0.005, 0.12)
    design = DIDesign(frame=frame, film=film, segments=12)
    meshes = build_di_set(design).parts
    parts = di_parts(design, ["film", "mould"])
    assert list(parts) == ["film", "mould"]
    for name, part in parts.items():
        report = solid_report(part.shape_mm, name)
        assert (report.valid, report.closed, report.solids) == (True, True, 1)
        assert report.volume_m3 == pytest.approx(meshes[name].volume + part.stl_deficit_m3, rel=1e-4)
    # The film's volume against its closed form, independent of the meshes.
    t, form = film.thickness_m, frame_cup(frame, film).form
    volume = parts["film"].volume_m3
    if film.kind.value == "semi-cylinder":
        exact = (_half_ellipse_prism(form.radius_m, form.depth_m, 2 * form.half_length_m)
                 - _half_ellipse_prism(form.inner_radius_m, form.inner_depth_m, 2 * form.inner_half_length_m))
        assert parts["film"].stl_deficit_m3 == pytest.approx(volume * (1 - facet_area_ratio(2 * film.segments)))
    elif film.kind.value == "dome":
        exact = 2 / 3 * (profiles.area(form.polygon) * form.depth_m
                         - profiles.area(form.inner_polygon) * form.inner_depth_m)
        assert parts["film"].stl_deficit_m3 == pytest.approx(volume * (1 - 1.5 * dome_share(film.segments // 2)))
    else:
        exact = frame.frontal_area_m2 * t
    assert volume == pytest.approx(exact, rel=1e-9)


@pytest.mark.parametrize("name", ["book", "open-semi-cylinder", "angled-cube", "capsule"])
def test_catalogue_films_are_built_from_their_sampled_geometry(name):
    design = ShapeDesign(name, segments=16)
    meshes = build_shape_set(design).parts
    for part_name, part in shape_parts(design, ["film", "mould"]).items():
        report = solid_report(part.shape_mm, part_name)
        assert (report.valid, report.closed, report.solids) == (True, True, 1)
        assert report.volume_m3 == pytest.approx(meshes[part_name].volume + part.stl_deficit_m3, rel=1e-4)


def test_an_unknown_part_is_refused_with_the_parts():
    with pytest.raises(InvalidDesign, match="no part 'wing'; the parts are frame, film, mould, di, tail, rotor"):
        di_parts(DESIGN, ["wing"])


# -- the drawing ---------------------------------------------------------------------------------
def _planform_distance(points):
    """Signed distance (m, negative inside) of ``points`` from DESIGN's true plan
    view: every centre line's stadium, the joints' discs, the socket's strip and ball."""
    frame = DESIGN.frame
    joints, edges = frame_network(frame)
    joints = joints[:, :2]
    r = frame.section_diameter_m / 2
    mount = socket(frame, DESIGN.style, DESIGN.tail)
    d = [segment_distances(points, joints[i], joints[j]) - r for i, j in edges]
    d += [np.linalg.norm(points - c, axis=1) - JOINT_BALL_SCALE * r for c in joints]
    d.append(np.linalg.norm(points, axis=1) - mount.ball_radius_m)
    start, end = mount.start[:2], mount.end[:2]
    along = (end - start) / np.linalg.norm(end - start)
    s = (points - start) @ along
    across = np.abs((points - start) @ np.array([-along[1], along[0]]))
    box = np.column_stack([-s, s - np.linalg.norm(end - start), across - mount.radius_m])
    outside = np.linalg.norm(np.maximum(box, 0.0), axis=1)
    d.append(np.where(outside > 0, outside, box.max(axis=1)))
    return np.min(d, axis=0)


def test_the_frame_drawing_is_its_plan_view_with_its_windows(di_written):
    folder, _, record = di_written
    loops = read_dxf_loops(folder / DXF_FILE)
    assert sorted(loops) == ["film", "frame"]
    planform = frame_outline_loops(DESIGN)
    areas = [_signed(p) for p in planform]
    # One outline round material, and a window inside it per pair of ribs.
    assert len(planform) == 1 + DESIGN.frame.n_ribs == len(loops["frame"])
    assert sum(a > 0 for a in areas) == 1 and sum(a < 0 for a in areas) == DESIGN.frame.n_ribs
    # The planform's vertices lie on the true outline, within its stated tolerance inside it.
    for loop in planform:
        d = _planform_distance(loop)
        assert d.max() <= 1e-8 and d.min() >= -PLANFORM_TOL_M - 1e-8
    # The drawing keeps planform vertices and strays from none by more than its tolerance.
    drawn = sorted(loops["frame"], key=_signed)
    for dxf, loop in zip(drawn, sorted(planform, key=_signed)):
        assert distances_to_loop(dxf, loop).max() <= 1e-9
        assert distances_to_loop(loop, dxf).max() <= DXF_TOL_M
    entry = _entries(record, "dxf")["frame"]
    assert entry["layers"] == {"frame": len(planform), "film": 1} and entry["tolerance_m"] == DXF_TOL_M
    assert entry["deviation_m"] <= DXF_TOL_M and entry["points_out"] < entry["points_in"]
    assert entry["points_out"] == sum(len(p) for p in loops["frame"] + loops["film"])
    (opening,) = loops["film"]
    assert distances_to_loop(DESIGN.frame.polygon(), opening).max() <= 1e-9 and len(opening) == 2 * DESIGN.frame.n_ribs


def _signed(loop) -> float:
    x, y = loop[:, 0], loop[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


def test_the_rim_ring_drawing_is_a_band_round_the_opening(shape_written):
    folder, part_set, _ = shape_written
    loops = read_dxf_loops(folder / DXF_FILE)
    ring = ring_outline_loops(SHAPE)
    assert len(ring) == len(loops["frame"]) == 2
    outer, hole = sorted(ring, key=_signed)[::-1]
    opening = np.asarray(part_set.record["opening_m"])
    r = SHAPE.section_diameter_m / 2
    # The band's edges lie a rod radius out from and in from the opening.
    assert distances_to_loop(outer, opening).min() == pytest.approx(r, abs=PLANFORM_TOL_M + 1e-8)
    assert distances_to_loop(hole, opening).max() <= JOINT_BALL_SCALE * r + 1e-8
    assert _signed(hole) < 0 < _signed(outer)


# -- the record and the default --------------------------------------------------------------------
def test_the_record_names_every_file_with_its_digest(di_written):
    folder, _, record = di_written
    assert record["formats"] == ["stl", "step", "dxf"]
    names = {e["file"] for e in record["part_files"]}
    assert names | {"design.json"} == {p.name for p in folder.iterdir()}
    assert len(names) == 2 * len(DI_PARTS) + 1
    for entry in record["part_files"]:
        assert entry["sha256"] == file_digest(folder / entry["file"])
    # The later stages read the record as before.
    read = DesignRecord.from_record(folder)
    assert read.body_path == folder / "di.stl" and read.record == record
    # A part built again writes the same bytes.
    again = step_bytes(di_parts(DESIGN, ["frame"])["frame"].shape_mm)
    assert hashlib.sha256(again).hexdigest() == _entries(record, "step")["frame"]["sha256"]


def test_default_formats_write_what_they_wrote_before(di_written, tmp_path):
    folder, part_set, record = di_written
    write_di_set(part_set, tmp_path / "c", preview=False)
    written = {p.name for p in (tmp_path / "c").iterdir()}
    assert written == {*PART_FILES.values(), "design.json"}
    plain = json.loads((tmp_path / "c" / "design.json").read_text())
    assert "formats" not in plain and "part_files" not in plain
    assert plain == {k: v for k, v in record.items() if k not in ("formats", "part_files")}
    for name in PART_FILES.values():
        assert (tmp_path / "c" / name).read_bytes() == (folder / name).read_bytes()


def test_a_format_the_writers_cannot_write_is_refused_before_anything_is_written(di_written, tmp_path):
    _, part_set, _ = di_written
    with pytest.raises(InvalidDesign, match="'iges' is not a file format .* this writes stl,step,dxf,3mf") as caught:
        write_di_set(part_set, tmp_path / "c", preview=False, formats="step,iges")
    assert caught.value.field == "formats" and not (tmp_path / "c").exists()
    with pytest.raises(InvalidDesign, match="3mf needs the printed parts laid flat") as caught:
        write_di_set(part_set, tmp_path / "c", preview=False, formats="step,3mf")
    assert caught.value.field == "formats" and not (tmp_path / "c").exists()


def _on_bed(mesh, name):
    """A bed rule of the test's own: lowest point to z = 0."""
    flat = mesh.copy()
    flat.apply_translation((0.0, 0.0, -flat.bounds[0][2]))
    return flat


def test_the_printed_parts_get_a_3mf_each_laid_as_told(di_written, tmp_path):
    from geomtools.threemf import read_3mf

    _, part_set, _ = di_written
    write_di_set(part_set, tmp_path / "c", preview=False, formats="3mf", lay_flat=_on_bed)
    record = json.loads((tmp_path / "c" / "design.json").read_text())
    made = [(f["part"], f["file"]) for f in record["part_files"] if f["format"] == "3mf"]
    assert made == [("frame", "frame.3mf"), ("mould", "mould.3mf"), ("tail", "tail.3mf")]
    for part, file in made:
        unit, objects = read_3mf(tmp_path / "c" / file)
        assert unit == "millimeter" and objects[0][0] == part
        assert objects[0][1].bounds[0][2] == pytest.approx(0.0, abs=1e-9)
        assert objects[0][1].volume == pytest.approx(part_set.parts[part].volume, rel=1e-6)
