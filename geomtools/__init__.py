"""Shared kernel: 2D profiles, solids, mesh checks, export, rendering, records.

Modules: ``profiles`` (plane outlines), ``chords`` (exact chords and moments of
convex polygons), ``solids`` (checked manifold3d primitives and booleans),
``meshcheck`` (checks of a mesh as its file stores it), ``export`` (atomic STL
writing in mm or m), ``render`` (off-screen pictures), ``records`` (JSON
records with a schema, written atomically and read back checked),
``materials`` (the one materials table of the frame budget, the gears and the
prints), ``outdir`` (the output-folder rule, staged runs swapped in whole),
``signals`` (SIGINT and SIGTERM held over a block that must not be cut
short), ``pool`` (one function over many items on worker processes, results
in order), ``validate`` (checks of single
parameters), ``lazy`` (package faces that load names on first use),
``tolerances`` (the kernel's own), ``errors``.
"""

from geomtools.errors import (
    AerotailError,
    GeometryError,
    InfeasibleDesign,
    InvalidDesign,
    MeshDefect,
    MissingComponent,
)
from geomtools.tolerances import TOL

__all__ = [
    "AerotailError",
    "GeometryError",
    "InfeasibleDesign",
    "InvalidDesign",
    "MeshDefect",
    "MissingComponent",
    "TOL",
]
