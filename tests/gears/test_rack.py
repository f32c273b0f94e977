"""The rack cutter (gears.rack): its sizes, its tooth and mating-rack outlines, its refusals."""

import math

import numpy as np
import pytest

from gears.rack import RackCutter
from geomtools.errors import InvalidDesign

MM = 1e-3
DEG = math.pi / 180.0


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
