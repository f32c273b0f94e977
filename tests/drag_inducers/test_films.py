"""Films over a T frame: semi-cylinder, dome and flat shells against their facetted
constructions (spec, drag_inducers section 4; analytic values in ``di_geometry``)."""

import math

import numpy as np
import pytest

from di_geometry import (
    EXACT_REL,
    RIG,
    SNAP_M,
    T,
    assert_mitred_offset,
    dome_film_volume,
    rig_film,
    rig_frame,
    same_outline,
    semi_cylinder_volume,
)
from drag_inducers.cups import film_solid
from drag_inducers.films import FilmDesign, frame_cup
from geomtools import profiles
from geomtools.meshcheck import check_mesh, to_trimesh


def vertical_hits(mesh, x: float, y: float) -> np.ndarray:
    """Heights, sorted, where the vertical line through (x, y) crosses the
    mesh (choose (x, y) off every edge)."""
    tri = mesh.triangles
    a, b, c = tri[:, 0], tri[:, 1], tri[:, 2]
    point = np.array([x, y])

    def cross(u, v):
        return u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0]

    doubled = cross(b[:, :2] - a[:, :2], c[:, :2] - a[:, :2])
    wa = cross(c[:, :2] - b[:, :2], point - b[:, :2])
    wb = cross(a[:, :2] - c[:, :2], point - c[:, :2])
    wc = cross(b[:, :2] - a[:, :2], point - a[:, :2])
    sign = np.sign(doubled)
    inside = (doubled != 0) & (np.sign(wa) == sign) & (np.sign(wb) == sign) & (np.sign(wc) == sign)
    la, lb, lc = (w[inside] / doubled[inside] for w in (wa, wb, wc))
    return np.sort(la * a[inside, 2] + lb * b[inside, 2] + lc * c[inside, 2])


def inside_solid(mesh, point) -> bool:
    """Parity of the crossings above ``point`` on its vertical line."""
    hits = vertical_hits(mesh, point[0], point[1])
    return bool(np.count_nonzero(hits > point[2]) % 2)


#: A point near the centre but off every edge and symmetry line.
NEAR_CENTRE = (1.3e-4, 1.7e-4)


@pytest.mark.parametrize("arch", ["short", "long"])
@pytest.mark.parametrize("segments", [16, 48])
def test_semi_cylinder_film_matches_the_facetted_shell(arch, segments):
    frame = rig_frame("a")
    a, b = frame.rib_m, frame.rim_m
    cup = frame_cup(frame, FilmDesign("semi-cylinder", arch, segments=segments))
    film = to_trimesh(film_solid(cup))
    check_mesh(film, "film.stl")
    # short (configuration a): arch diameter b across y, axis 2a along x;
    # long (b): arch diameter 2a across x, axis b along y.
    radius, length = (b / 2, 2 * a) if arch == "short" else (a, b)
    expected = semi_cylinder_volume(radius, length, segments)
    # both half-disc sections (outer and cavity) are snapped cross-sections
    sections = 2 * (math.pi + 2) * radius
    assert film.volume == pytest.approx(expected, abs=sections * SNAP_M * length)
    assert cup.depth_m == pytest.approx(radius, rel=1e-12)
    assert same_outline(cup.opening, frame.polygon())
    assert profiles.area(cup.opening) == pytest.approx(2 * a * b, rel=1e-12)
    np.testing.assert_allclose(film.bounds, [[-a, -b / 2, 0.0], [a, b / 2, radius]], atol=SNAP_M)


@pytest.mark.parametrize("key", ["c", "d", "e"])
def test_dome_film_matches_the_ring_stack(key):
    frame = rig_frame(key)
    film_design = rig_film(key)
    cup = frame_cup(frame, film_design)
    film = to_trimesh(film_solid(cup))
    report = check_mesh(film, "film.stl")
    area = frame.frontal_area_m2
    depth = math.sqrt(area / math.pi)  # default: radius of the circle of equal area
    assert cup.depth_m == pytest.approx(depth, rel=1e-12)
    assert same_outline(cup.opening, frame.polygon())
    assert_mitred_offset(frame.polygon(), cup.inner_footprint)
    rings = film_design.segments // 2
    assert report.volume > 0
    expected = dome_film_volume(frame.polygon(), cup.inner_footprint, depth, rings)
    assert film.volume == pytest.approx(expected, rel=EXACT_REL)
    assert film.bounds[0, 2] == pytest.approx(0.0, abs=1e-12)
    assert film.bounds[1, 2] == pytest.approx(depth, rel=1e-12)


def test_dome_depth_can_be_set():
    frame = rig_frame("d")
    cup = frame_cup(frame, FilmDesign("dome", dome_depth_m=0.012, segments=32))
    film = to_trimesh(film_solid(cup))
    assert film.bounds[1, 2] == pytest.approx(0.012, rel=1e-12)
    expected = dome_film_volume(frame.polygon(), cup.inner_footprint, 0.012, 16)
    assert film.volume == pytest.approx(expected, rel=EXACT_REL)


@pytest.mark.parametrize("key", list(RIG))
def test_flat_film_is_the_polygon_times_its_thickness(key):
    frame = rig_frame(key)
    cup = frame_cup(frame, FilmDesign("flat"))
    film = to_trimesh(film_solid(cup))
    check_mesh(film, "film.stl")
    area = frame.frontal_area_m2
    perimeter = profiles.perimeter(frame.polygon())
    assert film.volume == pytest.approx(area * T, abs=perimeter * SNAP_M * T)
    np.testing.assert_allclose(film.bounds[:, 2], [-T / 2, T / 2], atol=1e-15)


@pytest.mark.parametrize("key, arch", [("a", "short"), ("a", "long"), ("c", None), ("d", None), ("e", None)])
def test_film_is_open_at_the_frame_plane(key, arch):
    """The vertical line through the centre meets the film only near the top,
    first at the cavity's roof (depth - t) then the outer surface: nothing
    closes the opening at z = 0.  A point half way up is in the air inside
    the cup, one in the roof wall is in the film."""
    frame = rig_frame(key)
    film_design = FilmDesign("semi-cylinder", arch) if arch else rig_film(key)
    cup = frame_cup(frame, film_design)
    film = to_trimesh(film_solid(cup))
    depth = cup.depth_m
    hits = vertical_hits(film, *NEAR_CENTRE)
    assert len(hits) == 2, hits
    # so close to the crest the facets are within 0.2 mm of the smooth height
    assert hits[0] == pytest.approx(depth - T, abs=2e-4)
    assert hits[1] == pytest.approx(depth, abs=2e-4)
    assert not inside_solid(film, (*NEAR_CENTRE, depth / 2))
    assert not inside_solid(film, (*NEAR_CENTRE, -T / 2))
    assert inside_solid(film, (*NEAR_CENTRE, hits.mean()))


def test_flat_film_is_a_closed_plate():
    film = to_trimesh(film_solid(frame_cup(rig_frame("a"), FilmDesign("flat"))))
    np.testing.assert_allclose(vertical_hits(film, *NEAR_CENTRE), [-T / 2, T / 2], atol=1e-15)
