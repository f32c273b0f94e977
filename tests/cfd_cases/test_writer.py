"""The tunnel case writer: the folder, its dictionaries and the body checks (no OpenFOAM run)."""

import json
import os

import numpy as np
import pytest
import trimesh
from foamlib import FoamFile

from cfd_cases.spec import CfdCaseSpec
from cfd_cases.writer import write_case
from drag_inducers.build import ShapeDesign, build_shape_set
from geomtools.errors import InvalidDesign, MeshDefect


def test_case_folder_is_complete(hemisphere_case):
    case, _ = hemisphere_case
    for name in ("system/controlDict", "system/blockMeshDict", "system/snappyHexMeshDict",
                 "system/surfaceFeatureExtractDict", "system/fvSchemes", "system/fvSolution",
                 "system/decomposeParDict", "constant/transportProperties", "constant/turbulenceProperties",
                 "constant/triSurface/body.stl", "0/U", "0/p", "0/k", "0/omega", "0/nut",  # the presets' SST
                 "Allrun", "Allclean", "case.json"):
        assert (case / name).is_file(), name
    assert os.access(case / "Allrun", os.X_OK) and os.access(case / "Allclean", os.X_OK)
    assert (case / "case.foam").is_file() and (case / "case.foam").stat().st_size == 0  # ParaView's reader


def test_dictionaries_carry_the_design(hemisphere_case, cores):
    case, record = hemisphere_case
    coeffs = FoamFile(case / "system" / "controlDict")["functions"]["forceCoeffs"]
    # The cup's two mirror planes leave a quarter of it, and of its area, in the tunnel.
    assert json.loads((case / "case.json").read_text())["symmetry"]["factor"] == 4
    assert coeffs["Aref"] == pytest.approx(record["frontal_area_m2"] / 4)
    assert coeffs["lRef"] == pytest.approx(record["reference_length_m"])
    assert coeffs["magUInf"] == pytest.approx(16.0)
    assert list(coeffs["dragDir"]) == [0, 0, 1]
    assert FoamFile(case / "system" / "blockMeshDict")["scale"] == 1
    assert FoamFile(case / "system" / "decomposeParDict")["numberOfSubdomains"] == cores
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
