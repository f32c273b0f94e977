"""The slicer figures section: the printer, then the print-ready parts with
their files (the STL and any STEP, DXF or 3MF beside it), volume, solid mass,
bounding box, slicer time and filament, and the renders.

Two masses stand side by side and say which is which: the solid mass is the
part's volume times its material's density, as if it were printed solid; the
filament is what the slicer lays down with the printer's infill, perimeters
and solid layers, the weight of the part as printed.  A film's mould depends
on the frame and the film only, not on the connection style, so one mould
serves both styles of a design (the record's ``source.used_by``): a style-2
design has no mould row of its own, and the table's note says whose it uses.
"""

from __future__ import annotations

from aerotail.report.blocks import Block, Flag, Gallery, Heading, Para, Row, Spans, Table, row, spans
from aerotail.report.formatting import StudyFiles, hours_minutes, is_number, items, num, section, yes_no

__all__ = ["prints_section"]

#: The kind of a part that is a film's mould.
_MOULD = "di-mould"


def _file_links(part: dict, files: StudyFiles) -> tuple:
    """The part's STL, then each file beside it (STEP, DXF, 3MF) by its format."""
    out = files.link(part.get("file"))
    for entry in items(part.get("files")):
        if isinstance(entry, dict) and entry.get("format") != "stl" and entry.get("file"):
            out += (" · ",) + files.link(entry["file"], str(entry.get("format", "?")).upper())
    return out


def _mm(value) -> str:
    return f"{value * 1e3:.2g} mm" if is_number(value) else "–"


def _printer_rows(name: str, printer: dict, files: StudyFiles) -> tuple[Row, ...]:
    """A printer profile's settings, worded, in mm and percent."""
    bed = printer.get("bed_size_mm")
    bed_text = (" × ".join(f"{v:.0f}" for v in bed) + " mm"
                if isinstance(bed, (list, tuple)) and all(is_number(v) for v in bed) else "–")
    fill = printer.get("fill_density")
    infill = (f"{fill * 100:.0f} %" if is_number(fill) else "–") + (
        f", {printer['fill_pattern']} pattern" if printer.get("fill_pattern") else "")
    supports = printer.get("supports")
    rows = [row("printer profile", str(printer.get("name") or name)),
            row("technology", str(printer.get("technology") or "–").upper()),
            row("bed size", bed_text),
            row("nozzle diameter", _mm(printer.get("nozzle_diameter_m"))),
            row("layer height (first layer)", f"{_mm(printer.get('layer_height_m'))} "
                                              f"({_mm(printer.get('first_layer_height_m'))})"),
            row("perimeters", num(printer.get("perimeters"), decimals=0)),
            row("solid layers, top and bottom", f"{num(printer.get('top_solid_layers'), decimals=0)} and "
                                                f"{num(printer.get('bottom_solid_layers'), decimals=0)}"),
            row("infill", infill),
            row("supports", "–" if supports is None else ("yes" if supports else "no"))]
    configs = printer.get("configs") if isinstance(printer.get("configs"), dict) else {}
    for material, config in configs.items():
        if not isinstance(config, dict):
            continue
        digest = str(config.get("config_sha256") or "")
        path = config.get("config")
        cell: Spans = (files.link_if_present(f"prints/{path}", str(path), str(path)) if path else ("–",))
        rows.append(row(f"slicer profile for {material}", spans(cell, f" (SHA-256 {digest[:12]}…)" if digest else "")))
    return tuple(rows)


def _masses_note(parts: list[dict], printer: dict | None) -> Spans:
    densities = {}
    for p in parts:
        if is_number(p.get("mass_kg")) and is_number(p.get("volume_m3")) and p["volume_m3"] > 0:
            densities.setdefault(str(p.get("material") or "?"), p["mass_kg"] / p["volume_m3"])
    rho = ", ".join(f"{m} {d / 1e3:.2f} g/cm³" for m, d in densities.items())
    how = ""
    if printer:
        fill = printer.get("fill_density")
        how = (f" ({fill * 100:.0f} % {printer.get('fill_pattern') or ''} infill, {printer.get('perimeters')} "
               f"perimeters, {printer.get('top_solid_layers')} top and {printer.get('bottom_solid_layers')} bottom "
               "solid layers)" if is_number(fill) else "").replace("  ", " ")
    return (f"Solid mass: the part's volume times its material's density ({rho or 'not recorded'}), as if printed "
            f"solid. Filament: what the slicer lays down with the printer's settings{how}, the weight of the part "
            "as printed; mostly hollow parts such as the moulds weigh far less printed than solid.",)


def _mould_note(parts: list[dict]) -> Spans | None:
    shared = []
    for p in parts:
        source = p.get("source") if isinstance(p.get("source"), dict) else {}
        users = [str(u) for u in source.get("used_by") or []]
        if p.get("kind") == _MOULD and len(users) > 1:
            shared.append(f"{p.get('part')} serves {' and '.join(users)}")
    if not shared:
        return None
    return ("One mould per frame and film: the mould shapes the film, which the connection style does not change, "
            "so a style-2 design casts its film in its style-1 twin's mould and has no mould row of its own ("
            + "; ".join(shared) + ").",)


def prints_section(summary: dict, files: StudyFiles) -> list[Block]:
    """The parts a study made ready to print, with a total row, or that it made none."""
    prints = section(summary, "prints")
    parts = items(prints.get("parts"))
    if not parts:
        return [Para(("No print-ready parts in this study.",), "muted")]
    blocks: list[Block] = [Para(("Manifest: ",) + files.link(prints.get("manifest")))]
    printers = prints.get("printer") if isinstance(prints.get("printer"), dict) else {}
    # An older record's printer block is the settings themselves, not keyed by profile.
    if printers and not all(isinstance(v, dict) for v in printers.values()):
        printers = {str(printers.get("name") or "printer"): printers}
    slicer = prints.get("slicer") if isinstance(prints.get("slicer"), dict) else {}
    for name, printer in printers.items():
        rows = _printer_rows(name, printer, files)
        if slicer.get("version"):
            rows += (row("slicer", str(slicer["version"])),)
        blocks += [Heading(3, "Printer"), Table(("setting", "value"), rows,
                                                dashes=(("value", "not in the printer's profile"),))]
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
    not_sliced = "the part was not sliced (see “sliced”), so the slicer gave no figure"
    notes = [_masses_note(parts, next(iter(printers.values()), None))]
    moulds = _mould_note(parts)
    if moulds:
        notes.append(moulds)
    blocks += [Heading(3, "Parts"),
               Table(("part", "file", "material", "volume (cm³)", "solid mass (g)", "bounding box (mm)",
                      "watertight", "sliced", "print time (h:mm)", "filament (g)", "problems"), tuple(rows),
                     dashes=(("file", "no file recorded"), ("material", "no material recorded"),
                             ("volume (cm³)", "no volume recorded"), ("solid mass (g)", "no mass recorded"),
                             ("bounding box (mm)", "no bounding box recorded"),
                             ("watertight", "not checked"), ("sliced", "no slicer result recorded"),
                             ("print time (h:mm)", not_sliced), ("filament (g)", not_sliced)),
                     notes=tuple(notes))]
    renders = prints.get("renders") if isinstance(prints.get("renders"), dict) else {}
    if renders:
        blocks += [Heading(3, "Renders"),
                   Gallery(tuple(files.picture(rel, f"part {part}") for part, rel in renders.items()))]
    return blocks
