"""Residuals of an OpenFOAM run: the residuals and solverInfo objects, and the solver log."""

import numpy as np
import pytest

from cfd_cases.residuals import LatestResiduals, read_residuals, solver_log_residuals
from cfd_cases.tables import ForceFileError
from foam_output import DATA, REAL
from foam_output import write_text as _write


def test_real_v1912_residuals_agree_with_the_log():
    residuals = read_residuals(REAL)
    assert residuals.columns == ("Time", "Ux", "Uy", "Uz", "k", "p", "epsilon")
    np.testing.assert_array_equal(residuals.time, np.arange(1.0, 7.0))
    log = solver_log_residuals(REAL / "log.simpleFoam")
    np.testing.assert_array_equal(log["Time"], [3, 4, 5, 6])
    assert set(log) == {"Time", "Ux", "Uy", "Uz", "p", "k", "epsilon"}
    for name in ("Ux", "Uy", "Uz", "p", "k", "epsilon"):
        np.testing.assert_allclose(residuals.column(name)[2:], log[name], rtol=1e-7)


def test_residuals_dat_with_not_available_entries():
    residuals = read_residuals(DATA / "org_v8")
    assert residuals.columns == ("Time", "p", "Ux", "Uy", "Uz", "k", "epsilon")
    assert np.isnan(residuals.column("p")[0])
    np.testing.assert_allclose(residuals.column("p")[1:], [0.25, 0.125])
    np.testing.assert_allclose(residuals.column("Ux"), [1.0, 0.5, 0.25])


def test_solver_info_keeps_initial_residuals_by_field():
    residuals = read_residuals(DATA / "esi_v2206")
    assert residuals.columns == ("Time", "Ux", "Uy", "p")
    np.testing.assert_allclose(residuals.column("p"), [1 / 40, 1 / 80, 1 / 120])
    v1912 = read_residuals(DATA / "esi_v1912", name="solverInfo")
    np.testing.assert_allclose(v1912.column("Uz"), [3e-1, 3e-2, 3e-3])


def test_no_residual_output_gives_none():
    assert read_residuals(DATA / "org_v12") is None


LOG = """\
Starting time loop

Time = 0.5s

Courant Number mean: 0.1 max: 0.8
DILUPBiCGStab:  Solving for Ux, Initial residual = 0.5, Final residual = 1e-06, No Iterations 2
GAMG:  Solving for p, Initial residual = 0.9, Final residual = 0.001, No Iterations 5
GAMG:  Solving for p, Initial residual = 0.1, Final residual = 0.0001, No Iterations 3
ExecutionTime = 0.1 s  ClockTime = 0 s

Time = 1s

smoothSolver:  Solving for U, Initial residual = (0.3 0.2 0.1), Final residual = (1e-3 1e-3 1e-3), No Iterations 1
GAMG:  Solving for p, Initial residual = 0.8, Final residual = 0.001, No Iterations 4
smoothSolver:  Solving for alpha.water, Initial residual = 0.01, Final residual = 1e-09, No Iterations 1
End
"""


def test_solver_log_residuals_first_solve_per_step(tmp_path):
    found = solver_log_residuals(_write(tmp_path / "log.interFoam", LOG))
    assert list(found) == ["Time", "Ux", "p", "Uy", "Uz", "alpha.water"]
    np.testing.assert_array_equal(found["Time"], [0.5, 1.0])
    np.testing.assert_array_equal(found["p"], [0.9, 0.8])
    np.testing.assert_array_equal(found["Ux"], [0.5, 0.3])
    assert np.isnan(found["Uy"][0]) and found["Uy"][1] == 0.2
    assert np.isnan(found["alpha.water"][0])
    with pytest.raises(ForceFileError, match="not a solver log"):
        solver_log_residuals(_write(tmp_path / "log.blockMesh", "Creating block mesh\nEnd\n"))


def test_latest_residuals_of_the_real_log_read_whole_and_as_it_grows(tmp_path):
    log = solver_log_residuals(REAL / "log.simpleFoam")
    whole = LatestResiduals(REAL / "log.simpleFoam").read()
    assert list(whole) == ["Ux", "Uy", "Uz", "p", "epsilon", "k"]
    assert whole == {name: log[name][-1] for name in whole}
    # The solver half-way through a line: only complete lines count.
    text = (REAL / "log.simpleFoam").read_bytes()
    growing = tmp_path / "log.simpleFoam"
    reader = LatestResiduals(growing)
    assert reader.read() == {}  # no log yet
    cut = text.rindex(b"Solving for k") + 20
    growing.write_bytes(text[:cut])
    partial = dict(reader.read())
    assert partial["k"] == log["k"][-2] and partial["Ux"] == log["Ux"][-1]
    growing.write_bytes(text)
    assert reader.read() == whole and reader.steps == len(log["Time"])


def test_latest_residuals_keep_a_steps_first_solve(tmp_path):
    path = tmp_path / "log.pimpleFoam"
    path.write_text(LOG)
    # p's first solve of the last step (0.8, not a corrector's), U's components from the vector line.
    assert LatestResiduals(path).read() == {"Ux": 0.3, "p": 0.8, "Uy": 0.2, "Uz": 0.1, "alpha.water": 0.01}
