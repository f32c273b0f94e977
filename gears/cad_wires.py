"""Closed outlines (metres) as the wires and faces of B-rep solids (millimetres).

A gear body's cross-sections (manifold3d, metres) become planar faces for
:mod:`gears.cad`: each outline is a wire of splines through its points
(:func:`geomtools.cad.outline_wire`, at most
:data:`~geomtools.cad.SPLINE_MAX_POINTS` points per spline), except where it
runs along the 96-gon that stands for a circle about the gear's axis (the
hub disk, manifold3d's ``CrossSection.circle``): there it is that circle's
arc, so that it shares its face with the true cylinder of the hub boss.
The end points of such a stretch lie on sides cut short by the teeth (or
their fan, or an offset of it) and are moved out onto the circle along
their radius; the deviation returned is measured against the points as
they were.
"""

from __future__ import annotations

import math

import numpy as np
from manifold3d import CrossSection

from gears.body import CIRCLE_SEGMENTS
from geomtools.cad import MERGE_M, MM_PER_M, SPLINE_MAX_POINTS, b3d, outline_wire
from geomtools.errors import GeometryError

__all__ = ["CIRCLE_TOL_M", "inside", "islands", "loop_wire", "signed_area"]

#: A point of an outline this close to the 96-gon of a circle (a vertex or
#: a point on a side) lies on it, m: the simplification of the body's
#: outline (:data:`gears.body.BODY_SIMPLIFY_M`) moves nothing further.
CIRCLE_TOL_M = 1e-6
#: A spline's end lies this close to the point it was fitted through, m.
MOVED_M = 1e-12
#: Points per side at which an arc is compared with the polyline it replaces.
ARC_SAMPLES = 16


def signed_area(loop: np.ndarray) -> float:
    x, y = loop[:, 0], loop[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


def inside(point: np.ndarray, loop: np.ndarray) -> bool:
    """``point`` inside the closed polygon ``loop`` (crossings of a ray to +x)."""
    x, y = loop[:, 0], loop[:, 1]
    xn, yn = np.roll(x, -1), np.roll(y, -1)
    crosses = (y > point[1]) != (yn > point[1])
    with np.errstate(divide="ignore", invalid="ignore"):
        at = x + (point[1] - y) * (xn - x) / (yn - y)
    return bool(np.count_nonzero(crosses & (at > point[0])) % 2)


def islands(section: CrossSection, what: str) -> list[list[np.ndarray]]:
    """The section's polygons grouped into faces: each outer contour first,
    then the holes inside it (metres)."""
    polygons = [np.asarray(p, float) for p in section.to_polygons()]
    outers = [p for p in polygons if signed_area(p) > 0.0]
    holes = [p for p in polygons if signed_area(p) < 0.0]
    if not outers:
        raise GeometryError(f"{what}: the section has no outer contour")
    groups = [[outer] for outer in outers]
    for hole in holes:
        around = [i for i, outer in enumerate(outers) if inside(hole[0], outer)]
        if not around:
            raise GeometryError(f"{what}: a hole of {abs(signed_area(hole)) * 1e6:.4g} mm^2 lies in no "
                                f"contour")
        groups[min(around, key=lambda i: abs(signed_area(outers[i])))].append(hole)
    return groups


def _off_polygon(points: np.ndarray, radius_m: float) -> np.ndarray:
    """Distance (m) of each point from the sides of the 96-gon of
    ``radius_m`` about the origin (:func:`manifold3d.CrossSection.circle`, a
    vertex at angle 0)."""
    step = 2.0 * math.pi / CIRCLE_SEGMENTS
    angle = np.mod(np.arctan2(points[:, 1], points[:, 0]), 2.0 * math.pi)
    side = np.floor(angle / step)
    best = np.full(len(points), np.inf)
    # A point by a vertex may fall on either side's angle: both are tried.
    for k in (side - 1.0, side, side + 1.0):
        a = radius_m * np.column_stack([np.cos(k * step), np.sin(k * step)])
        b = radius_m * np.column_stack([np.cos((k + 1.0) * step), np.sin((k + 1.0) * step)])
        ab = b - a
        t = np.clip(np.einsum("ij,ij->i", points - a, ab) / np.einsum("ij,ij->i", ab, ab), 0.0, 1.0)
        best = np.minimum(best, np.linalg.norm(points - (a + t[:, None] * ab), axis=1))
    return best


def _sides_along(points: np.ndarray, radius_m: float) -> np.ndarray:
    """Which sides of the closed polyline ``points`` (side ``i`` from point
    ``i`` to ``i + 1``) run along the 96-gon of ``radius_m``."""
    ends = _off_polygon(points, radius_m) <= CIRCLE_TOL_M
    middle = _off_polygon(0.5 * (points + np.roll(points, -1, axis=0)), radius_m) <= CIRCLE_TOL_M
    return ends & np.roll(ends, -1) & middle


def _merged(points: np.ndarray) -> np.ndarray:
    """A loop's points without those within :data:`~geomtools.cad.MERGE_M`
    of the one kept before them (or of the first, for the last), as
    :func:`geomtools.cad.outline_wire` merges them: indices into the result
    are the wire's."""
    keep = [0]
    for i in range(1, len(points)):
        if np.linalg.norm(points[i] - points[keep[-1]]) > MERGE_M:
            keep.append(i)
    if len(keep) > 1 and np.linalg.norm(points[keep[-1]] - points[0]) <= MERGE_M:
        keep.pop()
    return np.asarray(points, float)[keep]


def _distance_to_polyline(samples: np.ndarray, polyline: np.ndarray) -> np.ndarray:
    """Distance of each of ``samples`` (k, 2) from the open ``polyline`` (m, 2)."""
    best = np.full(len(samples), np.inf)
    for a, b in zip(polyline[:-1], polyline[1:]):
        ab = b - a
        t = np.clip((samples - a) @ ab / float(ab @ ab), 0.0, 1.0)
        best = np.minimum(best, np.linalg.norm(samples - (a + t[:, None] * ab), axis=1))
    return best


def loop_wire(points: np.ndarray, radii_m: tuple[float, ...]):
    """A closed wire (mm, z = 0) through a loop's ``points`` (m) and its
    deviation from their polyline, m.

    Splines (:func:`geomtools.cad.outline_wire`, at most
    :data:`~geomtools.cad.SPLINE_MAX_POINTS` points each), except where the
    loop runs along the 96-gon of one of ``radii_m`` (circles about the
    origin: the hub, a round bore), which becomes that circle's arc.
    """
    b = b3d()
    points = _merged(points)
    n = len(points)
    along = np.zeros(n, bool)
    circle_of = np.zeros(n)
    for radius in radii_m:
        sides = _sides_along(points, radius)
        if sides.all():
            # The loop is the 96-gon: its circle, against the polygon's sagitta.
            worst = radius * (1.0 - math.cos(math.pi / CIRCLE_SEGMENTS))
            return b.Wire([b.Edge.make_circle(radius * MM_PER_M)]), worst
        circle_of[sides | np.roll(sides, 1)] = radius
        along |= sides
    if not along.any():
        outline = outline_wire(points, max_points=SPLINE_MAX_POINTS)
        return outline.wire, outline.deviation_m
    # The points of a stretch along a circle, moved out onto it: the
    # 96-gon's vertices stay, a stretch's end points (on sides cut short by
    # the teeth, their fan or an offset) move out along their radius.
    on = circle_of > 0.0
    moved = points.copy()
    moved[on] *= (circle_of[on] / np.linalg.norm(points[on], axis=1))[:, None]
    shifted = np.linalg.norm(moved - points, axis=1) > 0.0
    stretches = []
    for first in (i for i in range(n) if along[i] and not along[i - 1]):
        last = first
        while along[last % n]:
            last += 1
        stretches.append(np.arange(first, last + 1) % n)
    # Splines end where the arcs begin and end.
    outline = outline_wire(moved, max_points=SPLINE_MAX_POINTS,
                           breaks=[int(i) for idx in stretches for i in (idx[0], idx[-1])])
    worst = outline.deviation_m
    # One arc per stretch, from its first point to its last, against the
    # points it replaces.
    edges = []
    for idx in stretches:
        radius = circle_of[idx[0]]
        angles = np.unwrap(np.arctan2(moved[idx, 1], moved[idx, 0]))
        arc = np.linspace(angles[0], angles[-1], ARC_SAMPLES * (len(idx) - 1) + 1)
        samples = radius * np.column_stack([np.cos(arc), np.sin(arc)])
        worst = max(worst, float(_distance_to_polyline(samples, points[idx]).max()))
        # On the circle about the origin in the xy plane, parametrised from +x
        # as the hub boss's cylinder is, so that the two share their surface.
        low, high = sorted((float(angles[0]), float(angles[-1])))
        start = math.degrees(low) % 360.0
        edges.append(b.Edge.make_circle(radius * MM_PER_M, b.Plane.XY, start,
                                        start + math.degrees(high - low)))
    # The splines between two points of one stretch are what its arc
    # replaces (the stretch's ends are breaks, so no spline runs past them).
    stretch_of = np.full(n, -1)
    for k, idx in enumerate(stretches):
        stretch_of[idx] = k
    moved_mm = moved * MM_PER_M
    closed = np.vstack([points, points[:1]])
    arcs = len(edges)
    for edge in outline.wire.edges():
        ends = np.array([tuple(edge.position_at(u))[:2] for u in (0.0, 1.0)])
        nearest = np.argmin(np.linalg.norm(moved_mm[None, :, :] - ends[:, None, :], axis=2), axis=1)
        if np.max(np.linalg.norm(moved_mm[nearest] - ends, axis=1)) > MOVED_M * MM_PER_M:
            raise GeometryError("an outline's spline does not end on one of its points")
        if stretch_of[nearest[0]] >= 0 and stretch_of[nearest[0]] == stretch_of[nearest[1]]:
            continue
        edges.append(edge)
        if np.any(np.isin(nearest, np.flatnonzero(shifted))):
            # An edge from a moved point, against the points as they were.
            pts = np.array([tuple(edge.position_at(u))[:2] for u in np.linspace(0.0, 1.0, 4 * ARC_SAMPLES)])
            worst = max(worst, float(_distance_to_polyline(pts / MM_PER_M, closed).max()))
    if len(edges) == arcs:
        raise GeometryError("an outline runs along its hub or bore circle all round, yet not as one polygon")
    wire = b.Wire(edges)
    if not wire.is_closed:
        raise GeometryError("an outline's wire with its circle arcs does not close")
    return wire, worst
