"""The numerical uncertainty of a case's C_d: a mesh study's GCI or the preset's band.

The cases here are written by ``write_case`` and given the force files a real
OpenFOAM v1912 run wrote (``data/openfoam/v1912_real``) and a finished
status, so ``case_result`` reads real solver output without a solver run;
the mesh-study records are written as ``run_mesh_study`` writes them.
"""

import json
import math
import shutil
from pathlib import Path

import pytest

from cfd_cases import mesh_study, results
from cfd_cases.gci import grid_convergence
from cfd_cases.records import MESH_STUDY_SCHEMA, CaseState, CaseStatus
from cfd_cases.results import case_result
from cfd_cases.spec import (PRESET_CD_UNCERTAINTY, PRESETS, CfdCaseSpec, model_cd_error, model_error_text, preset,
                            preset_cd_uncertainty)
from cfd_cases.writer import write_case
from drag_inducers.build import ShapeDesign, build_shape_set
from geomtools.errors import InvalidDesign
from geomtools.records import RecordFileError, write_record

REAL = Path(__file__).resolve().parent / "data" / "openfoam" / "v1912_real"
#: The ci preset's band, as the table states it.
BAND = PRESET_CD_UNCERTAINTY["ci"]
#: The presets' model error on the validation bodies, and how a source names it.
MODEL = model_cd_error(preset("ci"))
MODEL_PART = f"; {model_error_text(preset('ci'))}; the window spread"


@pytest.fixture(scope="module")
def plate():
    built = build_shape_set(ShapeDesign("plate", perimeter_m=0.08))
    return built.record, built.parts["di"]


def finished_case(plate, folder: Path, preset_name: str = "ci", **overrides) -> Path:
    """A written case with the real v1912 force files and a ``converged`` status."""
    record, body = plate
    spec = CfdCaseSpec("plate", record["frontal_area_m2"], record["reference_length_m"],
                       mesh=preset(preset_name, **overrides), preset_name=preset_name, design=record)
    case = write_case(spec, body, folder)
    shutil.copytree(REAL / "postProcessing", case / "postProcessing")
    CaseStatus(CaseState.CONVERGED, iterations=6).write(case)
    return case


def write_study(case: Path, cds, valid_cd=None) -> dict:
    """A ``mesh_study.json`` in ``case`` of three levels with these C_d (finest
    first; ``valid_cd`` replaces the finest's recorded C_d), as the study writes it."""
    cells = [300_000, 100_000, 33_000]
    gci = grid_convergence(cells, cds)
    levels = [{"level": i + 1, "case": str(case if i == 0 else mesh_study.level_folder(case, i + 1)),
               "status": "converged", "cells": n, "cd": cd, "cd_window_std": 0.0, "iterations": 300,
               "wall_time_s": 10.0, "reason": None} for i, (n, cd) in enumerate(zip(cells, cds))]
    if valid_cd is not None:
        levels[0]["cd"] = valid_cd
    study = {"case": str(case), "ratio": 1.5, "levels": levels,
             "grid_convergence": {"observed_order": gci.observed_order, "cd_extrapolated": gci.extrapolated,
                                  "gci_fine": gci.gci_fine, "gci_coarse": gci.gci_coarse,
                                  "asymptotic_ratio": gci.asymptotic_ratio, "convergence": gci.converging,
                                  "valid": gci.converging == "monotonic"}}
    write_record(case / results.MESH_STUDY_FILE, MESH_STUDY_SCHEMA, study)
    return study


# --------------------------------------------------------------------------- the presets' bands


def test_every_preset_has_a_measured_band():
    assert set(PRESET_CD_UNCERTAINTY) == set(PRESETS)
    for name in PRESETS:
        assert 0 < preset_cd_uncertainty(name) < 0.5


def test_an_unknown_preset_is_refused_as_preset_refuses_it():
    with pytest.raises(InvalidDesign) as band:
        preset_cd_uncertainty("huge")
    with pytest.raises(InvalidDesign) as mesh:
        preset("huge")
    assert band.value.field == mesh.value.field == "preset"
    assert str(band.value) == str(mesh.value)


def test_the_study_file_name_is_the_one_the_mesh_study_writes():
    assert results.MESH_STUDY_FILE == mesh_study.MESH_STUDY_FILE


# --------------------------------------------------------------------------- a case's uncertainty


def test_a_case_without_a_study_carries_its_presets_band_and_its_window_scatter(plate, tmp_path):
    result = case_result(finished_case(plate, tmp_path / "case"))
    cd, std = result["cd"], result["cd_window_std"]
    assert std > 0  # the real run's six iterations still move
    # Quadrature: the preset's relative band on C_d, the model's error and the window's standard deviation.
    assert result["cd_uncertainty"] == pytest.approx(math.sqrt((BAND * cd) ** 2 + (MODEL * cd) ** 2 + std ** 2),
                                                     rel=1e-12)
    assert result["cd_uncertainty_source"] == "preset ci" + MODEL_PART
    json.dumps(result, allow_nan=False)


def test_settings_the_case_overrides_are_named_with_the_preset(plate, tmp_path):
    result = case_result(finished_case(plate, tmp_path / "case", wake_level=4, max_iterations=700))
    assert result["cd_uncertainty_source"] == "preset ci (the case overrides wake_level, max_iterations)" + MODEL_PART
    assert result["cd_uncertainty"] == pytest.approx(math.hypot(BAND * result["cd"], MODEL * result["cd"],
                                                                result["cd_window_std"]))


def test_a_valid_study_of_the_case_gives_its_gci(plate, tmp_path):
    case = finished_case(plate, tmp_path / "case", "standard")
    cd = case_result(case)["cd"]
    study = write_study(case, [cd, cd * 1.01, cd * 1.03])
    gci = study["grid_convergence"]
    assert gci["valid"] and 0 < gci["gci_fine"] < 0.1
    result = case_result(case)
    assert result["cd_uncertainty_source"] == f"gci {case / 'mesh_study.json'}" + MODEL_PART
    assert result["cd_uncertainty"] == pytest.approx(math.hypot(gci["gci_fine"] * cd, MODEL * cd,
                                                                result["cd_window_std"]), rel=1e-12)


@pytest.mark.parametrize("kind", ["divergent", "oscillatory", "stale", "broken", "too few levels"])
def test_a_study_that_does_not_apply_leaves_the_presets_band_and_says_why(plate, tmp_path, kind):
    case = finished_case(plate, tmp_path / "case")
    cd = case_result(case)["cd"]
    path = case / "mesh_study.json"
    if kind == "divergent":
        # The README's standard study of the hemisphere cup: differences grow as the mesh is refined.
        write_study(case, [cd, cd * 1.0574, cd * 1.0729])
    elif kind == "oscillatory":
        write_study(case, [cd, cd * 1.02, cd * 1.01])
    elif kind == "stale":
        write_study(case, [cd, cd * 1.01, cd * 1.03], valid_cd=cd * 1.001)
    elif kind == "broken":
        path.write_text('{"schema": "aerotail-cfd-mesh-study/1", "levels": [')
    else:
        write_record(path, MESH_STUDY_SCHEMA, {"case": str(case), "ratio": 1.5, "levels": [{"cd": cd}],
                                               "grid_convergence": None})
    result = case_result(case)
    source = result["cd_uncertainty_source"]
    assert source.startswith(f"preset ci (mesh study {path} not used: "), source
    why = {"divergent": "divergent convergence", "oscillatory": "oscillatory convergence",
           "stale": "run again after the study", "broken": "not valid JSON",
           "too few levels": "fewer than three"}[kind]
    assert why in source and source.endswith(MODEL_PART)
    assert result["cd_uncertainty"] == pytest.approx(math.hypot(BAND * cd, MODEL * cd, result["cd_window_std"]))


def test_a_coarser_level_of_a_study_carries_the_band_with_its_changed_cells(plate, tmp_path):
    case = finished_case(plate, tmp_path / "case")
    coarse = mesh_study.level_cases(case, levels=3, ratio=1.5)[1]
    shutil.copytree(REAL / "postProcessing", coarse / "postProcessing")
    CaseStatus(CaseState.CONVERGED, iterations=6).write(coarse)
    source = case_result(coarse)["cd_uncertainty_source"]
    assert source == "preset ci (the case overrides base_cells_per_length)" + MODEL_PART


def test_a_case_naming_a_preset_aerotail_has_not_is_refused(plate, tmp_path):
    case = finished_case(plate, tmp_path / "case")
    record = json.loads((case / "case.json").read_text())
    record["inputs"]["preset"] = "custom"
    (case / "case.json").write_text(json.dumps(record))
    with pytest.raises(RecordFileError) as info:
        case_result(case)
    assert info.value.reason == ("'inputs.preset' is \"custom\", no preset aerotail writes (ci, standard, "
                                 "accurate): its mesh and its uncertainty band are unknown")


def test_a_preset_without_a_band_gives_no_uncertainty_and_says_so(plate, tmp_path, monkeypatch):
    case = finished_case(plate, tmp_path / "case")
    monkeypatch.delitem(PRESET_CD_UNCERTAINTY, "ci")
    result = case_result(case)
    assert result["cd"] is not None and result["cd_uncertainty"] is None
    assert result["cd_uncertainty_source"] == "unknown: preset 'ci' (the preset has no measured band)"


def test_a_model_whose_error_was_not_measured_says_so_and_adds_none(plate, tmp_path):
    result = case_result(finished_case(plate, tmp_path / "case", turbulence_model="RNGkEpsilon"))
    assert result["cd_uncertainty_source"] == (
        "preset ci (the case overrides turbulence_model); model RNGkEpsilon (no wall layers): "
        "its error is not measured and not included; the window spread")
    assert result["cd_uncertainty"] == pytest.approx(math.hypot(BAND * result["cd"], result["cd_window_std"]))


def test_the_presets_model_error_is_the_measured_one_of_their_set_up():
    # k-omega SST on Spalding's law: the plate's 4.9 % above its range at the ci sizes (README, CFD).
    assert all(p.turbulence_model == "kOmegaSST" and p.wall_layers == 0 for p in PRESETS.values())
    assert MODEL == 0.049
    assert model_cd_error(preset("ci", wall_layers=3)) == 0.073
    # A k-epsilon model given by name takes no layers, which its wall functions cannot take.
    assert preset("ci", turbulence_model="realizableKE").wall_layers == 0
    assert model_cd_error(preset("ci", turbulence_model="realizableKE")) == 0.074


def test_an_unfinished_case_has_no_uncertainty(plate, tmp_path):
    record, body = plate
    case = write_case(CfdCaseSpec("plate", record["frontal_area_m2"], record["reference_length_m"]), body,
                      tmp_path / "case")
    result = case_result(case)
    assert result["status"] == "pending"
    assert result["cd_uncertainty"] is None and result["cd_uncertainty_source"] is None


def test_a_case_that_did_not_converge_carries_why_and_its_residuals(plate, tmp_path):
    case = finished_case(plate, tmp_path / "case")
    reason = ("stopped at the iteration cap of 600: C_d settled but initial residuals above the ceiling "
              "3.0e-03: Ux 0.058, Uy 0.054")
    CaseStatus(CaseState.NOT_CONVERGED, iterations=6, reason=reason, residuals={"Ux": 0.058, "Uy": 0.054, "p": 6.9e-3},
               residual_ceiling=3e-3).write(case)
    result = case_result(case)
    assert result["reason"] == reason
    assert result["residuals"] == {"Ux": 0.058, "Uy": 0.054, "p": 6.9e-3} and result["residual_ceiling"] == 3e-3
    line = results.summary_line(result, "case e.2")
    assert line.startswith(f"case e.2 not converged: C_d {result['cd']:.4g}, 6 iterations")
    assert line.endswith(f", largest residual Ux 0.058; {reason}")
    # A converged case shows its largest residual and no reason.
    CaseStatus(CaseState.CONVERGED, iterations=6, residuals={"Ux": 2.3e-5, "p": 3.9e-6},
               residual_ceiling=3e-3).write(case)
    result = case_result(case)
    assert "reason" not in result
    assert results.summary_line(result, "case a.1").endswith(", largest residual Ux 2.3e-05")
