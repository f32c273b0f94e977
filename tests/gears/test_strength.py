"""Tooth root strength along the turn (gears.strength): the spring, the pair's rating.

A constant-ratio pair checks the rating along the turn against the spur
formula; the published pair pins the numbers the README quotes.  Each
expensive object is made once per module.
"""

import dataclasses
import math
from types import SimpleNamespace

import numpy as np
import pytest

from gears.body import BodySpec, Bore, BoreKind
from gears.pair import GearPairDesign, build_pair
from gears.rack import RackCutter
from gears.requirements import JumpRequirements
from gears.spur import spur_gear
from gears.strength import (
    PrintLayers,
    SpringTorque,
    pair_strength,
    print_layers,
    spring_torque,
    strength_plot,
)
from gears.toothform import lewis_form_factor
from geomtools.errors import InfeasibleDesign, InvalidDesign
from geomtools.materials import MATERIALS

MM = 1e-3
ALPHA_20 = math.radians(20.0)
BODY = BodySpec(6 * MM, Bore(BoreKind.HEX, 5.5 * MM))
PUBLISHED_JUMP = JumpRequirements(0.1, 1.0, 0.2)


@pytest.fixture(scope="module")
def circles():
    """Constant ratio 1 at A = 6 cm: two 30 mm pitch circles, 20 teeth of 3 mm module, 20 deg."""
    return build_pair(GearPairDesign(centre_distance_m=0.06, teeth=20, pressure_angle_rad=ALPHA_20,
                                     body=BODY, g0=1.0, slope_per_rad=0.0))


# --------------------------------------------------------------------------- the spring


def test_spring_torque_of_the_published_jump():
    spring = spring_torque(PUBLISHED_JUMP, 2 * math.pi)
    # E = m g h = 0.981 J over one turn: T_full = 2 E / turn = 0.312 N m.
    assert spring.full_torque_N_m == pytest.approx(0.3123, abs=1e-4)
    theta = np.linspace(0.0, 2 * math.pi, 2001)
    assert np.trapezoid(spring(theta), theta) == pytest.approx(0.981, rel=1e-6)
    assert spring.energy_J == pytest.approx(0.981, rel=1e-12)
    assert float(spring(math.pi)) == pytest.approx(spring.full_torque_N_m / 2, rel=1e-12)
    # Full before the start, spent after the end.
    late = spring_torque(PUBLISHED_JUMP, math.pi, start_rad=1.0)
    assert late(np.array([0.0, 1.0, 1.0 + math.pi, 9.0])).tolist() == pytest.approx(
        [late.full_torque_N_m, late.full_torque_N_m, 0.0, 0.0])


@pytest.mark.parametrize("kwargs, field", [
    ({"turn_rad": 0.0}, "turn_rad"), ({"turn_rad": math.inf}, "turn_rad"),
    ({"turn_rad": 1.0, "start_rad": math.nan}, "start_rad")])
def test_spring_torque_refuses_bad_angles(kwargs, field):
    with pytest.raises(InvalidDesign) as info:
        spring_torque(PUBLISHED_JUMP, **kwargs)
    assert info.value.field == field


# --------------------------------------------------------------------------- the pair along the turn


def test_constant_ratio_pair_rates_as_the_spur_formula(circles):
    report = pair_strength(circles, 0.3, "pla")
    form = report.teeth[0].form
    # Two 30 mm pitch circles: F_t = T / r, sigma = K_f F_t / (b m Y), and the
    # tip load's arm is the base radius, so the torque-balance factor is 1.
    assert form.load_arm_m == pytest.approx(0.03 * math.cos(ALPHA_20), rel=1e-3)
    expected = form.stress_factor * (0.3 / 0.03) / (6 * MM * 3 * MM * form.form_factor)
    assert report.max_stress_Pa == pytest.approx(expected, rel=2e-3)
    # The same teeth as a spur gear of that rack (with the pair's backlash).
    spur = spur_gear(20, RackCutter(3 * MM, ALPHA_20, backlash_m=circles.cutter.backlash_m))
    assert form.form_factor == pytest.approx(lewis_form_factor(spur.profile, spur.outline_points()),
                                             rel=1e-3)
    # Every tooth of both gears carries the load once; one is loaded at every angle.
    assert all(t.safety_factor is not None for t in report.teeth)
    assert len(report.teeth) == 40
    assert np.all(report.driving_tooth >= 0) and np.all(report.driven_tooth >= 0)
    assert set(report.driving_tooth.tolist()) == set(range(20))


def test_report_is_consistent(circles):
    report = pair_strength(circles, 0.3, "pla")
    record = report.to_record()
    assert record["min_safety_factor"] == pytest.approx(report.allowable_Pa / report.max_stress_Pa)
    weakest = report.weakest_tooth
    stress = report.driving_stress_Pa if weakest["gear"] == "driving" else report.driven_stress_Pa
    index = report.driving_tooth if weakest["gear"] == "driving" else report.driven_tooth
    at = int(np.argmax(stress))
    assert stress[at] == pytest.approx(report.max_stress_Pa)
    assert index[at] == weakest["index"]
    assert report.weakest_theta_rad == pytest.approx(float(report.theta_rad[at]))
    assert record["weakest_tooth"] == weakest and record["allowable_stress_Pa"] == 40.4e6
    assert len(record["driving_teeth"]) == len(record["driven_teeth"]) == 20
    assert len(record["series"]["theta_rad"]) == len(report.theta_rad)


def test_stress_scales_with_torque_width_and_layers(circles):
    base = pair_strength(circles, 0.3, "pla")
    assert pair_strength(circles, 0.6, "pla").min_safety_factor == pytest.approx(
        base.min_safety_factor / 2, rel=1e-9)
    wider = dataclasses.replace(circles, design=dataclasses.replace(
        circles.design, body=dataclasses.replace(BODY, thickness_m=12 * MM)))
    assert pair_strength(wider, 0.3, "pla").min_safety_factor == pytest.approx(
        base.min_safety_factor * 2, rel=1e-9)
    edge = pair_strength(circles, 0.3, "pla", PrintLayers.EDGE)
    assert edge.allowable_Pa == pytest.approx(40.4e6 * 0.53)
    assert edge.min_safety_factor == pytest.approx(base.min_safety_factor * 0.53, rel=1e-9)


def test_a_torque_function_is_used_angle_by_angle(circles):
    spring = spring_torque(PUBLISHED_JUMP, 2 * math.pi)
    report = pair_strength(circles, spring, "pla")
    assert report.torque["kind"] == "spring"
    assert report.torque_N_m == pytest.approx(spring(report.theta_rad))
    constant = pair_strength(circles, spring.full_torque_N_m, "pla")
    ratio = report.driving_stress_Pa / constant.driving_stress_Pa
    assert ratio == pytest.approx(spring(report.theta_rad) / spring.full_torque_N_m)


def test_published_pair_in_pla(published):
    """The numbers the README quotes (PLA lying flat, the jump's spring)."""
    report = pair_strength(published, spring_torque(PUBLISHED_JUMP, 2 * math.pi), "pla")
    assert report.weakest_tooth == {"gear": "driven", "index": 1}
    assert math.degrees(report.weakest_theta_rad) == pytest.approx(14.0, abs=1.0)
    assert report.min_safety_factor == pytest.approx(3.39, abs=0.05)
    assert report.max_stress_Pa == pytest.approx(11.9e6, rel=0.02)
    # All teeth of both gears carry the load somewhere in the working range.
    assert sum(t.safety_factor is not None for t in report.teeth) == 34


def test_strength_plot_writes_an_image(circles, tmp_path):
    path = tmp_path / "strength.png"
    strength_plot(pair_strength(circles, 0.3, "pla"), path)
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize("torque, material, layers, field", [
    (-0.3, "pla", "flat", "torque_N_m"), (math.nan, "pla", "flat", "torque_N_m"),
    ("0.3", "pla", "flat", "torque_N_m"), (True, "pla", "flat", "torque_N_m"),
    (0.3, "petg", "flat", "material"), (0.3, "nylon", "flat", "material"),
    (0.3, "pla", "sideways", "layers")])
def test_bad_inputs_are_refused_on_their_field(circles, torque, material, layers, field):
    with pytest.raises(InvalidDesign) as info:
        pair_strength(circles, torque, material, layers)
    assert info.value.field == field


def test_a_pair_that_never_drives_is_infeasible(circles):
    # A mesh check with no working range: nothing in range to rate.
    idle = dataclasses.replace(circles, mesh=SimpleNamespace(in_range=lambda: [], meshes=False))
    with pytest.raises(InfeasibleDesign):
        pair_strength(idle, 0.3, "pla")


def test_material_strength_fields_are_checked():
    pla = MATERIALS["pla"]
    assert pla.bending_strength_Pa == 40.4e6 and pla.layer_knockdown == 0.53
    for change, field in (({"bending_strength_Pa": 40.4}, "bending_strength_Pa"),
                          ({"bending_strength_Pa": -1.0}, "bending_strength_Pa"),
                          ({"layer_knockdown": 1.2}, "layer_knockdown"),
                          ({"layer_knockdown": 0.0}, "layer_knockdown"),
                          ({"layer_knockdown": None}, "layer_knockdown")):
        with pytest.raises(InvalidDesign) as info:
            dataclasses.replace(pla, **change)
        assert info.value.field == field
    assert isinstance(spring_torque(PUBLISHED_JUMP, 1.0), SpringTorque)


def test_print_layers_reads_both_orientations_and_refuses_others():
    assert print_layers("flat") is PrintLayers.FLAT
    assert print_layers(PrintLayers.EDGE) is PrintLayers.EDGE
    with pytest.raises(InvalidDesign) as info:
        print_layers("sideways")
    assert info.value.field == "layers"
    assert "layers must be one of flat, edge, got 'sideways'" in str(info.value)
