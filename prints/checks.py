"""Printability checks of one part (metres), before and beside the slicer.

:func:`check_printable` runs, on a part as it lies on the bed:

- the mesh checks of :mod:`geomtools.meshcheck` on the mesh as its
  millimetre STL stores it (watertight, consistently oriented, a positive
  volume, one body);
- the bed: its bounding box against the printer's bed and height (plus the
  SLA supports' lift), in either direction on the bed;
- the walls: the sampled thickness of :mod:`prints.walls` against the
  material's minimum wall (and, on a filament printer, never below the
  nozzle: a wall thinner than one extrusion line gets no perimeter).

The real slice is :func:`prints.slicer.slice_stl`; :func:`prints.manifest.write_prints`
runs both for every part.  Nothing here raises for a part that fails: every
failure is a sentence in :attr:`PrintCheck.problems`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import trimesh

from geomtools.errors import MeshDefect
from geomtools.export import UNIT_SCALE
from geomtools.materials import Material
from geomtools.meshcheck import MeshReport, check_mesh
from prints.printers import PrinterProfile
from prints.walls import WALL_PERCENTILE, WALL_SAMPLES, WallEstimate, wall_thickness

__all__ = ["PrintCheck", "check_printable", "min_wall_for"]


def min_wall_for(material: Material, printer: PrinterProfile) -> float:
    """Thinnest wall accepted, m: the material's, and on a filament printer
    at least its nozzle diameter."""
    if printer.technology == "fff":
        return max(material.min_wall_m, printer.nozzle_diameter_m)
    return material.min_wall_m


@dataclass(frozen=True, eq=False)
class PrintCheck:
    """What the checks found on one part (SI units).

    Attributes
    ----------
    name : str
    watertight : bool
        The stored mesh passed every mesh check (not only the edge count).
    mesh_report : MeshReport or None
        None when the mesh is too broken to measure.
    volume_m3 : float, m^3
    bbox_m : (3,) float, m
        Extents as the part lies on the bed.
    fits_bed : bool
    wall : WallEstimate or None
        None for a mesh that failed the mesh checks (rays need a closed surface).
    min_wall_m : float, m
        The estimated wall (:attr:`WallEstimate.wall_m`, NaN without estimate).
    required_wall_m : float, m
    thin_wall_ok : bool
    problems : tuple of str
    """

    name: str
    watertight: bool
    mesh_report: MeshReport | None
    volume_m3: float
    bbox_m: np.ndarray
    fits_bed: bool
    wall: WallEstimate | None
    min_wall_m: float
    required_wall_m: float
    thin_wall_ok: bool
    problems: tuple[str, ...] = field(default=())

    @property
    def ok(self) -> bool:
        return not self.problems


def check_printable(mesh: trimesh.Trimesh, name: str, material: Material, printer: PrinterProfile,
                    wall_samples: int = WALL_SAMPLES, wall_percentile: float = WALL_PERCENTILE,
                    seed: int = 0) -> PrintCheck:
    """Check a part for printing on ``printer`` in ``material``.

    Parameters
    ----------
    mesh : trimesh.Trimesh
        Metres, as it lies on the bed (:func:`prints.orient.orient_flat`).
    name : str
        For the messages.
    material : Material
    printer : PrinterProfile
    wall_samples, wall_percentile, seed
        Of the wall estimate (:func:`prints.walls.wall_thickness`).

    Returns
    -------
    PrintCheck
    """
    problems: list[str] = []
    report = None
    try:
        report = check_mesh(mesh, name, single_body=True, file_scale=UNIT_SCALE["mm"])
        watertight = True
        volume = report.volume
    except MeshDefect as exc:
        watertight = False
        problems.append(str(exc))
        volume = float(abs(mesh.volume)) if len(mesh.faces) else 0.0
    extents = np.asarray(mesh.extents if len(mesh.faces) else np.zeros(3), float)
    bed = printer.bed_problems(extents)
    problems += [f"{name}: {text}" for text in bed]
    required = min_wall_for(material, printer)
    wall = None
    min_wall = math.nan
    thin_ok = False
    if watertight:
        wall = wall_thickness(mesh, samples=wall_samples, seed=seed, percentile=wall_percentile)
        min_wall = wall.wall_m
        thin_ok = bool(math.isfinite(min_wall) and min_wall >= required)
        if not thin_ok:
            where = np.round(wall.thinnest_point_m() * 1e3, 2).tolist() if len(wall.valid) else "?"
            problems.append(
                f"{name}: walls too thin for {material.name} on {printer.name}: "
                f"{100 - wall_percentile:g} % of the surface lies on walls of at least "
                f"{min_wall * 1e3:.3g} mm, under the {required * 1e3:.3g} mm minimum "
                f"({wall.share_below(required) * 100:.1f} % of the sampled surface is thinner; "
                f"thinnest {wall.min_m * 1e3:.3g} mm near {where} mm on the bed)")
    else:
        problems.append(f"{name}: wall thickness not estimated (the mesh is not closed)")
    return PrintCheck(name=name, watertight=watertight, mesh_report=report, volume_m3=float(volume),
                      bbox_m=extents, fits_bed=not bed, wall=wall, min_wall_m=float(min_wall),
                      required_wall_m=required, thin_wall_ok=thin_ok, problems=tuple(problems))
