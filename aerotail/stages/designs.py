"""The design stage: every design of a study, built into ``designs/NAME/``."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from enum import StrEnum
from pathlib import Path

from aerotail.stages.common import StageInputs, frozen, plain
from aerotail.stages.frames import FrameStageResult
from aerotail.study_spec import StudySpec
from drag_inducers.build import DESIGN_OUTPUT, DIDesign, build_di_set, write_di_set
from drag_inducers.design_record import DesignRecord
from drag_inducers.films import FilmDesign
from drag_inducers.frame import FrameDesign
from drag_inducers.layout import ConnectionStyle
from drag_inducers.optimise import FrameOptimisation
from drag_inducers.rig import rig_entries
from geomtools.errors import AerotailError, InfeasibleDesign
from geomtools.atomic import atomic_write_text
from geomtools.outdir import staged_folder
from geomtools.records import RecordFileError, json_digest

__all__ = ["DesignRow", "DesignStatus", "DesignsResult", "design_stage", "resolve_designs"]


class DesignStatus(StrEnum):
    """How a design of the study ended (its row's ``status``)."""

    #: Built by this run.
    BUILT = "built"
    #: Kept: an earlier run built it from the same inputs.
    CURRENT = "current"
    #: Could not be built; the row holds the reason.
    FAILED = "failed"


@dataclass(frozen=True)
class DesignRow:
    """One design of the study: its status, its figures, and, when it was
    built in this run or kept, the design and its read-back record."""

    name: str
    status: DesignStatus
    preview: str | None = None
    error: str | None = None
    #: The built design's figures (``n_ribs``, ``rim_m``, ``film`` ... ``reference_length_m``).
    figures: Mapping = field(default_factory=dict)
    design: DIDesign | None = field(default=None, compare=False, repr=False)
    record: DesignRecord | None = field(default=None, compare=False, repr=False)

    @property
    def folder(self) -> str:
        return f"designs/{self.name}"

    @property
    def built(self) -> bool:
        return self.status != DesignStatus.FAILED

    def to_record(self) -> dict:
        row = {"name": self.name, "folder": self.folder, "status": self.status, "preview": self.preview}
        if self.built:
            row.update(plain(self.figures))
        else:
            row.update(error=self.error, log=f"{self.folder}/error.txt")
        return row

    @classmethod
    def from_record(cls, record: Mapping) -> "DesignRow":
        figures = {k: v for k, v in record.items()
                   if k not in ("name", "folder", "status", "preview", "error", "log")}
        return cls(name=record["name"], status=DesignStatus(record["status"]), preview=record.get("preview"),
                   error=record.get("error"), figures=frozen(figures))


@dataclass(frozen=True)
class DesignsResult:
    """Every design of the study, in the study's order."""

    rows: tuple[DesignRow, ...]

    @property
    def built(self) -> tuple[DesignRow, ...]:
        return tuple(row for row in self.rows if row.built)

    def to_record(self) -> list[dict]:
        return [row.to_record() for row in self.rows]

    @classmethod
    def from_record(cls, record: list) -> "DesignsResult":
        return cls(tuple(DesignRow.from_record(row) for row in record))

    def warnings(self) -> list[str]:
        return [f"design {row.name} failed and is not ranked: {row.error}" for row in self.rows if not row.built]


def resolve_designs(spec: StudySpec, optimisation: FrameOptimisation) -> list[tuple[str, DIDesign | None, str | None]]:
    """Every design of the study as ``(name, DIDesign, None)`` or, when it
    cannot be made, ``(name, None, reason)``."""
    material = spec.prints.material
    out = []
    frames = {c.n_ribs: c for c in optimisation.candidates if c.feasible}
    if spec.rig_designs:
        for entry in rig_entries():
            if entry.n_ribs not in frames:
                out.append((entry.name, None, f"no feasible optimal frame with {entry.n_ribs} ribs under "
                                              f"the study's limits"))
                continue
            try:
                design = DIDesign(frame=frames[entry.n_ribs].design(), film=entry.film, style=entry.style,
                                  material=material)
            except AerotailError as exc:
                out.append((entry.name, None, str(exc)))
                continue
            out.append((entry.name, design, None))
    for entry in spec.designs:
        try:
            if entry.rim_m is not None:
                frame = FrameDesign(entry.ribs, entry.rim_m, optimisation.limits.frame_length_m)
            elif entry.ribs in frames:
                frame = frames[entry.ribs].design()
            else:
                raise InfeasibleDesign(f"no feasible optimal frame with {entry.ribs} ribs under the "
                                       f"study's limits; give a rim")
            design = DIDesign(frame=frame, film=FilmDesign(entry.film, entry.arch),
                              style=ConnectionStyle.parse(entry.style), material=material)
        except AerotailError as exc:
            out.append((entry.name, None, str(exc)))
            continue
        out.append((entry.name, design, None))
    return out


def _current_record(folder: Path, digest: str) -> DesignRecord | None:
    """The record in ``folder`` if it was built from inputs of hash ``digest``, else None."""
    try:
        record = DesignRecord.from_record(folder)
    except RecordFileError:
        return None
    return record if record.inputs_sha256 == digest else None


def design_stage(inputs: StageInputs, frames: FrameStageResult) -> DesignsResult:
    """Build (or keep) every design; one row per design, failures with their reason."""
    resolved = resolve_designs(inputs.spec, frames.optimisation)
    bar = inputs.progress.stage("building designs", len(resolved))
    rows = []
    for name, design, reason in resolved:
        folder = inputs.out / "designs" / name
        record = None
        if design is not None:
            digest = json_digest({"inputs": design.to_record(), "preview": inputs.preview})
            try:
                status = DesignStatus.CURRENT
                record = _current_record(folder, digest)
                if record is None:
                    di_set = build_di_set(design)
                    di_set.record["inputs_sha256"] = digest
                    write_di_set(di_set, folder, preview=inputs.preview)
                    record = DesignRecord.from_record(folder)
                    status = DesignStatus.BUILT
            except AerotailError as exc:
                reason = str(exc)
                record = None
        if record is None:
            # The note replaces the folder whole: an earlier build's parts do
            # not belong beside this failure.
            with staged_folder(folder, DESIGN_OUTPUT) as build:
                atomic_write_text(build / "error.txt", f"design {name} could not be built:\n{reason}\n")
            row = DesignRow(name, DesignStatus.FAILED, error=reason)
        else:
            frame = design.frame
            figures = dict(n_ribs=frame.n_ribs, rim_m=frame.rim_m, film=design.film.kind.value,
                           arch=design.film.arch.value, style=int(design.style),
                           frontal_area_m2=frame.frontal_area_m2, frame_mass_kg=record.frame_mass_kg,
                           reference_length_m=record.reference_length_m)
            row = DesignRow(name, status, preview=f"designs/{name}/{record.preview}" if record.preview else None,
                            figures=frozen(figures), design=design, record=record)
        rows.append(row)
        bar.step(f"design {name} {row.status}" + ("" if row.built else f": {row.error}"))
    return DesignsResult(tuple(rows))
