"""Orientation on the bed (prints.orient): the biggest flat face down, deterministic."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from geomtools.solids import rotation_about
from print_cases import MK3S, box
from prints.orient import orient_flat, place_on_bed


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
