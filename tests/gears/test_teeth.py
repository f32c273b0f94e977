"""Gear teeth cut by a rolled rack (spec gears.md: teeth, tooth checks, mesh, body).

The generator is checked where the answer is known in closed form: a rack
rolled round a circle cuts an involute spur gear, so root and tip circles,
flank shape, base circle, tooth thickness at any radius, undercut, pointed
teeth, contact ratio, backlash and pressure angle of a pair all have
textbook values.

Recurring numbers in the tolerances:

- the flanks are the envelope of the cutter's straight flank placed every
  ``p / placements_per_pitch`` of rolling, i.e. turned by ``dpsi = p / (n r)``
  between placements.  Neighbouring flank lines meet ``rho dpsi^2 / 8``
  outside the involute (``rho = sqrt(R^2 - r_b^2)`` its radius of curvature),
  about 0.14 um at the tip of the 20-tooth, 2 mm gear: the *scallop*.  The
  cut is an intersection of half planes tangent to the involute, so it never
  lies inside it (apart from undercut);
- the root circle is the envelope of the cutter's flat tip, met exactly
  (to about 10 nm) in the middle of each root.
"""

import functools
import math

import numpy as np
import pytest
from scipy.optimize import brentq, least_squares

from gears.body import BODY_SIMPLIFY_M, BodySpec, Bore, BoreKind, gear_body
from gears.contact import MESHING_TOL
from gears.meshing import check_meshing
from gears.rack import RackCutter
from gears.spur import involute_thickness, spur_gear
from gears.teeth import PitchCurve, circle_curve, cut_teeth
from gears.toothcheck import TOOTH_TOL, check_teeth, locate
from geomtools.errors import InvalidDesign
from geomtools.meshcheck import to_trimesh

MM = 1e-3
DEG = math.pi / 180.0
TWO_PI = 2.0 * math.pi


# -- helpers ------------------------------------------------------------------

def inv(x):
    """Involute function."""
    return np.tan(x) - x


def inv_inverse(y):
    """Solve ``tan(x) - x = y`` for 0 < x < 1.3 (Newton from the small-angle guess)."""
    x = np.cbrt(3.0 * np.asarray(y, float))
    for _ in range(40):
        x = x - (np.tan(x) - x - y) / np.tan(x) ** 2
    return x


def shoelace(points):
    x, y = np.asarray(points, float).T
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


def line_crossings(polygon, v):
    """Sorted ``u`` where the closed polygon's edges cross the line ``v`` = const."""
    p0 = np.asarray(polygon, float)
    p1 = np.roll(p0, -1, axis=0)
    hit = (p0[:, 1] - v) * (p1[:, 1] - v) < 0.0
    t = (v - p0[hit, 1]) / (p1[hit, 1] - p0[hit, 1])
    return np.sort(p0[hit, 0] + t * (p1[hit, 0] - p0[hit, 0]))


def circle_crossings(outline, radius):
    """Polar angles where the closed outline's straight edges cross ``radius``."""
    p0 = np.asarray(outline, float)
    p1 = np.roll(p0, -1, axis=0)
    r0, r1 = np.hypot(*p0.T), np.hypot(*p1.T)
    idx = np.flatnonzero((r0 - radius) * (r1 - radius) < 0.0)
    d = p1[idx] - p0[idx]
    a = np.einsum("ij,ij->i", d, d)
    b = 2.0 * np.einsum("ij,ij->i", p0[idx], d)
    c = np.einsum("ij,ij->i", p0[idx], p0[idx]) - radius * radius
    root = np.sqrt(b * b - 4.0 * a * c)
    t1, t2 = (-b + root) / (2.0 * a), (-b - root) / (2.0 * a)
    t = np.where((t1 >= 0.0) & (t1 <= 1.0), t1, t2)
    q = p0[idx] + t[:, None] * d
    return np.arctan2(q[:, 1], q[:, 0])


def about_tooth(angle, teeth):
    """Tooth index (teeth centred at 2 pi k / z) and angle from that tooth's centre."""
    k = np.round(np.asarray(angle) * teeth / TWO_PI)
    return (k % teeth).astype(int), angle - k * TWO_PI / teeth


def thickness_at(outline, radius, teeth):
    """Arc thickness of every tooth at ``radius`` (outline crossings), and the
    number of crossings each tooth had."""
    k, rel = about_tooth(circle_crossings(outline, radius), teeth)
    counts = np.bincount(k, minlength=teeth)
    thick = np.array([radius * (rel[k == i].max() - rel[k == i].min()) if counts[i] else 0.0
                      for i in range(teeth)])
    return thick, counts


def min_edge_radius(outline):
    """Smallest distance of the closed outline's edges (not just vertices) from the axis."""
    p0 = np.asarray(outline, float)
    d = np.roll(p0, -1, axis=0) - p0
    t = np.clip(-np.einsum("ij,ij->i", p0, d) / np.einsum("ij,ij->i", d, d), 0.0, 1.0)
    return float(np.hypot(*(p0 + t[:, None] * d).T).min())


def form_radius(cutter, pitch_radius):
    """Radius where the generated involute starts.

    The cutter's straight flank ends at depth ``h = (ha + c) m - rho m (1 -
    sin a)`` (the fillet's tangent point); a flank point at depth ``h``
    touches the gear on the line of action ``h / sin a`` from the pitch point,
    at radius ``sqrt(r_b^2 + (r sin a - h / sin a)^2)``.  Beyond the
    interference point (undercut) the involute reaches down to the base circle.
    """
    a = cutter.pressure_angle_rad
    base = pitch_radius * math.cos(a)
    h = cutter.dedendum_m - cutter.tip_radius_coef * cutter.module_m * (1.0 - math.sin(a))
    along = pitch_radius * math.sin(a) - h / math.sin(a)
    return math.hypot(base, along) if along > 0.0 else base


@functools.cache
def cut(teeth, module_m, alpha_deg, backlash_m=0.0, placements=32, **cutter_kw):
    """Spur gears are cut once per session (about 0.2-0.5 s each)."""
    cutter = RackCutter(module_m, alpha_deg * DEG, backlash_m=backlash_m, **cutter_kw)
    return spur_gear(teeth, cutter, placements_per_pitch=placements)


# -- the rack -----------------------------------------------------------------

@pytest.mark.parametrize("m, alpha_deg, j", [(2 * MM, 20.0, 0.0), (2 * MM, 20.0, 0.1 * MM),
                                              (1 * MM, 14.5, 0.0), (1.5 * MM, 20.0, 0.05 * MM)])
def test_rack_derived_sizes(m, alpha_deg, j):
    cutter = RackCutter(m, alpha_deg * DEG, backlash_m=j)
    p = math.pi * m
    # Pure arithmetic on the inputs: equal to rounding.
    assert cutter.pitch_m == pytest.approx(p, rel=1e-15)
    assert cutter.addendum_m == pytest.approx(m, rel=1e-15)
    assert cutter.dedendum_m == pytest.approx(1.25 * m, rel=1e-15)
    assert cutter.tooth_thickness_m == pytest.approx(p / 2 - j / 2, rel=1e-15)
    assert cutter.half_width_at_pitch_m == pytest.approx(p / 4 + j / 4, rel=1e-15)
    assert cutter.tip_half_width_m == pytest.approx(
        p / 4 + j / 4 - 1.25 * m * math.tan(alpha_deg * DEG), rel=1e-12)


@pytest.mark.parametrize("rho", [0.25, 0.0])
@pytest.mark.parametrize("j", [0.0, 0.1 * MM])
def test_rack_tooth_outline(rho, j):
    m, alpha = 2 * MM, 20 * DEG
    cutter = RackCutter(m, alpha, backlash_m=j, tip_radius_coef=rho)
    tooth = cutter.tooth_outline()
    u, v = tooth.T
    assert shoelace(tooth) > 0.0  # counter-clockwise
    # Mirror image in u = 0, traversed backwards, is the same polygon.
    np.testing.assert_allclose(tooth[::-1] * [-1.0, 1.0], tooth, atol=1e-15)
    # Width p/2 + j/2 at the pitch line (two crossings; straight flanks there).
    crossings = line_crossings(tooth, 0.0)
    assert crossings.size == 2
    assert crossings[1] - crossings[0] == pytest.approx(cutter.pitch_m / 2 + j / 2, rel=1e-12)
    # Tip at -(ha + c) m, flat top at (ha + 1) m by default.
    assert v.min() == pytest.approx(-1.25 * m, rel=1e-12)
    assert v.max() == pytest.approx(2.0 * m, rel=1e-12)
    assert cutter.tooth_outline(top_m=5 * m)[:, 1].max() == pytest.approx(5 * m, rel=1e-12)
    # The straight flank (the longest edge of the right side) slopes du/dv = tan(alpha).
    edges = np.diff(tooth[: len(tooth) // 2], axis=0)
    flank = edges[np.argmax(np.hypot(*edges.T))]
    assert flank[0] / flank[1] == pytest.approx(math.tan(alpha), rel=1e-12)
    # No vertex lies outside the sharp (unrounded) tooth w(v) = w0 + v tan(alpha).
    w = cutter.half_width_at_pitch_m + v * math.tan(alpha)
    assert np.all(np.abs(u) <= w + 1e-15)
    if rho == 0.0:
        assert len(tooth) == 4
        np.testing.assert_allclose(np.sort(u[v == v.min()]),
                                   [-cutter.tip_half_width_m, cutter.tip_half_width_m], rtol=1e-12)
    else:
        # The fillet: a quarter-ish arc of radius rho m tangent to tip and flank.
        fillet = tooth[:9]
        centre_v = -1.25 * m + rho * m
        centre_u = (cutter.half_width_at_pitch_m + centre_v * math.tan(alpha)
                    - rho * m / math.cos(alpha))
        np.testing.assert_allclose(np.hypot(fillet[:, 0] - centre_u, fillet[:, 1] - centre_v),
                                   rho * m, rtol=1e-12)
        assert fillet[0, 1] == pytest.approx(-1.25 * m, rel=1e-12)
        assert fillet[-1, 1] == pytest.approx(-1.25 * m + rho * m * (1 - math.sin(alpha)), rel=1e-12)


@pytest.mark.parametrize("teeth, j", [(1, 0.0), (3, 0.0), (4, 0.1 * MM)])
def test_mating_rack_outline(teeth, j):
    m, alpha = 2 * MM, 20 * DEG
    cutter = RackCutter(m, alpha, backlash_m=j)
    base = 1.5 * m
    rack = cutter.mating_rack_outline(teeth, base_m=base)
    p, ha, hf = cutter.pitch_m, m, 1.25 * m
    u, v = rack.T
    assert shoelace(rack) > 0.0  # counter-clockwise
    assert v.min() == pytest.approx(-hf - base, rel=1e-12)
    assert v.max() == pytest.approx(ha, rel=1e-12)
    assert u.min() == pytest.approx(-p / 2, rel=1e-12)
    assert u.max() == pytest.approx((teeth - 0.5) * p, rel=1e-12)
    # Trapezoid teeth, p/2 - j/2 thick at the pitch line, on a solid base.
    half = (p / 2 - j / 2) / 2
    tooth_area = 2 * half * (ha + hf) - math.tan(alpha) * (ha ** 2 - hf ** 2)
    assert shoelace(rack) == pytest.approx(teeth * (tooth_area + p * base), rel=1e-12)
    crossings = line_crossings(rack, 0.0).reshape(teeth, 2)
    np.testing.assert_allclose(crossings[:, 1] - crossings[:, 0], p / 2 - j / 2, rtol=1e-12)
    np.testing.assert_allclose(crossings.mean(axis=1), p * np.arange(teeth), atol=1e-15)
    # Default base is 2 m.
    assert cutter.mating_rack_outline(2)[:, 1].min() == pytest.approx(-hf - 2 * m, rel=1e-12)


@pytest.mark.parametrize("kwargs, field, quoted", [
    ({"module_m": 0.0}, "module_m", "got 0 m"),
    ({"module_m": -1e-3}, "module_m", "got -0.001 m"),
    ({"module_m": math.nan}, "module_m", "got nan"),
    ({"module_m": math.inf}, "module_m", "got inf"),
    ({"module_m": True}, "module_m", "got True"),
    ({"module_m": "2mm"}, "module_m", "got '2mm'"),
    ({"pressure_angle_rad": 4.9 * DEG}, "pressure_angle_rad", "4.9 deg is outside [5, 35] deg"),
    ({"pressure_angle_rad": 36 * DEG}, "pressure_angle_rad", "36 deg is outside [5, 35] deg"),
    ({"pressure_angle_rad": math.nan}, "pressure_angle_rad", "got nan"),
    ({"pressure_angle_rad": False}, "pressure_angle_rad", "got False"),
    ({"addendum_coef": 0.0}, "addendum_coef", "0 is outside (0, 2]"),
    ({"addendum_coef": 2.1}, "addendum_coef", "2.1 is outside (0, 2]"),
    ({"addendum_coef": math.nan}, "addendum_coef", "got nan"),
    ({"clearance_coef": -0.1}, "clearance_coef", "-0.1 is outside [0, 1]"),
    ({"clearance_coef": 1.1}, "clearance_coef", "1.1 is outside [0, 1]"),
    ({"backlash_m": -1e-6}, "backlash_m", "backlash -0.001 mm is outside [0, p/4 = 1.571 mm]"),
    ({"backlash_m": 1.6e-3}, "backlash_m", "backlash 1.6 mm is outside [0, p/4 = 1.571 mm]"),
    ({"backlash_m": True}, "backlash_m", "got True"),
    ({"tip_radius_coef": -0.1}, "tip_radius_coef", "coefficient -0.1 (radius over module)"),
    ({"tip_radius_coef": 0.39}, "tip_radius_coef", ("coefficient 0.39 (radius over module) is "
                                                    "outside [0, 0.38]")),
    ({"tip_radius_coef": math.nan}, "tip_radius_coef", "got nan"),
    # A cutter tooth narrower than nothing at its tip: 35 deg with the
    # standard depth (pi/4 < 1.25 tan 35 deg).
    ({"pressure_angle_rad": 35 * DEG}, "pressure_angle_rad", "comes to a point"),
])
def test_rack_invalid_inputs(kwargs, field, quoted):
    args = {"module_m": 2e-3, "pressure_angle_rad": 20 * DEG} | kwargs
    with pytest.raises(InvalidDesign) as info:
        RackCutter(**args)
    assert info.value.field == field
    assert quoted in str(info.value)


def test_rack_range_ends_are_accepted():
    m = 2e-3
    base = RackCutter(m, 20 * DEG)
    # The tip radius limit for the standard 20 deg rack binds on the mating
    # tips: c m / (1 - sin a) / m = 0.25 / (1 - sin 20 deg) = 0.380.
    assert base.tip_radius_limit == pytest.approx(0.25 / (1 - math.sin(20 * DEG)), rel=1e-12)
    assert RackCutter(m, 20 * DEG, tip_radius_coef=base.tip_radius_limit).tip_radius_coef \
        == base.tip_radius_limit
    assert RackCutter(m, 5 * DEG).pressure_angle_rad == 5 * DEG
    assert RackCutter(m, 20 * DEG, backlash_m=math.pi * m / 4).backlash_m == math.pi * m / 4
    assert RackCutter(m, 20 * DEG, addendum_coef=2.0, clearance_coef=0.1,
                      tip_radius_coef=0.0).addendum_m == pytest.approx(2 * m, rel=1e-15)
    assert RackCutter(m, 20 * DEG, clearance_coef=0.0, tip_radius_coef=0.0).dedendum_m == m
    # On a short, wide-angled tooth the tip width binds instead:
    # w_tip / tan(45 deg - a / 2) / m.
    wide = RackCutter(m, 30 * DEG, tip_radius_coef=0.0)
    expected = wide.tip_half_width_m / math.tan(math.pi / 4 - 15 * DEG) / m
    assert wide.tip_radius_limit == pytest.approx(expected, rel=1e-12)
    assert expected < 0.25 / (1 - math.sin(30 * DEG))
    # Integers are numbers too.
    assert RackCutter(1, 20 * DEG).module_m == 1.0


@pytest.mark.parametrize("teeth, base_m, field", [(0, None, "rack_teeth"), (True, None, "rack_teeth"),
                                                  (2.0, None, "rack_teeth"), (2, 0.0, "base_m"),
                                                  (2, math.nan, "base_m")])
def test_mating_rack_invalid(teeth, base_m, field):
    with pytest.raises(InvalidDesign) as info:
        RackCutter(2e-3, 20 * DEG).mating_rack_outline(teeth, base_m=base_m)
    assert info.value.field == field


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


# -- involute spur gears ------------------------------------------------------

SPUR_CASES = [(20, 2 * MM, 20.0, 0.0), (20, 2 * MM, 20.0, 0.1 * MM),
              (32, 1 * MM, 14.5, 0.0), (40, 1.5 * MM, 20.0, 0.05 * MM)]


class Spur:
    """A cut gear with its textbook radii and its outline in polar form."""

    def __init__(self, teeth, m, alpha_deg, j):
        self.gear = cut(teeth, m, alpha_deg, j)
        self.cutter = self.gear.cutter
        self.z, self.m, self.alpha, self.j = teeth, m, alpha_deg * DEG, j
        self.r = teeth * m / 2
        self.rb = self.r * math.cos(self.alpha)
        self.ra = self.r + m
        self.rf = self.r - 1.25 * m
        self.r_form = form_radius(self.cutter, self.r)
        self.tp = math.pi * m / 2 - j / 2
        self.outline = self.gear.outline_points()
        self.radius = np.hypot(*self.outline.T)
        _, self.rel = about_tooth(np.arctan2(self.outline[:, 1], self.outline[:, 0]), teeth)
        # Rack rotation between placements, and the scallop it leaves at the
        # tip as a circumferential distance (normal one over cos(alpha_tip)).
        self.dpsi = math.pi * m / 32 / self.r
        alpha_tip = math.acos(self.rb / self.ra)
        self.scallop_tip = math.sqrt(self.ra**2 - self.rb**2) * self.dpsi**2 / 8 / math.cos(alpha_tip)

    def flank(self):
        """Outline vertices on the generated involute: above the form circle,
        clear of the tip corner."""
        keep = (self.radius > self.r_form + 0.05 * self.m) & (self.radius < self.ra - 0.05 * self.m)
        return self.radius[keep], np.abs(self.rel[keep])

    def involute_half_angle(self, radius):
        return self.tp / (2 * self.r) + inv(self.alpha) - inv(np.arccos(self.rb / radius))


@pytest.fixture(scope="module", params=SPUR_CASES,
                ids=[f"z{z}-m{m * 1e3:g}-{a:g}deg-j{j * 1e3:g}" for z, m, a, j in SPUR_CASES])
def spur(request):
    return Spur(*request.param)


def test_spur_root_and_tip_circles(spur):
    # Tip: the blank's vertices lie on the addendum circle (measured 5 nm).
    assert spur.radius.max() == pytest.approx(spur.ra, abs=20e-9)
    # Root: the cutter's flat tip is tangent to the root circle mid-space;
    # measured within 10 nm along the edges.  The vertices stand off by the
    # scallop of the tip lines, r_f dpsi^2 / 8 (0.2 um at 2 mm module).
    assert min_edge_radius(spur.outline) == pytest.approx(spur.rf, abs=50e-9)
    assert -20e-9 <= spur.radius.min() - spur.rf <= 1.2 * spur.rf * spur.dpsi**2 / 8 + 20e-9
    # Whole numbers of teeth all round: one outline, z teeth in the reports.
    assert len(spur.gear.tooth_reports) == spur.z
    record = spur.gear.to_record()
    assert record["root_radius_m"] == pytest.approx(spur.rf, rel=1e-12)
    assert record["tip_radius_m"] == pytest.approx(spur.ra, rel=1e-12)
    assert record["base_radius_m"] == pytest.approx(spur.rb, rel=1e-12)


def test_spur_flanks_are_involutes(spur):
    radius, angle = spur.flank()
    assert radius.size > 500
    deviation = (angle - spur.involute_half_angle(radius)) * radius
    # Outside the involute by at most the scallop (0.16 um at most, for the
    # 20-tooth 2 mm gear); 1.5 x the estimate covers its R dependence.  Never
    # inside beyond rounding (measured -1 nm).
    assert deviation.max() <= 1.5 * spur.scallop_tip
    assert deviation.max() < 0.5e-6
    assert deviation.min() >= -20e-9


def test_spur_teeth_are_symmetric_and_placed(spur):
    section = spur.gear.outline
    # The tooth on +x is symmetric about the x axis: the mirror image differs
    # by polygon noise only (measured 3e-8 .. 1.1e-7 of the area).
    mirror = section.mirror((0.0, 1.0))
    assert ((section - mirror).area() + (mirror - section).area()) / section.area() < 1e-6
    # One tooth pitch on it is the same gear again (measured 1e-6 .. 2.4e-6:
    # fillet slivers of the boolean union).
    turned = section.rotate(360.0 / spur.z)
    assert ((section - turned).area() + (turned - section).area()) / section.area() < 1e-5
    # Reports name the teeth at polar angles 2 pi k / z.
    params = np.array([r.param for r in spur.gear.tooth_reports])
    k = np.round(params * spur.z / TWO_PI)
    np.testing.assert_allclose(params, k * TWO_PI / spur.z, atol=1e-9)
    assert sorted(k % spur.z) == list(range(spur.z))


def test_spur_thickness_at_radii(spur):
    low = max(spur.r_form, spur.rb) + 0.1 * spur.m
    for radius in np.linspace(low, spur.ra - 0.1 * spur.m, 4):
        measured, crossings = thickness_at(spur.outline, radius, spur.z)
        assert np.all(crossings == 2)
        expected = involute_thickness(radius, spur.r, spur.alpha, spur.tp)
        # Each flank may stand a scallop proud (<= 0.16 um): 0.5 um for two.
        np.testing.assert_allclose(measured, expected, atol=0.5e-6)
    # The pitch circle: p/2 - j/2 by construction of the cutter.
    measured, _ = thickness_at(spur.outline, spur.r, spur.z)
    np.testing.assert_allclose(measured, spur.tp, atol=0.5e-6)


def test_spur_base_circle_recovered(spur):
    radius, angle = spur.flank()
    # Point by point: inv(alpha_R) = t_p / 2r + inv(alpha) - |angle|, r_b = R cos(alpha_R).
    alpha_r = inv_inverse(spur.tp / (2 * spur.r) + inv(spur.alpha) - angle)
    base = radius * np.cos(alpha_r)
    # Measured within -0.014 .. +0.27 um; the scallop, amplified by
    # cos^2 / sin of the local pressure angle, stays below 0.5 um here.
    np.testing.assert_allclose(base, spur.rb, atol=0.5e-6)
    # Free fit of the flank constant and the base radius together.
    def residual(x):
        return x[0] - inv(np.arccos(np.clip(x[1] / radius, -1.0, 1.0))) - angle
    fit = least_squares(residual, [0.05, 0.9 * radius.min()], x_scale=[0.01, 1e-3])
    assert fit.success
    const, base_fit = fit.x
    assert const == pytest.approx(spur.tp / (2 * spur.r) + inv(spur.alpha), abs=1e-7)
    # The scallop grows with the involute's curvature radius, as an involute
    # of a base circle larger by r_b dpsi^2 / 8 would (0.22 um for the 2 mm
    # gears, 0.07-0.08 um for the others; measured within 10 nm of that).
    assert base_fit - spur.rb == pytest.approx(spur.rb * spur.dpsi**2 / 8, abs=30e-9)
    assert np.sqrt(np.mean(fit.fun**2)) * spur.r < 10e-9


def test_spur_tooth_reports(spur):
    reports = spur.gear.tooth_reports
    thickness = np.array([r.thickness_m for r in reports])
    # Crossings of the pitch curve, interpolated along edges: measured 6 to 56 nm.
    np.testing.assert_allclose(thickness, spur.tp, atol=0.2e-6)
    assert spur.gear.to_record()["tooth_thickness_at_pitch_m"] == pytest.approx(spur.tp, rel=1e-12)
    # The tip land is the involute's thickness at the tip radius, plus the
    # flank stretch that check_teeth counts as land: vertices within
    # land_depth_rel m of the addendum, tan(alpha_tip) further out on each side.
    land = np.array([r.tip_land_m for r in reports])
    expected = float(involute_thickness(spur.ra, spur.r, spur.alpha, spur.tp))
    slack = 2 * TOOTH_TOL.land_depth_rel * spur.m * math.tan(math.acos(spur.rb / spur.ra))
    assert np.all(land >= expected - 0.5e-6)
    assert np.all(land <= expected + slack + 1e-6)
    assert not any(r.pointed for r in reports)
    assert all(r.undercut is (spur.z < 2 / math.sin(spur.alpha) ** 2) for r in reports)
    # The pitch curve's smallest radius of curvature is the circle's (spline error 6e-6).
    np.testing.assert_allclose([r.min_curvature_radius_m for r in reports], spur.r, rtol=2e-5)
    # Checking again measures the same.
    again = check_teeth(spur.gear.profile)
    np.testing.assert_allclose([r.thickness_m for r in again], thickness, rtol=1e-12)


def test_locate_on_the_pitch_circle():
    gear = cut(20, 2 * MM, 20.0)
    r = 20 * MM
    angles = np.linspace(0.1, 6.0, 7)
    for distance in (-2 * MM, 0.0, 1 * MM):
        points = (r + distance) * np.column_stack([np.cos(angles), np.sin(angles)])
        s, d = locate(gear.profile, points)
        # The table is 0.02 mm apart and refined by one tangent projection:
        # off the curve the arc length is off by up to the offset times the
        # angle to the nearest entry, |d| * 0.01 mm / r (1 um at d = -2 mm).
        np.testing.assert_allclose(s, r * angles, atol=abs(distance) * 0.01 * MM / r + 1e-9)
        np.testing.assert_allclose(d, distance, atol=10e-9)


# -- undercut -----------------------------------------------------------------

@pytest.mark.parametrize("teeth, alpha_deg, undercut", [
    (20, 14.5, True), (31, 14.5, True), (32, 14.5, False),
    (20, 20.0, False), (17, 20.0, True), (18, 20.0, False),
])
def test_undercut_flag(teeth, alpha_deg, undercut):
    # z < 2 ha / sin^2(alpha): 31.9 at 14.5 deg, 17.1 at 20 deg.
    gear = cut(teeth, 2 * MM, alpha_deg)
    assert {r.undercut for r in gear.tooth_reports} == {undercut}
    assert gear.to_record()["undercut"] is undercut
    assert gear.to_record()["min_teeth_without_undercut"] == (32 if alpha_deg == 14.5 else 18)


def test_undercut_thins_the_flank_above_the_base_circle():
    # Rack flank below the interference point (depth r sin^2 a = 1.25 mm,
    # against 2.12 mm of straight flank) trims the involute just above the
    # base circle.  At R = r_b + 10 um the 20-tooth 14.5 deg gear is 14.1 um
    # thinner than the involute (converged with more placements the trim is
    # deeper still); the 20 deg gear is within 0.01 um.
    m = 2 * MM
    for alpha_deg, thinner in ((14.5, True), (20.0, False)):
        gear = cut(20, m, alpha_deg)
        alpha = alpha_deg * DEG
        r = 20 * m / 2
        rb = r * math.cos(alpha)
        if not thinner:
            assert form_radius(gear.cutter, r) < rb + 10e-6
        outline = gear.outline_points()
        measured, crossings = thickness_at(outline, rb + 10e-6, 20)
        assert np.all(crossings == 2)
        loss = involute_thickness(rb + 10e-6, r, alpha, gear.cutter.tooth_thickness_m) - measured
        if thinner:
            assert np.all(loss > 10e-6)
            # Higher up, the involute is intact again (trim ends ~45 um above r_b).
            higher, _ = thickness_at(outline, rb + 100e-6, 20)
            np.testing.assert_allclose(
                higher, involute_thickness(rb + 100e-6, r, alpha, gear.cutter.tooth_thickness_m),
                atol=0.1e-6)
        else:
            assert np.all(np.abs(loss) < 0.1e-6)


# -- pointed teeth ------------------------------------------------------------

def test_pointed_teeth():
    m, alpha = 2 * MM, 20 * DEG
    # 6 teeth, ha = 1.6: the involute flanks meet below the addendum circle.
    gear = cut(6, m, 20.0, addendum_coef=1.6, clearance_coef=0.1, tip_radius_coef=0.1)
    reports = gear.tooth_reports
    assert all(r.pointed for r in reports)
    assert all(r.tip_land_m == 0.0 for r in reports)
    assert gear.to_record()["pointed"] is True
    r = 6 * m / 2
    point = brentq(lambda R: float(involute_thickness(R, r, alpha, math.pi * m / 2)),
                   r, r + 1.6 * m)
    # The involutes meet 0.745 mm under the addendum circle.  The outline's
    # highest vertex is that point (measured 7 nm off; the two faceted flanks
    # may stand a scallop, ~1 um at z = 6, proud).
    assert r + 1.6 * m - point == pytest.approx(0.7447e-3, abs=0.1e-6)
    assert np.hypot(*gear.outline_points().T).max() == pytest.approx(point, abs=2e-6)

    # ha = 1.2: a real land of 0.12 mm, under the 0.1 m (0.2 mm) that
    # counts as a tip: still pointed.
    narrow = cut(6, m, 20.0, addendum_coef=1.2, tip_radius_coef=0.1)
    ra = r + 1.2 * m
    expected = float(involute_thickness(ra, r, alpha, math.pi * m / 2))
    slack = 2 * TOOTH_TOL.land_depth_rel * m * math.tan(math.acos(r * math.cos(alpha) / ra))
    for report in narrow.tooth_reports:
        assert report.pointed
        assert expected - 0.5e-6 <= report.tip_land_m <= expected + slack + 2e-6
    assert 0.1e-3 < expected < TOOTH_TOL.pointed_land_rel * m

    # Standard depth on the same 6 teeth keeps a 0.94 mm land.
    stubby = cut(6, m, 20.0)
    ra = r + m
    expected = float(involute_thickness(ra, r, alpha, math.pi * m / 2))
    slack = 2 * TOOTH_TOL.land_depth_rel * m * math.tan(math.acos(r * math.cos(alpha) / ra))
    for report in stubby.tooth_reports:
        assert not report.pointed
        assert expected - 0.5e-6 <= report.tip_land_m <= expected + slack + 2e-6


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


# -- a spur pair --------------------------------------------------------------

PAIR_Z, PAIR_M, PAIR_ALPHA, PAIR_J = 20, 2 * MM, 20 * DEG, 0.1 * MM


@pytest.fixture(scope="module")
def pair():
    cutter = RackCutter(PAIR_M, PAIR_ALPHA, backlash_m=PAIR_J)
    r = PAIR_Z * PAIR_M / 2
    driving = cut_teeth(circle_curve(r), cutter, space_phase_m=cutter.pitch_m / 2)
    # The driven gear about its own centre, starting at polar angle pi (facing
    # the driving gear) and running counter-clockwise, a space there.
    a = np.linspace(0.0, TWO_PI, 721)
    curve = PitchCurve(r * np.column_stack([np.cos(math.pi + a), np.sin(math.pi + a)]), a, closed=True)
    driven = cut_teeth(curve, cutter, space_phase_m=0.0)
    return cutter, r, driving, driven


def mesh(pair, centre_distance):
    cutter, r, driving, driven = pair
    theta = np.linspace(0.0, TWO_PI / PAIR_Z, 17)
    return theta, check_meshing(driving.section, driven.section, theta, theta, np.full(theta.size, r),
                             centre_distance_m=centre_distance, module_m=PAIR_M,
                             expected_range_rad=(theta[0], theta[-1]), backlash_m=PAIR_J,
                             pressure_angle_rad=PAIR_ALPHA, addendum_m=cutter.addendum_m)


def test_pair_driven_gear_is_the_driving_one_turned(pair):
    # A space at polar angle pi: the same gear turned by half a pitch (z even).
    # Measured 5.3e-6 of the area apart (boolean noise in the root fillets,
    # as for a gear and itself turned by a pitch).
    _, _, driving, driven = pair
    turned = driving.section.rotate(180.0 / PAIR_Z)
    assert ((driven.section - turned).area() + (turned - driven.section).area()) \
        / turned.area() < 2e-5


def test_pair_meshes(pair):
    _, r, _, _ = pair
    theta, report = mesh(pair, 2 * r)
    assert report.verdict == "meshes", report.reasons
    assert report.reasons == []
    assert report.working_range_rad == (theta[0], theta[-1])
    assert all(s.interference_m2 <= report.area_tol_m2 for s in report.samples)
    assert report.play_limit_m == pytest.approx(PAIR_J + MESHING_TOL.play_margin_rel * PAIR_M, rel=1e-12)
    record = report.to_record()
    # Backlash j along the pitch circle: bisection to 1e-4 m = 0.2 um per
    # side plus two scallops; measured +0.09 .. +0.28 um.
    assert record["backlash_min_m"] == pytest.approx(PAIR_J, abs=1e-6)
    assert record["backlash_max_m"] == pytest.approx(PAIR_J, abs=1e-6)
    for sample in report.samples:
        # Symmetric pose: j / 2 on either side.
        assert sample.drive_play_rad * r == pytest.approx(PAIR_J / 2, abs=0.5e-6)
        assert sample.coast_play_rad * r == pytest.approx(PAIR_J / 2, abs=0.5e-6)
    # Involute contact at the rack's pressure angle (flank-normal fit over a
    # tenth of a module: measured 19.74 .. 20.16 deg).
    assert record["pressure_angle_min_rad"] == pytest.approx(PAIR_ALPHA, abs=0.5 * DEG)
    assert record["pressure_angle_max_rad"] == pytest.approx(PAIR_ALPHA, abs=0.5 * DEG)
    # Contact ratio (2 sqrt(ra^2 - rb^2) - 2 r sin a) / (p cos a) = 1.557:
    # two pairs in contact over 56 % of each pitch, one pair otherwise.
    ra, rb = r + PAIR_M, r * math.cos(PAIR_ALPHA)
    ratio = (2 * math.sqrt(ra**2 - rb**2) - 2 * r * math.sin(PAIR_ALPHA)) / (
        math.pi * PAIR_M * math.cos(PAIR_ALPHA))
    assert ratio == pytest.approx(1.557, abs=1e-3)
    contacts = [s.teeth_in_contact for s in report.samples]
    assert set(contacts) == {1, 2}
    assert contacts[0] == contacts[-1]  # one pitch later, the same pose
    assert abs(contacts[:-1].count(2) - 16 * (ratio - 1)) <= 1.0


def test_pair_too_close_interferes(pair):
    _, r, _, _ = pair
    _, report = mesh(pair, 2 * r - 0.3 * MM)
    assert report.verdict == "does not mesh"
    assert report.working_range_rad is None
    assert report.reasons[0].startswith("the teeth interfere at 17 of 17 sampled angles")
    assert all(s.interference_m2 > report.area_tol_m2 for s in report.samples)


def test_pair_too_far_apart_loses_contact(pair):
    cutter, r, _, _ = pair
    a = 2 * r + 1.5 * MM
    _, report = mesh(pair, a)
    assert report.verdict == "does not mesh"
    assert report.working_range_rad is None
    assert any(reason.startswith("contact is lost at 17 sampled angles") for reason in report.reasons)
    assert all(s.interference_m2 <= report.area_tol_m2 for s in report.samples)
    # The flanks still meet after a turn: the involute play at the operating
    # pitch circle R_w = a / 2 (pressure angle acos(r_b / R_w) = 25.1 deg),
    # j_w = 2 pi R_w / z - 2 t(R_w), turned back to arc at r: 1.3296 mm.
    # Contact ratio is 0.89 there, so some poses touch tip-first (larger play):
    # the smallest play is the involute one (measured 0.36 um over).
    rw = a / 2
    jw = TWO_PI * rw / PAIR_Z - 2 * float(involute_thickness(rw, r, PAIR_ALPHA, cutter.tooth_thickness_m))
    play = min(s.backlash_m for s in report.samples)
    assert play == pytest.approx(jw * r / rw, abs=2e-6)
    # Every sample touches after a turn, just beyond the play a drive allows.
    assert all(s.in_contact for s in report.samples)
    assert all(s.drive_play_rad * r > report.play_limit_m for s in report.samples)


def test_pair_too_far_apart_is_not_said_to_never_touch(pair):
    # Regression: the report used to add "never touch" whenever no sample
    # drove, although every sample of this pair touches after a 0.66 mm turn.
    _, r, _, _ = pair
    _, report = mesh(pair, 2 * r + 1.5 * MM)
    assert all(s.in_contact for s in report.samples)
    assert not any("never touch" in reason for reason in report.reasons), report.reasons
    assert any(reason.startswith("no sampled angle drives") for reason in report.reasons)


def test_interfering_pair_is_not_said_to_lose_contact(pair):
    # Regression: an interfering pair used to be reported as having lost
    # contact and as never touching, which would send a user the wrong way.
    _, r, _, _ = pair
    _, report = mesh(pair, 2 * r - 0.3 * MM)
    assert all(s.interference_m2 > report.area_tol_m2 for s in report.samples)
    assert not any("never touch" in reason or "contact is lost" in reason
                   for reason in report.reasons), report.reasons


# -- bodies -------------------------------------------------------------------

def parse_mm(text):
    assert text.endswith("mm")
    return float(text[:-2]) * MM


def test_bore_parse():
    bore = Bore.parse("hex:5.5mm", parse_mm)
    assert bore.kind is BoreKind.HEX
    assert bore.size_m == pytest.approx(5.5 * MM, rel=1e-15)
    assert bore.clearance_m == pytest.approx(0.1 * MM, rel=1e-15)
    assert bore.describe() == "hex:5.5mm"
    # Across flats 5.5 mm + 2 x 0.1 mm: corners at 2.85 mm / cos 30 deg.
    assert bore.circumradius_m == pytest.approx(2.85 * MM / math.cos(math.pi / 6), rel=1e-12)
    # manifold3d keeps vertices to a few nanometres (measured 3.5 nm, 1.3e-6
    # of the hexagon's area).
    assert bore.section().area() == pytest.approx(2 * math.sqrt(3) * (2.85 * MM) ** 2, rel=1e-5)
    round_bore = Bore.parse(" Round : 3mm", parse_mm, clearance_m=0.0)
    assert round_bore.kind is BoreKind.ROUND
    assert round_bore.circumradius_m == pytest.approx(1.5 * MM, rel=1e-12)
    # 96-gon inscribed in the circle.
    assert round_bore.section().area() == pytest.approx(
        48 * math.sin(TWO_PI / 96) * (1.5 * MM) ** 2, rel=1e-5)


@pytest.mark.parametrize("text", ["square:5mm", "hex:", "hex", "hex:  ", ":5mm", "hex:-1mm", "round:0mm"])
def test_bad_bore_strings(text):
    with pytest.raises(InvalidDesign) as info:
        Bore.parse(text, parse_mm)
    assert info.value.field == "bore"


def test_body_spec_refusals():
    bore = Bore(BoreKind.HEX, 5.5 * MM)
    with pytest.raises(InvalidDesign) as info:
        BodySpec(3 * MM, bore, chamfer_m=1 * MM)
    assert info.value.field == "chamfer_m"
    assert "chamfer 1 mm must be under a third of the thickness 3 mm" in str(info.value)
    with pytest.raises(InvalidDesign) as info:
        BodySpec(3 * MM, bore, chamfer_m=1.2 * MM)
    assert info.value.field == "chamfer_m"
    assert BodySpec(3 * MM, bore, chamfer_m=0.99 * MM).chamfer_m == 0.99 * MM
    for kwargs, field in (({"thickness_m": 0.0}, "thickness_m"), ({"bore": "hex:5mm"}, "bore"),
                          ({"hub_length_m": -1.0}, "hub_length_m"), ({"chamfer_steps": 0}, "chamfer_steps"),
                          ({"hub_wall_m": math.nan}, "hub_wall_m")):
        with pytest.raises(InvalidDesign) as info:
            BodySpec(**({"thickness_m": 5 * MM, "bore": bore} | kwargs))
        assert info.value.field == field
    with pytest.raises(InvalidDesign) as info:
        Bore(BoreKind.HEX, 5 * MM, clearance_m=-0.1 * MM)
    assert info.value.field == "bore_clearance_m"
    # A hub reaching past the 17.5 mm root circle: 16 mm + 0.1 + 2 mm wall.
    with pytest.raises(InvalidDesign) as info:
        spur_gear(20, RackCutter(2 * MM, 20 * DEG), body=BodySpec(5 * MM, Bore(BoreKind.ROUND, 32 * MM)))
    assert info.value.field == "bore"
    with pytest.raises(InvalidDesign) as info:
        cut(20, 2 * MM, 20.0).body()
    assert info.value.field == "body"


def test_spur_gear_body():
    spec = BodySpec(5 * MM, Bore(BoreKind.HEX, 5.5 * MM))
    gear = spur_gear(20, RackCutter(2 * MM, 20 * DEG), body=spec)
    solid = gear.body()
    mesh_ = to_trimesh(solid)
    assert mesh_.is_watertight
    assert mesh_.is_winding_consistent
    assert mesh_.is_volume
    assert mesh_.body_count == 1
    t, c, n, hub_len = spec.thickness_m, spec.chamfer_m, spec.chamfer_steps, spec.hub_length_m
    (x0, y0, z0), (x1, y1, z1) = mesh_.bounds
    assert (z0, z1) == pytest.approx((0.0, t + hub_len), abs=1e-12)
    assert max(-x0, x1, -y0, y1) == pytest.approx(22 * MM, abs=1e-6)

    # The hub disk lies inside the roots: the outline's area is the teeth's,
    # and the teeth measure as without a body.
    outline = gear.outline_points()
    area = gear.outline.area()
    assert area == pytest.approx(gear.profile.section.area(), rel=1e-12)
    bare = cut(20, 2 * MM, 20.0)
    for with_hub, without in zip(gear.tooth_reports, bare.tooth_reports):
        assert with_hub.thickness_m == pytest.approx(without.thickness_m, rel=1e-12)
        assert with_hub.tip_land_m == pytest.approx(without.tip_land_m, rel=1e-12)
    perimeter = float(np.sum(np.hypot(*np.diff(np.vstack([outline, outline[:1]]), axis=0).T)))
    hub = math.pi * spec.hub_radius_m**2 * (math.sin(TWO_PI / 96) / (TWO_PI / 96))  # 96-gon
    hexagon = 1.5 * math.sqrt(3) * spec.bore.circumradius_m**2
    # Volume: slab + boss above the top face - bore through both.  The chamfer
    # stair has bands c / n high at both faces, inset by c (n - i) / n.  An
    # inset d removes at most P d of the outline (P: perimeter), and exactly
    # P d - pi d^2 for a smooth simple curve; the 1 um simplification removes
    # at most P 1 um more.
    insets = [c * (n - i) / n for i in range(n)]
    boss_minus_bore = hub * hub_len - hexagon * (t + hub_len)
    upper = area * t + boss_minus_bore
    lower = (area - perimeter * BODY_SIMPLIFY_M) * t - 2 * (c / n) * sum(perimeter * d for d in insets) \
        + boss_minus_bore
    steiner = area * t - 2 * (c / n) * sum(perimeter * d - math.pi * d * d for d in insets) \
        + boss_minus_bore
    volume = mesh_.volume
    assert lower <= volume <= upper
    # The chamfer takes 29.6 mm^3 of 6124 mm^3; the Steiner estimate is
    # 0.1 mm^3 (1.7e-5) off, mostly the simplification.
    assert upper - volume == pytest.approx(upper - steiner, rel=0.02)
    assert volume == pytest.approx(steiner, rel=1e-4)

    # Slices: mid-slab is the outline less the hexagon, the boss is the hub
    # 96-gon less the hexagon, the bottom band is the outline inset by c.
    assert solid.slice(t / 4).area() == pytest.approx(area - hexagon, abs=perimeter * BODY_SIMPLIFY_M)
    assert solid.slice(t + hub_len / 2).area() == pytest.approx(hub - hexagon, rel=1e-5)
    bottom = solid.slice(c / (2 * n)).area()
    assert area - perimeter * c - hexagon - perimeter * BODY_SIMPLIFY_M <= bottom <= area - hexagon
    assert bottom == pytest.approx(area - perimeter * c + math.pi * c * c - hexagon, rel=1e-3)

    # A plain body without bore: no hole, no boss.
    plain = gear_body(gear.profile.section, BodySpec(5 * MM, None))
    plain_mesh = to_trimesh(plain)
    assert plain_mesh.is_watertight and plain_mesh.body_count == 1
    assert plain_mesh.bounds[1][2] == pytest.approx(t, abs=1e-12)
    assert plain_mesh.volume - volume == pytest.approx(-boss_minus_bore, rel=1e-4)
