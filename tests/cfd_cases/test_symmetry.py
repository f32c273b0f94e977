"""Mirror planes of bodies and the half / quarter tunnels cut at them."""

import numpy as np
import pytest
import trimesh
from foamlib import FoamFile

from cfd_cases.spec import CfdCaseSpec, preset
from cfd_cases.symmetry import MIRROR_TOL, ROUNDING_TOL, mirror_planes, point_triangle_distance, symmetry_of, turned
from cfd_cases.writer import write_case
from drag_inducers.build import ShapeDesign, build_di_set, build_shape_set
from drag_inducers.optimise import optimise_frames
from drag_inducers.rig import PUBLISHED_LIMITS, rig_designs
from geomtools.errors import InvalidDesign


def _shape(name, perimeter_m):
    return build_shape_set(ShapeDesign(name, perimeter_m=perimeter_m))


def _brute_distance(point, a, b, c, n=400):
    """Distance to a triangle by dense sampling of it (an upper bound, close for large n)."""
    u, v = np.meshgrid(np.linspace(0, 1, n), np.linspace(0, 1, n))
    keep = u + v <= 1
    samples = a + u[keep, None] * (b - a) + v[keep, None] * (c - a)
    return np.linalg.norm(samples - point, axis=1).min()


def test_point_triangle_distance_matches_sampling_in_every_region():
    rng = np.random.default_rng(3)
    a, b, c = np.array([0.0, 0, 0]), np.array([1.0, 0, 0]), np.array([0.2, 0.8, 0])
    points = rng.uniform(-1, 2, size=(40, 3))
    exact = point_triangle_distance(points, *(np.repeat(x[None], 40, axis=0) for x in (a, b, c)))
    brute = np.array([_brute_distance(p, a, b, c) for p in points])
    # Sampling overestimates by at most the grid spacing.
    assert np.all(exact <= brute + 1e-12)
    assert np.allclose(exact, brute, atol=3e-3)


def test_plate_and_cup_have_two_planes_at_right_angles():
    for name, perimeter in (("plate", 0.08), ("hemisphere", 0.12)):
        body = _shape(name, perimeter).parts["di"]
        symmetry = symmetry_of(body, "auto")
        assert symmetry.planes == ("x", "y"), name
        assert symmetry.factor == 4
        assert abs(symmetry.normal_deg) <= 90


def test_a_bump_on_one_side_breaks_the_plane_it_crosses():
    plate = trimesh.creation.box(extents=(0.02, 0.02, 0.001))
    bump = trimesh.creation.box(extents=(0.004, 0.004, 0.002))
    bump.apply_translation([0.006, 0.0, 0.0015])
    body = trimesh.boolean.union([plate, bump], engine="manifold")
    angles, centre = mirror_planes(body)
    degrees = sorted(round(float(np.degrees(a)) % 180, 3) for a in angles)
    # The bump on +x leaves only the plane y = 0 (normal along y, 90 degrees).
    assert degrees == [90.0]
    assert symmetry_of(body, "auto").planes == ("x",)
    assert symmetry_of(body, "off").planes == ()


def test_turned_body_has_its_planes_on_the_axes():
    body = _shape("plate", 0.08).parts["di"].copy()
    body.apply_transform(trimesh.transformations.rotation_matrix(np.radians(30), [0, 0, 1]))
    symmetry = symmetry_of(body, "auto")
    assert symmetry.planes == ("x", "y")
    # A square's planes are 45 degrees apart: the turn is one of them, at most 45 degrees.
    assert (symmetry.normal_deg - 30.0) % 45.0 == pytest.approx(0.0, abs=0.05) or (
        symmetry.normal_deg - 30.0) % 45.0 == pytest.approx(45.0, abs=0.05)
    assert abs(symmetry.normal_deg) <= 45.05
    square = turned(body, symmetry)
    assert square.volume == pytest.approx(body.volume, rel=1e-9)
    # Turned so that its planes are x = c and y = c: no further turn is needed.
    again = symmetry_of(square, "auto")
    assert again.planes == ("x", "y") and again.normal_deg == pytest.approx(0.0, abs=0.05)


@pytest.fixture(scope="module")
def rig_bodies():
    optimisation = optimise_frames(PUBLISHED_LIMITS)
    return {d.name: build_di_set(d.design).parts["di"] for d in rig_designs(optimisation)}


def test_every_rig_design_has_a_mirror_plane_through_the_flow_axis(rig_bodies):
    for name, body in rig_bodies.items():
        symmetry = symmetry_of(body, "auto")
        assert symmetry.planes, f"{name}: no mirror plane found"


def test_quarter_tunnel_case(tmp_path):
    built = _shape("plate", 0.08)
    record = built.record
    spec = CfdCaseSpec("plate", record["frontal_area_m2"], record["reference_length_m"],
                       mesh=preset("ci", symmetry="auto"))
    case = write_case(spec, built.parts["di"], tmp_path / "plate")
    coeffs = FoamFile(case / "system" / "controlDict")["functions"]["forceCoeffs"]
    assert coeffs["Aref"] == pytest.approx(record["frontal_area_m2"] / 4)
    boundary = dict(FoamFile(case / "system" / "blockMeshDict")["boundary"])
    assert boundary["symmetry"]["type"] == "symmetry"
    assert len(boundary["symmetry"]["faces"]) == 2 and len(boundary["sides"]["faces"]) == 2
    for field in ("U", "p", "k", "omega", "nut"):  # the presets' k-omega SST
        assert FoamFile(case / "0" / field)["boundaryField"]["symmetry"]["type"] == "symmetry"
    vertices = np.asarray(FoamFile(case / "system" / "blockMeshDict")["vertices"], dtype=float)
    assert vertices[:, 0].min() == pytest.approx(0.0, abs=1e-12)
    assert vertices[:, 1].min() == pytest.approx(0.0, abs=1e-12)
    full = CfdCaseSpec("plate", record["frontal_area_m2"], record["reference_length_m"],
                       mesh=preset("ci", symmetry="off"))
    whole = write_case(full, built.parts["di"], tmp_path / "whole")
    assert "symmetry" not in dict(FoamFile(whole / "system" / "blockMeshDict")["boundary"])


def test_symmetry_setting_is_checked():
    with pytest.raises(InvalidDesign, match="symmetry must be one of off, auto, got 'half'"):
        preset("ci", symmetry="half")


# --------------------------------------------------------------------------- the tolerance


def _planes(body):
    symmetry = symmetry_of(body, "auto")
    return symmetry.planes, symmetry.normal_deg


def _moved(body, vertices):
    copy = body.copy()
    copy.vertices = vertices
    return copy


@pytest.mark.parametrize("name, perimeter", [("hemisphere", 0.12), ("plate", 0.08)])
def test_float32_rounding_of_the_stl_keeps_the_planes(name, perimeter):
    body = _shape(name, perimeter).parts["di"]
    # What an STL in mm holds: each coordinate rounded to float32.
    stored = (np.asarray(body.vertices) * 1e3).astype(np.float32).astype(float) / 1e3
    # And a jitter of 1e-7 of the body's size on every coordinate.
    size = float(np.linalg.norm(body.extents))
    jitter = np.random.default_rng(5).uniform(-1e-7, 1e-7, body.vertices.shape) * size
    for vertices in (stored, np.asarray(body.vertices) + jitter):
        assert _planes(_moved(body, vertices)) == _planes(body) == (("x", "y"), 0.0)


def _sheared_plate(shift_of_tol):
    """A 20 x 10 x 1 mm plate sheared along x so that its mirror in x = 0 misses
    it by ``shift_of_tol`` times MIRROR_TOL of its diagonal at its corners."""
    plate = trimesh.creation.box(extents=(0.02, 0.01, 0.001))
    size = float(np.linalg.norm(plate.extents))
    miss = shift_of_tol * MIRROR_TOL * size
    vertices = np.asarray(plate.vertices).copy()
    # x += s y moves the corners at y = +-5 mm by s 5 mm; the mirror of one misses its partner by twice that.
    vertices[:, 0] += (miss / 2) / 0.005 * vertices[:, 1]
    return _moved(plate, vertices)


def test_a_body_off_symmetry_by_more_than_the_tolerance_has_no_plane():
    angles, _ = mirror_planes(_sheared_plate(3.0))
    assert angles == []
    assert symmetry_of(_sheared_plate(3.0), "auto").planes == ()
    # Within the tolerance the rectangle's two planes stand.
    assert symmetry_of(_sheared_plate(0.3), "auto").planes == ("x", "y")


def test_the_rounding_tolerance_is_far_under_the_mirror_tolerance():
    # Rounding a float32 coordinate is 6e-8 of it; the search's tolerance covers a body
    # 100 sizes from its origin and stays a hundredth of what a plane may miss by.
    assert 2.0 ** -24 * 100 < ROUNDING_TOL <= MIRROR_TOL / 100
