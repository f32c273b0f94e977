"""The gear stage: the study's gear pair, its checks and pictures, in ``gears/``."""

from __future__ import annotations

import math
from pathlib import Path

from aerotail.stages.common import Outcome, StudyProgress, stage_current, write_stamp
from aerotail.studyfile import gear_design
from gears.pair import build_pair, write_pair
from geomtools.errors import AerotailError
from geomtools.export import atomic_write_text
from geomtools.records import file_digest, json_digest
from prints.partset import gear_design_for

__all__ = ["gear_stage"]

#: Pictures of the pair the report shows: section key -> key of the pair's files.
_PICTURES = (("pair", "pair_picture"), ("ratio", "ratio_picture"), ("torque", "torque_picture"),
             ("animation", "animation"))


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
            built = build_pair(design)
            section["_built"] = built
            record = write_pair(built, folder, pictures=True)
            current = write_stamp(stamp, {"inputs_sha256": digest, "record": record})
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
            parts={name: f"gears/{files[name]}" for name in ("driving", "driven") if name in files})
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
    if section.get("reasons"):
        line += f": {'; '.join(section['reasons'])}"
    return line
