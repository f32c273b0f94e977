"""The print stage: every part of the study written, checked and sliced in ``prints/``."""

from __future__ import annotations

from pathlib import Path

from aerotail.stages.common import Outcome, StudyProgress, stage_current, write_stamp
from aerotail.studyfile import gear_design
from geomtools.units import parse_quantity
from gears.body import Bore
from gears.pair import build_pair
from geomtools.errors import AerotailError, MissingComponent
from geomtools.records import json_digest, read_json
from prints.manifest import write_prints
from geomtools.materials import get_material
from prints.partset import di_parts, gear_design_for, gear_parts, spur_rack_parts

__all__ = ["prints_stage"]


def _print_parts(spec, built, gears: dict, gear_ok: bool, material) -> list:
    """Every part the study prints: DI frames, moulds and tails, the gear bodies,
    and the pinion and rack when asked for."""
    parts = di_parts(built, material) if built else []
    if gear_ok:
        pair = gears.get("_built")
        if pair is None:
            pair = build_pair(gear_design_for(gear_design(spec.gears), material))
        parts += gear_parts(pair, material, rebuild=False)
    if spec.prints.pinion_teeth is not None and spec.gears is not None:
        bore = Bore.parse(spec.gears.bore, lambda text: parse_quantity(text, "length", "mm"))
        parts += spur_rack_parts(spec.prints.pinion_teeth, spec.prints.pinion_module_m,
                                 spec.gears.pressure_angle_rad, spec.gears.thickness_m, bore,
                                 spec.prints.rack_teeth, material,
                                 backlash_m=spec.gears.backlash_m, prefix="leg")
    return parts


def prints_stage(spec, designs: list[dict], gears: dict, out: Path, progress: StudyProgress) -> dict:
    """Write, check and slice (or keep) every part; the study's ``prints`` section."""
    if not spec.prints.run:
        return {"enabled": False, "note": "print parts switched off in the study ([prints] run = false)",
                "parts": []}
    material = get_material(spec.prints.material)
    built = [(row["name"], row["_design"]) for row in designs if row["status"] != Outcome.FAILED]
    gear_ok = gears.get("enabled") and gears.get("status") == "meshes"
    digest = json_digest({"designs": [(name, design.to_record()) for name, design in built],
                          "gears": gears.get("inputs_sha256") if gear_ok else None,
                          "material": material.name, "slice": spec.prints.slice,
                          "pinion": [spec.prints.pinion_teeth, spec.prints.pinion_module_m,
                                     spec.prints.rack_teeth]})
    folder = out / "prints"
    stamp = folder / "stage.json"
    section = {"enabled": True, "manifest": "prints/manifest.json", "material": material.name}
    current = stage_current(stamp, digest)
    if current is None:
        try:
            parts = _print_parts(spec, built, gears, gear_ok, material)
        except AerotailError as exc:
            return {**section, "status": Outcome.FAILED, "reason": str(exc), "parts": []}
        progress.stage("print parts and slicer checks", len(parts))
        note = None
        try:
            write_prints(parts, folder, slice=spec.prints.slice, progress=progress.step)
        except MissingComponent as exc:
            note = f"{exc}: the parts are written and checked but not sliced"
            write_prints(parts, folder, slice=False)
        except AerotailError as exc:
            return {**section, "status": Outcome.FAILED, "reason": str(exc), "parts": []}
        current = write_stamp(stamp, {"inputs_sha256": digest, "note": note})
    manifest = read_json(folder / "manifest.json")
    section.update(status=Outcome.DONE, note=current.get("note"), printer=manifest.get("printers"),
                   slicer=manifest.get("slicer"),
                   parts=[{**part, "file": f"prints/{part['file']}"} for part in manifest["parts"]])
    return section
