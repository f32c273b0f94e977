"""The slicer figures section: the print-ready parts with their files (the
STL and any STEP, DXF or 3MF beside it), volume, mass, bounding box, slicer
time and filament, the printer and the renders."""

from __future__ import annotations

from aerotail.report.blocks import Block, Flag, Gallery, Heading, Para, Table, row, spans
from aerotail.report.formatting import (StudyFiles, hours_minutes, is_number, items, key_value_table, num, section,
                                        yes_no)

__all__ = ["prints_section"]


def _file_links(part: dict, files: StudyFiles) -> tuple:
    """The part's STL, then each file beside it (STEP, DXF, 3MF) by its format."""
    out = files.link(part.get("file"))
    for entry in items(part.get("files")):
        if isinstance(entry, dict) and entry.get("format") != "stl" and entry.get("file"):
            out += (" · ",) + files.link(entry["file"], str(entry.get("format", "?")).upper())
    return out


def prints_section(summary: dict, files: StudyFiles) -> list[Block]:
    """The parts a study made ready to print, with a total row, or that it made none."""
    prints = section(summary, "prints")
    parts = items(prints.get("parts"))
    if not parts:
        return [Para(("No print-ready parts in this study.",), "muted")]
    blocks: list[Block] = [Para(("Manifest: ",) + files.link(prints.get("manifest")))]
    if isinstance(prints.get("printer"), dict) and prints["printer"]:
        blocks += [Heading(3, "Printer"), key_value_table(prints["printer"], ("setting", "value"))]
    rows = []
    totals: dict[str, float | None] = {"mass_kg": None, "print_time_s": None, "filament_g": None}
    for p in parts:
        for key, total in totals.items():
            if is_number(p.get(key)):
                totals[key] = (total or 0.0) + p[key]
        bbox = p.get("bbox_mm")
        bbox_text = (" × ".join(f"{v:.1f}" for v in bbox)
                     if isinstance(bbox, (list, tuple)) and all(is_number(v) for v in bbox) else num(bbox))
        problems = [str(v) for v in p.get("problems") or []]
        tone = "bad" if p.get("watertight") is False else ("warn" if problems or p.get("sliced") is False else None)
        rows.append(row(str(p.get("part", "?")), _file_links(p, files), str(p.get("material") or "–"),
                        num(p.get("volume_m3"), "cm3"), num(p.get("mass_kg"), "g"), bbox_text,
                        yes_no(p.get("watertight")), yes_no(p.get("sliced"), "warn"),
                        hours_minutes(p.get("print_time_s")), num(p.get("filament_g"), decimals=1),
                        spans(Flag("problems", "warn"), ": " + "; ".join(problems)) if problems else "none",
                        tone=tone))
    rows.append(row("total", "", "", "", num(totals["mass_kg"], "g"), "", "", "",
                    hours_minutes(totals["print_time_s"]), num(totals["filament_g"], decimals=1), ""))
    blocks += [Heading(3, "Parts"),
               Table(("part", "file", "material", "volume (cm³)", "mass (g)", "bounding box (mm)", "watertight",
                      "sliced", "print time (h:mm)", "filament (g)", "problems"), tuple(rows))]
    renders = prints.get("renders") if isinstance(prints.get("renders"), dict) else {}
    if renders:
        blocks += [Heading(3, "Renders"),
                   Gallery(tuple(files.picture(rel, f"part {part}") for part, rel in renders.items()))]
    return blocks
