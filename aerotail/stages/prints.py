"""The print stage: every part of the study written, checked and sliced in ``prints/``.

:func:`write_print_set` makes a print set from its sources (DI designs, a
gear pair, the leg's pinion and rack); the stage calls it for the study's
parts, and ``aerotail prints`` for the parts of one design or pair folder.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from enum import StrEnum

from aerotail.stages.common import StageInputs, frozen, plain, stage_current, write_stamp
from aerotail.stages.designs import DesignsResult
from aerotail.stages.gears import GearStageResult
from aerotail.study_spec import StudySpec
from gears.body import Bore
from gears.pair import GearPair, GearPairDesign, build_pair
from geomtools.cores import CorePool
from geomtools.errors import AerotailError, MissingComponent
from geomtools.records import json_digest, read_json
from prints.manifest import write_prints
from prints.partset import di_parts, gear_design_for, gear_parts, spur_rack_parts

__all__ = ["PinionRack", "PrintRun", "PrintSource", "PrintStageResult", "PrintStatus", "print_parts", "prints_stage",
           "write_print_set"]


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


@dataclass(frozen=True)
class PinionRack:
    """The leg's spur pinion and its rack (:func:`prints.partset.spur_rack_parts`), SI units."""

    teeth: int
    module_m: float
    rack_teeth: int
    pressure_angle_rad: float
    thickness_m: float
    bore: Bore
    backlash_m: float


@dataclass(frozen=True)
class PrintSource:
    """What one print set is made from: DI designs, a gear pair, a pinion and rack.

    Attributes
    ----------
    designs : tuple of (str, DIDesign)
        Each DI's name and design: its frame, film mould and tail.
    pair : GearPair or None
        A built pair, printed when it meshes; its bore clearance must be the
        material's (:func:`prints.partset.gear_design_for`).
    pair_design : GearPairDesign or None
        Built in the material when ``pair`` is None.
    pinion : PinionRack or None
    """

    designs: tuple = ()
    pair: GearPair | None = None
    pair_design: GearPairDesign | None = None
    pinion: PinionRack | None = None


@dataclass(frozen=True)
class PrintRun:
    """A print set written: its manifest (:mod:`prints.manifest`) and a note
    when it could not be sliced (no PrusaSlicer)."""

    manifest: Mapping
    note: str | None = None


def print_parts(source: PrintSource, material) -> list:
    """Every part of ``source`` in ``material``: DI frames, moulds and tails,
    the gear bodies, and the pinion and rack."""
    parts = di_parts(list(source.designs), material) if source.designs else []
    if source.pair is not None or source.pair_design is not None:
        pair = source.pair if source.pair is not None else build_pair(gear_design_for(source.pair_design, material))
        parts += gear_parts(pair, material, rebuild=False)
    if source.pinion is not None:
        p = source.pinion
        parts += spur_rack_parts(p.teeth, p.module_m, p.pressure_angle_rad, p.thickness_m, p.bore,
                                 p.rack_teeth, material, backlash_m=p.backlash_m, prefix="leg")
    return parts


def write_print_set(source: PrintSource, material, folder, slice: bool, formats,
                    started: Callable[[int], Callable[[str], None]] | None = None,
                    pool: CorePool | None = None) -> PrintRun:
    """Make, lay flat, check and slice every part of ``source`` into ``folder``.

    The one way a print set is made: the study's print stage and ``aerotail
    prints`` both call it.  Without PrusaSlicer the parts are still
    written and checked, and the run's note says why they were not sliced.

    Parameters
    ----------
    material : Material or str
    folder : path-like
        Written by :func:`prints.manifest.write_prints` (an earlier
        manifest there lets unchanged parts keep their slices).
    slice : bool
    formats : iterable of FileFormat
        Of :data:`prints.manifest.PRINT_FORMATS`.
    started : callable(int) -> callable(str), optional
        Told the number of parts once they are made; returns what is told
        one line as each part is done.
    pool : CorePool, optional
        Cores to slice on.

    Raises
    ------
    AerotailError
        When a part cannot be made, or a printer does not print the material.
    """
    parts = print_parts(source, material)
    step = started(len(parts)) if started is not None else None
    try:
        manifest = write_prints(parts, folder, slice=slice, progress=step, pool=pool, formats=formats)
    except MissingComponent as exc:
        note = f"{exc}: the parts are written and checked but not sliced"
        return PrintRun(write_prints(parts, folder, slice=False, formats=formats), note)
    return PrintRun(manifest)


def _source(spec: StudySpec, built, gears: GearStageResult) -> PrintSource:
    """What the study prints: its built designs, its pair when it meshes, the
    leg's pinion and rack when asked for."""
    pinion = None
    if spec.prints.pinion_teeth is not None and spec.gears is not None:
        pinion = PinionRack(spec.prints.pinion_teeth, spec.prints.pinion_module_m, spec.prints.rack_teeth,
                            spec.gears.pressure_angle_rad, spec.gears.thickness_m, spec.gears.bore_spec(),
                            spec.gears.backlash_m)
    pair = pair_design = None
    if gears.meshes:
        pair = gears.built
        if pair is None:
            pair_design = spec.gears.pair_design()
    return PrintSource(designs=tuple(built), pair=pair, pair_design=pair_design, pinion=pinion)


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
        def started(count):
            return progress.stage("print parts and slicer checks", count).step

        try:
            run = write_print_set(_source(spec, built, gears), material, folder, spec.prints.slice,
                                  spec.prints.formats, started=started, pool=inputs.cores)
        except AerotailError as exc:
            return PrintStageResult(frozen({**section, "status": PrintStatus.FAILED, "reason": str(exc),
                                            "parts": []}))
        current = write_stamp(stamp, {"inputs_sha256": digest, "note": run.note})
    manifest = read_json(folder / "manifest.json")
    section.update(status=PrintStatus.DONE, note=current.get("note"), printer=manifest.get("printers"),
                   slicer=manifest.get("slicer"),
                   parts=[{**part, "file": f"prints/{part['file']}",
                           "files": [{**f, "file": None if f.get("file") is None else f"prints/{f['file']}"}
                                     for f in part.get("files") or []]} for part in manifest["parts"]])
    return PrintStageResult(frozen(section))
