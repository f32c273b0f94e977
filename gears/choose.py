"""Choosing a gear pair: tooth counts, pressure angles, addenda and face widths tried and ranked.

A *candidate* is one combination of the :class:`CandidateGrid`: a tooth
count, a pressure angle, an addendum coefficient and a face width, all
else taken from a base design (the transmission function, the centre
distance, the bore, the backlash).  :func:`choose_pair` builds every
distinct tooth geometry (count, angle, addendum) once with
:func:`gears.pair.build_pair` and rates every face width on that build: the
face width is the body's extrusion and leaves the 2D teeth, the hub and the
mesh check unchanged.  The pair is rated once
(:func:`gears.strength.pair_strength`, at the widest face); its root stress
``K_f F_t / (b m Y)`` goes as one over the face width ``b``, so at another
width the safety factor is scaled by the ratio of the widths and the
weakest tooth and angle stay (the test suite checks this against a rating
at each width).  Candidates that are refused, cannot be built, do not mesh
or cannot be rated keep their row with the reason.

The ranking rule (:data:`RANKING_RULE`), applied to the candidates that
mesh, best first:

1. those whose minimum safety factor reaches the required one; if none
   does, the highest safety factor decides first (the widest face, the
   strongest teeth: the nearest to a usable pair);
2. the longest working range (the turn the pair drives through is the
   stroke it delivers); ranges within :data:`RANGE_TIE_REL` of the longest
   count as equally long: that is a few of the mesh check's samples (16 a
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
again to those left.  :func:`write_choice` writes ``candidates.csv`` (one
row per candidate, millimetres and degrees for a person), ``choice.json``
(the same as SI records, the best and the sentence saying why) and the
best pair, built, into ``best/`` (:func:`gears.pair.write_pair`).
"""

from __future__ import annotations

import csv
import io
import math
import numbers
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, fields, replace
from pathlib import Path

from gears.body import BodySpec
from gears.limits import MAX_BODY_LENGTH_M, MAX_TEETH, MIN_TEETH, MIN_THICKNESS_M
from gears.pair import GearPair, GearPairDesign, build_pair, write_pair
from gears.rack import PRESSURE_ANGLE_RANGE_DEG
from gears.requirements import JumpRequirements
from gears.strength import PrintLayers, StrengthReport, pair_strength, spring_torque
from geomtools.errors import GeometryError, InfeasibleDesign, InvalidDesign
from geomtools.atomic import atomic_write_text
from geomtools.materials import Material, get_material
from geomtools.outdir import OutputKind, staged_folder
from geomtools.records import Schema, write_record

__all__ = ["CANDIDATE_COLUMNS", "CHOICE_OUTPUT", "CHOICE_SCHEMA", "DEFAULT_ADDENDA",
           "DEFAULT_PRESSURE_ANGLES_DEG", "DEFAULT_TEETH", "DEFAULT_WIDTH_SHARES",
           "MAX_GEOMETRIES", "RANGE_TIE_REL", "RANKING_RULE", "Candidate", "CandidateGrid",
           "ChoiceResult", "choose_pair", "rank_candidates", "write_choice"]

#: Schema of ``choice.json``.
CHOICE_SCHEMA = Schema("aerotail-gear-choice", 1)

#: What :func:`write_choice` writes into its folder (``choice.json`` marks it).
CHOICE_OUTPUT = OutputKind(what="gear choice folder", records=("choice.json",),
                           owned=("candidates.csv", "choice.json", "best"), staged=True)

#: Tooth counts, pressure angles and addendum coefficients tried by default.
DEFAULT_TEETH = (14, 16, 18, 20, 24)
DEFAULT_PRESSURE_ANGLES_DEG = (14.5, 20.0, 25.0)
#: Full depth and a stub tooth (shorter, stronger at the root, less undercut).
DEFAULT_ADDENDA = (1.0, 0.8)
#: Face widths tried by default, as shares of the largest allowed.
DEFAULT_WIDTH_SHARES = (0.5, 0.75, 1.0)

#: Working ranges shorter than the longest by at most this share of it count
#: as equally long: 2 % of a 300-degree working range is 6 degrees, a few of
#: the mesh check's samples (16 a pitch).
RANGE_TIE_REL = 0.02

#: Most tooth geometries (count x angle x addendum) a search may build; each
#: is a full cut and mesh check.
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

#: Design fields a candidate sets; an InvalidDesign on one of these (or on a
#: rack value whose range depends on the module) belongs to that candidate.
_CANDIDATE_FIELDS = frozenset({"teeth", "pressure_angle_rad", "addendum_coef", "clearance_coef",
                               "backlash_m", "tip_radius_coef"})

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


def _number(name: str, value, what: str) -> float:
    if isinstance(value, bool) or not isinstance(value, numbers.Real) or not math.isfinite(value):
        raise InvalidDesign(name, f"{what} must be a finite number, got {value!r}")
    return float(value)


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
        angles = tuple(_number("pressure_angle_rad", v, "a pressure angle")
                       for v in _tuple("pressure_angle_rad", self.pressure_angles_rad,
                                       "the pressure angles"))
        for value in angles:
            if not math.radians(low) - 1e-12 <= value <= math.radians(high) + 1e-12:
                raise InvalidDesign("pressure_angle_rad", f"pressure angle {math.degrees(value):.4g} "
                                                          f"deg is outside {low:g} to {high:g} deg")
        addenda = tuple(_number("addendum_coef", v, "an addendum coefficient")
                        for v in _tuple("addendum_coef", self.addendum_coefs,
                                        "the addendum coefficients"))
        for value in addenda:
            if not 0.0 < value <= 2.0:
                raise InvalidDesign("addendum_coef", f"addendum coefficient {value:g} is outside "
                                                     f"(0, 2]")
        widths = tuple(_number("thickness_m", v, "a face width")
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
        top = _number("thickness_m", thickness_max_m, "the largest face width")
        if face_widths_m is None:
            face_widths_m = tuple(top * share for share in DEFAULT_WIDTH_SHARES)
        for value in face_widths_m:
            if isinstance(value, numbers.Real) and value > top * (1.0 + 1e-12):
                raise InvalidDesign("thickness_m", f"face width {value * 1e3:.4g} mm is above the "
                                                   f"largest allowed, {top * 1e3:.4g} mm")
        angles = tuple(math.radians(_number("pressure_angle_rad", v, "a pressure angle"))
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
    min_safety = _number("min_safety_factor", min_safety, "the minimum safety factor")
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


# -- the search ----------------------------------------------------------------

#: Design fields the grid sets (a base's values for them are ignored).
_GRID_FIELDS = ("teeth", "pressure_angle_rad", "addendum_coef")


def _base_fields(base) -> dict:
    """The :class:`~gears.pair.GearPairDesign` fields of ``base`` (a design or a
    mapping of its fields), without those the grid sets."""
    names = {f.name for f in fields(GearPairDesign)}
    if isinstance(base, GearPairDesign):
        values = {name: getattr(base, name) for name in names}
    elif isinstance(base, Mapping):
        values = dict(base)
        unknown = sorted(set(values) - names)
        if unknown:
            raise InvalidDesign("base", f"the base design has no field {', '.join(unknown)}; its "
                                        f"fields are {', '.join(sorted(names))}")
        for name in ("centre_distance_m", "body"):
            if name not in values:
                raise InvalidDesign("base", f"the base design needs {name}")
    else:
        raise InvalidDesign("base", f"the base design must be a GearPairDesign or a mapping of "
                                    f"its fields, got {type(base).__name__}")
    if not isinstance(values["body"], BodySpec):
        raise InvalidDesign("body", f"body must be a BodySpec, got {type(values['body']).__name__}")
    for name in _GRID_FIELDS:
        values.pop(name, None)
    return values


def _base_record(values: dict) -> dict:
    """What the candidates share, as a plain record."""
    body = values["body"]
    record = {name: values[name] for name in ("centre_distance_m", "g0", "slope_per_rad", "turn_rad",
                                              "eccentricity", "expression", "clearance_coef",
                                              "backlash_m", "tip_radius_coef")
              if values.get(name) is not None}
    if values.get("ratio_table") is not None:
        record["ratio_table_rows"] = len(values["ratio_table"][0])
    if body.bore is not None:
        record.update(bore=body.bore.describe(), bore_clearance_m=body.bore.clearance_m)
    record.update(hub_wall_m=body.hub_wall_m, hub_length_m=body.hub_length_m,
                  chamfer_m=body.chamfer_m)
    return record


def _torque(torque, values: dict):
    """The torque :func:`gears.strength.pair_strength` is given, and its record."""
    if isinstance(torque, JumpRequirements):
        spring = spring_torque(torque, values.get("turn_rad", 2.0 * math.pi))
        return spring, {"source": "spring", "body_mass_kg": torque.body_mass_kg,
                        "jump_height_m": torque.jump_height_m, "stroke_m": torque.stroke_m,
                        **spring.to_record()}
    if isinstance(torque, numbers.Real) and not isinstance(torque, bool):
        value = _number("torque_N_m", torque, "the torque")
        if value <= 0.0:
            raise InvalidDesign("torque_N_m", f"the torque must be positive, got {value:g} N m")
        return value, {"source": "constant", "torque_N_m": value}
    if callable(torque):
        return torque, {"source": "function"}
    raise InvalidDesign("torque_N_m", f"the torque must be jump requirements, a number of N m or "
                                      f"a function of the driving angle, got "
                                      f"{type(torque).__name__}")


def _with_width(built: GearPair, body: BodySpec) -> GearPair:
    """``built`` as if made with ``body``: the face width changes no 2D geometry."""
    if built.design.body == body:
        return built
    return replace(built, design=replace(built.design, body=body))


def _rate(built: GearPair, widths, torque, material: Material,
          layers) -> tuple[StrengthReport, dict]:
    """The strength report of ``built`` and, per face width, its minimum safety factor.

    The root stress is ``K_f F_t / (b m Y)`` (:mod:`gears.strength`): at a
    width ``b`` it is the rated one times ``b_rated / b``, the weakest tooth
    and its angle unchanged, so the safety factor goes as ``b``.
    """
    report = pair_strength(built, torque, material, layers=layers)
    if report.min_safety_factor is None:
        raise InfeasibleDesign("no tooth carries the load inside the working range")
    rated = built.design.body.thickness_m
    return report, {width: float(report.min_safety_factor) * width / rated for width in widths}


@dataclass(frozen=True, eq=False)
class ChoiceResult:
    """A finished search: every candidate ranked, and the best pair built.

    ``best`` and ``best_pair`` are None when no candidate meshes and was rated.
    """

    grid: CandidateGrid
    candidates: list[Candidate]
    best: Candidate | None
    best_pair: GearPair | None
    why: str
    min_safety_factor: float
    material: str
    layers: str
    torque: dict
    base: dict

    @property
    def meshing(self) -> list[Candidate]:
        return [c for c in self.candidates if c.meshes]

    def ranked(self) -> list[Candidate]:
        """The ranked candidates, best first."""
        return sorted((c for c in self.candidates if c.rank is not None), key=lambda c: c.rank)

    def to_record(self) -> dict:
        best = None
        if self.best is not None:
            best = self.best.to_record()
            best["meets_min_safety"] = self.best.min_safety_factor >= self.min_safety_factor
        return {
            "best": best,
            "why": self.why,
            "rule": list(RANKING_RULE),
            "min_safety_factor_required": self.min_safety_factor,
            "material": self.material,
            "layers": self.layers,
            "torque": self.torque,
            "base": self.base,
            "grid": self.grid.to_record(),
            "counts": {"candidates": len(self.candidates), "meshing": len(self.meshing),
                       "ranked": len(self.ranked()),
                       "reaching_min_safety": sum(1 for c in self.ranked()
                                                  if c.min_safety_factor >= self.min_safety_factor)},
            "candidates": [c.to_record() for c in self.candidates],
        }


def _geometry_line(rows: list[Candidate]) -> str:
    """One line on a finished tooth geometry (all its widths)."""
    first = rows[0]
    head = (f"{first.teeth} teeth, {math.degrees(first.pressure_angle_rad):.4g} deg, addendum "
            f"{first.addendum_coef:g}")
    if not first.meshes or first.working_range_rad is None:
        return f"{head}: {first.reason}"
    lo, hi = first.working_range_rad
    rated = [c for c in rows if c.min_safety_factor is not None]
    line = f"{head}: meshes from {math.degrees(lo):.1f} to {math.degrees(hi):.1f} deg"
    if rated:
        line += (f", safety factor {rated[0].min_safety_factor:.3g} at "
                 f"{rated[0].face_width_m * 1e3:.3g} mm to {rated[-1].min_safety_factor:.3g} at "
                 f"{rated[-1].face_width_m * 1e3:.3g} mm")
    return line


def choose_pair(base, grid: CandidateGrid, torque, material="pla", min_safety: float = 2.0,
                layers: str = "flat", progress=None, log=None) -> ChoiceResult:
    """Build, rate and rank every candidate of ``grid`` (module notes).

    Parameters
    ----------
    base : GearPairDesign or mapping
        What the candidates share (transmission function, centre distance,
        rack clearance and backlash, body: bore, hub, chamfer); its teeth,
        pressure angle, addendum and face width are the grid's.
    grid : CandidateGrid
    torque : JumpRequirements, float or callable
        The load: the spring of these jump requirements unwinding over the
        base's turn (:func:`gears.strength.spring_torque`), a constant
        driving torque in N m, or a function of the driving angle (rad) to N m.
    material : str or Material
        Print material of both gears (:func:`geomtools.materials.get_material`).
    min_safety : float
        Minimum safety factor a candidate should reach, > 0.
    layers : str
        How the gears lie on the print bed (:func:`gears.strength.pair_strength`).
    progress : callable or None
        ``progress(stage, total)`` once with the number of pairs to build,
        then ``progress(None, 1)`` after each.
    log : callable or None
        ``log(line)`` with one line per pair built (or refused).

    Returns
    -------
    ChoiceResult

    Raises
    ------
    InvalidDesign
        For a base design no candidate can share (a bad transmission function,
        centre distance or bore: the field is named), a face width the body
        refuses (its chamfer), an unknown material, a torque that is not
        positive, or a minimum safety factor that is not a positive number.
    """
    values = _base_fields(base)
    material = get_material(material)
    if material.bending_strength_Pa is None:
        raise InvalidDesign("material", f"material {material.name!r} has no bending strength on "
                                        f"record, so its teeth cannot be rated")
    try:
        layers = PrintLayers(layers)
    except ValueError:
        raise InvalidDesign("layers", f"layers must be one of {', '.join(PrintLayers)}, got "
                                      f"{layers!r}") from None
    min_safety = _number("min_safety_factor", min_safety, "the minimum safety factor")
    if min_safety <= 0.0:
        raise InvalidDesign("min_safety_factor", f"the minimum safety factor must be positive, "
                                                 f"got {min_safety:g}")
    if not isinstance(grid, CandidateGrid):
        raise InvalidDesign("grid", f"grid must be a CandidateGrid, got {type(grid).__name__}")
    load, torque_record = _torque(torque, values)
    bodies = {width: replace(values["body"], thickness_m=width) for width in grid.face_widths_m}
    reference = bodies[grid.face_widths_m[-1]]
    geometries = grid.geometries
    if progress:
        progress("building the candidate pairs", len(geometries))
    rows: list[Candidate] = []
    kept: dict[tuple, GearPair] = {}
    for teeth, alpha, ha in geometries:
        def row(width, **more):
            return Candidate(teeth, alpha, ha, width, order=len(rows) + list(bodies).index(width),
                             **more)

        made = []
        try:
            design = GearPairDesign(**{**values, "teeth": teeth, "pressure_angle_rad": alpha,
                                       "addendum_coef": ha, "body": reference})
        except InvalidDesign as exc:
            if exc.field not in _CANDIDATE_FIELDS:
                raise
            made = [row(width, reason=f"refused: {exc}") for width in bodies]
        else:
            module = design.module_m()
            try:
                built = build_pair(design)
            except (InvalidDesign, InfeasibleDesign, GeometryError) as exc:
                made = [row(width, module_m=module, reason=f"cannot be built: {exc}")
                        for width in bodies]
            else:
                under = dict(undercut_driving=sum(r.undercut for r in built.driving_teeth),
                             undercut_driven=sum(r.undercut for r in built.driven_teeth))
                if not built.mesh.meshes:
                    made = [row(width, module_m=module, reason="does not mesh: "
                                + "; ".join(built.mesh.reasons), **under) for width in bodies]
                else:
                    wr = tuple(float(v) for v in built.mesh.working_range_rad)
                    try:
                        report, factors = _rate(built, bodies, load, material, layers)
                    except (InvalidDesign, InfeasibleDesign, GeometryError) as exc:
                        made = [row(width, module_m=module, meshes=True, working_range_rad=wr,
                                    reason=f"not rated: {exc}", **under) for width in bodies]
                    else:
                        weakest = report.weakest_tooth
                        for width, factor in factors.items():
                            made.append(row(width, module_m=module, meshes=True,
                                            working_range_rad=wr, min_safety_factor=factor,
                                            weakest_tooth={"gear": str(weakest["gear"]),
                                                           "index": int(weakest["index"])},
                                            weakest_theta_rad=float(report.weakest_theta_rad),
                                            **under))
                        kept[(teeth, alpha, ha)] = built
        rows.extend(made)
        if log:
            log(_geometry_line(made))
        if progress:
            progress(None, 1)
    ranked, why = rank_candidates(rows, min_safety)
    best = next((c for c in ranked if c.rank == 1), None)
    best_pair = None
    if best is None:
        counts = {}
        for c in ranked:
            key = c.reason.split(":", 1)[0]
            counts[key] = counts.get(key, 0) + 1
        why = ("no candidate meshes and was rated: "
               + ", ".join(f"{n} {what}" for what, n in counts.items()) + ".")
    else:
        best_pair = _with_width(kept[(best.teeth, best.pressure_angle_rad, best.addendum_coef)],
                                bodies[best.face_width_m])
    return ChoiceResult(grid=grid, candidates=ranked, best=best, best_pair=best_pair, why=why,
                        min_safety_factor=min_safety, material=material.name, layers=str(layers),
                        torque=torque_record, base=_base_record(values))


def write_choice(result: ChoiceResult, out_dir, pictures: bool = False, progress=None) -> dict:
    """Write ``candidates.csv``, the best pair in ``best/`` and ``choice.json``; return the record.

    The files are written into a hidden folder beside ``out_dir``, which
    then replaces it whole (:func:`geomtools.outdir.staged_folder`), so the
    folder holds the earlier result or this one, never a mix, and no name of
    :data:`CHOICE_OUTPUT` this call did not write (the ``best/`` of an
    earlier run when no candidate meshes now) survives.  ``pictures`` and
    ``progress`` are passed to :func:`gears.pair.write_pair`.
    """
    with staged_folder(out_dir, CHOICE_OUTPUT) as out:
        return _write_choice_files(result, out, pictures, progress)


def _write_choice_files(result: ChoiceResult, out: Path, pictures: bool, progress) -> dict:
    """:func:`write_choice`'s files, into the (new, empty) folder ``out``."""
    files = {}
    record = result.to_record()
    if result.best_pair is not None:
        pair_record = write_pair(result.best_pair, out / "best", pictures=pictures,
                                 progress=progress)
        files["best"] = "best"
        files["best_mesh_check"] = "best/mesh_check.json"
        record["best_pair"] = {"verdict": pair_record["verdict"],
                               "working_range_rad": pair_record["working_range_rad"],
                               "module_m": pair_record["module_m"],
                               "files": {k: f"best/{v}" for k, v in pair_record["files"].items()}}
    else:
        record["best_pair"] = None
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=CANDIDATE_COLUMNS, lineterminator="\n")
    writer.writeheader()
    for candidate in sorted(result.candidates,
                            key=lambda c: (c.rank is None, c.rank or 0, c.order)):
        writer.writerow(candidate.csv_row())
    atomic_write_text(out / "candidates.csv", buffer.getvalue())
    files["candidates"] = "candidates.csv"
    files["choice"] = "choice.json"
    record["files"] = files
    return write_record(out / "choice.json", CHOICE_SCHEMA, record)
