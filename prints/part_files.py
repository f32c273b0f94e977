"""A print part's files besides its STL: STEP solid, DXF outline and 3MF.

Each is asked for by :class:`~geomtools.formats.FileFormat` and written
beside ``<part>.stl`` under the same stem, so a user (and a test) finds the
pair by name:

``<part>.step``
    The part's B-rep solid (millimetres), made from its design by the
    part's ``solid`` factory (:class:`PartSolid`), moved exactly as the mesh
    was laid on the bed, checked by OCCT, and compared with the STL's volume.
``<part>.dxf``
    The part's flat outlines (gear teeth and bore, a frame's plan view),
    millimetres, in the design's own plane, one layer named after the part;
    parts with no flat outline (a mould, a tail) have none, and say so.
``<part>.3mf``
    The laid-flat mesh as one named object, millimetres.

Each file's entry (``format``, ``file``, ``sha256`` and what its check
measured) goes into the part's manifest entry; a file is written again only
when its inputs (the STL it matches) changed or it is missing.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
import trimesh

from geomtools.errors import AerotailError
from geomtools.formats import FileFormat
from geomtools.records import file_digest

__all__ = ["PartSolid", "part_files"]


@dataclass(frozen=True)
class PartSolid:
    """A part's B-rep solid as its design makes it.

    Attributes
    ----------
    shape_mm : build123d.Shape
        In the design's frame (the frame of the part's mesh before it was
        laid flat), millimetres.
    deviation_m : float or None
        The most its splined outlines stray from the cut points, m; None
        when it has none.
    stl_volume_ratio : float
        The volume the part's STL holds per volume of the exact solid, from
        the facets alone (1 for a part whose curved faces are splines
        through the STL's own vertices): the STEP's volume times this is
        compared with the STL's.
    """

    shape_mm: object
    deviation_m: float | None = None
    stl_volume_ratio: float = 1.0


def _moved(shape_mm, rotation: np.ndarray, translation_m: np.ndarray):
    from geomtools.cad import MM_PER_M, b3d

    b = b3d()
    rows = [[*map(float, rotation[i]), float(translation_m[i]) * MM_PER_M] for i in range(3)]
    return shape_mm.transform_shape(b.Matrix([*rows, [0.0, 0.0, 0.0, 1.0]]))


def _kept(before: dict | None, fmt: FileFormat, inputs_sha: str, path: Path) -> dict | None:
    """The earlier entry of this file, when it was made from the same inputs
    and the file on disk is still the one it names."""
    for entry in (before or {}).get("files", []) or []:
        if (isinstance(entry, dict) and entry.get("format") == fmt.value and entry.get("inputs_sha256") == inputs_sha
                and path.is_file() and entry.get("sha256") == file_digest(path)):
            return entry
    return None


def part_files(part, mesh_on_bed: trimesh.Trimesh, rotation: np.ndarray, translation_m: np.ndarray,
               out: Path, formats, inputs_sha: str, before: dict | None,
               stl_volume_m3: float) -> tuple[list[dict], list[str]]:
    """Write the asked-for formats other than STL of one part.

    Parameters
    ----------
    part : prints.partset.PrintPart
    mesh_on_bed : trimesh.Trimesh
        The mesh as its STL stores it (metres, on the bed).
    rotation, translation_m
        From the design's frame to the bed's (``x_bed = rotation @ x + translation_m``).
    out : Path
    formats : iterable of FileFormat
    inputs_sha : str
        What the files are made from (the STL's hash); an earlier file of
        the same inputs is kept.
    before : dict or None
        The part's earlier manifest entry.
    stl_volume_m3 : float
        The STL's volume, for the STEP's volume check.

    Returns
    -------
    (list of dict, list of str)
        The file entries, and problems (sentences) for formats that could
        not be written.
    """
    entries: list[dict] = []
    problems: list[str] = []
    for fmt in formats:
        if fmt is FileFormat.STL:
            continue
        path = out / f"{part.name}{fmt.suffix}"
        kept = _kept(before, fmt, inputs_sha, path)
        if kept is not None:
            entries.append(kept)
            continue
        try:
            entry = _write(fmt, part, mesh_on_bed, rotation, translation_m, path, stl_volume_m3)
        except AerotailError as exc:
            path.unlink(missing_ok=True)
            problems.append(f"{part.name}: no {fmt.value.upper()} written: {exc}")
            continue
        if entry is None:
            entries.append({"format": fmt.value, "file": None,
                            "note": f"a {part.kind} part has no flat outline to draw"})
            continue
        entries.append({"format": fmt.value, "file": path.name, "sha256": file_digest(path),
                        "inputs_sha256": inputs_sha, **entry})
    return entries, problems


def _write(fmt: FileFormat, part, mesh_on_bed, rotation, translation_m, path: Path,
           stl_volume_m3: float) -> dict | None:
    if fmt is FileFormat.THREEMF:
        from geomtools.threemf import write_3mf

        write_3mf([(part.name, mesh_on_bed)], path, title=part.name)
        return {"unit": "millimetre", "objects": 1}
    if fmt is FileFormat.STEP:
        return _write_step(part, rotation, translation_m, path, stl_volume_m3)
    if fmt is FileFormat.DXF:
        factory: Callable | None = part.outlines
        if factory is None:
            return None
        from geomtools.dxf import write_dxf

        report = write_dxf([(part.name, factory())], path)
        return {"unit": "millimetre", "frame": "the design's own plane, not the bed", **report.to_record()}
    raise ValueError(f"no writer for {fmt!r}")


def _write_step(part, rotation, translation_m, path: Path, stl_volume_m3: float) -> dict:
    from geomtools.cad import check_volume, solid_volume_m3, write_step
    from geomtools.errors import GeometryError

    if part.solid is None:
        raise GeometryError(f"a {part.kind} part carries no solid to write")
    made: PartSolid = part.solid()
    placed = _moved(made.shape_mm, rotation, translation_m)
    report = write_step(placed, path, f"part {part.name}")
    # Held to the STL by the adaptive integration: OCCT's default (the
    # report's, and most readers') strays by tenths of a percent on splines.
    exact_m3 = solid_volume_m3(placed)
    try:
        gap = check_volume(replace(report, volume_m3=exact_m3), stl_volume_m3 / made.stl_volume_ratio)
    except GeometryError:
        path.unlink(missing_ok=True)
        raise
    return {"unit": "millimetre", "volume_m3": report.volume_m3, "volume_m3_exact": exact_m3,
            "solids": report.solids,
            "valid": report.valid, "closed": report.closed, "volume_gap": gap,
            "stl_volume_ratio": made.stl_volume_ratio, "deviation_m": made.deviation_m}
