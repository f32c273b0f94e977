"""``aerotail di torque`` end to end, through a click group of its own."""

import json
import math

import click
import pytest
from click.testing import CliRunner

from aerotail.cli.di_torque import torque_command
from drag_inducers.frame import FrameDesign
from drag_inducers.ranking.torque import tail_torques

RIG_C2 = ["--ribs", "3", "--rim", "1.55cm", "--frame-length", "12cm", "--style", "2",
          "--cd", "2.88", "--omega", "150rad/s", "--tail-radius", "5cm", "--count", "2"]


def with_options(**overrides):
    """RIG_C2 with some options replaced: ``with_options(style="1")``."""
    options = dict(zip(RIG_C2[::2], RIG_C2[1::2]))
    options.update({"--" + key.replace("_", "-"): value for key, value in overrides.items()})
    return [item for pair in options.items() for item in pair]


@pytest.fixture
def run():
    group = click.Group("di")
    group.add_command(torque_command)
    runner = CliRunner()

    def invoke(*args):
        return runner.invoke(group, ["torque", *args])

    return invoke


def test_json_record_of_rig_design_c2(run):
    result = run(*RIG_C2, "--json")
    assert result.exit_code == 0, result.stderr
    record = json.loads(result.stdout)
    expected = tail_torques(FrameDesign(3, 0.0155, 0.12), 2, cd=2.88, omega_rad_per_s=150.0,
                            tail_radius_m=0.05, count=2)
    assert record["area_m2"] == pytest.approx(expected.area_m2, rel=1e-12)
    assert record["radial_extent_m"] == pytest.approx([0.0255, expected.radial_extent_m[1]], abs=1e-12)
    for key in ("tau_point_Nm", "tau_distributed_Nm", "u_mass_avg_m_per_s", "lever_arm_m", "tau_amv_Nm"):
        assert record[key] == pytest.approx(getattr(expected, key), rel=1e-12)
    assert record["tau_point_Nm"] == pytest.approx(15.46e-3, rel=0.01)
    assert record["connection_style"] == 2
    assert record["frame"]["n_ribs"] == 3
    assert "cd_effective" not in record and "max_balance_angle_deg" not in record


def test_units_at_the_boundary(run):
    # The same design in other units gives the same SI record.
    base = json.loads(run(*RIG_C2, "--json").stdout)
    other = ["--ribs", "3", "--rim", "15.5mm", "--frame-length", "0.12m", "--style", "along-rib",
             "--cd", "2.88", "--omega", f"{150 * 60 / (2 * math.pi)}rpm", "--tail-radius", "50mm",
             "--rho", "0.001225g/cm3", "--json"]
    record = json.loads(run(*other).stdout)
    for key in ("area_m2", "tau_point_Nm", "tau_distributed_Nm", "tau_amv_Nm"):
        assert record[key] == pytest.approx(base[key], rel=1e-9)
    # A bare length is in cm, as the help says.
    bare = json.loads(run("--ribs", "3", "--rim", "1.55", "--cd", "2.88", "--omega", "150",
                          "--json").stdout)
    assert bare["area_m2"] == pytest.approx(base["area_m2"], rel=1e-12)


def test_measured_torque_and_pendulum(run):
    result = run(*RIG_C2, "--measured-torque", "15.46e-3Nm", "--pendulum-moment", "48mNm", "--json")
    assert result.exit_code == 0, result.stderr
    record = json.loads(result.stdout)
    assert record["cd_effective"] == pytest.approx(2.88, rel=0.01)
    assert record["max_balance_angle_deg"] == pytest.approx(
        math.degrees(math.asin(record["tau_amv_Nm"] / 0.048)), abs=1e-9)
    assert record["rights_from_any_angle"] is False
    strong = json.loads(run(*RIG_C2, "--pendulum-moment", "1mNm", "--json").stdout)
    assert strong["max_balance_angle_deg"] == 90.0
    assert strong["rights_from_any_angle"] is True


def test_style_1_between_ribs(run):
    r1 = json.loads(run(*with_options(style="between-ribs"), "--json").stdout)
    assert r1["connection_style"] == 1
    assert r1["radial_extent_m"][1] == pytest.approx(0.05 + 0.0245, abs=1e-12)


def test_human_table(run):
    result = run(*RIG_C2, "--measured-torque", "15.46mNm")
    assert result.exit_code == 0, result.stderr
    assert "point model" in result.stdout and "mN m" in result.stdout
    assert "effective Cd" in result.stdout


@pytest.mark.parametrize("args, option", [
    (["--cd", "0"], "--cd"),
    (["--cd", "-1.4"], "--cd"),
    (["--omega", "0rad/s"], "--omega"),
    (["--tail-radius", "-5cm"], "--tail-radius"),
    (["--tail-radius", "2cm"], "--tail-radius"),      # inside the DI's inner reach
    (["--count", "0"], "--count"),
    (["--style", "3"], "--style"),
    (["--ribs", "1"], "--ribs"),
    (["--rim", "5cm"], "--rim"),                      # leaves no rib for n = 3, l = 12 cm
    (["--omega", "150m/s"], "--omega"),               # wrong kind
    (["--measured-torque", "0mNm"], "--measured-torque"),
])
def test_bad_input_exits_2_naming_the_option(run, args, option):
    overrides = {key[2:].replace("-", "_"): value for key, value in zip(args[::2], args[1::2])}
    result = run(*with_options(**overrides), "--json")
    assert result.exit_code == 2
    assert result.stdout == ""
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1
    assert lines[0].startswith("aerotail: error: ")
    assert option in lines[0]


def test_tail_radius_message_quotes_the_values(run):
    result = run(*with_options(tail_radius="2cm"))
    assert "L = 20 mm" in result.stderr and "24.5 mm" in result.stderr


def test_root_command_when_attached():
    from aerotail.cli import main
    from aerotail.cli.di import di_group

    if "torque" not in di_group.commands:
        pytest.skip("torque is not attached to 'aerotail di' yet")
    assert main(["di", "torque", *RIG_C2, "--json"]) == 0


@pytest.mark.parametrize("torque, implied", [("1e9mNm", "1.602e+08"), ("1Nm", "160.2")])
def test_a_measured_torque_whose_effective_cd_is_above_10_is_refused(run, torque, implied):
    result = run("--ribs", "3", "--rim", "1cm", "--cd", "1.4", "--omega", "150rad/s",
                 "--measured-torque", torque, "--json")
    assert result.exit_code == 2 and result.stdout == ""
    (line,) = result.stderr.strip().splitlines()
    assert line.startswith("aerotail: error: --measured-torque: a measured torque of "), line
    assert f"effective C_d of {implied}" in line and "above 10" in line, line


def test_a_measured_torque_at_the_cd_bound_is_accepted(run):
    # Just under C_d 10 (the point model's torque per unit C_d times 9.99) is a drag the DIs can give.
    frame = FrameDesign(3, 0.01, 0.12)
    per_cd = tail_torques(frame, 2, cd=1.0, omega_rad_per_s=150.0).tau_point_Nm
    result = run("--ribs", "3", "--rim", "1cm", "--cd", "1.4", "--omega", "150rad/s",
                 "--measured-torque", f"{9.99 * per_cd:.9g}Nm", "--json")
    assert result.exit_code == 0, result.stderr
    assert json.loads(result.stdout)["cd_effective"] == pytest.approx(9.99, rel=1e-6)
