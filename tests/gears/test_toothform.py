"""Lewis' construction on cut teeth (gears.toothform): the form factor against Lewis' table, the
tip load, the rack-cut fillet, Dolan-Broghamer.

The spur gears (12, 20 and 50 teeth) are cut once for the module.
"""

import math

import pytest

from gears.rack import RackCutter
from gears.spur import spur_gear
from gears.toothform import dolan_broghamer, lewis_form_factor, tooth_forms

MM = 1e-3
ALPHA_20 = math.radians(20.0)


#: Shigley's Mechanical Engineering Design (Budynas and Nisbett), Table 14-2:
#: Lewis form factor Y, 20 deg full depth, load at the tip, module form.
LEWIS_TABLE = {12: 0.245, 20: 0.322, 50: 0.409}


@pytest.fixture(scope="module")
def spurs():
    """Full-depth 20 deg spur gears of the default rack (ha 1, c 0.25, tip radius 0.25 m), m = 1 mm."""
    cutter = RackCutter(1 * MM, ALPHA_20)
    return {z: spur_gear(z, cutter) for z in LEWIS_TABLE}


@pytest.fixture(scope="module")
def forms(spurs):
    return {z: tooth_forms(gear.profile, gear.outline_points(), [0, 1])
            for z, gear in spurs.items()}


@pytest.mark.parametrize("teeth", [
    pytest.param(12, marks=pytest.mark.xfail(
        strict=True, reason="measured 0.254, 3.8 % above the table: the 12-tooth gear is undercut "
                            "and its critical section lies in the fillet, which the table's "
                            "unstated cutter shapes differently (see docs/gear_strength.md)")),
    20, 50])
def test_form_factor_matches_lewis_table_within_3_percent(forms, teeth):
    assert forms[teeth][0].form_factor == pytest.approx(LEWIS_TABLE[teeth], rel=0.03)


def test_twelve_teeth_miss_the_table_by_under_5_percent_and_above_it(forms):
    # The documented miss stays what it is: above the table, by under 5 %.
    y = forms[12][0].form_factor
    assert LEWIS_TABLE[12] < y < 1.05 * LEWIS_TABLE[12]


def test_form_factor_grows_with_tooth_count_and_every_tooth_is_alike(forms):
    values = [forms[z][0].form_factor for z in sorted(LEWIS_TABLE)]
    assert values == sorted(values)
    for z in LEWIS_TABLE:
        first, second = forms[z]
        assert second.form_factor == pytest.approx(first.form_factor, rel=1e-4)
        assert second.stress_factor == pytest.approx(first.stress_factor, rel=1e-3)


@pytest.mark.parametrize("teeth", sorted(LEWIS_TABLE))
def test_tip_load_acts_along_the_line_of_action(spurs, forms, teeth):
    form = forms[teeth][0]
    radius = teeth * MM / 2
    # A tip contact's normal is tangent to the base circle: its line passes
    # the axis at the base radius, at the pressure angle of the tip circle
    # (less the tip's half angle) to the perpendicular of the centreline.
    assert form.load_arm_m == pytest.approx(radius * math.cos(ALPHA_20), rel=1e-3)
    tip = radius + MM
    alpha_tip = math.acos(radius * math.cos(ALPHA_20) / tip)
    inv = lambda a: math.tan(a) - a  # noqa: E731
    half_tip = math.pi / (2 * teeth) + inv(ALPHA_20) - inv(alpha_tip)
    assert math.degrees(form.load_angle_rad) == pytest.approx(math.degrees(alpha_tip - half_tip),
                                                              abs=0.2)
    # The load crosses the centreline below the tip, above the pitch circle.
    assert 0.0 < form.apex_height_m < MM
    assert form.critical_height_m < 0.0


@pytest.mark.parametrize("teeth", sorted(LEWIS_TABLE))
def test_fillet_radius_is_the_rack_cut_trochoids(forms, teeth):
    # Corner radius rho = 0.25 m, its centre e = 1.25 m - rho under the pitch line:
    # the fillet's smallest radius is rho + e^2 / (R + e) (gears.strength notes).
    rho, e, radius = 0.25 * MM, 1.0 * MM, teeth * MM / 2
    assert forms[teeth][0].fillet_radius_m == pytest.approx(rho + e * e / (radius + e), rel=0.05)


def test_form_factor_does_not_depend_on_the_module(forms):
    gear = spur_gear(12, RackCutter(2.5 * MM, ALPHA_20))
    assert lewis_form_factor(gear.profile, gear.outline_points()) == pytest.approx(
        forms[12][0].form_factor, rel=1e-4)


def test_dolan_broghamer_constants():
    # t = r = l leaves K_f = H + 1; Shigley's constants: H = 0.18 at 20 deg,
    # 0.22 at 14.5 deg.
    assert dolan_broghamer(1.0, 1.0, 1.0, ALPHA_20) == pytest.approx(1.18, abs=0.005)
    assert dolan_broghamer(1.0, 1.0, 1.0, math.radians(14.5)) == pytest.approx(1.22, abs=0.005)
    # L = 0.15 and M = 0.45 at 20 deg (0.156 and 0.450 from the fit).
    assert dolan_broghamer(2.0, 1.0, 1.0, ALPHA_20) - 0.18 == pytest.approx(2 ** (0.156 + 0.450),
                                                                           rel=1e-3)
    # A sharper fillet concentrates more.
    assert dolan_broghamer(1.0, 1.0, 0.1, ALPHA_20) > dolan_broghamer(1.0, 1.0, 0.3, ALPHA_20)


def test_spur_record_carries_the_form_factor(spurs, forms):
    record = spurs[20].to_record()
    assert record["lewis_form_factor"] == pytest.approx(forms[20][0].form_factor, rel=1e-9)
