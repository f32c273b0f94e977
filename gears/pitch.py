"""Pitch curves of a non-circular gear pair from its transmission function.

Frame convention
----------------
The driving gear turns about the origin, the driven gear about ``(A, 0)``
where ``A`` is the centre distance.  At ``theta = 0`` the pitch point lies on
the line of centres.  The driving gear turns counter-clockwise by ``theta``,
the driven gear clockwise by ``phi(theta)``.  The transmission function is

    Gr(theta) = d phi / d theta = r1 / r2,     r1 + r2 = A,

so ``r1 = A Gr / (1 + Gr)`` and ``r2 = A / (1 + Gr)``: the pitch point divides
the line of centres in the ratio of the angular speeds, and the two curves
roll on each other without slipping.

A transmission function is created by :func:`linear_ratio`,
:func:`table_ratio` or :func:`expression_ratio`; :func:`pitch_pair` samples it
into a :class:`PitchPair`, which measures both curves (points, arc length,
curvature, the working range).  :func:`elliptical_pair` gives the classic
closed pair of two ellipses turning about their foci.

A pair is *closed* (periodic) when the driving gear can turn round and round:
the function covers one full turn, starts and ends with the same ratio, and
the driven gear then turns by ``2 pi / m`` for a whole number ``m`` (it closes
after ``m`` driving turns).  Every other pair is *open*: it works over a
sector and the rest of each gear is hub; its driven gear may turn at most one
full turn, or its pitch curve would overlap itself.
"""

from __future__ import annotations

import ast
import math
import numbers
import os
from pathlib import Path
from dataclasses import dataclass
from typing import Callable, Optional, Protocol, runtime_checkable

import numpy as np
from scipy.integrate import cumulative_trapezoid
from scipy.interpolate import CubicSpline, PchipInterpolator

from gears.limits import CENTRE_DISTANCE_RANGE_M, MAX_TABLE_BYTES, RATIO_RANGE
from geomtools.errors import InvalidDesign

__all__ = [
    "CENTRE_DISTANCE_RANGE_M",
    "MAX_TABLE_BYTES",
    "PITCH_TOL",
    "RATIO_RANGE",
    "PitchPair",
    "PitchTolerances",
    "RatioProfile",
    "TransmissionFunction",
    "elliptical_pair",
    "expression_ratio",
    "linear_ratio",
    "pitch_pair",
    "read_ratio_table",
    "table_ratio",
    "write_pitch_csv",
]

TWO_PI = 2.0 * math.pi


@dataclass(frozen=True)
class PitchTolerances:
    """Every numeric tolerance of this module, in one place."""

    #: Two angles closer than this are the same angle, rad.
    angle_rad: float = 1e-9
    #: Relative agreement of two ratios, or of ``r1 + r2`` with ``A``.
    ratio_rel: float = 1e-9
    #: A curvature above ``-curvature_rel / A`` counts as convex (a circle
    #: or a straight stretch must not be reported concave by rounding).
    curvature_rel: float = 1e-9
    #: Fine grid, points per radian, on which a function without an exact
    #: antiderivative is checked and integrated.
    check_points_per_rad: int = 4000
    #: Longest expression text accepted by :func:`expression_ratio`.
    expression_chars: int = 2000


PITCH_TOL = PitchTolerances()


# --------------------------------------------------------------------------
# Transmission functions
# --------------------------------------------------------------------------

@runtime_checkable
class TransmissionFunction(Protocol):
    """What :func:`pitch_pair` needs of a transmission function.

    Attributes
    ----------
    domain : (float, float), rad
        Driving-angle interval ``(theta_start, theta_end)``.
    closed : bool
        True for a periodic pair (see the module notes).
    """

    domain: tuple[float, float]
    closed: bool

    def ratio(self, theta: np.ndarray) -> np.ndarray:
        """``Gr(theta) = d phi / d theta``, same shape as ``theta``."""


@dataclass(frozen=True, eq=False)
class RatioProfile:
    """A transmission function ``Gr(theta)`` over a driving-angle interval.

    Parameters
    ----------
    ratio_fn : callable
        ``(n,) rad -> (n,)`` ratio ``d phi / d theta``.
    domain : (float, float), rad
        ``(theta_start, theta_end)``.
    closed : bool
        True for a periodic pair.
    description : str
        Human-readable origin ("linear: Gr = 1.96 - 0.306 theta").
    driven_angle_fn : callable or None
        Exact ``phi(theta) = integral_{theta_start}^{theta} Gr``, when known;
        :func:`pitch_pair` integrates numerically otherwise.
    """

    ratio_fn: Callable[[np.ndarray], np.ndarray]
    domain: tuple[float, float]
    closed: bool
    description: str = ""
    driven_angle_fn: Optional[Callable[[np.ndarray], np.ndarray]] = None

    def ratio(self, theta) -> np.ndarray:
        """``Gr(theta)``, same shape as ``theta``."""
        theta = np.asarray(theta, float)
        return np.broadcast_to(np.asarray(self.ratio_fn(theta), float), theta.shape).copy()

    def driven_angle(self, theta) -> np.ndarray:
        """``phi(theta)``, rad, exact when known, else on a fine trapezoid grid."""
        theta = np.asarray(theta, float)
        if self.driven_angle_fn is not None:
            return np.asarray(self.driven_angle_fn(theta), float)
        return _integrate_on_fine_grid(self.ratio, self.domain[0], theta)

    @property
    def turn_rad(self) -> float:
        """Length of the driving-angle interval, rad."""
        return self.domain[1] - self.domain[0]


def _integrate_on_fine_grid(ratio, start: float, theta: np.ndarray) -> np.ndarray:
    """``integral_start^theta ratio`` for sorted ``theta`` (trapezoid, refined grid).

    Each interval between samples is split into enough pieces to reach
    ``PITCH_TOL.check_points_per_rad``.
    """
    flat = np.concatenate([[start], theta.ravel()])
    widest = float(np.max(np.diff(flat))) if flat.size > 1 else 0.0
    refine = max(1, int(math.ceil(widest * PITCH_TOL.check_points_per_rad)))
    steps = np.linspace(0.0, 1.0, refine + 1)[:-1]
    fine = np.concatenate([(flat[:-1, None] + np.diff(flat)[:, None] * steps).ravel(), flat[-1:]])
    integral = cumulative_trapezoid(ratio(fine), fine, initial=0.0)
    return integral[::refine][1:].reshape(theta.shape)


def _finite(field: str, value, what: str) -> float:
    if isinstance(value, bool) or not isinstance(value, numbers.Real) or not math.isfinite(value):
        raise InvalidDesign(field, f"{what} must be a finite number, got {value!r}")
    return float(value)


def _turn(turn_rad) -> float:
    """A driving turn in (0, 2 pi], or InvalidDesign on ``turn_rad``."""
    turn = _finite("turn_rad", turn_rad, "driving turn turn_rad")
    if not 0.0 < turn <= TWO_PI + PITCH_TOL.angle_rad:
        raise InvalidDesign(
            "turn_rad",
            f"driving turn turn_rad = {turn:g} rad ({math.degrees(turn):.4g} deg) must be in "
            f"(0, 2 pi]: beyond one turn the driving pitch curve overlaps itself")
    return min(turn, TWO_PI)


def _closes(ratio_start: float, ratio_end: float, turn: float, driven_turn: float) -> bool:
    """True when the pair is periodic (module notes): one full driving turn,
    equal end ratios, driven turn ``2 pi / m`` for a whole ``m``."""
    if abs(turn - TWO_PI) > PITCH_TOL.angle_rad:
        return False
    if abs(ratio_end - ratio_start) > PITCH_TOL.ratio_rel * max(abs(ratio_start), 1.0):
        return False
    if driven_turn <= 0.0:
        return False
    m = TWO_PI / driven_turn
    return round(m) >= 1 and abs(m - round(m)) * driven_turn < 1e3 * PITCH_TOL.angle_rad


#: Why ratios are held to :data:`RATIO_RANGE`, for the messages.
_RATIO_WHY = (f"a pitch point dividing the line of centres more unevenly than "
              f"1 : {RATIO_RANGE[1]:g} leaves one gear no radius to carry teeth")


def _check_ratio_range(field: str, theta: np.ndarray, ratio: np.ndarray, what: str) -> None:
    """Every ratio within :data:`RATIO_RANGE`, or InvalidDesign on ``field`` quoting the first outside."""
    low, high = RATIO_RANGE
    outside = (ratio < low) | (ratio > high)
    if np.any(outside):
        j = int(np.argmax(outside))
        raise InvalidDesign(
            field,
            f"{what}: Gr = {ratio[j]:.4g} at theta = {theta[j]:.6g} rad "
            f"({math.degrees(theta[j]):.5g} deg) is outside the range {low:g} to {high:g} "
            f"({_RATIO_WHY})")


def _check_open_driven_turn(field: str, driven_turn: float, what: str) -> None:
    """An open pair's driven gear may turn at most one full turn."""
    if driven_turn > TWO_PI + PITCH_TOL.angle_rad:
        raise InvalidDesign(
            field,
            f"{what}: the driven gear turns phi(Theta) = {driven_turn:.6g} rad "
            f"({math.degrees(driven_turn):.6g} deg) over the driving turn, more than 360 deg; "
            f"an open pair's driven pitch curve would overlap itself")


def linear_ratio(g0, slope_per_rad, turn_rad=TWO_PI) -> RatioProfile:
    """Linear transmission function ``Gr(theta) = g0 - R theta`` (spec section 2).

    Parameters
    ----------
    g0 : float
        Ratio at ``theta = 0`` (published 1.96).
    slope_per_rad : float, 1/rad
        Slope ``R`` (published 0.306 per radian); positive means a falling
        ratio.
    turn_rad : float, rad
        Driving turn ``Theta`` in ``(0, 2 pi]``.

    Returns
    -------
    RatioProfile
        Open over ``[0, Theta]``, unless ``R = 0`` and the constant ratio
        closes (``1 / g0`` a whole number over a full turn).

    Raises
    ------
    InvalidDesign
        ``g0`` not > 0 or outside :data:`RATIO_RANGE`; ``slope_per_rad``
        making the ratio reach zero inside the turn (the angle is quoted),
        leave :data:`RATIO_RANGE` at its end, or the driven gear turn more
        than 360 deg; ``turn_rad`` outside ``(0, 2 pi]``.

    Notes
    -----
    The driven angle has the exact antiderivative
    ``phi(theta) = g0 theta - R theta^2 / 2``.
    """
    g0 = _finite("g0", g0, "ratio g0")
    if g0 <= 0.0:
        raise InvalidDesign("g0", f"ratio g0 must be positive, got {g0:g}")
    if not RATIO_RANGE[0] <= g0 <= RATIO_RANGE[1]:
        raise InvalidDesign("g0", f"ratio g0 = {g0:g} is outside the range {RATIO_RANGE[0]:g} to "
                                  f"{RATIO_RANGE[1]:g} ({_RATIO_WHY})")
    slope = _finite("slope_per_rad", slope_per_rad, "slope slope_per_rad")
    turn = _turn(turn_rad)
    end_ratio = g0 - slope * turn
    if end_ratio <= 0.0:
        zero = g0 / slope
        raise InvalidDesign(
            "slope_per_rad",
            f"Gr = {g0:g} - {slope:g} theta reaches zero at theta = g0 / R = {zero:.6g} rad "
            f"({math.degrees(zero):.5g} deg), inside the driving turn of {turn:.6g} rad "
            f"({math.degrees(turn):.5g} deg): the gears would jam; lower the slope or "
            f"raise g0 (G0 = (Theta + rho) R with a margin rho > 0)")
    _check_ratio_range("slope_per_rad", np.array([turn]), np.array([end_ratio]),
                       f"Gr = {g0:g} - {slope:g} theta at the end of the turn")
    driven_turn = g0 * turn - 0.5 * slope * turn**2
    closed = slope == 0.0 and _closes(g0, end_ratio, turn, driven_turn)
    if not closed:
        _check_open_driven_turn("slope_per_rad", driven_turn,
                                f"Gr = {g0:g} - {slope:g} theta over {turn:.6g} rad")
    return RatioProfile(
        ratio_fn=lambda theta: g0 - slope * theta,
        domain=(0.0, turn),
        closed=closed,
        description=f"linear: Gr = {g0:g} - {slope:g} theta, theta in [0, {turn:.6g}] rad",
        driven_angle_fn=lambda theta: g0 * theta - 0.5 * slope * theta**2,
    )


def table_ratio(theta_rad, ratio) -> RatioProfile:
    """Transmission function interpolated from a table.

    Parameters
    ----------
    theta_rad : (n,) float, rad
        Strictly increasing driving angles, ``n >= 2``, spanning at most one
        turn.
    ratio : (n,) float
        Positive ratios ``Gr`` at those angles.

    Returns
    -------
    RatioProfile
        Shape-preserving PCHIP interpolation (it keeps positive data
        positive and does not overshoot).  The pair is closed when the table
        spans exactly ``2 pi`` with equal end ratios and a driven turn of
        ``2 pi / m``; a closed table is then interpolated by a periodic cubic
        spline, so the pitch curves join smoothly at the seam.

    Raises
    ------
    InvalidDesign
        ``theta_rad`` not (n,) strictly increasing or spanning over a turn;
        ``ratio`` of the wrong shape, not finite, not positive or outside
        :data:`RATIO_RANGE` (the first bad row is quoted); an open pair whose
        driven gear would turn more than 360 deg.
    """
    theta = np.asarray(theta_rad, float)
    values = np.asarray(ratio, float)
    if theta.ndim != 1 or theta.size < 2:
        raise InvalidDesign("theta_rad", f"theta_rad must be an (n,) array with n >= 2, "
                                         f"got shape {theta.shape}")
    if values.shape != theta.shape:
        raise InvalidDesign("ratio", f"ratio must have the shape of theta_rad {theta.shape}, "
                                     f"got {values.shape}")
    if not np.all(np.isfinite(theta)):
        raise InvalidDesign("theta_rad", "theta_rad must be finite")
    steps = np.diff(theta)
    if np.any(steps <= 0.0):
        i = int(np.argmax(steps <= 0.0))
        raise InvalidDesign("theta_rad", f"theta_rad must be strictly increasing: row {i + 1} "
                                         f"({theta[i + 1]:g} rad) follows {theta[i]:g} rad")
    bad = ~np.isfinite(values) | (values <= 0.0)
    if np.any(bad):
        i = int(np.argmax(bad))
        raise InvalidDesign("ratio", f"ratios must be finite and positive: row {i} has "
                                     f"Gr = {values[i]:g} at theta = {theta[i]:g} rad")
    _check_ratio_range("ratio", theta, values, "ratio table")
    span = float(theta[-1] - theta[0])
    if span > TWO_PI + PITCH_TOL.angle_rad:
        raise InvalidDesign(
            "theta_rad",
            f"the table spans theta = {theta[0]:g} to {theta[-1]:g} rad, {span:.6g} rad "
            f"({math.degrees(span):.5g} deg), more than one turn: beyond one turn the driving "
            f"pitch curve overlaps itself")

    closed = False
    if abs(span - TWO_PI) <= PITCH_TOL.angle_rad and values.size >= 3:
        periodic = values.copy()
        periodic[-1] = periodic[0]
        spline = CubicSpline(theta, periodic, bc_type="periodic")
        driven_turn = float(spline.integrate(theta[0], theta[-1]))
        closed = _closes(values[0], values[-1], span, driven_turn)
        if closed:
            fine = np.linspace(theta[0], theta[-1], int(span * PITCH_TOL.check_points_per_rad))
            low = spline(fine)
            if np.min(low) <= 0.0:
                j = int(np.argmin(low))
                raise InvalidDesign(
                    "ratio", f"the periodic spline through the table dips to Gr = {low[j]:.3g} "
                             f"at theta = {fine[j]:.4g} rad; add rows there")
            _check_ratio_range("ratio", fine, low, "the periodic spline through the ratio table")
            interpolant = spline
    if not closed:
        interpolant = PchipInterpolator(theta, values)
        driven_turn = float(interpolant.integrate(theta[0], theta[-1]))
        _check_open_driven_turn("ratio", driven_turn,
                                f"ratio table over [{theta[0]:g}, {theta[-1]:g}] rad")
    antiderivative = interpolant.antiderivative()
    start = float(theta[0])
    return RatioProfile(
        ratio_fn=interpolant,
        domain=(start, float(theta[-1])),
        closed=closed,
        description=f"table: {theta.size} rows over [{start:g}, {theta[-1]:g}] rad",
        driven_angle_fn=lambda t: antiderivative(t) - antiderivative(start),
    )


# Expression parsing: the text becomes an `ast` tree, every node is checked
# against a whitelist, and the tree is evaluated by walking it.  Nothing is
# ever handed to eval/exec/compile, so attribute access, subscripts, lambdas,
# comprehensions and calls to anything but the functions below are refused.
_FUNCTIONS = {
    "sin": np.sin, "cos": np.cos, "tan": np.tan,
    "arcsin": np.arcsin, "arccos": np.arccos, "arctan": np.arctan,
    "asin": np.arcsin, "acos": np.arccos, "atan": np.arctan,
    "sinh": np.sinh, "cosh": np.cosh, "tanh": np.tanh,
    "exp": np.exp, "log": np.log, "log10": np.log10, "sqrt": np.sqrt, "abs": np.abs,
}
_CONSTANTS = {"pi": math.pi, "e": math.e}
_BINARY = {
    ast.Add: np.add, ast.Sub: np.subtract, ast.Mult: np.multiply,
    ast.Div: np.true_divide, ast.Pow: np.power,
}
_UNARY = {ast.USub: np.negative, ast.UAdd: np.positive}


def _refuse(text: str, node: ast.AST, why: str) -> InvalidDesign:
    piece = ast.get_source_segment(text, node) or type(node).__name__
    return InvalidDesign("expression", f"expression {text!r}: {why}: {piece!r}; allowed are "
                                       f"numbers, theta, pi, e, + - * / **, unary -, and "
                                       f"calls to {', '.join(sorted(_FUNCTIONS))}")


def _compile_expression(text: str, node: ast.AST) -> Callable[[np.ndarray], np.ndarray]:
    """A function of theta evaluating the checked tree ``node``."""
    if isinstance(node, ast.Expression):
        return _compile_expression(text, node.body)
    if isinstance(node, ast.Constant):
        if isinstance(node.value, bool) or not isinstance(node.value, (int, float)):
            raise _refuse(text, node, "only real numbers are allowed as constants")
        value = float(node.value)  # float arithmetic: 9**9**9 overflows, never hangs
        return lambda theta: value
    if isinstance(node, ast.Name):
        if node.id == "theta":
            return lambda theta: theta
        if node.id in _CONSTANTS:
            value = _CONSTANTS[node.id]
            return lambda theta: value
        raise _refuse(text, node, "unknown name")
    if isinstance(node, ast.BinOp) and type(node.op) in _BINARY:
        op = _BINARY[type(node.op)]
        left = _compile_expression(text, node.left)
        right = _compile_expression(text, node.right)
        return lambda theta: op(left(theta), right(theta))
    if isinstance(node, ast.UnaryOp) and type(node.op) in _UNARY:
        op = _UNARY[type(node.op)]
        operand = _compile_expression(text, node.operand)
        return lambda theta: op(operand(theta))
    if isinstance(node, ast.Call):
        if not isinstance(node.func, ast.Name) or node.func.id not in _FUNCTIONS:
            raise _refuse(text, node, "only whitelisted functions may be called")
        if node.keywords or len(node.args) != 1:
            raise _refuse(text, node, "functions take exactly one positional argument")
        fn = _FUNCTIONS[node.func.id]
        arg = _compile_expression(text, node.args[0])
        return lambda theta: fn(arg(theta))
    raise _refuse(text, node, "not allowed")


def expression_ratio(text: str, turn_rad=TWO_PI) -> RatioProfile:
    """Transmission function written as an expression in ``theta``.

    Parameters
    ----------
    text : str
        For example ``"1.96 - 0.306*theta"`` or ``"1 + 0.2*sin(theta)"``.
        Allowed: numbers, the name ``theta``, the constants ``pi`` and ``e``,
        ``+ - * / **``, unary ``-`` and ``+``, and one-argument calls to
        ``sin cos tan arcsin arccos arctan sinh cosh tanh exp log log10 sqrt
        abs``.  The text is parsed with :mod:`ast` and evaluated by walking
        the checked tree; it is never executed as code.
    turn_rad : float, rad
        Driving turn ``Theta`` in ``(0, 2 pi]``; the domain is ``[0, Theta]``.

    Returns
    -------
    RatioProfile
        Closed when it covers a full turn with equal end ratios and the
        driven gear turns ``2 pi / m``; open otherwise.  The driven angle is
        integrated on a fine trapezoid grid.

    Raises
    ------
    InvalidDesign
        On ``expression`` for text that is not a valid expression, uses
        anything outside the whitelist, or gives a ratio that is not finite
        and positive on the whole turn or leaves :data:`RATIO_RANGE` (the
        angle is quoted), or an open pair whose driven gear turns more than
        360 deg; on ``turn_rad``.
    """
    if not isinstance(text, str):
        raise InvalidDesign("expression", f"expression must be a string, got {text!r}")
    if len(text) > PITCH_TOL.expression_chars:
        raise InvalidDesign("expression", f"expression is {len(text)} characters long, more "
                                          f"than {PITCH_TOL.expression_chars}")
    try:
        tree = ast.parse(text.strip(), mode="eval")
    except SyntaxError as exc:
        raise InvalidDesign("expression", f"expression {text!r} does not parse: {exc.msg} "
                                          f"at column {exc.offset}") from None
    evaluate = _compile_expression(text.strip(), tree)
    turn = _turn(turn_rad)

    def ratio_fn(theta):
        with np.errstate(all="ignore"):
            return np.asarray(evaluate(np.asarray(theta, float)), float)

    fine = np.linspace(0.0, turn, max(int(turn * PITCH_TOL.check_points_per_rad), 2) + 1)
    values = np.broadcast_to(ratio_fn(fine), fine.shape)
    bad = ~np.isfinite(values) | (values <= 0.0)
    if np.any(bad):
        j = int(np.argmax(bad))
        raise InvalidDesign(
            "expression",
            f"Gr = {text} must be finite and positive on [0, {turn:.6g}] rad; it is "
            f"{values[j]:.6g} at theta = {fine[j]:.6g} rad ({math.degrees(fine[j]):.5g} deg)")
    _check_ratio_range("expression", fine, values, f"Gr = {text}")
    driven_turn = float(cumulative_trapezoid(values, fine)[-1])
    profile = RatioProfile(ratio_fn=ratio_fn, domain=(0.0, turn), closed=False,
                           description=f"expression: Gr = {text}, theta in [0, {turn:.6g}] rad")
    closed = _closes(float(values[0]), float(values[-1]), turn, driven_turn)
    if not closed:
        _check_open_driven_turn("expression", driven_turn, f"Gr = {text} over {turn:.6g} rad")
        return profile
    return RatioProfile(ratio_fn=ratio_fn, domain=(0.0, turn), closed=True,
                        description=profile.description)


# --------------------------------------------------------------------------
# The sampled pair
# --------------------------------------------------------------------------

def _readonly(name: str, value, shape=None) -> np.ndarray:
    array = np.array(value, float)
    if array.ndim != 1 or (shape is not None and array.shape != shape):
        expected = f"{shape}" if shape is not None else "(n,)"
        raise ValueError(f"{name} must be a {expected} float array, got shape {array.shape}")
    array.setflags(write=False)
    return array


@dataclass(frozen=True, eq=False)
class PitchPair:
    """Sampled pitch curves of a gear pair (frame convention: module notes).

    Parameters
    ----------
    theta : (n,) float, rad
        Strictly increasing driving-angle samples, ``n >= 4``.
    r1 : (n,) float, m
        Driving pitch radius at ``theta``.
    r2 : (n,) float, m
        Driven pitch radius, ``A - r1``.
    phi : (n,) float, rad
        Driven angle (clockwise) at ``theta``.
    centre_distance_m : float, m
        Centre distance ``A``.
    closed : bool
        True for a periodic pair; its samples then run over one full turn
        including both ends.

    Raises
    ------
    ValueError
        For arrays of the wrong shape or a theta that is not increasing.
    InvalidDesign
        For ``A <= 0``, a radius that is not positive or ``r1 + r2 != A``.

    Notes
    -----
    Derivatives of ``r1`` come from a cubic spline through the samples
    (periodic for a closed pair); ``r2' = -r1'`` and ``phi' = r1 / r2``.
    """

    theta: np.ndarray
    r1: np.ndarray
    r2: np.ndarray
    phi: np.ndarray
    centre_distance_m: float
    closed: bool = False

    def __post_init__(self) -> None:
        theta = _readonly("theta", self.theta)
        if theta.size < 4:
            raise ValueError(f"theta must hold at least 4 samples, got {theta.size}")
        if not np.all(np.isfinite(theta)) or np.any(np.diff(theta) <= 0.0):
            raise ValueError("theta must be finite and strictly increasing")
        for name in ("r1", "r2", "phi"):
            object.__setattr__(self, name, _readonly(name, getattr(self, name), theta.shape))
        object.__setattr__(self, "theta", theta)
        a = _centre_distance(self.centre_distance_m)
        object.__setattr__(self, "centre_distance_m", a)
        object.__setattr__(self, "closed", bool(self.closed))
        for name in ("r1", "r2"):
            r = getattr(self, name)
            if not np.all(np.isfinite(r) & (r > 0.0)):
                j = int(np.argmax(~(np.isfinite(r) & (r > 0.0))))
                raise InvalidDesign(name, f"pitch radius {name} must be positive, got "
                                          f"{r[j]:g} m at theta = {theta[j]:g} rad")
        gap = np.abs(self.r1 + self.r2 - a)
        if np.max(gap) > PITCH_TOL.ratio_rel * a:
            j = int(np.argmax(gap))
            raise InvalidDesign("r2", f"r1 + r2 must equal the centre distance {a:g} m, got "
                                      f"{self.r1[j] + self.r2[j]:.12g} m at theta = "
                                      f"{theta[j]:g} rad")

    # -- shape ------------------------------------------------------------
    @property
    def ratio(self) -> np.ndarray:
        """``(n,)`` transmission ratio ``Gr = r1 / r2 = d phi / d theta``."""
        return self.r1 / self.r2

    def driving_curve(self) -> np.ndarray:
        """``(n, 2)`` m, driving pitch curve in its own frame, posed at ``theta = 0``.

        The pitch point of driving angle ``theta`` is the material point that
        the counter-clockwise turn by ``theta`` brings onto the line of
        centres, so it sits at polar angle ``-theta`` and radius ``r1``.
        """
        return np.column_stack([self.r1 * np.cos(-self.theta), self.r1 * np.sin(-self.theta)])

    def driven_curve(self) -> np.ndarray:
        """``(n, 2)`` m, driven pitch curve about the driven centre, posed at ``theta = 0``.

        The line of centres points from the driven centre towards the origin
        (polar angle ``pi``); the clockwise turn by ``phi`` brings the
        material point at polar angle ``pi + phi`` and radius ``r2`` there.
        """
        angle = math.pi + self.phi
        return np.column_stack([self.r2 * np.cos(angle), self.r2 * np.sin(angle)])

    # -- derivatives --------------------------------------------------------
    def _r1_derivatives(self) -> tuple[np.ndarray, np.ndarray]:
        """``(dr1/dtheta, d2r1/dtheta2)`` at the samples, from a cubic spline."""
        if self.closed:
            values = self.r1.copy()
            values[-1] = values[0]
            spline = CubicSpline(self.theta, values, bc_type="periodic")
        else:
            spline = CubicSpline(self.theta, self.r1)
        return spline(self.theta, 1), spline(self.theta, 2)

    def _speed(self) -> np.ndarray:
        # Driving: |d/dtheta (r1 e(-theta))|^2 = r1'^2 + r1^2.  Driven: with
        # r2' = -r1' and phi' = r1 / r2, r2'^2 + r2^2 phi'^2 = r1'^2 + r1^2:
        # both pitch points move at the same speed, which is rolling without
        # slip, so the two arc lengths agree sample by sample.
        d1, _ = self._r1_derivatives()
        return np.hypot(d1, self.r1)

    def arc_length_driving(self) -> np.ndarray:
        """``(n,)`` m, cumulative arc length of the driving curve from ``theta[0]``."""
        return cumulative_trapezoid(self._speed(), self.theta, initial=0.0)

    def arc_length_driven(self) -> np.ndarray:
        """``(n,)`` m, cumulative arc length of the driven curve from ``theta[0]``."""
        d1, _ = self._r1_derivatives()
        speed = np.hypot(-d1, self.r2 * self.ratio)
        return cumulative_trapezoid(speed, self.theta, initial=0.0)

    @staticmethod
    def _polar_curvature(r, dr, ddr, dpsi, ddpsi) -> np.ndarray:
        # Point r(t) e(psi(t)): velocity r' e_r + r psi' e_psi, acceleration
        # (r'' - r psi'^2) e_r + (2 r' psi' + r psi'') e_psi.  Their cross
        # product over |v|^3 is the curvature for the direction of travel;
        # multiplying by sign(psi') refers it to the counter-clockwise sense
        # about the gear centre, so a convex curve (a circle: 1/r) is positive.
        cross = 2.0 * dr**2 * dpsi + r * dr * ddpsi - r * ddr * dpsi + r**2 * dpsi**3
        speed = np.hypot(dr, r * dpsi)
        return np.sign(dpsi) * cross / speed**3

    def curvature_driving(self) -> np.ndarray:
        """``(n,)`` 1/m, signed curvature of the driving curve, positive where convex."""
        d1, dd1 = self._r1_derivatives()
        ones = np.ones_like(self.r1)
        return self._polar_curvature(self.r1, d1, dd1, -ones, 0.0 * ones)

    def curvature_driven(self) -> np.ndarray:
        """``(n,)`` 1/m, signed curvature of the driven curve, positive where convex."""
        d1, dd1 = self._r1_derivatives()
        # psi = pi + phi, psi' = Gr = r1 / r2, psi'' = (r1' r2 - r1 r2') / r2^2
        # = A r1' / r2^2 since r2' = -r1'.
        dpsi = self.ratio
        ddpsi = self.centre_distance_m * d1 / self.r2**2
        return self._polar_curvature(self.r2, -d1, -dd1, dpsi, ddpsi)

    @property
    def convex_driving(self) -> np.ndarray:
        """``(n,)`` bool, driving curve convex (a rack can cut it) at the sample."""
        return self.curvature_driving() * self.centre_distance_m > -PITCH_TOL.curvature_rel

    @property
    def convex_driven(self) -> np.ndarray:
        """``(n,)`` bool, driven curve convex at the sample."""
        return self.curvature_driven() * self.centre_distance_m > -PITCH_TOL.curvature_rel

    def working_range(self, min_radius_m: float = 0.0) -> tuple[float, float]:
        """Longest driving-angle interval where the pair can carry teeth.

        Both pitch radii exceed ``min_radius_m`` and both curves are convex at
        every sample of the interval.

        Parameters
        ----------
        min_radius_m : float, m
            Smallest pitch radius accepted (room for teeth and a hub).

        Returns
        -------
        (start, end) : (float, float), rad
            Driving angles of the first and last good sample of the longest
            run.  For a closed pair a run across the seam is joined, and
            ``end`` then exceeds ``theta[-1]`` by the turn.

        Raises
        ------
        InvalidDesign
            On ``min_radius_m`` if it is negative or no sample qualifies.
        """
        limit = _finite("min_radius_m", min_radius_m, "minimum radius min_radius_m")
        if limit < 0.0:
            raise InvalidDesign("min_radius_m", f"min_radius_m must be >= 0, got {limit:g} m")
        good = (self.r1 > limit) & (self.r2 > limit) & self.convex_driving & self.convex_driven
        if not np.any(good):
            raise InvalidDesign(
                "min_radius_m",
                f"no driving angle has both radii above {limit:g} m and both curves convex "
                f"(r1 in [{self.r1.min():g}, {self.r1.max():g}] m, r2 in "
                f"[{self.r2.min():g}, {self.r2.max():g}] m)")
        if np.all(good):
            return float(self.theta[0]), float(self.theta[-1])
        edges = np.diff(np.concatenate([[0], good.astype(int), [0]]))
        starts = np.flatnonzero(edges == 1)
        ends = np.flatnonzero(edges == -1) - 1
        spans = [(self.theta[e] - self.theta[s], s, e, 0.0) for s, e in zip(starts, ends)]
        if self.closed and good[0] and good[-1] and len(starts) > 1:
            turn = self.theta[-1] - self.theta[0]
            s, e = starts[-1], ends[0]
            spans.append((self.theta[-1] - self.theta[s] + self.theta[e] - self.theta[0], s, e,
                          turn))
        _, s, e, shift = max(spans, key=lambda item: item[0])
        return float(self.theta[s]), float(self.theta[e] + shift)

    def to_record(self) -> dict:
        """Scalars of the pair as a plain record (the samples go to CSV)."""
        return {
            "centre_distance_m": self.centre_distance_m,
            "closed": self.closed,
            "theta_start_rad": float(self.theta[0]),
            "theta_end_rad": float(self.theta[-1]),
            "driven_turn_rad": float(self.phi[-1] - self.phi[0]),
            "samples": int(self.theta.size),
        }


def _centre_distance(value) -> float:
    a = _finite("centre_distance_m", value, "centre distance centre_distance_m")
    if a <= 0.0:
        raise InvalidDesign("centre_distance_m",
                            f"centre distance centre_distance_m must be positive, got {a:g} m")
    low, high = CENTRE_DISTANCE_RANGE_M
    if not low <= a <= high:
        shown = f"{a * 1e3:.6g} mm" if a < 1.0 else f"{a:.6g} m"
        raise InvalidDesign("centre_distance_m",
                            f"centre distance {shown} is outside the range "
                            f"{low * 1e3:g} mm to {high:g} m")
    return a


def pitch_pair(func: TransmissionFunction, centre_distance_m, samples: int = 2000) -> PitchPair:
    """Sample a transmission function into the two pitch curves.

    Parameters
    ----------
    func : TransmissionFunction
        ``Gr(theta)`` and its domain.
    centre_distance_m : float, m
        Centre distance ``A`` (published 3 cm).
    samples : int
        Number of equally spaced driving angles, both ends included.

    Returns
    -------
    PitchPair
        ``r1 = A Gr / (1 + Gr)``, ``r2 = A - r1``, ``phi`` the integral of
        ``Gr`` from the domain's start (exact when ``func`` has
        ``driven_angle``; otherwise trapezoid on a fine grid).

    Raises
    ------
    InvalidDesign
        ``centre_distance_m`` not in :data:`CENTRE_DISTANCE_RANGE_M`;
        ``samples`` not a whole number >= 4; a ratio that is not positive,
        or outside :data:`RATIO_RANGE`, at a sample.
    """
    a = _centre_distance(centre_distance_m)
    if isinstance(samples, bool) or not isinstance(samples, numbers.Integral) or samples < 4:
        raise InvalidDesign("samples", f"samples must be a whole number >= 4, got {samples!r}")
    start, end = (float(x) for x in func.domain)
    theta = np.linspace(start, end, int(samples))
    gr = np.asarray(func.ratio(theta), float)
    if not np.all(np.isfinite(gr) & (gr > 0.0)):
        j = int(np.argmax(~(np.isfinite(gr) & (gr > 0.0))))
        raise InvalidDesign("ratio", f"Gr must be positive, got {gr[j]:g} at theta = "
                                     f"{theta[j]:g} rad")
    _check_ratio_range("ratio", theta, gr, "transmission function")
    if hasattr(func, "driven_angle"):
        phi = np.asarray(func.driven_angle(theta), float)
    else:
        phi = _integrate_on_fine_grid(func.ratio, start, theta)
    r1 = a * gr / (1.0 + gr)
    return PitchPair(theta=theta, r1=r1, r2=a - r1, phi=phi, centre_distance_m=a,
                     closed=bool(func.closed))


def elliptical_pair(eccentricity, centre_distance_m, samples: int = 2000) -> PitchPair:
    """Two identical ellipses turning about a focus each: the classic closed pair.

    Parameters
    ----------
    eccentricity : float
        ``e`` in ``[0, 1)``; 0 gives two equal circles.
    centre_distance_m : float, m
        ``A``, equal to the major axis ``2 a``.
    samples : int
        Driving angles over one full turn, both ends included.

    Returns
    -------
    PitchPair
        Closed, ``phi(2 pi) = 2 pi``, ratio between ``(1 - e) / (1 + e)``
        (at ``theta = pi``) and ``(1 + e) / (1 - e)`` (at ``theta = 0``).

    Raises
    ------
    InvalidDesign
        ``eccentricity`` outside ``[0, 1)`` or so large that the ratio
        ``(1 + e) / (1 - e)`` leaves :data:`RATIO_RANGE` (``e`` over
        0.9802), ``centre_distance_m`` not in :data:`CENTRE_DISTANCE_RANGE_M`.

    Notes
    -----
    Sign convention: ``r1(theta) = a (1 - e^2) / (1 - e cos theta)``, so at
    ``theta = 0`` the driving ellipse meets the line of centres with its far
    vertex (``r1 = a (1 + e)``) and the driven one with its near vertex
    (``r2 = a (1 - e)``).  For an ellipse the distances of a point to its
    two foci add to ``2 a = A``, so ``r2 = A - r1`` is the distance to the
    driving ellipse's other focus, and
    ``r2 = a (1 + e^2 - 2 e cos theta) / (1 - e cos theta)``.  The ratio
    ``r1 / r2 = (1 - e^2) / (1 + e^2 - 2 e cos theta)`` (a Poisson kernel)
    has the antiderivative
    ``phi = 2 arctan(((1 + e) / (1 - e)) tan(theta / 2))``, continued across
    ``theta = pi`` by adding ``2 pi`` per half turn.  With it ``r2`` becomes
    ``a (1 - e^2) / (1 + e cos phi)``: the driven curve is the same ellipse,
    seen from a focus, so the pair closes after one turn.
    """
    e = _finite("eccentricity", eccentricity, "eccentricity")
    if not 0.0 <= e < 1.0:
        raise InvalidDesign("eccentricity", f"eccentricity must be in [0, 1), got {e:g}")
    low, high = RATIO_RANGE
    if (1.0 + e) / (1.0 - e) > high or (1.0 - e) / (1.0 + e) < low:
        raise InvalidDesign(
            "eccentricity",
            f"ellipses of eccentricity {e:g} turn with ratios from (1 - e) / (1 + e) = "
            f"{(1.0 - e) / (1.0 + e):.4g} to (1 + e) / (1 - e) = {(1.0 + e) / (1.0 - e):.4g}, "
            f"outside the range {low:g} to {high:g} ({_RATIO_WHY}); e may be at most "
            f"{(high - 1.0) / (high + 1.0):.4f}")
    a_total = _centre_distance(centre_distance_m)
    semi = a_total / 2.0
    gain = (1.0 + e) / (1.0 - e)

    def ratio_fn(theta):
        return (1.0 - e * e) / (1.0 + e * e - 2.0 * e * np.cos(theta))

    def driven_angle_fn(theta):
        # arctan2 of the half-angle form avoids tan(theta/2) blowing up at
        # theta = pi.  It is continuous for half angles in (-pi, pi]; the
        # whole number k shifts any other half angle into that range, and
        # each shift of the half angle by 2 pi adds 4 pi to phi.
        half = np.asarray(theta, float) / 2.0
        k = np.ceil((half - math.pi) / TWO_PI)
        reduced = half - TWO_PI * k
        return 2.0 * np.arctan2(gain * np.sin(reduced), np.cos(reduced)) + 2.0 * TWO_PI * k

    profile = RatioProfile(ratio_fn=ratio_fn, domain=(0.0, TWO_PI), closed=True,
                           description=f"ellipses: e = {e:g}, A = {a_total:g} m",
                           driven_angle_fn=driven_angle_fn)
    pair = pitch_pair(profile, a_total, samples)
    # The exact driving radius, rather than A Gr / (1 + Gr), to the last bit.
    r1 = semi * (1.0 - e * e) / (1.0 - e * np.cos(pair.theta))
    return PitchPair(theta=pair.theta, r1=r1, r2=a_total - r1, phi=pair.phi,
                     centre_distance_m=a_total, closed=True)


def write_pitch_csv(pair: PitchPair, path) -> str:
    """Write the samples of ``pair`` as plain CSV.

    Columns ``theta_rad,r1_m,r2_m,phi_rad`` after one header line, SI units,
    17 significant digits (a read-back is exact).

    Parameters
    ----------
    pair : PitchPair
    path : str or os.PathLike
        File to write (replaced atomically if present).

    Returns
    -------
    str
        The path written.
    """
    from io import StringIO

    from geomtools.export import atomic_write_text

    table = np.column_stack([pair.theta, pair.r1, pair.r2, pair.phi])
    target = os.fspath(path)
    text = StringIO()
    np.savetxt(text, table, delimiter=",", fmt="%.17g", header="theta_rad,r1_m,r2_m,phi_rad",
               comments="")
    atomic_write_text(Path(target), text.getvalue())
    return target


def read_ratio_table(path) -> tuple[np.ndarray, np.ndarray]:
    """Read a ratio table: CSV with the header ``theta_rad,ratio``.

    Parameters
    ----------
    path : str or os.PathLike
        A regular file of UTF-8 text (a byte-order mark is allowed), at most
        :data:`MAX_TABLE_BYTES` long; blank lines and lines starting with
        ``#`` are skipped.

    Returns
    -------
    theta_rad, ratio : (n,) float arrays

    Raises
    ------
    InvalidDesign
        On ``ratio_table`` for a missing or unreadable file, a folder, a
        device or pipe, a file that is too long or not text, a wrong
        header, a row that is not two finite numbers (``file:line`` is
        quoted), or fewer than two rows; every message names the file.
        The values themselves are checked by :func:`table_ratio`.
    """
    import stat

    target = os.fspath(path)
    try:
        info = os.stat(target)
        if stat.S_ISDIR(info.st_mode):
            raise InvalidDesign("ratio_table", f"ratio table {target} is a folder, not a file")
        if not stat.S_ISREG(info.st_mode):
            raise InvalidDesign("ratio_table", f"ratio table {target} is not a regular file "
                                               f"(a device or a pipe)")
        if info.st_size > MAX_TABLE_BYTES:
            raise InvalidDesign("ratio_table", f"ratio table {target} is {info.st_size:,} bytes "
                                               f"long, more than the {MAX_TABLE_BYTES:,} a table "
                                               f"may hold")
        with open(target, "rb") as handle:
            data = handle.read(MAX_TABLE_BYTES + 1)
    except OSError as exc:
        raise InvalidDesign("ratio_table", f"cannot read ratio table {target}: "
                                           f"{(exc.strerror or str(exc)).lower()}") from None
    if b"\0" in data:
        raise InvalidDesign("ratio_table", f"ratio table {target} is not text (it holds NUL "
                                           f"bytes); expected CSV with the header theta_rad,ratio")
    try:
        lines = data.decode("utf-8-sig").splitlines()
    except UnicodeDecodeError as exc:
        raise InvalidDesign("ratio_table", f"ratio table {target} is not UTF-8 text (byte "
                                           f"{exc.start}); expected CSV with the header "
                                           f"theta_rad,ratio") from None
    rows = [(number, line) for number, line in enumerate(lines, start=1)
            if line.strip() and not line.lstrip().startswith("#")]
    if not rows:
        raise InvalidDesign("ratio_table", f"{target} is empty; expected the header theta_rad,ratio")
    number, header = rows[0]
    names = [part.strip() for part in header.split(",")]
    if names != ["theta_rad", "ratio"]:
        raise InvalidDesign("ratio_table", f"{target}:{number}: header must be theta_rad,ratio, "
                                           f"got {_excerpt(header)}")
    theta, ratio = [], []
    for number, line in rows[1:]:
        parts = [part.strip() for part in line.split(",")]
        try:
            if len(parts) != 2:
                raise ValueError
            t, r = float(parts[0]), float(parts[1])
        except ValueError:
            raise InvalidDesign("ratio_table", f"{target}:{number}: expected two numbers "
                                               f"theta_rad,ratio, got {_excerpt(line)}") from None
        if not (math.isfinite(t) and math.isfinite(r)):
            raise InvalidDesign("ratio_table", f"{target}:{number}: values must be finite, got "
                                               f"{_excerpt(line)}")
        theta.append(t)
        ratio.append(r)
    if len(theta) < 2:
        raise InvalidDesign("ratio_table", f"{target} holds {len(theta)} data rows; at least 2 "
                                           f"are needed")
    return np.array(theta), np.array(ratio)


def _excerpt(line: str, chars: int = 60) -> str:
    """``line`` quoted for a message, cut to ``chars`` characters."""
    text = line.strip()
    return repr(text if len(text) <= chars else text[:chars] + "...")
