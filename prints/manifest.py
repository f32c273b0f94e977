"""Writing a part set for printing: STLs, slicer output and ``manifest.json``.

Layout of ``out_dir`` after :func:`write_prints`::

    manifest.json                      the record (below), written last, atomically
    <part>.stl                         each part, millimetres, laid flat on the bed
    <part>.step | .dxf | .3mf          beside it, when asked for (``formats``, :mod:`prints.part_files`)
    gcode/<part>.gcode | <part>.sl1    PrusaSlicer's output (FFF G-code or SLA archive)
    profiles/<printer>+<material>.ini  the PrusaSlicer configuration each part was sliced with

``manifest.json`` holds, per part (``parts``, in order): ``part``, ``kind``,
``file``, ``material``, ``volume_m3`` (of the stored mesh), ``mass_kg``
(solid: volume times density), ``bbox_mm`` (extents as it lies on the bed,
millimetres), ``watertight``, ``fits_bed``, ``min_wall_m`` (the estimated
wall, :mod:`prints.walls`), ``required_wall_m``, ``thin_wall_ok``,
``files`` (every file of the part: ``format``, ``file``, ``sha256`` and
what its check measured; ``file_problems`` says why an asked-for format
could not be written), ``sliced``, ``print_time_s`` and ``filament_g`` (PrusaSlicer's estimates:
filament for FFF, resin for SLA, infill and supports as sliced; None when
not sliced), ``printer_profile``, ``problems`` (sentences; empty when the
part passed everything) and the provenance: hashes, slicer output and
config, orientation, source.  At the top: ``printer`` (name, technology,
``bed_size_mm`` and ``config``, the ``.ini`` path, when every part used one
profile; else None), ``printers`` (every profile used: its record and its
config per material), ``slicer`` (binary and ``--help`` version line; None
without slicing), ``totals`` and ``last_run`` (which parts this run sliced
and which it kept).

A part is re-sliced only when something that decides the slice changed:
its STL bytes, the configuration text, the material or printer record, the
wall-check settings or the slicer version; otherwise its entry, and its
G-code file, are kept as they are.  A part that fails a check stays in the
manifest with its problems; it is never dropped.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from contextlib import nullcontext
from pathlib import Path

import numpy as np

from geomtools.atomic import atomic_write_bytes, json_ready
from geomtools.cores import CorePool, side_by_side
from geomtools.errors import InvalidDesign, MeshDefect
from geomtools.export import write_stl
from geomtools.formats import DEFAULT_FORMATS, FileFormat, parse_formats
from geomtools.records import RecordFileError, Schema, file_digest, json_digest, read_record, write_record
from prints.checks import check_printable
from prints.orient import place_on_bed
from prints.part_files import part_files
from prints.partset import PrintPart
from prints.printers import PrinterProfile, get_printer
from prints.slicer import (
    SLICE_TIMEOUT_S,
    SliceFailed,
    find_slicer,
    slice_stl,
    slicer_version,
)
from prints.walls import WALL_PERCENTILE, WALL_SAMPLES

__all__ = ["MANIFEST", "PRINT_FORMATS", "SCHEMA", "read_manifest", "write_prints"]

#: What a print set can be written as (:mod:`prints.part_files`).
PRINT_FORMATS = (FileFormat.STL, FileFormat.STEP, FileFormat.DXF, FileFormat.THREEMF)

#: File name of the record.
MANIFEST = "manifest.json"

#: Schema of the record; raise the version when the entries change meaning.
SCHEMA = Schema("aerotail-prints", 1)

#: Keys every part entry has.
ENTRY_KEYS = ("part", "file", "material", "volume_m3", "mass_kg", "bbox_mm", "watertight", "sliced",
              "print_time_s", "filament_g", "min_wall_m", "fits_bed", "thin_wall_ok", "printer_profile",
              "problems")


def _plain(value):
    """JSON-ready, non-finite floats to None."""
    return json_ready(value, non_finite="null")


def read_manifest(out_dir) -> dict | None:
    """The manifest in ``out_dir``, or None when there is none or it cannot be
    used: not a record of :data:`SCHEMA` (unreadable, cut short, another
    release's) or without a list of part entries.  Every part is then
    checked and sliced anew."""
    try:
        record = read_record(Path(out_dir) / MANIFEST, SCHEMA, "manifest")
    except RecordFileError:
        return None
    return record if isinstance(record.get("parts"), list) else None


def _printer_for(part: PrintPart, printer) -> PrinterProfile:
    profile = get_printer(printer if printer is not None else part.material.printer)
    profile.check_material(part.material)
    return profile


def write_prints(parts: Sequence[PrintPart], out_dir, printer=None, slice: bool = True,
                 progress: Callable[[str], None] | None = None, slicer=None,
                 timeout_s: float = SLICE_TIMEOUT_S, wall_samples: int = WALL_SAMPLES,
                 wall_percentile: float = WALL_PERCENTILE, pool: CorePool | None = None,
                 formats=DEFAULT_FORMATS) -> dict:
    """Write, check and slice every part; write and return ``manifest.json``.

    Parameters
    ----------
    parts : sequence of PrintPart
        Unique names (:mod:`prints.partset`).
    out_dir : path-like
    printer : PrinterProfile, str or None
        One profile for every part, or None: each part's material's own
        (:attr:`geomtools.materials.Material.printer`).
    slice : bool
        Run PrusaSlicer on every part that passes the mesh and bed checks.
    progress : callable(str) or None
        Called after each part with one line on how it ended (:func:`part_summary`).
    slicer : path-like or None
        The PrusaSlicer binary (default ``prusa-slicer`` on PATH).
    timeout_s : float, s
        Per slice.
    wall_samples, wall_percentile
        Of the wall estimate (:func:`prints.walls.wall_thickness`).
    formats : str or iterable of FileFormat
        Of :data:`PRINT_FORMATS`: each part's STL always, and beside it its
        STEP solid, DXF outline (gears and frames) and 3MF, when asked for
        (:mod:`prints.part_files`).
    pool : CorePool, optional
        Cores to slice parts on side by side, one slicer run a core (shared
        with other work); one part after another without.

    Returns
    -------
    dict
        The manifest as written (module notes).

    Raises
    ------
    MissingComponent
        With ``slice``, when PrusaSlicer is not installed (before any work).
    InvalidDesign
        For repeated part names, or a printer that does not print a part's
        material (an SLA printer for PLA).
    """
    formats = parse_formats(formats, PRINT_FORMATS)
    parts = list(parts)
    for part in parts:
        if not isinstance(part, PrintPart):
            raise InvalidDesign("parts", f"write_prints takes PrintPart items, got {type(part).__name__}")
    names = [p.name for p in parts]
    if len(set(names)) != len(names):
        raise InvalidDesign("parts", f"part names repeat: {sorted(n for n in set(names) if names.count(n) > 1)}")
    profiles = [_printer_for(part, printer) for part in parts]
    binary = version = None
    if slice:
        binary = find_slicer(slicer)
        version = slicer_version(binary)

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    previous = read_manifest(out) or {}
    earlier = {e.get("part"): e for e in previous.get("parts", []) if isinstance(e, dict)}

    configs: dict[tuple[str, str], tuple[str, str]] = {}   # (printer, material) -> (relative path, sha)
    for part, profile in zip(parts, profiles):
        key = (profile.name, part.material.name)
        if key not in configs:
            data = profile.slicer_config(part.material).encode("utf-8")
            rel = f"profiles/{profile.name}+{part.material.name}.ini"
            path = out / rel
            if not path.is_file() or path.read_bytes() != data:
                atomic_write_bytes(path, data)
            configs[key] = (rel, file_digest(path))

    def one(item):
        part, profile = item
        config_rel, config_sha = configs[(profile.name, part.material.name)]
        # A core is held for the slicer alone: the checks before it are this
        # process's Python work, which holds no core of its own.
        return _part_entry(part, profile, out, config_rel, config_sha, earlier.get(part.name),
                           slice, binary, version, timeout_s, wall_samples, wall_percentile, formats,
                           held=(lambda: pool.held(1)) if pool is not None else nullcontext)

    done = side_by_side(list(zip(parts, profiles)), one, workers=pool.cores if pool is not None else 1,
                        on_done=None if progress is None else (lambda item, ended: progress(part_summary(ended[0]))))
    entries, resliced, reused = [entry for entry, _ in done], [], []
    for part, (entry, did_slice) in zip(parts, done):
        if did_slice:
            resliced.append(part.name)
        elif entry["reused"]:
            reused.append(part.name)

    used = {}
    for profile in profiles:
        used.setdefault(profile.name, {**profile.to_record(), "configs": {}})
    for (printer_name, material_name), (rel, sha) in configs.items():
        used[printer_name]["configs"][material_name] = {"config": rel, "config_sha256": sha}
    single = next(iter(used.values())) if len(used) == 1 else None
    manifest = {
        "units": "SI (m, m^3, kg, s) except bbox_mm, bed_size_mm (millimetres) and filament_g (grams); "
                 "STL, STEP, DXF and 3MF files in millimetres",
        "printer": None if single is None else {
            "name": single["name"], "technology": single["technology"], "bed_size_mm": single["bed_size_mm"],
            "config": next(iter(single["configs"].values()))["config"] if len(single["configs"]) == 1
            else {m: c["config"] for m, c in single["configs"].items()}},
        "printers": used,
        "slicer": None if binary is None else {"binary": str(binary), "version": version},
        "sliced": bool(slice),
        "parts": entries,
        "totals": _totals(entries),
        "last_run": {"sliced": resliced, "reused": reused},
    }
    return write_record(out / MANIFEST, SCHEMA, _plain(manifest))


def part_summary(entry: dict) -> str:
    """One line on a finished manifest entry: how it ended, print time and filament."""
    if entry.get("sliced"):
        how = "sliced"
        if isinstance(entry.get("print_time_s"), (int, float)):
            how += f", {entry['print_time_s'] / 60.0:.0f} min"
        if isinstance(entry.get("filament_g"), (int, float)):
            how += f", {entry['filament_g']:.1f} g"
    else:
        how = "checked, not sliced"
    if entry.get("reused"):
        how += " (unchanged, kept)"
    problems = entry.get("problems") or []
    if problems:
        how += f"; {len(problems)} problem(s): {problems[0]}"
    return f"part {entry.get('part')} {how}"


def _totals(entries: list[dict]) -> dict:
    def total(key):
        values = [e[key] for e in entries if isinstance(e.get(key), (int, float))]
        return float(sum(values)) if values else None

    return {"parts": len(entries), "sliced": sum(1 for e in entries if e.get("sliced")),
            "with_problems": sum(1 for e in entries if e.get("problems")),
            "mass_kg": total("mass_kg"), "print_time_s": total("print_time_s"), "filament_g": total("filament_g")}


def _part_entry(part: PrintPart, profile: PrinterProfile, out: Path, config_rel: str, config_sha: str,
                before: dict | None, slice: bool, binary, version, timeout_s: float, wall_samples: int,
                wall_percentile: float, formats, held=nullcontext) -> tuple[dict, bool]:
    """One part's manifest entry, and whether the slicer ran for it."""
    mesh, turn, shift = place_on_bed(part.mesh, np.eye(3), profile.bed_size_m)
    file_rel = f"{part.name}.stl"
    problems: list[str] = []
    stl_sha = None
    try:
        write_stl(mesh, out / file_rel, unit="mm")
        stl_sha = file_digest(out / file_rel)
    except MeshDefect:
        # The checks below name the defects.
        problems.append(f"{part.name}: no STL written: the mesh failed its checks")
        file_rel = None
    inputs = {"schema": SCHEMA.tag, "stl_sha256": stl_sha, "config_sha256": config_sha,
              "material": part.material.to_record(), "printer": profile.to_record(),
              "wall_samples": wall_samples, "wall_percentile": wall_percentile}
    inputs_sha = json_digest(_plain(inputs))
    rotation = turn @ part.placement.rotation if part.placement is not None else turn
    translation = (turn @ part.placement.translation + shift) if part.placement is not None else shift
    files, file_problems = [], []
    if stl_sha is not None:
        others, file_problems = part_files(part, mesh, rotation, translation, out, formats, stl_sha, before,
                                           float(mesh.volume))
        files = [{"format": FileFormat.STL.value, "file": file_rel, "sha256": stl_sha}, *others]

    if before is not None and stl_sha is not None and before.get("inputs_sha256") == inputs_sha:
        output = before.get("slicer_output")
        slice_kept = (before.get("sliced") is True and before.get("slicer_version") == version
                      and output is not None and (out / output).is_file())
        # Without slicing, the earlier entry stands as it is (its G-code, if
        # any, still belongs to these very inputs); with slicing, only an
        # earlier successful slice by the same slicer does.
        if slice_kept or not slice:
            earlier_file_problems = before.get("file_problems") or []
            kept_problems = [p for p in before.get("problems") or [] if p not in earlier_file_problems]
            return _plain({**before, "files": files, "file_problems": file_problems,
                           "problems": kept_problems + file_problems, "reused": True}), False

    check = check_printable(mesh, part.name, part.material, profile, wall_samples=wall_samples,
                            wall_percentile=wall_percentile)
    problems = list(check.problems) + problems
    density = part.material.density_kg_per_m3
    sliced, result, output_rel = False, None, None
    if slice:
        if file_rel is None or not check.fits_bed:
            problems.append(f"{part.name}: not sliced: "
                            + ("no STL was written" if file_rel is None else "it does not fit the bed"))
        else:
            suffix = ".gcode" if profile.technology == "fff" else ".sl1"
            output_rel = f"gcode/{part.name}{suffix}"
            try:
                with held():
                    result = slice_stl(out / file_rel, out / config_rel, out / output_rel, profile.technology,
                                       part.material.density_g_per_cm3, slicer=binary, timeout_s=timeout_s)
                sliced = True
            except SliceFailed as exc:
                problems.append(f"{part.name}: {exc}")
                output_rel = None
    problems += file_problems
    entry = {
        "part": part.name,
        "kind": part.kind,
        "file": file_rel,
        "material": part.material.name,
        "process": part.material.process,
        "volume_m3": check.volume_m3,
        "mass_kg": check.volume_m3 * density,
        "bbox_mm": [float(v) * 1e3 for v in check.bbox_m],
        "watertight": check.watertight,
        "fits_bed": check.fits_bed,
        "min_wall_m": check.min_wall_m,
        "required_wall_m": check.required_wall_m,
        "thin_wall_ok": check.thin_wall_ok,
        "wall": check.wall.to_record(check.required_wall_m) if check.wall is not None else None,
        "sliced": sliced,
        "print_time_s": result.print_time_s if result else None,
        "filament_g": result.material_g if result else None,
        "material_ml": result.material_ml if result else None,
        "slice_seconds": result.elapsed_s if result else None,
        "slicer_output": output_rel,
        "slicer_config": config_rel,
        "slicer_version": version if sliced else None,
        "printer_profile": profile.name,
        "problems": problems,
        "stl_sha256": stl_sha,
        "files": files,
        "file_problems": file_problems,
        "config_sha256": config_sha,
        "inputs_sha256": inputs_sha,
        "orientation": {"rule": part.placement.rule if part.placement is not None else "as given",
                        "rotation": rotation, "translation_m": translation,
                        "note": "x_bed = rotation @ x_design + translation_m (metres)"},
        "source": part.source,
        "reused": False,
    }
    return _plain(entry), sliced
