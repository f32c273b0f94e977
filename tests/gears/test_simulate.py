"""The stroke simulation (spec section 1b) and ``aerotail gears simulate``."""

import itertools
import json

import click
import numpy as np
import pytest
from click.testing import CliRunner

from aerotail.cli.gears import gears_group
from gears.requirements import JumpRequirements
from gears.simulate import simulate_stroke, simulate_variants
from gears.stroke import VARIANTS, StrokeModel
from geomtools.errors import InvalidDesign

REQ = JumpRequirements(0.1, 1.0, 0.2)


def published(actuator="ideal", **kwargs):
    damping = 2.0 if actuator == "linear" else 0.0
    return StrokeModel.from_requirements(REQ, 0.01, 9.9, g0=2.0, actuator=actuator,
                                         motor_damping_N_s_per_m=damping, **kwargs)


@pytest.fixture(scope="module")
def ideal():
    return simulate_variants(published("ideal"))


@pytest.fixture(scope="module")
def linear():
    return simulate_variants(published("linear"))


def test_model_from_published_requirements():
    model = published()
    assert model.spring_rate_N_per_m == pytest.approx(49.05)
    assert model.actuator_force_N == pytest.approx(9.81)
    assert published("linear").no_load_speed_m_per_s == pytest.approx(4.905)


def test_published_liftoff_times_ideal_actuator(ideal):
    assert ideal["csea"].liftoff_time_s == pytest.approx(0.117, abs=0.005)
    assert ideal["sea"].liftoff_time_s == pytest.approx(0.091, abs=0.005)


def test_cvt_output_force_stays_near_half_the_spring_force(ideal):
    result = ideal["csea"]
    s = result.series
    held = [t for name, t in result.events if name == "reach_stop"][-1]
    window = (s["t_s"] > held) & (s["x_out_m"] < 0.9 * REQ.stroke_m)
    assert window.sum() > 100
    assert np.all(np.abs(s["F_out_N"][window] - 4.905) < 0.15)
    assert result.peak_output_force_N == pytest.approx(4.91, abs=0.02)
    # The plain SEA passes nearly the full spring force to the body.
    assert ideal["sea"].peak_output_force_N > 1.9 * result.peak_output_force_N


def test_linear_motor_cvt_jumps_higher(linear):
    assert linear["csea"].jump_height_m > linear["sea"].jump_height_m
    assert linear["csea"].liftoff_time_s > linear["sea"].liftoff_time_s  # charging takes longer
    for result in linear.values():
        assert result.peak_actuator_speed_m_per_s < 4.905  # below the no-load speed


@pytest.mark.parametrize("actuator", ["ideal", "linear"])
@pytest.mark.parametrize("variant", VARIANTS)
def test_invariants_of_a_stroke(actuator, variant, ideal, linear):
    result = (ideal if actuator == "ideal" else linear)[variant]
    s = result.series
    assert np.all(np.diff(s["t_s"]) > 0)
    assert s["t_s"][-1] == pytest.approx(result.liftoff_time_s)
    assert s["x_out_m"][-1] == pytest.approx(REQ.stroke_m, abs=1e-9)
    assert np.all(s["x_u_m"] <= REQ.stroke_m + 1e-9)
    assert np.all(s["x_out_m"] >= -1e-8)
    assert result.jump_height_m == pytest.approx(result.takeoff_speed_m_per_s**2 / (2 * 9.81))
    # Energy: the body cannot gain more than the actuator's work F0 x_max, less its own lift.
    assert 0.1 * 9.81 * result.jump_height_m < 9.81 * 0.2
    if variant == "sea":
        np.testing.assert_allclose(s["x_in_m"], s["x_out_m"], atol=1e-15)
    else:
        # x_in inverts x_out = G0 x_in - R x_in^2 / 2.
        np.testing.assert_allclose(2.0 * s["x_in_m"] - 9.9 * s["x_in_m"] ** 2 / 2, s["x_out_m"],
                                   atol=1e-12)


def test_sea_with_ratio_one_profile_matches_csea():
    # A CVT with G0 = 1 and R = 0 is a plain SEA.
    model = StrokeModel.from_requirements(REQ, 0.01, 0.0, g0=1.0)
    assert (simulate_stroke(model, "csea").liftoff_time_s
            == pytest.approx(simulate_stroke(model, "sea").liftoff_time_s, abs=1e-9))


@pytest.mark.parametrize("actuator", ["ideal", "linear"])
@pytest.mark.parametrize("variant", VARIANTS)
def test_rk4_converges_to_the_event_based_answer(actuator, variant, ideal, linear):
    reference = (ideal if actuator == "ideal" else linear)[variant]
    model = published(actuator)
    errors = []
    for step in (2e-3, 1e-3, 5e-4, 2.5e-4):
        result = simulate_stroke(model, variant, method="rk4", step_s=step)
        errors.append(abs(result.takeoff_speed_m_per_s - reference.takeoff_speed_m_per_s)
                      + abs(result.liftoff_time_s - reference.liftoff_time_s))
    assert all(b < a for a, b in itertools.pairwise(errors)), errors
    assert errors[-1] < 1e-6
    assert errors[0] / errors[-1] > 16  # better than first order over a factor 8 in step


def test_unknown_variant_and_method():
    with pytest.raises(InvalidDesign, match="variant"):
        simulate_stroke(published(), "cvt")
    with pytest.raises(InvalidDesign, match="method"):
        simulate_stroke(published(), method="euler")


@pytest.fixture
def run():
    group = click.Group("aerotail")
    group.add_command(gears_group)
    runner = CliRunner()

    def invoke(*args):
        return runner.invoke(group, ["gears", "simulate", *args])

    return invoke


ARGS = ["--body-mass", "100g", "--actuator-mass", "10g", "--stroke", "0.2m", "--jump-height", "1m",
        "--slope", "9.9/m"]
KEYS = {"takeoff_speed_m_per_s", "liftoff_time_s", "jump_height_m", "peak_output_force_N",
        "peak_actuator_speed_m_per_s"}


def test_cli_ideal_json(run):
    result = run(*ARGS, "--actuator", "ideal", "--json")
    assert result.exit_code == 0, result.output
    record = json.loads(result.stdout)
    assert set(record) == {"csea", "sea"}
    assert set(record["csea"]) == KEYS and set(record["sea"]) == KEYS
    assert record["csea"]["liftoff_time_s"] == pytest.approx(0.117, abs=0.005)
    assert record["sea"]["liftoff_time_s"] == pytest.approx(0.091, abs=0.005)


def test_cli_linear_with_plot(run, tmp_path):
    plot = tmp_path / "stroke.png"
    result = run(*ARGS, "--actuator", "linear", "--motor-damping", "2N*s/m", "--plot", str(plot),
                 "--json")
    assert result.exit_code == 0, result.output
    record = json.loads(result.stdout)
    assert record["csea"]["jump_height_m"] > record["sea"]["jump_height_m"]
    assert plot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_cli_units_at_the_boundary(run):
    base = json.loads(run(*ARGS, "--json").stdout)
    other = json.loads(run("--body-mass", "0.1kg", "--actuator-mass", "0.01kg", "--stroke", "20cm",
                           "--jump-height", "1000mm", "--slope", "0.099/cm", "--json").stdout)
    for variant in VARIANTS:
        for key in KEYS:
            assert other[variant][key] == pytest.approx(base[variant][key], rel=1e-9)


@pytest.mark.parametrize("args, option", [
    (["--slope", "10/m"], "--slope"),
    (["--slope", "12/m"], "--slope"),
    (["--actuator", "steam"], "--actuator"),
    (["--actuator", "linear"], "--motor-damping"),
    (["--body-mass", "0g"], "--body-mass"),
    (["--stroke", "-0.2m"], "--stroke"),
    (["--actuator-mass", "0g"], "--actuator-mass"),
])
def test_cli_bad_input_exits_2_with_one_line(run, args, option):
    options = dict(zip(ARGS[::2], ARGS[1::2]))
    options.update(dict(zip(args[::2], args[1::2])))
    result = run(*[item for pair in options.items() for item in pair], "--json")
    assert result.exit_code == 2
    assert result.stdout == ""
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("aerotail: error: " + option), lines
