"""Pitch curves of a non-circular gear pair from its transmission function.

Frame convention
----------------
The driving gear turns about the origin, the driven gear about ``(A, 0)``
where ``A`` is the centre distance.  At ``theta = 0`` the pitch point lies on
the line of centres.  The driving gear turns counter-clockwise by ``theta``,
the driven gear clockwise by ``phi(theta)``.  The transmission function
(:mod:`gears.transmission`) is

    Gr(theta) = d phi / d theta = r1 / r2,     r1 + r2 = A,

so ``r1 = A Gr / (1 + Gr)`` and ``r2 = A / (1 + Gr)``: the pitch point divides
the line of centres in the ratio of the angular speeds, and the two curves
roll on each other without slipping.

:func:`pitch_pair` samples a transmission function into a
:class:`PitchPair`, which measures both curves (points, arc length,
curvature, the working range).  :func:`elliptical_pair` gives the classic
closed pair of two ellipses turning about their foci.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass

import numpy as np
from scipy.interpolate import CubicSpline

from gears.limits import CENTRE_DISTANCE_RANGE_M, RATIO_RANGE
from gears.transmission import (
    RATIO_WHY,
    TWO_PI,
    RatioProfile,
    TransmissionFunction,
    check_ratio_range,
    cumulative_trapezoid,
    integrate_on_fine_grid,
)
from geomtools.errors import InvalidDesign
from geomtools.validate import require_finite, require_positive

__all__ = [
    "CENTRE_DISTANCE_RANGE_M",
    "PITCH_TOL",
    "PitchPair",
    "PitchTolerances",
    "elliptical_pair",
    "pitch_pair",
]


@dataclass(frozen=True)
class PitchTolerances:
    """How closely the sampled pitch curves of a pair are held to their geometry."""

    #: Relative agreement of ``r1 + r2`` with the centre distance ``A``,
    #: unitless: far above the rounding of ``A Gr / (1 + Gr)``, far below a
    #: radius error a gear would show.
    sum_rel: float = 1e-9
    #: A curvature above ``-curvature_rel / A`` (1/m) counts as convex: a
    #: circle or a straight stretch must not be reported concave by rounding.
    curvature_rel: float = 1e-9


PITCH_TOL = PitchTolerances()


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
        if np.max(gap) > PITCH_TOL.sum_rel * a:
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
        limit = require_finite("min_radius_m", min_radius_m, "minimum radius min_radius_m")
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
    a = require_positive("centre_distance_m", value, "centre distance centre_distance_m", "m")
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
    check_ratio_range("ratio", theta, gr, "transmission function")
    if hasattr(func, "driven_angle"):
        phi = np.asarray(func.driven_angle(theta), float)
    else:
        phi = integrate_on_fine_grid(func.ratio, start, theta)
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
    e = require_finite("eccentricity", eccentricity, "eccentricity")
    if not 0.0 <= e < 1.0:
        raise InvalidDesign("eccentricity", f"eccentricity must be in [0, 1), got {e:g}")
    low, high = RATIO_RANGE
    if (1.0 + e) / (1.0 - e) > high or (1.0 - e) / (1.0 + e) < low:
        raise InvalidDesign(
            "eccentricity",
            f"ellipses of eccentricity {e:g} turn with ratios from (1 - e) / (1 + e) = "
            f"{(1.0 - e) / (1.0 + e):.4g} to (1 + e) / (1 - e) = {(1.0 + e) / (1.0 - e):.4g}, "
            f"outside the range {low:g} to {high:g} ({RATIO_WHY}); e may be at most "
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
