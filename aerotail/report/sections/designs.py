"""The designs section: a row per design with its record or its error, and
the designs' previews."""

from __future__ import annotations

from aerotail.report.blocks import Block, Gallery, Heading, Para, Spans, Table, row, spans
from aerotail.report.formatting import StudyFiles, count, items, num, row_tone, scalar, status_flag
from aerotail.stages.designs import DesignStatus
from drag_inducers.films import FilmKind

__all__ = ["designs_section"]

#: What the arch cell of a dome or flat film shows.
_NOT_APPLICABLE = "n/a"


def _preview_path(design: dict):
    """The preview's path; ``preview: true`` (older records) means the folder's preview.png."""
    preview = design.get("preview")
    if preview is True and design.get("folder"):
        return f"{design['folder']}/preview.png"
    return preview


def designs_section(summary: dict, files: StudyFiles) -> list[Block]:
    """The study's designs and their previews, or that it has none."""
    designs = items(summary.get("designs"))
    if not designs:
        return [Para(("The study has no designs.",), "muted")]
    rows = []
    for d in designs:
        folder = d.get("folder")
        record = files.link_if_present(f"{folder}/design.json", "design.json", str(folder)) if folder else ("–",)
        note: Spans = ()
        if d.get("status") == DesignStatus.FAILED:
            note = spans(str(d.get("error") or "no reason recorded"), " — log: ", files.link(d.get("log")))
        film = d.get("film")
        # The arch (which edges the film's arches span) shapes semi-cylinders only.
        arch = (str(d.get("arch") or "–") if film == FilmKind.SEMI_CYLINDER
                else _NOT_APPLICABLE if film else "–")
        rows.append(row(str(d.get("name", "?")), status_flag(d.get("status")), count(d.get("n_ribs")),
                        num(d.get("rim_m"), "mm"), str(film) if film else "–", arch,
                        scalar(d.get("style")) if d.get("style") is not None else "–",
                        num(d.get("frontal_area_m2"), "cm2"), num(d.get("frame_mass_kg"), "g", 3),
                        record, note or "none", tone=row_tone(d.get("status"))))
    failed = "a failed design has no figures; the error column says why"
    notes = ()
    if any(r.cells[5] == (_NOT_APPLICABLE,) for r in rows):
        notes = ((f"{_NOT_APPLICABLE} under “arch”: the arch (arches across the short or the long edges) applies "
                  "to semi-cylinder films only; a dome or a flat film has none.",),)
    blocks: list[Block] = [Table(("design", "status", "n ribs", "rim b (mm)", "film", "arch", "style",
                                  "frontal area (cm²)", "frame mass (g)", "record", "error"), tuple(rows),
                                 dashes=(("status", "no status recorded"), ("record", "no folder recorded"),
                                         *((t, failed) for t in ("n ribs", "rim b (mm)", "film", "arch", "style",
                                                                 "frontal area (cm²)", "frame mass (g)"))),
                                 notes=notes),
                           Heading(3, "Design previews")]
    with_preview = [d for d in designs if d.get("preview")]
    if with_preview:
        blocks.append(Gallery(tuple(files.picture(_preview_path(d), f"design {d.get('name', '?')}")
                                    for d in with_preview)))
    without = [str(d.get("name", "?")) for d in designs if not d.get("preview")]
    if without:
        blocks.append(Para((f"No preview for: {', '.join(without)}.",), "muted"))
    return blocks
