"""The compiled one-variable programs of the frame optimisation, solved directly."""

import pytest

from drag_inducers import rim_program
from drag_inducers.rim_program import SOLVER_PREFERENCE, RimProgram, solver_name
from geomtools.errors import MissingComponent


def test_the_qp_finds_the_interior_maximum_and_the_bound():
    program = RimProgram("qp", 4)
    # maximise -x^2 + x on x <= 1, x >= 0 (two rows; two padded): x = 1/2
    status, x = program.solve([1.0, -1.0], [1.0, 0.0], p2=-1.0, p1=1.0)
    assert status == "optimal" and x == pytest.approx(0.5, abs=1e-6)
    # the same program again, now with x <= 0.2 binding
    status, x = program.solve([1.0, -1.0], [0.2, 0.0], p2=-1.0, p1=1.0)
    assert status == "optimal" and x == pytest.approx(0.2, abs=1e-6)


def test_the_lp_goes_to_either_end_and_reports_an_empty_interval():
    program = RimProgram("lp", 2)
    rows = ([1.0, -1.0], [0.3, -0.1])  # 0.1 <= x <= 0.3
    assert program.solve(*rows, sense=1.0)[1] == pytest.approx(0.1, abs=1e-6)
    assert program.solve(*rows, sense=-1.0)[1] == pytest.approx(0.3, abs=1e-6)
    status, x = program.solve([1.0, -1.0], [0.1, -0.3], sense=1.0)
    assert status == "infeasible" and x is None


def test_a_missing_solver_says_what_to_install(monkeypatch):
    assert solver_name() in SOLVER_PREFERENCE
    monkeypatch.setattr(rim_program.cp, "installed_solvers", lambda: ["NONE"])
    solver_name.cache_clear()
    try:
        with pytest.raises(MissingComponent, match="pip install clarabel"):
            solver_name()
    finally:
        solver_name.cache_clear()
