"""The gear pair's design space: transmission and teeth varied together, within an envelope.

A point of the space is a linear pair ``Gr(theta) = G0 - R theta`` over a
driving turn ``Theta``, with ``G0`` and ``R`` derived from the margin ``rho``
as ``gears design`` derives them (:func:`gears.requirements.rotational_profile`:
``G0 = (Theta + rho) R``, ``R = 1 / (Theta / 2 + rho)``), cut with teeth:

- ``margin_rad``: the margin ``rho`` (continuous);
- ``turn_rad``: the driving turn ``Theta`` actually used (continuous, at
  most one revolution);
- ``centre_distance_m``: up to the envelope's largest (continuous);
- ``teeth``: pitches along the driving pitch curve (whole numbers);
- ``pressure_angle_deg``: one of the rack's listed angles (choices);
- ``addendum_coef``: the rack's addendum over the module (continuous);
- ``hub_wall_m``: material between the bore's corners and the hub's rim
  (continuous; the bore itself is what the shaft needs and is fixed).

The face width is not drawn: it changes no 2D geometry and so neither the
meshing nor the as-cut stroke, only the teeth's root stress, which goes as
one over the width (:mod:`gears.choose`).  Each candidate is rated at the
envelope's largest width and given the thinnest width, on a grid of
:data:`WIDTH_STEP_M`, that reaches the minimum safety factor
(:mod:`design_search.gear_search`).  Profile shift is not a variable: the
rack generator (:mod:`gears.rack`) cuts with the rack's pitch line on the
pitch curve and has no shift.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass, field

from gears import limits
from gears.body import BodySpec, Bore
from gears.rack import PRESSURE_ANGLE_RANGE_DEG
from gears.requirements import margin_range_rad
from geomtools.errors import InvalidDesign

__all__ = ["CHOICES", "DEFAULT_RANGES", "RANGE_VARIABLES", "VARIABLES", "WIDTH_STEP_M", "GearSpace", "GearPoint"]

#: The numeric variables, SI, in the tables' order.
RANGE_VARIABLES = ("margin_rad", "turn_rad", "centre_distance_m", "teeth", "addendum_coef", "hub_wall_m")
#: Every variable a gear search draws, in the tables' order.
VARIABLES = ("margin_rad", "turn_rad", "centre_distance_m", "teeth", "pressure_angle_deg", "addendum_coef",
             "hub_wall_m")
#: Default choices of the choice variable (the spec's standard angles).
CHOICES = {"pressure_angle_deg": (14.5, 20.0)}
#: Default ranges; ``None`` for one the envelope sets (the margin from the
#: least the turn allows, the centre distance up to the envelope's largest).
DEFAULT_RANGES = {
    "margin_rad": None,
    "turn_rad": (math.pi, 2.0 * math.pi),
    "centre_distance_m": None,
    "teeth": (12, 40),
    "addendum_coef": (0.8, 1.0),
    "hub_wall_m": (1e-3, 3e-3),
}
#: The largest margin of the default range, rad: past it the ratio falls by
#: less than about a fifth over a turn (``rho = 3``: 1.48 to 0.49 at the ends
#: of a whole turn), hardly a CVT.
DEFAULT_MAX_MARGIN_RAD = 3.0
#: The smallest centre distance of the default range, as a share of the largest.
DEFAULT_MIN_CENTRE_SHARE = 0.5
#: The face widths a candidate is given, m: multiples of this.
WIDTH_STEP_M = 0.1e-3


def _range(name: str, value) -> tuple[float, float]:
    try:
        low, high = (float(v) for v in value)
    except (TypeError, ValueError):
        raise InvalidDesign(name, f"{name} range must be two numbers LOW:HIGH, got {value!r}") from None
    if not (math.isfinite(low) and math.isfinite(high)):
        raise InvalidDesign(name, f"{name} range must be finite numbers, got {low:g}:{high:g}")
    if low > high:
        raise InvalidDesign(name, f"{name} range is inverted: {low:g}:{high:g} (give LOW:HIGH)")
    return low, high


def _within(name: str, span: tuple[float, float], bounds: tuple[float, float], scale: float = 1.0,
            unit: str = "") -> None:
    low, high = span
    if low < bounds[0] * (1.0 - 1e-12) or high > bounds[1] * (1.0 + 1e-12):
        raise InvalidDesign(name, f"{name} range {low * scale:.4g}:{high * scale:.4g}{unit} must lie within "
                                  f"{bounds[0] * scale:.4g}:{bounds[1] * scale:.4g}{unit}")


@dataclass(frozen=True)
class GearPoint:
    """One point of the space (SI units, the pressure angle in degrees as drawn)."""

    margin_rad: float
    turn_rad: float
    centre_distance_m: float
    teeth: int
    pressure_angle_deg: float
    addendum_coef: float
    hub_wall_m: float

    def to_record(self) -> dict:
        return {name: getattr(self, name) for name in VARIABLES}


@dataclass(frozen=True)
class GearSpace:
    """The pairs a search may try, inside an envelope.

    Parameters
    ----------
    max_centre_distance_m : float, m
        The largest centre distance the envelope allows.
    thickness_max_m : float, m
        The largest face width.
    bore : Bore
        The shaft hole each gear needs (with its print clearance).
    ranges : dict
        ``(low, high)`` of each numeric variable (:data:`DEFAULT_RANGES`;
        ``teeth`` whole numbers, the rest SI).
    choices : dict
        ``pressure_angle_deg``: the angles to try.
    min_face_width_m : float, m
        The thinnest face width a candidate may be given.
    backlash_m, chamfer_m, hub_length_m : float, m
        Shared by every candidate (as ``gears build`` takes them).

    Raises
    ------
    InvalidDesign
        On the field at fault, quoting the values: an unknown variable, an
        inverted or empty range, a range outside what a pair may have
        (:mod:`gears.limits`, the margins the turn allows), a centre distance
        range past the envelope, a face width the body refuses.
    """

    max_centre_distance_m: float
    thickness_max_m: float
    bore: Bore
    ranges: dict = field(default_factory=dict)
    choices: dict = field(default_factory=dict)
    min_face_width_m: float = 1e-3
    backlash_m: float = 0.1e-3
    chamfer_m: float = 0.3e-3
    hub_length_m: float = 2e-3

    def __post_init__(self):
        if not isinstance(self.bore, Bore):
            raise InvalidDesign("bore", f"bore must be a Bore, got {type(self.bore).__name__}")
        a_max = float(self.max_centre_distance_m)
        _within("max_centre_distance_m", (a_max, a_max), limits.CENTRE_DISTANCE_RANGE_M, 1e3, " mm")
        # Both ends of the face widths must make a body (its chamfer under a third of the width).
        BodySpec(self.thickness_max_m, self.bore, chamfer_m=self.chamfer_m, hub_length_m=self.hub_length_m)
        if self.min_face_width_m > self.thickness_max_m:
            raise InvalidDesign("thickness_max_m", f"the largest face width {self.thickness_max_m * 1e3:.4g} mm is "
                                                   f"under the thinnest a candidate may have, "
                                                   f"{self.min_face_width_m * 1e3:.4g} mm")
        BodySpec(self.min_face_width_m, self.bore, chamfer_m=self.chamfer_m, hub_length_m=self.hub_length_m)
        unknown = sorted(set(self.ranges) - set(DEFAULT_RANGES))
        if unknown:
            raise InvalidDesign(unknown[0], f"{unknown[0]!r} is no numeric variable; numeric: "
                                            f"{', '.join(RANGE_VARIABLES)}")
        ranges = {**DEFAULT_RANGES, **{k: v for k, v in self.ranges.items() if v is not None}}
        out = {}
        turn = _range("turn_rad", ranges["turn_rad"])
        _within("turn_rad", turn, (1e-3, limits.MAX_TURN_RAD), 180.0 / math.pi, " deg")
        out["turn_rad"] = turn
        # The margins every turn of the range allows: at least the least the shortest turn needs
        # (it grows with the turn) ... at most the shortest turn.
        least = margin_range_rad(turn[1])[0]
        most = margin_range_rad(turn[0])[1]
        margin = ranges["margin_rad"] or (least, min(most, DEFAULT_MAX_MARGIN_RAD))
        out["margin_rad"] = _range("margin_rad", margin)
        _within("margin_rad", out["margin_rad"], (least, most), 1.0, " rad")
        centre = ranges["centre_distance_m"] or (DEFAULT_MIN_CENTRE_SHARE * a_max, a_max)
        out["centre_distance_m"] = _range("centre_distance_m", centre)
        _within("centre_distance_m", out["centre_distance_m"], (limits.CENTRE_DISTANCE_RANGE_M[0], a_max), 1e3,
                " mm")
        teeth = _range("teeth", ranges["teeth"])
        if teeth[0] != int(teeth[0]) or teeth[1] != int(teeth[1]):
            raise InvalidDesign("teeth", f"teeth range must be whole numbers, got {teeth[0]:g}:{teeth[1]:g}")
        _within("teeth", teeth, (limits.MIN_TEETH, limits.MAX_TEETH))
        out["teeth"] = (int(teeth[0]), int(teeth[1]))
        out["addendum_coef"] = _range("addendum_coef", ranges["addendum_coef"])
        _within("addendum_coef", out["addendum_coef"], (0.1, 2.0))
        out["hub_wall_m"] = _range("hub_wall_m", ranges["hub_wall_m"])
        _within("hub_wall_m", out["hub_wall_m"], (limits.MIN_HUB_WALL_M, limits.MAX_BODY_LENGTH_M), 1e3, " mm")
        object.__setattr__(self, "ranges", out)
        unknown = sorted(set(self.choices) - set(CHOICES))
        if unknown:
            raise InvalidDesign(unknown[0], f"{unknown[0]!r} is no choice variable; choices: {', '.join(CHOICES)}")
        angles = tuple(dict.fromkeys(float(a) for a in self.choices.get("pressure_angle_deg",
                                                                         CHOICES["pressure_angle_deg"])))
        if not angles:
            raise InvalidDesign("pressure_angle_rad", "give at least one pressure angle")
        low, high = PRESSURE_ANGLE_RANGE_DEG
        for angle in angles:
            if not (math.isfinite(angle) and low <= angle <= high):
                raise InvalidDesign("pressure_angle_rad", f"pressure angle {angle:g} deg is outside {low:g} to "
                                                          f"{high:g} deg")
        object.__setattr__(self, "choices", {"pressure_angle_deg": angles})
        # The two pitch radii add up to the centre distance and each must clear the hub
        # (bore, wall) with a tooth's root: two hubs wider than the largest centre
        # distance leave no pair that fits.
        hub = self.body(self.ranges["hub_wall_m"][0]).hub_radius_m
        a_high = self.ranges["centre_distance_m"][1]
        if 2.0 * hub >= a_high:
            raise InvalidDesign("max_centre_distance_m", f"no pair fits: two hubs of radius {hub * 1e3:.4g} mm "
                                                         f"(bore {self.bore.describe()}, wall "
                                                         f"{self.ranges['hub_wall_m'][0] * 1e3:.4g} mm) need "
                                                         f"more than the centre distance "
                                                         f"{a_high * 1e3:.4g} mm, with no room for teeth")

    def body(self, hub_wall_m: float, face_width_m: float | None = None) -> BodySpec:
        """The body of a candidate: the envelope's bore, ``hub_wall_m``, the face width (largest by default)."""
        width = self.thickness_max_m if face_width_m is None else face_width_m
        return BodySpec(width, self.bore, hub_wall_m=hub_wall_m, hub_length_m=self.hub_length_m,
                        chamfer_m=self.chamfer_m)

    def face_width_for(self, safety_at_max: float, min_safety: float) -> float:
        """The thinnest width on the :data:`WIDTH_STEP_M` grid whose safety factor reaches ``min_safety``,
        given the one at :attr:`thickness_max_m` (it goes as the width); the largest width when none does."""
        needed = self.thickness_max_m * min_safety / safety_at_max
        steps = math.ceil(needed / WIDTH_STEP_M - 1e-9)
        width = max(self.min_face_width_m, steps * WIDTH_STEP_M)
        return min(width, self.thickness_max_m)

    def suggest(self, trial) -> GearPoint:
        """The point an Optuna trial draws (every variable, each in its range)."""
        r = self.ranges

        def real(name):
            low, high = r[name]
            return low if low == high else trial.suggest_float(name, low, high)

        low, high = r["teeth"]
        teeth = low if low == high else trial.suggest_int("teeth", low, high)
        angles = self.choices["pressure_angle_deg"]
        angle = angles[0] if len(angles) == 1 else trial.suggest_categorical("pressure_angle_deg", list(angles))
        return GearPoint(margin_rad=real("margin_rad"), turn_rad=real("turn_rad"),
                         centre_distance_m=real("centre_distance_m"), teeth=int(teeth),
                         pressure_angle_deg=float(angle), addendum_coef=real("addendum_coef"),
                         hub_wall_m=real("hub_wall_m"))

    def point(self, values: dict) -> GearPoint:
        """The point of ``values`` (a trial's parameters), the variables held fixed filled in."""
        fixed = {name: span[0] for name, span in self.ranges.items() if span[0] == span[1]}
        if len(self.choices["pressure_angle_deg"]) == 1:
            fixed["pressure_angle_deg"] = self.choices["pressure_angle_deg"][0]
        merged = {**fixed, **values}
        missing = [name for name in VARIABLES if name not in merged]
        if missing:
            raise InvalidDesign(missing[0], f"the point lacks {', '.join(missing)}")
        teeth = merged["teeth"]
        if isinstance(teeth, bool) or not isinstance(teeth, numbers.Real) or teeth != int(teeth):
            raise InvalidDesign("teeth", f"teeth must be a whole number, got {teeth!r}")
        return GearPoint(**{**{k: float(merged[k]) for k in VARIABLES}, "teeth": int(teeth)})

    def to_record(self) -> dict:
        return {"max_centre_distance_m": self.max_centre_distance_m, "thickness_max_m": self.thickness_max_m,
                "bore": self.bore.describe(), "bore_clearance_m": self.bore.clearance_m,
                "ranges": {k: list(v) for k, v in self.ranges.items()},
                "choices": {k: list(v) for k, v in self.choices.items()},
                "min_face_width_m": self.min_face_width_m, "backlash_m": self.backlash_m,
                "chamfer_m": self.chamfer_m, "hub_length_m": self.hub_length_m}
