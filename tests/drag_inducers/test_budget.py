"""Frame material budget and required flow speed (spec sections 1 and 2)."""

import math

import pytest

from drag_inducers.budget import max_frame_length_m, required_speed_m_per_s
from geomtools.errors import InvalidDesign


def test_published_frame_budget():
    # 5 g balancer, 10 % for one frame, 2 mm round section, Tough 2000 resin.
    length = max_frame_length_m(5e-3, 0.1, 3.14e-6, 1110.0)
    assert length == pytest.approx(0.143, abs=5e-4)
    assert length == pytest.approx(5e-3 * 0.1 / (3.14e-6 * 1110.0), rel=1e-15)


def test_frame_budget_units_pinned():
    # The same budget given by the exact section of a 2 mm rod, in SI only:
    # a millimetre slip would be off by 10^3 or 10^6.
    area = math.pi * (1e-3) ** 2
    assert 0.10 < max_frame_length_m(5e-3, 0.1, area, 1110.0) < 0.2


def test_published_required_speed():
    # 0.0111 N m, hemispherical cup Cd 1.43, 5 cm^2, lever 10 cm.
    speed = required_speed_m_per_s(0.0111, 1.43, 5e-4, 0.1)
    assert speed == pytest.approx(15.9, abs=0.05)
    assert round(speed) == 16
    # Inverse: the drag at that speed gives the torque back.
    assert 0.5 * 1.225 * 1.43 * speed ** 2 * 5e-4 * 0.1 == pytest.approx(0.0111, rel=1e-12)


def test_required_speed_ignores_the_torque_sign_and_takes_rho():
    assert required_speed_m_per_s(-0.0111, 1.43, 5e-4, 0.1) == pytest.approx(
        required_speed_m_per_s(0.0111, 1.43, 5e-4, 0.1), rel=1e-15)
    assert required_speed_m_per_s(0.0111, 1.43, 5e-4, 0.1, rho_kg_per_m3=1.225 / 4) == pytest.approx(
        2 * required_speed_m_per_s(0.0111, 1.43, 5e-4, 0.1), rel=1e-12)


@pytest.mark.parametrize("args, field", [
    ((0.0, 0.1, 3.14e-6, 1110.0), "balancer_mass_kg"),
    ((5e-3, 0.0, 3.14e-6, 1110.0), "fraction"),
    ((5e-3, 1.5, 3.14e-6, 1110.0), "fraction"),
    ((5e-3, 0.1, -3.14e-6, 1110.0), "section_area_m2"),
    ((5e-3, 0.1, 3.14e-6, 0.0), "density_kg_per_m3"),
    ((5e-3, 0.1, 3.14e-6, math.inf), "density_kg_per_m3"),
])
def test_frame_budget_rejects_bad_input(args, field):
    with pytest.raises(InvalidDesign) as info:
        max_frame_length_m(*args)
    assert info.value.field == field


@pytest.mark.parametrize("args, kwargs, field", [
    ((0.0, 1.43, 5e-4, 0.1), {}, "torque_Nm"),
    ((0.0111, 0.0, 5e-4, 0.1), {}, "cd"),
    ((0.0111, 1.43, 0.0, 0.1), {}, "area_m2"),
    ((0.0111, 1.43, 5e-4, -0.1), {}, "lever_arm_m"),
    ((0.0111, 1.43, 5e-4, 0.1), {"rho_kg_per_m3": 0.0}, "rho_kg_per_m3"),
    (("0.0111", 1.43, 5e-4, 0.1), {}, "torque_Nm"),
])
def test_required_speed_rejects_bad_input(args, kwargs, field):
    with pytest.raises(InvalidDesign) as info:
        required_speed_m_per_s(*args, **kwargs)
    assert info.value.field == field
