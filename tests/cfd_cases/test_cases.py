"""OpenFOAM cases: the writer's dictionaries and checks, and real runs of v1912.

The real runs are the validation of spec cfd.md: the hemisphere cup of the
catalogue and the 2 x 2 cm plate on the ci preset against their wind-tunnel
C_d, and a case with a diverging setting reported as failed.  OpenFOAM is
installed by scripts/setup.sh; these tests run it, they do not mock it.
"""

import json
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import trimesh
from foamlib import FoamFile

from cfd_cases.records import CaseStatus
from cfd_cases.results import case_result
from cfd_cases.runner import run_case
from cfd_cases.spec import PRESET_CD_UNCERTAINTY, CfdCaseSpec, decomposition, preset
from cfd_cases.writer import write_case
from drag_inducers.build import ShapeDesign, build_shape_set
from geomtools.errors import InvalidDesign, MeshDefect

CORES = min(2, os.cpu_count() or 1)
#: C_d of the ci level of each body's three-level study on the default set-up
#: (``benchmarks/cfd_candidates.py --symmetry auto``, README's CFD section).
STUDY_CD = {"hemisphere": 1.3118, "plate": 1.1106}


def _shape_case(name, perimeter_m, out, **overrides):
    built = build_shape_set(ShapeDesign(name, perimeter_m=perimeter_m))
    record = built.record
    spec = CfdCaseSpec(name, record["frontal_area_m2"], record["reference_length_m"],
                       mesh=preset("ci", **overrides), n_procs=CORES, design=record)
    return write_case(spec, built.parts["di"], out), record


@pytest.fixture(scope="module")
def hemisphere_case(tmp_path_factory):
    case, record = _shape_case("hemisphere", 0.12, tmp_path_factory.mktemp("cfd") / "hemisphere")
    return case, record


def test_case_folder_is_complete(hemisphere_case):
    case, _ = hemisphere_case
    for name in ("system/controlDict", "system/blockMeshDict", "system/snappyHexMeshDict",
                 "system/surfaceFeatureExtractDict", "system/fvSchemes", "system/fvSolution",
                 "system/decomposeParDict", "constant/transportProperties", "constant/turbulenceProperties",
                 "constant/triSurface/body.stl", "0/U", "0/p", "0/k", "0/epsilon", "0/nut",
                 "Allrun", "Allclean", "case.json"):
        assert (case / name).is_file(), name
    assert os.access(case / "Allrun", os.X_OK) and os.access(case / "Allclean", os.X_OK)


def test_dictionaries_carry_the_design(hemisphere_case):
    case, record = hemisphere_case
    coeffs = FoamFile(case / "system" / "controlDict")["functions"]["forceCoeffs"]
    # The cup's two mirror planes leave a quarter of it, and of its area, in the tunnel.
    assert json.loads((case / "case.json").read_text())["symmetry"]["factor"] == 4
    assert coeffs["Aref"] == pytest.approx(record["frontal_area_m2"] / 4)
    assert coeffs["lRef"] == pytest.approx(record["reference_length_m"])
    assert coeffs["magUInf"] == pytest.approx(16.0)
    assert list(coeffs["dragDir"]) == [0, 0, 1]
    assert FoamFile(case / "system" / "blockMeshDict")["scale"] == 1
    assert FoamFile(case / "system" / "decomposeParDict")["numberOfSubdomains"] == CORES
    inlet = FoamFile(case / "0" / "U")["boundaryField"]["inlet"]["value"]
    assert list(np.asarray(inlet, float)) == [0.0, 0.0, 16.0]
    k = FoamFile(case / "0" / "k")["boundaryField"]["inlet"]["value"]
    assert float(k) == pytest.approx(1.5 * (0.01 * 16) ** 2)


def test_body_goes_in_in_metres(hemisphere_case):
    case, record = hemisphere_case
    body = trimesh.load_mesh(case / "constant" / "triSurface" / "body.stl")
    size = body.bounds[1] - body.bounds[0]
    assert size[0] == pytest.approx(record["reference_length_m"], rel=0.01)
    assert body.is_watertight


def test_case_json_records_inputs_and_version(hemisphere_case):
    case, record = hemisphere_case
    info = json.loads((case / "case.json").read_text())
    assert info["aerotail_version"]
    assert info["design"]["inputs"]["shape"] == "hemisphere"
    sizes = info["inputs"]["cell_sizes"]
    assert sizes["base_cell_m"] == pytest.approx(record["reference_length_m"] / 2)
    assert sizes["surface_cell_m"] == pytest.approx(record["reference_length_m"] / 16)
    assert [step[0] for step in info["steps"]][:4] == ["blockMesh", "surfaceFeatureExtract",
                                                       "snappyHexMesh", "checkMesh"]


def test_open_or_mis_scaled_bodies_are_refused(tmp_path):
    built = build_shape_set(ShapeDesign("hemisphere"))
    body = built.parts["di"]
    spec = CfdCaseSpec("h", built.record["frontal_area_m2"], built.record["reference_length_m"])
    open_body = trimesh.Trimesh(body.vertices, body.faces[:-10], process=False)
    with pytest.raises(MeshDefect, match="not watertight"):
        write_case(spec, open_body, tmp_path / "open")
    assert not (tmp_path / "open").exists()
    in_mm = body.copy()
    in_mm.apply_scale(1000.0)
    with pytest.raises(InvalidDesign, match="wrong units") as err:
        write_case(spec, in_mm, tmp_path / "mm")
    assert err.value.field == "frontal_area_m2"
    assert not (tmp_path / "mm").exists()


def test_presets_validate_and_override():
    assert preset("ci", max_iterations=400).max_iterations == 400
    with pytest.raises(InvalidDesign) as err:
        preset("ci", wake_levl=3)
    assert err.value.field == "wake_levl"
    with pytest.raises(InvalidDesign):
        preset("huge")
    with pytest.raises(InvalidDesign):
        preset("ci", max_iterations=100)


@pytest.mark.parametrize("n, split", [(1, (1, 1, 1)), (2, (1, 1, 2)), (4, (1, 2, 2)), (8, (2, 2, 2))])
def test_decomposition_multiplies_to_the_core_count(n, split):
    assert decomposition(n) == split


# --------------------------------------------------------------------------- real OpenFOAM runs


@pytest.fixture(scope="module")
def hemisphere_run(hemisphere_case):
    case, _ = hemisphere_case
    outcome = run_case(case)
    return case, outcome


def _assert_stop_recorded(case, outcome, cap):
    """The status names what ended the run, consistently with its state."""
    status = CaseStatus.from_record(case)
    window = status.stop_window
    if outcome.status == "converged":
        assert status.stop_rule == "cd_settled" and window["met"], status
        assert window["drift_bound"] <= window["tolerance"]
        assert status.stop_iteration <= status.iterations < cap
    else:
        assert status.stop_rule == "iteration_cap" and not window["met"], status
        assert status.iterations == status.stop_iteration == cap
    return status


def test_hemisphere_cup_reproduces_its_mesh_study(hemisphere_run):
    case, outcome = hemisphere_run
    result = case_result(case)
    assert outcome.status in ("converged", "not_converged"), outcome.reason
    # The rule stops it at iteration 428, serial, and 420 on two cores (C_d
    # 1.3115); on the whole tunnel its C_d kept an oscillation of about 0.1 %
    # and the rule was met at 504, serial, so either end is recorded right.
    _assert_stop_recorded(case, outcome, preset("ci").max_iterations)
    assert result["mesh_ok"]
    # A quarter of the tunnel: the cup has two mirror planes.
    assert 5_000 < result["cells"] < 50_000
    # The ci level of the cup's mesh study (README, CFD) read 1.3118; this
    # run must land inside the ci preset's band of it.
    assert result["cd"] == pytest.approx(STUDY_CD["hemisphere"], rel=PRESET_CD_UNCERTAINTY["ci"])
    # The set-up's gap to the wind tunnel (1.42, spec cfd.md) is the model's
    # (README: -5.6 % extrapolated); a larger one is a broken case.
    assert abs(result["cd"] / 1.42 - 1) < 0.10
    # Drag and C_d agree: F = 0.5 rho U^2 A C_d.
    assert result["drag_N"] == pytest.approx(0.5 * 1.225 * 16 ** 2 * result["frontal_area_m2"] * result["cd"],
                                             rel=0.01)


def test_rerun_of_a_finished_case_is_skipped(hemisphere_run):
    case, outcome = hemisphere_run
    again = run_case(case)
    assert again.skipped and again.status == outcome.status


def test_plate_reproduces_its_mesh_study(tmp_path):
    case, _ = _shape_case("plate", 0.08, tmp_path / "plate")
    outcome = run_case(case)
    # Its C_d falls slowly after its rise (1.125 at iteration 294, 1.1065 at
    # 1000, serial v1912); the rule stops it at 545, serial, and 518 on two
    # cores, C_d 1.1075.  Before the rule it read not_converged at the cap.
    assert outcome.status == "converged", outcome.reason
    status = _assert_stop_recorded(case, outcome, preset("ci").max_iterations)
    assert status.stop_rule == "cd_settled"
    cd = case_result(case)["cd"]
    # The ci level of the plate's mesh study read 1.1106 (README, CFD).
    assert cd == pytest.approx(STUDY_CD["plate"], rel=PRESET_CD_UNCERTAINTY["ci"])
    # Wind tunnel 1.17 to 1.20: the set-up reads 3 to 6 % low (README).
    assert abs(cd / 1.17 - 1) < 0.10


def test_diverging_setting_is_reported_as_failed(tmp_path):
    case, _ = _shape_case("plate", 0.08, tmp_path / "diverging", relaxation_u=1.9, relaxation_turbulence=1.9,
                          max_iterations=400)
    outcome = run_case(case)
    assert outcome.status == "failed"
    result = case_result(case)
    assert result["status"] == "failed"
    assert "diverged" in result["reason"], result["reason"]
    assert Path(result["log"]).is_file()


def test_cli_forces_json(hemisphere_run):
    case, _ = hemisphere_run
    out = subprocess.run([sys.executable, "-m", "aerotail.cli", "cfd", "forces", str(case), "--json"],
                         capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    record = json.loads(out.stdout)
    for key in ("status", "drag_N", "cd", "cd_window_std", "cd_uncertainty", "cd_uncertainty_source",
                "iterations", "cells", "mesh_ok", "wall_time_s", "openfoam_version"):
        assert key in record, key
    # The ci preset's band with the window scatter in quadrature.
    assert record["cd_uncertainty_source"] == "preset ci"
    assert record["cd_uncertainty"] == pytest.approx(math.hypot(PRESET_CD_UNCERTAINTY["ci"] * record["cd"],
                                                                record["cd_window_std"]), rel=1e-12)
    assert record["openfoam_version"] == "v1912"


def test_allrun_runs_the_case_with_plain_openfoam(tmp_path):
    # A short case: the stopping rule's numbers shrunk so that the run is quick.
    case, _ = _shape_case("plate", 0.08, tmp_path / "allrun", max_iterations=40, cd_rule_start=5,
                          cd_window=10)
    env = {k: v for k, v in os.environ.items() if k != "WM_PROJECT_DIR"}
    done = subprocess.run(["./Allrun"], cwd=case, env=env, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr + done.stdout
    coefficients = list((case / "postProcessing" / "forceCoeffs").glob("*/coefficient*.dat"))
    assert coefficients, "Allrun left no force coefficients"
    assert "Mesh OK." in (case / "log.checkMesh").read_text()
    cleaned = subprocess.run(["./Allclean"], cwd=case, capture_output=True, text=True, timeout=60)
    assert cleaned.returncode == 0, cleaned.stderr
    assert not (case / "postProcessing").exists() and not (case / "constant" / "polyMesh").exists()
    assert (case / "0" / "U").is_file() and (case / "case.json").is_file()


def test_mesh_study_levels_coarsen_every_cell_by_the_ratio(hemisphere_case):
    from cfd_cases.mesh_study import level_cases

    case, record = hemisphere_case
    folders = level_cases(case, levels=3, ratio=1.5)
    assert folders[0] == case and len(folders) == 3
    sizes = [json.loads((f / "case.json").read_text())["inputs"]["cell_sizes"] for f in folders]
    for finer, coarser in zip(sizes, sizes[1:]):
        for key in ("base_cell_m", "surface_cell_m", "wake_cell_m"):
            assert coarser[key] / finer[key] == pytest.approx(1.5)
    with pytest.raises(InvalidDesign):
        level_cases(case, levels=2)


def test_failed_meshing_is_reported_with_its_step(tmp_path):
    case, _ = _shape_case("plate", 0.08, tmp_path / "lost")
    # A point outside the tunnel: snappyHexMesh cannot tell fluid from body.
    with FoamFile(case / "system" / "snappyHexMeshDict") as d:
        d["castellatedMeshControls"]["locationInMesh"] = [5.0, 5.0, 5.0]
    outcome = run_case(case)
    assert outcome.status == "failed"
    status = json.loads((case / "status.json").read_text())
    assert status["step"] == "snappyHexMesh" and status["log"] == "log.snappyHexMesh"
    assert "snappyHexMesh" in status["reason"]
