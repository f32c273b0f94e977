"""When a run's drag coefficient has settled: the window statistic of the stopping rule.

The rule looks at the last ``window`` values of C_d, one per iteration of the
steady solver (one per time step of the transient one), and asks whether they
show that C_d moves across the window by less than ``tolerance`` of itself.

The statistic
-------------
Number the window's values c_0 ... c_{n-1} and centre their positions,
x_i = i - (n - 1)/2, so that sum x_i = 0 and S_xx = sum x_i^2 = n (n^2 - 1)/12.
The least-squares line c = m + b x through them has m the window mean and
b = sum x_i c_i / S_xx.  With r_i = c_i - m - b x_i the scatter about that line:

- drift D = b n / |m|: the change of C_d the line gives across the n
  iterations of the window, as a fraction of C_d (signed);
- spread S = s / |m| with s^2 = sum r_i^2 / (n - 2): the scatter of C_d about
  its trend, as a fraction of C_d;
- standard error of the drift, were the scatter independent from one
  iteration to the next: SE = n s / (|m| sqrt(S_xx)) = S sqrt(12 n / (n^2 - 1));
- drift bound B = |D| + 2 SE: the largest drift the window is consistent with
  (about 95 % one-sided for normal scatter).

The window has settled when B <= tolerance.  The rule is met when each of
the last h = max(1, round(0.2 n)) windows (ending at the last h values, each
wholly from ``start`` on) has settled: 10 windows in a row for n = 50.

Why a settled run meets it and a drifting one does not
-----------------------------------------------------
A settled run has b near 0, so |D| is of the order of SE and B of about 3 SE,
i.e. 3 S sqrt(12/n): a C_d of 1.166 with an independent scatter of 0.00015
(S = 1.3e-4, the plate's window as the issue reported it) over n = 50 has B
of about 2e-4, a fifth of the default tolerance 1e-3.  A run that drifts has |D| itself above the tolerance:
C_d rising 0.5 % per 30 iterations gives D = 0.83 % over 50.  The SE term
bounds the spread: a run whose scatter could hide a drift of the tolerance's
size fails however flat its fitted line happens to be, so a slow drift buried
in noise (0.08 % per window in a scatter of 0.05 %: B = 0.13 %) fails although
its D alone would pass, and so does a run that oscillates (a stalled unsteady
solution, S of a percent) at any phase of its oscillation; for n = 50 the
spread alone must be below about the tolerance.

Why windows in a row
--------------------
Where C_d turns (an overshoot, or a slow wander), b passes through 0 and one
window can meet the bound by chance; |b| grows again a few iterations on.
Measured on the ``ci`` preset (serial, v1912, tolerance 1e-3), the value it
settled at being the mean over iterations 801 to 1000:

- 2 x 2 cm plate, quarter tunnel (``symmetry auto``): one window met at
  iteration 294 (C_d 1.125, the top of its rise, 1.6 % above 1.1065); ten
  in a row at 543 (1.1075, 0.1 % above);
- hemisphere cup, whole tunnel: one window at 259 (1.412; it then wandered
  to 1.418 and settled at 1.403); ten in a row at 504 (1.400);
- plate, whole tunnel: one window at 601, ten at 610 (1.166, 0.13 % above
  1.1647); with tolerance 1.5e-3 one window at 266 (1.190, 2.2 % above) and
  ten in a row at 275: the hold does not make a loose tolerance safe.

A settled run meets the bound on every window, so the hold costs it h - 1
iterations.

What it does not bound
----------------------
B bounds the drift across one window, not the distance to the converged value:
a run that approaches its limit as exp(-t / tau) with tau longer than the
window still has about (tau / n) D to go (the plates above, tau of about
100 iterations, stopped 0.1 % from where they settled).  A wiggle slower than the window reads as drift (the
run goes on); one much faster than the window is treated as independent
scatter, and a steady run whose C_d keeps oscillating (a stalled unsteady
solution) meets the rule only if its spread is below about the tolerance.
The rule is applied only from ``cd_rule_start`` on, after the flow has set up.

The residuals too
-----------------
A flat C_d does not show that the equations are solved: a run whose
solution wanders between nearby states can hold C_d within the tolerance
while its momentum residuals stall.  The rule is therefore met only when,
besides the windows of C_d, the latest initial residual of every field the
solver solves (each component of U, p, k, epsilon or omega) is at most the
preset's ``residual_ceiling`` (:data:`RESIDUAL_CEILING`, :class:`ResidualLevels`).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

__all__ = ["CONFIDENCE_FACTOR", "HOLD_FRACTION", "MIN_WINDOW", "RESIDUAL_CEILING", "ResidualLevels", "RuleVerdict",
           "Settling", "hold_length", "rule_verdict", "settling", "unmet"]

#: Standard errors of the drift added to it in the drift bound.
CONFIDENCE_FACTOR = 2.0
#: Fewest values a window may hold: a line through two has no scatter to judge it by.
MIN_WINDOW = 3
#: Windows in a row the rule needs, as a fraction of the window length.
HOLD_FRACTION = 0.2
#: Largest latest initial residual of any solved field of a converged run.
#: Measured where the window rule on C_d was met, ``ci`` preset, serial,
#: v1912 (latest initial residuals; the largest over the last window of 50):
#:
#: - 2 x 2 cm plate, quarter tunnel, iteration 543: Ux, Uy 2.3e-5 (4.8e-5),
#:   p 3.9e-6, k and epsilon under 3e-6;
#: - 12 cm cup, quarter tunnel, iteration 425: Ux, Uy 2.8e-5 (1.2e-4), p 5.1e-6;
#: - T-frame tail (``di build --ribs 2 --rim 3.5cm --style 2``, 150 rad/s),
#:   iteration 335: Uy 7.6e-4 (7.6e-4), Ux and Uz 5.5e-4, k 4.1e-4, p 1.9e-4;
#: - the cup's whole tunnel (``symmetry off``), iteration 434, its C_d flat
#:   to the rule (1.405, window std 0.0011) while its momentum stalled:
#:   Ux 5.8e-2 and Uy 5.4e-2 (8.6e-2, 8.8e-2), Uz 7.5e-3, p 6.9e-3,
#:   epsilon 4.3e-3, k 3.8e-3.
#:
#: 3e-3 is four times the tail's largest and under every field of the
#: stalled whole tunnel.  The plate square to the whole tunnel (on two
#: cores) ends at the cap with its C_d settled and Ux 8.7e-3, Uy 6.9e-3
#: (the other fields 1.6e-4 to 5.2e-4): not converged either.
RESIDUAL_CEILING = 3e-3


@dataclass(frozen=True)
class Settling:
    """The stopping rule's statistic on one window of C_d (see the module notes).

    Attributes
    ----------
    window : int
        Values in the window (iterations, or time steps).
    tolerance : float
        Largest drift bound of a settled window, as a fraction of C_d.
    mean_cd : float
        Mean C_d over the window.
    drift : float
        D: the fitted change of C_d across the window over |mean C_d| (signed).
    spread : float
        S: the scatter of C_d about its fitted trend over |mean C_d|.
    drift_bound : float
        B = |D| + 2 SE(D), fraction of C_d.
    """

    window: int
    tolerance: float
    mean_cd: float
    drift: float
    spread: float
    drift_bound: float

    @property
    def settled(self) -> bool:
        """The window's drift bound is within the tolerance."""
        return self.drift_bound <= self.tolerance

    def to_record(self) -> dict:
        """The figures as ``status.json`` keeps them."""
        return {"window": self.window, "tolerance": self.tolerance, "mean_cd": self.mean_cd,
                "drift": self.drift, "spread": self.spread, "drift_bound": self.drift_bound,
                "settled": self.settled}


def settling(cd, window: int, tolerance: float) -> Settling:
    """The stopping rule's statistic on the last ``window`` values of ``cd``.

    Parameters
    ----------
    cd : (n,) float
        C_d per iteration (per time step), oldest first; n >= ``window``.
    window : int
        Values the rule looks at, at least :data:`MIN_WINDOW`.
    tolerance : float
        Largest drift bound of a settled window, as a fraction of C_d
        (1e-3: 0.1 % of C_d across the window).

    Raises
    ------
    ValueError
        When ``cd`` is not a 1-D array of at least ``window`` values, a value
        of the window is not finite, the window mean is 0 (a relative drift
        has no meaning), or ``window`` or ``tolerance`` is out of range.
    """
    values = np.asarray(cd, dtype=float)
    if values.ndim != 1:
        raise ValueError(f"cd must be a (n,) array, got shape {values.shape}")
    if isinstance(window, bool) or not isinstance(window, (int, np.integer)) or window < MIN_WINDOW:
        raise ValueError(f"window must be an integer >= {MIN_WINDOW}, got {window!r}")
    if isinstance(tolerance, bool) or not isinstance(tolerance, (int, float, np.floating)) \
            or not math.isfinite(tolerance) or not tolerance > 0:
        raise ValueError(f"tolerance must be a positive finite number, got {tolerance!r}")
    if len(values) < window:
        raise ValueError(f"a window of {window} needs at least {window} values of C_d, got {len(values)}")
    tail = values[-window:]
    bad = np.flatnonzero(~np.isfinite(tail))
    if len(bad):
        raise ValueError(f"C_d is {tail[bad[0]]} at value {len(values) - window + bad[0] + 1} of {len(values)}: "
                         "no statistic of a diverged run")
    n = int(window)
    mean = float(np.mean(tail))
    if mean == 0.0:
        raise ValueError(f"the mean C_d over the last {n} values is 0: a drift relative to it has no meaning")
    x = np.arange(n) - (n - 1) / 2.0
    sxx = n * (n * n - 1) / 12.0
    slope = float(np.dot(x, tail - mean)) / sxx
    residuals = tail - mean - slope * x
    scatter = math.sqrt(float(np.dot(residuals, residuals)) / (n - 2))
    scale = abs(mean)
    drift = slope * n / scale
    spread = scatter / scale
    standard_error = spread * n / math.sqrt(sxx)
    return Settling(window=n, tolerance=float(tolerance), mean_cd=mean, drift=drift, spread=spread,
                    drift_bound=abs(drift) + CONFIDENCE_FACTOR * standard_error)


def hold_length(window: int) -> int:
    """Windows in a row the rule needs for a window of ``window`` values: max(1, round(0.2 window))."""
    return max(1, round(HOLD_FRACTION * window))


@dataclass(frozen=True)
class RuleVerdict:
    """The stopping rule on a C_d history (see the module notes).

    Attributes
    ----------
    met : bool
        Each of the last ``hold`` windows has settled.
    hold : int
        Windows in a row the rule needs (:func:`hold_length`).
    held : int
        Windows in a row, the latest first, that have settled (at most ``hold``).
    last : Settling
        The statistic on the latest window.
    """

    met: bool
    hold: int
    held: int
    last: Settling

    def to_record(self) -> dict:
        """The latest window's figures with the hold, as ``status.json`` keeps them."""
        return {**self.last.to_record(), "hold": self.hold, "held": self.held, "met": self.met}


def rule_verdict(cd, window: int, tolerance: float, start: int = 0) -> RuleVerdict | None:
    """The stopping rule on a C_d history: the statistic on its last windows.

    Parameters
    ----------
    cd : (n,) float
        C_d per iteration (per time step), oldest first: value ``i`` (from 0)
        is of iteration ``i + 1``.
    window, tolerance
        As :func:`settling`.
    start : int
        The rule looks only at windows wholly after the first ``start`` values.

    Returns
    -------
    RuleVerdict or None
        None while no window lies wholly after ``start``.

    Raises
    ------
    ValueError
        As :func:`settling`, on the windows it looks at; for ``start`` not a
        whole number >= 0.
    """
    values = np.asarray(cd, dtype=float)
    if isinstance(start, bool) or not isinstance(start, (int, np.integer)) or start < 0:
        raise ValueError(f"start must be an integer >= 0, got {start!r}")
    if values.ndim != 1:
        raise ValueError(f"cd must be a (n,) array, got shape {values.shape}")
    if len(values) < start + window:
        return None
    hold = hold_length(window)
    last = settling(values, window, tolerance)
    held = 0
    while held < hold and len(values) - held >= start + window:
        figures = last if held == 0 else settling(values[:len(values) - held], window, tolerance)
        if not figures.settled:
            break
        held += 1
    return RuleVerdict(met=held == hold, hold=hold, held=held, last=last)


@dataclass(frozen=True)
class ResidualLevels:
    """The latest initial residual of every field a solver solves, against a ceiling.

    Attributes
    ----------
    latest : mapping of str to float
        Field (``Ux``, ``p``, ``k``...) to its latest initial residual.
    ceiling : float
        Largest residual the stopping rule accepts (``residual_ceiling``).
    """

    latest: Mapping[str, float] = field(default_factory=dict)
    ceiling: float = RESIDUAL_CEILING

    @property
    def above(self) -> dict[str, float]:
        """The fields over the ceiling (a residual that is not a number counts as over)."""
        return {name: value for name, value in self.latest.items() if not value <= self.ceiling}

    @property
    def under(self) -> bool:
        """Some field is known and every one is at most the ceiling."""
        return bool(self.latest) and not self.above

    @property
    def largest(self) -> tuple[str, float] | None:
        """The field with the largest residual and that residual (None when none is known)."""
        if not self.latest:
            return None
        name = max(self.latest, key=lambda k: self.latest[k] if self.latest[k] == self.latest[k] else math.inf)
        return name, self.latest[name]

    def describe(self) -> str:
        """Why the residuals do not meet the rule, or that they do, as a phrase."""
        if not self.latest:
            return "no initial residuals in the solver log"
        if self.under:
            return f"initial residuals at most {self.ceiling:.1e} (largest {self.largest[0]} {self.largest[1]:.2g})"
        over = ", ".join(f"{name} {value:.2g}" for name, value in self.above.items())
        return f"initial residuals above the ceiling {self.ceiling:.1e}: {over}"

    def to_record(self) -> dict:
        """``residuals`` and ``residual_ceiling`` as ``status.json`` keeps them."""
        return {"residuals": {name: float(value) if math.isfinite(value) else None
                              for name, value in self.latest.items()},
                "residual_ceiling": float(self.ceiling)}


def unmet(verdict: RuleVerdict | None, levels: ResidualLevels, what: str = "C_d", start: int = 0) -> str:
    """What of the rule a run's end did not meet, as a phrase (``C_d not settled: ...``).

    ``verdict`` is the rule on the last windows of ``what`` (None when no
    window lay past ``start``), ``levels`` the residuals there.
    """
    parts = []
    if verdict is None:
        parts.append(f"no window of {what} past iteration {start} to judge")
    elif not verdict.met:
        last = verdict.last
        parts.append(f"{what} not settled ({verdict.held} of {verdict.hold} windows in a row within the "
                     f"tolerance {last.tolerance * 100:.2g} %; the latest drift bound "
                     f"{last.drift_bound * 100:.2g} % of {what} over {last.window} iterations)")
    else:
        parts.append(f"{what} settled")
    if not levels.under:
        parts.append(levels.describe())
    return (" but " if verdict is not None and verdict.met else "; ").join(parts)
