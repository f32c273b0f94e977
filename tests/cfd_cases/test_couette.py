"""The Taylor-Couette case: the exact torque of the rotating-frame set-up, run for real with OpenFOAM v1912."""

import math

import pytest
from foamlib import FoamFile

from cfd_cases.couette import CouetteSpec, couette_torque_Nm, write_couette_case
from cfd_cases.records import RotorRecord, read_case_record
from cfd_cases.rotor_results import any_case_result, rotor_result
from cfd_cases.runner import run_case
from geomtools.errors import InvalidDesign


def test_couette_formula_values():
    # 4 pi mu L omega R1^2 R2^2 / (R2^2 - R1^2) with mu 1, L 1, omega 1, R1 1, R2 2: 16 pi / 3.
    assert couette_torque_Nm(1.0, 1.0, 1.0, 1.0, 2.0) == pytest.approx(16 * math.pi / 3, rel=1e-12)
    assert couette_torque_Nm(1.0, 1.0, -2.0, 1.0, 2.0) == pytest.approx(32 * math.pi / 3, rel=1e-12)


@pytest.mark.parametrize("kwargs, field", [
    ({"zone_radius_m": 0.005}, "zone_radius_m"),
    ({"zone_radius_m": 0.03}, "zone_radius_m"),
    ({"omega_rad_per_s": 0.0}, "omega"),
    ({"cells_round": 30}, "cells_round"),
    ({"radial_cells": 2}, "radial_cells"),
])
def test_couette_spec_refuses(kwargs, field):
    with pytest.raises(InvalidDesign) as info:
        CouetteSpec(**kwargs)
    assert info.value.field == field


@pytest.fixture(scope="module")
def couette_runs(tmp_path_factory):
    root = tmp_path_factory.mktemp("couette")
    runs = {}
    for omega in (1.0, -1.0):
        spec = CouetteSpec(omega_rad_per_s=omega)
        case = write_couette_case(spec, root / f"omega{omega:+g}")
        outcome = run_case(case)
        runs[omega] = (spec, case, outcome)
    return runs


def test_couette_torque_matches_the_exact_solution(couette_runs):
    spec, case, outcome = couette_runs[1.0]
    assert outcome.status == "converged", outcome.reason
    assert (case / "case.foam").is_file()  # kept by the run, for ParaView
    result = rotor_result(case)
    expected = spec.expected_torque_Nm
    assert result["expected_torque_Nm"] == pytest.approx(expected)
    # Measured: -0.12 % on 24 x 160 cells.
    assert abs(result["torque_Nm"] / expected - 1) < 0.03, (result["torque_Nm"], expected)
    assert result["torque_Nm"] > 0 and result["moment_about_axis_Nm"] < 0
    assert result["parts"]["inner"]["torque_Nm"] == pytest.approx(result["torque_Nm"], rel=1e-9)
    assert result["power_W"] == pytest.approx(result["torque_Nm"] * 1.0)


def test_couette_reversed_spin_reverses_the_moment(couette_runs):
    forward = rotor_result(couette_runs[1.0][1])
    backward = rotor_result(couette_runs[-1.0][1])
    assert couette_runs[-1.0][2].status == "converged"
    assert backward["moment_about_axis_Nm"] > 0 > forward["moment_about_axis_Nm"]
    assert backward["moment_about_axis_Nm"] == pytest.approx(-forward["moment_about_axis_Nm"], rel=1e-3)
    assert backward["torque_Nm"] == pytest.approx(forward["torque_Nm"], rel=1e-3)


def test_couette_case_is_a_rotor_record(couette_runs):
    _, case, _ = couette_runs[1.0]
    record = read_case_record(case)
    assert isinstance(record, RotorRecord)
    assert record.axis == (0.0, 0.0, 1.0) and record.omega_rad_per_s == 1.0
    mrf = FoamFile(case / "constant" / "MRFProperties")["MRF1"]
    assert mrf["cellZone"] == "rotor" and list(mrf["axis"]) == [0, 0, 1] and mrf["omega"] == 1.0
    assert any_case_result(case)["torque_Nm"] == rotor_result(case)["torque_Nm"]
    # The zone's edge lies in the fluid, between the cylinders.
    zones = (case / "constant" / "polyMesh" / "cellZones").read_text()
    assert "rotor" in zones
