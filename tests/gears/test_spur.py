"""Spur gears cut by a rolled rack (gears.spur; spec gears.md: teeth).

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

import math

import numpy as np
import pytest
from scipy.optimize import least_squares

from gears.spur import involute_thickness
from gears.toothcheck import TOOTH_TOL, check_teeth
from gear_cases import cut

MM = 1e-3
DEG = math.pi / 180.0
TWO_PI = 2.0 * math.pi


def inv(x):
    """Involute function."""
    return np.tan(x) - x


def inv_inverse(y):
    """Solve ``tan(x) - x = y`` for 0 < x < 1.3 (Newton from the small-angle guess)."""
    x = np.cbrt(3.0 * np.asarray(y, float))
    for _ in range(40):
        x = x - (np.tan(x) - x - y) / np.tan(x) ** 2
    return x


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
