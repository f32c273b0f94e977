"""Standard involute spur gears and racks, made by the same rack generator.

A spur gear is the constant-ratio case: its pitch curve is the circle of
radius ``r = z m / 2`` and the rack rolled around it cuts involute flanks of
base radius ``r cos(alpha)``.  The gear is posed with a tooth centred on the
+x axis.  Its tooth thickness at any radius ``R`` between the base and tip
circles is the textbook

    t(R) = 2 R (t_p / (2 r) + inv(alpha) - inv(alpha_R)),
    cos(alpha_R) = r_b / R,  inv(x) = tan(x) - x,

with ``t_p = p / 2 - j / 2`` at the pitch circle (:func:`involute_thickness`),
which the test suite checks the cut profile against.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass

import numpy as np
from manifold3d import CrossSection, OpType

from gears.body import BodySpec, gear_body
from gears.rack import RackCutter
from gears.teeth import ToothedProfile, circle_curve, cut_teeth, single_contour
from gears.toothcheck import ToothReport, check_teeth
from geomtools.errors import InvalidDesign

__all__ = ["SpurGear", "involute_thickness", "spur_gear"]

#: Fewest teeth of a spur gear.
MIN_SPUR_TEETH = 6


def involute_thickness(radius_m, pitch_radius_m: float, pressure_angle_rad: float,
                       thickness_at_pitch_m: float) -> np.ndarray:
    """Textbook tooth thickness (chord of arc) at radii between base and tip, m."""
    radius = np.asarray(radius_m, float)
    base = pitch_radius_m * math.cos(pressure_angle_rad)
    alpha_r = np.arccos(np.clip(base / radius, -1.0, 1.0))
    inv_a = math.tan(pressure_angle_rad) - pressure_angle_rad
    return 2.0 * radius * (thickness_at_pitch_m / (2.0 * pitch_radius_m) + inv_a
                           - (np.tan(alpha_r) - alpha_r))


@dataclass(frozen=True, eq=False)
class SpurGear:
    """A cut spur gear and its checks."""

    teeth: int
    cutter: RackCutter
    profile: ToothedProfile
    outline: CrossSection
    tooth_reports: list[ToothReport]
    body_spec: BodySpec | None

    @property
    def pitch_radius_m(self) -> float:
        return self.teeth * self.cutter.module_m / 2.0

    @property
    def base_radius_m(self) -> float:
        return self.pitch_radius_m * math.cos(self.cutter.pressure_angle_rad)

    def outline_points(self) -> np.ndarray:
        return single_contour(self.outline, "spur gear outline")

    def body(self):
        if self.body_spec is None:
            raise InvalidDesign("body", "this spur gear was made without a body (thickness, bore)")
        return gear_body(self.outline, self.body_spec, "spur gear")

    def to_record(self) -> dict:
        under = [r.index for r in self.tooth_reports if r.undercut]
        pointed = [r.index for r in self.tooth_reports if r.pointed]
        return {
            "teeth": self.teeth,
            "module_m": self.cutter.module_m,
            "pressure_angle_rad": self.cutter.pressure_angle_rad,
            "pitch_radius_m": self.pitch_radius_m,
            "base_radius_m": self.base_radius_m,
            "tip_radius_m": self.pitch_radius_m + self.cutter.addendum_m,
            "root_radius_m": self.pitch_radius_m - self.cutter.dedendum_m,
            "tooth_thickness_at_pitch_m": self.cutter.tooth_thickness_m,
            "measured_thickness_at_pitch_m": float(np.mean([r.thickness_m for r in self.tooth_reports])),
            "tip_land_m": float(np.mean([r.tip_land_m for r in self.tooth_reports])),
            "undercut": bool(under),
            "pointed": bool(pointed),
            "min_teeth_without_undercut": math.ceil(
                2.0 * self.cutter.addendum_coef / math.sin(self.cutter.pressure_angle_rad) ** 2
                - 1e-9),
        }


def spur_gear(teeth: int, cutter: RackCutter, body: BodySpec | None = None,
              placements_per_pitch: int = 32) -> SpurGear:
    """Cut a spur gear of ``teeth`` teeth with ``cutter``.

    Raises
    ------
    InvalidDesign
        For ``teeth`` not a whole number >= :data:`MIN_SPUR_TEETH`, or a
        bore whose hub would reach the roots.
    """
    if isinstance(teeth, bool) or not isinstance(teeth, numbers.Integral):
        raise InvalidDesign("teeth", f"teeth must be a whole number, got {teeth!r}")
    if teeth < MIN_SPUR_TEETH:
        raise InvalidDesign("teeth", f"{teeth} teeth are too few: a spur gear needs at least "
                                     f"{MIN_SPUR_TEETH}")
    radius = teeth * cutter.module_m / 2.0
    samples = max(720, 36 * int(teeth))
    profile = cut_teeth(circle_curve(radius, samples), cutter, space_phase_m=cutter.pitch_m / 2.0,
                        placements_per_pitch=placements_per_pitch)
    outline = profile.section
    if body is not None and body.bore is not None:
        root = radius - cutter.dedendum_m
        if body.hub_radius_m > root:
            raise InvalidDesign("bore", f"the hub (radius {body.hub_radius_m * 1e3:.4g} mm: bore plus "
                                        f"wall) reaches past the root circle ({root * 1e3:.4g} mm); "
                                        f"use a smaller bore or thinner hub wall")
        outline = CrossSection.batch_boolean(
            [outline, CrossSection.circle(body.hub_radius_m, 96)], OpType.Add)
    reports = check_teeth(profile, single_contour(outline, "spur gear outline"))
    return SpurGear(teeth=int(teeth), cutter=cutter, profile=profile, outline=outline,
                    tooth_reports=reports, body_spec=body)
