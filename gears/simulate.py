"""One-dimensional stroke of a series-elastic leg, with and without a CVT.

The model (spec section 1b) has four states: the actuator's position and
speed ``x_u, v_u`` and the body's ``x_out, v_out`` (metres, m/s, upwards from
the rest position).  The spring of rate ``k`` sits between the actuator and
the gearbox input ``x_in``; the gearbox is massless, so ``x_in`` follows from
``x_out`` by inverting ``x_out = G0 x_in - R x_in^2 / 2``:

- spring force ``F_in = k (x_u - x_in)``, output force ``F_out = F_in / Gr``
  with ``Gr = G0 - R x_in``;
- actuator ``m2 x_u'' = F_act - F_in - m2 g``, ``F_act = F0`` ("ideal") or
  ``F0 - k_m x_u'`` ("linear" motor); its travel ends at ``x_u = x_max`` on a
  perfectly inelastic stop, which holds it while the net force pushes into it;
- body ``M x_out'' = F_out - M g`` once ``F_out`` exceeds the weight; before,
  the ground holds it at ``x_out = 0``;
- lift-off when ``x_out`` reaches ``x_max``.

A plain series-elastic actuator ("sea") is the same model with ``Gr = 1``.
The hybrid system is integrated piecewise between its events (leaving the
ground, reaching and leaving the stop, lift-off) with
:func:`scipy.integrate.solve_ivp`, or with a fixed-step RK4 that locates the
same events inside a step.

The work of a stroke is bounded.  A stroke is simulated for at most
:attr:`_Tolerances.max_steps` steps of the sampling step (and at most
:attr:`_Tolerances.max_time_s`), and the adaptive solver may evaluate the
model at most :attr:`_Tolerances.evaluations_per_step` times per step on
average.  Before integrating, :func:`simulate_stroke` refuses a step too
small for the stroke's time scale, an actuator that cannot cover its stroke
within the simulated time (a linear motor damped so much that its no-load
speed is a crawl, or an actuator too heavy for its force), and an actuator
whose time scales are too short to resolve in that many steps.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Literal

import numpy as np
from scipy.integrate import solve_ivp

from gears.limits import (
    ACTUATOR_MASS_RANGE_KG,
    BODY_MASS_RANGE_KG,
    MAX_STROKE_STEPS,
    MIN_STROKE_STEPS,
    RATIO_RANGE,
)
from gears.requirements import STANDARD_GRAVITY_M_PER_S2, JumpRequirements, check_range
from geomtools.errors import InfeasibleDesign, InvalidDesign

__all__ = [
    "ACTUATORS",
    "VARIANTS",
    "StrokeModel",
    "StrokeResult",
    "check_work",
    "simulate_stroke",
    "simulate_variants",
]

Actuator = Literal["ideal", "linear"]
Variant = Literal["csea", "sea"]
Method = Literal["events", "rk4"]

#: Actuator models: constant force, or a linear motor F0 - k_m v.
ACTUATORS: tuple[str, ...] = ("ideal", "linear")
#: Powertrains simulated: with the CVT gearbox, and a plain SEA (Gr = 1).
VARIANTS: tuple[str, ...] = ("csea", "sea")


@dataclass(frozen=True)
class _Tolerances:
    """Every numerical tolerance of the stroke simulation."""

    rtol: float = 1e-10  # solve_ivp relative tolerance
    atol: float = 1e-12  # solve_ivp absolute tolerance (m, m/s)
    landing_m: float = 1e-9  # the body counts as back on the ground this far below 0
    event_time_s: float = 1e-13  # RK4 event location: bracket width
    max_segments: int = 10_000  # more hybrid switches than this is chattering
    max_time_s: float = 10.0  # no lift-off by then: the actuator cannot lift the body
    max_steps: int = MAX_STROKE_STEPS  # steps of the sampling step a stroke may take
    min_steps: int = MIN_STROKE_STEPS  # fewest steps in the stroke's time scale
    evaluations_per_step: float = 16.0  # model evaluations per step the solver may spend on average
    stroke_allowance: float = 2.0  # a stroke may last this many times 2 sqrt(M / k)
    time_scales_per_step: float = 4.0  # an explicit step spans about this many fastest time scales


TOL = _Tolerances()


def _positive(name: str, value: float) -> float:
    number = float(value)
    if not (math.isfinite(number) and number > 0.0):
        raise InvalidDesign(name, f"{name} = {value!r} must be a finite number > 0")
    return number


@dataclass(frozen=True)
class StrokeModel:
    """Parameters of the powertrain of one stroke.

    Parameters
    ----------
    body_mass_kg : float, kg
        Body mass ``M`` (published 100 g).
    actuator_mass_kg : float, kg
        Actuator moving mass ``m2`` (published 10 g).
    spring_rate_N_per_m : float, N/m
        Spring rate ``k``.
    stroke_m : float, m
        Stroke ``x_max`` of the actuator and of the body (output).
    actuator_force_N : float, N
        Actuator force ``F0`` (stall force of the linear motor).
    g0 : float
        Gearbox ratio at the start, output per input travel.
    slope_per_m : float, 1/m
        Slope ``R`` of the ratio ``Gr(x_in) = G0 - R x_in``.
    actuator : {"ideal", "linear"}
        Constant force ``F0``, or ``F0 - k_m v_u``.
    motor_damping_N_s_per_m : float, N s/m
        ``k_m`` of the linear motor (no-load speed ``F0 / k_m``); must be
        > 0 for "linear", is ignored for "ideal".
    g : float, m/s^2
        Gravity.

    Raises
    ------
    InvalidDesign
        For a value out of range (the field is named): a mass outside
        :data:`~gears.limits.BODY_MASS_RANGE_KG`, an actuator that
        cannot lift its own weight (``m2 g >= F0``), an unknown actuator,
        or a profile whose ratio reaches zero within the output stroke or
        leaves :data:`~gears.limits.RATIO_RANGE` along it.
    """

    body_mass_kg: float
    actuator_mass_kg: float
    spring_rate_N_per_m: float
    stroke_m: float
    actuator_force_N: float
    g0: float = 2.0
    slope_per_m: float = 0.0
    actuator: Actuator = "ideal"
    motor_damping_N_s_per_m: float = 0.0
    g: float = STANDARD_GRAVITY_M_PER_S2

    def __post_init__(self) -> None:
        for name in ("body_mass_kg", "actuator_mass_kg", "spring_rate_N_per_m", "stroke_m",
                     "actuator_force_N", "g0", "g"):
            object.__setattr__(self, name, _positive(name, getattr(self, name)))
        slope = float(self.slope_per_m)
        if not math.isfinite(slope):
            raise InvalidDesign("slope_per_m", f"slope_per_m = {self.slope_per_m!r} is not finite")
        object.__setattr__(self, "slope_per_m", slope)
        check_range("body_mass_kg", self.body_mass_kg, BODY_MASS_RANGE_KG, "body mass", "kg")
        check_range("actuator_mass_kg", self.actuator_mass_kg, ACTUATOR_MASS_RANGE_KG,
                    "actuator mass", "kg")
        weight = self.actuator_mass_kg * self.g
        if weight >= self.actuator_force_N:
            raise InvalidDesign(
                "actuator_mass_kg",
                f"an actuator of {self.actuator_mass_kg:g} kg weighs {weight:.4g} N, no less than "
                f"its force F0 = {self.actuator_force_N:.4g} N: it cannot even lift itself")
        low, high = RATIO_RANGE
        if not low <= self.g0 <= high:
            raise InvalidDesign("g0", f"ratio g0 = {self.g0:g} is outside the range {low:g} to "
                                      f"{high:g} a gearbox can make")
        if self.actuator not in ACTUATORS:
            raise InvalidDesign("actuator", f"actuator {self.actuator!r} is unknown; "
                                            f"expected one of {', '.join(ACTUATORS)}")
        damping = float(self.motor_damping_N_s_per_m)
        if self.actuator == "linear":
            damping = _positive("motor_damping_N_s_per_m", damping)
        elif not (math.isfinite(damping) and damping >= 0.0):
            raise InvalidDesign("motor_damping_N_s_per_m",
                                f"motor_damping_N_s_per_m = {damping!r} must be >= 0")
        object.__setattr__(self, "motor_damping_N_s_per_m", damping)
        # Gr at the end of the output stroke is sqrt(G0^2 - 2 R x_max) (see
        # _input_position); it must stay above zero.
        disc = self.g0**2 - 2.0 * self.slope_per_m * self.stroke_m
        if disc <= 0.0:
            reach = "cannot be reached" if disc < 0.0 else "is reached only as Gr falls to 0"
            raise InvalidDesign(
                "slope_per_m",
                f"with g0 = {self.g0:g} and slope_per_m = {self.slope_per_m:g} the output stroke "
                f"{self.stroke_m:g} m {reach} (G0 - R x_in <= 0 within the stroke; need "
                f"slope_per_m < g0^2 / (2 stroke_m) = {self.g0**2 / (2.0 * self.stroke_m):g})")
        end_ratio = math.sqrt(disc)
        if not low <= end_ratio <= high:
            raise InvalidDesign(
                "slope_per_m",
                f"with g0 = {self.g0:g} and slope_per_m = {self.slope_per_m:g} the ratio at the end "
                f"of the {self.stroke_m:g} m stroke is Gr = {end_ratio:.4g}, outside the range "
                f"{low:g} to {high:g} a gearbox can make")

    @classmethod
    def from_requirements(cls, requirements: JumpRequirements, actuator_mass_kg: float,
                          slope_per_m: float, g0: float = 2.0, actuator: Actuator = "ideal",
                          motor_damping_N_s_per_m: float = 0.0) -> StrokeModel:
        """The model whose spring and actuator force meet ``requirements``.

        The spring rate is ``k`` of the energy balance and the actuator force
        the full spring force ``F0 = k x_max``.
        """
        return cls(body_mass_kg=requirements.body_mass_kg, actuator_mass_kg=actuator_mass_kg,
                   spring_rate_N_per_m=requirements.spring_rate_N_per_m,
                   stroke_m=requirements.stroke_m, actuator_force_N=requirements.spring_force_N,
                   g0=g0, slope_per_m=slope_per_m, actuator=actuator,
                   motor_damping_N_s_per_m=motor_damping_N_s_per_m, g=requirements.g)

    @property
    def no_load_speed_m_per_s(self) -> float:
        """``F0 / k_m`` of the linear motor (infinite for the ideal actuator)."""
        if self.actuator == "ideal":
            return math.inf
        return self.actuator_force_N / self.motor_damping_N_s_per_m

    @property
    def stroke_time_scale_s(self) -> float:
        """``2 sqrt(M / k)``: about how long the spring takes to throw the body, s.

        An ideal spring of rate ``k`` releasing ``k x_max^2 / 2`` into the body
        gives it ``v = x_max sqrt(k / M)``; at half that speed on average the
        stroke takes ``2 x_max / v``.  The published stroke (0.0903 s) lasts
        0.117 s with the CVT and 0.0915 s without.
        """
        return 2.0 * math.sqrt(self.body_mass_kg / self.spring_rate_N_per_m)

    def input_travel_m(self) -> float:
        """Spring-end travel ``x_in`` at which the body leaves the stroke's end, m.

        The smaller of the CVT's (``2 x_max / (G0 + Gr(x_max))``) and the plain
        SEA's (``x_max``): the actuator must at least cover it for a lift-off.
        """
        end_ratio = math.sqrt(self.g0**2 - 2.0 * self.slope_per_m * self.stroke_m)
        return min(self.stroke_m, 2.0 * self.stroke_m / (self.g0 + end_ratio))

    def shortest_liftoff_time_s(self) -> tuple[float, str, str]:
        """A lower bound on the lift-off time, with the field and the reason that set it.

        The actuator must travel at least :meth:`input_travel_m` before the
        body can leave: no faster than under its whole force less its weight
        (``sqrt(2 m2 x / (F0 - m2 g))``), and for the linear motor no faster
        than its no-load speed (``x / (F0 / k_m)``).
        """
        travel = self.input_travel_m()
        net = self.actuator_force_N - self.actuator_mass_kg * self.g
        bounds = [(math.sqrt(2.0 * self.actuator_mass_kg * travel / net), "actuator_mass_kg",
                   f"an actuator of {self.actuator_mass_kg:g} kg under its whole force less its "
                   f"weight, F0 - m2 g = {net:.4g} N, needs sqrt(2 m2 x / (F0 - m2 g))")]
        if self.actuator == "linear":
            bounds.append((travel / self.no_load_speed_m_per_s, "motor_damping_N_s_per_m",
                           f"with k_m = {self.motor_damping_N_s_per_m:g} N s/m the motor's no-load "
                           f"speed F0 / k_m is {self.no_load_speed_m_per_s:.4g} m/s, so it needs "
                           f"x / (F0 / k_m)"))
        return max(bounds, key=lambda item: item[0])

    def fastest_time_scale_s(self) -> tuple[float, str, str]:
        """The shortest time scale of the actuator, with its field and its name.

        The actuator mass on the spring oscillates with ``sqrt(m2 / k)``
        (over 2 pi of its period); the linear motor damps its speed with
        ``m2 / k_m``.  An explicit solver must resolve both.
        """
        scales = [(math.sqrt(self.actuator_mass_kg / self.spring_rate_N_per_m),
                   "actuator_mass_kg", "sqrt(m2 / k), the actuator's swing on the spring")]
        if self.actuator == "linear":
            scales.append((self.actuator_mass_kg / self.motor_damping_N_s_per_m,
                           "motor_damping_N_s_per_m", "m2 / k_m, the motor's damping time"))
        return min(scales, key=lambda item: item[0])


@dataclass(frozen=True)
class StrokeResult:
    """Outcome of one simulated stroke.

    Attributes
    ----------
    variant : {"csea", "sea"}
    takeoff_speed_m_per_s : float, m/s
        Peak body speed during the stroke.
    liftoff_time_s : float, s
        When the body reaches the end of the stroke.
    jump_height_m : float, m
        ``v^2 / 2g`` of the take-off speed.
    peak_output_force_N : float, N
        Largest ``F_out`` during the stroke.
    peak_actuator_speed_m_per_s : float, m/s
        Largest ``|v_u|``.
    series : dict of str to (n,) float arrays
        ``t_s, x_u_m, x_in_m, x_out_m, v_u_m_per_s, v_in_m_per_s,
        v_out_m_per_s, F_in_N, F_out_N`` against time (SI).
    events : list of (str, float)
        Hybrid switches in order: name and time in s.
    """

    variant: str
    takeoff_speed_m_per_s: float
    liftoff_time_s: float
    jump_height_m: float
    peak_output_force_N: float
    peak_actuator_speed_m_per_s: float
    series: dict = field(repr=False)
    events: list = field(repr=False)

    def to_record(self, series: bool = False) -> dict:
        """The scalar results (and the time series if ``series``), SI keys."""
        record = {
            "takeoff_speed_m_per_s": self.takeoff_speed_m_per_s,
            "liftoff_time_s": self.liftoff_time_s,
            "jump_height_m": self.jump_height_m,
            "peak_output_force_N": self.peak_output_force_N,
            "peak_actuator_speed_m_per_s": self.peak_actuator_speed_m_per_s,
        }
        if series:
            record["series"] = {key: np.asarray(value).tolist() for key, value in self.series.items()}
        return record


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
        self.cvt = variant == "csea"
        self.g0 = model.g0 if self.cvt else 1.0
        self.slope = model.slope_per_m if self.cvt else 0.0
        #: Model evaluations so far, and how many the stroke may take.
        self.evaluations = 0
        self.max_evaluations: int | None = None

    # Kinematics of the massless gearbox ----------------------------------
    def input_and_ratio(self, x_out: float) -> tuple[float, float]:
        """``x_in`` and ``Gr`` at output position ``x_out``.

        ``R x_in^2 / 2 - G0 x_in + x_out = 0`` has the root on the branch
        through ``x_in = 0``: ``x_in = (G0 - sqrt(D)) / R`` with
        ``D = G0^2 - 2 R x_out``, written ``2 x_out / (G0 + sqrt(D))`` so that
        it stays exact as ``R -> 0``.  Then ``Gr = G0 - R x_in = sqrt(D)``.
        The model's validation keeps ``D > 0`` up to ``x_out = x_max``.

        Past the end of the stroke the gearbox keeps its end ratio.  Only the
        trial stages of an integration step that is then cut back at lift-off
        ever look there; it keeps them defined where the profile may not be.
        """
        x_max = self.model.stroke_m
        if x_out > x_max:
            x_end, ratio_end = self.input_and_ratio(x_max)
            return x_end + (x_out - x_max) / ratio_end, ratio_end
        disc = self.g0**2 - 2.0 * self.slope * x_out
        root = math.sqrt(disc)  # disc >= Gr(x_max)^2 > 0 here
        return 2.0 * x_out / (self.g0 + root), root

    def forces(self, y: np.ndarray) -> tuple[float, float, float, float]:
        """``x_in, Gr, F_in, F_out`` at state ``y``."""
        x_in, ratio = self.input_and_ratio(y[2])
        f_in = self.model.spring_rate_N_per_m * (y[0] - x_in)
        return x_in, ratio, f_in, f_in / ratio

    def actuator_force(self, v_u: float) -> float:
        m = self.model
        if m.actuator == "linear":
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
            out.append(_Event("liftoff", lambda y: y[2] - m.stroke_m, +1))
            out.append(_Event("land", lambda y: y[2] + TOL.landing_m, -1))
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
    return min(TOL.max_time_s, TOL.max_steps * step_s)


def _not_within(step_s: float) -> str:
    """Why a stroke that has not lifted off by the horizon is given up."""
    horizon = _horizon_s(step_s)
    if horizon >= TOL.max_time_s:
        return f"not within {TOL.max_time_s:g} s"
    return (f"not within {horizon:.4g} s, the {TOL.max_steps} steps of {step_s:g} s simulated "
            f"(a longer stroke needs a larger step)")


def _integrate_events(train: _Powertrain, variant: str, sample_s: float) -> StrokeResult:
    mode, t, y = _Mode(True, False), 0.0, np.zeros(4)
    record = _Recorder(train)
    record.add(np.array([t]), y[:, None])
    horizon = _horizon_s(sample_s)
    for _ in range(TOL.max_segments):
        events = train.events(mode)
        funcs = [_ivp_event(event) for event in events]
        sol = solve_ivp(_ivp_rhs(train, mode), (t, horizon), y,
                        method="DOP853", rtol=TOL.rtol, atol=TOL.atol, events=funcs,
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
            y[2] = train.model.stroke_m
            return record.result(variant, t)
        mode, y = train.switch(mode, name, y)
    raise _no_liftoff(train, t, y, f"more than {TOL.max_segments} switches (chattering)")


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
    while hi - lo > TOL.event_time_s:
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
    while t < horizon * (1.0 - 1e-12):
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
        if switches > TOL.max_segments:
            raise _no_liftoff(train, t, y, f"more than {TOL.max_segments} switches (chattering)")
    raise _no_liftoff(train, t, y, _not_within(step_s))


def simulate_stroke(model: StrokeModel, variant: Variant = "csea", method: Method = "events",
                    step_s: float = 1e-4) -> StrokeResult:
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
    step = _positive("step_s", step_s)
    train = _Powertrain(model, variant)
    if method not in ("events", "rk4"):
        raise InvalidDesign("method", f"method {method!r} is unknown; expected events or rk4")
    check_work(model, step)
    train.max_evaluations = max(1, int(TOL.max_steps * TOL.evaluations_per_step))
    try:
        if method == "events":
            return _integrate_events(train, variant, step)
        return _integrate_rk4(train, variant, step)
    except _OverBudget:
        scale, _, name = model.fastest_time_scale_s()
        raise InfeasibleDesign(
            f"no lift-off: the solver spent its {train.max_evaluations} model evaluations "
            f"({TOL.evaluations_per_step} per step of {step:g} s) before the stroke ended; the "
            f"model is too stiff to integrate (its fastest time scale, {name}, is "
            f"{scale:.3g} s)") from None


def check_work(model: StrokeModel, step_s: float) -> None:
    """Refuse a stroke that cannot be simulated in :attr:`_Tolerances.max_steps` steps.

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
    step = _positive("step_s", step_s)
    limit = TOL.max_steps
    stroke = model.stroke_time_scale_s
    longest = TOL.stroke_allowance * stroke
    if stroke / step < TOL.min_steps:
        raise InvalidDesign(
            "step_s",
            f"a step of {step:g} s is too large: the stroke lasts about 2 sqrt(M / k) = "
            f"{stroke:.4g} s, fewer than {TOL.min_steps} steps; use a step of at most "
            f"{stroke / TOL.min_steps:.3g} s")
    if longest / step > limit:
        raise InvalidDesign(
            "step_s",
            f"a step of {step:g} s is too small: the stroke lasts about 2 sqrt(M / k) = "
            f"{stroke:.4g} s, and {TOL.stroke_allowance:g} times that is {longest / step:.3g} "
            f"steps, more than the {limit} simulated; use a step of at least "
            f"{longest / limit:.3g} s")
    horizon = _horizon_s(step)
    shortest, field, why = model.shortest_liftoff_time_s()
    if shortest > horizon:
        longer = "" if horizon >= TOL.max_time_s else " (a larger step simulates longer)"
        raise InvalidDesign(
            field,
            f"no lift-off possible within the {horizon:.4g} s simulated{longer}: {why} = "
            f"{shortest:.4g} s to travel the {model.input_travel_m():.4g} m the body needs")
    scale, field, name = model.fastest_time_scale_s()
    span = max(stroke, shortest)
    needed = span / (TOL.time_scales_per_step * scale)
    if needed > limit:
        raise InvalidDesign(
            field,
            f"the actuator's fastest time scale, {name}, is {scale:.3g} s: the solver steps "
            f"about {TOL.time_scales_per_step:g} of it at a time, so a stroke of about "
            f"{span:.4g} s takes about {needed:.3g} steps, more than the {limit} simulated")


def simulate_variants(model: StrokeModel, method: Method = "events",
                      step_s: float = 1e-4) -> dict[str, StrokeResult]:
    """:func:`simulate_stroke` for every variant: ``{"csea": ..., "sea": ...}``."""
    return {variant: simulate_stroke(model, variant, method, step_s) for variant in VARIANTS}
