"""Rotor cases in still air: the writer's checks, omega reversal, and one coarse
spinning tail, run for real with OpenFOAM v1912 (the Taylor-Couette check is in
test_couette)."""

import json
import os

import numpy as np
import pytest
import trimesh
from foamlib import FoamFile

from aerotail.studyfile import default_study
from cfd_cases.rotor import RotorSpec, split_by_radius, tip_radius_m, write_rotor_case
from cfd_cases.rotor_results import rotor_result
from cfd_cases.runner import run_case
from cfd_cases.spec import preset
from drag_inducers.build import build_di_set
from drag_inducers.optimise import optimise_frames
from drag_inducers.rig import rig_designs
from geomtools.errors import InvalidDesign, MeshDefect

#: A coarse mesh for the suite: base cells of D/1.5, the zone at D/6, the
#: tail's walls and the air within D/2 of them at D/12 (21.5 k cells for
#: rig design a.2), at most 300 iterations, serial (the suite runs two
#: tests at a time on two cores).
COARSE = dict(base_cells_per_length=1.5, max_iterations=300, cd_rule_start=150)


def _disc(radius=0.03, thickness=0.004, offset=(0.0, 0.0, 0.0)):
    """A closed two-bladed rotor: a bar along x spinning about y."""
    bar = trimesh.creation.box(extents=(2 * radius, thickness, 0.01))
    bar.apply_translation(offset)
    return bar


# --- the writer's checks ------------------------------------------------------------------------------------------


def _spec(**kwargs):
    base = dict(name="bar", omega_rad_per_s=150.0, ref_length_m=0.01, mesh=preset("ci", **COARSE))
    return RotorSpec(**{**base, **kwargs})


@pytest.mark.parametrize("kwargs, field", [
    ({"omega_rad_per_s": 0.0}, "omega"),
    ({"omega_rad_per_s": float("nan")}, "omega"),
    ({"omega_rad_per_s": 1e5}, "omega"),
    ({"axis": "w"}, "axis"),
    ({"zone_radius_factor": 1.0}, "zone_radius_factor"),
    ({"zone_radius_factor": 2.0, "box_factor": 2.2}, "box_factor"),
    ({"ref_length_m": -1.0}, "ref_length_m"),
    ({"name": "a b"}, "name"),
])
def test_rotor_spec_refuses(kwargs, field):
    with pytest.raises(InvalidDesign) as info:
        _spec(**kwargs)
    assert info.value.field == field


def test_rotor_off_its_axis_is_refused(tmp_path):
    with pytest.raises(InvalidDesign, match="not centred on its axis") as info:
        write_rotor_case(_spec(), _disc(offset=(0.01, 0.0, 0.0)), tmp_path / "case")
    assert info.value.field == "axis"
    assert not (tmp_path / "case").exists()


def test_open_rotor_is_refused(tmp_path):
    bar = _disc()
    bar.faces = bar.faces[:-2]
    with pytest.raises(MeshDefect):
        write_rotor_case(_spec(), bar, tmp_path / "case")


def test_parts_must_name_every_face_once(tmp_path):
    bar = _disc()
    faces = np.arange(len(bar.faces))
    with pytest.raises(InvalidDesign, match="every face of the rotor once"):
        write_rotor_case(_spec(), bar, tmp_path / "a", parts={"left": faces[:4], "right": faces[5:]})
    with pytest.raises(InvalidDesign, match="every face of the rotor once"):
        write_rotor_case(_spec(), bar, tmp_path / "b", parts={"left": faces[:6], "right": faces[5:]})


def test_stationary_part_inside_the_zone_is_refused(tmp_path):
    post = trimesh.creation.box(extents=(0.005, 0.005, 0.005))
    with pytest.raises(InvalidDesign, match="reaches into the rotating zone"):
        write_rotor_case(_spec(), _disc(), tmp_path / "case", stationary={"post": post})


def test_written_rotor_case(tmp_path):
    bar = _disc()
    c = bar.triangles_center
    parts = split_by_radius(bar, "y", 0.015, "hub", "blades")
    case = write_rotor_case(_spec(omega_rad_per_s=-120.0), bar, tmp_path / "case", parts=parts)
    record = json.loads((case / "case.json").read_text())
    assert record["kind"] == "aerotail-cfd-rotor-case"
    assert (case / "case.foam").is_file() and (case / "case.foam").stat().st_size == 0
    assert record["rotor"]["tip_radius_m"] == pytest.approx(tip_radius_m(bar, "y"))
    assert record["rotor"]["zone"]["radius_m"] == pytest.approx(1.3 * tip_radius_m(bar, "y"))
    assert set(record["rotor"]["parts"]) == {"hub", "blades"}
    assert record["rotor"]["parts"]["hub"]["faces"] == int(np.sum(np.linalg.norm(c[:, [0, 2]], axis=1) < 0.015))
    mrf = FoamFile(case / "constant" / "MRFProperties")["MRF1"]
    assert mrf["omega"] == -120.0 and list(mrf["axis"]) == [0, 1, 0] and list(mrf["origin"]) == [0, 0, 0]
    control = FoamFile(case / "system" / "controlDict")
    functions = control["functions"]
    assert list(functions["forces"]["patches"]) == ["rotor_hub", "rotor_blades"]
    assert list(functions["forces_hub"]["patches"]) == ["rotor_hub"]
    assert list(functions["forces"]["CofR"]) == [0, 0, 0]
    u = FoamFile(case / "0" / "U")["boundaryField"]
    p = FoamFile(case / "0" / "p")["boundaryField"]
    assert u["outer"]["type"] == "pressureInletOutletVelocity" and p["outer"]["type"] == "totalPressure"
    assert u["rotor_blades"]["type"] == "fixedValue"
    snappy = FoamFile(case / "system" / "snappyHexMeshDict")
    assert "zone" in snappy["castellatedMeshControls"]["refinementRegions"]
    cells, zone = FoamFile(case / "system" / "topoSetDict")["actions"]
    assert cells["source"] == "cylinderToCell" and cells["radius"] == pytest.approx(record["rotor"]["zone"]["radius_m"])
    assert zone["name"] == "rotor" and zone["source"] == "setToCellZone"
    assert "MRFProperties" in os.listdir(case / "constant")
    assert "rotor-case" not in (case / "Allrun").read_text()


# --- a coarse spinning tail ---------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def tail_design():
    spec = default_study()
    designs = {d.name: d.design for d in rig_designs(optimise_frames(spec.limits))}
    built = build_di_set(designs["a.2"])
    return built


def _tail_case(built, out, omega):
    record = built.record["rotor"]
    body = built.parts["rotor"]
    parts = split_by_radius(body, "y", record["split_radius_m"], "rod_hub", "di")
    spec = RotorSpec(name=out.name, omega_rad_per_s=omega, ref_length_m=built.record["reference_length_m"],
                     mesh=preset("ci", **COARSE), n_procs=1, design=built.record,
                     di_centres_m=tuple(map(tuple, record["di_centres_m"])))
    return write_rotor_case(spec, body, out, parts=parts)


@pytest.fixture(scope="module")
def tail_runs(tail_design, tmp_path_factory):
    root = tmp_path_factory.mktemp("tail")
    runs = {}
    for omega in (150.0, -150.0):
        case = _tail_case(tail_design, root / ("forward" if omega > 0 else "backward"), omega)
        runs[omega] = (case, run_case(case))
    return runs


def test_coarse_tail_runs_and_its_torque_splits_by_part(tail_runs):
    case, outcome = tail_runs[150.0]
    assert outcome.status in ("converged", "not_converged"), outcome.reason
    assert (case / "case.foam").is_file()  # the tail case opens in ParaView
    result = rotor_result(case)
    assert result["mesh_ok"] is True
    torque = result["torque_Nm"]
    # Positive: the drag torque opposes the spin.  A point-model estimate with
    # C_d between 0.5 and 2 at the DI centres brackets it.
    area = json.loads((case / "case.json").read_text())["design"]["frontal_area_m2"]
    point = 2 * 0.5 * 1.225 * (150 * 0.05) ** 2 * area * 0.05
    assert 0.5 * point < torque < 4 * point, (torque, point)
    parts = result["parts"]
    assert parts["di"]["torque_Nm"] + parts["rod_hub"]["torque_Nm"] == pytest.approx(torque, rel=1e-6)
    assert parts["di"]["torque_Nm"] > 0.8 * torque
    assert result["power_W"] == pytest.approx(150 * torque)
    assert result["torque_uncertainty_Nm"] >= result["torque_window_std_Nm"]
    assert (case / "plots" / "convergence.png").is_file()


def test_reversed_tail_spin_reverses_the_moment_and_meets_the_convex_sides(tail_runs):
    forward = rotor_result(tail_runs[150.0][0])
    backward = rotor_result(tail_runs[-150.0][0])
    assert tail_runs[-150.0][1].status in ("converged", "not_converged"), tail_runs[-150.0][1].reason
    # The moment about the axis changes sign with the spin ...
    assert forward["moment_about_axis_Nm"] < 0 < backward["moment_about_axis_Nm"]
    # ... and the cups now meet the air with their convex sides, with less
    # drag (measured on this mesh at 400 iterations: 12.07 against 12.84
    # mN m, 6 % less; the window spreads are 0.02 and 0.01 mN m).
    assert 0 < backward["torque_Nm"] < forward["torque_Nm"] - 3 * (backward["torque_window_std_Nm"]
                                                                 + forward["torque_window_std_Nm"])
