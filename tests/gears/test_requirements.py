"""Jump requirements to ratio profiles (gears.requirements; spec sections 1 and 2)."""

import json
import math

import pytest

from gears.requirements import JumpRequirements, margin_range_rad, rotational_profile
from geomtools.errors import InvalidDesign

PUBLISHED = JumpRequirements(body_mass_kg=0.1, jump_height_m=1.0, stroke_m=0.2)


def test_published_spring_speed_and_force():
    assert PUBLISHED.spring_rate_N_per_m == pytest.approx(49.05, rel=1e-12)
    assert PUBLISHED.takeoff_speed_m_per_s == pytest.approx(4.43, abs=0.005)
    assert PUBLISHED.spring_force_N == pytest.approx(9.81, rel=1e-12)


def test_energy_balance_holds_for_other_requirements():
    req = JumpRequirements(0.37, 0.6, 0.05, g=9.7)
    energy = req.body_mass_kg * req.g * req.jump_height_m
    assert 0.5 * req.spring_rate_N_per_m * req.stroke_m**2 == pytest.approx(energy, rel=1e-12)
    assert 0.5 * req.body_mass_kg * req.takeoff_speed_m_per_s**2 == pytest.approx(energy, rel=1e-12)


def test_published_linear_profile():
    g0, slope = PUBLISHED.linear_profile()
    assert g0 == 2.0
    assert slope == pytest.approx(10.0, rel=1e-12)


@pytest.mark.parametrize("stroke_m", [0.05, 0.2, 0.31])
def test_linear_profile_gives_constant_force_and_equal_strokes(stroke_m):
    req = JumpRequirements(0.1, 1.0, stroke_m)
    g0, slope = req.linear_profile()
    k, f0 = req.spring_rate_N_per_m, req.spring_force_N
    # Equal input and output stroke.
    assert g0 * stroke_m - slope * stroke_m**2 / 2 == pytest.approx(stroke_m, rel=1e-12)
    # Spring held at full compression: F_out = k (x_max - x_in) / Gr is F0 / G0 throughout.
    for x_in in [0.0, 0.3 * stroke_m, 0.9 * stroke_m]:
        assert k * (stroke_m - x_in) / (g0 - slope * x_in) == pytest.approx(f0 / g0, rel=1e-12)


def test_published_rotational_profile():
    g0, slope = rotational_profile(2 * math.pi, 0.13)
    assert g0 == pytest.approx(1.96, abs=0.005)
    assert slope == pytest.approx(0.306, abs=0.0005)


@pytest.mark.parametrize("turn, margin", [(2 * math.pi, 0.13), (2 * math.pi, 5.0), (math.pi, 0.4)])
def test_rotational_profile_invariants(turn, margin):
    g0, slope = rotational_profile(turn, margin)
    assert g0 == pytest.approx((turn + margin) * slope, rel=1e-12)
    assert g0 - slope * turn == pytest.approx(margin * slope, rel=1e-12)  # ratio > 0 at the end
    assert (g0 - slope * turn / 2) * turn == pytest.approx(turn, rel=1e-12)  # driven turn = driving


@pytest.mark.parametrize("field", ["body_mass_kg", "jump_height_m", "stroke_m", "g"])
@pytest.mark.parametrize("bad", [0.0, -1.0, math.nan, math.inf])
def test_invalid_requirements_name_the_field(field, bad):
    values = {"body_mass_kg": 0.1, "jump_height_m": 1.0, "stroke_m": 0.2, "g": 9.81, field: bad}
    with pytest.raises(InvalidDesign) as info:
        JumpRequirements(**values)
    assert info.value.field == field
    assert repr(bad) in str(info.value)


@pytest.mark.parametrize("field, kwargs", [("turn_rad", {"turn_rad": 0.0}),
                                           ("margin_rad", {"margin_rad": -0.1}),
                                           ("margin_rad", {"margin_rad": 100.0}),
                                           ("margin_rad", {"turn_rad": 1.0, "margin_rad": 1.01}),
                                           ("margin_rad", {"margin_rad": 0.0317})])
def test_invalid_rotational_inputs(field, kwargs):
    with pytest.raises(InvalidDesign) as info:
        rotational_profile(**kwargs)
    assert info.value.field == field


@pytest.mark.parametrize("turn", [0.5, math.pi, 2 * math.pi])
def test_the_margin_range_ends_where_the_end_ratio_reaches_its_bound_and_at_the_turn(turn):
    low, high = margin_range_rad(turn)
    g0, slope = rotational_profile(turn, low)
    assert g0 - slope * turn == pytest.approx(0.01, rel=1e-12)  # the pair's lowest ratio
    g0, slope = rotational_profile(turn, high)
    assert high == turn
    assert (g0, g0 - slope * turn) == (pytest.approx(4 / 3, rel=1e-12), pytest.approx(2 / 3, rel=1e-12))
    with pytest.raises(InvalidDesign, match="more than the turn itself"):
        rotational_profile(turn, high * (1 + 1e-9))
    with pytest.raises(InvalidDesign, match="below the 0.01"):
        rotational_profile(turn, low * (1 - 1e-9))


def test_record_keys_are_si_and_plain():
    record = PUBLISHED.to_record()
    json.dumps(record)
    for key in ("spring_rate_N_per_m", "takeoff_speed_m_per_s", "spring_force_N", "g0",
                "slope_per_m"):
        assert key in record
    assert set(record["rotational"]) == {"g0", "slope_per_rad", "margin_rad", "turn_rad"}
