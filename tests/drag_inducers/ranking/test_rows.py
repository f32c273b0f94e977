"""Rank rows and the operating point: what a row and a point refuse at construction."""

import math

import pytest

from drag_inducers.frame import FrameDesign
from drag_inducers.ranking.rows import (AREA_REL_TOL, CFD_METRIC, OperatingPoint, RANK_METRICS, RankRow, TailTorque,
                                        check_metric)
from drag_inducers.rig import RIG_OMEGA_RAD_PER_S, RIG_TAIL_RADIUS_M
from geomtools.errors import InvalidDesign


RIG = OperatingPoint(RIG_OMEGA_RAD_PER_S, RIG_TAIL_RADIUS_M)


def test_a_rankable_row_needs_a_positive_cd(rig):
    frame, style, _ = rig["a.1"]
    with pytest.raises(InvalidDesign) as err:
        RankRow("a.1", frame, style, None, "csv")
    assert err.value.field == "cd" and "a.1" in str(err.value)
    with pytest.raises(InvalidDesign, match="-1.2"):
        RankRow("a.1", frame, style, -1.2, "csv")
    with pytest.raises(InvalidDesign) as err:
        RankRow("a.1", frame, "sideways", 1.2, "csv")
    assert err.value.field == "style"


def test_reference_area_must_be_the_frames(rig):
    frame, style, _ = rig["a.1"]
    area = frame.frontal_area_m2
    RankRow("a.1", frame, style, 1.2, "csv", reference_area_m2=area * (1 + 0.5 * AREA_REL_TOL))
    with pytest.raises(InvalidDesign, match="12 cm\\^2.*17.5 cm\\^2") as err:
        RankRow("a.1", frame, style, 1.2, "csv", reference_area_m2=12e-4)
    assert err.value.field == "frontal_area_m2"


@pytest.mark.parametrize("kwargs, field, quoted", [
    ({"omega_rad_per_s": -150.0}, "omega_rad_per_s", "-150"),
    ({"omega_rad_per_s": 150.0, "tail_radius_m": 0.0}, "tail_radius_m", "0"),
    ({"omega_rad_per_s": 150.0, "count": 0}, "count", "0"),
    ({"omega_rad_per_s": 150.0, "count": True}, "count", "True"),
    ({"omega_rad_per_s": 150.0, "rho_kg_per_m3": math.nan}, "rho_kg_per_m3", "nan"),
    ({"omega_rad_per_s": 150.0, "pendulum_moment_Nm": -0.048}, "pendulum_moment_Nm", "-0.048"),
])
def test_operating_point_is_validated_at_construction(kwargs, field, quoted):
    with pytest.raises(InvalidDesign) as err:
        OperatingPoint(**kwargs)
    assert err.value.field == field and quoted in str(err.value)


def test_operating_point_is_frozen():
    point = OperatingPoint(150, 0.05)
    assert isinstance(point.omega_rad_per_s, float)
    with pytest.raises(AttributeError):
        point.omega_rad_per_s = 10.0


def make_tail(**changes):
    return TailTorque(**{**dict(status="converged", torque_Nm=12e-3, uncertainty_Nm=0.2e-3, omega_rad_per_s=150.0,
                                di_radius_m=0.05, di_count=2), **changes})


def test_tau_cfd_is_a_metric():
    assert RANK_METRICS[-1] == CFD_METRIC == check_metric("tau_cfd")
    with pytest.raises(InvalidDesign, match="tau_point, tau_distributed, tau_amv, tau_cfd"):
        check_metric("tau_best")


@pytest.mark.parametrize("kwargs, words", [
    ({"torque_Nm": -1e-3}, "does not oppose the spin"),
    ({"torque_Nm": math.nan}, "tail torque"),
    ({"torque_Nm": None, "uncertainty_Nm": None}, "needs a torque"),
    ({"status": "failed"}, "gives no torque"),
    ({"uncertainty_Nm": -1e-4}, "must not be negative"),
    ({"omega_rad_per_s": 0.0}, "omega is 0"),
    ({"di_count": 0}, "DI count"),
    ({"status": ""}, "non-empty"),
])
def test_a_tail_torque_refuses(kwargs, words):
    with pytest.raises(InvalidDesign, match=words) as info:
        make_tail(**kwargs)
    assert info.value.field == "tail_case"


@pytest.mark.parametrize("value, words", [(-0.01, "must not be negative"), (math.nan, "finite"),
                                          (math.inf, "finite"), (True, "finite"), ("0.05", "finite")])
def test_a_row_refuses_a_bad_cd_uncertainty(rig, value, words):
    frame, style, cd = rig["a.1"]
    with pytest.raises(InvalidDesign, match=words) as caught:
        RankRow("a.1", frame, style, cd, "test", cd_uncertainty=value)
    assert caught.value.field == "cd_uncertainty" and "design a.1" in str(caught.value)


def test_a_row_refuses_an_uncertainty_without_a_cd(rig):
    frame, style, _ = rig["a.1"]
    with pytest.raises(InvalidDesign, match="no C_d") as caught:
        RankRow("a.1", frame, style, None, "cfd", status="failed", cd_uncertainty=0.05)
    assert caught.value.field == "cd_uncertainty"


def test_the_library_refuses_such_a_cd_too(tmp_path):
    frame = FrameDesign(2, 0.035, 0.12)
    for cd in (1e300, 11.0, math.nan, math.inf, 0.0):
        with pytest.raises(InvalidDesign) as err:
            RankRow("x", frame, 2, cd, "csv")
        assert err.value.field == "cd" and "design x" in str(err.value)

