"""B-rep building blocks of the drag-inducer parts, and the facet deficit of their meshes.

Shapes are build123d solids in millimetres (:data:`geomtools.cad.MM_PER_M`
to the metre), built from figures in metres, like :mod:`geomtools.cad`;
build123d is imported on first use (:func:`geomtools.cad.b3d`).

Facet deficit
-------------
A part's STL is facetted with its vertices on the true surfaces, so it
holds less than the solid it approximates, by an amount that follows from
the facet counts alone:

- a rod of ``n`` facets has the section of an inscribed n-gon, whose area
  is the circle's times :func:`facet_area_ratio` ``sin(2 pi/n) / (2 pi/n)``
  (n triangles of area r^2 sin(2 pi/n) / 2 against pi r^2);
- a ball (manifold3d's sphere of ``n`` segments, a subdivided octahedron
  with its vertices on the sphere) holds :func:`ball_volume_ratio` of the
  ball, measured on that very sphere.

Spread over the surface, a convex round face of area A and radius r lacks
``A r (1 - ratio) / 2`` (cylinder: pi r^2 L (1 - ratio) over 2 pi r L) or
``A r (1 - ratio) / 3`` (sphere: (4/3) pi r^3 (1 - ratio) over 4 pi r^2);
a concave one (a bore) has as much more.  :func:`round_facet_deficit_m3`
sums that over the cylindrical and spherical faces of a fused solid, so
that rods and balls buried in one another count only where their surface
is left.  It is exact for whole rods and balls; where two round faces
meet, the mesh's seam differs from the true one by second-order amounts.

Booleans leave their inputs untouched (:func:`fused`, :func:`cut`), and a
ball's poles go inside one of its rods (:func:`sphere`): both so that the
STEP file of a part is the same bytes however it was built, and reads back
as it was written.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence

import numpy as np

from geomtools.cad import MM_PER_M, b3d
from geomtools.errors import GeometryError
from geomtools.solids import checked

__all__ = ["ball_volume_ratio", "cut", "cylinder", "facet_area_ratio", "fused", "hull_solid", "placed",
           "polygon_face", "prism", "round_facet_deficit_m3", "sphere", "turned_z"]

#: A hull face's point less than this off the line through its neighbours
#: lies on an edge, not at a corner (m); the hull's triangles whose planes
#: (unit normal, offset in m) agree to this many decimals make one face.
HULL_MERGE_M = 1e-9
HULL_PLANE_DECIMALS = 9


def facet_area_ratio(facets: int) -> float:
    """Area of a regular ``facets``-gon inscribed in a circle over the circle's:
    ``sin(2 pi/n) / (2 pi/n)`` (0.98862 at n = 24)."""
    if isinstance(facets, bool) or not isinstance(facets, (int, np.integer)) or facets < 3:
        raise ValueError(f"facets must be an integer of at least 3, got {facets!r}")
    x = 2.0 * math.pi / facets
    return math.sin(x) / x


@functools.lru_cache(maxsize=None)
def ball_volume_ratio(segments: int) -> float:
    """Volume of manifold3d's sphere of ``segments`` (the balls of the meshes,
    :func:`geomtools.solids.ball`) over the ball's (0.96074 at 24)."""
    from manifold3d import Manifold

    if isinstance(segments, bool) or not isinstance(segments, (int, np.integer)) or segments < 4:
        raise ValueError(f"segments must be an integer of at least 4, got {segments!r}")
    unit = checked(Manifold.sphere(1.0, int(segments)), "unit ball")
    return float(unit.volume()) / (4.0 / 3.0 * math.pi)


def _mm(point_m) -> tuple[float, float, float]:
    p = np.asarray(point_m, float).reshape(-1)
    if p.shape == (2,):
        p = np.append(p, 0.0)
    if p.shape != (3,):
        raise ValueError(f"a point must be (2,) or (3,), got shape {p.shape}")
    return tuple(float(v) * MM_PER_M for v in p)


def cylinder(start_m, end_m, radius_m: float):
    """A round rod from ``start_m`` to ``end_m`` ((3,) metres), flat ends."""
    b = b3d()
    start, end = np.asarray(start_m, float), np.asarray(end_m, float)
    axis = end - start
    length = float(np.linalg.norm(axis))
    if not length > 0.0 or not radius_m > 0.0:
        raise GeometryError(f"a rod from {start} to {end} of radius {radius_m:g} m is degenerate")
    plane = b.Plane(origin=_mm(start), z_dir=tuple(axis / length))
    return b.Solid.make_cylinder(radius_m * MM_PER_M, length * MM_PER_M, plane)


def sphere(centre_m, radius_m: float, pole_m=None):
    """A ball at ``centre_m`` ((3,) metres).

    ``pole_m`` ((3,), any length) is the direction of its poles, where the
    sphere's parametrisation is singular: put it along a rod that leaves
    the ball, so that the pole lies inside the rod.  A pole left on a face
    of a fused solid makes OCCT's STEP reader rebuild that face wrongly
    (measured: a ball at a frame's joint read back with the area of its
    complement), while one inside a rod is not on any face.
    """
    b = b3d()
    if not radius_m > 0.0:
        raise GeometryError(f"a ball of radius {radius_m:g} m is degenerate")
    if pole_m is None:
        return b.Solid.make_sphere(radius_m * MM_PER_M, b.Plane(origin=_mm(centre_m)))
    pole = np.asarray(pole_m, float)
    pole = pole / np.linalg.norm(pole)
    helper = np.array([0.0, 0.0, 1.0]) if abs(pole[2]) < 0.9 else np.array([1.0, 0.0, 0.0])
    seam = helper - np.dot(helper, pole) * pole
    plane = b.Plane(origin=_mm(centre_m), x_dir=tuple(seam / np.linalg.norm(seam)), z_dir=tuple(pole))
    return b.Solid.make_sphere(radius_m * MM_PER_M, plane)


def _boolean(kind: str, args: Sequence, tools: Sequence, what: str):
    """One solid of OCCT's boolean ``kind`` ("fuse" or "cut") of ``args``
    with ``tools``, with the faces of one surface merged.

    The boolean leaves its inputs as they were (OCCT's non-destructive
    mode): a solid fused into several parts, as the frame is, would
    otherwise carry the tolerances each boolean widened on the sub-shapes
    it shares with them, and write other bytes depending on what was built
    after it.
    """
    b = b3d()
    from OCP.BRepAlgoAPI import BRepAlgoAPI_Cut, BRepAlgoAPI_Fuse
    from OCP.ShapeUpgrade import ShapeUpgrade_UnifySameDomain
    from OCP.collections import List_TopoDS_Shape

    algo = BRepAlgoAPI_Fuse() if kind == "fuse" else BRepAlgoAPI_Cut()
    lists = []
    for shapes in (args, tools):
        items = List_TopoDS_Shape()
        for shape in shapes:
            items.Append(shape.wrapped)
        lists.append(items)
    algo.SetArguments(lists[0])
    algo.SetTools(lists[1])
    algo.SetNonDestructive(True)
    algo.Build()
    if not algo.IsDone():
        raise GeometryError(f"{what}: OCCT's boolean {kind} failed")
    unify = ShapeUpgrade_UnifySameDomain(algo.Shape(), True, True, True)
    unify.AllowInternalEdges(False)
    unify.Build()
    solids = list(b.Shape.cast(unify.Shape()).solids())
    if len(solids) != 1:
        raise GeometryError(f"{what}: the B-rep boolean gave {len(solids)} solids, not one")
    return solids[0]


def fused(shapes: Sequence, what: str):
    """The union of ``shapes`` as one solid (faces of one surface merged)."""
    shapes = list(shapes)
    if len(shapes) < 2:
        raise GeometryError(f"{what}: a union needs two shapes or more, got {len(shapes)}")
    return _boolean("fuse", shapes[:1], shapes[1:], what)


def cut(body, tools: Sequence, what: str):
    """``body`` minus every shape of ``tools``, as one solid."""
    return _boolean("cut", [body], list(tools), what)


def placed(shape, rotation, offset_m):
    """``shape`` moved by ``x -> rotation @ x + offset`` (rotation (3, 3), offset (3,) metres)."""
    b = b3d()
    from OCP.gp import gp_Trsf

    r = np.asarray(rotation, float)
    t = np.asarray(_mm(offset_m))
    if r.shape != (3, 3) or not np.allclose(r @ r.T, np.eye(3), atol=1e-12) or np.linalg.det(r) < 0:
        raise ValueError(f"rotation must be a proper (3, 3) rotation, got {r.tolist()}")
    trsf = gp_Trsf()
    trsf.SetValues(*r[0], t[0], *r[1], t[1], *r[2], t[2])
    return shape.moved(b.Location(trsf))


def turned_z(shape, angle_rad: float):
    """``shape`` turned about +z by ``angle_rad``."""
    c, s = math.cos(angle_rad), math.sin(angle_rad)
    return placed(shape, np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]), np.zeros(3))


def polygon_face(polygon_m, z_m: float = 0.0, holes_m: Sequence = ()):
    """A planar face at height ``z_m`` bounded by a polygon ((m, 2) metres,
    straight edges), with polygons ``holes_m`` cut out of it."""
    b = b3d()

    def wire(poly):
        pts = np.asarray(poly, float)
        if pts.ndim != 2 or pts.shape[1] != 2 or len(pts) < 3:
            raise ValueError(f"a polygon must be (m >= 3, 2), got shape {pts.shape}")
        return b.Wire.make_polygon([_mm((x, y, z_m)) for x, y in pts], close=True)

    return b.Face(wire(polygon_m), [wire(h) for h in holes_m])


def prism(polygon_m, z0_m: float, z1_m: float, holes_m: Sequence = ()):
    """The polygon's face (:func:`polygon_face`) extruded from ``z0_m`` to ``z1_m``."""
    b = b3d()
    if not z1_m > z0_m:
        raise GeometryError(f"a prism needs z1 > z0, got {z0_m:g} and {z1_m:g} m")
    face = polygon_face(polygon_m, z0_m, holes_m)
    return b.Solid.extrude(face, b.Vector(0.0, 0.0, (z1_m - z0_m) * MM_PER_M))


def hull_solid(points_m, what: str):
    """The convex hull of ``points_m`` ((k, 3) metres) as a solid of planar
    polygon faces: the triangles of the hull in one plane make one face."""
    from scipy.spatial import ConvexHull

    b = b3d()
    pts = np.asarray(points_m, float)
    if pts.ndim != 2 or pts.shape[1] != 3 or len(pts) < 4:
        raise ValueError(f"{what}: hull points must be (k >= 4, 3), got shape {pts.shape}")
    hull = ConvexHull(pts)
    planes = np.round(hull.equations, HULL_PLANE_DECIMALS)
    faces = []
    for plane in np.unique(planes, axis=0):
        on = np.unique(hull.simplices[np.all(planes == plane, axis=1)].ravel())
        corners = pts[on]
        # Order the face's corners counter-clockwise seen from outside.
        normal = plane[:3] / np.linalg.norm(plane[:3])
        centre = corners.mean(axis=0)
        u = corners[0] - centre
        u /= np.linalg.norm(u)
        v = np.cross(normal, u)
        order = np.argsort(np.arctan2((corners - centre) @ v, (corners - centre) @ u))
        ring = _without_inner_points(corners[order], normal)
        faces.append(b.Face(b.Wire.make_polygon([_mm(p) for p in ring], close=True)))
    solid = b.Solid(b.Shell(faces))
    if not solid.is_valid or solid.volume <= 0.0:
        raise GeometryError(f"{what}: the hull's {len(faces)} faces do not close into a solid")
    return solid


def _without_inner_points(ring: np.ndarray, normal: np.ndarray) -> np.ndarray:
    """A convex face's corners without the points on its edges between two corners."""
    keep = []
    for i in range(len(ring)):
        a, p, c = ring[i - 1], ring[i], ring[(i + 1) % len(ring)]
        turn = float(np.dot(np.cross(p - a, c - p), normal))
        if turn > HULL_MERGE_M * max(np.linalg.norm(p - a), np.linalg.norm(c - p)):
            keep.append(p)
    return np.asarray(keep)


#: Round surfaces are one when their radii, centres and axes agree to this (mm).
SURFACE_MATCH_MM = 1e-7


def _round_surface(face):
    """``(kind, radius_mm, point, direction)`` of a cylindrical or spherical
    face (point on the axis, or the centre; direction None for a sphere), or
    None for any other face."""
    from OCP.BRepAdaptor import BRepAdaptor_Surface
    from OCP.GeomAbs import GeomAbs_Cylinder, GeomAbs_Sphere

    surface = BRepAdaptor_Surface(face.wrapped)
    kind = surface.GetType()
    if kind == GeomAbs_Cylinder:
        cyl = surface.Cylinder()
        axis = cyl.Axis()
        point, direction = axis.Location(), axis.Direction()
        return ("cylinder", cyl.Radius(), np.array([point.X(), point.Y(), point.Z()]),
                np.array([direction.X(), direction.Y(), direction.Z()]))
    if kind == GeomAbs_Sphere:
        sph = surface.Sphere()
        centre = sph.Location()
        return "sphere", sph.Radius(), np.array([centre.X(), centre.Y(), centre.Z()]), None
    return None


def _same_surface(a, b) -> bool:
    if a[0] != b[0] or abs(a[1] - b[1]) > SURFACE_MATCH_MM:
        return False
    if a[3] is None:
        return bool(np.linalg.norm(a[2] - b[2]) <= SURFACE_MATCH_MM)
    if np.linalg.norm(np.cross(a[3], b[3])) > SURFACE_MATCH_MM / max(a[1], 1.0):
        return False
    offset = b[2] - a[2]
    return bool(np.linalg.norm(offset - np.dot(offset, a[3]) * a[3]) <= SURFACE_MATCH_MM)


def round_facet_deficit_m3(shape_mm, segments: int, of=None) -> float:
    """The volume a mesh of ``shape_mm`` (mm) with ``segments`` facets round
    every rod and ball lacks against the solid, m^3 (module docstring).

    Cylindrical faces count with :func:`facet_area_ratio`, spherical ones
    with :func:`ball_volume_ratio`, both at ``segments``; other faces with
    nothing.  Faces bulging out of the solid count positive, bores negative.

    Parameters
    ----------
    of : build123d shape, optional
        Count only the faces of ``shape_mm`` that lie on a round surface of
        ``of``: a frame's left in the solid it was fused into, whose other
        round faces (a film's) are facetted otherwise.
    """
    rod_share = 1.0 - facet_area_ratio(segments)
    ball_share = 1.0 - ball_volume_ratio(segments)
    sources = None if of is None else [s for s in map(_round_surface, of.faces()) if s is not None]
    deficit_mm3 = 0.0
    for face in shape_mm.faces():
        surface = _round_surface(face)
        if surface is None or (sources is not None and not any(_same_surface(surface, s) for s in sources)):
            continue
        kind, radius, centre, direction = surface
        point = face.position_at(0.5, 0.5)
        normal = face.normal_at(point)
        radial = np.array([point.X, point.Y, point.Z]) - centre
        if direction is not None:
            radial -= np.dot(radial, direction) * direction
        sign = 1.0 if float(np.dot(radial, [normal.X, normal.Y, normal.Z])) > 0.0 else -1.0
        share, per = (rod_share, 2.0) if kind == "cylinder" else (ball_share, 3.0)
        deficit_mm3 += sign * face.area * radius * share / per
    return deficit_mm3 / MM_PER_M ** 3
