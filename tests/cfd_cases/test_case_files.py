"""The files every case folder shares: scripts, field files, decomposition and the folder claim."""

import math
import os

import pytest
from foamlib import FoamFieldFile, FoamFile

from cfd_cases.case_files import (case_record, claim_case_folder, solve_steps, write_control, write_decomposition,
                                  write_fields, write_scripts)
from cfd_cases.records import CASE_FILE
from cfd_cases.writer import CASE_FOLDER
from geomtools.errors import InvalidDesign


def test_solve_steps_are_serial_or_decompose_run_reconstruct():
    assert solve_steps(1, "pimpleFoam") == [("pimpleFoam", ["pimpleFoam"])]
    assert [name for name, _ in solve_steps(4)] == ["decomposePar", "simpleFoam", "reconstructPar"]
    assert solve_steps(4)[1][1] == ["mpirun", "-np", "4", "simpleFoam", "-parallel"]


def test_allrun_runs_the_steps_in_order_and_allclean_undoes_them(tmp_path):
    steps = [("blockMesh", ["blockMesh"]), ("checkMesh", ["checkMesh"]), *solve_steps(2)]
    write_scripts(tmp_path, steps, "a test")
    allrun = (tmp_path / "Allrun").read_text().splitlines()
    assert allrun[0] == "#!/usr/bin/env bash" and allrun[1] == "# Runs this case with plain OpenFOAM: a test."
    runs = [line.split()[1] for line in allrun if line.startswith("run ")]
    assert runs == [name for name, _ in steps]
    assert "run simpleFoam mpirun $mpi_flags --oversubscribe -x WM_PROJECT_DIR -np 2 simpleFoam -parallel" in allrun
    # The failed-checks guard follows checkMesh, which exits 0 on failed checks.
    assert "log.checkMesh" in allrun[allrun.index("run checkMesh checkMesh") + 1]
    clean = (tmp_path / "Allclean").read_text()
    assert "constant/polyMesh" in clean and "log.*" in clean and "! -name 0" in clean
    assert os.access(tmp_path / "Allrun", os.X_OK) and os.access(tmp_path / "Allclean", os.X_OK)


def test_field_files_read_back_with_every_patch_entry(tmp_path):
    (tmp_path / "0").mkdir()
    write_fields(tmp_path, {
        "U": ("volVectorField", [0, 1, -1, 0, 0, 0, 0], [0.0, 0.0, 2.0], {"inlet": {"type": "fixedValue",
                                                                                  "value": [0.0, 0.0, 2.0]}}),
        "p": ("volScalarField", [0, 2, -2, 0, 0, 0, 0], 0.0, {"inlet": {"type": "zeroGradient"}}),
    }, every_patch={"symmetry": {"type": "symmetry"}})
    u = FoamFieldFile(tmp_path / "0" / "U")
    assert u.class_ == "volVectorField"
    assert list(u["dimensions"]) == [0, 1, -1, 0, 0, 0, 0]
    assert list(u.internal_field) == [0.0, 0.0, 2.0]
    assert set(u["boundaryField"]) == {"inlet", "symmetry"}
    p = FoamFieldFile(tmp_path / "0" / "p")
    assert p["boundaryField"]["inlet"]["type"] == "zeroGradient"
    assert p["boundaryField"]["symmetry"]["type"] == "symmetry"


@pytest.mark.parametrize("n_procs", [1, 2, 6, 8])
def test_decomposition_splits_the_cores(tmp_path, n_procs):
    (tmp_path / "system").mkdir()
    write_decomposition(tmp_path, n_procs)
    d = FoamFile(tmp_path / "system" / "decomposeParDict")
    assert d["numberOfSubdomains"] == n_procs and d["method"] == "hierarchical"
    assert math.prod(d["coeffs"]["n"]) == n_procs


def test_control_dict_runs_to_the_cap_and_writes_the_last_time_only(tmp_path):
    (tmp_path / "system").mkdir()
    write_control(tmp_path, "pimpleFoam", 300, 0.5, {"forces": {"type": "forces"}})
    d = FoamFile(tmp_path / "system" / "controlDict")
    assert d["application"] == "pimpleFoam" and d["endTime"] == 150 and d["deltaT"] == 0.5
    assert d["writeInterval"] == 300 and d["purgeWrite"] == 1 and d["startFrom"] == "latestTime"
    assert d["functions"]["forces"]["type"] == "forces"


def test_a_folder_holding_a_case_is_claimed_only_to_overwrite(tmp_path):
    case = claim_case_folder(tmp_path / "case", CASE_FOLDER, False, ("0", "constant/triSurface", "system"))
    assert (case / "constant" / "triSurface").is_dir() and (case / "system").is_dir()
    (case / CASE_FILE).write_text("{}\n")
    with pytest.raises(InvalidDesign, match="holds a CFD case already") as err:
        claim_case_folder(case, CASE_FOLDER, False, ())
    assert err.value.field == "out"
    assert claim_case_folder(case, CASE_FOLDER, True, ("0",)) == case
    assert not (case / CASE_FILE).exists()


def test_the_record_starts_with_its_kind_and_the_version():
    record = case_record("aerotail-cfd-case", {"inputs": {"name": "x"}})
    assert list(record) == ["kind", "aerotail_version", "inputs"]
    assert record["aerotail_version"]
