"""The stroke model and its gearboxes (gears.stroke): the tabulated gearbox against the linear one, refusals."""

import math

import numpy as np
import pytest

from gears.requirements import JumpRequirements
from gears.simulate import simulate_stroke
from gears.stroke import LinearGearbox, StrokeModel, TableGearbox
from geomtools.errors import InvalidDesign

REQ = JumpRequirements(0.1, 1.0, 0.2)
G0, R = 2.0, 9.9  # the published linear profile, per metre


def linear_table(rows=400):
    linear = LinearGearbox(G0, R, REQ.stroke_m)
    x_in = np.linspace(0.0, linear.input_travel_m, rows)
    return linear, TableGearbox(x_in, G0 * x_in - R * x_in**2 / 2.0, G0 - R * x_in)


def test_table_gearbox_inverts_the_linear_profile():
    linear, table = linear_table()
    assert table.output_travel_m == pytest.approx(REQ.stroke_m, rel=1e-12)
    for x_out in np.random.default_rng(1).uniform(0.0, REQ.stroke_m, 500):
        x_in, ratio = table.input_and_ratio(x_out)
        x_exact, ratio_exact = linear.input_and_ratio(x_out)
        assert x_in == pytest.approx(x_exact, abs=1e-10)
        assert ratio == pytest.approx(ratio_exact, rel=1e-6)
    # Beyond both ends the end ratios continue.
    x_end, ratio_end = table.input_and_ratio(REQ.stroke_m + 1e-3)
    assert ratio_end == pytest.approx(G0 - R * linear.input_travel_m, rel=1e-9)
    assert x_end == pytest.approx(linear.input_travel_m + 1e-3 / ratio_end, rel=1e-9)
    assert table.input_and_ratio(-1e-3) == pytest.approx((-1e-3 / G0, G0))


def test_table_gearbox_without_ratios_estimates_them():
    linear, exact = linear_table(200)
    table = TableGearbox(exact.x_in_m, exact.x_out_m)
    middle = exact.x_out_m[100]
    assert table.input_and_ratio(middle)[1] == pytest.approx(linear.input_and_ratio(middle)[1],
                                                             rel=1e-3)


def test_table_gearbox_stroke_matches_the_linear_model():
    _, table = linear_table()
    exact = simulate_stroke(StrokeModel.from_requirements(REQ, 0.01, R, g0=G0))
    tabled = simulate_stroke(StrokeModel.from_requirements(REQ, 0.01, gearbox=table))
    assert tabled.jump_height_m == pytest.approx(exact.jump_height_m, rel=1e-6)
    assert tabled.liftoff_time_s == pytest.approx(exact.liftoff_time_s, rel=1e-6)
    assert tabled.peak_output_force_N == pytest.approx(exact.peak_output_force_N, rel=1e-5)


@pytest.mark.parametrize("x_in, x_out, ratio, field", [
    ([0.1, 0.2], [0.0, 0.1], None, "x_in_m"),                 # does not start at rest
    ([0.0, 0.1, 0.1], [0.0, 0.1, 0.2], None, "x_in_m"),       # does not rise
    ([0.0, 0.1, 0.2], [0.0, 0.2, 0.1], None, "x_out_m"),
    ([0.0, 0.1], [0.0, 0.1, 0.2], None, "x_out_m"),           # shapes differ
    ([0.0, float("nan")], [0.0, 0.1], None, "x_in_m"),
    ([0.0, 0.1], [0.0, 0.1], [1.0, -1.0], "ratio"),
    ([0.0, 0.1], [0.0, 0.1], [1.0, 200.0], "ratio"),          # outside RATIO_RANGE
    ([0.0, 0.1], [0.0, 0.1], [1.0], "ratio"),
])
def test_table_gearbox_refuses_bad_tables(x_in, x_out, ratio, field):
    with pytest.raises(InvalidDesign) as info:
        TableGearbox(x_in, x_out, ratio)
    assert info.value.field == field


def test_stroke_model_refuses_a_gearbox_it_cannot_use():
    _, table = linear_table()
    with pytest.raises(InvalidDesign, match="one or the other"):
        StrokeModel.from_requirements(REQ, 0.01, R, gearbox=table)
    longer = TableGearbox([0.0, 0.1], [0.0, 0.3])
    with pytest.raises(InvalidDesign, match="longer than the stroke"):
        StrokeModel.from_requirements(REQ, 0.01, gearbox=longer)
    with pytest.raises(InvalidDesign, match="TableGearbox"):
        StrokeModel.from_requirements(REQ, 0.01, gearbox=LinearGearbox(G0, R, 0.2))


@pytest.mark.parametrize("field, kwargs", [
    ("body_mass_kg", {"body_mass_kg": 0.0}),
    ("actuator_mass_kg", {"actuator_mass_kg": -0.01}),
    ("stroke_m", {"stroke_m": -0.2}),
    ("spring_rate_N_per_m", {"spring_rate_N_per_m": math.nan}),
    ("slope_per_m", {"slope_per_m": 10.0}),  # Gr reaches 0 at the end of the stroke
    ("slope_per_m", {"slope_per_m": 12.0}),  # output stroke cannot be reached
    ("actuator", {"actuator": "steam"}),
    ("motor_damping_N_s_per_m", {"actuator": "linear", "motor_damping_N_s_per_m": 0.0}),
])
def test_invalid_models(field, kwargs):
    values = {"body_mass_kg": 0.1, "actuator_mass_kg": 0.01, "spring_rate_N_per_m": 49.05,
              "stroke_m": 0.2, "actuator_force_N": 9.81, "g0": 2.0, "slope_per_m": 9.9}
    values.update(kwargs)
    with pytest.raises(InvalidDesign) as info:
        StrokeModel(**values)
    assert info.value.field == field
