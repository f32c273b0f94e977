"""``aerotail prints``: the print set of one DI or one gear pair, laid flat, checked and sliced.

The folder given is recognised by its record: ``design.json`` of a T-frame
DI (``aerotail di build``, or a study's ``designs/NAME/``) or
``mesh_check.json`` of a gear pair that meshes (``aerotail gears build``).
Its parts are made in the print material and written, checked and sliced
by :func:`aerotail.stages.prints.write_print_set`, the study's own print
stage, into ``--out``: the STLs (mm, laid flat), G-code, the slicer
profiles and ``manifest.json`` (:mod:`prints.manifest`).

``--out`` is replaced whole by each run (:mod:`geomtools.outdir`); a rerun
keeps, from the print set it replaces, the slice of every part whose STL,
material, printer and slicer are unchanged (:mod:`prints.folder`).
"""

from __future__ import annotations

import re
from pathlib import Path

import click
from rich.console import Console
from rich.table import Table

from aerotail.cli._common import (
    OUT_FOLDER,
    ItemLog,
    claimed,
    design_errors,
    emit,
    fail,
    formats_option,
    json_option,
    option_given,
    progress,
    quantity_option,
)
from aerotail.stages.prints import PinionRack, PrintSource, write_print_set
from drag_inducers.build import read_di_design
from drag_inducers.design_record import DESIGN_FILE, DesignKind, DesignRecord
from gears import limits
from gears.pair import MESH_CHECK_FILE
from gears.pair_record import read_pair_record
from gears.rack import RackCutter
from gears.spur import check_spur
from geomtools.cores import CorePool
from geomtools.materials import MATERIALS, get_material
from geomtools.outdir import staged_folder
from prints.folder import carry_earlier, drop_unnamed, print_set_output
from prints.manifest import MANIFEST, PRINT_FORMATS
from prints.partset import PART_NAME

__all__ = ["prints_command"]

#: Record fields of the pinion and rack -> the options that set them.
PINION_FIELDS = {"teeth": "--pinion-teeth", "module_m": "--pinion-module", "rack_teeth": "--rack-teeth"}

#: The name a DI's parts take when its folder's name cannot be a file name.
DEFAULT_DI_NAME = "di"


def _di_name(folder: Path) -> str:
    """The DI's name for its parts (``a.2-frame``): its folder's, made a file name."""
    name = re.sub(r"[^A-Za-z0-9._-]+", "-", folder.resolve().name).strip("-._")[:80]
    return name if PART_NAME.match(name) else DEFAULT_DI_NAME


def _source_of(folder: Path, pinion: tuple | None) -> tuple[str, PrintSource]:
    """What the folder is (in words) and what it prints; refused in one line."""
    shown = str(folder)
    try:
        is_dir = folder.is_dir()
        exists = is_dir or folder.exists()
    except OSError as exc:
        fail("DESIGN_OR_PAIR_DIR", shown, f"cannot be read ({(exc.strerror or str(exc)).lower()})")
    if not is_dir:
        fail("DESIGN_OR_PAIR_DIR", shown, "is a file, not a DI or gear pair folder" if exists else "no such folder")
    if (folder / DESIGN_FILE).is_file():
        if pinion is not None:
            fail("--pinion-teeth", None, f"{folder} is a DI's folder: a pinion and rack are printed with a gear "
                                         f"pair (they take its pressure angle, face width and bore)")
        with design_errors({}):
            kind = DesignRecord.from_record(folder).kind
            if kind is not DesignKind.T_FRAME:
                fail("DESIGN_OR_PAIR_DIR", shown, f"is a {kind.value} part set (aerotail di shape), not a T-frame "
                                                  f"DI (aerotail di build) or a gear pair (aerotail gears build): "
                                                  f"it has no print set")
            _, design = read_di_design(folder)
        return f"the DI in {folder}", PrintSource(designs=((_di_name(folder), design),))
    if (folder / MESH_CHECK_FILE).is_file():
        with design_errors({}):
            pair = read_pair_record(folder, "DESIGN_OR_PAIR_DIR")
        if not pair.check.meshes:
            fail("DESIGN_OR_PAIR_DIR", shown, f"is a gear pair that does not mesh ({folder / MESH_CHECK_FILE}: "
                                              f"{'; '.join(pair.check.reasons) or pair.check.verdict}): it has "
                                              f"no parts to print")
        rack = None
        if pinion is not None:
            design = pair.design
            rack = PinionRack(*pinion, pressure_angle_rad=design.pressure_angle_rad,
                              thickness_m=design.body.thickness_m, bore=design.body.bore,
                              backlash_m=design.backlash_m)
            with design_errors(PINION_FIELDS):
                cutter = RackCutter(rack.module_m, rack.pressure_angle_rad, backlash_m=rack.backlash_m)
                check_spur(rack.teeth, cutter)
                cutter.check_rack_teeth(rack.rack_teeth)
        return f"the gear pair in {folder}", PrintSource(pair_design=pair.design, pinion=rack)
    fail("DESIGN_OR_PAIR_DIR", shown, f"is no DI or gear pair folder: it holds neither {DESIGN_FILE} (aerotail di "
                                      f"build) nor {MESH_CHECK_FILE} (aerotail gears build)")


def _minutes(seconds) -> str:
    """A print time in words: ``1 h 05 min``, ``42 min``."""
    minutes = round(seconds / 60.0)
    if minutes < 1:
        return "under 1 min"
    return f"{minutes // 60} h {minutes % 60:02d} min" if minutes >= 60 else f"{minutes} min"


def _printer_words(manifest: dict) -> str:
    """The printer and slicer in one line."""
    printers = manifest.get("printers") or {}
    words = []
    for name, record in printers.items():
        bed = " x ".join(f"{v:g}" for v in record.get("bed_size_mm", []))
        words.append(f"{name} ({str(record.get('technology', '')).upper()}, bed {bed} mm)")
    slicer = manifest.get("slicer")
    line = "printer: " + ", ".join(words)
    return line + (f"; sliced by {slicer['version']}" if slicer else "; not sliced")


def _filament_note(manifest: dict) -> str:
    """Why a part's filament is not its solid mass."""
    notes = []
    for record in (manifest.get("printers") or {}).values():
        if record.get("technology") == "fff":
            notes.append(f"filament is what PrusaSlicer lays down on {record['name']} ({record['perimeters']} "
                         f"perimeters, {record['fill_density'] * 100:g} % {record['fill_pattern']} infill and a "
                         f"skirt): below the solid mass for a bulky part, near or above it for a thin one")
        else:
            notes.append(f"on {record['name']} the filament column is the resin PrusaSlicer counts, with the "
                         f"supports and pad")
    return "mass is the solid part (its volume times the material's density); " + "; ".join(notes)


def _render(console: Console, record: dict) -> None:
    manifest = record["manifest_record"]
    table = Table(title=f"print set of {record['source']}")
    for column, justify in (("part", "left"), ("material", "left"), ("mass g", "right"), ("filament g", "right"),
                            ("print time", "right"), ("checks passed", "left")):
        table.add_column(column, justify=justify)
    for part in manifest["parts"]:
        sliced = part.get("sliced")
        problems = part.get("problems") or []
        table.add_row(part["part"], part["material"], f"{part['mass_kg'] * 1e3:.1f}",
                      f"{part['filament_g']:.1f}" if sliced else "not sliced",
                      _minutes(part["print_time_s"]) if sliced else "not sliced",
                      "yes" if not problems else f"no, {len(problems)} problem{'s' if len(problems) > 1 else ''}")
    totals = manifest["totals"]
    table.add_section()
    table.add_row(f"all {totals['parts']} parts", "", f"{totals['mass_kg'] * 1e3:.1f}",
                  "-" if totals["filament_g"] is None else f"{totals['filament_g']:.1f}",
                  "-" if totals["print_time_s"] is None else _minutes(totals["print_time_s"]),
                  f"{totals['parts'] - totals['with_problems']} of {totals['parts']}")
    console.print(table)
    console.print(_printer_words(manifest))
    if totals["filament_g"] is None:
        console.print("-: no part was sliced, so there is no filament or print time")
    else:
        console.print(_filament_note(manifest))
    console.print("checks: a closed mesh, the part on the bed, walls at least the material's minimum"
                  + (", and a clean slice" if manifest.get("sliced") else ""))
    for part in manifest["parts"]:
        for problem in part.get("problems") or []:
            console.print(f"[yellow]problem:[/yellow] {problem}")
    if record["note"]:
        console.print(f"[yellow]note:[/yellow] {record['note']}")
    kept = manifest["last_run"]["reused"]
    if kept:
        console.print(f"kept from the earlier run (unchanged): {', '.join(kept)}")
    console.print(f"files in {record['out_dir']}: {MANIFEST}, the STLs (mm, laid flat)"
                  + (", gcode/" if manifest.get("sliced") else "") + ", profiles/")


def _si_part(entry: dict) -> dict:
    """A manifest entry in SI, for ``--json``."""
    filament = entry.get("filament_g")
    return {"part": entry["part"], "kind": entry["kind"], "material": entry["material"], "file": entry["file"],
            "volume_m3": entry["volume_m3"], "mass_kg": entry["mass_kg"],
            "bbox_m": [v * 1e-3 for v in entry["bbox_mm"]], "watertight": entry["watertight"],
            "fits_bed": entry["fits_bed"], "min_wall_m": entry["min_wall_m"],
            "required_wall_m": entry["required_wall_m"], "thin_wall_ok": entry["thin_wall_ok"],
            "sliced": entry["sliced"], "print_time_s": entry["print_time_s"],
            "filament_kg": None if filament is None else filament * 1e-3, "slicer_output": entry["slicer_output"],
            "printer_profile": entry["printer_profile"], "problems": entry["problems"],
            "files": [{"format": f["format"], "file": f["file"]} for f in entry.get("files") or []],
            "kept": bool(entry.get("reused"))}


def _si_printer(printer: dict | None) -> dict | None:
    """The manifest's printer (None when the parts used several) in SI, for ``--json``."""
    if printer is None:
        return None
    return {"name": printer["name"], "technology": printer["technology"],
            "bed_size_m": [v * 1e-3 for v in printer["bed_size_mm"]], "config": printer["config"]}


@click.command("prints")
@click.argument("folder", metavar="DESIGN_OR_PAIR_DIR", type=click.Path(path_type=Path))
@click.option("--material", default="pla", show_default=True,
              help=f"Print material, {', '.join(MATERIALS)}; it picks the printer (FFF for pla, petg and abs, "
                   f"resin for tough-2000) and its fit clearance opens the bores (as a study's [prints] material).")
@click.option("--slice/--no-slice", "slice_parts", default=True, show_default=True,
              help="Slice each part with PrusaSlicer (print time, filament); --no-slice writes and checks only.")
@formats_option(PRINT_FORMATS, "step, each part's B-rep solid; dxf, the flat outlines of frames and gears; "
                               "3mf, each part laid flat")
@click.option("--pinion-teeth", type=int, default=None,
              help=f"Gear pair only: also print the leg's spur pinion with this many teeth "
                   f"({limits.MIN_SPUR_TEETH} to {limits.MAX_SPUR_TEETH}) and its rack, in the pair's pressure "
                   f"angle, face width and bore (a study's [prints] pinion).")
@quantity_option("--pinion-module", "pinion_module_m", kind="length", unit="mm", positive=True, default="1.5mm",
                 show_default=True, help="Module of the pinion and rack (with --pinion-teeth).")
@click.option("--rack-teeth", type=int, default=20, show_default=True,
              help=f"Teeth of the rack, 1 to {limits.MAX_RACK_TEETH} (with --pinion-teeth).")
@click.option("--out", "out_dir", type=OUT_FOLDER, required=True,
              help="Folder for the print set: new, empty, or an earlier print set's (its manifest.json), which "
                   "is replaced whole.")
@click.option("--overwrite", is_flag=True,
              help="Empty --out first: an earlier print set (its slices are then made again) or another command's "
                   "folder (a folder holding files of no aerotail command is never emptied).")
@json_option
def prints_command(folder, material, slice_parts, formats, pinion_teeth, pinion_module_m, rack_teeth, out_dir,
                   overwrite, json_out):
    """Lay flat, check and slice the parts of one DI (di build) or gear pair (gears build) folder.

    Writes each part's STL (mm) laid flat on the bed, its G-code and the
    slicer profile into --out, with manifest.json: per part its mass,
    bounding box, checks (closed mesh, fits the bed, wall thickness) and
    PrusaSlicer's print time and filament; the study's print stage, for one
    folder.
    """
    try:
        material = get_material(material)
    except ValueError as exc:
        fail("--material", material, str(exc))
    if pinion_teeth is None:
        for name, option in (("pinion_module_m", "--pinion-module"), ("rack_teeth", "--rack-teeth")):
            if option_given(name):
                fail(option, None, "applies with --pinion-teeth only")
    elif not limits.MIN_SPUR_TEETH <= pinion_teeth <= limits.MAX_SPUR_TEETH:
        fail("--pinion-teeth", pinion_teeth, f"must be from {limits.MIN_SPUR_TEETH} to {limits.MAX_SPUR_TEETH}")
    if pinion_teeth is not None and not 1 <= rack_teeth <= limits.MAX_RACK_TEETH:
        fail("--rack-teeth", rack_teeth, f"must be from 1 to {limits.MAX_RACK_TEETH}")
    pinion = None if pinion_teeth is None else (pinion_teeth, pinion_module_m, rack_teeth)
    what, source = _source_of(folder, pinion)
    log = ItemLog(json_out)
    kind = print_set_output(out_dir)
    with design_errors(PINION_FIELDS), claimed(out_dir, kind, overwrite=overwrite), progress(json_out) as bar:
        task = bar.add_task(f"making the parts of {what}", total=None)

        def started(count):
            log(f"{count} parts made in {material.name}")
            bar.update(task, description=f"checking{' and slicing' if slice_parts else ''} {count} parts",
                       total=count, completed=0)

            def step(line):
                log(line)
                bar.advance(task)
            return step

        with staged_folder(out_dir, kind) as build:
            carry_earlier(out_dir, build)
            run = write_print_set(source, material, build, slice_parts, formats, started=started, pool=CorePool())
            drop_unnamed(build, run.manifest)
    manifest = dict(run.manifest)
    record = {"out_dir": str(out_dir), "manifest": str(out_dir / MANIFEST), "source": what,
              "input": str(folder), "material": material.name, "sliced": manifest["sliced"], "note": run.note,
              "printer": _si_printer(manifest["printer"]), "slicer": manifest["slicer"],
              "parts": [_si_part(entry) for entry in manifest["parts"]],
              "totals": {**{k: v for k, v in manifest["totals"].items() if k != "filament_g"},
                         "filament_kg": None if manifest["totals"]["filament_g"] is None
                         else manifest["totals"]["filament_g"] * 1e-3},
              "kept": manifest["last_run"]["reused"]}
    if json_out:
        emit(record, True)
    else:
        emit({**record, "manifest_record": manifest}, False, render=_render)

