"""Choosing a gear pair: tooth counts, pressure angles, addenda and face widths tried and ranked.

A *candidate* is one combination of the :class:`~gears.candidates.CandidateGrid`: a tooth
count, a pressure angle, an addendum coefficient and a face width, all
else taken from a base design (the transmission function, the centre
distance, the bore, the backlash).  :func:`choose_pair` builds every
distinct tooth geometry (count, angle, addendum) once with
:func:`gears.pair.build_pair` and rates every face width on that build: the
face width is the body's extrusion and leaves the 2D teeth, the hub and the
meshing check unchanged.  The pair is rated once
(:func:`gears.strength.pair_strength`, at the widest face); its root stress
``K_f F_t / (b m Y)`` goes as one over the face width ``b``, so at another
width the safety factor is scaled by the ratio of the widths and the
weakest tooth and angle stay (the test suite checks this against a rating
at each width).  Candidates that are refused, cannot be built, do not mesh
or cannot be rated keep their row with the reason.

The candidates, their grid and the ranking rule are :mod:`gears.candidates`.
:func:`write_choice` writes ``candidates.csv`` (one row per candidate,
millimetres and degrees for a person), ``choice.json`` (the same as SI
records, the best and the sentence saying why) and the best pair, built,
into ``best/`` (:func:`gears.pair.write_pair`).
"""

from __future__ import annotations

import csv
import io
import math
import numbers
from collections.abc import Mapping
from dataclasses import dataclass, fields, replace
from pathlib import Path

from gears.body import BodySpec
from gears.candidates import CANDIDATE_COLUMNS, RANKING_RULE, Candidate, CandidateGrid, rank_candidates
from gears.pair import GearPair, GearPairDesign, build_pair, write_pair
from gears.requirements import JumpRequirements
from gears.strength import StrengthReport, pair_strength, print_layers, spring_torque
from geomtools.errors import GeometryError, InfeasibleDesign, InvalidDesign
from geomtools.atomic import atomic_write_text
from geomtools.materials import Material, get_material
from geomtools.outdir import OutputKind, staged_folder
from geomtools.records import Schema, write_record
from geomtools.validate import require_finite

__all__ = ["CHOICE_OUTPUT", "CHOICE_SCHEMA", "ChoiceResult", "choose_pair", "write_choice"]

#: Schema of ``choice.json``.
CHOICE_SCHEMA = Schema("aerotail-gear-choice", 1)

#: What :func:`write_choice` writes into its folder (``choice.json`` marks it).
CHOICE_OUTPUT = OutputKind(what="gear choice folder", records=("choice.json",),
                           owned=("candidates.csv", "choice.json", "best"), staged=True)

#: Design fields a candidate sets; an InvalidDesign on one of these (or on a
#: rack value whose range depends on the module) belongs to that candidate.
_CANDIDATE_FIELDS = frozenset({"teeth", "pressure_angle_rad", "addendum_coef", "clearance_coef",
                               "backlash_m", "tip_radius_coef"})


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
        value = require_finite("torque_N_m", torque, "the torque")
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
    layers = print_layers(layers)
    min_safety = require_finite("min_safety_factor", min_safety, "the minimum safety factor")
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
