"""Wall thickness of a closed mesh, estimated by casting rays inwards.

Estimate
--------
Points are sampled uniformly by area on the surface (a fixed seed, so the
estimate is repeatable).  From each point ``p`` with outward face normal
``n`` a ray is cast along ``-n``, starting :data:`RAY_START_M` inside the
surface; the distance to the first face it crosses is the local thickness
``t(p)``: the wall measured straight through, from the point to the far
side.  For a plate of thickness ``h`` every point of its two large faces
gives ``t = h`` exactly; the narrow side faces give the plate's width.

The part's wall figure is a low percentile of ``t`` over the samples
(:data:`WALL_PERCENTILE`, 1 %): because the samples are uniform by area,
it says "99 % of the surface lies on walls at least this thick".  The plain
minimum is reported too.

Limits
------
- It measures along the normal, not the diameter of the largest ball that
  fits: in a wedge (a sharp edge, a gear tooth's tip) points near the edge
  see a short ray through the adjacent face.  That thinness is real (the
  slicer loses such edges too), and the percentile keeps a few such samples
  from deciding the verdict for the whole part.
- A feature smaller than the sample spacing (about ``sqrt(area / samples)``)
  may be missed altogether; the spacing is recorded.
- Rays that find no exit (a mesh that is not closed) are left out and
  counted; the checks only estimate walls of watertight meshes.

Ray casting runs on VTK's modified BSP tree (VTK comes with pyvista, a
dependency of the project): trimesh's own ray casting needs rtree or embree,
neither of which the project installs.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import trimesh

from geomtools.errors import GeometryError, MissingComponent

__all__ = ["RAY_START_M", "WALL_PERCENTILE", "WALL_SAMPLES", "WallEstimate", "wall_thickness"]

#: Samples on the surface unless a caller asks otherwise.
WALL_SAMPLES = 4000

#: Percentile of the sampled thicknesses reported as the part's wall.
WALL_PERCENTILE = 1.0

#: Rays start this far inside the surface, m, so that they never meet the
#: face they leave; it is added back to every distance.
RAY_START_M = 1e-7


@dataclass(frozen=True, eq=False)
class WallEstimate:
    """Sampled wall thickness of a part (metres).

    Attributes
    ----------
    thickness_m : (n,) float, m
        Per sample; NaN where the ray found no exit.
    points_m : (n, 3) float, m
        The sample points.
    percentile : float
        Which percentile :attr:`wall_m` is.
    spacing_m : float, m
        Mean spacing of the samples, ``sqrt(area / n)``.
    """

    thickness_m: np.ndarray
    points_m: np.ndarray
    percentile: float
    spacing_m: float

    @property
    def valid(self) -> np.ndarray:
        return self.thickness_m[np.isfinite(self.thickness_m)]

    @property
    def misses(self) -> int:
        """Rays that found no exit face."""
        return int(np.count_nonzero(~np.isfinite(self.thickness_m)))

    @property
    def wall_m(self) -> float:
        """The :attr:`percentile` of the sampled thicknesses, m (NaN without hits)."""
        valid = self.valid
        return float(np.percentile(valid, self.percentile)) if len(valid) else math.nan

    @property
    def min_m(self) -> float:
        valid = self.valid
        return float(valid.min()) if len(valid) else math.nan

    def share_below(self, limit_m: float) -> float:
        """Share of the surface (of the sampled points) on walls thinner than ``limit_m``."""
        valid = self.valid
        return float(np.count_nonzero(valid < limit_m) / len(valid)) if len(valid) else math.nan

    def thinnest_point_m(self) -> np.ndarray:
        """(3,) m: where the thinnest sample lies (to point a user at it)."""
        index = int(np.nanargmin(self.thickness_m))
        return self.points_m[index]

    def to_record(self, limit_m: float | None = None) -> dict:
        record = {"method": "inward rays along -normal from area-uniform surface samples",
                  "samples": len(self.thickness_m), "misses": self.misses,
                  "percentile": self.percentile, "wall_m": self.wall_m, "min_m": self.min_m,
                  "median_m": float(np.median(self.valid)) if len(self.valid) else math.nan,
                  "spacing_m": self.spacing_m}
        if limit_m is not None and len(self.valid):
            record["share_below_min_wall"] = self.share_below(limit_m)
            record["thinnest_point_m"] = self.thinnest_point_m().tolist()
        return record


def _locator(mesh: trimesh.Trimesh):
    """A VTK ray locator (a BSP tree) over the mesh's triangles.

    Not VTK's cell locators: their ``IntersectWithLine`` misses every
    intersection of a segment that starts within a bucket tolerance of the
    data set's bounding box, which is where the ray of a point on a face of
    the bounding box starts.
    """
    # VTK is imported here, not at the top: it is heavy and optional (its
    # absence is reported as a MissingComponent when a wall is measured).
    try:
        from vtkmodules.util.numpy_support import numpy_to_vtk, numpy_to_vtkIdTypeArray
        from vtkmodules.vtkCommonCore import vtkPoints
        from vtkmodules.vtkCommonDataModel import vtkCellArray, vtkPolyData
        from vtkmodules.vtkFiltersFlowPaths import vtkModifiedBSPTree
    except ImportError:
        raise MissingComponent("the wall-thickness check casts rays with VTK, which is missing: "
                               "install the project's dependencies (pip install pyvista)") from None
    points = vtkPoints()
    points.SetData(numpy_to_vtk(np.ascontiguousarray(mesh.vertices, dtype=np.float64), deep=True))
    faces = np.ascontiguousarray(mesh.faces, dtype=np.int64)
    offsets = np.arange(0, 3 * len(faces) + 1, 3, dtype=np.int64)
    cells = vtkCellArray()
    cells.SetData(numpy_to_vtkIdTypeArray(offsets, deep=True),
                  numpy_to_vtkIdTypeArray(faces.ravel(), deep=True))
    poly = vtkPolyData()
    poly.SetPoints(points)
    poly.SetPolys(cells)
    locator = vtkModifiedBSPTree()
    locator.SetDataSet(poly)
    locator.BuildLocator()
    return locator


def wall_thickness(mesh: trimesh.Trimesh, samples: int = WALL_SAMPLES, seed: int = 0,
                   percentile: float = WALL_PERCENTILE) -> WallEstimate:
    """Estimate the local wall thickness of a closed mesh (module notes).

    Parameters
    ----------
    mesh : trimesh.Trimesh
        Watertight, outward normals, metres.
    samples : int
        Surface points (rays).
    seed : int
        Seed of the sampling, for a repeatable estimate.
    percentile : float
        In (0, 100): the percentile reported as :attr:`WallEstimate.wall_m`.

    Returns
    -------
    WallEstimate
    """
    if isinstance(samples, bool) or not isinstance(samples, int) or samples < 10:
        raise ValueError(f"samples must be a whole number >= 10, got {samples!r}")
    if not 0.0 < percentile < 100.0:
        raise ValueError(f"percentile must lie in (0, 100), got {percentile!r}")
    if len(mesh.faces) == 0 or mesh.area <= 0:
        raise GeometryError("wall thickness of an empty mesh")
    locator = _locator(mesh)          # first: it says so when VTK is missing
    # VTK: heavy and optional, imported here as in _locator.
    from vtkmodules.vtkCommonCore import mutable

    points, face_index = trimesh.sample.sample_surface(mesh, samples, seed=seed)
    normals = mesh.face_normals[face_index]
    reach = float(np.linalg.norm(mesh.extents)) * 1.01 + RAY_START_M
    face_normals = np.asarray(mesh.face_normals)
    thickness = np.full(len(points), np.nan)
    t, sub, cell = mutable(0.0), mutable(0), mutable(0)
    hit, pcoords = [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]
    for i, (p, n) in enumerate(zip(points, normals)):
        start = p - RAY_START_M * n
        end = p - reach * n
        # The first face crossed must be an exit (its normal along the ray);
        # an entry means the start point was outside the solid.
        if locator.IntersectWithLine(start, end, 0.0, t, hit, pcoords, sub, cell) \
                and float(face_normals[cell.get()] @ n) < 0.0:
            thickness[i] = t.get() * (reach - RAY_START_M) + RAY_START_M
    spacing = math.sqrt(float(mesh.area) / samples)
    return WallEstimate(thickness_m=thickness, points_m=np.asarray(points), percentile=float(percentile),
                        spacing_m=spacing)
