"""Pitch curves of non-circular gear pairs (spec gears.md sections 2 and 4)."""

import math

import numpy as np
import pytest
from scipy.optimize import brentq
from scipy.special import ellipe

from gears.expression import expression_ratio
from gears.pitch import PitchPair, elliptical_pair, pitch_pair
from gears.requirements import rotational_profile
from gears.tables import write_pitch_csv
from gears.transmission import TransmissionFunction, linear_ratio, table_ratio
from geomtools.errors import InvalidDesign

CM = 1e-2
A_PUBLISHED = 3 * CM
G0, SLOPE = 1.96, 0.306
TWO_PI = 2 * math.pi


@pytest.fixture(scope="module")
def published():
    return pitch_pair(linear_ratio(G0, SLOPE), A_PUBLISHED)


def chord_length(points):
    return float(np.sum(np.hypot(*np.diff(points, axis=0).T)))


def turning_sign(points):
    """Sign of the turn between consecutive chords (+1 left, -1 right)."""
    d = np.diff(points, axis=0)
    return np.sign(d[:-1, 0] * d[1:, 1] - d[:-1, 1] * d[1:, 0])


# -- the published pair ----------------------------------------------------

def test_published_pair_radii_and_driven_turn(published):
    assert published.r1[0] == pytest.approx(A_PUBLISHED * 1.96 / 2.96, rel=1e-12)
    assert np.all(np.diff(published.r1) < 0.0)
    np.testing.assert_allclose(published.r1 + published.r2, A_PUBLISHED, rtol=1e-12)
    expected = G0 * TWO_PI - SLOPE * TWO_PI**2 / 2
    assert expected == pytest.approx(6.2748, abs=1e-4)
    assert published.phi[-1] == pytest.approx(expected, rel=1e-12)
    assert published.phi[-1] == pytest.approx(TWO_PI, rel=2e-3)
    np.testing.assert_allclose(published.ratio, G0 - SLOPE * published.theta, rtol=1e-12)
    assert not published.closed


def test_published_pair_from_requirements_is_exactly_one_turn():
    g0, slope = rotational_profile(TWO_PI, 0.13)
    pair = pitch_pair(linear_ratio(g0, slope), A_PUBLISHED)
    assert pair.phi[-1] == pytest.approx(TWO_PI, rel=1e-12)


def test_published_arc_lengths_are_equal(published):
    s1, s2 = published.arc_length_driving(), published.arc_length_driven()
    np.testing.assert_allclose(s1, s2, rtol=1e-6, atol=1e-6 * s1[-1])
    # Independent check from the point curves themselves (chords fall short
    # of the arc by O(h^2)).
    assert chord_length(published.driving_curve()) == pytest.approx(s1[-1], rel=1e-5)
    assert chord_length(published.driven_curve()) == pytest.approx(s2[-1], rel=1e-5)


def test_published_frames(published):
    drive, driven = published.driving_curve(), published.driven_curve()
    assert drive.shape == driven.shape == (published.theta.size, 2)
    # At theta = 0 both pitch points are on the line of centres and touch:
    # driving point at (r1, 0), driven at (-r2, 0) about (A, 0).
    np.testing.assert_allclose(drive[0], [published.r1[0], 0.0], atol=1e-15)
    np.testing.assert_allclose(driven[0] + [A_PUBLISHED, 0.0], drive[0], atol=1e-15)
    # Turning the driving gear ccw by theta and the driven cw by phi brings
    # the points of angle theta onto the contact point on the line of centres.
    for j in (300, 1000, 1700):
        t, p = published.theta[j], published.phi[j]
        rot = lambda a: np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])
        contact = rot(t) @ drive[j]
        contact_driven = rot(-p) @ driven[j] + [A_PUBLISHED, 0.0]
        np.testing.assert_allclose(contact, [published.r1[j], 0.0], atol=1e-12)
        np.testing.assert_allclose(contact_driven, contact, atol=1e-12)


def test_published_convexity_and_working_range(published):
    assert published.convex_driving.all()
    concave = ~published.convex_driven
    start_concave = published.theta[np.argmax(concave)]
    # The driven curve turns concave where Gr is small (its radius grows fast
    # while it hardly turns): from about 291 deg of driving angle on.
    assert math.degrees(start_concave) == pytest.approx(291.1, abs=0.3)
    # Analytic onset: the driven curve r2(psi), psi = phi, is convex while
    # r^2 + 2 r_psi^2 - r r_psipsi > 0, with d/dpsi = (1 / Gr) d/dtheta.
    def convexity(t):
        gr = G0 - SLOPE * t
        r = A_PUBLISHED / (1 + gr)
        dr = A_PUBLISHED * SLOPE / (1 + gr) ** 2
        ddr = 2 * A_PUBLISHED * SLOPE**2 / (1 + gr) ** 3
        r_psi = dr / gr
        r_psipsi = (ddr * gr + dr * SLOPE) / gr**3
        return r * r + 2 * r_psi**2 - r * r_psipsi
    onset = brentq(convexity, 4.0, 6.2)
    step = published.theta[1] - published.theta[0]
    assert published.theta[np.argmax(concave) - 1] <= onset <= start_concave + 1e-3 * step
    assert np.all(concave[published.theta >= start_concave])
    lo, hi = published.working_range()
    assert lo == 0.0
    assert hi == pytest.approx(start_concave, abs=2 * (published.theta[1] - published.theta[0]))
    # Independent check: the chord-turning sign of the driven points flips
    # at the same angle (ccw travel, convex = left turns).
    sign = turning_sign(published.driven_curve())
    flip = published.theta[1 + np.argmax(sign < 0)]
    assert flip == pytest.approx(start_concave, abs=0.01)
    # The driving curve (travelled clockwise) always turns right.
    assert np.all(turning_sign(published.driving_curve()) < 0)
    # A minimum radius of 3 mm cuts the range where r1 drops below it,
    # which lies beyond the concave stretch: unchanged.  10 mm binds earlier
    # (r1 at the concavity onset is about 8.7 mm; r2 never drops below
    # A / 2.96 = 10.1 mm).
    assert published.working_range(3e-3) == (lo, hi)
    lo10, hi10 = published.working_range(10e-3)
    gr = 10.0 / 20.0  # r1 = A Gr / (1 + Gr) = 10 mm
    assert lo10 == 0.0
    assert hi10 == pytest.approx((G0 - gr) / SLOPE, abs=0.005)


# -- constant ratio and ellipses --------------------------------------------

@pytest.mark.parametrize("make", [
    lambda: linear_ratio(1.0, 0.0),
    lambda: expression_ratio("1"),
    lambda: table_ratio(np.linspace(0, TWO_PI, 9), np.ones(9)),
], ids=["linear", "expression", "table"])
def test_constant_ratio_gives_two_circles(make):
    func = make()
    assert isinstance(func, TransmissionFunction)
    assert func.closed
    pair = pitch_pair(func, A_PUBLISHED, samples=400)
    np.testing.assert_allclose(pair.r1, A_PUBLISHED / 2, rtol=1e-12)
    np.testing.assert_allclose(pair.r2, A_PUBLISHED / 2, rtol=1e-12)
    np.testing.assert_allclose(pair.phi, pair.theta, atol=1e-9)
    np.testing.assert_allclose(pair.curvature_driving(), 2 / A_PUBLISHED, rtol=1e-9)
    np.testing.assert_allclose(pair.curvature_driven(), 2 / A_PUBLISHED, rtol=1e-9)
    assert pair.arc_length_driving()[-1] == pytest.approx(math.pi * A_PUBLISHED, rel=1e-12)
    assert pair.working_range() == (0.0, pytest.approx(TWO_PI))


@pytest.mark.parametrize("e", [0.0, 0.2, 0.5, 0.8])
def test_elliptical_pair(e):
    pair = elliptical_pair(e, A_PUBLISHED)
    a = A_PUBLISHED / 2
    assert pair.closed
    np.testing.assert_allclose(pair.r1 + pair.r2, A_PUBLISHED, rtol=1e-12)
    assert pair.phi[-1] == pytest.approx(TWO_PI, abs=1e-12)
    assert np.all(np.diff(pair.phi) > 0)
    # phi is the integral of the ratio (checked against trapezoid).
    from scipy.integrate import cumulative_trapezoid
    np.testing.assert_allclose(cumulative_trapezoid(pair.ratio, pair.theta, initial=0),
                               pair.phi, atol=1e-4)
    assert pair.ratio.max() == pytest.approx((1 + e) / (1 - e), rel=1e-12)
    assert pair.ratio.min() == pytest.approx((1 - e) / (1 + e), rel=1e-5)
    perimeter = 4 * a * ellipe(e**2)
    assert pair.arc_length_driving()[-1] == pytest.approx(perimeter, rel=1e-9)
    assert pair.arc_length_driven()[-1] == pytest.approx(perimeter, rel=1e-9)
    # Both curves are the same ellipse seen from a focus: distances to the
    # focus at the centre and to the other one, at (2 a e, 0), add to 2 a.
    other = np.array([2 * a * e, 0.0])
    for pts in (pair.driving_curve(), pair.driven_curve()):
        np.testing.assert_allclose(np.hypot(*pts.T) + np.hypot(*(pts - other).T),
                                   2 * a, rtol=1e-12)
    assert pair.convex_driving.all() and pair.convex_driven.all()
    assert pair.working_range() == (0.0, pytest.approx(TWO_PI))


# -- tables and expressions -------------------------------------------------

def test_teaching_example_as_table():
    # r = 1 + theta / pi read as the ratio, over half a turn (over a full
    # turn the driven gear would turn 4 pi, refused below).
    theta = np.linspace(0.0, math.pi, 21)
    func = table_ratio(theta, 1 + theta / math.pi)
    assert not func.closed
    pair = pitch_pair(func, A_PUBLISHED, samples=500)
    t = pair.theta
    gr = 1 + t / math.pi
    np.testing.assert_allclose(pair.ratio, gr, rtol=1e-10)
    np.testing.assert_allclose(pair.r1, A_PUBLISHED * gr / (1 + gr), rtol=1e-10)
    np.testing.assert_allclose(pair.phi, t + t**2 / (2 * math.pi), atol=1e-10)
    np.testing.assert_allclose(pair.arc_length_driving(), pair.arc_length_driven(), rtol=1e-9)


def test_table_matches_linear():
    theta = np.linspace(0, TWO_PI, 41)
    table = pitch_pair(table_ratio(theta, G0 - SLOPE * theta), A_PUBLISHED, samples=300)
    linear = pitch_pair(linear_ratio(G0, SLOPE), A_PUBLISHED, samples=300)
    np.testing.assert_allclose(table.r1, linear.r1, rtol=1e-10)
    np.testing.assert_allclose(table.phi, linear.phi, atol=1e-10)


def test_closed_table_of_an_ellipse():
    e = 0.3
    theta = np.linspace(0, TWO_PI, 181)
    ratio = (1 - e * e) / (1 + e * e - 2 * e * np.cos(theta))
    func = table_ratio(theta, ratio)
    assert func.closed
    pair = pitch_pair(func, A_PUBLISHED)
    exact = elliptical_pair(e, A_PUBLISHED)
    np.testing.assert_allclose(pair.r1, exact.r1, rtol=1e-5)
    assert pair.phi[-1] == pytest.approx(TWO_PI, abs=1e-6)


def test_any_object_with_the_protocol_is_integrated_numerically():
    class Sine:
        domain = (0.0, math.pi)
        closed = False

        def ratio(self, theta):
            return 1.0 + 0.5 * np.sin(theta)

    assert isinstance(Sine(), TransmissionFunction)
    pair = pitch_pair(Sine(), A_PUBLISHED, samples=100)
    t = pair.theta
    np.testing.assert_allclose(pair.phi, t + 0.5 * (1 - np.cos(t)), atol=1e-8)


# -- bad input ----------------------------------------------------------------


@pytest.mark.parametrize("a", [0.0, -0.03, math.nan, math.inf])
def test_bad_centre_distance(a):
    with pytest.raises(InvalidDesign) as info:
        pitch_pair(linear_ratio(G0, SLOPE), a)
    assert info.value.field == "centre_distance_m"
    with pytest.raises(InvalidDesign) as info:
        elliptical_pair(0.5, a)
    assert info.value.field == "centre_distance_m"


@pytest.mark.parametrize("e", [1.0, 1.5, -0.1, math.nan])
def test_bad_eccentricity(e):
    with pytest.raises(InvalidDesign) as info:
        elliptical_pair(e, A_PUBLISHED)
    assert info.value.field == "eccentricity"


def test_other_bad_input():
    with pytest.raises(InvalidDesign) as info:
        linear_ratio(G0, SLOPE, turn_rad=7.0)
    assert info.value.field == "turn_rad"
    with pytest.raises(InvalidDesign) as info:
        linear_ratio(-1.0, 0.0)
    assert info.value.field == "g0"
    with pytest.raises(InvalidDesign) as info:
        table_ratio([0, 2, 1], [1, 1, 1])
    assert info.value.field == "theta_rad"
    with pytest.raises(InvalidDesign) as info:
        pitch_pair(linear_ratio(G0, SLOPE), A_PUBLISHED, samples=3)
    assert info.value.field == "samples"
    with pytest.raises(InvalidDesign) as info:
        pitch_pair(linear_ratio(G0, SLOPE), A_PUBLISHED).working_range(0.02)
    assert info.value.field == "min_radius_m"
    theta = np.linspace(0, 1, 5)
    with pytest.raises(InvalidDesign) as info:
        PitchPair(theta, np.full(5, 0.01), np.full(5, 0.01), theta, A_PUBLISHED)
    assert info.value.field == "r2"
    with pytest.raises(ValueError):
        PitchPair(theta, np.full(4, 0.01), np.full(5, 0.02), theta, A_PUBLISHED)


def test_pair_arrays_are_read_only(published):
    with pytest.raises(ValueError):
        published.r1[0] = 1.0


# -- export -------------------------------------------------------------------


def test_write_pitch_csv_round_trip(tmp_path, published):
    path = write_pitch_csv(published, tmp_path / "pitch.csv")
    with open(path) as fh:
        assert fh.readline().strip() == "theta_rad,r1_m,r2_m,phi_rad"
    table = np.loadtxt(path, delimiter=",", skiprows=1)
    assert table.shape == (published.theta.size, 4)
    # Metres in the file, not millimetres: r1(0) about 2 cm.
    assert table[0, 1] == pytest.approx(0.019865, rel=1e-4)
    back = PitchPair(*table.T, centre_distance_m=A_PUBLISHED, closed=False)
    np.testing.assert_array_equal(back.r1, published.r1)
    np.testing.assert_array_equal(back.phi, published.phi)
