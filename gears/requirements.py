"""From jump requirements to a gear-ratio profile (linear and rotational form).

A jump of apex height ``h`` by a body of mass ``m`` from a spring of stroke
``x_max`` fixes, by the energy balance ``m g h = k x_max^2 / 2 = m v^2 / 2``,
the spring rate ``k``, the take-off speed ``v`` and the full spring force
``F0 = k x_max``.  Between spring and leg sits a transmission whose ratio
(output travel per input travel) falls linearly along the stroke,
``Gr(x_in) = G0 - R x_in``; :meth:`JumpRequirements.linear_profile` picks
``G0`` and ``R`` so that the spring's falling force comes out as a constant
leg force, and :func:`rotational_profile` gives the same idea for a pair of
non-circular gears turning through one driving angle ``Theta``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from gears.limits import (
    BODY_MASS_RANGE_KG,
    JUMP_HEIGHT_RANGE_M,
    MAX_TURN_RAD,
    RATIO_RANGE,
    STROKE_RANGE_M,
)
from gears.transmission import driving_turn
from geomtools.errors import InvalidDesign
from geomtools.validate import require_positive

__all__ = [
    "BODY_MASS_RANGE_KG",
    "JUMP_HEIGHT_RANGE_M",
    "MAX_TURN_RAD",
    "RATIO_RANGE",
    "STROKE_RANGE_M",
    "JumpRequirements",
    "check_range",
    "margin_range_rad",
    "rotational_profile",
]

#: Standard gravity used unless a requirement says otherwise, m/s^2.
STANDARD_GRAVITY_M_PER_S2 = 9.81


def check_range(field: str, value: float, bounds: tuple[float, float], what: str,
                unit: str = "") -> float:
    """``value`` if it lies in ``bounds`` (both ends included), else InvalidDesign.

    Parameters
    ----------
    field : str
        The record field at fault.
    value : float
        The value, already known to be finite.
    bounds : (float, float)
        The accepted range, in the unit of ``value``.
    what : str
        The quantity in words, for the message ("body mass").
    unit : str
        Unit of ``value`` and ``bounds`` in the message ("kg"); none for a ratio.
    """
    low, high = bounds
    if not low <= value <= high:
        space = " " if unit else ""
        raise InvalidDesign(field, f"{what} {value:.6g}{space}{unit} is outside the range "
                                   f"{low:g} to {high:g}{space}{unit}")
    return value


@dataclass(frozen=True)
class JumpRequirements:
    """What a jump asks of the spring and of a linear ratio profile.

    Parameters
    ----------
    body_mass_kg : float, kg
        Mass of the jumping body ``m``.
    jump_height_m : float, m
        Target apex height ``h`` above the take-off point.
    stroke_m : float, m
        Spring (and leg) stroke ``x_max``.
    g : float, m/s^2
        Gravity.

    Raises
    ------
    InvalidDesign
        If a value is not a finite number > 0, or the body mass, height or
        stroke is outside :data:`BODY_MASS_RANGE_KG`, :data:`JUMP_HEIGHT_RANGE_M`
        or :data:`STROKE_RANGE_M` (the field is named).
    """

    body_mass_kg: float
    jump_height_m: float
    stroke_m: float
    g: float = STANDARD_GRAVITY_M_PER_S2

    def __post_init__(self) -> None:
        for field, unit in (("body_mass_kg", "kg"), ("jump_height_m", "m"), ("stroke_m", "m"),
                            ("g", "m/s^2")):
            value = getattr(self, field)
            # The message quotes the value as given ("stroke_m = 0.0 ...").
            object.__setattr__(self, field, require_positive(field, value, f"{field} = {value!r}",
                                                             unit))
        for field, bounds, what, unit in (("body_mass_kg", BODY_MASS_RANGE_KG, "body mass", "kg"),
                                          ("jump_height_m", JUMP_HEIGHT_RANGE_M, "jump height", "m"),
                                          ("stroke_m", STROKE_RANGE_M, "stroke", "m")):
            check_range(field, getattr(self, field), bounds, what, unit)

    @property
    def spring_rate_N_per_m(self) -> float:
        """Spring rate ``k`` from ``m g h = k x_max^2 / 2``, N/m."""
        return 2.0 * self.body_mass_kg * self.g * self.jump_height_m / self.stroke_m**2

    @property
    def takeoff_speed_m_per_s(self) -> float:
        """Take-off speed ``v = sqrt(2 g h)``, m/s."""
        return math.sqrt(2.0 * self.g * self.jump_height_m)

    @property
    def spring_force_N(self) -> float:
        """Full spring force ``F0 = k x_max``, N."""
        return self.spring_rate_N_per_m * self.stroke_m

    def linear_profile(self) -> tuple[float, float]:
        """Ratio profile ``Gr(x_in) = G0 - R x_in`` giving a constant output force.

        Returns
        -------
        g0 : float
            Ratio at the start of the stroke (output per input travel), 2.
        slope_per_m : float, 1/m
            Slope ``R = 2 / x_max`` (10 per metre at ``x_max = 0.2 m``).

        Notes
        -----
        With the spring held at full compression (``x_u = x_max``) the input
        force is ``F_in = k (x_max - x_in)`` and the output force
        ``F_out = F_in / Gr = k (x_max - x_in) / (G0 - R x_in)``.  This is
        independent of ``x_in`` exactly when numerator and denominator are
        proportional, ``k x_max / G0 = k / R``, i.e. ``F0 / G0 = k / R`` and
        ``R = G0 / x_max``; the output force is then ``F0 / G0``.  Asking
        that the output stroke equal the input stroke,
        ``x_out(x_max) = G0 x_max - R x_max^2 / 2 = x_max``, gives
        ``G0 - G0 / 2 = 1``: ``G0 = 2`` and ``R = 2 / x_max``.  This
        "critical" profile reaches ``Gr = 0`` at the end of the stroke, so a
        simulated design uses a slope slightly below it (9.9 per metre).
        """
        g0 = 2.0
        return g0, g0 / self.stroke_m

    def to_record(self, turn_rad: float = 2.0 * math.pi, margin_rad: float = 0.13) -> dict:
        """The requirements and both profiles as a plain record, SI keys.

        Parameters
        ----------
        turn_rad : float, rad
            Driving-gear turn ``Theta`` of the rotational profile.
        margin_rad : float, rad
            Margin ``rho`` of the rotational profile.
        """
        g0, slope_per_m = self.linear_profile()
        rot_g0, slope_per_rad = rotational_profile(turn_rad, margin_rad)
        return {
            "body_mass_kg": self.body_mass_kg,
            "jump_height_m": self.jump_height_m,
            "stroke_m": self.stroke_m,
            "g_m_per_s2": self.g,
            "spring_rate_N_per_m": self.spring_rate_N_per_m,
            "takeoff_speed_m_per_s": self.takeoff_speed_m_per_s,
            "spring_force_N": self.spring_force_N,
            "g0": g0,
            "slope_per_m": slope_per_m,
            "rotational": {
                "g0": rot_g0,
                "slope_per_rad": slope_per_rad,
                "margin_rad": float(margin_rad),
                "turn_rad": float(turn_rad),
            },
        }


def rotational_profile(turn_rad: float = 2.0 * math.pi,
                       margin_rad: float = 0.13) -> tuple[float, float]:
    """Ratio profile ``Gr(theta) = G0 - R theta`` of a gear pair over one turn.

    Parameters
    ----------
    turn_rad : float, rad
        Driving-gear travel ``Theta`` (one turn, ``2 pi``, by default).
    margin_rad : float, rad
        Margin ``rho > 0`` that keeps the ratio above zero at the end of the
        turn (published 0.13).

    Returns
    -------
    g0 : float
        Ratio at ``theta = 0`` (1.96 for the defaults).
    slope_per_rad : float, 1/rad
        Slope ``R`` (0.306 per radian for the defaults).

    Raises
    ------
    InvalidDesign
        If ``turn_rad`` or ``margin_rad`` is not a finite number > 0,
        ``turn_rad`` exceeds one revolution (:data:`MAX_TURN_RAD`), which no
        gear pair can turn through, or ``margin_rad`` is outside
        :func:`margin_range_rad`: so small that the ratio ends below the
        pair's range, or larger than the turn, which flattens the profile.

    Notes
    -----
    The ideal relation ``G0 = Theta R`` makes ``Gr(Theta) = 0`` and jams the
    gears, so the ratio is pushed a margin further: ``G0 = (Theta + rho) R``,
    which leaves ``Gr(Theta) = rho R > 0``.  The driven rotation over the
    turn is ``phi(Theta) = integral_0^Theta Gr = (G0 - R Theta / 2) Theta``;
    keeping it equal to the driving one means ``G0 - R Theta / 2 = 1``, and
    substituting ``G0``, ``R (Theta + rho - Theta / 2) = 1``:
    ``R = 1 / (Theta / 2 + rho)``.
    """
    theta = driving_turn(turn_rad)
    rho = require_positive("margin_rad", margin_rad, f"margin_rad = {margin_rad!r}", "rad")
    low, high = margin_range_rad(theta)
    if rho < low:
        raise InvalidDesign(
            "margin_rad", f"margin_rad = {rho:g} rad leaves the ratio at the end of the turn at "
                          f"rho R = {rho / (theta / 2.0 + rho):.3g}, below the {RATIO_RANGE[0]:g} a gear pair may "
                          f"reach (gears build refuses it); over a turn of {theta:.4g} rad the margin must be at "
                          f"least {low:.4g} rad")
    if rho > high:
        raise InvalidDesign(
            "margin_rad", f"margin_rad = {rho:g} rad is more than the turn itself ({theta:.4g} rad): the ratio "
                          f"would fall by less than half over the turn (G0 {(theta + rho) / (theta / 2.0 + rho):.4g}, "
                          f"at the end {rho / (theta / 2.0 + rho):.4g}) and the output torque T_spring / Gr start "
                          f"at {theta / (theta + rho):.2g} of the constant value the profile is made for: no CVT "
                          f"left (the published margin is 0.13 rad)")
    slope = 1.0 / (theta / 2.0 + rho)
    return (theta + rho) * slope, slope


def margin_range_rad(turn_rad: float) -> tuple[float, float]:
    """The margins ``rho`` :func:`rotational_profile` accepts over a turn ``Theta``, rad.

    The ratio at the end of the turn is ``rho R = rho / (Theta / 2 + rho)``:
    at least :data:`~gears.limits.RATIO_RANGE`'s lower end, which a built
    pair may reach, so ``rho >= r Theta / (2 (1 - r))`` (0.0317 rad over a
    whole turn).  And at most the turn itself, ``rho <= Theta``: the spring's
    output torque over the turn is ``T_spring / Gr = T_full / (Theta R) (Theta
    - theta) / (Theta - theta + rho)``, the constant ``T_full / (Theta R)``
    of the ideal profile (``rho = 0``) times a factor that starts at
    ``Theta / (Theta + rho)``; at ``rho = Theta`` it starts at one half, and
    the ratio falls only from 4/3 to 2/3.  A larger margin flattens the
    profile towards a constant ratio of 1, which is no CVT.
    """
    theta = driving_turn(turn_rad)
    r = RATIO_RANGE[0]
    return r * theta / (2.0 * (1.0 - r)), theta
