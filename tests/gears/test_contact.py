"""The outlines' overlap and first touches (gears.contact) against manifold3d booleans."""

import math

import numpy as np
import pytest
from manifold3d import CrossSection

from gears.contact import MESHING_TOL, OutlinePair
from gear_cases import centroid, turned

MM = 1e-3


def test_overlap_is_zero_exactly_when_the_booleans_find_none(short_pair):
    """Around first contact the outlines' overlap is the boolean's, and 0
    (not a sliver of rounding) before it."""
    built = short_pair
    pair = OutlinePair(built.driving_outline, built.driven_outline, built.pitch.centre_distance_m,
                       built.cutter.module_m)
    a = built.pitch.centre_distance_m
    for sample in built.mesh.in_range()[::20]:
        theta, phi = sample.theta_rad, sample.phi_rad
        for delta in sample.drive_play_rad * np.array([0.0, 0.5, 0.999, 1.001, 1.5]):
            d1 = built.driving_outline.rotate(math.degrees(theta))
            d2 = turned(built.driven_outline.translate((a, 0.0)), delta - phi, a)
            expected = (d1 ^ d2).area()
            got = pair.overlap(theta, phi - delta)
            if expected == 0.0:
                assert got == 0.0
            else:
                assert got == pytest.approx(expected, rel=1e-9)
        # Past the play the outlines overlap, before it they do not.
        assert pair.overlap(theta, phi - 1.5 * sample.drive_play_rad) > built.mesh.area_tol_m2


def test_overlap_near_a_contact_is_the_booleans(short_pair):
    """The overlap measured from the pieces near a touch (the shoelace sums
    between crossings) against a boolean of the whole outlines, as the driven
    gear turns on past first contact, slivers to 10^4 times the tolerance."""
    built = short_pair
    m = built.cutter.module_m
    a = built.pitch.centre_distance_m
    pair = OutlinePair(built.driving_outline, built.driven_outline, a, m)
    checked = 0
    for sample in built.mesh.in_range()[::15]:
        theta, phi, r = sample.theta_rad, sample.phi_rad, float(built.r2_of(sample.theta_rad))
        found = pair.contact(theta, phi, r, 1.25 * m / math.sin(built.cutter.pressure_angle_rad)
                             + math.pi * m / 2 + m, math.pi * m / (2 * r))
        drive, touching, pose = found[0], found[2], found[3]
        if len(touching) != 1:
            continue
        point = touching[0][1] - np.array([a, 0.0])
        for extra in (1.0, 3.0, 10.0, 30.0):
            delta = drive + extra * MESHING_TOL.angle_resolution_rel * m / r
            (near, centre), = pose.area(delta, [point])
            d1 = built.driving_outline.rotate(math.degrees(theta))
            d2 = turned(built.driven_outline.translate((a, 0.0)), delta - phi, a)
            whole = d1 ^ d2
            assert near == pytest.approx(whole.area(), rel=1e-6, abs=1e-3 * built.mesh.area_tol_m2)
            if whole.num_contour() == 1:
                _, expected = centroid(whole.to_polygons()[0])
                assert np.hypot(*(centre + np.array([a, 0.0]) - expected)) < 1e-9
        checked += 1
    assert checked >= 3


def test_an_outline_held_inside_the_other_overlaps_by_its_whole_area():
    """No edges cross, yet one outline lies inside the other: the boolean's area."""
    big = CrossSection.square((40 * MM, 40 * MM), True)
    small = CrossSection.circle(3 * MM, 64)
    pair = OutlinePair(big, small, 5 * MM, 1 * MM)
    assert pair.overlap(0.3, -0.2) == pytest.approx(small.area(), rel=1e-12)
    apart = OutlinePair(big, small, 40 * MM, 1 * MM)
    assert apart.overlap(0.0, 0.0) == 0.0


@pytest.mark.parametrize("where", [0, 100])
def test_overlap_from_nearby_pieces_matches_the_boolean_across_a_contour_seam(where):
    """Two disks overlapping by a sliver at vertex ``where`` of the larger
    one's contour (0: the pieces used run over the contour's seam)."""
    from gears.contact import Outline, overlap_near

    big = CrossSection.circle(20 * MM, 400)
    one = Outline(big, 0.05 * MM)
    corner = np.array([one.x[where], one.y[where]])
    outward = corner / np.hypot(*corner)
    small = CrossSection.circle(2 * MM, 200).translate(tuple(corner + outward * (2 * MM - 20e-6)))
    two = Outline(small, 0.05 * MM)
    pick = lambda o: np.flatnonzero(np.hypot(o.px + o.pdx / 2 - corner[0], o.py + o.pdy / 2 - corner[1])
                                    <= 0.6 * MM)
    i1, i2 = pick(one), pick(two)
    if where == 0:
        assert i1[0] == 0 and i1[-1] == len(one.px) - 1  # the seam is inside the stretch
    area, centre = overlap_near(one, i1, one.px[i1], one.py[i1], one.pdx[i1], one.pdy[i1],
                                 two, i2, two.px[i2], two.py[i2], two.pdx[i2], two.pdy[i2])
    whole = big ^ small
    assert whole.area() > 0.0
    assert area == pytest.approx(whole.area(), rel=1e-9)
    _, expected = centroid(whole.to_polygons()[0])
    assert np.hypot(*(centre - expected)) < 1e-10
