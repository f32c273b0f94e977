"""Tooth by tooth checks (gears.toothcheck): location on the pitch curve, undercut and pointed teeth."""

import math

import numpy as np
import pytest
from scipy.optimize import brentq

from gears.spur import involute_thickness
from gears.toothcheck import TOOTH_TOL, locate, measured_outline
from gear_cases import cut

MM = 1e-3
DEG = math.pi / 180.0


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


def test_measured_outline_is_the_profiles_own_unless_given():
    gear = cut(20, 2 * MM, 20.0)
    points, s, d = measured_outline(gear.profile)
    np.testing.assert_array_equal(points, gear.profile.outline())
    assert s.shape == d.shape == (len(points),)
    with pytest.raises(ValueError, match=r"outline must be \(n >= 8, 2\), got shape \(5, 2\)"):
        measured_outline(gear.profile, np.zeros((5, 2)))
