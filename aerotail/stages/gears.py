"""The gear stage: the study's gear pair, its checks and pictures, in ``gears/``.

Beside the pair (``gears build``'s files) the stage writes what a builder
asks next: the teeth's strength under the leg's spring (``strength.json``,
``strength.png``: :func:`gears.strength.pair_strength`), the stroke with the
pair's designed and as-cut transmission (``stroke.json``:
:func:`gears.as_cut.simulate_pair`), and, when the study asks for it
(``[gears] choose = true``), the search of transmission and teeth together
whose best pair it builds (``search/``: ``aerotail gears search``'s
table and record, :mod:`design_search.gear_search`), measured beside the
published pair of the study's settings.  A strength or stroke that
cannot be computed (a material without a bending strength, a stroke that
does not lift off) is recorded with its reason; it does not fail the pair.
"""

from __future__ import annotations

import math
import shutil
from collections.abc import Mapping
from dataclasses import dataclass, field
from enum import StrEnum
from pathlib import Path

from aerotail.stages.common import StageInputs, frozen, plain, stage_current, write_stamp
from aerotail.study_spec import StudySpec
from design_search.gear_outputs import best_trial, write_tables
from design_search.gear_search import GearSearch, Verdict, evaluate_point, open_gear_search, run_search
from design_search.gear_space import GearSpace
from gears.as_cut import cut_pair_of, read_cut_pair, simulate_pair
from gears.meshing import MeshingVerdict
from gears.pair import GearPair, build_pair, write_pair
from gears.strength import pair_strength, spring_torque, strength_plot
from geomtools.errors import AerotailError, InfeasibleDesign
from geomtools.atomic import atomic_write_text
from geomtools.records import Schema, file_digest, json_digest, write_record
from prints.partset import gear_design_for

__all__ = ["STROKE_SCHEMA", "STRENGTH_SCHEMA", "GearStageResult", "GearStageStatus", "StrengthStatus",
           "StrokeStatus", "gear_stage"]

#: Schema of the stage's ``strength.json``.
STRENGTH_SCHEMA = Schema("aerotail-gear-strength", 1)
#: Schema of the stage's ``stroke.json``.
STROKE_SCHEMA = Schema("aerotail-gear-stroke", 1)


class GearStageStatus(StrEnum):
    """How the gear stage ended: the pair's mesh verdict, or why there is none."""

    MESHES = MeshingVerdict.MESHES.value
    DOES_NOT_MESH = MeshingVerdict.DOES_NOT_MESH.value
    #: The pair could not be built; the section holds the reason.
    FAILED = "failed"
    #: The study has no ``[gears]`` table (or ``run = false``).
    NOT_IN_THE_STUDY = "not in the study"


class StrengthStatus(StrEnum):
    """Whether the teeth's strength under the leg's spring was rated."""

    RATED = "rated"
    NOT_RATED = "not rated"


class StrokeStatus(StrEnum):
    """Whether the stroke with the pair was simulated."""

    SIMULATED = "simulated"
    NOT_SIMULATED = "not simulated"


@dataclass(frozen=True)
class GearStageResult:
    """The study's ``gears`` section; with the pair itself when this run built it."""

    record: Mapping
    built: GearPair | None = field(default=None, compare=False, repr=False)

    @property
    def enabled(self) -> bool:
        return bool(self.record.get("enabled"))

    @property
    def status(self) -> GearStageStatus:
        return GearStageStatus(self.record["status"])

    @property
    def meshes(self) -> bool:
        return self.enabled and self.status == GearStageStatus.MESHES

    def to_record(self) -> dict:
        return plain(self.record)

    @classmethod
    def from_record(cls, record: Mapping) -> "GearStageResult":
        return cls(frozen(record))

    def warnings(self) -> list[str]:
        if not self.enabled or self.status == GearStageStatus.MESHES:
            return []
        reasons = self.record.get("reasons") or [self.record.get("reason", "")]
        return [f"gear pair: {self.status}: {'; '.join(reasons)}"]

#: Pictures of the pair the report shows: section key -> key of the pair's files.
_PICTURES = (("pair", "pair_picture"), ("ratio", "ratio_picture"), ("torque", "torque_picture"),
             ("animation", "animation"))

#: Files the stage writes beside the pair's own.
_STAGE_FILES = ("strength.json", "strength.png", "stroke.json")

#: Actuator moving mass of the simulated stroke (``gears simulate``'s default), kg.
ACTUATOR_MASS_KG = 0.010
#: Safety factor the design search asks of a candidate (``gears search``'s default).
MIN_SAFETY = 2.0
#: The seed of the study's gear search (one process: the same trials every run).
SEARCH_SEED = 0


def _strength(built: GearPair, spec: StudySpec, folder: Path) -> dict:
    """The teeth's strength under the leg's spring, written to ``strength.json`` and ``.png``."""
    if not built.mesh.meshes:
        return {"status": StrengthStatus.NOT_RATED, "reason": "the pair does not mesh"}
    try:
        torque = spring_torque(spec.gears.jump(), built.design.turn_rad, float(built.pitch.theta[0]))
        report = pair_strength(built, torque, spec.prints.material)
    except AerotailError as exc:
        return {"status": StrengthStatus.NOT_RATED, "reason": str(exc)}
    try:
        record = write_record(folder / "strength.json", STRENGTH_SCHEMA, report.to_record())
    except ValueError as exc:  # a NaN or infinity: the rating is not a number to keep
        return {"status": StrengthStatus.NOT_RATED, "reason": str(exc)}
    strength_plot(report, folder / "strength.png")
    summary = {key: record[key] for key in ("min_safety_factor", "weakest_tooth", "weakest_theta_rad",
                                             "max_stress_Pa", "allowable_stress_Pa", "material",
                                             "layers", "face_width_m", "torque")}
    return {"status": StrengthStatus.RATED, **summary, "file": "gears/strength.json",
            "picture": "gears/strength.png"}


def _stroke(spec: StudySpec, folder: Path, meshes: bool) -> dict:
    """The stroke with the pair's designed and as-cut transmission, in ``stroke.json``."""
    if not meshes:
        return {"status": StrokeStatus.NOT_SIMULATED, "reason": "the pair does not mesh"}
    try:
        result = simulate_pair(read_cut_pair(folder), spec.gears.jump(), ACTUATOR_MASS_KG)
    except AerotailError as exc:
        return {"status": StrokeStatus.NOT_SIMULATED, "reason": str(exc)}
    try:
        record = write_record(folder / "stroke.json", STROKE_SCHEMA, {**result.to_record(), "pair": "gears"})
    except ValueError as exc:  # a NaN or infinity: the stroke is not a number to keep
        return {"status": StrokeStatus.NOT_SIMULATED, "reason": str(exc)}
    keep = ("takeoff_speed_m_per_s", "jump_height_m", "liftoff_time_s", "liftoff")
    return {"status": StrokeStatus.SIMULATED, "actuator_mass_kg": ACTUATOR_MASS_KG,
            **{name: {key: record[name][key] for key in keep}
               for name in ("ideal", "as_cut", "ideal_over_working_range")},
            "difference": record["difference"], "file": "gears/stroke.json"}


def _measured(built: GearPair, spec: StudySpec) -> dict:
    """A built pair's working range, designed and as-cut jump and weakest
    tooth, measured as the stage measures its own pair (nothing written)."""
    g = spec.gears
    out = {"teeth": {"driving": len(built.driving_teeth), "driven": len(built.driven_teeth)},
           "module_m": built.cutter.module_m, "pressure_angle_rad": built.design.pressure_angle_rad,
           "centre_distance_m": built.design.centre_distance_m, "turn_rad": built.design.turn_rad,
           "face_width_m": built.design.body.thickness_m, "meshes": bool(built.mesh.meshes),
           "working_range_rad": list(built.mesh.working_range_rad) if built.mesh.meshes else None,
           "ratio": {"theta_rad": [float(v) for v in built.pitch.theta[::8]],
                     "ratio": [float(v) for v in built.pitch.ratio[::8]]}}
    if not built.mesh.meshes:
        return out
    try:
        torque = spring_torque(g.jump(), built.design.turn_rad, float(built.pitch.theta[0]))
        out["min_safety_factor"] = pair_strength(built, torque, spec.prints.material).min_safety_factor
        stroke = simulate_pair(cut_pair_of(built, "published"), g.jump(), ACTUATOR_MASS_KG)
        out.update(jump_designed_m=stroke.ideal.jump_height_m, jump_as_cut_m=stroke.as_cut.jump_height_m)
    except AerotailError as exc:
        out["note"] = str(exc)
    return out


def _chosen(spec: StudySpec, design, folder: Path):
    """The design search of ``[gears] choose``: transmission and teeth
    together (``aerotail gears search``, :mod:`design_search.gear_search`),
    ``trials`` of them, within the study's centre distance, face width and
    bore; its best pair, and its summary beside the published pair."""
    g = spec.gears
    space = GearSpace(max_centre_distance_m=g.centre_distance_m, thickness_max_m=g.thickness_m,
                      bore=design.body.bore, backlash_m=g.backlash_m)
    search = GearSearch(space=space, requirements=g.jump(), actuator_mass_kg=ACTUATOR_MASS_KG,
                        material=spec.prints.material.name, min_safety=MIN_SAFETY, seed=SEARCH_SEED)
    target = folder / "search"
    shutil.rmtree(target, ignore_errors=True)  # the stage's inputs changed: a search of its own
    found = open_gear_search(search, target)
    run_search(search, found, g.trials)
    record = write_tables(search, found, g.trials, target)
    best = best_trial(found.records())
    summary = {"kind": "search", "folder": "gears/search", "table": "gears/search/candidates.csv",
               "record": "gears/search/search.json", "trials": g.trials, "min_safety": MIN_SAFETY,
               "feasible": sum(1 for r in found.records() if r.attrs.get("verdict") == Verdict.FEASIBLE),
               "best": record.get("best"), "published": _measured(build_pair(design), spec),
               "why": None if best is not None else f"none of {g.trials} trials is a feasible pair"}
    if best is None:
        return None, summary
    result = evaluate_point(search, space.point(best.params))
    if result.pair is None or result.verdict != Verdict.FEASIBLE:
        raise InfeasibleDesign(f"the search's best trial {best.number} built again is {result.verdict}")
    summary["chosen"] = _measured(result.pair, spec)
    summary["picture"] = _ratio_comparison(summary, target / "ratio_chosen_and_published.png")
    return result.pair, summary


def _ratio_comparison(summary: dict, path: Path) -> str:
    """Both pairs' ratio Gr(theta) in one plot; its path under the study folder."""
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib import pyplot

    figure, axes = pyplot.subplots(figsize=(7.0, 4.0))
    for key, label, colour in (("published", "the study's settings", "0.45"), ("chosen", "the search's best", "C0")):
        ratio = summary[key]["ratio"]
        axes.plot([math.degrees(t) for t in ratio["theta_rad"]], ratio["ratio"], color=colour, label=label)
        working = summary[key].get("working_range_rad")
        if working:
            axes.axvspan(math.degrees(working[0]), math.degrees(working[1]), color=colour, alpha=0.08)
    axes.set_xlabel("driving angle theta (deg); shaded: where the teeth drive")
    axes.set_ylabel("ratio Gr = dphi/dtheta")
    axes.legend()
    figure.tight_layout()
    figure.savefig(path, dpi=110)
    pyplot.close(figure)
    return f"gears/search/{path.name}"


def gear_stage(inputs: StageInputs) -> GearStageResult:
    """Build (or keep) the gear pair of the study; the study's ``gears`` section.

    A pair built in this run is kept in the result for the print stage.
    """
    spec, out, progress = inputs.spec, inputs.out, inputs.progress
    if spec.gears is None:
        return GearStageResult(frozen({"enabled": False, "status": GearStageStatus.NOT_IN_THE_STUDY}))
    g = spec.gears
    folder = out / "gears"
    built = None
    section = {"enabled": True, "folder": "gears", "status": GearStageStatus.FAILED}
    bar = progress.stage("gear pair", None)
    try:
        table_digest = None
        if g.ratio_table is not None:
            table_digest = file_digest(Path(g.ratio_table))
        digest = json_digest({"gears": g.to_record(), "table": table_digest,
                              "material": spec.prints.material.name})
        section["inputs_sha256"] = digest
        stamp = folder / "stage.json"
        current = stage_current(stamp, digest)
        if current is None:
            design = gear_design_for(g.pair_design(), spec.prints.material)
            choice = None
            # What an earlier run wrote beside the pair goes first: a file
            # left from it would stand beside a pair it was not made for.
            for name in _STAGE_FILES:
                (folder / name).unlink(missing_ok=True)
            if not g.choose:
                shutil.rmtree(folder / "search", ignore_errors=True)
            shutil.rmtree(folder / "choose", ignore_errors=True)  # an earlier release's teeth-only search
            if g.choose:
                built, choice = _chosen(spec, design, folder)
                if built is None:
                    raise InfeasibleDesign(f"the gear search found no pair: {choice['why']} "
                                           f"(gears/search/candidates.csv says why each failed)")
            else:
                built = build_pair(design)
            record = write_pair(built, folder, pictures=True)
            current = write_stamp(stamp, {"inputs_sha256": digest, "record": record,
                                          "strength": _strength(built, spec, folder),
                                          "stroke": _stroke(spec, folder, record["meshes"]),
                                          "choice": choice})
        record = current["record"]
        files = record["files"]
        section.update(
            status=GearStageStatus(record["verdict"]), verdict=record["verdict"],
            working_range_rad=record["working_range_rad"],
            pitch_working_range_rad=record["pitch_working_range_rad"],
            module_m=record["module_m"], teeth={k: v["teeth"] for k, v in record["teeth"].items()},
            warnings=record["warnings"], reasons=record["reasons"], mesh=record["mesh"],
            tooth_limits=record["tooth_limits"],
            pictures={key: f"gears/{files[name]}" for key, name in _PICTURES if name in files},
            parts={name: f"gears/{files[name]}" for name in ("driving", "driven") if name in files},
            strength=current.get("strength"), stroke=current.get("stroke"),
            choice=current.get("choice"))
    except AerotailError as exc:
        built = None
        section.update(status=GearStageStatus.FAILED, reason=str(exc))
        folder.mkdir(parents=True, exist_ok=True)
        atomic_write_text(folder / "error.txt", f"the gear pair could not be built:\n{exc}\n")
        section["log"] = "gears/error.txt"
    bar.step(gear_line(section))
    return GearStageResult(frozen(section), built)


def gear_line(section: dict) -> str:
    """One line on the finished gear stage."""
    if section.get("status") == GearStageStatus.FAILED:
        return f"gear pair failed: {section.get('reason')}"
    line = f"gear pair {section.get('status')}"
    wr = section.get("working_range_rad")
    if wr:
        line += f", working range {math.degrees(wr[0]):.1f} to {math.degrees(wr[1]):.1f} deg"
    teeth = section.get("teeth") or {}
    if teeth:
        line += ", teeth " + " + ".join(str(v) for v in teeth.values())
    strength = section.get("strength") or {}
    if strength.get("status") == StrengthStatus.RATED:
        line += f", minimum safety factor {strength['min_safety_factor']:.2f} ({strength['material']})"
    stroke = section.get("stroke") or {}
    if stroke.get("status") == StrokeStatus.SIMULATED:
        line += (f", jump {stroke['as_cut']['jump_height_m']:.3f} m as cut "
                 f"({stroke['difference']['jump_height_rel'] * 100:+.1f} % from the design)")
    if section.get("reasons"):
        line += f": {'; '.join(section['reasons'])}"
    return line
