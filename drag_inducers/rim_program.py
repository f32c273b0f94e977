"""The compiled cvxpy programs of the frame optimisation, in the scaled rim ``x = b / l``.

``drag_inducers.optimise`` poses, per rib count, either a concave QP or two
LPs in one variable; :class:`RimProgram` compiles each shape once (for a
number of rows) and is re-solved with new parameters for every limit set.
"""

from __future__ import annotations

import functools
import threading
import warnings

import cvxpy as cp
import numpy as np

from geomtools.errors import MissingComponent

__all__ = ["SOLVER_PREFERENCE", "RimProgram", "solver_name"]

#: Solvers that ship with cvxpy or are its usual companions, in order of preference.
SOLVER_PREFERENCE = ("CLARABEL", "ECOS", "OSQP", "SCS")


@functools.lru_cache(maxsize=None)
def solver_name() -> str:
    """The first of :data:`SOLVER_PREFERENCE` cvxpy has installed.

    Raises
    ------
    MissingComponent
        With none of them installed.
    """
    installed = cp.installed_solvers()
    for name in SOLVER_PREFERENCE:
        if name in installed:
            return name
    raise MissingComponent(
        f"no QP solver for cvxpy found (have {installed}); install one with 'pip install clarabel'")


class RimProgram:
    """A compiled cvxpy program in the scaled rim ``x = b / l``, reused across limit sets.

    ``kind`` is ``"qp"`` (maximise ``p2 x^2 + p1 x``, ``p2 <= 0``) or ``"lp"``
    (minimise ``sense * x``).  The rows ``G x <= H`` have ``m`` entries; unused
    ones are padded with ``0 <= 1``.
    """

    def __init__(self, kind: str, m: int):
        self.kind, self.m = kind, m
        self.x = cp.Variable()
        self.g = cp.Parameter(m)
        self.h = cp.Parameter(m)
        constraints = [cp.multiply(self.g, self.x) <= self.h]
        if kind == "qp":
            self.p2 = cp.Parameter(nonpos=True)
            self.p1 = cp.Parameter()
            objective = cp.Maximize(self.p2 * cp.square(self.x) + self.p1 * self.x)
        else:
            self.sense = cp.Parameter()
            objective = cp.Minimize(self.sense * self.x)
        self.problem = cp.Problem(objective, constraints)
        self.lock = threading.Lock()

    def solve(self, g: np.ndarray, h: np.ndarray, **objective: float) -> tuple[str, float | None]:
        """Solve with rows ``g x <= h`` and the given objective parameters.

        Returns ``(status, x)``: cvxpy's status, or ``"solver_error: ..."`` when
        the solver broke down, and the scaled rim (``None`` without a solution).
        The caller judges the status; cvxpy's own "inaccurate" warning is
        therefore not repeated.
        """
        k = len(g)
        with self.lock:
            self.g.value = np.concatenate([g, np.zeros(self.m - k)])
            self.h.value = np.concatenate([h, np.ones(self.m - k)])
            for name, value in objective.items():
                getattr(self, name).value = value
            with warnings.catch_warnings():
                warnings.filterwarnings("ignore", message="Solution may be inaccurate")
                try:
                    self.problem.solve(solver=solver_name())
                except cp.error.SolverError as exc:
                    return f"solver_error: {exc}", None
            status = self.problem.status
            x = None if self.x.value is None else float(self.x.value)
        return status, x
