"""Simulating one stroke of a series-elastic leg (:mod:`gears.stroke`), with and without a CVT.

The hybrid system of a :class:`~gears.stroke.StrokeModel` is integrated
piecewise between its events (leaving the ground, reaching and leaving the
stop, lift-off) with :func:`scipy.integrate.solve_ivp`, or with a fixed-step
RK4 that locates the same events inside a step.

The work of a stroke is bounded.  A stroke is simulated for at most
:attr:`SimulationTolerances.max_steps` steps of the sampling step (and at
most :attr:`SimulationTolerances.max_time_s`), and the adaptive solver may
evaluate the model at most :attr:`SimulationTolerances.evaluations_per_step`
times per step on average.  Before integrating, :func:`simulate_stroke`
refuses a step too small for the stroke's time scale, an actuator that
cannot cover its stroke within the simulated time (a linear motor damped so
much that its no-load speed is a crawl, or an actuator too heavy for its
force), and an actuator whose time scales are too short to resolve in that
many steps.
"""

from __future__ import annotations

import enum
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from gears.limits import MAX_STROKE_STEPS, MIN_STROKE_STEPS
from gears.stroke import VARIANTS, Actuator, LinearGearbox, StrokeModel, StrokeResult, Variant
from geomtools.errors import InfeasibleDesign, InvalidDesign
from geomtools.validate import require_positive

__all__ = [
    "METHODS",
    "SIM_TOL",
    "Method",
    "SimulationTolerances",
    "check_work",
    "simulate_stroke",
    "simulate_variants",
]


class Method(enum.StrEnum):
    """Integrators: adaptive between located events, or fixed-step RK4."""

    EVENTS = "events"
    RK4 = "rk4"


#: The integrators by name.
METHODS: tuple[str, ...] = tuple(m.value for m in Method)


@dataclass(frozen=True)
class SimulationTolerances:
    """What bounds the accuracy and the work of a simulated stroke."""

    #: ``solve_ivp`` relative tolerance, unitless: the published stroke's
    #: take-off speed then agrees with RK4 at 1e-5 s to six digits.
    rtol: float = 1e-10
    #: ``solve_ivp`` absolute tolerance of every state, m and m/s: far below
    #: a micrometre of travel of the smallest stroke.
    atol: float = 1e-12
    #: The body counts as back on the ground this far below 0, m: rounding
    #: at the start of a flight must not land it again.
    landing_m: float = 1e-9
    #: RK4 event location stops when its bracket is this narrow, s: far
    #: below any step a stroke may take.
    event_time_s: float = 1e-13
    #: Hybrid switches a stroke may take; more is chattering (count).
    max_segments: int = 10_000
    #: No lift-off by then and the actuator cannot lift the body, s.
    max_time_s: float = 10.0
    #: Steps of the sampling step a stroke may take (count).
    max_steps: int = MAX_STROKE_STEPS
    #: Fewest steps in the stroke's time scale (count): fewer and the series
    #: would not show the stroke, nor RK4 follow it.
    min_steps: int = MIN_STROKE_STEPS
    #: Model evaluations per step the adaptive solver may spend on average.
    evaluations_per_step: float = 16.0
    #: A stroke may last this many times ``2 sqrt(M / k)`` (unitless).
    stroke_allowance: float = 2.0
    #: An explicit step spans about this many fastest time scales (unitless).
    time_scales_per_step: float = 4.0
    #: RK4 stops stepping this share short of the horizon, unitless, so that
    #: the rounding of the summed steps never adds one more.
    horizon_rel: float = 1e-12


SIM_TOL = SimulationTolerances()


# ---------------------------------------------------------------------------
# The hybrid model: a mode, its right-hand side and its events.


@dataclass(frozen=True)
class _Mode:
    grounded: bool
    at_stop: bool


@dataclass(frozen=True)
class _Event:
    name: str
    function: Callable[[np.ndarray], float]
    direction: int  # +1: rising through zero, -1: falling


class _OverBudget(Exception):
    """The solver spent the stroke's whole budget of model evaluations."""


class _Powertrain:
    """One variant of a :class:`StrokeModel` as a hybrid system in y = (x_u, v_u, x_out, v_out)."""

    def __init__(self, model: StrokeModel, variant: str):
        if variant not in VARIANTS:
            raise InvalidDesign("variant", f"variant {variant!r} is unknown; "
                                           f"expected one of {', '.join(VARIANTS)}")
        self.model = model
        self.variant = Variant(variant)
        self.cvt = self.variant is Variant.CSEA
        #: The massless transmission: the model's CVT, or ``Gr = 1``.
        self.gearbox = model.cvt_gearbox if self.cvt else LinearGearbox(1.0, 0.0, model.stroke_m)
        #: Output travel at which the body leaves, m.
        self.liftoff_m = self.gearbox.output_travel_m
        #: Model evaluations so far, and how many the stroke may take.
        self.evaluations = 0
        self.max_evaluations: int | None = None

    # Kinematics of the massless gearbox ----------------------------------
    def input_and_ratio(self, x_out: float) -> tuple[float, float]:
        """``x_in`` and ``Gr`` at output position ``x_out`` (see :mod:`gears.stroke`)."""
        return self.gearbox.input_and_ratio(x_out)

    def forces(self, y: np.ndarray) -> tuple[float, float, float, float]:
        """``x_in, Gr, F_in, F_out`` at state ``y``."""
        x_in, ratio = self.input_and_ratio(y[2])
        f_in = self.model.spring_rate_N_per_m * (y[0] - x_in)
        return x_in, ratio, f_in, f_in / ratio

    def actuator_force(self, v_u: float) -> float:
        m = self.model
        if m.actuator is Actuator.LINEAR:
            return m.actuator_force_N - m.motor_damping_N_s_per_m * v_u
        return m.actuator_force_N

    def stop_push(self, y: np.ndarray) -> float:
        """Net force on the actuator at rest on the stop (> 0: into the stop)."""
        m = self.model
        return self.actuator_force(0.0) - self.forces(y)[2] - m.actuator_mass_kg * m.g

    def body_acceleration(self, y: np.ndarray) -> float:
        m = self.model
        return self.forces(y)[3] / m.body_mass_kg - m.g

    def rhs(self, mode: _Mode, y: np.ndarray) -> np.ndarray:
        m = self.model
        self.evaluations += 1
        if self.max_evaluations is not None and self.evaluations > self.max_evaluations:
            raise _OverBudget()
        _, _, f_in, f_out = self.forces(y)
        dy = np.zeros(4)
        if not mode.at_stop:
            dy[0] = y[1]
            dy[1] = (self.actuator_force(y[1]) - f_in - m.actuator_mass_kg * m.g) / m.actuator_mass_kg
        if not mode.grounded:
            dy[2] = y[3]
            dy[3] = f_out / m.body_mass_kg - m.g
        return dy

    def events(self, mode: _Mode) -> list[_Event]:
        m = self.model
        weight = m.body_mass_kg * m.g
        out: list[_Event] = []
        if mode.grounded:
            out.append(_Event("leave_ground", lambda y: self.forces(y)[3] - weight, +1))
        else:
            out.append(_Event("liftoff", lambda y: y[2] - self.liftoff_m, +1))
            out.append(_Event("land", lambda y: y[2] + SIM_TOL.landing_m, -1))
            out.append(_Event("peak_body_speed", self.body_acceleration, -1))
        if mode.at_stop:
            out.append(_Event("leave_stop", self.stop_push, -1))
        else:
            out.append(_Event("reach_stop", lambda y: y[0] - m.stroke_m, +1))
        return out

    def switch(self, mode: _Mode, name: str, y: np.ndarray) -> tuple[_Mode, np.ndarray]:
        """The mode and state just after event ``name``."""
        y = np.array(y, dtype=float)
        if name == "leave_ground":
            return _Mode(False, mode.at_stop), y
        if name == "land":
            y[2] = 0.0
            y[3] = 0.0
            return _Mode(True, mode.at_stop), y
        if name == "reach_stop":
            # Perfectly inelastic: the actuator's kinetic energy is lost.
            y[0] = self.model.stroke_m
            y[1] = 0.0
            return _Mode(mode.grounded, self.stop_push(y) > 0.0), y
        if name == "leave_stop":
            return _Mode(mode.grounded, False), y
        return mode, y  # peak_body_speed: recorded only


# ---------------------------------------------------------------------------
# Integrators


class _Recorder:
    def __init__(self, train: _Powertrain):
        self.train = train
        self.t: list[float] = []
        self.y: list[np.ndarray] = []
        self.events: list[tuple[str, float]] = []

    def add(self, t: np.ndarray, y: np.ndarray) -> None:
        """Samples ``t`` (n,) and states ``y`` (4, n)."""
        self.t.extend(np.atleast_1d(t).tolist())
        self.y.extend(np.atleast_2d(y).T.copy())

    def result(self, variant: str, liftoff_time_s: float) -> StrokeResult:
        train = self.train
        t = np.asarray(self.t)
        y = np.asarray(self.y).T
        x_in = np.empty_like(t)
        ratio = np.empty_like(t)
        f_in = np.empty_like(t)
        f_out = np.empty_like(t)
        for i in range(t.size):
            x_in[i], ratio[i], f_in[i], f_out[i] = train.forces(y[:, i])
        series = {
            "t_s": t, "x_u_m": y[0], "x_in_m": x_in, "x_out_m": y[2],
            "v_u_m_per_s": y[1], "v_in_m_per_s": y[3] / ratio, "v_out_m_per_s": y[3],
            "F_in_N": f_in, "F_out_N": f_out,
        }
        speed = float(np.max(y[3]))
        return StrokeResult(
            variant=variant, takeoff_speed_m_per_s=speed, liftoff_time_s=liftoff_time_s,
            jump_height_m=speed**2 / (2.0 * train.model.g),
            peak_output_force_N=float(np.max(f_out)),
            peak_actuator_speed_m_per_s=float(np.max(np.abs(y[1]))),
            series=series, events=list(self.events))


def _no_liftoff(train: _Powertrain, t: float, y: np.ndarray, why: str) -> InfeasibleDesign:
    return InfeasibleDesign(
        f"no lift-off: {why} (t = {t:.4g} s, body at {y[2]:.4g} m of the "
        f"{train.model.stroke_m:g} m stroke, actuator at {y[0]:.4g} m)")


def _ivp_event(event: _Event) -> Callable[[float, np.ndarray], float]:
    """``event`` as a ``solve_ivp`` event function; only recorded ones are not terminal."""
    def func(_t: float, state: np.ndarray) -> float:
        return event.function(state)

    func.terminal = event.name != "peak_body_speed"
    func.direction = event.direction
    return func


def _ivp_rhs(train: _Powertrain, mode: _Mode) -> Callable[[float, np.ndarray], np.ndarray]:
    def rhs(_t: float, state: np.ndarray) -> np.ndarray:
        return train.rhs(mode, state)

    return rhs


def _horizon_s(step_s: float) -> float:
    """How long a stroke is simulated at most with steps of ``step_s``, s."""
    return min(SIM_TOL.max_time_s, SIM_TOL.max_steps * step_s)


def _not_within(step_s: float) -> str:
    """Why a stroke that has not lifted off by the horizon is given up."""
    horizon = _horizon_s(step_s)
    if horizon >= SIM_TOL.max_time_s:
        return f"not within {SIM_TOL.max_time_s:g} s"
    return (f"not within {horizon:.4g} s, the {SIM_TOL.max_steps} steps of {step_s:g} s simulated "
            f"(a longer stroke needs a larger step)")


def _integrate_events(train: _Powertrain, variant: str, sample_s: float) -> StrokeResult:
    # Deferred: scipy.integrate costs a command that never simulates (gears build) its import.
    from scipy.integrate import solve_ivp

    mode, t, y = _Mode(True, False), 0.0, np.zeros(4)
    record = _Recorder(train)
    record.add(np.array([t]), y[:, None])
    horizon = _horizon_s(sample_s)
    for _ in range(SIM_TOL.max_segments):
        events = train.events(mode)
        funcs = [_ivp_event(event) for event in events]
        sol = solve_ivp(_ivp_rhs(train, mode), (t, horizon), y,
                        method="DOP853", rtol=SIM_TOL.rtol, atol=SIM_TOL.atol, events=funcs,
                        dense_output=True, max_step=sample_s)
        if sol.status == -1:  # pragma: no cover - solver failure
            raise _no_liftoff(train, t, y, f"the integrator failed: {sol.message}")
        t_end = float(sol.t[-1])
        # Samples: the solver's steps, and every recorded event point.
        extra_t = [te for k, tes in enumerate(sol.t_events) if not funcs[k].terminal for te in tes]
        ts = np.unique(np.concatenate([sol.t[1:], extra_t]))
        ts = ts[(ts > t) & (ts <= t_end)]
        if ts.size:
            record.add(ts, sol.sol(ts))
        for tp in extra_t:
            record.events.append(("peak_body_speed", float(tp)))
        y = np.array(sol.y[:, -1])
        if sol.status == 0:
            raise _no_liftoff(train, t_end, y, _not_within(sample_s))
        fired = [events[k].name for k in range(len(events))
                 if funcs[k].terminal and sol.t_events[k].size]
        name = fired[0]
        t = t_end
        record.events.append((name, t))
        if name == "liftoff":
            return record.result(variant, t)
        mode, y = train.switch(mode, name, y)
    raise _no_liftoff(train, t, y, f"more than {SIM_TOL.max_segments} switches (chattering)")


def _rk4_step(train: _Powertrain, mode: _Mode, y: np.ndarray, h: float) -> np.ndarray:
    k1 = train.rhs(mode, y)
    k2 = train.rhs(mode, y + 0.5 * h * k1)
    k3 = train.rhs(mode, y + 0.5 * h * k2)
    k4 = train.rhs(mode, y + h * k3)
    return y + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)


def _crosses(event: _Event, before: float, after: float) -> bool:
    if event.direction > 0:
        return before < 0.0 <= after
    return before > 0.0 >= after


def _locate(train: _Powertrain, mode: _Mode, y: np.ndarray, h: float, event: _Event) -> float:
    """Fraction of the step ``h`` at which ``event`` fires (Illinois regula falsi)."""
    lo, hi = 0.0, h
    g_lo = event.function(y)
    g_hi = event.function(_rk4_step(train, mode, y, h))
    side = 0
    while hi - lo > SIM_TOL.event_time_s:
        mid = hi - g_hi * (hi - lo) / (g_hi - g_lo) if g_hi != g_lo else 0.5 * (lo + hi)
        if not lo < mid < hi:
            mid = 0.5 * (lo + hi)
        g_mid = event.function(_rk4_step(train, mode, y, mid))
        if (g_mid < 0.0) == (g_lo < 0.0) and g_mid != 0.0:
            lo, g_lo = mid, g_mid
            if side == -1:
                g_hi *= 0.5
            side = -1
        else:
            hi, g_hi = mid, g_mid
            if side == 1:
                g_lo *= 0.5
            side = 1
    return hi


def _integrate_rk4(train: _Powertrain, variant: str, step_s: float) -> StrokeResult:
    mode, t, y = _Mode(True, False), 0.0, np.zeros(4)
    record = _Recorder(train)
    record.add(np.array([t]), y[:, None])
    switches = 0
    horizon = _horizon_s(step_s)
    while t < horizon * (1.0 - SIM_TOL.horizon_rel):
        y_new = _rk4_step(train, mode, y, step_s)
        if not np.all(np.isfinite(y_new)):
            raise _no_liftoff(train, t, y, f"the RK4 step of {step_s:g} s is unstable for this "
                                           f"model (the state grows without bound); use a "
                                           f"smaller step or the events method")
        first, first_h = None, step_s
        for event in train.events(mode):
            if _crosses(event, event.function(y), event.function(y_new)):
                h = _locate(train, mode, y, step_s, event)
                if first is None or h < first_h:
                    first, first_h = event, h
        if first is None:
            t, y = t + step_s, y_new
            record.add(np.array([t]), y[:, None])
            continue
        t, y = t + first_h, _rk4_step(train, mode, y, first_h)
        record.add(np.array([t]), y[:, None])
        record.events.append((first.name, t))
        if first.name == "liftoff":
            return record.result(variant, t)
        mode, y = train.switch(mode, first.name, y)
        switches += 1
        if switches > SIM_TOL.max_segments:
            raise _no_liftoff(train, t, y, f"more than {SIM_TOL.max_segments} switches (chattering)")
    raise _no_liftoff(train, t, y, _not_within(step_s))


def simulate_stroke(model: StrokeModel, variant: Variant = Variant.CSEA,
                    method: Method = Method.EVENTS, step_s: float = 1e-4) -> StrokeResult:
    """Simulate one stroke from rest to lift-off.

    Parameters
    ----------
    model : StrokeModel
    variant : {"csea", "sea"}
        With the CVT gearbox, or a plain SEA (``Gr = 1``).
    method : {"events", "rk4"}
        Adaptive integration between located events (``solve_ivp``), or a
        fixed-step classical Runge-Kutta with the events located in the step.
    step_s : float, s
        The RK4 step; for "events", the largest step (the sampling of the
        time series).

    Returns
    -------
    StrokeResult

    Raises
    ------
    InvalidDesign
        For an unknown variant or method, a step that is not > 0, or work
        the stroke cannot finish in bounded time (:func:`check_work`).
    InfeasibleDesign
        If the body does not reach the end of the stroke within the
        simulated time, or the solver spends its budget of model
        evaluations first.
    """
    step = require_positive("step_s", step_s, "step_s", "s")
    train = _Powertrain(model, variant)
    if method not in METHODS:
        raise InvalidDesign("method", f"method {method!r} is unknown; expected events or rk4")
    check_work(model, step)
    train.max_evaluations = max(1, int(SIM_TOL.max_steps * SIM_TOL.evaluations_per_step))
    try:
        if Method(method) is Method.EVENTS:
            return _integrate_events(train, train.variant, step)
        return _integrate_rk4(train, train.variant, step)
    except _OverBudget:
        scale, _, name = model.fastest_time_scale_s()
        raise InfeasibleDesign(
            f"no lift-off: the solver spent its {train.max_evaluations} model evaluations "
            f"({SIM_TOL.evaluations_per_step} per step of {step:g} s) before the stroke ended; the "
            f"model is too stiff to integrate (its fastest time scale, {name}, is "
            f"{scale:.3g} s)") from None


def check_work(model: StrokeModel, step_s: float) -> None:
    """Refuse a stroke that cannot be simulated in :attr:`SimulationTolerances.max_steps` steps.

    Parameters
    ----------
    model : StrokeModel
    step_s : float, s
        The sampling (and RK4) step.

    Raises
    ------
    InvalidDesign
        On ``step_s`` when a stroke of ``stroke_allowance`` times its time
        scale (:attr:`StrokeModel.stroke_time_scale_s`) needs more than
        ``max_steps`` steps, or the time scale is fewer than ``min_steps``
        steps (the series would not show the stroke, and RK4 not follow it); on ``actuator_mass_kg`` or
        ``motor_damping_N_s_per_m`` when the actuator cannot cover its
        travel within the simulated time (``max_steps`` steps, at most
        ``max_time_s``; :meth:`StrokeModel.shortest_liftoff_time_s`), or when
        the solver would need more than ``max_steps`` steps to resolve its
        fastest time scale (:meth:`StrokeModel.fastest_time_scale_s`) over
        the stroke.  Each message gives the numbers.

    Notes
    -----
    An explicit solver (DOP853 here) steps about ``time_scales_per_step``
    times the fastest time scale: measured, a damping time
    ``m2 / k_m = 1e-6 s`` took 43,000 steps for a 0.25 s stroke.
    """
    step = require_positive("step_s", step_s, "step_s", "s")
    limit = SIM_TOL.max_steps
    stroke = model.stroke_time_scale_s
    longest = SIM_TOL.stroke_allowance * stroke
    if stroke / step < SIM_TOL.min_steps:
        raise InvalidDesign(
            "step_s",
            f"a step of {step:g} s is too large: the stroke lasts about 2 sqrt(M / k) = "
            f"{stroke:.4g} s, fewer than {SIM_TOL.min_steps} steps; use a step of at most "
            f"{stroke / SIM_TOL.min_steps:.3g} s")
    if longest / step > limit:
        raise InvalidDesign(
            "step_s",
            f"a step of {step:g} s is too small: the stroke lasts about 2 sqrt(M / k) = "
            f"{stroke:.4g} s, and {SIM_TOL.stroke_allowance:g} times that is {longest / step:.3g} "
            f"steps, more than the {limit} simulated; use a step of at least "
            f"{longest / limit:.3g} s")
    horizon = _horizon_s(step)
    shortest, field, why = model.shortest_liftoff_time_s()
    if shortest > horizon:
        longer = "" if horizon >= SIM_TOL.max_time_s else " (a larger step simulates longer)"
        raise InvalidDesign(
            field,
            f"no lift-off possible within the {horizon:.4g} s simulated{longer}: {why} = "
            f"{shortest:.4g} s to travel the {model.input_travel_m():.4g} m the body needs")
    scale, field, name = model.fastest_time_scale_s()
    span = max(stroke, shortest)
    needed = span / (SIM_TOL.time_scales_per_step * scale)
    if needed > limit:
        raise InvalidDesign(
            field,
            f"the actuator's fastest time scale, {name}, is {scale:.3g} s: the solver steps "
            f"about {SIM_TOL.time_scales_per_step:g} of it at a time, so a stroke of about "
            f"{span:.4g} s takes about {needed:.3g} steps, more than the {limit} simulated")


def simulate_variants(model: StrokeModel, method: Method = Method.EVENTS,
                      step_s: float = 1e-4) -> dict[str, StrokeResult]:
    """:func:`simulate_stroke` for every variant: ``{"csea": ..., "sea": ...}``."""
    return {variant: simulate_stroke(model, variant, method, step_s) for variant in VARIANTS}
