"""A gear part's STEP and DXF files beside its STL, and what the records say of them.

The gear writers (:func:`gears.pair.write_pair`, :func:`gears.spur.write_spur`)
take ``formats`` (:data:`GEAR_FORMATS`: STL always, STEP and DXF on
request).  Each file written is listed in the writer's record as one entry
of ``part_files``: its format, file name (in the record's folder) and
SHA-256.  A STEP file's entry adds the deviation of its splined outlines
from the STL's polylines, OCCT's checks of the solid, and its volume
(integrated over each span of its faces, :func:`geomtools.cad.solid_volume_m3`)
relative to the STL's, which :func:`geomtools.cad.check_volume` holds to
:data:`~geomtools.cad.STEP_VOLUME_TOL` either way: a STEP file that is not
the part is never left behind (the writers' folders are staged, and
dropped on an error).  A DXF file's entry adds its chordal tolerance and
the points before and after the reduction.  With STL alone the records
are as they were, without ``part_files``.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

from geomtools.atomic import atomic_write_bytes
from geomtools.cad import MM_PER_M, SolidReport, check_volume, solid_volume_m3, step_bytes, write_step
from geomtools.dxf import write_dxf
from geomtools.errors import GeometryError
from geomtools.formats import DEFAULT_FORMATS, FileFormat, parse_formats
from geomtools.records import file_digest

__all__ = ["GEAR_FORMATS", "assembly_entry", "dxf_entry", "gear_formats", "stl_entry", "step_entry", "wants_cad"]

#: The formats the gear writers write (STL always); 3MF is the print sets'.
GEAR_FORMATS: tuple[FileFormat, ...] = (FileFormat.STL, FileFormat.STEP, FileFormat.DXF)


def gear_formats(formats) -> tuple[FileFormat, ...]:
    """``formats`` as :func:`geomtools.formats.parse_formats` reads them,
    of :data:`GEAR_FORMATS`.

    Raises
    ------
    InvalidDesign
        On ``formats`` for a name that is no format or one a gear writer
        does not write (3MF, which the print sets write).
    """
    return parse_formats(formats, GEAR_FORMATS)


def wants_cad(formats: tuple[FileFormat, ...]) -> bool:
    """More than the STL is asked for (the record then lists ``part_files``)."""
    return tuple(formats) != DEFAULT_FORMATS


def _entry(path: Path, fmt: FileFormat) -> dict:
    return {"format": fmt.value, "file": path.name, "sha256": file_digest(path)}


def stl_entry(path) -> dict:
    """The ``part_files`` entry of an STL written at ``path``."""
    return _entry(Path(path), FileFormat.STL)


def step_entry(shape_mm, deviation_m: float, path, what: str, stl_volume_m3: float) -> dict:
    """Write ``shape_mm`` as a STEP file at ``path`` and return its entry.

    Parameters
    ----------
    shape_mm : build123d shape
        Millimetres, in the frame of the STL(s) it stands beside.
    deviation_m : float, m
        The most its outline curves stray from the STL's polylines.
    what : str
        Names it in errors.
    stl_volume_m3 : float, m^3
        The STL's volume.

    Raises
    ------
    GeometryError
        When OCCT finds the shape invalid or open, it is not one solid, or
        its volume is more than
        :data:`~geomtools.cad.STEP_VOLUME_TOL` off the STL's.  The file may
        then stand in the writer's staged folder, which is dropped.
    """
    path = Path(path)
    report = write_step(shape_mm, path, what)
    if report.solids != 1:
        raise GeometryError(f"{what}: the STEP file holds {report.solids} solids, not one")
    # The volume integrated to its spans: OCCT's default, which the report
    # and other programs show, strays by tenths of a percent on splines.
    exact = replace(report, volume_m3=solid_volume_m3(shape_mm))
    gap = check_volume(exact, stl_volume_m3)
    return {**_entry(path, FileFormat.STEP), "deviation_m": float(deviation_m), "volume_gap": float(gap),
            **exact.to_record(), "volume_m3_occt_default": report.volume_m3}


def assembly_entry(shape_mm, parts: list[dict], path, what: str, stl_volume_m3: float) -> dict:
    """Write an assembly of solids already written and checked one by one
    (``parts``: their :func:`step_entry` entries, in the assembly's order)
    as a STEP file at ``path``; return its entry.

    Each solid is a copy of a part placed by a rigid motion, which keeps it
    as OCCT found it (valid, closed, of the same volume): the assembly is
    not checked again, only counted, boxed and held to the STLs' summed
    volume, ``stl_volume_m3``.

    Raises
    ------
    GeometryError
        When it holds another count of solids than ``parts``, or its
        volume is more than :data:`~geomtools.cad.STEP_VOLUME_TOL` off.
    """
    path = Path(path)
    box = shape_mm.bounding_box(optimal=True)
    report = SolidReport(what=what, valid=all(part["valid"] for part in parts),
                         closed=all(part["closed"] for part in parts), solids=len(list(shape_mm.solids())),
                         volume_m3=sum(part["volume_m3"] for part in parts),
                         bbox_min_m=tuple(float(v) / MM_PER_M for v in box.min),
                         bbox_max_m=tuple(float(v) / MM_PER_M for v in box.max))
    if report.solids != len(parts) or not (report.valid and report.closed):
        raise GeometryError(f"{what}: the assembly holds {report.solids} solids, not the {len(parts)} valid "
                            f"closed parts")
    gap = check_volume(report, stl_volume_m3)
    atomic_write_bytes(path, step_bytes(shape_mm))
    return {**_entry(path, FileFormat.STEP), "parts": [part["file"] for part in parts],
            "deviation_m": max(part["deviation_m"] for part in parts), "volume_gap": float(gap),
            **report.to_record(),
            "volume_m3_occt_default": sum(part["volume_m3_occt_default"] for part in parts)}


def dxf_entry(layers, path) -> dict:
    """Write ``layers`` (``[(name, [loop_m, ...]), ...]``) as a DXF drawing at
    ``path`` (:func:`geomtools.dxf.write_dxf`) and return its entry."""
    path = Path(path)
    report = write_dxf(layers, path)
    return {**_entry(path, FileFormat.DXF), **report.to_record()}

