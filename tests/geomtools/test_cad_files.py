"""The CAD file writers of geomtools: formats, splined outlines and STEP, DXF, 3MF."""

import subprocess
import sys
import zipfile

import numpy as np
import pytest
import trimesh

from cad_readers import distances_to_loop, read_step_gmsh
from geomtools import cad
from geomtools.dxf import DXF_TOL_M, read_dxf_loops, reduce_loop, write_dxf
from geomtools.errors import GeometryError, InvalidDesign, MeshDefect
from geomtools.formats import FileFormat, parse_formats
from geomtools.threemf import read_3mf, write_3mf


def _wavy(n=600, radius=0.01, wave=0.0005, lobes=7):
    """A smooth closed outline (m) whose true curve is known."""
    th = np.linspace(0.0, 2 * np.pi, n, endpoint=False)
    r = radius + wave * np.sin(lobes * th)
    return np.column_stack([r * np.cos(th), r * np.sin(th)])


# -- formats ---------------------------------------------------------------------------------------------------------
def test_formats_put_stl_first_and_always():
    allowed = tuple(FileFormat)
    assert parse_formats(None, allowed) == (FileFormat.STL,)
    assert parse_formats("3mf, STEP", allowed) == (FileFormat.STL, FileFormat.STEP, FileFormat.THREEMF)
    assert parse_formats(["dxf", ".step"], allowed) == (FileFormat.STL, FileFormat.STEP, FileFormat.DXF)


@pytest.mark.parametrize("value, words", [("stl,iges", "'iges' is not a file format"),
                                          ("stl,,step", "empty name"),
                                          ("dxf", "cannot write dxf; it writes stl,step")])
def test_formats_refuse_with_what_the_writer_writes(value, words):
    with pytest.raises(InvalidDesign, match=words):
        parse_formats(value, (FileFormat.STL, FileFormat.STEP))


# -- splined outlines and STEP -----------------------------------------------------------------------------------------
def test_splined_outline_stays_within_its_stated_deviation_of_the_true_curve():
    points = _wavy()
    outline = cad.outline_wire(points)
    assert outline.deviation_m <= cad.SPLINE_TOL_M
    # The spline is closer to the curve the points sample than the polyline is:
    # its points between the samples lie on r(theta) within a micrometre.
    from OCP.BRepAdaptor import BRepAdaptor_Curve

    worst = 0.0
    for edge in outline.wire.edges():
        curve = BRepAdaptor_Curve(edge.wrapped)
        for u in np.linspace(curve.FirstParameter(), curve.LastParameter(), 997):
            p = curve.Value(u)
            x, y = p.X() / 1e3, p.Y() / 1e3
            th = np.arctan2(y, x)
            worst = max(worst, abs(np.hypot(x, y) - (0.01 + 0.0005 * np.sin(7 * th))))
    assert worst < 1e-6


def test_an_outline_with_corners_splits_there_and_keeps_straight_runs_straight():
    x = np.linspace(0.0, 0.02, 300)
    wave = np.column_stack([x, 0.001 * np.abs(np.sin(x * 600.0))])   # cusps where sin crosses zero
    points = np.vstack([wave, [[0.02, -0.005], [0.0, -0.005]]])
    outline = cad.outline_wire(points)
    assert outline.deviation_m <= cad.SPLINE_TOL_M
    assert outline.lines >= 3 and outline.splines >= 4
    assert outline.wire.is_closed


def test_step_of_a_prism_with_a_hole_reads_back_in_a_second_reader(tmp_path):
    outer = _wavy()
    hole = 0.3 * _wavy(200)[::-1]
    solid, deviation = cad.prism([hole, outer], 0.001, 0.006)
    path = tmp_path / "prism.step"
    report = cad.write_step(solid, path, "prism")
    assert report.valid and report.closed and report.solids == 1 and deviation <= cad.SPLINE_TOL_M
    area = 0.5 * np.sum(np.hypot(*outer.T) ** 2) * (2 * np.pi / len(outer)) \
        - 0.5 * np.sum(np.hypot(*hole.T) ** 2) * (2 * np.pi / len(hole))
    assert report.volume_m3 == pytest.approx(area * 0.005, rel=1e-3)
    seen = read_step_gmsh(path)
    assert seen.solids == 1
    assert seen.volume_m3 == pytest.approx(report.volume_m3, rel=1e-6)
    # gmsh boxes the splines by their control polygons' hull, OCCT by the
    # curves themselves: the two agree within 0.1 um here.
    np.testing.assert_allclose(seen.bbox_min_m, report.bbox_min_m, atol=1e-7)
    np.testing.assert_allclose(seen.bbox_max_m, report.bbox_max_m, atol=1e-7)
    assert seen.bbox_min_m[2] == pytest.approx(0.001, abs=1e-9)
    # The same solid writes the same bytes (the header's time is fixed).
    assert cad.step_bytes(solid) == path.read_bytes()


def test_check_volume_quotes_both_volumes():
    solid, _ = cad.prism([_wavy()], 0.0, 0.005)
    report = cad.solid_report(solid, "prism")
    assert abs(cad.check_volume(report, report.volume_m3 * 1.004)) < 0.005
    with pytest.raises(GeometryError, match=r"prism: the solid's volume .* mm\^3 is -1.96 %"):
        cad.check_volume(report, report.volume_m3 * 1.02)


def test_importing_the_writers_does_not_load_the_cad_kernel():
    code = ("import sys, geomtools.cad, geomtools.dxf, geomtools.threemf, geomtools.formats; "
            "print('build123d' in sys.modules, 'ezdxf' in sys.modules, 'OCP' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120, check=True)
    assert out.stdout.split() == ["False", "False", "False"]


# -- DXF --------------------------------------------------------------------------------------------------------------
def test_dxf_outlines_are_closed_reduced_and_within_tolerance(tmp_path):
    outer, hole = _wavy(4000), 0.2 * _wavy(800)[::-1]
    path = tmp_path / "part.dxf"
    report = write_dxf([("gear", [outer, hole]), ("frame", [0.5 * outer])], path)
    assert report.layers == {"gear": 2, "frame": 1}
    assert report.points_out < report.points_in / 5 and report.deviation_m <= DXF_TOL_M
    back = read_dxf_loops(path)
    assert sorted(back) == ["frame", "gear"] and len(back["gear"]) == 2
    # Every cut point lies within the tolerance of the drawn polyline (plus
    # the file's 1e-16 m rounding), and every drawn vertex is a cut point.
    drawn = max(back["gear"], key=len)
    assert distances_to_loop(outer, drawn).max() <= DXF_TOL_M + 1e-12
    assert np.min(np.linalg.norm(outer[:, None, :] - drawn[None, :, :], axis=2), axis=0).max() < 1e-12


def test_dxf_reduction_holds_its_tolerance_wherever_the_loop_starts():
    loop = _wavy(1000)
    a, _ = reduce_loop(loop)
    b, _ = reduce_loop(np.roll(loop, 313, axis=0))
    assert abs(len(a) - len(b)) <= 0.02 * len(a)
    for reduced in (a, b):
        assert distances_to_loop(loop, reduced).max() <= DXF_TOL_M + 1e-12


def test_dxf_refuses_bad_layers_and_degenerate_loops(tmp_path):
    with pytest.raises(InvalidDesign, match="layer name"):
        write_dxf([("a/b", [_wavy()])], tmp_path / "x.dxf")
    with pytest.raises(InvalidDesign, match="given twice"):
        write_dxf([("a", [_wavy()]), ("a", [_wavy()])], tmp_path / "x.dxf")
    with pytest.raises(GeometryError, match="n >= 3"):
        write_dxf([("a", [np.zeros((2, 2))])], tmp_path / "x.dxf")
    assert not (tmp_path / "x.dxf").exists()


# -- 3MF --------------------------------------------------------------------------------------------------------------
def test_3mf_holds_named_parts_in_millimetres(tmp_path):
    ball = trimesh.creation.icosphere(3, 0.01)
    ball.apply_translation((0.1, 0.1, 0.01))
    box = trimesh.creation.box((0.02, 0.01, 0.005))
    box.apply_translation((0.05, 0.05, 0.0025))
    path = tmp_path / "set.3mf"
    reports = write_3mf([("ball", ball), ("box-1", box)], path, title="set")
    assert [r.volume for r in reports] == pytest.approx([ball.volume, box.volume])
    unit, parts = read_3mf(path)
    assert unit == "millimeter" and [name for name, _ in parts] == ["ball", "box-1"]
    for (_, mesh), original in zip(parts, (ball, box)):
        np.testing.assert_allclose(mesh.vertices, original.vertices, atol=1e-9)
        assert mesh.is_watertight and mesh.volume == pytest.approx(original.volume, rel=1e-6)
    with zipfile.ZipFile(path) as package:
        assert {"[Content_Types].xml", "_rels/.rels", "3D/3dmodel.model"} <= set(package.namelist())
    first = path.read_bytes()
    write_3mf([("ball", ball), ("box-1", box)], path, title="set")
    assert path.read_bytes() == first


def test_3mf_refuses_open_meshes_and_repeated_names(tmp_path):
    box = trimesh.creation.box((0.01, 0.01, 0.01))
    with pytest.raises(InvalidDesign, match="repeat"):
        write_3mf([("a", box), ("a", box)], tmp_path / "x.3mf")
    open_box = trimesh.Trimesh(box.vertices, box.faces[:-1])
    with pytest.raises(MeshDefect):
        write_3mf([("a", open_box)], tmp_path / "x.3mf")
    assert not (tmp_path / "x.3mf").exists()
