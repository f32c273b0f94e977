"""The C_d stopping rule: its window statistic and its hold, the record of a
stop, and the stop request in a written case.  How the runner reads C_d as the
solver writes it, names a run's end and stops a real solver early is in
``test_runner``.
"""

import json

import numpy as np
import pytest
from foamlib import FoamFile

from cd_histories import PLATE_CD, PLATE_STD, TOL, WINDOW
from cd_histories import plate_like as _plate_like
from cfd_cases.records import CaseState, CaseStatus, StopRule
from cfd_cases.stopping import (CONFIDENCE_FACTOR, MIN_WINDOW, RESIDUAL_CEILING, ResidualLevels, hold_length,
                                rule_verdict, settling, unmet)
from cfd_cases.writer import STOP_REQUEST, STOP_REQUEST_FILE
from geomtools.records import RecordFileError
from plate_cases import EARLY, plate_case


# --------------------------------------------------------------------------
# the statistic
# --------------------------------------------------------------------------

def test_statistic_is_the_least_squares_line_and_its_standard_error():
    rng = np.random.default_rng(3)
    values = 1.3 + 0.01 * rng.standard_normal(80)
    n = 30
    tail = values[-n:]
    x = np.arange(n, dtype=float)
    slope, intercept = np.polyfit(x, tail, 1)
    residuals = tail - (slope * x + intercept)
    s = np.sqrt(np.sum(residuals ** 2) / (n - 2))
    standard_error = s / np.sqrt(np.sum((x - x.mean()) ** 2))
    mean = tail.mean()
    got = settling(values, n, TOL)
    assert got.window == n and got.tolerance == TOL
    assert got.mean_cd == pytest.approx(mean, rel=1e-14)
    assert got.drift == pytest.approx(slope * n / mean, rel=1e-9)
    assert got.spread == pytest.approx(s / mean, rel=1e-9)
    assert got.drift_bound == pytest.approx(abs(slope * n / mean) + CONFIDENCE_FACTOR * standard_error * n / mean,
                                            rel=1e-9)


@pytest.mark.parametrize("seed", range(20))
def test_a_settled_plate_run_is_accepted(seed):
    got = settling(_plate_like(seed), WINDOW, TOL)
    assert got.settled, got
    # About 3 standard errors of a flat line: 3 * 0.49 * 1.3e-4, a fifth of the tolerance.
    assert got.drift_bound < 0.35 * TOL
    assert got.spread == pytest.approx(np.hypot(PLATE_STD, 5e-5 / np.sqrt(2)) / PLATE_CD, rel=0.35)


@pytest.mark.parametrize("seed", range(5))
def test_a_drifting_run_is_refused(seed):
    # C_d rising 0.5 % per 30 iterations (the standard hemisphere that the
    # old rule stopped at iteration 179), with the plate's noise.
    i = np.arange(300)
    rng = np.random.default_rng(seed)
    values = PLATE_CD * (1 + 0.005 * i / 30) + PLATE_STD * rng.standard_normal(len(i))
    got = settling(values, WINDOW, TOL)
    assert not got.settled
    assert got.drift == pytest.approx(0.005 * WINDOW / 30 * PLATE_CD / got.mean_cd, rel=0.05)
    assert got.drift_bound > 5 * TOL


def test_a_clean_drift_inside_the_tolerance_passes_but_not_in_noise():
    n = WINDOW
    i = np.arange(n)
    line = PLATE_CD * (1 + 0.0009 * (i - (n - 1) / 2) / n)
    clean = settling(line, n, TOL)
    assert clean.settled
    assert clean.drift == pytest.approx(0.0009, rel=1e-9) and clean.spread == pytest.approx(0, abs=1e-12)
    # The same drift in a scatter of 0.05 % of C_d: the data no longer show it below 0.1 %.
    noisy = settling(line + 0.0005 * PLATE_CD * (-1.0) ** i, n, TOL)
    assert abs(noisy.drift) < TOL and noisy.spread == pytest.approx(0.0005, rel=0.03)
    assert not noisy.settled and noisy.drift_bound > 1.3 * TOL


@pytest.mark.parametrize("phase", range(10))
def test_an_oscillating_run_is_refused_at_every_phase(phase):
    # A stalled unsteady solution: +-1 % with a period of 10 iterations.  Its
    # fitted line is flatter than its scatter; the spread's share of the
    # bound alone is several tolerances.
    i = np.arange(phase, phase + WINDOW)
    got = settling(1.2 * (1 + 0.01 * np.sin(2 * np.pi * i / 10)), WINDOW, TOL)
    assert got.spread == pytest.approx(0.01 / np.sqrt(2), rel=0.05)
    assert abs(got.drift) < got.spread
    assert not got.settled and got.drift_bound - abs(got.drift) > 5 * TOL


def test_only_the_last_window_counts_and_sign_is_kept():
    values = np.concatenate([np.linspace(0.2, 3.0, 100), np.full(WINDOW, 1.25)])
    got = settling(values, WINDOW, TOL)
    assert got.settled and got.drift == 0 and got.spread == 0 and got.mean_cd == pytest.approx(1.25)
    falling = settling(-np.linspace(1.0, 0.9, 20), 20, TOL)
    assert falling.mean_cd < 0 and falling.drift > 0       # |C_d| falls: a negative C_d rising
    assert falling.drift == pytest.approx(0.1 * 20 / 19 / 0.95, rel=1e-9)
    # A diverged value before the window is not the statistic's business.
    assert settling(np.r_[np.nan, np.full(MIN_WINDOW, 1.0)], MIN_WINDOW, TOL).settled


def test_the_record_holds_the_figures():
    record = settling(_plate_like(0), WINDOW, TOL).to_record()
    assert set(record) == {"window", "tolerance", "mean_cd", "drift", "spread", "drift_bound", "settled"}
    assert record["settled"] is True
    assert json.loads(json.dumps(record)) == record


@pytest.mark.parametrize("values, window, tolerance, message", [
    (np.ones(10), 11, TOL, "at least 11 values of C_d, got 10"),
    (np.ones(10), 2, TOL, "window must be an integer >= 3"),
    (np.ones(10), 0, TOL, "window must be an integer >= 3"),
    (np.ones(10), True, TOL, "window must be an integer"),
    (np.ones(10), 5.0, TOL, "window must be an integer"),
    (np.ones(10), 5, 0.0, "tolerance must be a positive finite number"),
    (np.ones(10), 5, -1e-3, "tolerance must be a positive finite number"),
    (np.ones(10), 5, float("nan"), "tolerance must be a positive finite number"),
    (np.ones(10), 5, float("inf"), "tolerance must be a positive finite number"),
    (np.ones((5, 2)), 3, TOL, "must be a \\(n,\\) array"),
    (np.r_[np.ones(8), np.nan, 1.0], 5, TOL, "C_d is nan at value 9 of 10"),
    (np.r_[np.ones(8), np.inf, 1.0], 5, TOL, "C_d is inf at value 9 of 10"),
    (np.array([1.0, -1.0, 0.0, 1.0, -1.0]), 5, TOL, "mean C_d over the last 5 values is 0"),
])
def test_statistic_refuses_what_it_cannot_judge(values, window, tolerance, message):
    with pytest.raises(ValueError, match=message):
        settling(values, window, tolerance)


# --------------------------------------------------------------------------
# the rule: windows in a row
# --------------------------------------------------------------------------

@pytest.mark.parametrize("window, hold", [(3, 1), (5, 1), (8, 2), (50, 10), (100, 20), (10_000, 2000)])
def test_hold_is_a_fifth_of_the_window(window, hold):
    assert hold_length(window) == hold


def test_a_settled_run_meets_the_rule_on_every_window():
    values = _plate_like(4, 300)
    verdict = rule_verdict(values, WINDOW, TOL, start=200)
    assert verdict.met and verdict.held == verdict.hold == 10
    assert verdict.last == settling(values, WINDOW, TOL)
    assert verdict.to_record() == {**verdict.last.to_record(), "hold": 10, "held": 10, "met": True}


def test_a_turning_point_meets_one_window_but_not_the_rule():
    # C_d turning at iteration 301 (1.7 % over 100 iterations either side):
    # windows centred near the turn have a flat line, eight in a row, not ten.
    i = np.arange(400)
    values = 1.2 + 2e-6 * (i - 300) ** 2
    single = [n for n in range(250, 401) if settling(values[:n], WINDOW, TOL).settled]
    assert single == list(range(322, 330))
    verdicts = [rule_verdict(values[:n], WINDOW, TOL, start=200) for n in range(250, 401)]
    assert not any(v.met for v in verdicts)
    assert max(v.held for v in verdicts) == 8


def test_the_rule_looks_only_past_its_start():
    values = np.full(300, 1.25)
    assert rule_verdict(values[:249], WINDOW, TOL, start=200) is None
    first = rule_verdict(values[:250], WINDOW, TOL, start=200)
    assert first.held == 1 and not first.met         # one window past the start, ten needed
    assert not rule_verdict(values[:258], WINDOW, TOL, start=200).met
    assert rule_verdict(values[:259], WINDOW, TOL, start=200).met
    assert rule_verdict(values[:59], WINDOW, TOL).met
    with pytest.raises(ValueError, match="start must be an integer >= 0"):
        rule_verdict(values, WINDOW, TOL, start=-1)
    with pytest.raises(ValueError, match="window must be an integer"):
        rule_verdict(values, 2, TOL)


# --------------------------------------------------------------------------
# the record of a stop
# --------------------------------------------------------------------------

def test_status_records_the_stop_and_reads_old_ones(tmp_path):
    window = rule_verdict(_plate_like(0), WINDOW, TOL, start=200).to_record()
    CaseStatus(CaseState.CONVERGED, iterations=253, stop_rule=StopRule.CD_SETTLED, stop_iteration=251,
               stop_window=window).write(tmp_path)
    status = CaseStatus.from_record(tmp_path)
    assert status.stop_rule is StopRule.CD_SETTLED and status.stop_iteration == 251
    assert status.stop_window == window
    # A status written before the rule (no stop fields) still reads.
    old = {"state": "not_converged", "iterations": 600, "n_procs": 2, "wall_time_s": 12.5}
    (tmp_path / "status.json").write_text(json.dumps(old))
    status = CaseStatus.from_record(tmp_path)
    assert status.state is CaseState.NOT_CONVERGED and status.stop_rule is None and status.stop_window is None
    (tmp_path / "status.json").write_text(json.dumps({**old, "stop_rule": "luck"}))
    with pytest.raises(RecordFileError, match="'stop_rule' must be one of cd_settled"):
        CaseStatus.from_record(tmp_path)


# --------------------------------------------------------------------------
# the stop request in the written case
# --------------------------------------------------------------------------

_plate = plate_case


def test_written_control_dict_carries_the_stop_request_and_no_openfoam_rule(tmp_path):
    case = _plate(tmp_path / "plate", 1, **EARLY)
    control = FoamFile(case / "system" / "controlDict")
    assert "OptimisationSwitches" not in control  # no signal: a request every rank takes on one iteration
    functions = control["functions"]
    assert functions[STOP_REQUEST]["type"] == "abort" and functions[STOP_REQUEST]["action"] == "writeNow"
    assert functions[STOP_REQUEST]["file"].strip('"') == f"$FOAM_CASE/{STOP_REQUEST_FILE}"
    assert not [name for name in functions if functions[name]["type"] == "runTimeControl"]
    assert control["endTime"] == EARLY["max_iterations"]




# --------------------------------------------------------------------------
# the residuals
# --------------------------------------------------------------------------

def test_residuals_meet_the_rule_only_all_under_the_ceiling():
    under = ResidualLevels({"Ux": 2.3e-5, "Uy": 2.2e-5, "p": 3.9e-6}, RESIDUAL_CEILING)
    assert under.under and under.above == {} and under.largest == ("Ux", 2.3e-5)
    # The cup's whole tunnel where its C_d met the window rule.
    stalled = ResidualLevels({"Ux": 5.8e-2, "Uy": 5.4e-2, "Uz": 7.5e-3, "p": 6.9e-3, "k": 3.8e-3}, 3e-3)
    assert not stalled.under and list(stalled.above) == ["Ux", "Uy", "Uz", "p", "k"]
    assert stalled.describe() == ("initial residuals above the ceiling 3.0e-03: Ux 0.058, Uy 0.054, Uz 0.0075, "
                                  "p 0.0069, k 0.0038")
    one = ResidualLevels({"Ux": 2.3e-5, "k": 4e-3}, 3e-3)
    assert not one.under and one.above == {"k": 4e-3}
    # Nothing known, or a residual that is no number, shows nothing solved.
    assert not ResidualLevels({}, 3e-3).under
    broken = ResidualLevels({"Ux": float("nan")}, 3e-3)
    assert not broken.under and broken.to_record() == {"residuals": {"Ux": None}, "residual_ceiling": 3e-3}


def test_the_ceiling_lies_between_the_measured_healthy_and_stalled_runs():
    # Largest latest residual where the C_d rule was met (stopping.RESIDUAL_CEILING's notes):
    # the quarter-tunnel plate and cup, the tail; the cup's whole tunnel, every field.
    healthy = {"plate": 2.3e-5, "cup": 2.8e-5, "tail": 7.6e-4}
    stalled_fields = {"Ux": 5.8e-2, "Uy": 5.4e-2, "Uz": 7.5e-3, "p": 6.9e-3, "epsilon": 4.3e-3, "k": 3.8e-3}
    assert all(level <= RESIDUAL_CEILING / 3 for level in healthy.values())
    assert all(level > RESIDUAL_CEILING for level in stalled_fields.values())


def test_unmet_names_what_the_end_missed():
    settled = rule_verdict(_plate_like(0), WINDOW, TOL, start=200)
    high = ResidualLevels({"Ux": 2e-2}, 3e-3)
    assert unmet(settled, high) == "C_d settled but initial residuals above the ceiling 3.0e-03: Ux 0.02"
    assert unmet(None, high, "torque", 200) == ("no window of torque past iteration 200 to judge; initial residuals "
                                               "above the ceiling 3.0e-03: Ux 0.02")


def test_status_records_the_residuals_and_their_ceiling(tmp_path):
    levels = ResidualLevels({"Ux": 5.8e-2, "p": 6.9e-3}, 3e-3)
    CaseStatus(CaseState.NOT_CONVERGED, iterations=600, stop_rule=StopRule.ITERATION_CAP,
               reason="stopped at the iteration cap of 600: C_d settled but " + levels.describe(),
               **levels.to_record()).write(tmp_path)
    status = CaseStatus.from_record(tmp_path)
    assert status.residuals == {"Ux": 5.8e-2, "p": 6.9e-3} and status.residual_ceiling == 3e-3
    assert status.reason.endswith("Ux 0.058, p 0.0069")
    record = json.loads((tmp_path / "status.json").read_text())
    (tmp_path / "status.json").write_text(json.dumps({**record, "residuals": {"Ux": -1.0}}))
    with pytest.raises(RecordFileError, match="residuals.Ux"):
        CaseStatus.from_record(tmp_path)
