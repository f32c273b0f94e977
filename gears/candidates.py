"""The candidates of a gear-pair search: the grid of values tried, a row per candidate, the rule.

A *candidate* is one combination of the :class:`CandidateGrid`: a tooth
count, a pressure angle, an addendum coefficient and a face width
(:func:`gears.choose.choose_pair` builds and rates them); a
:class:`Candidate` is its row, with what the search found.

The ranking rule (:data:`RANKING_RULE`), applied to the candidates that
mesh, best first:

1. those whose minimum safety factor reaches the required one; if none
   does, the highest safety factor decides first (the widest face, the
   strongest teeth: the nearest to a usable pair);
2. the longest working range (the turn the pair drives through is the
   stroke it delivers); ranges within :data:`RANGE_TIE_REL` of the longest
   count as equally long: that is a few of the meshing check's samples (16 a
   pitch), and the stretch lost lies at an end of the turn;
3. the thinnest face width: among pairs strong enough and turning as far,
   the lightest and the one with the least inertia for the leg;
4. the fewest undercut teeth on both gears: an undercut flank is thinner at
   the root and shortens the contact, even where the safety factor (which
   is computed on the cut outline, undercut included) still passes;
5. the highest minimum safety factor;
6. the order of the grid (fewer teeth, then the first pressure angle and
   addendum as given).

The best of all is the first; the others are ranked by applying the rule
again to those left.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Sequence
from dataclasses import dataclass, replace

from gears.limits import MAX_BODY_LENGTH_M, MAX_TEETH, MIN_TEETH, MIN_THICKNESS_M
from gears.rack import PRESSURE_ANGLE_RANGE_DEG
from geomtools.errors import InvalidDesign
from geomtools.validate import require_finite

__all__ = ["CANDIDATE_COLUMNS", "DEFAULT_ADDENDA", "DEFAULT_PRESSURE_ANGLES_DEG", "DEFAULT_TEETH",
           "DEFAULT_WIDTH_SHARES", "MAX_GEOMETRIES", "MAX_WIDTHS", "RANGE_TIE_REL", "RANKING_RULE",
           "Candidate", "CandidateGrid", "rank_candidates"]

#: Tooth counts, pressure angles and addendum coefficients tried by default.
DEFAULT_TEETH = (14, 16, 18, 20, 24)
DEFAULT_PRESSURE_ANGLES_DEG = (14.5, 20.0, 25.0)
#: Full depth and a stub tooth (shorter, stronger at the root, less undercut).
DEFAULT_ADDENDA = (1.0, 0.8)
#: Face widths tried by default, as shares of the largest allowed.
DEFAULT_WIDTH_SHARES = (0.5, 0.75, 1.0)

#: Working ranges shorter than the longest by at most this share of it count
#: as equally long: 2 % of a 300-degree working range is 6 degrees, a few of
#: the meshing check's samples (16 a pitch).
RANGE_TIE_REL = 0.02

#: Most tooth geometries (count x angle x addendum) a search may build; each
#: is a full cut and meshing check.
MAX_GEOMETRIES = 60
#: Most face widths a search may rate.
MAX_WIDTHS = 12

#: The ranking rule in words (module notes), for the help and the record.
RANKING_RULE = (
    "only candidates that mesh are ranked",
    "those reaching the required minimum safety factor first (if none does, the highest "
    "safety factor first)",
    f"then the longest working range (within {RANGE_TIE_REL:.0%} of the longest counts as "
    f"equal)",
    "then the thinnest face width",
    "then the fewest undercut teeth (both gears)",
    "then the highest minimum safety factor",
    "then the order of the grid",
)


#: Columns of ``candidates.csv``.
CANDIDATE_COLUMNS = ("rank", "teeth", "pressure_angle_deg", "addendum_coef", "face_width_mm",
                     "module_mm", "meshes", "working_from_deg", "working_to_deg",
                     "working_range_deg", "min_safety_factor", "weakest_tooth",
                     "weakest_theta_deg", "undercut_driving", "undercut_driven", "reason")


def _tuple(name: str, values, what: str) -> tuple:
    if isinstance(values, (str, bytes)) or not isinstance(values, Sequence) or not values:
        raise InvalidDesign(name, f"{what} must be a non-empty list, got {values!r}")
    values = tuple(values)
    if len(set(values)) != len(values):
        doubled = sorted({v for v in values if values.count(v) > 1})
        raise InvalidDesign(name, f"{what} lists {', '.join(f'{v:g}' for v in doubled)} more "
                                  f"than once")
    return values


@dataclass(frozen=True)
class CandidateGrid:
    """The values a search tries (SI units).

    Parameters
    ----------
    teeth : tuple of int
        Pitches along the driving curve, each :data:`~gears.limits.MIN_TEETH`
        to :data:`~gears.limits.MAX_TEETH`.
    pressure_angles_rad : tuple of float, rad
        Each within :data:`~gears.rack.PRESSURE_ANGLE_RANGE_DEG`.
    addendum_coefs : tuple of float
        Each in ``(0, 2]``.
    face_widths_m : tuple of float, m
        Each :data:`~gears.limits.MIN_THICKNESS_M` to
        :data:`~gears.limits.MAX_BODY_LENGTH_M`; at most :data:`MAX_WIDTHS`.

    Raises
    ------
    InvalidDesign
        On the field at fault: an empty or doubled list, a value out of its
        range (quoted), or more than :data:`MAX_GEOMETRIES` tooth geometries.
    """

    teeth: tuple[int, ...]
    pressure_angles_rad: tuple[float, ...]
    addendum_coefs: tuple[float, ...]
    face_widths_m: tuple[float, ...]

    def __post_init__(self) -> None:
        teeth = _tuple("teeth", self.teeth, "the tooth counts")
        for value in teeth:
            if isinstance(value, bool) or not isinstance(value, numbers.Integral):
                raise InvalidDesign("teeth", f"tooth count {value!r} is not a whole number")
            if not MIN_TEETH <= value <= MAX_TEETH:
                raise InvalidDesign("teeth", f"tooth count {value} is outside {MIN_TEETH} to "
                                             f"{MAX_TEETH}")
        low, high = PRESSURE_ANGLE_RANGE_DEG
        angles = tuple(require_finite("pressure_angle_rad", v, "a pressure angle")
                       for v in _tuple("pressure_angle_rad", self.pressure_angles_rad,
                                       "the pressure angles"))
        for value in angles:
            if not math.radians(low) - 1e-12 <= value <= math.radians(high) + 1e-12:
                raise InvalidDesign("pressure_angle_rad", f"pressure angle {math.degrees(value):.4g} "
                                                          f"deg is outside {low:g} to {high:g} deg")
        addenda = tuple(require_finite("addendum_coef", v, "an addendum coefficient")
                        for v in _tuple("addendum_coef", self.addendum_coefs,
                                        "the addendum coefficients"))
        for value in addenda:
            if not 0.0 < value <= 2.0:
                raise InvalidDesign("addendum_coef", f"addendum coefficient {value:g} is outside "
                                                     f"(0, 2]")
        widths = tuple(require_finite("thickness_m", v, "a face width")
                       for v in _tuple("thickness_m", self.face_widths_m, "the face widths"))
        for value in widths:
            if not MIN_THICKNESS_M <= value <= MAX_BODY_LENGTH_M:
                raise InvalidDesign("thickness_m", f"face width {value * 1e3:.4g} mm is outside "
                                                   f"{MIN_THICKNESS_M * 1e3:g} mm to "
                                                   f"{MAX_BODY_LENGTH_M * 1e3:g} mm")
        if len(widths) > MAX_WIDTHS:
            raise InvalidDesign("thickness_m", f"{len(widths)} face widths are more than the "
                                               f"{MAX_WIDTHS} a search rates")
        count = len(teeth) * len(angles) * len(addenda)
        if count > MAX_GEOMETRIES:
            raise InvalidDesign("teeth", f"{len(teeth)} tooth counts x {len(angles)} pressure "
                                         f"angles x {len(addenda)} addenda make {count} pairs to "
                                         f"build, more than the {MAX_GEOMETRIES} a search builds")
        object.__setattr__(self, "teeth", tuple(int(v) for v in teeth))
        object.__setattr__(self, "pressure_angles_rad", angles)
        object.__setattr__(self, "addendum_coefs", addenda)
        object.__setattr__(self, "face_widths_m", tuple(sorted(widths)))

    @classmethod
    def default(cls, thickness_max_m: float, teeth=DEFAULT_TEETH,
                pressure_angles_deg=DEFAULT_PRESSURE_ANGLES_DEG, addendum_coefs=DEFAULT_ADDENDA,
                face_widths_m=None) -> CandidateGrid:
        """The grid of the defaults, face widths ``DEFAULT_WIDTH_SHARES`` of
        ``thickness_max_m`` unless ``face_widths_m`` is given (each at most
        ``thickness_max_m``)."""
        top = require_finite("thickness_m", thickness_max_m, "the largest face width")
        if face_widths_m is None:
            face_widths_m = tuple(top * share for share in DEFAULT_WIDTH_SHARES)
        for value in face_widths_m:
            if isinstance(value, numbers.Real) and value > top * (1.0 + 1e-12):
                raise InvalidDesign("thickness_m", f"face width {value * 1e3:.4g} mm is above the "
                                                   f"largest allowed, {top * 1e3:.4g} mm")
        angles = tuple(math.radians(require_finite("pressure_angle_rad", v, "a pressure angle"))
                       for v in pressure_angles_deg)
        return cls(tuple(teeth), angles, tuple(addendum_coefs), tuple(face_widths_m))

    @property
    def geometries(self) -> list[tuple[int, float, float]]:
        """``(teeth, pressure_angle_rad, addendum_coef)`` of every pair to build, in order."""
        return [(z, alpha, ha) for z in self.teeth for alpha in self.pressure_angles_rad
                for ha in self.addendum_coefs]

    def to_record(self) -> dict:
        return {"teeth": list(self.teeth), "pressure_angles_rad": list(self.pressure_angles_rad),
                "addendum_coefs": list(self.addendum_coefs),
                "face_widths_m": list(self.face_widths_m)}


@dataclass(frozen=True)
class Candidate:
    """One row of the table: a tooth geometry at one face width, and what it gave.

    ``module_m`` is None when the design was refused; ``working_range_rad``,
    ``min_safety_factor`` and the weakest tooth are None unless the pair
    meshes and was rated; the undercut counts are None unless it was built.
    ``reason`` says why a candidate is not ranked ("" when it is).
    """

    teeth: int
    pressure_angle_rad: float
    addendum_coef: float
    face_width_m: float
    module_m: float | None = None
    meshes: bool = False
    working_range_rad: tuple[float, float] | None = None
    min_safety_factor: float | None = None
    weakest_tooth: dict | None = None
    weakest_theta_rad: float | None = None
    undercut_driving: int | None = None
    undercut_driven: int | None = None
    reason: str = ""
    rank: int | None = None
    order: int = 0

    @property
    def rankable(self) -> bool:
        return self.meshes and self.min_safety_factor is not None and self.working_range_rad is not None

    @property
    def working_span_rad(self) -> float | None:
        if self.working_range_rad is None:
            return None
        return self.working_range_rad[1] - self.working_range_rad[0]

    @property
    def undercut_teeth(self) -> int | None:
        if self.undercut_driving is None or self.undercut_driven is None:
            return None
        return self.undercut_driving + self.undercut_driven

    @property
    def label(self) -> str:
        """``20 teeth, 14.5 deg, addendum 1, 6 mm wide``."""
        return (f"{self.teeth} teeth, {math.degrees(self.pressure_angle_rad):.4g} deg, addendum "
                f"{self.addendum_coef:g}, {self.face_width_m * 1e3:.4g} mm wide")

    def to_record(self) -> dict:
        return {
            "rank": self.rank,
            "teeth": self.teeth,
            "pressure_angle_rad": self.pressure_angle_rad,
            "addendum_coef": self.addendum_coef,
            "face_width_m": self.face_width_m,
            "module_m": self.module_m,
            "meshes": self.meshes,
            "working_range_rad": list(self.working_range_rad) if self.working_range_rad else None,
            "working_span_rad": self.working_span_rad,
            "min_safety_factor": self.min_safety_factor,
            "weakest_tooth": self.weakest_tooth,
            "weakest_theta_rad": self.weakest_theta_rad,
            "undercut_teeth": {"driving": self.undercut_driving, "driven": self.undercut_driven},
            "reason": self.reason,
        }

    def csv_row(self) -> dict:
        """The row of ``candidates.csv`` (millimetres and degrees)."""
        def deg(value):
            return "" if value is None else f"{math.degrees(value):.4f}"

        wr = self.working_range_rad
        weakest = ("" if self.weakest_tooth is None
                   else f"{self.weakest_tooth['gear']} {self.weakest_tooth['index']}")
        return {
            "rank": "" if self.rank is None else self.rank,
            "teeth": self.teeth,
            "pressure_angle_deg": f"{math.degrees(self.pressure_angle_rad):.6g}",
            "addendum_coef": f"{self.addendum_coef:g}",
            "face_width_mm": f"{self.face_width_m * 1e3:.6g}",
            "module_mm": "" if self.module_m is None else f"{self.module_m * 1e3:.5f}",
            "meshes": "yes" if self.meshes else "no",
            "working_from_deg": deg(wr[0] if wr else None),
            "working_to_deg": deg(wr[1] if wr else None),
            "working_range_deg": deg(self.working_span_rad),
            "min_safety_factor": "" if self.min_safety_factor is None else f"{self.min_safety_factor:.4f}",
            "weakest_tooth": weakest,
            "weakest_theta_deg": deg(self.weakest_theta_rad),
            "undercut_driving": "" if self.undercut_driving is None else self.undercut_driving,
            "undercut_driven": "" if self.undercut_driven is None else self.undercut_driven,
            "reason": self.reason,
        }


# -- the rule ------------------------------------------------------------------

def _pick(pool: list[Candidate], min_safety: float) -> tuple[Candidate, list[tuple[str, str, int]]]:
    """The best of ``pool`` by :data:`RANKING_RULE`, and the steps that narrowed it.

    Each step is ``(what those kept do, what one kept does, how many it kept)``.
    """
    steps = []
    strong = [c for c in pool if c.min_safety_factor >= min_safety]
    if strong:
        pool = strong
        what = f"the minimum safety factor {min_safety:g}"
        steps.append((f"reach {what}", f"reaches {what}", len(pool)))
    else:
        top = max(c.min_safety_factor for c in pool)
        pool = [c for c in pool if c.min_safety_factor >= top]
        what = f"the highest safety factor ({top:.3g}; none reaches {min_safety:g})"
        steps.append((f"have {what}", f"has {what}", len(pool)))
    longest = max(c.working_span_rad for c in pool)
    pool = [c for c in pool if c.working_span_rad >= longest * (1.0 - RANGE_TIE_REL)]
    what = (f"within {RANGE_TIE_REL:.0%} of the longest working range "
            f"({math.degrees(longest):.1f} deg)")
    steps.append((f"turn {what}", f"turns {what}", len(pool)))
    thinnest = min(c.face_width_m for c in pool)
    pool = [c for c in pool if c.face_width_m <= thinnest]
    what = f"the thinnest face width ({thinnest * 1e3:.3g} mm)"
    steps.append((f"have {what}", f"has {what}", len(pool)))
    fewest = min(c.undercut_teeth for c in pool)
    pool = [c for c in pool if c.undercut_teeth <= fewest]
    what = f"the fewest undercut teeth ({fewest})"
    steps.append((f"have {what}", f"has {what}", len(pool)))
    top = max(c.min_safety_factor for c in pool)
    pool = [c for c in pool if c.min_safety_factor >= top]
    what = f"the highest safety factor ({top:.3g})"
    steps.append((f"have {what}", f"has {what}", len(pool)))
    best = min(pool, key=lambda c: c.order)
    steps.append(("come first in the grid", "comes first in the grid", 1))
    return best, steps


def _why(best: Candidate, steps: list[tuple[str, str, int]], total: int) -> str:
    """One sentence: which step of the rule decided, and the numbers of the best."""
    deciding = next(i for i, (_, _, count) in enumerate(steps) if count == 1)
    chain = "".join(f"{count} {plural}; of those, " for plural, _, count in steps[:deciding])
    numbers_ = f"safety factor {best.min_safety_factor:.3g}"
    if best.weakest_tooth is not None and best.weakest_theta_rad is not None:
        numbers_ += (f" (weakest: {best.weakest_tooth['gear']} tooth {best.weakest_tooth['index']} "
                     f"at {math.degrees(best.weakest_theta_rad):.1f} deg)")
    numbers_ += (f", working range {math.degrees(best.working_span_rad):.1f} deg, "
                 f"{best.undercut_teeth} undercut teeth")
    return (f"{best.label} is best: of the {total} candidates that mesh, {chain}it alone "
            f"{steps[deciding][1]}: {numbers_}.")


def rank_candidates(candidates: Sequence[Candidate], min_safety: float) -> tuple[list[Candidate], str]:
    """``candidates`` with their ranks set (module notes), and why the first won.

    Candidates that cannot be ranked (they were refused, do not mesh or were
    not rated) keep ``rank = None``.  The sentence is empty when no
    candidate is ranked.
    """
    min_safety = require_finite("min_safety_factor", min_safety, "the minimum safety factor")
    pool = [c for c in candidates if c.rankable]
    total = len(pool)
    ranks = {}
    why = ""
    while pool:
        best, steps = _pick(pool, min_safety)
        if not ranks:
            why = _why(best, steps, total)
        ranks[id(best)] = len(ranks) + 1
        pool = [c for c in pool if c is not best]
    return [replace(c, rank=ranks.get(id(c))) for c in candidates], why
