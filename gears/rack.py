"""The basic rack: the cutter that generates teeth, and the mating rack.

Rack coordinates: ``u`` along the pitch line, ``v`` normal to it, positive
away from the gear being cut (the gear's material lies at ``v < 0``).  One
cutter tooth is centred on ``u = 0``:

- its flanks are straight lines inclined by the pressure angle ``alpha`` to
  the normal of the pitch line, so its half width at height ``v`` is
  ``w(v) = w0 + v tan(alpha)``;
- at the pitch line (``v = 0``) it is ``2 w0 = p / 2 + j / 2`` wide, where
  ``p = pi m`` is the circular pitch and ``j`` the backlash allowance of the
  pair: the gear it cuts gets teeth ``p / 2 - j / 2`` thick at the pitch
  curve, so two gears cut this way leave ``j`` of play between them;
- its tip reaches ``(ha + c) m`` below the pitch line (addendum coefficient
  ``ha``, root clearance ``c``), with both tip corners rounded by
  ``rho m``; the mating gear's tips, ``ha m`` deep, only ever meet the
  straight part of the flank while ``rho`` is within :attr:`RackCutter.tip_radius_limit`.

Defaults are the standard full-depth system (``ha = 1``, ``c = 0.25``).
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass

import numpy as np

from gears.limits import MAX_RACK_LENGTH_M, MAX_RACK_TEETH, MODULE_RANGE_M
from geomtools.errors import InvalidDesign
from geomtools.validate import require_finite, require_positive

__all__ = ["MAX_RACK_LENGTH_M", "MAX_RACK_TEETH", "MODULE_RANGE_M", "PRESSURE_ANGLE_RANGE_DEG",
           "RackCutter"]

#: Pressure angles accepted, degrees (14.5 and 20 are the standard ones).
PRESSURE_ANGLE_RANGE_DEG = (5.0, 35.0)


#: Segments of each rounded tip corner of the cutter.
_CORNER_SEGMENTS = 8


@dataclass(frozen=True)
class RackCutter:
    """Basic rack of a gear system (module notes).

    Parameters
    ----------
    module_m : float, m
        Module ``m``; circular pitch ``p = pi m``.
    pressure_angle_rad : float, rad
        Flank inclination ``alpha``, within :data:`PRESSURE_ANGLE_RANGE_DEG`.
    addendum_coef : float
        ``ha``: tooth tips stand ``ha m`` above the pitch curve, in (0, 2].
    clearance_coef : float
        ``c``: the root lies ``(ha + c) m`` below the pitch curve, in [0, 1].
    backlash_m : float, m
        ``j``: circumferential play of a pair cut by this rack, at the pitch
        curve (print clearance included), in ``[0, p / 4]``.
    tip_radius_coef : float
        ``rho``: radius of the cutter's tip corners (the gear's root fillet)
        over ``m``, in ``[0, tip_radius_limit]``.

    Raises
    ------
    InvalidDesign
        For any value out of its range (the value and the range are quoted),
        or a cutter tooth that comes to a point before its tip.
    """

    module_m: float
    pressure_angle_rad: float
    addendum_coef: float = 1.0
    clearance_coef: float = 0.25
    backlash_m: float = 0.0
    tip_radius_coef: float = 0.25

    def __post_init__(self) -> None:
        m = require_positive("module_m", self.module_m, "module", "m")
        alpha = require_finite("pressure_angle_rad", self.pressure_angle_rad, "pressure angle")
        low, high = PRESSURE_ANGLE_RANGE_DEG
        if not math.radians(low) <= alpha <= math.radians(high):
            raise InvalidDesign(
                "pressure_angle_rad",
                f"pressure angle {math.degrees(alpha):.4g} deg is outside [{low:g}, {high:g}] deg "
                f"(14.5 and 20 deg are the standard ones)")
        ha = require_finite("addendum_coef", self.addendum_coef, "addendum coefficient")
        if not 0.0 < ha <= 2.0:
            raise InvalidDesign("addendum_coef", f"addendum coefficient {ha:g} is outside (0, 2]")
        c = require_finite("clearance_coef", self.clearance_coef, "clearance coefficient")
        if not 0.0 <= c <= 1.0:
            raise InvalidDesign("clearance_coef", f"clearance coefficient {c:g} is outside [0, 1]")
        j = require_finite("backlash_m", self.backlash_m, "backlash")
        if not 0.0 <= j <= self.pitch_m / 4.0:
            raise InvalidDesign(
                "backlash_m",
                f"backlash {j * 1e3:.4g} mm is outside [0, p/4 = {self.pitch_m / 4e-3:.4g} mm] "
                f"for module {m * 1e3:.4g} mm")
        for name, value in (("module_m", m), ("pressure_angle_rad", alpha), ("addendum_coef", ha),
                            ("clearance_coef", c), ("backlash_m", j)):
            object.__setattr__(self, name, value)
        if self.tip_half_width_m <= 0.0:
            raise InvalidDesign(
                "pressure_angle_rad",
                f"the cutter tooth comes to a point above its tip: half width "
                f"{self.tip_half_width_m * 1e3:.4g} mm at depth {self.dedendum_m * 1e3:.4g} mm "
                f"(pressure angle {math.degrees(alpha):.4g} deg, addendum {ha:g}, clearance {c:g}); "
                f"lower one of them")
        rho = require_finite("tip_radius_coef", self.tip_radius_coef, "tip radius coefficient")
        if not 0.0 <= rho <= self.tip_radius_limit:
            raise InvalidDesign(
                "tip_radius_coef",
                f"cutter tip radius coefficient {rho:g} (radius over module) is outside "
                f"[0, {self.tip_radius_limit:.4g}] for these teeth: the limit keeps both corners "
                f"on the tip and the mating tips on the straight flank")
        object.__setattr__(self, "tip_radius_coef", rho)

    # -- derived sizes -------------------------------------------------------
    @property
    def pitch_m(self) -> float:
        """Circular pitch ``p = pi m``, m."""
        return math.pi * self.module_m

    @property
    def addendum_m(self) -> float:
        """Tooth height above the pitch curve, ``ha m``, m."""
        return self.addendum_coef * self.module_m

    @property
    def dedendum_m(self) -> float:
        """Root depth below the pitch curve, ``(ha + c) m``, m."""
        return (self.addendum_coef + self.clearance_coef) * self.module_m

    @property
    def half_width_at_pitch_m(self) -> float:
        """``w0``: half the cutter tooth's width at the pitch line, m."""
        return self.pitch_m / 4.0 + self.backlash_m / 4.0

    @property
    def tooth_thickness_m(self) -> float:
        """Thickness of a generated tooth at the pitch curve, ``p/2 - j/2``, m."""
        return self.pitch_m / 2.0 - self.backlash_m / 2.0

    @property
    def tip_half_width_m(self) -> float:
        """Half width of the cutter tooth at its (sharp) tip line, m."""
        return self.half_width_at_pitch_m - self.dedendum_m * math.tan(self.pressure_angle_rad)

    @property
    def tip_radius_limit(self) -> float:
        """Largest ``rho`` (over ``m``) the cutter tip can carry.

        The corner between the tip line and a flank turns by
        ``90 deg - alpha``; a fillet of radius ``r`` is tangent at
        ``r tan(45 deg - alpha / 2)`` from the corner on both lines.  Both
        fillets must fit on the tip, and the flank's tangent point, at height
        ``r (1 - sin alpha)`` above the tip, must stay deeper than the mating
        gear's tips (``ha m``).
        """
        alpha = self.pressure_angle_rad
        on_tip = self.tip_half_width_m / math.tan(math.pi / 4.0 - alpha / 2.0)
        under_mate = self.clearance_coef * self.module_m / (1.0 - math.sin(alpha))
        return min(on_tip, under_mate) / self.module_m

    # -- outline -------------------------------------------------------------
    def tooth_outline(self, top_m: float | None = None) -> np.ndarray:
        """One cutter tooth, centred on ``u = 0``, counter-clockwise.

        Parameters
        ----------
        top_m : float or None, m
            Height ``v`` of the flat top; by default ``(ha + 1) m``, above any
            blank this cutter meets.

        Returns
        -------
        (k, 2) float, m
            ``(u, v)`` vertices.
        """
        alpha = self.pressure_angle_rad
        tan_a = math.tan(alpha)
        w0 = self.half_width_at_pitch_m
        v_tip = -self.dedendum_m
        v_top = (self.addendum_coef + 1.0) * self.module_m if top_m is None else float(top_m)
        rho = self.tip_radius_coef * self.module_m
        right = []
        if rho > 0.0:
            # Fillet centre: rho above the tip line and rho inside the flank
            # line u cos(a) - v sin(a) = w0 cos(a).
            u_c = w0 + (v_tip + rho) * tan_a - rho / math.cos(alpha)
            angles = np.linspace(-math.pi / 2.0, -alpha, _CORNER_SEGMENTS + 1)
            right.extend(zip(u_c + rho * np.cos(angles), v_tip + rho + rho * np.sin(angles)))
        else:
            right.append((w0 + v_tip * tan_a, v_tip))
        right.append((w0 + v_top * tan_a, v_top))
        right = np.array(right, float)
        left = right[::-1] * np.array([-1.0, 1.0])
        return np.vstack([right, left])

    def check_rack_teeth(self, teeth: int) -> int:
        """``teeth`` if a mating rack of that many teeth can be made.

        Raises
        ------
        InvalidDesign
            On ``rack_teeth`` unless ``teeth`` is a whole number from 1 to
            :data:`MAX_RACK_TEETH` and the rack, ``teeth`` pitches long, is no
            longer than :data:`MAX_RACK_LENGTH_M`.
        """
        if isinstance(teeth, bool) or not isinstance(teeth, numbers.Integral) or teeth < 1:
            raise InvalidDesign("rack_teeth", f"a rack needs a whole number of teeth >= 1, "
                                              f"got {teeth!r}")
        if teeth > MAX_RACK_TEETH:
            raise InvalidDesign("rack_teeth", f"{teeth} rack teeth are too many: a rack may have "
                                              f"at most {MAX_RACK_TEETH}")
        length = teeth * self.pitch_m
        if length > MAX_RACK_LENGTH_M:
            raise InvalidDesign("rack_teeth", f"{teeth} rack teeth of pitch {self.pitch_m * 1e3:.4g} mm "
                                              f"make a rack {length:.4g} m long, more than "
                                              f"{MAX_RACK_LENGTH_M:g} m; use at most "
                                              f"{int(MAX_RACK_LENGTH_M / self.pitch_m)} teeth")
        return int(teeth)

    def mating_rack_outline(self, teeth: int, base_m: float | None = None) -> np.ndarray:
        """Outline of a rack that meshes with gears cut by this cutter.

        The rack's pitch line is ``v = 0``; its ``teeth`` teeth stand
        ``ha m`` above it, its roots lie ``(ha + c) m`` below it, tooth
        centres at ``u = k p`` for ``k = 0 .. teeth - 1``, and a solid
        base runs down to ``-(ha + c) m - base_m``.

        Parameters
        ----------
        teeth : int
            Number of teeth, >= 1.
        base_m : float or None, m
            Base height under the roots, by default ``2 m``.

        Returns
        -------
        (k, 2) float, m
            Counter-clockwise ``(u, v)`` vertices.

        Raises
        ------
        InvalidDesign
            On ``rack_teeth`` (:meth:`check_rack_teeth`), on ``base_m`` for a
            base that is not positive.
        """
        self.check_rack_teeth(teeth)
        m = self.module_m
        base = 2.0 * m if base_m is None else require_positive("base_m", base_m, "rack base", "m")
        tan_a = math.tan(self.pressure_angle_rad)
        half = self.tooth_thickness_m / 2.0
        top, root = self.addendum_m, -self.dedendum_m
        p = self.pitch_m
        outline = [(-p / 2.0, root - base), ((teeth - 0.5) * p, root - base)]
        for k in reversed(range(teeth)):
            centre = k * p
            # Right to left along the top, so the outline stays counter-clockwise.
            outline += [(centre + p / 2.0, root) if k == teeth - 1 else None,
                        (centre + half - root * tan_a, root),
                        (centre + half - top * tan_a, top),
                        (centre - half + top * tan_a, top),
                        (centre - half + root * tan_a, root)]
        outline.append((-p / 2.0, root))
        return np.array([point for point in outline if point is not None], float)
