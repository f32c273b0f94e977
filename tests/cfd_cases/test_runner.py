"""OpenFOAM cases run for real with v1912: outcomes, stops, skips and failures.

The real runs are the validation of spec cfd.md: the hemisphere cup of the
catalogue and the 2 x 2 cm plate on the ci preset against their wind-tunnel
C_d, and a case with a diverging setting reported as failed.  OpenFOAM is
installed by scripts/setup.sh; these tests run it, they do not mock it.

The runner's stop on the C_d rule is run for real too (serial and under
``mpirun -np 2``), and its parts that need no solver are checked alone: its
reading of C_d as the solver writes it, which steps are solver steps, how it
names a run's end, and its note when OpenFOAM is missing.
"""

import json
import math
import os
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from foamlib import FoamFile

from cd_histories import LOG_FIELDS, PLATE_CD, TOL, WINDOW, falling, solver_log, stalled
from cd_histories import plate_like as _plate_like
from cfd_cases.ranks import MIN_CELLS_PER_RANK
from cfd_cases.records import CaseState, CaseStatus, StopRule, read_case_record
from cfd_cases.results import case_result
from cfd_cases.runner import _CdTail, _ending, is_solver_step, openfoam_available, openfoam_environment, run_case
from cfd_cases.spec import PRESET_CD_UNCERTAINTY, model_cd_error, model_error_text, preset
from cfd_cases.stopping import RESIDUAL_CEILING, rule_verdict
from cfd_cases.writer import STOP_REQUEST, STOP_REQUEST_FILE, TUNNEL_MESH_STEPS
from geomtools.errors import MissingComponent
from plate_cases import EARLY
from plate_cases import plate_case as _plate

#: C_d of each body's ci case on the default set-up (README's CFD section):
#: the cup's the ci level of its three-level study
#: (``benchmarks/cfd_candidates.py --symmetry auto``), the plate's its square
#: quarter tunnel (17,322 cells, serial v1912), which that study did not mesh.
STUDY_CD = {"hemisphere": 1.4635, "plate": 1.2592}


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
    # The rule stops it at iteration 358, serial (C_d 1.4681); either end is
    # checked to be recorded right.
    _assert_stop_recorded(case, outcome, preset("ci").max_iterations)
    assert result["mesh_ok"]
    # A quarter of the tunnel: the cup has two mirror planes.
    assert 5_000 < result["cells"] < 50_000
    # The ci level of the cup's mesh study (README, CFD) read 1.4635; this
    # run must land inside the ci preset's band of it.
    assert result["cd"] == pytest.approx(STUDY_CD["hemisphere"], rel=PRESET_CD_UNCERTAINTY["ci"])
    # The set-up's gap to the wind tunnel (1.42, spec cfd.md) is the model's
    # (README: +3.4 % on the ci sizes); a much larger one is a broken case.
    assert abs(result["cd"] / 1.42 - 1) < 0.05
    # Drag and C_d agree: F = 0.5 rho U^2 A C_d.
    assert result["drag_N"] == pytest.approx(0.5 * 1.225 * 16 ** 2 * result["frontal_area_m2"] * result["cd"],
                                             rel=0.01)


def test_a_case_too_small_for_two_ranks_solves_on_one(hemisphere_run, cores):
    case, _ = hemisphere_run
    status = CaseStatus.from_record(case)
    cells = case_result(case)["cells"]
    # Written for the suite's cores, it is given one rank when its cells are
    # too few for two (cfd_cases.ranks), and its status says why.
    assert read_case_record(case).n_procs == cores
    assert cells < 2 * MIN_CELLS_PER_RANK
    assert status.n_procs == 1, status.ranks_reason
    assert status.ranks_reason.startswith(f"1 core: {cells:,} cells")
    assert "decomposePar" not in status.step_seconds


def test_rerun_of_a_finished_case_is_skipped(hemisphere_run):
    case, outcome = hemisphere_run
    again = run_case(case)
    assert again.skipped and again.status == outcome.status


def test_plate_reproduces_its_mesh_study(tmp_path, shape_case):
    case, _ = shape_case("plate", 0.08, tmp_path / "plate")
    outcome = run_case(case)
    # The rule stops it at iteration 345, serial v1912, C_d 1.2592.
    assert outcome.status == "converged", outcome.reason
    status = _assert_stop_recorded(case, outcome, preset("ci").max_iterations)
    assert status.stop_rule == "cd_settled"
    cd = case_result(case)["cd"]
    assert cd == pytest.approx(STUDY_CD["plate"], rel=PRESET_CD_UNCERTAINTY["ci"])
    # Wind tunnel 1.17 to 1.20: the set-up reads 4.9 % above the range (README).
    assert abs(cd / 1.17 - 1) < 0.10


def test_diverging_setting_is_reported_as_failed(tmp_path, shape_case):
    case, _ = shape_case("plate", 0.08, tmp_path / "diverging", relaxation_u=1.9, relaxation_turbulence=1.9,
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
    # The ci preset's band, the model's error and the window scatter in quadrature.
    mesh = preset("ci")
    assert record["cd_uncertainty_source"] == f"preset ci; {model_error_text(mesh)}; the window spread"
    assert record["cd_uncertainty"] == pytest.approx(math.hypot(PRESET_CD_UNCERTAINTY["ci"] * record["cd"],
                                                                model_cd_error(mesh) * record["cd"],
                                                                record["cd_window_std"]), rel=1e-12)
    assert record["openfoam_version"] == "v1912"


def test_allrun_runs_the_case_with_plain_openfoam(tmp_path, shape_case):
    # A short case: the stopping rule's numbers shrunk so that the run is quick.
    case, _ = shape_case("plate", 0.08, tmp_path / "allrun", max_iterations=40, cd_rule_start=5,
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


def test_failed_meshing_is_reported_with_its_step(tmp_path, shape_case):
    case, _ = shape_case("plate", 0.08, tmp_path / "lost")
    # A point outside the tunnel: snappyHexMesh cannot tell fluid from body.
    with FoamFile(case / "system" / "snappyHexMeshDict") as d:
        d["castellatedMeshControls"]["locationInMesh"] = [5.0, 5.0, 5.0]
    outcome = run_case(case)
    assert outcome.status == "failed"
    status = json.loads((case / "status.json").read_text())
    assert status["step"] == "snappyHexMesh" and status["log"] == "log.snappyHexMesh"
    assert "snappyHexMesh" in status["reason"]


# --------------------------------------------------------------------------- reading C_d as the solver writes it


HEADER = ("# Force coefficients\n# dragDir : (0 0 1)\n#\n"
          "# Time          \tCd              \tCs              \tCl\n")


def test_the_coefficient_file_is_read_as_it_grows(tmp_path):
    path = tmp_path / "postProcessing" / "forceCoeffs" / "0" / "coefficient.dat"
    path.parent.mkdir(parents=True)
    tail = _CdTail(tmp_path)
    assert tail.read() == 0 and tail.values == []
    path.write_text(HEADER + "1\t5.0e-01\t0\t0\n2\t9.2e-01\t0")     # the solver is half-way through row 2
    assert tail.read() == 1 and tail.values == [0.5]
    with path.open("a") as handle:
        handle.write("\t0\n3\t1.1e+00\t0\t0\n")
    assert tail.read() == 2 and tail.values == [0.5, 0.92, 1.1]
    assert tail.read() == 0
    with path.open("a") as handle:
        handle.write("4\tgarbage\t0\t0\n")
    with pytest.raises(ValueError, match="line 8: no C_d"):
        tail.read()


def test_a_row_before_the_header_is_refused(tmp_path):
    path = tmp_path / "postProcessing" / "forceCoeffs" / "0" / "coefficient.dat"
    path.parent.mkdir(parents=True)
    path.write_text("1 0.5 0 0\n")
    with pytest.raises(ValueError, match="before any header names the Cd column"):
        _CdTail(tmp_path).read()


def test_solver_steps_are_whatever_is_not_meshing_or_decomposition():
    assert is_solver_step("simpleFoam") and is_solver_step("pimpleFoam")
    for name in [step for step, _ in TUNNEL_MESH_STEPS] + ["decomposePar", "reconstructPar"]:
        assert not is_solver_step(name), name


# --------------------------------------------------------------------------- how a run ends


RULE = preset("ci", max_iterations=400, cd_rule_start=100, cd_window=WINDOW, cd_tolerance=TOL)


@pytest.mark.parametrize("length, log, expected", [
    (400, "", (CaseState.CONVERGED, StopRule.CD_SETTLED)),           # the last windows meet it at the cap
    (170, "", (CaseState.CONVERGED, StopRule.CD_SETTLED)),           # and before it, whatever ended the solver
    (155, "", (CaseState.NOT_CONVERGED, StopRule.SOLVER_END)),       # six windows past the start, ten needed
    (140, "", (CaseState.NOT_CONVERGED, StopRule.SOLVER_END)),       # no window past the rule's start yet
    (140, "\nSIMPLE solution converged in 140 iterations\n", (CaseState.CONVERGED, StopRule.RESIDUAL_CONTROL)),
])
def test_ending_of_a_settled_history(tmp_path, length, log, expected):
    # Residuals that fall as a healthy run's do: the rule on C_d decides.
    (tmp_path / "log.simpleFoam").write_text(solver_log(falling(length)) + log)
    state, rule, window, at = _ending(list(_plate_like(1, length)), RULE, None, None, tmp_path / "log.simpleFoam")[:4]
    assert (state, rule) == expected
    judged = length >= RULE.cd_rule_start + RULE.cd_window
    assert (window is not None and window.last.settled and at == length) if judged else (window is None and at is None)
    if judged:
        assert window.met == (state is CaseState.CONVERGED)


def test_ending_of_a_drifting_history(tmp_path):
    (tmp_path / "log.simpleFoam").write_text("")
    drifting = list(PLATE_CD * (1 + 0.005 * np.arange(400) / 30))
    state, rule, window, at = _ending(drifting, RULE, None, None, tmp_path / "log.simpleFoam")[:4]
    assert (state, rule, at) == (CaseState.NOT_CONVERGED, StopRule.ITERATION_CAP, 400)
    assert not window.met and not window.last.settled and window.held == 0
    # Residual targets met before any window lies past the rule's start.
    (tmp_path / "log.simpleFoam").write_text("SIMPLE solution converged in 120 iterations\n")
    state, rule, window, at = _ending(drifting[:120], RULE, None, None, tmp_path / "log.simpleFoam")[:4]
    assert (state, rule, window, at) == (CaseState.CONVERGED, StopRule.RESIDUAL_CONTROL, None, None)
    # The rule met while the solver ran is what ended it, whatever came after.
    met = rule_verdict(_plate_like(2), WINDOW, TOL, start=100)
    assert met.met
    assert _ending(drifting, RULE, met, 260, None)[:4] == (CaseState.CONVERGED, StopRule.CD_SETTLED, met, 260)


def test_a_flat_cd_with_stalled_residuals_is_not_converged(tmp_path):
    log = tmp_path / "log.simpleFoam"
    flat = list(_plate_like(1, 400))
    log.write_text(solver_log(stalled(400)))
    ending = _ending(flat, RULE, None, None, log)
    assert ending.window.met  # C_d alone would have called it converged
    assert (ending.state, ending.rule, ending.at) == (CaseState.NOT_CONVERGED, StopRule.ITERATION_CAP, 400)
    last = stalled(400)[-1]
    assert ending.levels.latest == {name: pytest.approx(last) for name in LOG_FIELDS}
    assert ending.levels.ceiling == RULE.residual_ceiling == RESIDUAL_CEILING
    assert ending.reason == ("stopped at the iteration cap of 400: C_d settled but initial residuals above the "
                             "ceiling 3.0e-03: " + ", ".join(f"{name} {last:.2g}" for name in LOG_FIELDS))
    # The same C_d with residuals that fall: converged, with no reason.
    log.write_text(solver_log(falling(400)))
    ending = _ending(flat, RULE, None, None, log)
    assert (ending.state, ending.rule, ending.reason) == (CaseState.CONVERGED, StopRule.CD_SETTLED, None)
    assert max(ending.levels.latest.values()) == pytest.approx(falling(400)[-1]) and ending.levels.under
    # Falling, but not yet under a ceiling ten times lower: the rule is not met.
    strict = replace(RULE, residual_ceiling=falling(400)[-1] / 10)
    assert _ending(flat, strict, None, None, log).state is CaseState.NOT_CONVERGED


def test_a_run_that_is_not_converged_says_why(tmp_path):
    log = tmp_path / "log.simpleFoam"
    drifting = list(PLATE_CD * (1 + 0.005 * np.arange(400) / 30))
    log.write_text(solver_log(stalled(400)))
    ending = _ending(drifting, RULE, None, None, log, what="C_d")
    assert ending.reason.startswith("stopped at the iteration cap of 400: C_d not settled (0 of 10 windows in a "
                                    "row within the tolerance 0.1 %; the latest drift bound ")
    assert " % of C_d over 50 iterations); initial residuals above the ceiling 3.0e-03: Ux " in ending.reason
    # A solver that ended early, its residuals fine, its C_d short of the rule's ten windows.
    log.write_text(solver_log(falling(155)))
    ending = _ending(list(_plate_like(1, 155)), RULE, None, None, log, what="torque")
    assert ending.rule is StopRule.SOLVER_END
    assert ending.reason.startswith("the solver ended at iteration 155, before the cap of 400: torque not settled")
    # No residual in the log: nothing shows the equations solved.
    log.write_text("")
    ending = _ending(list(_plate_like(1, 400)), RULE, None, None, log)
    assert ending.state is CaseState.NOT_CONVERGED
    assert ending.reason == "stopped at the iteration cap of 400: C_d settled but no initial residuals in the solver log"


# --------------------------------------------------------------------------- the runner stops the solver

_available, _note = openfoam_available(2)
needs_openfoam = pytest.mark.skipif(not _available and not os.environ.get("CI"), reason=_note)


@needs_openfoam
@pytest.mark.parametrize("n_procs", [1, 2])
def test_runner_stops_the_solver_when_the_rule_is_met(tmp_path, n_procs):
    case = _plate(tmp_path / "plate", n_procs, **EARLY)
    # Asked for: the rank rule alone would solve so small a case serial.
    outcome = run_case(case, n_procs=n_procs)
    assert outcome.status == CaseState.CONVERGED, outcome.reason
    status = json.loads((case / "status.json").read_text())
    assert status["stop_rule"] == "cd_settled"
    first_window = EARLY["cd_rule_start"] + EARLY["cd_window"]
    # Judged at a look every half second, stopped at the end of the next iteration.
    assert first_window <= status["stop_iteration"] < status["iterations"] <= status["stop_iteration"] + 10
    assert status["iterations"] < EARLY["max_iterations"] / 2
    assert status["stop_window"]["met"] and status["stop_window"]["drift_bound"] <= EARLY["cd_tolerance"]
    solver_log = (case / "log.simpleFoam").read_text()
    assert "USER REQUESTED ABORT" in solver_log and "sigStopAtWriteNow" not in solver_log
    assert not (case / STOP_REQUEST_FILE).exists()  # the solver removes the request when it ends
    # The solver wrote its last time (reconstructed from the ranks under mpirun).
    last = case / str(status["iterations"])
    assert (last / "U").is_file() and (last / "p").is_file()
    if n_procs == 2:
        assert "Time = " + str(status["iterations"]) in (case / "log.reconstructPar").read_text()
    result = case_result(case)
    assert result["status"] == "converged" and result["iterations"] == status["iterations"]
    assert 0.3 < result["cd"] < 3.0


@needs_openfoam
def test_a_case_without_the_stop_request_fails_before_it_runs(tmp_path):
    case = _plate(tmp_path / "plate", 1, **EARLY)
    with FoamFile(case / "system" / "controlDict") as control:
        del control["functions"][STOP_REQUEST]
    outcome = run_case(case)
    assert outcome.status == CaseState.FAILED
    assert STOP_REQUEST in outcome.reason and "write it again" in outcome.reason
    assert not (case / "log.blockMesh").exists()


# --------------------------------------------------------------------------- OpenFOAM missing


def test_openfoam_missing_is_named_with_what_to_install(monkeypatch, tmp_path):
    monkeypatch.setenv("PATH", str(tmp_path))
    available, note = openfoam_available(2)
    assert not available
    for word in ("blockMesh", "simpleFoam", "mpirun", "decomposePar", "apt-get install openfoam"):
        assert word in note, word
    with pytest.raises(MissingComponent, match="blockMesh"):
        openfoam_environment()
