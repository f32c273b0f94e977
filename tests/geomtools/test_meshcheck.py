"""Checks of triangle meshes (geomtools.meshcheck): closed, consistently wound, one body, as stored."""

import numpy as np
import pytest
import trimesh

from geomtools.errors import MeshDefect
from geomtools.meshcheck import as_stored, check_mesh


def unit_box() -> trimesh.Trimesh:
    return trimesh.creation.box((1.0, 1.0, 1.0))


def test_check_mesh_accepts_a_unit_box():
    report = check_mesh(unit_box(), "unit.stl")
    assert report.watertight and report.winding_consistent and report.is_volume
    assert report.bodies == 1
    # the report's volume is in m^3 whatever the file unit
    assert report.volume == pytest.approx(1.0, rel=1e-12)
    assert check_mesh(unit_box(), "unit.stl", file_scale=1.0).volume == pytest.approx(1.0, rel=1e-12)


def test_check_mesh_rejects_an_open_box_and_names_the_part():
    box = unit_box()
    box.update_faces(np.arange(len(box.faces)) != 0)
    with pytest.raises(MeshDefect, match=r"^open_box\.stl: .*not watertight"):
        check_mesh(box, "open_box.stl")


def test_check_mesh_rejects_flipped_faces():
    box = unit_box()
    box.invert()
    assert box.volume < 0
    with pytest.raises(MeshDefect, match=r"^inside_out\.stl: .*volume is -1 m\^3"):
        check_mesh(box, "inside_out.stl")


def test_check_mesh_rejects_one_flipped_face():
    box = unit_box()
    faces = box.faces.copy()
    faces[0] = faces[0, ::-1]
    broken = trimesh.Trimesh(box.vertices, faces, process=False)
    with pytest.raises(MeshDefect, match=r"^one_flipped\.stl: .*not consistently oriented"):
        check_mesh(broken, "one_flipped.stl")


def test_check_mesh_rejects_two_bodies_only_when_one_is_asked_for():
    two = trimesh.util.concatenate([unit_box(), unit_box().apply_translation((3.0, 0.0, 0.0))])
    with pytest.raises(MeshDefect, match=r"^pair\.stl: .*2 separate bodies"):
        check_mesh(two, "pair.stl", single_body=True)
    report = check_mesh(two, "pair.stl", single_body=False)
    assert report.bodies == 2
    assert report.volume == pytest.approx(2.0, rel=1e-12)


def test_check_mesh_merges_vertices_as_a_reader_of_the_file_does():
    """A triangle soup (every face its own three vertices) is what an STL
    stores; the check sees the merged mesh and accepts it."""
    box = trimesh.creation.box((0.01, 0.01, 0.01))
    soup = trimesh.Trimesh(box.triangles.reshape(-1, 3), np.arange(36).reshape(-1, 3), process=False)
    assert not soup.is_watertight
    report = check_mesh(soup, "soup.stl")
    assert report.watertight and report.vertices == 8
    assert report.volume == pytest.approx(1e-6, rel=1e-6)


@pytest.mark.filterwarnings("ignore:invalid value encountered:RuntimeWarning")
def test_check_mesh_judges_the_float32_file_not_the_float64_mesh():
    """A box 1 nm thick at x = 1 m is a fine solid in float64 but collapses
    when its millimetre coordinates are rounded to float32."""
    thin = trimesh.creation.box((1e-9, 0.01, 0.01)).apply_translation((1.0, 0.0, 0.0))
    assert thin.is_watertight and thin.volume > 0
    stored = as_stored(thin, 1000.0)
    assert np.ptp(stored.vertices[:, 0]) == 0.0
    with pytest.raises(MeshDefect, match=r"^thin\.stl: "):
        check_mesh(thin, "thin.stl")
