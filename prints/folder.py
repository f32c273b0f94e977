"""A print set's own folder: what it holds, and the earlier run's slices carried into a new one.

A folder that holds a print set alone (``aerotail prints``) is replaced
whole by each run (:func:`geomtools.outdir.staged_folder`): the run is
written into a new folder, which then takes the earlier one's place.  So
that a rerun need not slice again what it sliced before,
:func:`carry_earlier` copies into the new folder, before
:func:`prints.manifest.write_prints` runs there, the earlier manifest and
the files it names; ``write_prints`` then keeps each part's entry and
G-code whose inputs are unchanged and slices the others, and
:func:`drop_unnamed` removes what the new manifest does not name, so that
nothing of a part the new run does not make stays.
"""

from __future__ import annotations

import re
import shutil
from pathlib import Path

from geomtools.outdir import OutputKind
from prints.manifest import MANIFEST, SCHEMA, read_manifest

__all__ = ["PART_SUFFIXES", "carry_earlier", "drop_unnamed", "print_set_output"]

#: The folders of a print set (:mod:`prints.manifest`): slicer output and configurations.
SUBFOLDERS = ("gcode", "profiles")

#: The suffixes of a part's files beside the manifest (``<part>.stl`` and the formats beside it).
PART_SUFFIXES = (".stl", ".step", ".dxf", ".3mf")

#: A file a manifest may name: a part's file beside it, or one in ``gcode/`` or ``profiles/``.
_NAMED = re.compile(r"^(?:(?:gcode|profiles)/)?[A-Za-z0-9][A-Za-z0-9._+-]{0,200}$")


def print_set_output(folder=None) -> OutputKind:
    """What a print set's folder holds (:mod:`geomtools.outdir`): its manifest,
    ``gcode/``, ``profiles/`` and every part file (``*.stl``, ``*.step``,
    ``*.dxf``, ``*.3mf``) in ``folder`` now, so that a rerun replaces the
    earlier parts and carries over nothing but a user's other files."""
    parts = []
    if folder is not None and Path(folder, MANIFEST).is_file():
        try:
            parts = sorted(entry.name for entry in Path(folder).iterdir()
                           if entry.suffix.lower() in PART_SUFFIXES and entry.is_file())
        except OSError:
            parts = []
    return OutputKind("print set folder", (MANIFEST,), (MANIFEST, *SUBFOLDERS, *parts), staged=True,
                      marks=((MANIFEST, "schema", SCHEMA.name),))


def _named(entry: dict) -> list[str]:
    """Every file an earlier manifest entry names, relative to its folder."""
    names = [entry.get("file"), entry.get("slicer_output")]
    names += [f.get("file") for f in entry.get("files") or [] if isinstance(f, dict)]
    return [name for name in names if isinstance(name, str) and _NAMED.match(name) and ".." not in name]


def carry_earlier(earlier, build) -> list[str]:
    """Copy from the print set folder ``earlier`` into the new folder ``build``
    its manifest and every file it names.

    Nothing is copied when ``earlier`` holds no usable manifest
    (:func:`prints.manifest.read_manifest`).  Returns the parts whose files
    came along; a file named but missing is left out (``write_prints`` then
    writes or slices it again).  After ``write_prints``, :func:`drop_unnamed`
    removes what the new manifest does not name.
    """
    earlier, build = Path(earlier), Path(build)
    manifest = read_manifest(earlier)
    if manifest is None:
        return []
    carried = []
    for entry in manifest["parts"]:
        if not isinstance(entry, dict):
            continue
        for name in _named(entry):
            source = earlier / name
            if source.is_file() and not source.is_symlink():
                (build / name).parent.mkdir(parents=True, exist_ok=True)
                shutil.copy2(source, build / name)
        carried.append(entry.get("part"))
    shutil.copy2(earlier / MANIFEST, build / MANIFEST)
    return carried


def drop_unnamed(build, manifest: dict) -> list[str]:
    """Remove from the new print set folder ``build`` every part file, G-code
    and profile its ``manifest`` does not name (those of parts an earlier run
    made and this one does not); the names removed, sorted."""
    build = Path(build)
    named = {MANIFEST}
    for entry in manifest["parts"]:
        named.update(_named(entry))
        if isinstance(entry.get("slicer_config"), str):
            named.add(entry["slicer_config"])
    for printer in (manifest.get("printers") or {}).values():
        named.update(c["config"] for c in printer.get("configs", {}).values())
    removed = []
    for path in sorted(build.rglob("*")):
        rel = path.relative_to(build).as_posix()
        if path.is_file() and rel not in named:
            path.unlink()
            removed.append(rel)
    for sub in SUBFOLDERS:
        if (build / sub).is_dir() and not any((build / sub).iterdir()):
            (build / sub).rmdir()
    return removed
