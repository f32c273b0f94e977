"""The gear stage: the study's gear pair, its checks and pictures, in ``gears/``.

Beside the pair (``gears build``'s files) the stage writes what a builder
asks next: the teeth's strength under the leg's spring (``strength.json``,
``strength.png``: :func:`gears.strength.pair_strength`), the stroke with the
pair's designed and as-cut transmission (``stroke.json``:
:func:`gears.as_cut.simulate_pair`), and, when the study asks for it
(``[gears] choose = true``), the design search whose best pair it builds
(``choose/``: :func:`gears.choose.choose_pair`).  A strength or stroke that
cannot be computed (a material without a bending strength, a stroke that
does not lift off) is recorded with its reason; it does not fail the pair.
"""

from __future__ import annotations

import json
import math
import shutil
from pathlib import Path

from aerotail.stages.common import Outcome, StudyProgress, stage_current, write_stamp
from aerotail.studyfile import gear_design, gear_requirements
from gears.as_cut import read_cut_pair, simulate_pair
from gears.choose import CandidateGrid, choose_pair, write_choice
from gears.pair import build_pair, write_pair
from gears.strength import pair_strength, spring_torque, strength_plot
from geomtools.errors import AerotailError, InfeasibleDesign
from geomtools.atomic import atomic_write_text
from geomtools.records import file_digest, json_digest
from prints.partset import gear_design_for

__all__ = ["gear_stage"]

#: Pictures of the pair the report shows: section key -> key of the pair's files.
_PICTURES = (("pair", "pair_picture"), ("ratio", "ratio_picture"), ("torque", "torque_picture"),
             ("animation", "animation"))

#: Files the stage writes beside the pair's own.
_STAGE_FILES = ("strength.json", "strength.png", "stroke.json")

#: Actuator moving mass of the simulated stroke (``gears simulate``'s default), kg.
ACTUATOR_MASS_KG = 0.010
#: Safety factor the design search asks of a candidate (``gears choose``'s default).
MIN_SAFETY = 2.0


def _strength(built, spec, folder: Path) -> dict:
    """The teeth's strength under the leg's spring, written to ``strength.json`` and ``.png``."""
    g = spec.gears
    if not built.mesh.meshes:
        return {"status": "not rated", "reason": "the pair does not mesh"}
    try:
        torque = spring_torque(gear_requirements(g), built.design.turn_rad,
                               float(built.pitch.theta[0]))
        report = pair_strength(built, torque, spec.prints.material)
    except AerotailError as exc:
        return {"status": "not rated", "reason": str(exc)}
    record = report.to_record()
    atomic_write_text(folder / "strength.json", json.dumps(record, indent=1) + "\n")
    strength_plot(report, folder / "strength.png")
    summary = {key: record[key] for key in ("min_safety_factor", "weakest_tooth", "weakest_theta_rad",
                                             "max_stress_Pa", "allowable_stress_Pa", "material",
                                             "layers", "face_width_m", "torque")}
    return {"status": "rated", **summary, "file": "gears/strength.json",
            "picture": "gears/strength.png"}


def _stroke(spec, folder: Path, meshes: bool) -> dict:
    """The stroke with the pair's designed and as-cut transmission, in ``stroke.json``."""
    if not meshes:
        return {"status": "not simulated", "reason": "the pair does not mesh"}
    try:
        result = simulate_pair(read_cut_pair(folder), gear_requirements(spec.gears), ACTUATOR_MASS_KG)
    except AerotailError as exc:
        return {"status": "not simulated", "reason": str(exc)}
    record = result.to_record()
    record["pair"] = "gears"
    atomic_write_text(folder / "stroke.json", json.dumps(record, indent=1) + "\n")
    keep = ("takeoff_speed_m_per_s", "jump_height_m", "liftoff_time_s", "liftoff")
    return {"status": "simulated", "actuator_mass_kg": ACTUATOR_MASS_KG,
            **{name: {key: record[name][key] for key in keep}
               for name in ("ideal", "as_cut", "ideal_over_working_range")},
            "difference": record["difference"], "file": "gears/stroke.json"}


def _chosen(spec, design, folder: Path):
    """The design search of ``[gears] choose``: its best pair, and its summary."""
    g = spec.gears
    grid = CandidateGrid.default(g.thickness_m)
    result = choose_pair(design, grid, gear_requirements(g), spec.prints.material,
                         min_safety=MIN_SAFETY)
    record = write_choice(result, folder / "choose")
    best = record.get("best")
    summary = {"folder": "gears/choose", "candidates": len(result.candidates),
               "meshing": len(result.meshing), "why": result.why, "best": best,
               "table": "gears/choose/candidates.csv", "min_safety": MIN_SAFETY}
    return result.best_pair, summary


def gear_stage(spec, out: Path, progress: StudyProgress) -> dict:
    """Build (or keep) the gear pair of ``spec``; the study's ``gears`` section.

    A pair built in this run is kept under ``_built`` for the print stage.
    """
    if spec.gears is None:
        return {"enabled": False, "status": "not in the study"}
    g = spec.gears
    folder = out / "gears"
    section = {"enabled": True, "folder": "gears", "status": Outcome.FAILED}
    progress.stage("gear pair", None)
    try:
        table_digest = None
        if g.ratio_table is not None:
            table_digest = file_digest(Path(g.ratio_table))
        digest = json_digest({"gears": g.to_record(), "table": table_digest,
                              "material": spec.prints.material})
        section["inputs_sha256"] = digest
        stamp = folder / "stage.json"
        current = stage_current(stamp, digest)
        if current is None:
            design = gear_design_for(gear_design(g), spec.prints.material)
            choice = None
            # What an earlier run wrote beside the pair goes first: a file
            # left from it would stand beside a pair it was not made for.
            for name in _STAGE_FILES:
                (folder / name).unlink(missing_ok=True)
            if not g.choose and (folder / "choose" / "choice.json").exists():
                shutil.rmtree(folder / "choose")
            if g.choose:
                built, choice = _chosen(spec, design, folder)
                if built is None:
                    raise InfeasibleDesign(f"no candidate of the design search meshes: "
                                           f"{choice['why']}")
            else:
                built = build_pair(design)
            section["_built"] = built
            record = write_pair(built, folder, pictures=True)
            current = write_stamp(stamp, {"inputs_sha256": digest, "record": record,
                                          "strength": _strength(built, spec, folder),
                                          "stroke": _stroke(spec, folder, record["meshes"]),
                                          "choice": choice})
        record = current["record"]
        files = record["files"]
        section.update(
            status=record["verdict"], verdict=record["verdict"],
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
        section.update(status=Outcome.FAILED, reason=str(exc))
        folder.mkdir(parents=True, exist_ok=True)
        atomic_write_text(folder / "error.txt", f"the gear pair could not be built:\n{exc}\n")
        section["log"] = "gears/error.txt"
    progress.step(gear_line(section))
    return section


def gear_line(section: dict) -> str:
    """One line on the finished gear stage."""
    if section.get("status") == Outcome.FAILED:
        return f"gear pair failed: {section.get('reason')}"
    line = f"gear pair {section.get('status')}"
    wr = section.get("working_range_rad")
    if wr:
        line += f", working range {math.degrees(wr[0]):.1f} to {math.degrees(wr[1]):.1f} deg"
    teeth = section.get("teeth") or {}
    if teeth:
        line += ", teeth " + " + ".join(str(v) for v in teeth.values())
    strength = section.get("strength") or {}
    if strength.get("status") == "rated":
        line += f", minimum safety factor {strength['min_safety_factor']:.2f} ({strength['material']})"
    stroke = section.get("stroke") or {}
    if stroke.get("status") == "simulated":
        line += (f", jump {stroke['as_cut']['jump_height_m']:.3f} m as cut "
                 f"({stroke['difference']['jump_height_rel'] * 100:+.1f} % from the design)")
    if section.get("reasons"):
        line += f": {'; '.join(section['reasons'])}"
    return line
