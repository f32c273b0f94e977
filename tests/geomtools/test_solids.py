"""The geometry kernel (geomtools) against analytic values.

Tolerances come from the construction, not from a loose percentage:

- a round solid is facetted by a polygon inscribed in its circle, so a rod's
  section is exactly ``(m/2) r^2 sin(2 pi/m)`` for ``m`` facets, and a sphere's
  mesh lies between its inscribed ball and the sphere;
- manifold3d cross-sections snap their coordinates to a grid of a few
  nanometres (measured: at most ~4 nm, whatever the outline's size), so an
  outline of perimeter ``P`` changes its area by at most ``P * SNAP_M``
  (``OFFSET_SNAP_M`` for an offset, snapped twice);
- meshes built vertex by vertex (rods, balls, ring solids) are exact up to
  float64 rounding, checked to ``EXACT_REL``.
"""

import math

import numpy as np
import pytest
import trimesh
from manifold3d import CrossSection, Error, Manifold, Mesh64

from geomtools import profiles
from geomtools.errors import GeometryError
from geomtools.meshcheck import check_mesh, to_trimesh
from geomtools.solids import (
    JOINT_BALL_SCALE,
    JOINT_INSET,
    ball,
    difference,
    extrude,
    extrude_along_x,
    offset_polygon,
    ring_solid,
    rod,
    rod_network,
    stepped_prism,
    union,
    without_slivers,
)


#: Upper bound on how far manifold3d moves a cross-section vertex, metres.
SNAP_M = 1e-8
#: An offset is snapped going into integer arithmetic and coming out: up to
#: ~8 nm measured, so thrice SNAP_M.
OFFSET_SNAP_M = 3 * SNAP_M
#: Relative agreement of meshes made vertex by vertex with their exact value.
EXACT_REL = 1e-12


def inscribed_polygon_area(radius_m: float, sides: int) -> float:
    """Area of a regular ``sides``-gon with its vertices on a circle of ``radius_m``."""
    return 0.5 * sides * radius_m ** 2 * math.sin(2 * math.pi / sides)


def snapped_rel(perimeter_m: float, area_m2: float) -> float:
    """Relative area change a cross-section's snapping can cause."""
    return perimeter_m * SNAP_M / area_m2


def inscribed_radius(mesh: trimesh.Trimesh, centre) -> float:
    """Radius of the largest ball about ``centre`` inside a convex mesh: the
    smallest distance from ``centre`` to a face plane."""
    offsets = mesh.vertices[mesh.faces[:, 0]] - np.asarray(centre, float)
    return float(np.min(np.einsum("ij,ij->i", offsets, mesh.face_normals)))


# --------------------------------------------------------------------------- rods and balls


@pytest.mark.parametrize("segments", [8, 24, 48])
def test_rod_volume_is_inscribed_polygon_times_length(segments):
    r, length = 0.001, 0.05
    mesh = to_trimesh(rod((0, 0, 0), (0, 0, length), r, segments))
    assert mesh.is_watertight
    expected = inscribed_polygon_area(r, segments) * length
    assert mesh.volume == pytest.approx(expected, rel=EXACT_REL)
    # every vertex on the circle of radius r, none beyond
    radial = np.hypot(mesh.vertices[:, 0], mesh.vertices[:, 1])
    np.testing.assert_allclose(radial, r, rtol=1e-12)


@pytest.mark.parametrize("start, end", [
    ((0.01, -0.02, 0.003), (-0.015, 0.01, 0.03)),
    ((0.0, 0.0, 0.0), (-0.04, 0.0, 0.0)),
    ((0.0, 0.02, 0.0), (0.0, -0.01, 0.0)),
    ((0.005, 0.005, 0.02), (0.005, 0.005, -0.02)),
])
def test_rod_between_points_has_their_length_and_ends(start, end):
    r, m = 0.0015, 48
    start, end = np.asarray(start, float), np.asarray(end, float)
    mesh = to_trimesh(rod(start, end, r, m))
    length = np.linalg.norm(end - start)
    assert mesh.volume == pytest.approx(inscribed_polygon_area(r, m) * length, rel=1e-9)
    # The axis runs from start to end: projected on it, the rod spans [0, length].
    axis = (end - start) / length
    along = (mesh.vertices - start) @ axis
    assert along.min() == pytest.approx(0.0, abs=1e-12)
    assert along.max() == pytest.approx(length, abs=1e-12)
    # Bounding box: the end points padded by at most r * sqrt(1 - axis_i^2)
    # (a true cylinder's reach), by at least the inscribed polygon's r cos(pi/m).
    pad = np.sqrt(np.clip(1 - axis ** 2, 0, None))
    low, high = np.minimum(start, end), np.maximum(start, end)
    assert np.all(mesh.bounds[0] <= low - pad * r * math.cos(math.pi / m) + 1e-12)
    assert np.all(mesh.bounds[0] >= low - pad * r - 1e-12)
    assert np.all(mesh.bounds[1] >= high + pad * r * math.cos(math.pi / m) - 1e-12)
    assert np.all(mesh.bounds[1] <= high + pad * r + 1e-12)


def test_degenerate_rod_is_refused():
    with pytest.raises(GeometryError):
        rod((0, 0, 0), (0, 0, 0), 0.001)
    with pytest.raises(GeometryError):
        rod((0, 0, 0), (0, 0, 0.01), 0.0)
    with pytest.raises(ValueError, match="start and end"):
        rod((0, 0), (0, 0, 0.01), 0.001)


@pytest.mark.parametrize("segments", [16, 24, 48])
def test_ball_lies_between_its_inscribed_ball_and_the_sphere(segments):
    r, centre = 0.002, np.array([0.01, -0.004, 0.002])
    mesh = to_trimesh(ball(centre, r, segments))
    assert mesh.is_watertight and mesh.is_volume
    np.testing.assert_allclose(np.linalg.norm(mesh.vertices - centre, axis=1), r, rtol=1e-12)
    sphere = 4 / 3 * math.pi * r ** 3
    inner = inscribed_radius(mesh, centre)
    assert 0 < inner < r
    # The mesh is convex with its vertices on the sphere: it holds the ball
    # of its smallest face distance and lies inside the sphere.
    assert 4 / 3 * math.pi * inner ** 3 < mesh.volume < sphere
    np.testing.assert_allclose(mesh.centroid, centre, atol=1e-3 * r)


def test_rod_network_is_one_watertight_body_with_bounded_volume():
    """Two rods meeting at a right angle, joined by balls: the union holds
    each rod, and holds no more than all parts together."""
    r, m = 0.001, 24
    points = np.array([[0.0, 0.0, 0.0], [0.02, 0.0, 0.0], [0.0, 0.03, 0.0]])
    mesh = to_trimesh(rod_network(points, [(0, 1), (0, 2)], r, m))
    report = check_mesh(mesh, "network.stl")
    assert report.bodies == 1
    section = inscribed_polygon_area(r, m)
    lengths = np.array([0.02, 0.03]) - 2 * JOINT_INSET * r
    upper = section * lengths.sum() + 3 * 4 / 3 * math.pi * (JOINT_BALL_SCALE * r) ** 3
    # The rods are disjoint once each stops 2r from the corner (they are at 90 degrees).
    lower = section * (lengths.sum() - 2 * (2 * r - JOINT_INSET * r))
    assert lower < report.volume < upper


# --------------------------------------------------------------------------- ring solids

SQUARE_SIDE = 0.02


@pytest.mark.parametrize("turn", [0.0, 0.3])
def test_ring_solid_cone_over_square_is_area_height_over_three(turn):
    c, s = math.cos(turn), math.sin(turn)
    square = profiles.rectangle(SQUARE_SIDE, SQUARE_SIDE) @ np.array([[c, -s], [s, c]]).T
    h = 0.013
    mesh = to_trimesh(ring_solid(square, [1.0, 0.0], [0.0, h]))
    assert check_mesh(mesh, "cone.stl").bodies == 1
    assert mesh.volume == pytest.approx(SQUARE_SIDE ** 2 * h / 3, rel=EXACT_REL)
    assert mesh.bounds[1, 2] == pytest.approx(h, abs=1e-15)
    assert mesh.bounds[0, 2] == pytest.approx(0.0, abs=1e-15)


def test_ring_solid_frustum_has_its_exact_volume():
    """Scale 1 -> 0.5 with a flat top: V = h/3 (A1 + A2 + sqrt(A1 A2)), A2 = A1/4."""
    h, z0 = 0.01, 0.002
    square = profiles.rectangle(SQUARE_SIDE, SQUARE_SIDE)
    mesh = to_trimesh(ring_solid(square, [1.0, 0.5], [z0, z0 + h]))
    check_mesh(mesh, "frustum.stl")
    a1 = SQUARE_SIDE ** 2
    a2 = a1 / 4
    assert mesh.volume == pytest.approx(h / 3 * (a1 + a2 + math.sqrt(a1 * a2)), rel=EXACT_REL)
    top = mesh.vertices[np.isclose(mesh.vertices[:, 2], z0 + h)]
    np.testing.assert_allclose(np.abs(top[:, :2]).max(axis=0), SQUARE_SIDE / 4, rtol=1e-12)


def test_ring_solid_accepts_a_clockwise_outline():
    square = profiles.rectangle(SQUARE_SIDE, SQUARE_SIDE)[::-1]
    mesh = to_trimesh(ring_solid(square, [1.0, 0.0], [0.0, 0.01]))
    assert mesh.volume == pytest.approx(SQUARE_SIDE ** 2 * 0.01 / 3, rel=EXACT_REL)


@pytest.mark.parametrize("shift", [(0.02, 0.0), (0.0101, 0.0101)])
def test_ring_solid_rejects_a_polygon_not_star_shaped_about_the_origin(shift):
    square = profiles.rectangle(SQUARE_SIDE, SQUARE_SIDE) + np.array(shift)
    with pytest.raises(GeometryError, match="star-shaped"):
        ring_solid(square, [1.0, 0.0], [0.0, 0.01])


@pytest.mark.parametrize("scale, height", [
    ([1.0, 1.2], [0.0, 0.01]),      # not decreasing
    ([0.9, 0.0], [0.0, 0.01]),      # not starting at 1
    ([1.0, 0.0], [0.01, 0.0]),      # falling
    ([1.0, 0.5, 0.0], [0.0, 0.01]),  # mismatched lengths
])
def test_ring_solid_rejects_bad_rings(scale, height):
    with pytest.raises(ValueError):
        ring_solid(profiles.rectangle(SQUARE_SIDE, SQUARE_SIDE), scale, height)


# --------------------------------------------------------------------------- extrusions and offsets

TRIANGLE_YZ = np.array([[0.0, 0.0], [0.03, 0.0], [0.0, 0.01]])


def test_extrude_volume_and_box_exact():
    square = profiles.rectangle(SQUARE_SIDE, SQUARE_SIDE)
    z0, z1 = 0.001, 0.004
    mesh = to_trimesh(extrude(square, z0, z1))
    check_mesh(mesh, "prism.stl")
    area = SQUARE_SIDE ** 2
    assert mesh.volume == pytest.approx(area * (z1 - z0), rel=snapped_rel(4 * SQUARE_SIDE, area))
    np.testing.assert_allclose(mesh.bounds, [[-0.01, -0.01, z0], [0.01, 0.01, z1]], atol=SNAP_M)


def test_extrude_along_x_volume_and_orientation():
    x0, x1 = -0.002, 0.005
    mesh = to_trimesh(extrude_along_x(TRIANGLE_YZ, x0, x1))
    check_mesh(mesh, "prism.stl")
    area = profiles.area(TRIANGLE_YZ)
    rel = snapped_rel(profiles.perimeter(TRIANGLE_YZ), area)
    assert mesh.volume == pytest.approx(area * (x1 - x0), rel=rel)
    # the section's first coordinate is y, its second z
    np.testing.assert_allclose(mesh.bounds, [[x0, 0.0, 0.0], [x1, 0.03, 0.01]], atol=SNAP_M)


def test_extrusions_refuse_an_empty_range():
    with pytest.raises(GeometryError):
        extrude(profiles.rectangle(0.01, 0.01), 0.002, 0.002)
    with pytest.raises(GeometryError):
        extrude_along_x(TRIANGLE_YZ, 0.003, 0.001)


@pytest.mark.parametrize("d", [0.001, 0.003, 0.009])
def test_offset_inward_of_a_square_is_the_smaller_square(d):
    s = SQUARE_SIDE
    inner = offset_polygon(profiles.rectangle(s, s), -d)
    assert profiles.is_counter_clockwise(inner)
    assert len(inner) == 4
    np.testing.assert_allclose(np.abs(inner), s / 2 - d, atol=OFFSET_SNAP_M)
    assert profiles.area(inner) == pytest.approx((s - 2 * d) ** 2, abs=4 * s * OFFSET_SNAP_M)


@pytest.mark.parametrize("segments", [8, 16, 48])
def test_offset_outward_rounds_corners(segments):
    """Outward by d: the square, four d-wide strips and four quarter discs.
    The quarter discs are facetted: together an inscribed ``segments``-gon of
    radius d, so the area is s^2 + 4 s d + (m/2) d^2 sin(2 pi/m) < s^2 + 4 s d + pi d^2."""
    s, d = SQUARE_SIDE, 0.003
    outer = offset_polygon(profiles.rectangle(s, s), d, round_segments=segments)
    assert profiles.is_counter_clockwise(outer)
    expected = s * s + 4 * s * d + inscribed_polygon_area(d, segments)
    perimeter = profiles.perimeter(outer)
    assert profiles.area(outer) == pytest.approx(expected, abs=perimeter * OFFSET_SNAP_M)
    assert profiles.area(outer) < s * s + 4 * s * d + math.pi * d * d
    np.testing.assert_allclose(profiles.extents(outer), s + 2 * d, atol=2 * OFFSET_SNAP_M)
    # every vertex is on the offset curve: d from the square
    q = np.abs(outer) - s / 2
    distance = np.linalg.norm(np.clip(q, 0, None), axis=1) + np.minimum(q.max(axis=1), 0)
    np.testing.assert_allclose(distance, d, atol=OFFSET_SNAP_M)


def test_offset_too_far_inward_is_refused():
    with pytest.raises(GeometryError, match="too small"):
        offset_polygon(profiles.rectangle(0.01, 0.01), -0.006)


def test_booleans_subtract_and_unite_exactly():
    box = extrude(profiles.rectangle(0.02, 0.02), 0.0, 0.01)
    hole = extrude(profiles.rectangle(0.01, 0.01), -0.001, 0.011)
    ring = to_trimesh(difference(box, hole, "box with a square hole"))
    check_mesh(ring, "ring.stl")
    assert ring.volume == pytest.approx((0.02 ** 2 - 0.01 ** 2) * 0.01, rel=1e-5)
    other = extrude(profiles.rectangle(0.02, 0.02) + [0.03, 0.0], 0.0, 0.01)
    both = to_trimesh(union([box, other], "two boxes"))
    assert both.body_count == 2
    with pytest.raises(GeometryError, match="empty"):
        difference(hole, extrude(profiles.rectangle(0.03, 0.03), -0.01, 0.02), "hole minus everything")


def _square(half):
    return CrossSection.square((2 * half, 2 * half), center=True)


def test_stepped_prism_is_the_union_of_its_prisms():
    """A stair of squares (growing then shrinking, as a chamfered slab): one
    watertight body whose volume is the sum of the prisms', the same as the
    boolean union of the overlapping prisms."""
    halves = [8e-3, 9e-3, 10e-3, 9e-3]
    z = [0.0, 1e-3, 2e-3, 5e-3, 6e-3]
    sections = [_square(h) for h in halves]
    solid = stepped_prism(sections, z, "stair")
    expected = sum((2 * h) ** 2 * (z1 - z0) for h, z0, z1 in zip(halves, z[:-1], z[1:]))
    assert solid.volume() == pytest.approx(expected, rel=1e-12)
    union_ = union([Manifold.extrude(s, z1 - z0).translate((0.0, 0.0, z0))
                    for s, z0, z1 in zip(sections, z[:-1], z[1:])], "stair by union")
    assert solid.volume() == pytest.approx(union_.volume(), rel=1e-12)
    assert solid.genus() == 0
    report = check_mesh(to_trimesh(solid), "stair.stl")
    assert report.watertight and report.bodies == 1


def test_stepped_prism_refuses_sections_that_are_not_nested():
    apart = CrossSection.square((2e-3, 2e-3)).translate((5e-3, 0.0))
    assert stepped_prism([_square(4e-3), apart], [0.0, 1e-3, 2e-3], "crossed") is None
    # Touching is not nested: the ring between them would have no width.
    assert stepped_prism([_square(4e-3), _square(4e-3)], [0.0, 1e-3, 2e-3], "same") is None
    with pytest.raises(ValueError, match="strictly increasing"):
        stepped_prism([_square(4e-3)], [1e-3, 1e-3], "flat")


def test_without_slivers_keeps_a_clean_solid_and_collapses_picometre_edges():
    box = Manifold.cube((1e-2, 1e-2, 1e-2))
    assert without_slivers(box, "box") is box
    # A tetrahedron whose edge from (1, 0, 0) to (0, 1, 0) cm is split 2 pm from its end.
    split = np.array([1e-2, 0.0, 0.0]) + 2e-12 * np.array([-1.0, 1.0, 0.0]) / math.sqrt(2.0)
    vertices = np.vstack([[[0, 0, 0], [1e-2, 0, 0], [0, 1e-2, 0], [0, 0, 1e-2]], [split]])
    faces = np.array([[0, 2, 4], [0, 4, 1], [0, 1, 3], [1, 4, 3], [4, 2, 3], [2, 0, 3]])
    sliver = Manifold(Mesh64(vert_properties=vertices, tri_verts=faces.astype(np.uint64)))
    assert sliver.status() == Error.NoError and sliver.num_tri() == 6
    cleaned = without_slivers(sliver, "sliver")
    assert cleaned.num_tri() < sliver.num_tri()
    assert cleaned.volume() == pytest.approx(sliver.volume(), rel=1e-9)
