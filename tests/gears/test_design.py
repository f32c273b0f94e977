"""``aerotail gears design``: jump requirements to a ratio profile on the command line."""

import json
import math

import click
import pytest
from click.testing import CliRunner

from aerotail.cli.gears import gears_group

@pytest.fixture
def run():
    group = click.Group("aerotail")
    group.add_command(gears_group)
    runner = CliRunner()

    def invoke(*args):
        return runner.invoke(group, ["gears", "design", *args])

    return invoke


REQ = ["--body-mass", "100g", "--jump-height", "1m", "--stroke", "0.2m"]


def test_cli_json_reproduces_published_numbers(run):
    result = run(*REQ, "--margin", "0.13", "--json")
    assert result.exit_code == 0, result.output
    record = json.loads(result.stdout)
    assert record["spring_rate_N_per_m"] == pytest.approx(49.05)
    assert record["takeoff_speed_m_per_s"] == pytest.approx(4.43, abs=0.005)
    assert record["spring_force_N"] == pytest.approx(9.81)
    assert record["g0"] == 2.0 and record["slope_per_m"] == pytest.approx(10.0)
    rot = record["rotational"]
    assert rot["g0"] == pytest.approx(1.96, abs=0.005)
    assert rot["slope_per_rad"] == pytest.approx(0.306, abs=0.0005)
    assert rot["margin_rad"] == 0.13 and rot["turn_rad"] == pytest.approx(2 * math.pi)


def test_cli_units_at_the_boundary(run):
    # The same requirements in other units give the same SI record; a bare margin is in rad.
    base = json.loads(run(*REQ, "--margin", "0.13", "--json").stdout)
    other = json.loads(run("--body-mass", "0.1kg", "--jump-height", "100cm", "--stroke", "200mm",
                           "--margin", f"{0.13 * 180 / math.pi}deg", "--turn", "1rev",
                           "--json").stdout)
    for key in ("spring_rate_N_per_m", "takeoff_speed_m_per_s", "spring_force_N", "slope_per_m"):
        assert other[key] == pytest.approx(base[key], rel=1e-12)
    for key in ("g0", "slope_per_rad", "margin_rad", "turn_rad"):
        assert other["rotational"][key] == pytest.approx(base["rotational"][key], rel=1e-12)


def test_cli_table_without_json(run):
    result = run(*REQ)
    assert result.exit_code == 0
    assert "49.05" in result.stdout


@pytest.mark.parametrize("args, option", [
    (["--body-mass", "-100g", "--jump-height", "1m", "--stroke", "0.2m"], "--body-mass"),
    (["--body-mass", "100g", "--jump-height", "1kg", "--stroke", "0.2m"], "--jump-height"),
    ([*REQ, "--margin", "0"], "--margin"),
])
def test_cli_bad_input_exits_2_with_one_line(run, args, option):
    result = run(*args, "--json")
    assert result.exit_code == 2
    assert result.stdout == ""
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and option in lines[0]
