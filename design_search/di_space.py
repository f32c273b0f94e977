"""The drag inducer's design space: what a search varies, in which ranges, under which limits.

The variables the rig varied:

- ``film``: ``semi-cylinder``, ``dome`` or ``flat`` (the rig's semi-cylinders
  and domes, and the flat plate of the catalogue);
- ``arch`` (semi-cylinder): ``short`` or ``long``;
- ``n_ribs`` (dome and flat; a semi-cylinder needs the two-rib frame);
- ``rim_m``: the rim segment's length, anywhere between the shortest and
  the longest rim the frame limits allow for the rib count (the rig took the
  largest-area rim).  The search draws ``rim_fraction`` from 0 to 1 across
  that interval, intersected with the range asked for, so every draw is a
  frame the limits accept;
- ``style``: the connection style, 1 (along a rib) or 2 (across).

Two continuous shape variables the rig held fixed, both built watertight by
the film code and both changing the cup's depth, which the uniform-flow
catalogue shows moves C_d (a hemispherical cup 1.42, a plate 1.17):

- ``dome_depth_ratio`` (dome): the dome's depth over the radius of the
  circle of the frame's area (1 on the rig, a hemisphere over a circle);
- ``arch_depth_ratio`` (semi-cylinder): the arch's depth over its
  half-width (1 on the rig, a half circle; a half ellipse otherwise).

A tilt of the cup about the rod was the other candidate; it is left out
because it moves the DI's sockets off the rod's axis, which the tail's
frame joints do not build.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

from drag_inducers.build import DIDesign
from drag_inducers.films import ARCH_DEPTH_RATIO_RANGE, FilmDesign, FilmKind
from drag_inducers.frame import FrameDesign
from drag_inducers.layout import ConnectionStyle
from drag_inducers.optimise import FrameLimits, optimise_frames, rim_interval
from drag_inducers.parts import TailDesign
from drag_inducers.rig import PUBLISHED_LIMITS, RIG_TAIL_RADIUS_M
from geomtools.errors import InvalidDesign
from geomtools.materials import get_material
from geomtools.units import UnitError, parse_quantity

__all__ = ["CHOICES", "DEFAULT_RANGES", "DISpace", "SECTION_DIAMETER_M", "VARIABLES", "a2_params", "read_variable"]

#: The frame's round section, metres (the rig's 2 mm).
SECTION_DIAMETER_M = 0.002
#: Room beyond the socket a style-1 tail keeps between two rim tips, metres:
#: the rim interval's end is a solver's point, not an exact one.
STYLE1_MARGIN_M = 1e-5

#: The choice variables and every value each may take.
CHOICES = {
    "film": ("semi-cylinder", "dome", "flat"),
    "arch": ("short", "long"),
    "style": (1, 2),
}
#: The numeric variables' default ranges: rib counts, metres (``rim_m``:
#: ``None`` for whatever the limits allow), and ratios.
DEFAULT_RANGES = {
    "n_ribs": (2, PUBLISHED_LIMITS.max_ribs),
    "rim_m": None,
    "dome_depth_ratio": (0.5, 1.5),
    "arch_depth_ratio": (0.5, 1.5),
}
#: Every variable a search of a drag inducer knows, in the tables' order.
VARIABLES = ("film", "arch", "n_ribs", "rim_m", "style", "dome_depth_ratio", "arch_depth_ratio")
#: The widest a ratio range may be made.
RATIO_LIMITS = {"dome_depth_ratio": (0.25, 3.0), "arch_depth_ratio": ARCH_DEPTH_RATIO_RANGE}


def _range(name: str, value) -> tuple[float, float]:
    low, high = value
    if not (math.isfinite(low) and math.isfinite(high)):
        raise InvalidDesign(name, f"{name} range must be finite numbers, got {low:g}:{high:g}")
    if low > high:
        raise InvalidDesign(name, f"{name} range is inverted: {low:g}:{high:g} (give low:high)")
    return float(low), float(high)


@dataclass(frozen=True)
class DISpace:
    """The designs a search may try.

    Parameters
    ----------
    limits : FrameLimits
        The frame's limits (the published ones by default: a 12 cm centre
        line, width and reach at most 5 cm, a rim of at least 2 mm, at most
        8 ribs).  ``min_tip_gap_m`` is raised to the frame's section so
        neighbouring rims never fuse.
    choices : dict
        Allowed values of each choice variable (a subset of :data:`CHOICES`).
    ranges : dict
        ``low, high`` of each numeric variable (see :data:`DEFAULT_RANGES`).
    tail_radius_m : float
        The tail's half length (5 cm on the rig).
    material : str
        The frames' material (the rig's Tough 2000 resin).

    Raises
    ------
    InvalidDesign
        An unknown variable or value, an empty or inverted range, limits no
        design can meet; the message quotes the values.
    """

    limits: FrameLimits = PUBLISHED_LIMITS
    choices: dict = field(default_factory=lambda: dict(CHOICES))
    ranges: dict = field(default_factory=lambda: dict(DEFAULT_RANGES))
    tail_radius_m: float = RIG_TAIL_RADIUS_M
    material: str = "tough-2000"

    def __post_init__(self):
        limits = self.limits
        if limits.min_tip_gap_m < SECTION_DIAMETER_M:
            limits = replace(limits, min_tip_gap_m=SECTION_DIAMETER_M)
        object.__setattr__(self, "limits", limits)
        choices = {}
        for name, allowed in CHOICES.items():
            given = tuple(self.choices.get(name, allowed))
            unknown = [v for v in given if v not in allowed]
            if unknown:
                raise InvalidDesign(name, f"{name} may be {', '.join(map(str, allowed))}; got {unknown[0]!r}")
            if not given:
                raise InvalidDesign(name, f"{name} needs at least one of {', '.join(map(str, allowed))}")
            choices[name] = tuple(dict.fromkeys(given))
        for name in self.choices:
            if name not in CHOICES:
                raise InvalidDesign(name, f"{name!r} is no choice variable; choices: {', '.join(CHOICES)}")
        object.__setattr__(self, "choices", choices)
        ranges = dict(DEFAULT_RANGES)
        for name, value in self.ranges.items():
            if name not in DEFAULT_RANGES:
                raise InvalidDesign(name, f"{name!r} is no numeric variable; numeric: {', '.join(DEFAULT_RANGES)}")
            ranges[name] = None if value is None else _range(name, value)
        ribs = ranges["n_ribs"]
        if ribs[0] != int(ribs[0]) or ribs[1] != int(ribs[1]) or ribs[0] < 2:
            raise InvalidDesign("n_ribs", f"n_ribs range must be whole numbers from 2, got {ribs[0]:g}:{ribs[1]:g}")
        if ribs[1] > limits.max_ribs:
            raise InvalidDesign("n_ribs", f"n_ribs range {ribs[0]:g}:{ribs[1]:g} reaches past the limits' "
                                          f"{limits.max_ribs} ribs")
        ranges["n_ribs"] = (int(ribs[0]), int(ribs[1]))
        for name, (low_limit, high_limit) in RATIO_LIMITS.items():
            low, high = ranges[name]
            if low < low_limit or high > high_limit:
                raise InvalidDesign(name, f"{name} range {low:g}:{high:g} must lie within "
                                          f"{low_limit:g}:{high_limit:g}")
        object.__setattr__(self, "ranges", ranges)
        if not self.rib_counts():
            raise InvalidDesign("limits", self._no_design())

    # ------------------------------------------------------------ the frames

    def rim_range(self, n_ribs: int, style: int = 2) -> tuple[float, float] | None:
        """The rims, metres, both the limits and the asked range allow for ``n_ribs`` in ``style``; None for none.

        Style 1 runs the tail's socket between two rim tips (more than two
        ribs): the tips must leave the socket room (``TailDesign.check_frame``),
        which shortens the longest rim.
        """
        limits = self.limits
        if int(style) == 1 and n_ribs > 2:
            tail = TailDesign(tail_radius_m=self.tail_radius_m)
            need = SECTION_DIAMETER_M + 2 * tail.socket_outer_radius_m + STYLE1_MARGIN_M
            limits = replace(limits, min_tip_gap_m=max(limits.min_tip_gap_m, need))
        allowed = rim_interval(n_ribs, limits)
        if allowed is None:
            return None
        low, high = allowed
        asked = self.ranges["rim_m"]
        if asked is not None:
            low, high = max(low, asked[0]), min(high, asked[1])
        return (low, high) if low <= high else None

    def films_for(self, n_ribs: int) -> tuple[str, ...]:
        """The allowed films a frame of ``n_ribs`` ribs may carry."""
        return tuple(f for f in self.choices["film"] if f != "semi-cylinder" or n_ribs == 2)

    def rib_counts(self) -> tuple[int, ...]:
        """The rib counts in range with an allowed rim (in some allowed style) and an allowed film."""
        low, high = self.ranges["n_ribs"]
        return tuple(n for n in range(low, high + 1)
                     if any(self.rim_range(n, style) is not None for style in self.choices["style"])
                     and self.films_for(n))

    def _no_design(self) -> str:
        low, high = self.ranges["n_ribs"]
        lim = self.limits
        parts = [f"n_ribs {low}:{high}", f"films {', '.join(self.choices['film'])}",
                 f"frame length {lim.frame_length_m * 1e3:.4g} mm"]
        if lim.max_width_m is not None:
            parts.append(f"width <= {lim.max_width_m * 1e3:.4g} mm")
        if lim.max_reach_m is not None:
            parts.append(f"reach <= {lim.max_reach_m * 1e3:.4g} mm")
        if self.ranges["rim_m"] is not None:
            parts.append(f"rim {self.ranges['rim_m'][0] * 1e3:.4g}:{self.ranges['rim_m'][1] * 1e3:.4g} mm")
        return "no design meets " + ", ".join(parts) + " (no rib count leaves a rim and a film)"

    # ------------------------------------------------------------ trials

    def suggest(self, trial) -> DIDesign:
        """The design an Optuna trial draws (define by run: each film asks only its own variables).

        Raises
        ------
        InvalidDesign
            A draw the design's own checks refuse (the trial fails with it).
        """
        film = trial.suggest_categorical("film", list(self.choices["film"]))
        if film == "semi-cylinder":
            n_ribs = 2
            arch = trial.suggest_categorical("arch", list(self.choices["arch"]))
            low, high = self.ranges["arch_depth_ratio"]
            ratio = trial.suggest_float("arch_depth_ratio", low, high)
            film_design = FilmDesign(FilmKind.SEMI_CYLINDER, arch, arch_depth_ratio=ratio)
        else:
            counts = [n for n in self.rib_counts() if film in self.films_for(n)]
            if not counts:
                raise InvalidDesign("film", f"no rib count in range carries a {film} film")
            n_ribs = trial.suggest_int("n_ribs", min(counts), max(counts))
            if n_ribs not in counts:
                raise InvalidDesign("n_ribs", f"{n_ribs} ribs leave no rim within the limits")
            film_design = None
        style = trial.suggest_categorical("style", list(self.choices["style"]))
        rims = self.rim_range(n_ribs, style)
        if rims is None:
            raise InvalidDesign("style", f"{n_ribs} ribs in style {style} leave no rim within the limits")
        fraction = trial.suggest_float("rim_fraction", 0.0, 1.0)
        rim = rims[0] + fraction * (rims[1] - rims[0])
        frame = FrameDesign(n_ribs=n_ribs, rim_m=rim, frame_length_m=self.limits.frame_length_m,
                            section_diameter_m=SECTION_DIAMETER_M)
        if film == "dome":
            low, high = self.ranges["dome_depth_ratio"]
            ratio = trial.suggest_float("dome_depth_ratio", low, high)
            film_design = FilmDesign(FilmKind.DOME, dome_depth_m=ratio * math.sqrt(frame.frontal_area_m2 / math.pi))
        elif film == "flat":
            film_design = FilmDesign(FilmKind.FLAT)
        return DIDesign(frame=frame, film=film_design, style=ConnectionStyle.parse(style),
                        tail=TailDesign(tail_radius_m=self.tail_radius_m), material=get_material(self.material))

    def to_record(self) -> dict:
        lim = self.limits
        return {"limits": lim.to_record(), "choices": {k: list(v) for k, v in self.choices.items()},
                "ranges": {k: (list(v) if v is not None else None) for k, v in self.ranges.items()},
                "tail_radius_m": self.tail_radius_m, "material": self.material}


def a2_params(space: DISpace) -> dict | None:
    """The trial parameters of the rig's design a.2 (two ribs, short-arch semi-cylinder,
    style 2, the largest-area rim), or None when the space does not hold it."""
    if "semi-cylinder" not in space.choices["film"] or "short" not in space.choices["arch"] \
            or 2 not in space.choices["style"]:
        return None
    rims = space.rim_range(2, 2)
    low, high = space.ranges["arch_depth_ratio"]
    if rims is None or not low <= 1.0 <= high:
        return None
    best = optimise_frames(space.limits).candidates[0]
    if not best.feasible or not rims[0] <= best.rim_m <= rims[1]:
        return None
    fraction = 0.0 if rims[1] == rims[0] else (best.rim_m - rims[0]) / (rims[1] - rims[0])
    return {"film": "semi-cylinder", "arch": "short", "arch_depth_ratio": 1.0, "rim_fraction": fraction, "style": 2}


def read_variable(name: str, value, length_unit: str = "m") -> tuple[str, tuple]:
    """A variable's allowed values as a user writes them: ``("choices", values)`` or ``("range", (low, high))``.

    Choices are a list or comma-separated text (``"dome,flat"``, styles as
    numbers); a range is ``"LOW:HIGH"`` (or one value, held there), a rim
    with a unit (``"5mm:20mm"``; a bare number in ``length_unit``).

    Raises
    ------
    InvalidDesign
        On field ``name``: an unknown variable, or values that do not read.
    """
    if name in CHOICES:
        items = value if isinstance(value, (list, tuple)) else [v for v in str(value).split(",")]
        items = [v.strip() if isinstance(v, str) else v for v in items]
        items = [v for v in items if v != ""]
        if name == "style":
            try:
                items = [int(v) for v in items]
            except (TypeError, ValueError):
                raise InvalidDesign(name, f"style takes 1, 2 or both, got {value!r}") from None
        return "choices", tuple(items)
    if name not in DEFAULT_RANGES:
        raise InvalidDesign(name, f"{name!r} is no variable of the search; variables: {', '.join(VARIABLES)}")
    text = str(value)
    low, colon, high = text.partition(":")
    if not colon:
        high = low

    def number(part: str):
        try:
            if name == "n_ribs":
                return int(part)
            if name == "rim_m":
                return parse_quantity(part, "length", length_unit)
            return float(part)
        except (ValueError, UnitError) as exc:
            raise InvalidDesign(name, f"{name} takes {'whole numbers' if name == 'n_ribs' else 'numbers'} "
                                      f"LOW:HIGH, got {text!r} ({exc})") from None

    return "range", (number(low.strip()), number(high.strip()))
