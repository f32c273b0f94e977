"""Teeth cut by a rack rolled along a pitch curve (gears.teeth): pitch curves, refusals, placements."""

import math

import numpy as np
import pytest

from gears.rack import RackCutter
from gears.spur import spur_gear
from gears.teeth import PitchCurve, circle_curve, cut_teeth
from geomtools.errors import InvalidDesign

MM = 1e-3
DEG = math.pi / 180.0
TWO_PI = 2.0 * math.pi


# -- pitch curves -------------------------------------------------------------

@pytest.mark.parametrize("counter_clockwise", [True, False])
def test_circle_pitch_curve(counter_clockwise):
    r = 20 * MM
    angle = np.linspace(0.0, TWO_PI, 721)
    sign = 1.0 if counter_clockwise else -1.0
    curve = PitchCurve(r * np.column_stack([np.cos(sign * angle), np.sin(sign * angle)]),
                       angle, closed=True)
    assert curve.counter_clockwise is counter_clockwise
    # Periodic spline arc length: measured error 8e-12.
    assert curve.length_m == pytest.approx(TWO_PI * r, rel=1e-10)
    s = np.linspace(0.0, curve.length_m, 1441)
    # The spline's second derivative is O(h^2) off: h^2 / 12 = 6.3e-6 for
    # h = 2 pi / 720 (measured 6.35e-6, at the samples).
    h = TWO_PI / 720
    np.testing.assert_allclose(curve.curvature(s) * r, 1.0, atol=1.05 * h * h / 12)
    point, tangent, normal = curve.frame(s)
    radial = point / np.linalg.norm(point, axis=1, keepdims=True)
    np.testing.assert_allclose(np.linalg.norm(point, axis=1), r, rtol=1e-9)
    # Outward normal whatever the direction of travel.
    np.testing.assert_allclose(np.einsum("ij,ij->i", normal, radial), 1.0, atol=1e-9)
    np.testing.assert_allclose(np.einsum("ij,ij->i", tangent, radial), 0.0, atol=1e-9)
    # The tangent turns with the parameter's direction.
    cross = radial[:, 0] * tangent[:, 1] - radial[:, 1] * tangent[:, 0]
    np.testing.assert_allclose(cross, sign, atol=1e-9)
    np.testing.assert_allclose(np.linalg.norm(curve.offset(s, 1 * MM), axis=1), r + 1 * MM, rtol=1e-9)
    # Arc length and its inverse (Newton steps: exact to rounding).
    t = np.linspace(0.01, TWO_PI - 0.01, 57)
    np.testing.assert_allclose(curve.arc_length_at(t), r * t, rtol=1e-9)
    np.testing.assert_allclose(curve.param_at(curve.arc_length_at(t)), t, atol=1e-12)
    # A closed curve wraps.
    np.testing.assert_allclose(curve.param_at(curve.length_m + r * t[:5]), t[:5], atol=1e-12)


def test_ellipse_pitch_curve():
    from scipy.special import ellipe
    a, b = 30 * MM, 20 * MM
    angle = np.linspace(0.0, TWO_PI, 721)
    curve = PitchCurve(np.column_stack([a * np.cos(angle), b * np.sin(angle)]), angle, closed=True)
    # Perimeter 4 a E(e^2): spline quadrature, measured 8e-12.
    assert curve.length_m == pytest.approx(4 * a * ellipe(1 - (b / a) ** 2), rel=1e-10)
    s = curve.arc_length_at(np.array([0.0, math.pi / 2, math.pi, 3 * math.pi / 2]))
    np.testing.assert_allclose(s / curve.length_m, [0.0, 0.25, 0.5, 0.75], atol=1e-12)
    # Vertex curvatures a / b^2 and b / a^2, spline error O(h^2) as for the circle.
    np.testing.assert_allclose(curve.curvature(s), [a / b**2, b / a**2, a / b**2, b / a**2], rtol=1e-5)
    # Where arc length is not proportional to the parameter, param_at still
    # inverts arc_length_at (Newton on the spline speed: rounding only).
    t = np.linspace(0.003, TWO_PI - 0.003, 101)
    np.testing.assert_allclose(curve.param_at(curve.arc_length_at(t)), t, atol=1e-12)


def test_pitch_curve_refusals():
    r = 20 * MM
    angle = np.linspace(0.0, TWO_PI, 721)
    ring = r * np.column_stack([np.cos(angle), np.sin(angle)])
    with pytest.raises(ValueError, match="last point must repeat its first"):
        PitchCurve(ring[:-1], angle[:-1], closed=True)
    with pytest.raises(ValueError, match="n >= 4"):
        PitchCurve(ring[:3], angle[:3])
    with pytest.raises(ValueError, match="strictly increasing"):
        PitchCurve(ring[:6], np.array([0.0, 1.0, 1.0, 2.0, 3.0, 4.0]))
    # Not star-shaped about the axis: the polar angle turns back half way ...
    t = np.linspace(0.0, math.pi, 50)
    with pytest.raises(InvalidDesign) as info:
        PitchCurve(r * np.column_stack([np.cos(np.sin(t)), np.sin(np.sin(t))]), t)
    assert info.value.field == "pitch_curve"
    assert "not star-shaped" in str(info.value)
    # ... or the curve runs radially.
    with pytest.raises(InvalidDesign) as info:
        PitchCurve(np.column_stack([np.linspace(10 * MM, 20 * MM, 10), np.zeros(10)]), np.arange(10.0))
    assert info.value.field == "pitch_curve"


def test_cut_teeth_refusals():
    cutter = RackCutter(2e-3, 20 * DEG)
    circle = circle_curve(20 * MM)
    with pytest.raises(InvalidDesign) as info:
        cut_teeth(circle_curve(20.5 * MM), cutter)
    assert info.value.field == "teeth"
    with pytest.raises(InvalidDesign) as info:
        cut_teeth(circle, cutter, placements_per_pitch=4)
    assert info.value.field == "placements_per_pitch"
    with pytest.raises(InvalidDesign) as info:
        cut_teeth(circle, cutter, span_m=(0.0, cutter.pitch_m))
    assert info.value.field == "span_m"
    with pytest.raises(InvalidDesign) as info:
        spur_gear(5, cutter)
    assert info.value.field == "teeth"
    with pytest.raises(InvalidDesign) as info:
        spur_gear(20.0, cutter)
    assert info.value.field == "teeth"


# -- placements ---------------------------------------------------------------

def test_placement_reach_and_density_do_not_change_the_gear():
    cutter = RackCutter(2 * MM, 20 * DEG)
    circle = circle_curve(20 * MM)
    area = {}
    for reach, placements in ((1, 32), (2, 32), (1, 64)):
        profile = cut_teeth(circle, cutter, space_phase_m=cutter.pitch_m / 2,
                            placements_per_pitch=placements, reach_pitches=reach)
        area[reach, placements] = profile.section
    base = area[1, 32]
    # Wider reach: the extra placements never reach the blank.  Measured
    # 5e-9 (polygon boolean noise; the wider cut even has more area).
    wider = area[2, 32]
    assert ((base - wider).area() + (wider - base).area()) / base.area() < 1e-7
    # Twice the placements: the flanks match to the scallop; only the root
    # fillet, traced by the faceted tip corner, shifts.  Measured 1.46e-5.
    denser = area[1, 64]
    assert abs(denser.area() - base.area()) / base.area() < 3e-5
    assert ((base - denser).area() + (denser - base).area()) / base.area() < 3e-5
