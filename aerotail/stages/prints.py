"""The print stage: every part of the study written, checked and sliced in ``prints/``."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from enum import StrEnum

from aerotail.stages.common import StageInputs, frozen, plain, stage_current, write_stamp
from aerotail.stages.designs import DesignsResult
from aerotail.stages.gears import GearStageResult
from aerotail.study_spec import StudySpec
from gears.pair import build_pair
from geomtools.errors import AerotailError, MissingComponent
from geomtools.records import json_digest, read_json
from prints.manifest import write_prints
from prints.partset import di_parts, gear_design_for, gear_parts, spur_rack_parts

__all__ = ["PrintStageResult", "PrintStatus", "prints_stage"]


class PrintStatus(StrEnum):
    """How the print stage ended."""

    #: Every part written and checked (and sliced, when asked and possible).
    DONE = "done"
    #: The parts could not be made; the section holds the reason.
    FAILED = "failed"


@dataclass(frozen=True)
class PrintStageResult:
    """The study's ``prints`` section (``prints/manifest.json`` beside it)."""

    record: Mapping

    @property
    def enabled(self) -> bool:
        return bool(self.record.get("enabled"))

    def to_record(self) -> dict:
        return plain(self.record)

    @classmethod
    def from_record(cls, record: Mapping) -> "PrintStageResult":
        return cls(frozen(record))

    def warnings(self) -> list[str]:
        out = [f"print part {part['part']}: {'; '.join(part['problems'])}"
               for part in self.record.get("parts", []) if part.get("problems")]
        if self.record.get("note") and self.enabled:
            out.append(self.record["note"])
        if self.record.get("status") == PrintStatus.FAILED:
            out.append(f"print parts failed: {self.record.get('reason')}")
        return out


def _print_parts(spec: StudySpec, built, gears: GearStageResult) -> list:
    """Every part the study prints: DI frames, moulds and tails, the gear bodies,
    and the pinion and rack when asked for, in the study's material."""
    material = spec.prints.material
    parts = di_parts(built, material) if built else []
    if gears.meshes:
        pair = gears.built
        if pair is None:
            pair = build_pair(gear_design_for(spec.gears.pair_design(), material))
        parts += gear_parts(pair, material, rebuild=False)
    if spec.prints.pinion_teeth is not None and spec.gears is not None:
        bore = spec.gears.bore_spec()
        parts += spur_rack_parts(spec.prints.pinion_teeth, spec.prints.pinion_module_m,
                                 spec.gears.pressure_angle_rad, spec.gears.thickness_m, bore,
                                 spec.prints.rack_teeth, material,
                                 backlash_m=spec.gears.backlash_m, prefix="leg")
    return parts


def prints_stage(inputs: StageInputs, designs: DesignsResult, gears: GearStageResult) -> PrintStageResult:
    """Write, check and slice (or keep) every part; the study's ``prints`` section."""
    spec, out, progress = inputs.spec, inputs.out, inputs.progress
    if not spec.prints.run:
        return PrintStageResult(frozen({"enabled": False, "parts": [],
                                        "note": "print parts switched off in the study ([prints] run = false)"}))
    material = spec.prints.material
    built = [(row.name, row.design) for row in designs.built]
    digest = json_digest({"designs": [(name, design.to_record()) for name, design in built],
                          "gears": gears.record.get("inputs_sha256") if gears.meshes else None,
                          "material": material.name, "slice": spec.prints.slice,
                          "formats": [f.value for f in spec.prints.formats],
                          "pinion": [spec.prints.pinion_teeth, spec.prints.pinion_module_m,
                                     spec.prints.rack_teeth]})
    folder = out / "prints"
    stamp = folder / "stage.json"
    section = {"enabled": True, "manifest": "prints/manifest.json", "material": material.name,
               "formats": [f.value for f in spec.prints.formats]}
    current = stage_current(stamp, digest)
    if current is None:
        try:
            parts = _print_parts(spec, built, gears)
        except AerotailError as exc:
            return PrintStageResult(frozen({**section, "status": PrintStatus.FAILED, "reason": str(exc),
                                            "parts": []}))
        bar = progress.stage("print parts and slicer checks", len(parts))
        note = None
        try:
            write_prints(parts, folder, slice=spec.prints.slice, progress=bar.step, pool=inputs.cores,
                         formats=spec.prints.formats)
        except MissingComponent as exc:
            note = f"{exc}: the parts are written and checked but not sliced"
            write_prints(parts, folder, slice=False, formats=spec.prints.formats)
        except AerotailError as exc:
            return PrintStageResult(frozen({**section, "status": PrintStatus.FAILED, "reason": str(exc),
                                            "parts": []}))
        current = write_stamp(stamp, {"inputs_sha256": digest, "note": note})
    manifest = read_json(folder / "manifest.json")
    section.update(status=PrintStatus.DONE, note=current.get("note"), printer=manifest.get("printers"),
                   slicer=manifest.get("slicer"),
                   parts=[{**part, "file": f"prints/{part['file']}",
                           "files": [{**f, "file": None if f.get("file") is None else f"prints/{f['file']}"}
                                     for f in part.get("files") or []]} for part in manifest["parts"]])
    return PrintStageResult(frozen(section))
