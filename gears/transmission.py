"""Transmission functions of a gear pair: ``Gr(theta)`` over a driving-angle interval.

The transmission function of a pair is

    Gr(theta) = d phi / d theta = r1 / r2,     r1 + r2 = A,

the driven gear's angular speed over the driving gear's (frame convention:
:mod:`gears.pitch`).  It is created by :func:`linear_ratio`,
:func:`table_ratio` or :func:`gears.expression.expression_ratio`;
:func:`gears.pitch.pitch_pair` samples it into the two pitch curves.

A pair is *closed* (periodic) when the driving gear can turn round and round:
the function covers one full turn, starts and ends with the same ratio, and
the driven gear then turns by ``2 pi / m`` for a whole number ``m`` (it closes
after ``m`` driving turns).  Every other pair is *open*: it works over a
sector and the rest of each gear is hub; its driven gear may turn at most one
full turn, or its pitch curve would overlap itself.  Every ratio is held to
:data:`~gears.limits.RATIO_RANGE`.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np
from scipy.interpolate import CubicSpline, PchipInterpolator

from gears.limits import MAX_TURN_RAD, RATIO_RANGE
from geomtools.errors import InvalidDesign
from geomtools.validate import require_finite, require_positive

__all__ = [
    "RATIO_RANGE",
    "RATIO_TOL",
    "RATIO_WHY",
    "TWO_PI",
    "RatioProfile",
    "RatioTolerances",
    "TransmissionFunction",
    "check_open_driven_turn",
    "check_ratio_range",
    "closes",
    "cumulative_trapezoid",
    "driving_turn",
    "integrate_on_fine_grid",
    "linear_ratio",
    "table_ratio",
]

TWO_PI = 2.0 * math.pi


@dataclass(frozen=True)
class RatioTolerances:
    """How closely a transmission function's angles and ratios are compared."""

    #: Two driving angles closer than this are the same angle, rad: a turn of
    #: ``2 pi`` plus rounding is still one turn, and a table spanning ``2 pi``
    #: within it covers a full turn.
    angle_rad: float = 1e-9
    #: Relative agreement of two ratios (the end ratios of a closed pair),
    #: unitless; far above rounding, far below any designed change of ratio.
    ratio_rel: float = 1e-9
    #: A driven turn ``2 pi / m`` may miss a whole ``m`` by this much arc,
    #: rad (``|m - round(m)|`` times the driven turn): integrating a table
    #: or an expression leaves an error far above :attr:`angle_rad`.
    closure_rad: float = 1e-6
    #: Fine grid, points per radian, on which a function without an exact
    #: antiderivative is checked and integrated (1/rad): the trapezoid error
    #: of the driven angle is then far below a micro-radian.
    check_points_per_rad: int = 4000


RATIO_TOL = RatioTolerances()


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
    driven_angle_fn: Callable[[np.ndarray], np.ndarray] | None = None

    def ratio(self, theta) -> np.ndarray:
        """``Gr(theta)``, same shape as ``theta``."""
        theta = np.asarray(theta, float)
        return np.broadcast_to(np.asarray(self.ratio_fn(theta), float), theta.shape).copy()

    def driven_angle(self, theta) -> np.ndarray:
        """``phi(theta)``, rad, exact when known, else on a fine trapezoid grid."""
        theta = np.asarray(theta, float)
        if self.driven_angle_fn is not None:
            return np.asarray(self.driven_angle_fn(theta), float)
        return integrate_on_fine_grid(self.ratio, self.domain[0], theta)

    @property
    def turn_rad(self) -> float:
        """Length of the driving-angle interval, rad."""
        return self.domain[1] - self.domain[0]



def cumulative_trapezoid(y, x, initial: float | None = None) -> np.ndarray:
    """Running trapezoid integral of samples ``y`` (n,) at ``x`` (n,).

    The same sums, in the same order, as :func:`scipy.integrate.cumulative_trapezoid`
    on 1D samples, whose module costs this path a second of import.  With
    ``initial`` 0 the result starts with it (n values), else it has n - 1.
    """
    y = np.asarray(y, float)
    x = np.asarray(x, float)
    if y.ndim != 1 or x.shape != y.shape:
        raise ValueError(f"y and x must be 1D of one shape, got {y.shape} and {x.shape}")
    if initial not in (None, 0.0):
        raise ValueError(f"initial must be None or 0, got {initial!r}")
    res = np.cumsum(np.diff(x) * (y[1:] + y[:-1]) / 2.0)
    if initial is None:
        return res
    return np.concatenate((np.zeros(1), res))


def integrate_on_fine_grid(ratio, start: float, theta: np.ndarray) -> np.ndarray:
    """``integral_start^theta ratio`` for sorted ``theta`` (trapezoid, refined grid).

    Each interval between samples is split into enough pieces to reach
    ``RATIO_TOL.check_points_per_rad``.
    """
    flat = np.concatenate([[start], theta.ravel()])
    widest = float(np.max(np.diff(flat))) if flat.size > 1 else 0.0
    refine = max(1, int(math.ceil(widest * RATIO_TOL.check_points_per_rad)))
    steps = np.linspace(0.0, 1.0, refine + 1)[:-1]
    fine = np.concatenate([(flat[:-1, None] + np.diff(flat)[:, None] * steps).ravel(), flat[-1:]])
    integral = cumulative_trapezoid(ratio(fine), fine, initial=0.0)
    return integral[::refine][1:].reshape(theta.shape)


def driving_turn(turn_rad) -> float:
    """A driving turn in (0, 2 pi], or InvalidDesign on ``turn_rad``."""
    turn = require_finite("turn_rad", turn_rad, "driving turn turn_rad")
    if not 0.0 < turn <= MAX_TURN_RAD + RATIO_TOL.angle_rad:
        raise InvalidDesign(
            "turn_rad",
            f"driving turn turn_rad = {turn:g} rad ({math.degrees(turn):.4g} deg) must be in "
            f"(0, 2 pi]: beyond one turn the driving pitch curve overlaps itself")
    return min(turn, MAX_TURN_RAD)


def closes(ratio_start: float, ratio_end: float, turn: float, driven_turn: float) -> bool:
    """True when the pair is periodic (module notes): one full driving turn,
    equal end ratios, driven turn ``2 pi / m`` for a whole ``m``."""
    if abs(turn - TWO_PI) > RATIO_TOL.angle_rad:
        return False
    if abs(ratio_end - ratio_start) > RATIO_TOL.ratio_rel * max(abs(ratio_start), 1.0):
        return False
    if driven_turn <= 0.0:
        return False
    m = TWO_PI / driven_turn
    return round(m) >= 1 and abs(m - round(m)) * driven_turn < RATIO_TOL.closure_rad


#: Why ratios are held to :data:`RATIO_RANGE`, for the messages.
RATIO_WHY = (f"a pitch point dividing the line of centres more unevenly than "
              f"1 : {RATIO_RANGE[1]:g} leaves one gear no radius to carry teeth")


def check_ratio_range(field: str, theta: np.ndarray, ratio: np.ndarray, what: str) -> None:
    """Every ratio within :data:`RATIO_RANGE`, or InvalidDesign on ``field`` quoting the first outside."""
    low, high = RATIO_RANGE
    outside = (ratio < low) | (ratio > high)
    if np.any(outside):
        j = int(np.argmax(outside))
        raise InvalidDesign(
            field,
            f"{what}: Gr = {ratio[j]:.4g} at theta = {theta[j]:.6g} rad "
            f"({math.degrees(theta[j]):.5g} deg) is outside the range {low:g} to {high:g} "
            f"({RATIO_WHY})")


def check_open_driven_turn(field: str, driven_turn: float, what: str) -> None:
    """An open pair's driven gear may turn at most one full turn."""
    if driven_turn > TWO_PI + RATIO_TOL.angle_rad:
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
    g0 = require_positive("g0", g0, "ratio g0")
    if not RATIO_RANGE[0] <= g0 <= RATIO_RANGE[1]:
        raise InvalidDesign("g0", f"ratio g0 = {g0:g} is outside the range {RATIO_RANGE[0]:g} to "
                                  f"{RATIO_RANGE[1]:g} ({RATIO_WHY})")
    slope = require_finite("slope_per_rad", slope_per_rad, "slope slope_per_rad")
    turn = driving_turn(turn_rad)
    end_ratio = g0 - slope * turn
    if end_ratio <= 0.0:
        zero = g0 / slope
        raise InvalidDesign(
            "slope_per_rad",
            f"Gr = {g0:g} - {slope:g} theta reaches zero at theta = g0 / R = {zero:.6g} rad "
            f"({math.degrees(zero):.5g} deg), inside the driving turn of {turn:.6g} rad "
            f"({math.degrees(turn):.5g} deg): the gears would jam; lower the slope or "
            f"raise g0 (G0 = (Theta + rho) R with a margin rho > 0)")
    check_ratio_range("slope_per_rad", np.array([turn]), np.array([end_ratio]),
                      f"Gr = {g0:g} - {slope:g} theta at the end of the turn")
    driven_turn = g0 * turn - 0.5 * slope * turn**2
    closed = slope == 0.0 and closes(g0, end_ratio, turn, driven_turn)
    if not closed:
        check_open_driven_turn("slope_per_rad", driven_turn,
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
    check_ratio_range("ratio", theta, values, "ratio table")
    span = float(theta[-1] - theta[0])
    if span > TWO_PI + RATIO_TOL.angle_rad:
        raise InvalidDesign(
            "theta_rad",
            f"the table spans theta = {theta[0]:g} to {theta[-1]:g} rad, {span:.6g} rad "
            f"({math.degrees(span):.5g} deg), more than one turn: beyond one turn the driving "
            f"pitch curve overlaps itself")

    closed = False
    if abs(span - TWO_PI) <= RATIO_TOL.angle_rad and values.size >= 3:
        periodic = values.copy()
        periodic[-1] = periodic[0]
        spline = CubicSpline(theta, periodic, bc_type="periodic")
        driven_turn = float(spline.integrate(theta[0], theta[-1]))
        closed = closes(values[0], values[-1], span, driven_turn)
        if closed:
            fine = np.linspace(theta[0], theta[-1], int(span * RATIO_TOL.check_points_per_rad))
            low = spline(fine)
            if np.min(low) <= 0.0:
                j = int(np.argmin(low))
                raise InvalidDesign(
                    "ratio", f"the periodic spline through the table dips to Gr = {low[j]:.3g} "
                             f"at theta = {fine[j]:.4g} rad; add rows there")
            check_ratio_range("ratio", fine, low, "the periodic spline through the ratio table")
            interpolant = spline
    if not closed:
        interpolant = PchipInterpolator(theta, values)
        driven_turn = float(interpolant.integrate(theta[0], theta[-1]))
        check_open_driven_turn("ratio", driven_turn,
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
