"""Second readers of the CAD files the toolkit writes, and the distance the
tests measure outlines by.

A STEP file is read with gmsh's OpenCASCADE import, which is not the
writer's (build123d): the volume, bounding box and count of solids it sees
are what another CAD program would see.  Metres out, like the toolkit.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

#: gmsh pads the bounding boxes it reports by this much, in the file's unit (mm).
GMSH_BOX_PAD_MM = 1e-7


@dataclass(frozen=True)
class StepSeen:
    """A STEP file as gmsh reads it (metres)."""

    solids: int
    volume_m3: float
    bbox_min_m: np.ndarray
    bbox_max_m: np.ndarray
    #: Volume of each solid, m^3, in the file's order.
    volumes_m3: tuple

    @property
    def extents_m(self) -> np.ndarray:
        return self.bbox_max_m - self.bbox_min_m


def read_step_gmsh(path) -> StepSeen:
    """Import ``path`` with gmsh (OpenCASCADE kernel) and measure it."""
    import gmsh

    gmsh.initialize(interruptible=False)
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.option.setString("Geometry.OCCTargetUnit", "MM")
        tags = gmsh.model.occ.importShapes(str(Path(path)))
        gmsh.model.occ.synchronize()
        volumes = tuple(gmsh.model.occ.getMass(dim, tag) * 1e-9 for dim, tag in tags if dim == 3)
        box = np.array(gmsh.model.getBoundingBox(-1, -1), float)
    finally:
        gmsh.finalize()
    return StepSeen(solids=len(volumes), volume_m3=float(sum(volumes)),
                    bbox_min_m=(box[:3] + GMSH_BOX_PAD_MM) * 1e-3,
                    bbox_max_m=(box[3:] - GMSH_BOX_PAD_MM) * 1e-3, volumes_m3=volumes)


def curve_points_gmsh(path, samples: int = 200) -> list[np.ndarray]:
    """Points (metres, (samples, 3)) along every curve of a STEP file, each
    curve sampled evenly in its own parameter, as gmsh evaluates it."""
    import gmsh

    gmsh.initialize(interruptible=False)
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.option.setString("Geometry.OCCTargetUnit", "MM")
        gmsh.model.occ.importShapes(str(Path(path)))
        gmsh.model.occ.synchronize()
        out = []
        for _, tag in gmsh.model.getEntities(1):
            low, high = gmsh.model.getParametrizationBounds(1, tag)
            u = np.linspace(low[0], high[0], samples)
            xyz = np.array(gmsh.model.getValue(1, tag, u), float).reshape(-1, 3) * 1e-3
            out.append(xyz)
    finally:
        gmsh.finalize()
    return out


def segment_distances(points, a, b) -> np.ndarray:
    """Distance of each of ``points`` (k, d) from the segment ``a``-``b``."""
    ab = b - a
    t = np.clip((points - a) @ ab / (ab @ ab), 0.0, 1.0)
    return np.linalg.norm(points - (a + t[:, None] * ab), axis=1)


def distances_to_loop(points, loop) -> np.ndarray:
    """Distance of each of ``points`` (k, 2) from the closed polyline ``loop``."""
    loop = np.asarray(loop, float)
    return np.min([segment_distances(points, p, q) for p, q in zip(loop, np.roll(loop, -1, axis=0))], axis=0)
