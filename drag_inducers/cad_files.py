"""The CAD files of a part set, beside its STLs: a STEP solid per part, and a DXF drawing.

:func:`write_cad_files` writes, for the formats asked for,

- ``NAME.step`` beside every ``NAME.stl`` (:data:`STEP_FILES`): the part's
  B-rep solid (:mod:`drag_inducers.cad`) in millimetres, checked by OCCT
  (valid, closed) and against its STL: the STEP's volume must be the STL's
  plus the facet deficit the STL is known to have
  (:func:`drag_inducers.cad.expected_stl_volume_m3`), within
  :data:`geomtools.cad.STEP_VOLUME_TOL` (0.5 %) of that; and the file is
  read back (OCCT's STEP reader, as a CAD program's import would) and must
  hold as many solids, of the same volume within :data:`READ_BACK_TOL`;
- ``NAME.3mf`` beside the STL of every printed part (:data:`PRINTED_PARTS`:
  the frame, the mould and the tail; the film is cast, the DI body and the
  rotor are CFD bodies): the mesh laid flat by the caller's ``lay_flat``
  (the print package's rule, which this package does not import), one
  named object in millimetres (:mod:`geomtools.threemf`);
- ``frame.dxf`` (:data:`DXF_FILE`): the frame's plan view on layer
  ``frame`` and the film's opening on layer ``film``
  (:func:`drag_inducers.cad.di_outlines`, :func:`~drag_inducers.cad.shape_outlines`),
  reduced to :data:`geomtools.dxf.DXF_TOL_M`.

Each file's entry for the design record says its format, part, name and
SHA-256, and what was checked on it.
"""

from __future__ import annotations

from pathlib import Path

from drag_inducers.cad import (DI_PARTS, PLANFORM_TOL_M, di_outlines, di_parts, expected_stl_volume_m3,
                               shape_outlines, shape_parts)
from geomtools.cad import MM_PER_M, STEP_VOLUME_TOL, SolidReport, b3d, check_volume, write_step
from geomtools.dxf import DXF_TOL_M, write_dxf
from geomtools.errors import GeometryError, InvalidDesign
from geomtools.formats import FileFormat
from geomtools.records import file_digest

__all__ = ["DXF_FILE", "PRINTED_PARTS", "READ_BACK_TOL", "STEP_FILES", "THREEMF_FILES", "check_read_back",
           "file_entry", "write_cad_files"]

#: The STEP file of each part, beside its STL.
STEP_FILES = {name: f"{name}{FileFormat.STEP.suffix}" for name in DI_PARTS}
#: The parts a set prints, each with a 3MF file when asked for.
PRINTED_PARTS = ("frame", "mould", "tail")
#: The 3MF file of each printed part, beside its STL.
THREEMF_FILES = {name: f"{name}{FileFormat.THREEMF.suffix}" for name in PRINTED_PARTS}
#: The drawing of a set's frame and film opening.
DXF_FILE = f"frame{FileFormat.DXF.suffix}"
#: How far the volume of a STEP file as read back may stray from the solid
#: written, relatively (measured: 1e-7 at most on the parts of eight designs
#: and six catalogue shapes; a face read back wrongly costs percents).
READ_BACK_TOL = 1e-6


def check_read_back(path: Path, report: SolidReport) -> float:
    """Read a written STEP file back and compare it with the solid written.

    Returns
    -------
    float
        The volume read back over the solid's, minus one.

    Raises
    ------
    GeometryError
        When the file holds another count of solids, or their volume strays
        beyond :data:`READ_BACK_TOL`.
    """
    shape = b3d().import_step(str(path))
    solids = list(shape.solids())
    volume_m3 = sum(float(s.volume) for s in solids) / MM_PER_M ** 3
    gap = volume_m3 / report.volume_m3 - 1.0
    if len(solids) != report.solids or not abs(gap) <= READ_BACK_TOL:
        raise GeometryError(f"{path.name} reads back as {len(solids)} solid(s) of {volume_m3 * 1e9:.6g} mm^3, "
                            f"not the {report.solids} of {report.volume_m3 * 1e9:.6g} mm^3 written")
    return gap


def file_entry(folder: Path, name: str, fmt: FileFormat, part: str | None, **checked) -> dict:
    """A written file's entry for the design record: format, part, file, SHA-256 and ``checked``."""
    entry = {"format": fmt.value, "file": name}
    if part is not None:
        entry["part"] = part
    entry["sha256"] = file_digest(folder / name)
    entry.update(checked)
    return entry


def write_cad_files(part_set, folder: Path, formats, catalogue: bool, lay_flat=None) -> list[dict]:
    """Write the STEP files and the drawing ``formats`` ask for into ``folder``.

    Parameters
    ----------
    part_set : drag_inducers.build.PartSet
        Its STLs' volumes are read from its record (``files.NAME.volume_m3``).
    folder : Path
    formats : tuple of FileFormat
    catalogue : bool
        A catalogue shape's set (``build_shape_set``), not a T-frame one.
    lay_flat : callable(trimesh.Trimesh, str) -> trimesh.Trimesh, optional
        The mesh (metres) of a printed part, and its name, to the mesh laid
        flat on a printer's bed; needed for 3MF.

    Returns
    -------
    list of dict
        One entry per file written (:func:`file_entry`).

    Raises
    ------
    GeometryError
        When a part's solid cannot be built, fails OCCT's check, or its
        volume strays from its STL's beyond the tolerance.
    """
    entries = []
    design, stl = part_set.design, part_set.record["files"]
    if FileFormat.STEP in formats:
        names = list(part_set.parts)
        parts = shape_parts(design, names) if catalogue else di_parts(design, names)
        for name, part in parts.items():
            file = STEP_FILES[name]
            report = write_step(part.shape_mm, folder / file, f"{file} ({name})")
            read_gap = check_read_back(folder / file, report)
            stl_volume = stl[name]["volume_m3"]
            gap = check_volume(report, stl_volume + part.stl_deficit_m3, STEP_VOLUME_TOL)
            entries.append(file_entry(folder, file, FileFormat.STEP, name, unit="mm", **report.to_record(),
                                      stl_volume_m3=stl_volume, stl_facet_deficit_m3=part.stl_deficit_m3,
                                      expected_stl_volume_m3=expected_stl_volume_m3(part),
                                      volume_gap=gap, volume_gap_to_stl=report.volume_m3 / stl_volume - 1.0,
                                      volume_tolerance=STEP_VOLUME_TOL, read_back_volume_gap=read_gap))
    if FileFormat.THREEMF in formats:
        if lay_flat is None:
            raise InvalidDesign("formats", "3mf needs the parts laid flat for a printer: pass lay_flat "
                                           "(aerotail di build and di shape do)")
        from geomtools.threemf import write_3mf

        for name in (n for n in PRINTED_PARTS if n in part_set.parts):
            file = THREEMF_FILES[name]
            flat = lay_flat(part_set.parts[name], name)
            write_3mf([(name, flat)], folder / file, title=f"{name} of {part_set.record.get('name', 'a DI')}")
            entries.append(file_entry(folder, file, FileFormat.THREEMF, name, unit="mm", objects=1,
                                      volume_m3=float(flat.volume)))
    if FileFormat.DXF in formats:
        layers = shape_outlines(design) if catalogue else di_outlines(design)
        report = write_dxf(list(layers.items()), folder / DXF_FILE, DXF_TOL_M)
        entries.append(file_entry(folder, DXF_FILE, FileFormat.DXF, "frame", unit="mm", **report.to_record(),
                                  outline_tolerance_m=PLANFORM_TOL_M))
    return entries
