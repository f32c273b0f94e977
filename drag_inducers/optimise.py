"""Area optimisation of the segmented ("T") frame, one small convex program per rib count.

Spec, drag_inducers section 3.  For a frame of ``n`` ribs and fixed centre-line
length ``l`` the only free parameter is the rim length ``b`` (the rib is
``a = l/n - b``).  The frontal (hull) area is a quadratic in ``b`` and every
limit is linear in ``b``, so each ``n`` is a one-variable program; the integer
``n`` is enumerated between ``FrameLimits.min_ribs`` and ``max_ribs``.

The area as a quadratic in b
----------------------------
Write ``L = l/n``, ``s = sin(pi/n)``, ``t = sin(2 pi/n)``.  Putting
``a = L - b`` into the closed form (``frame.hull_area_closed_form``)

    A = n (0.5 t (a^2 - b^2/4) + s^2 a b),
    a^2 - b^2/4 = L^2 - 2 L b + 3 b^2/4,      a b = L b - b^2,

gives ``A(b) = q2 b^2 + q1 b + q0`` with

    q2 = n (3 t / 8 - s^2),   q1 = l (s^2 - t),   q0 = t l^2 / (2 n).

The spec's concavity claim is false for n >= 5
----------------------------------------------
The spec calls ``A`` concave in ``b`` for every ``n``.  It is not:

    d2A/db2 = 2 q2 = n (0.75 sin(2 pi/n) - 2 sin(pi/n)^2)

is negative for n = 2, 3, 4 (-4, -2.55, -1) but positive from n = 5 on
(n = 5: +0.0223 n = +0.112; it tends to ``3 pi/2`` as n grows).  Maximising
a convex function is not a convex problem, and cvxpy's DCP rules rightly
refuse it.  Hence, per ``n``:

* ``q2 < 0`` (n = 2, 3, 4): the concave QP ``maximise A(b)`` subject to the
  rows, solved with cvxpy (``method = "qp"``);
* ``q2 >= 0`` (n >= 5): a convex (or linear) function on an interval is
  largest at one of its ends.  Two cvxpy LPs (minimise ``b``, maximise ``b``)
  find the interval and ``A`` is evaluated at both ends
  (``method = "endpoints"``).

A stronger fact, checked in the tests: ``A`` decreases on the whole
geometric range ``0 <= b <= L`` for every n >= 3.  ``A'`` is linear in ``b``,
``A'(0) = q1 = l (s^2 - t) = l s (s - 2 cos(pi/n))`` is negative when
``tan(pi/n) < 2``, i.e. n >= 3, and ``A'(L) = 2 q2 L + q1 = -l (t/4 + s^2)``
is negative for every n.  So for n >= 3 the optimum is the smallest feasible
rim; only the I frame (n = 2, the 2a x b rectangle ``A = 2 a b``) can have an
interior optimum, at ``b = l/4`` (where ``a = b``).

Limits as linear rows
---------------------
Every limit is a row ``g b <= h`` (``g`` dimensionless, ``h`` metres), see
:func:`constraint_rows`.  Strict limits (rib > 0, tips must not touch) are
enforced with the margin ``TOL.strict_margin_m``.  Width and reach come in two
models (``FrameLimits.extents``):

``"spec"``
    The published closed forms ``w = 2 sin(phi) a + cos(phi) b`` and
    ``a + h``, ``h = cos(phi) a + 0.5 sin(phi) b``, ``phi = pi - 2 pi/n``.
    They measure only rib 1's tips (``w`` is twice the height of P_1(-),
    ``a + h`` the distance from rib 0's rim to P_1(+) along x), so they are the
    true extents for n = 2 and 3 only; for n >= 4 other ribs can stick out
    further and the model is permissive.
``"polygon"`` (default)
    The true extents of the frontal polygon across (y) and along (x) rib 0's
    axis.  The vertices are affine in ``b``, ``P = c0 + b c1``
    (``frame.rim_vertex_coefficients``).  Rib ``n - k`` is the mirror image of
    rib ``k`` in the x axis, so ``width = 2 max_i y_i``: one row ``2 y_i <= W``
    per vertex.  Along x, the tip of rib k (at angle ``theta``) farthest out
    is at ``a cos(theta) + (b/2) |sin(theta)| = r cos(|theta| - alpha)`` with
    ``r = sqrt(a^2 + b^2/4)``, ``tan(alpha) = b / (2a)``.  It is at most
    ``a = r cos(alpha)`` iff ``|theta| >= 2 alpha``; the smallest ``|theta|``,
    ``2 pi/n``, meets that iff ``tan(pi/n) >= b / (2a)``, which is the tip-gap
    condition ``d >= 0`` (always a row).  So ``max x = a`` (rib 0's rim) and
    ``reach = a - min_j x_j``: one row ``a - x_j <= R`` per vertex.

Rows that hold on the whole geometric range ``0 <= b <= l/n`` cannot bind
(that range is always cut further by the rim and rib rows) and are dropped,
as are duplicates.

Solving and polishing
---------------------
The solver sees the scaled rim ``x = b / l`` and rows divided by ``|g|``, so
every number it handles is O(1).  Its status is checked against the interval
``lo <= b <= hi`` that the rows give in exact arithmetic: an empty interval
is an infeasible candidate (with a reason naming the tightest lower and upper
bound) whatever the solver made of it; "infeasible" on a non-empty interval is
accepted only if that interval is thinner than the solver resolves
(``SOLVER_REL_TOL * l``); any other status than optimal raises
``AerotailError``.  An optimal ``b`` is clipped into the interval, snapped onto
the end (or, for the QP, the stationary point) it sits on within that
resolution, and the area, width, reach and tip gap are recomputed from the
closed form and from ``FrameDesign`` (the true extents, whatever the extents
model).  ``active_constraints`` are the rows whose slack is below
``TOL.active_rel * |h| + TOL.length_m``.
"""

from __future__ import annotations

import functools
import math
from dataclasses import asdict, dataclass
from enum import StrEnum

import cvxpy as cp
import numpy as np

from drag_inducers.frame import FrameDesign, hull_area_closed_form, rim_vertex_coefficients
from drag_inducers.rim_program import RimProgram, solver_name
from geomtools.errors import AerotailError, InfeasibleDesign, InvalidDesign
from geomtools.tolerances import TOL
from geomtools.validate import require_count, require_finite

__all__ = [
    "MAX_RIB_CAP",
    "ROW_TOL",
    "SOLVER_REL_TOL",
    "ExtentsModel",
    "FrameCandidate",
    "FrameLimits",
    "FrameOptimisation",
    "area_coefficients",
    "constraint_rows",
    "optimise_frames",
    "rim_interval",
]

#: Largest rib count a limit set may ask to enumerate.
MAX_RIB_CAP = 64

#: Share of the frame length within which a solver's rim is taken to sit on
#: the exact point (an interval end or the stationary point) it converged to.
#: cvxpy's bundled solvers stop at about 1e-8 in the scaled rim ``b / l``.
SOLVER_REL_TOL = TOL.solver_rel



@dataclass(frozen=True)
class RowTolerance:
    """How the linear rows ``g b <= h`` are told apart and scaled.

    Attributes
    ----------
    decimals : int
        Decimals of ``g`` and ``h / l`` two rows must share to be one.
    zero_coefficient : float
        A ``|g|`` at or below this is not divided by when the rows are
        scaled for the solver (the row ``0 <= h`` keeps its size).
    """

    decimals: int = 12
    zero_coefficient: float = 1e-12


#: The tolerance of every limit set's rows.
ROW_TOL = RowTolerance()


class ExtentsModel(StrEnum):
    """Width and reach model of a limit set (module notes)."""

    POLYGON = "polygon"
    SPEC = "spec"





def _mm(value_m: float) -> str:
    return f"{value_m * 1e3:.4g} mm"


def _quote(value_m: float) -> str:
    return f"{value_m * 1e3:.4g} mm ({value_m:g} m)"


def _rib_count(n_ribs) -> int:
    return require_count("n_ribs", n_ribs, "rib count", 2, MAX_RIB_CAP)


@dataclass(frozen=True)
class FrameLimits:
    """Limits on a T frame of fixed centre-line length (spec section 3).

    Parameters
    ----------
    frame_length_m : float
        Centre-line length ``l = n (a + b)``, metres.
    max_width_m, max_reach_m : float or None
        Largest extent of the frontal polygon across / along rib 0's axis,
        metres; ``None`` for no limit.
    min_rim_m : float
        Shortest rim segment ``b``, metres (published: the 2 mm section).
    max_rim_m : float or None
        Longest rim segment, metres; ``None`` for no limit.
    min_rib_m : float
        Shortest rib ``a``, metres.  The rib is always strictly positive.
    min_tip_gap_m : float
        Neighbouring rim tips stay strictly further apart than this, metres.
    min_ribs, max_ribs : int
        Rib counts to enumerate, ``2 <= min_ribs <= max_ribs <= MAX_RIB_CAP``.
    extents : ExtentsModel or {"polygon", "spec"}
        Width and reach model, see the module docstring.
    """

    frame_length_m: float
    max_width_m: float | None = None
    max_reach_m: float | None = None
    min_rim_m: float = 0.002
    max_rim_m: float | None = None
    min_rib_m: float = 0.0
    min_tip_gap_m: float = 0.0
    min_ribs: int = 2
    max_ribs: int = 8
    extents: ExtentsModel = ExtentsModel.POLYGON

    def __post_init__(self):
        for name, optional, positive in (
            ("frame_length_m", False, True),
            ("max_width_m", True, True),
            ("max_reach_m", True, True),
            ("min_rim_m", False, True),
            ("max_rim_m", True, True),
            ("min_rib_m", False, False),
            ("min_tip_gap_m", False, False),
        ):
            value = getattr(self, name)
            if value is None and optional:
                continue
            require_finite(name, value, f"{name} (a length in metres)", "m")
            if positive and value <= 0:
                raise InvalidDesign(name, f"{name} must be positive, got {_quote(value)}")
            if not positive and value < 0:
                raise InvalidDesign(name, f"{name} must not be negative, got {_quote(value)}")
        if self.max_rim_m is not None and self.max_rim_m < self.min_rim_m:
            raise InvalidDesign(
                "max_rim_m",
                f"max_rim_m = {_quote(self.max_rim_m)} is below min_rim_m = {_quote(self.min_rim_m)}")
        require_count("min_ribs", self.min_ribs, "min_ribs (2 is the I frame)", 2, MAX_RIB_CAP)
        require_count("max_ribs", self.max_ribs, f"max_ribs (at most the cap of {MAX_RIB_CAP} ribs)", 2,
                      MAX_RIB_CAP)
        if self.max_ribs < self.min_ribs:
            raise InvalidDesign(
                "max_ribs", f"max_ribs = {self.max_ribs} is below min_ribs = {self.min_ribs}")
        try:
            object.__setattr__(self, "extents", ExtentsModel(self.extents))
        except ValueError:
            raise InvalidDesign("extents", f"extents must be one of {', '.join(map(repr, ExtentsModel))}, "
                                           f"got {self.extents!r}") from None

    def to_record(self) -> dict:
        """Plain-data record (SI, unit in the keys; ``None`` = no limit)."""
        record = asdict(self)
        for key, value in record.items():
            if key.endswith("_m") and value is not None:
                record[key] = float(value)
        record["min_ribs"], record["max_ribs"] = int(self.min_ribs), int(self.max_ribs)
        record["extents"] = self.extents.value
        return record


@dataclass(frozen=True)
class FrameCandidate:
    """The best frame for one rib count, or why there is none.

    Lengths in metres, area in square metres.  ``width_m``, ``reach_m`` and
    ``tip_gap_m`` are measured on the frame (``FrameDesign``).
    ``active_constraints`` names the rows of :func:`constraint_rows` that hold
    with equality at the optimum; ``method`` is ``"qp"`` or ``"endpoints"``.
    """

    n_ribs: int
    feasible: bool
    rim_m: float | None = None
    rib_m: float | None = None
    area_m2: float | None = None
    width_m: float | None = None
    reach_m: float | None = None
    tip_gap_m: float | None = None
    active_constraints: tuple[str, ...] = ()
    reason: str | None = None
    method: str = ""

    def design(self, section_diameter_m: float = 0.002) -> FrameDesign:
        """The frame as a :class:`FrameDesign`.

        The centre-line length is recovered as ``n (a + b)``.  Raises
        ``InfeasibleDesign`` for an infeasible candidate, and ``InvalidDesign``
        (from ``FrameDesign``) if the rim is shorter than the section.
        """
        if not self.feasible:
            raise InfeasibleDesign(
                f"no frame with n = {self.n_ribs} ribs meets the limits: {self.reason}")
        return FrameDesign(
            n_ribs=self.n_ribs,
            rim_m=self.rim_m,
            frame_length_m=self.n_ribs * (self.rib_m + self.rim_m),
            section_diameter_m=section_diameter_m,
        )

    def to_record(self) -> dict:
        """Plain-data record; an infeasible candidate keeps only its reason."""
        if not self.feasible:
            return {"n_ribs": int(self.n_ribs), "feasible": False, "reason": self.reason}
        return {
            "n_ribs": int(self.n_ribs),
            "feasible": True,
            "rim_m": float(self.rim_m),
            "rib_m": float(self.rib_m),
            "area_m2": float(self.area_m2),
            "width_m": float(self.width_m),
            "reach_m": float(self.reach_m),
            "tip_gap_m": float(self.tip_gap_m),
            "active_constraints": list(self.active_constraints),
            "method": self.method,
        }


@dataclass(frozen=True)
class FrameOptimisation:
    """Result of :func:`optimise_frames`: one candidate per rib count, increasing."""

    limits: FrameLimits
    candidates: tuple[FrameCandidate, ...]

    @property
    def best(self) -> FrameCandidate:
        """The feasible candidate of largest area (the fewer ribs on a tie).

        Raises
        ------
        InfeasibleDesign
            No rib count is feasible; the message names, per run of rib
            counts, the two limits that conflict.
        """
        feasible = [c for c in self.candidates if c.feasible]
        if not feasible:
            raise InfeasibleDesign(self._infeasible_summary())
        return max(feasible, key=lambda c: c.area_m2)

    def _infeasible_summary(self) -> str:
        runs: list[list] = []  # [first n, last n, conflict text]
        for cand in self.candidates:
            text = _conflict_text(cand.n_ribs, self.limits)
            if runs and runs[-1][2] == text and runs[-1][1] == cand.n_ribs - 1:
                runs[-1][1] = cand.n_ribs
            else:
                runs.append([cand.n_ribs, cand.n_ribs, text])
        parts = [
            (f"n = {first}" if first == last else f"n = {first}..{last}") + f": {text}"
            for first, last, text in runs
        ]
        lim = self.limits
        return (f"no rib count in {lim.min_ribs}..{lim.max_ribs} meets the frame limits "
                f"(l = {_mm(lim.frame_length_m)}): " + "; ".join(parts)
                + " (each candidate's reason gives the bounds)")

    def to_record(self) -> dict:
        """``{"limits": ..., "candidates": [...], "best": ... or None}``, plain data."""
        feasible = any(c.feasible for c in self.candidates)
        return {
            "limits": self.limits.to_record(),
            "candidates": [c.to_record() for c in self.candidates],
            "best": self.best.to_record() if feasible else None,
        }


# --------------------------------------------------------------------------- rows


def area_coefficients(n_ribs: int, frame_length_m: float) -> tuple[float, float, float]:
    """Coefficients of the hull area as a quadratic in the rim length.

    ``A(b) = q2 b^2 + q1 b + q0`` for ``a = l/n - b``, derived from
    ``frame.hull_area_closed_form`` in the module docstring.

    Returns
    -------
    q2 : float, dimensionless
    q1 : float, metres
    q0 : float, square metres
    """
    n, l = _rib_count(n_ribs), float(frame_length_m)
    s2 = math.sin(math.pi / n) ** 2
    t = math.sin(2 * math.pi / n)
    return n * (0.375 * t - s2), l * (s2 - t), 0.5 * t * l * l / n


def constraint_rows(n_ribs: int, limits: FrameLimits) -> list[tuple[str, float, float]]:
    """Every limit on a frame of ``n_ribs`` ribs as a linear row in the rim length.

    Parameters
    ----------
    n_ribs : int
        Rib count, at least 2.
    limits : FrameLimits

    Returns
    -------
    list of (name, g, h)
        Row ``g * b <= h``, ``g`` dimensionless, ``h`` metres.  Names are
        ``"min_rim"``, ``"max_rim"``, ``"min_rib"``, ``"min_tip_gap"``,
        ``"max_width"`` and ``"max_reach"``; the polygon model gives one width
        and one reach row per hull vertex (all with the same name).  Rows that
        hold for every ``0 <= b <= l/n`` are dropped.
    """
    n = _rib_count(n_ribs)
    l = float(limits.frame_length_m)
    base = l / n                       # L = a + b
    margin = TOL.strict_margin_m
    rows: list[tuple[str, float, float]] = []

    # b >= min_rim  ->  -b <= -min_rim
    rows.append(("min_rim", -1.0, -limits.min_rim_m))
    if limits.max_rim_m is not None:
        rows.append(("max_rim", 1.0, limits.max_rim_m))
    # a = L - b >= max(min_rib, margin): the rib is strictly positive.
    rows.append(("min_rib", 1.0, base - max(limits.min_rib_m, margin)))
    # d = 2 sin(pi/n) (L - b) - cos(pi/n) b > min_tip_gap
    sn, cn = math.sin(math.pi / n), math.cos(math.pi / n)
    rows.append(("min_tip_gap", 2 * sn + cn, 2 * sn * base - limits.min_tip_gap_m - margin))

    if limits.extents is ExtentsModel.SPEC:
        phi = math.pi - 2 * math.pi / n
        sin_phi, cos_phi = math.sin(phi), math.cos(phi)
        if limits.max_width_m is not None:
            # w = 2 sin(phi) (L - b) + cos(phi) b <= W
            rows.append(("max_width", cos_phi - 2 * sin_phi,
                         limits.max_width_m - 2 * sin_phi * base))
        if limits.max_reach_m is not None:
            # a + h = (1 + cos(phi)) (L - b) + 0.5 sin(phi) b <= R
            rows.append(("max_reach", 0.5 * sin_phi - (1 + cos_phi),
                         limits.max_reach_m - (1 + cos_phi) * base))
    else:
        c0, c1 = rim_vertex_coefficients(n, l)
        if limits.max_width_m is not None:
            # width = 2 max_i y_i (mirror symmetry): 2 (c0y + b c1y) <= W for every vertex.
            for c0y, c1y in zip(c0[:, 1], c1[:, 1]):
                rows.append(("max_width", 2 * float(c1y), limits.max_width_m - 2 * float(c0y)))
        if limits.max_reach_m is not None:
            # reach = a - min_j x_j (max x = a while d >= 0): (L - b) - (c0x + b c1x) <= R.
            for c0x, c1x in zip(c0[:, 0], c1[:, 0]):
                rows.append(("max_reach", -1.0 - float(c1x), limits.max_reach_m - base + float(c0x)))

    kept: list[tuple[str, float, float]] = []
    seen: set[tuple[str, float, float]] = set()
    for name, g, h in rows:
        if 0.0 <= h and g * base <= h:
            continue                   # holds on the whole range 0 <= b <= L
        key = (name, round(g, ROW_TOL.decimals), round(h / l, ROW_TOL.decimals))
        if key in seen:
            continue
        seen.add(key)
        kept.append((name, g, h))
    return kept


def rim_interval(n_ribs: int, limits: FrameLimits) -> tuple[float, float] | None:
    """The rim lengths ``(lowest, highest)`` in metres that every limit allows
    a frame of ``n_ribs`` ribs, or ``None`` when none does.

    Every rim in the interval is a frame the limits accept (the rows of
    :func:`constraint_rows` are linear in the rim), so a search over frames
    may take any point of it; the largest-area frame is one of them.
    """
    interval = _interval(constraint_rows(n_ribs, limits))
    if interval.empty:
        return None
    return float(interval.lo), float(interval.hi)


def _describe(name: str, limits: FrameLimits) -> str:
    """The limit behind a row, in words, with its value."""
    if name == "min_rim":
        return f"rim >= {_mm(limits.min_rim_m)}"
    if name == "max_rim":
        return f"rim <= {_mm(limits.max_rim_m)}"
    if name == "min_rib":
        return f"rib >= {_mm(limits.min_rib_m)}" if limits.min_rib_m > 0 else "rib > 0"
    if name == "min_tip_gap":
        return f"tip gap > {_mm(limits.min_tip_gap_m)}" if limits.min_tip_gap_m > 0 else "tip gap > 0"
    if name == "max_width":
        return f"width <= {_mm(limits.max_width_m)}"
    if name == "max_reach":
        return f"reach <= {_mm(limits.max_reach_m)}"
    return name


def _is_strict(name: str, limits: FrameLimits) -> bool:
    return name == "min_tip_gap" or (name == "min_rib" and limits.min_rib_m == 0)


@dataclass(frozen=True)
class _Interval:
    """The set of rim lengths the rows allow, ``lo <= b <= hi`` (metres)."""

    lo: float
    lo_row: str
    lo_h: float                        # the bounding rows' right-hand sides, metres
    hi: float
    hi_row: str
    hi_h: float
    impossible: tuple[str, ...]        # rows with g = 0 and h < 0

    @property
    def empty(self) -> bool:
        return bool(self.impossible) or self.lo > self.hi


def _interval(rows: list[tuple[str, float, float]]) -> _Interval:
    lo, lo_row, lo_h, hi, hi_row, hi_h = -math.inf, "", 0.0, math.inf, "", 0.0
    impossible = []
    for name, g, h in rows:
        if g < 0 and h / g > lo:
            lo, lo_row, lo_h = h / g, name, h
        elif g > 0 and h / g < hi:
            hi, hi_row, hi_h = h / g, name, h
        elif g == 0 and h < 0:
            impossible.append(name)
    return _Interval(lo, lo_row, lo_h, hi, hi_row, hi_h, tuple(dict.fromkeys(impossible)))


def _reason(interval: _Interval, limits: FrameLimits) -> str:
    if interval.impossible:
        return "; ".join(f"{_describe(name, limits)} cannot be met by any rim length"
                         for name in interval.impossible)
    strict = "<" if _is_strict(interval.hi_row, limits) else "<="
    if interval.lo_row == interval.hi_row:   # two vertices of one extent limit
        return (f"{_describe(interval.lo_row, limits)} needs both b >= {_mm(interval.lo)} "
                f"and b {strict} {_mm(interval.hi)}")
    return (f"{_describe(interval.lo_row, limits)} needs b >= {_mm(interval.lo)} but "
            f"{_describe(interval.hi_row, limits)} needs b {strict} {_mm(interval.hi)}")


def _conflict_text(n_ribs: int, limits: FrameLimits) -> str:
    interval = _interval(constraint_rows(n_ribs, limits))
    if interval.impossible:
        return ", ".join(_describe(name, limits) for name in interval.impossible) + " cannot be met"
    if interval.empty and interval.lo_row == interval.hi_row:
        return f"{_describe(interval.lo_row, limits)} cannot be met"
    lower, upper = _describe(interval.lo_row, limits), _describe(interval.hi_row, limits)
    if interval.empty:
        return f"{lower} conflicts with {upper}"
    return f"{lower} and {upper} leave less rim than the solver resolves"


# --------------------------------------------------------------------------- solver


@functools.lru_cache(maxsize=None)
def _program(kind: str, m: int) -> RimProgram:
    """The compiled program of ``kind`` for ``m`` rows, made once per process."""
    return RimProgram(kind, m)


def _solve_scaled(kind: str, rows, frame_length_m: float,
                  **objective: float) -> tuple[str, float | None]:
    """Run ``kind`` on the rows scaled to O(1), ``(g/|g|) x <= h / (l |g|)``.

    Returns cvxpy's status and the rim ``b = l x`` in metres (``None`` unless optimal).
    """
    g = np.array([r[1] for r in rows], float)
    h = np.array([r[2] for r in rows], float)
    scale = np.where(np.abs(g) > ROW_TOL.zero_coefficient, np.abs(g), 1.0)
    m = 8 * math.ceil(len(rows) / 8)   # a handful of compiled sizes serve every n
    status, x = _program(kind, m).solve(g / scale, h / (frame_length_m * scale), **objective)
    if status == cp.OPTIMAL and x is not None:
        return status, x * frame_length_m
    return status, None


def _row_tolerance(h: float) -> float:
    return TOL.active_rel * abs(h) + TOL.length_m


def _polish(b: float, interval: _Interval, snap_m: float, stationary: float | None) -> float:
    """Clip a solver's rim into the rows' interval and snap it onto the exact point it found.

    The solver's ``b`` is good to its tolerance only; within ``snap_m`` of an
    end of the interval, or of the stationary point ``-q1 / (2 q2)`` of a
    concave area, it is replaced by that point.  (At an interior optimum the
    area is flat, so the snap cannot lose area; at an end it puts the rim
    exactly on the bound it touches.)
    """
    b = min(max(b, interval.lo), interval.hi)
    targets = [interval.lo, interval.hi]
    if stationary is not None and interval.lo < stationary < interval.hi:
        targets.append(stationary)
    nearest = min(targets, key=lambda t: abs(t - b))
    return nearest if abs(nearest - b) <= snap_m else b


def _candidate(n: int, b: float, limits: FrameLimits, rows, method: str) -> FrameCandidate:
    frame = FrameDesign(n_ribs=n, rim_m=b, frame_length_m=limits.frame_length_m,
                        section_diameter_m=limits.min_rim_m)
    active = tuple(dict.fromkeys(
        name for name, g, h in rows if h - g * b <= _row_tolerance(h)))
    return FrameCandidate(
        n_ribs=n,
        feasible=True,
        rim_m=float(b),
        rib_m=float(frame.rib_m),
        area_m2=float(hull_area_closed_form(n, frame.rib_m, b)),
        width_m=frame.width_m,
        reach_m=frame.reach_m,
        tip_gap_m=float(frame.tip_gap_m),
        active_constraints=active,
        method=method,
    )


def _optimise_one(n: int, limits: FrameLimits) -> FrameCandidate:
    l = limits.frame_length_m
    rows = constraint_rows(n, limits)
    interval = _interval(rows)
    q2, q1, q0 = area_coefficients(n, l)
    snap_m = SOLVER_REL_TOL * l

    if q2 < 0:
        method, stationary = "qp", -q1 / (2 * q2)
        # A(l x) / l^2 = q2 x^2 + (q1 / l) x + q0 / l^2; the constant does not move the optimum.
        runs = [_solve_scaled("qp", rows, l, p2=q2, p1=q1 / l)]
    else:
        method, stationary = "endpoints", None
        runs = [_solve_scaled("lp", rows, l, sense=1.0),     # lowest b
                _solve_scaled("lp", rows, l, sense=-1.0)]    # highest b
    statuses = [status for status, _ in runs]

    def infeasible(reason: str) -> FrameCandidate:
        return FrameCandidate(n_ribs=n, feasible=False, reason=reason, method=method)

    if interval.empty:
        # The rows contradict each other in exact arithmetic.  Whatever the
        # solver made of it (near-empty sets can end "optimal" within its
        # tolerance, or break it down), there is no frame.
        return infeasible(_reason(interval, limits))
    if any(status in (cp.INFEASIBLE, cp.INFEASIBLE_INACCURATE) for status in statuses):
        if interval.hi - interval.lo <= snap_m:
            return infeasible(_reason(interval, limits) + (
                f"; that leaves only {_mm(interval.hi - interval.lo)} of rim, "
                f"below the solver's resolution {_mm(snap_m)}"))
        raise AerotailError(
            f"cvxpy reported n = {n} infeasible ({statuses}) although the limits allow "
            f"{_mm(interval.lo)} <= b <= {_mm(interval.hi)}")
    if any(status != cp.OPTIMAL for status in statuses):
        raise AerotailError(
            f"cvxpy {method!r} solve for n = {n} ended with status {statuses} "
            f"(solver {solver_name()}, {len(rows)} rows)")

    ends = [_polish(b, interval, snap_m, stationary) for _, b in runs]
    area = [q2 * b * b + q1 * b + q0 for b in ends]
    best = ends[int(np.argmax(area))]  # the first (shorter rim) on a tie
    return _candidate(n, best, limits, rows, method)


def optimise_frames(limits: FrameLimits) -> FrameOptimisation:
    """Largest-area T frame for every rib count the limits allow.

    Parameters
    ----------
    limits : FrameLimits

    Returns
    -------
    FrameOptimisation
        One :class:`FrameCandidate` per ``n`` in ``min_ribs..max_ribs``;
        ``.best`` is the largest feasible one.

    Raises
    ------
    AerotailError
        A solver ended with a status other than optimal or infeasible.
    """
    candidates = tuple(_optimise_one(n, limits) for n in range(limits.min_ribs, limits.max_ribs + 1))
    return FrameOptimisation(limits=limits, candidates=candidates)
