"""Cups of the catalogue's shapes: polyhedral hulls, domes and arches over an opening.

:func:`convex_cup` makes a polyhedral cup, the convex hull of the opening
(at z = 0) and its top points; its cavity is the set of points at least
``t`` inside every face except the opening (each face's plane moved inward
by ``t``), cut at z = 0.  Over a polygon without a centred incircle that
cavity is not a scaled copy of the cup, and the wall is still ``t``
everywhere.  :func:`dome` and :func:`semi_cylinder` hand over to
:func:`~drag_inducers.films.dome_cup` and
:func:`~drag_inducers.films.semi_cylinder_cup`, checking the depth first.
Metres throughout.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from manifold3d import Manifold
from scipy.optimize import linprog
from scipy.spatial import ConvexHull, HalfspaceIntersection

from drag_inducers.cups import Cup, HullForm
from drag_inducers.films import dome_cup, semi_cylinder_cup
from geomtools import profiles
from geomtools.errors import GeometryError, InvalidDesign
from geomtools.solids import checked, cross_section
from geomtools.tolerances import TOL

__all__ = [
    "HULL_TOL",
    "MIN_CAVITY_RADIUS_M",
    "HullTolerance",
    "apex",
    "check_depth",
    "convex_cup",
    "dome",
    "lifted",
    "semi_cylinder",
    "u_section",
]

#: A polyhedral cup's cavity must hold a ball of this radius, metres; a
#: thinner cavity means the film would be solid there.
MIN_CAVITY_RADIUS_M = 1e-4


@dataclass(frozen=True)
class HullTolerance:
    """How closely the face planes of a cup's hull are told apart.

    Attributes
    ----------
    plane_decimals : int
        Decimals the unit-normal plane equations are rounded to before equal
        ones (the triangles of one polygonal face) are merged.
    normal : float
        Largest difference of unit-normal components for a face to count as
        the opening (normal -z) or as an open end (a given normal).
    """

    plane_decimals: int = 9
    normal: float = 1e-9


#: The tolerance of every cup's hull.
HULL_TOL = HullTolerance()


def check_depth(depth_m: float, thickness_m: float) -> None:
    """Refuse a cup no deeper than twice its film (``InvalidDesign("thickness_m")``)."""
    if depth_m <= 2 * thickness_m:
        raise InvalidDesign("thickness_m", f"cup depth {depth_m * 1e3:.4g} mm must exceed twice the film "
                            f"thickness {thickness_m * 1e3:.4g} mm")



def _on_grid(polygon: np.ndarray) -> np.ndarray:
    """The polygon as a manifold3d cross-section stores it.

    A cross-section rounds its coordinates (by a few nanometres at these
    sizes; a second trip leaves them unchanged).  The opening plug of
    :func:`~drag_inducers.cups.film_solid` is extruded from a cross-section,
    so a cavity whose base is drawn with the rounded coordinates meets the
    plug in an exactly shared face, where a base a few nanometres off could
    leave slivers.
    """
    contours = cross_section(polygon).to_polygons()
    if len(contours) != 1:
        raise GeometryError(f"a {len(polygon)}-vertex cavity footprint gave {len(contours)} contours")
    out = np.asarray(contours[0], float)
    return out if profiles.is_counter_clockwise(out) else out[::-1]


def _merge_points(points: np.ndarray, tol_m: float) -> np.ndarray:
    """Drop points closer than ``tol_m`` to an earlier one, (k, 3)."""
    kept: list[np.ndarray] = []
    for p in points:
        if not any(np.linalg.norm(p - q) <= tol_m for q in kept):
            kept.append(p)
    return np.array(kept)


def convex_cup(opening: np.ndarray, top_points: np.ndarray, thickness_m: float,
                open_normals: tuple[tuple[float, float, float], ...] = ()) -> Cup:
    """A polyhedral cup: the convex hull of the opening (at z = 0) and ``top_points``.

    The cavity is bounded by every face plane of the hull moved inward by
    ``thickness_m`` and by z = 0; a face whose outward normal is in
    ``open_normals`` is moved outward instead, so the cavity runs through it
    (an open end).

    Parameters
    ----------
    opening : (m, 2) float, metres
        Convex, counter-clockwise.
    top_points : (k, 3) float, metres
        Points above z = 0 (an apex, a ridge, a flat bottom's corners).
    """
    base = np.column_stack([opening, np.zeros(len(opening))])
    points = np.vstack([base, top_points])
    depth = float(top_points[:, 2].max())
    check_depth(depth, thickness_m)
    outer = checked(Manifold.hull_points(np.ascontiguousarray(points)), "outer hull of a cup")

    # Face planes n . x + c <= 0 (n the outward unit normal); the hull's
    # triangles repeat the plane of a polygonal face, so keep one of each.
    planes = ConvexHull(points).equations
    _, first = np.unique(np.round(planes, HULL_TOL.plane_decimals), axis=0, return_index=True)
    planes = planes[np.sort(first)].copy()
    is_base = (planes[:, 2] < -1 + HULL_TOL.normal) & (np.abs(planes[:, 3]) < TOL.length_m)
    is_open = np.zeros(len(planes), bool)
    for normal in open_normals:
        is_open |= np.all(np.abs(planes[:, :3] - np.asarray(normal)) < HULL_TOL.normal, axis=1)
    planes[~is_base & ~is_open, 3] += thickness_m
    planes[is_open, 3] -= thickness_m

    # The centre of the largest ball inside the cavity (Chebyshev centre) is a
    # strictly interior point, which the half-space intersection needs.
    norms = np.linalg.norm(planes[:, :3], axis=1)
    lp = linprog(c=[0.0, 0.0, 0.0, -1.0], A_ub=np.column_stack([planes[:, :3], norms]), b_ub=-planes[:, 3],
                 bounds=[(None, None)] * 3 + [(0.0, None)], method="highs")
    if lp.status != 0 or lp.x[3] < MIN_CAVITY_RADIUS_M:
        radius = lp.x[3] if lp.status == 0 else 0.0
        raise InvalidDesign("thickness_m", f"a film {thickness_m * 1e3:.4g} mm thick leaves no cavity in this "
                            f"cup (largest inner ball radius {radius * 1e3:.3g} mm, at least "
                            f"{MIN_CAVITY_RADIUS_M * 1e3:.3g} mm needed); make the film thinner or the cup larger")
    corners = _merge_points(HalfspaceIntersection(planes, lp.x[:3]).intersections, TOL.length_m)
    on_base = np.abs(corners[:, 2]) <= TOL.length_m
    foot = corners[on_base, :2]
    centre = foot.mean(axis=0)
    foot = foot[np.argsort(np.arctan2(foot[:, 1] - centre[1], foot[:, 0] - centre[0]))]
    footprint = _on_grid(foot)
    inner_points = np.vstack([np.column_stack([footprint, np.zeros(len(footprint))]), corners[~on_base]])
    inner = checked(Manifold.hull_points(np.ascontiguousarray(inner_points)), "cavity hull of a cup")
    return Cup(outer=outer, inner=inner, opening=opening, inner_footprint=footprint, depth_m=depth,
               form=HullForm(points=points, inner_points=inner_points))


def lifted(polygon: np.ndarray, z_m: float, scale: float = 1.0, shift_x_m: float = 0.0) -> np.ndarray:
    """The polygon scaled about the origin, moved along x and raised to ``z_m``, (m, 3)."""
    p = polygon * scale
    return np.column_stack([p[:, 0] + shift_x_m, p[:, 1], np.full(len(p), z_m)])


def apex(z_m: float) -> np.ndarray:
    """One top point on the axis at height ``z_m``, (1, 3)."""
    return np.array([[0.0, 0.0, z_m]])


def dome(opening: np.ndarray, depth_m: float, thickness_m: float, segments: int) -> Cup:
    """A closed dome ``depth_m`` deep over ``opening``, ``segments / 4`` rings from rim to crest."""
    check_depth(depth_m, thickness_m)
    return dome_cup(opening, depth_m, thickness_m, segments // 4)


def semi_cylinder(opening, thickness_m, segments, closed_ends=True, depth_scale=1.0) -> Cup:
    """A half cylinder over the rectangle ``opening`` (axis along x), ``segments / 2`` facets."""
    length, height = profiles.extents(opening)
    check_depth(depth_scale * height / 2, thickness_m)
    return semi_cylinder_cup(float(length), float(height), thickness_m, segments // 2,
                             closed_ends=closed_ends, depth_scale=depth_scale)


def u_section(radius_m: float, wall_m: float, half_segments: int) -> np.ndarray:
    """U-shaped section in the (y, z) plane above z = 0: the tops of two walls
    ``wall_m`` high and the semicircular arch between them, (half_segments + 1, 2)."""
    t = np.linspace(0.0, np.pi, half_segments + 1)
    return np.column_stack([radius_m * np.cos(t), wall_m + radius_m * np.sin(t)])
