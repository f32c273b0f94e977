"""The design stage: every design of a study, built into ``designs/NAME/``."""

from __future__ import annotations

from pathlib import Path

from aerotail.stages.common import Outcome, StudyProgress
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
from geomtools.materials import get_material
from geomtools.records import RecordFileError, json_digest

__all__ = ["design_stage", "resolve_designs"]


def resolve_designs(spec, optimisation: FrameOptimisation) -> list[tuple[str, DIDesign | None, str | None]]:
    """Every design of the study as ``(name, DIDesign, None)`` or, when it
    cannot be made, ``(name, None, reason)``."""
    material = get_material(spec.prints.material)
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


def design_stage(spec, optimisation, out: Path, preview: bool, progress: StudyProgress) -> list[dict]:
    """Build (or keep) every design; one row per design, failures with their reason.

    A built row keeps its :class:`DIDesign` under ``_design`` and its read-back
    record under ``_record`` for the later stages (the study drops both).
    """
    resolved = resolve_designs(spec, optimisation)
    progress.stage("building designs", len(resolved))
    rows = []
    for name, design, reason in resolved:
        folder = out / "designs" / name
        row = {"name": name, "folder": f"designs/{name}", "status": Outcome.FAILED, "preview": None}
        if design is not None:
            digest = json_digest({"inputs": design.to_record(), "preview": preview})
            try:
                row["status"] = Outcome.CURRENT
                record = _current_record(folder, digest)
                if record is None:
                    di_set = build_di_set(design)
                    di_set.record["inputs_sha256"] = digest
                    write_di_set(di_set, folder, preview=preview)
                    record = DesignRecord.from_record(folder)
                    row["status"] = Outcome.BUILT
            except AerotailError as exc:
                reason = str(exc)
                row["status"] = Outcome.FAILED
        if row["status"] == Outcome.FAILED:
            # The note replaces the folder whole: an earlier build's parts do
            # not belong beside this failure.
            with staged_folder(folder, DESIGN_OUTPUT) as build:
                atomic_write_text(build / "error.txt", f"design {name} could not be built:\n{reason}\n")
            row.update(error=reason, log=f"designs/{name}/error.txt")
        else:
            frame = design.frame
            row.update(n_ribs=frame.n_ribs, rim_m=frame.rim_m, film=design.film.kind.value,
                       arch=design.film.arch.value, style=int(design.style),
                       frontal_area_m2=frame.frontal_area_m2,
                       frame_mass_kg=record.frame_mass_kg, reference_length_m=record.reference_length_m,
                       preview=f"designs/{name}/{record.preview}" if record.preview else None)
            row["_design"] = design
            row["_record"] = record
        rows.append(row)
        progress.step(f"design {name} {row['status']}"
                      + (f": {row['error']}" if row["status"] == Outcome.FAILED else ""))
    return rows
