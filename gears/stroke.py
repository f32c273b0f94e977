"""The powertrain of one stroke of a series-elastic leg, and what a stroke gives.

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
:class:`StrokeModel` holds and checks the parameters and their time scales;
:mod:`gears.simulate` integrates a stroke into a :class:`StrokeResult`.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass, field

import numpy as np

from gears.limits import ACTUATOR_MASS_RANGE_KG, BODY_MASS_RANGE_KG, RATIO_RANGE
from gears.requirements import STANDARD_GRAVITY_M_PER_S2, JumpRequirements, check_range
from geomtools.errors import InvalidDesign
from geomtools.validate import require_finite, require_positive

__all__ = [
    "ACTUATORS",
    "VARIANTS",
    "Actuator",
    "StrokeModel",
    "StrokeResult",
    "Variant",
]


class Actuator(enum.StrEnum):
    """Actuator models: constant force, or a linear motor ``F0 - k_m v``."""

    IDEAL = "ideal"
    LINEAR = "linear"


class Variant(enum.StrEnum):
    """Powertrains simulated: with the CVT gearbox, and a plain SEA (``Gr = 1``)."""

    CSEA = "csea"
    SEA = "sea"


#: The actuator models by name.
ACTUATORS: tuple[str, ...] = tuple(a.value for a in Actuator)
#: The powertrains by name, in the order they are simulated.
VARIANTS: tuple[str, ...] = tuple(v.value for v in Variant)


#: The unit of each positive parameter of :class:`StrokeModel`, for the messages.
_UNITS = {"body_mass_kg": "kg", "actuator_mass_kg": "kg", "spring_rate_N_per_m": "N/m",
          "stroke_m": "m", "actuator_force_N": "N", "g0": "", "g": "m/s^2"}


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
    actuator: Actuator = Actuator.IDEAL
    motor_damping_N_s_per_m: float = 0.0
    g: float = STANDARD_GRAVITY_M_PER_S2

    def __post_init__(self) -> None:
        for name, unit in _UNITS.items():
            object.__setattr__(self, name, require_positive(name, getattr(self, name), name, unit))
        object.__setattr__(self, "slope_per_m",
                           require_finite("slope_per_m", self.slope_per_m, "slope_per_m", "1/m"))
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
        object.__setattr__(self, "actuator", Actuator(self.actuator))
        if self.actuator is Actuator.LINEAR:
            damping = require_positive("motor_damping_N_s_per_m", self.motor_damping_N_s_per_m,
                                       "motor_damping_N_s_per_m", "N s/m")
        else:
            damping = require_finite("motor_damping_N_s_per_m", self.motor_damping_N_s_per_m,
                                     "motor_damping_N_s_per_m", "N s/m")
            if damping < 0.0:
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
                          slope_per_m: float, g0: float = 2.0, actuator: Actuator = Actuator.IDEAL,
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
        if self.actuator is Actuator.IDEAL:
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
        if self.actuator is Actuator.LINEAR:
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
        if self.actuator is Actuator.LINEAR:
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

    variant: Variant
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
