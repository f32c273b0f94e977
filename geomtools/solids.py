"""Solid primitives and booleans on manifold3d, with every status checked.

Inputs are plain numpy arrays in metres; outputs are ``manifold3d.Manifold``.
Every function that makes or combines a solid passes its result through
:func:`checked`, so that a manifold3d error code can never be ignored.
Round shapes always take an explicit segment count: manifold3d's automatic
count is tuned for millimetre-sized models and would facet a metre-scale
radius of a few millimetres into a triangle.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from manifold3d import CrossSection, Error, JoinType, Manifold, Mesh64, OpType, triangulate

from geomtools.errors import GeometryError
from geomtools.profiles import as_polygon, is_counter_clockwise
from geomtools.tolerances import TOL

#: Facets round a full circle unless a caller asks otherwise.
DEFAULT_SEGMENTS = 48


def checked(solid: Manifold, what: str, allow_empty: bool = False) -> Manifold:
    """Return ``solid`` if manifold3d reports no error, else raise.

    Parameters
    ----------
    solid : Manifold
    what : str
        Names the operation in the error message ("union of frame tubes").
    allow_empty : bool
        An empty result is an error unless this is set.
    """
    status = solid.status()
    if status != Error.NoError:
        raise GeometryError(f"{what}: manifold3d reported {status.name}")
    if not allow_empty and solid.is_empty():
        raise GeometryError(f"{what}: the result is empty")
    return solid


def union(parts: Sequence[Manifold], what: str) -> Manifold:
    """Boolean union of ``parts`` (at least one)."""
    if len(parts) == 0:
        raise GeometryError(f"{what}: nothing to unite")
    return checked(Manifold.batch_boolean(list(parts), OpType.Add), what)


def difference(body: Manifold, tools: Sequence[Manifold] | Manifold, what: str) -> Manifold:
    """``body`` minus every solid in ``tools``."""
    if isinstance(tools, Manifold):
        tools = [tools]
    return checked(Manifold.batch_boolean([body, *tools], OpType.Subtract), what)


def _frame_from_z(direction: np.ndarray) -> np.ndarray:
    """A rotation matrix (3, 3) whose third column is the unit ``direction``."""
    w = direction / np.linalg.norm(direction)
    helper = np.array([1.0, 0.0, 0.0]) if abs(w[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    u = np.cross(helper, w)
    u /= np.linalg.norm(u)
    v = np.cross(w, u)
    return np.column_stack([u, v, w])


def placed(solid: Manifold, rotation: np.ndarray, offset: np.ndarray, what: str) -> Manifold:
    """Apply ``x -> rotation @ x + offset`` to a solid.

    Parameters
    ----------
    rotation : (3, 3) float
        Must be a proper rotation (determinant +1), so orientation is kept.
    offset : (3,) float, metres
    """
    rotation = np.asarray(rotation, float)
    offset = np.asarray(offset, float)
    if rotation.shape != (3, 3) or offset.shape != (3,):
        raise ValueError(f"rotation must be (3, 3) and offset (3,), got {rotation.shape} and {offset.shape}")
    if abs(np.linalg.det(rotation) - 1.0) > TOL.rotation_det:
        raise ValueError(f"rotation must have determinant +1, got {np.linalg.det(rotation):.6g}")
    matrix = np.ascontiguousarray(np.column_stack([rotation, offset]))
    return checked(solid.transform(matrix), what)


def rotation_z(angle_rad: float) -> np.ndarray:
    """Rotation (3, 3) about +z by ``angle_rad``."""
    c, s = np.cos(angle_rad), np.sin(angle_rad)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def rotation_about(axis, angle_rad: float) -> np.ndarray:
    """Rotation (3, 3) about the unit vector along ``axis`` (Rodrigues' formula)."""
    k = np.asarray(axis, float)
    k = k / np.linalg.norm(k)
    cross = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    return np.eye(3) + np.sin(angle_rad) * cross + (1 - np.cos(angle_rad)) * cross @ cross


#: A turn about an axis in no coordinate plane: applied to a sphere's mesh, it
#: leaves none of its vertices in a coordinate plane through the centre.
_GENERIC_TURN = rotation_about((0.31, 0.52, 0.79), 0.613)


def rotation_y(angle_rad: float) -> np.ndarray:
    """Rotation (3, 3) about +y by ``angle_rad``."""
    c, s = np.cos(angle_rad), np.sin(angle_rad)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def rod(start, end, radius_m: float, segments: int = DEFAULT_SEGMENTS, phase: float = 0.5) -> Manifold:
    """Round cylinder from ``start`` to ``end`` (both (3,) metres), flat ends.

    ``phase`` turns the facets about the axis, in facets (see below).
    """
    start = np.asarray(start, float)
    end = np.asarray(end, float)
    if start.shape != (3,) or end.shape != (3,):
        raise ValueError(f"start and end must be (3,) points, got {start.shape} and {end.shape}")
    axis = end - start
    length = float(np.linalg.norm(axis))
    if length <= TOL.length_m:
        raise GeometryError(f"rod of length {length:.3g} m between {start} and {end} is degenerate")
    if radius_m <= 0:
        raise GeometryError(f"rod radius must be positive, got {radius_m:g} m")
    body = checked(Manifold.cylinder(length, radius_m, radius_m, segments), "rod cylinder")
    # Turn the facets by a share of a facet so that no vertex of a rod lying
    # in a coordinate plane falls exactly into that plane: parts of one
    # assembly often share such planes, and coincident vertices make sliver
    # facets.
    turn = rotation_z(2 * np.pi * phase / segments)
    return placed(body, _frame_from_z(axis) @ turn, start, "rod placement")


def ball(centre, radius_m: float, segments: int = DEFAULT_SEGMENTS) -> Manifold:
    """Sphere at ``centre`` ((3,) metres)."""
    centre = np.asarray(centre, float)
    if centre.shape != (3,):
        raise ValueError(f"centre must be a (3,) point, got shape {centre.shape}")
    # A generic turn keeps the sphere's vertex rings out of the coordinate
    # planes through its centre (see `rod`).
    turn = _GENERIC_TURN
    return placed(checked(Manifold.sphere(radius_m, segments), "ball"), turn, centre, "ball placement")


#: A joint ball is this much larger than the rods it joins, and each rod stops
#: this share of its radius short of the joint centre.  With balls exactly
#: the rod radius and rods ending at the centre, ball and rod would be tangent
#: along a circle and neighbouring rod caps would share planes: booleans then
#: leave sliver facets.  These values keep every intersection transversal and
#: every rod cap inside its ball (sqrt(1 + 0.3^2) = 1.044 < 1.1).
JOINT_BALL_SCALE = 1.1
JOINT_INSET = 0.3


def rod_network(points, edges, radius_m: float, segments: int = DEFAULT_SEGMENTS,
                what: str = "rod network") -> Manifold:
    """Round rods along ``edges`` between ``points``, joined by balls.

    Parameters
    ----------
    points : (p, 3) float, metres
        Joint positions; each gets a ball of ``JOINT_BALL_SCALE * radius_m``.
    edges : (e, 2) int
        Pairs of point indices; each becomes a rod, inset ``JOINT_INSET * radius_m``
        at both ends.
    """
    pts = np.asarray(points, float)
    pairs = np.asarray(edges, int)
    if pts.ndim != 2 or pts.shape[1] != 3:
        raise ValueError(f"points must be (p, 3), got shape {pts.shape}")
    if pairs.ndim != 2 or pairs.shape[1] != 2 or len(pairs) == 0:
        raise ValueError(f"edges must be (e >= 1, 2), got shape {pairs.shape}")
    inset = JOINT_INSET * radius_m
    parts = []
    for i, j in pairs:
        a, b = pts[i], pts[j]
        length = float(np.linalg.norm(b - a))
        if length <= 2 * inset:
            raise GeometryError(f"{what}: rod from {a} to {b} ({length * 1e3:.3g} mm) is shorter than "
                                f"its joints ({2 * inset * 1e3:.3g} mm)")
        step = (b - a) / length * inset
        parts.append(rod(a + step, b - step, radius_m, segments))
    parts += [ball(p, JOINT_BALL_SCALE * radius_m, segments) for p in pts]
    return union(parts, what)


def swept_polyline(points, radius_m: float, closed: bool = False,
                   segments: int = DEFAULT_SEGMENTS) -> Manifold:
    """A round section swept along a polyline (rods joined by balls, see
    :func:`rod_network`).

    Parameters
    ----------
    points : (m, 3) float, metres
    closed : bool
        Join the last point back to the first.
    """
    pts = np.asarray(points, float)
    if pts.ndim != 2 or pts.shape[1] != 3 or len(pts) < 2:
        raise ValueError(f"points must be (m >= 2, 3), got shape {pts.shape}")
    idx = np.arange(len(pts))
    edges = np.column_stack([idx, np.roll(idx, -1)]) if closed else np.column_stack([idx[:-1], idx[1:]])
    return rod_network(pts, edges, radius_m, segments, "swept polyline")


def cross_section(polygon) -> CrossSection:
    """A manifold3d CrossSection of one simple polygon ((m, 2) metres)."""
    poly = as_polygon(polygon, "polygon")
    if not is_counter_clockwise(poly):
        poly = poly[::-1]
    section = CrossSection([np.ascontiguousarray(poly)])
    if section.is_empty():
        raise GeometryError(f"cross-section of a {len(poly)}-vertex polygon is empty")
    return section


def extrude(polygon, z0_m: float, z1_m: float) -> Manifold:
    """Prism over ``polygon`` ((m, 2) in the xy plane) from ``z0_m`` to ``z1_m``."""
    if z1_m <= z0_m:
        raise GeometryError(f"extrusion needs z1 > z0, got z0 = {z0_m:g} m, z1 = {z1_m:g} m")
    body = checked(Manifold.extrude(cross_section(polygon), z1_m - z0_m), "extrusion")
    return checked(body.translate((0.0, 0.0, z0_m)), "extrusion placement")


def extrude_along_x(section_yz, x0_m: float, x1_m: float) -> Manifold:
    """Prism of a cross-section drawn in the (y, z) plane, from ``x0_m`` to ``x1_m``."""
    if x1_m <= x0_m:
        raise GeometryError(f"extrusion needs x1 > x0, got x0 = {x0_m:g} m, x1 = {x1_m:g} m")
    body = checked(Manifold.extrude(cross_section(section_yz), x1_m - x0_m), "extrusion")
    # (u, v, w) of the extrusion -> (x, y, z) = (w, u, v): a cyclic, proper rotation.
    cyclic = np.array([[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    return placed(body, cyclic, np.array([x0_m, 0.0, 0.0]), "extrusion along x")


def offset_polygon(polygon, delta_m: float, round_segments: int = DEFAULT_SEGMENTS) -> np.ndarray:
    """Offset a simple polygon outward (``delta_m > 0``) or inward (``< 0``).

    Corners are mitred for an inward offset (the offset of a convex polygon is
    then the same polygon shrunk, vertex for vertex) and rounded outward.

    Returns
    -------
    (k, 2) float, metres, counter-clockwise
    """
    join = JoinType.Miter if delta_m < 0 else JoinType.Round
    result = cross_section(polygon).offset(delta_m, join, 10.0, round_segments)
    contours = result.to_polygons()
    if len(contours) != 1:
        raise GeometryError(
            f"offsetting a {len(as_polygon(polygon, 'polygon'))}-vertex polygon by {delta_m * 1e3:.3g} mm "
            f"gave {len(contours)} contours (the polygon is too small for that offset)")
    out = canonical_polygon(np.asarray(contours[0], float))
    return out if is_counter_clockwise(out) else out[::-1]


def canonical_polygon(polygon) -> np.ndarray:
    """The polygon as a CrossSection stores it.

    A CrossSection moves coordinates by a few nanometres onto its own grid,
    and does so idempotently.  Outlines that two solids must share exactly
    (a cavity's base and the plug that opens it) are passed through here once
    so that both solids see identical vertices.
    """
    contours = cross_section(polygon).to_polygons()
    if len(contours) != 1:
        raise GeometryError(f"polygon of {len(np.asarray(polygon))} vertices is not one simple contour")
    return np.asarray(contours[0], float)


def ring_solid(polygon, ring_scale, ring_height_m) -> Manifold:
    """A solid over a star-shaped polygon, closed by scaled copies of its outline.

    Ring ``i`` is the polygon scaled by ``ring_scale[i]`` about the origin and
    lifted to ``ring_height_m[i]``; consecutive rings are joined by bands of
    triangles, the bottom is the polygon itself at the first ring's height, and
    the top is a point (when the last scale is 0) or a flat cap.  This makes
    domes, cones, pyramids and frustums over any outline that is star-shaped
    about the origin.

    Parameters
    ----------
    polygon : (m, 2) float, metres
        Star-shaped about (0, 0).
    ring_scale : (k,) float
        Strictly decreasing from 1 (the base ring).
    ring_height_m : (k,) float
        Non-decreasing heights, the first one the base height.
    """
    poly = as_polygon(polygon, "polygon")
    if not is_counter_clockwise(poly):
        poly = poly[::-1]
    s = np.asarray(ring_scale, float)
    z = np.asarray(ring_height_m, float)
    if s.ndim != 1 or s.shape != z.shape or len(s) < 2:
        raise ValueError(f"ring_scale and ring_height_m must be equal (k >= 2,) arrays, got {s.shape}, {z.shape}")
    if abs(s[0] - 1.0) > TOL.scale_rel or np.any(np.diff(s) >= 0) or s[-1] < 0:
        raise ValueError(f"ring_scale must decrease strictly from 1 to >= 0, got {s}")
    if np.any(np.diff(z) < 0) or z[-1] <= z[0]:
        raise ValueError(f"ring_height_m must not decrease and must rise overall, got {z}")
    angles = np.arctan2(poly[:, 1], poly[:, 0])
    turning = np.diff(np.unwrap(np.append(angles, angles[0])))
    if np.any(turning <= 0) or abs(turning.sum() - 2 * np.pi) > TOL.turning_rad:
        raise GeometryError("ring_solid needs a polygon star-shaped about the origin")
    apex = s[-1] == 0.0
    rings = s[:-1] if apex else s
    m, k = len(poly), len(rings)
    verts = [np.column_stack([poly * si, np.full(m, zi)]) for si, zi in zip(rings, z)]
    centre_bottom = k * m
    tip = k * m + 1
    verts.append(np.array([[0.0, 0.0, z[0]], [0.0, 0.0, z[-1]]]))
    j = np.arange(m)
    jn = (j + 1) % m
    tris = [np.column_stack([np.full(m, centre_bottom), jn, j])]
    for i in range(k - 1):
        lo, hi = i * m, (i + 1) * m
        tris.append(np.column_stack([lo + j, lo + jn, hi + jn]))
        tris.append(np.column_stack([lo + j, hi + jn, hi + j]))
    last = (k - 1) * m
    tris.append(np.column_stack([last + j, last + jn, np.full(m, tip)]))
    vert_array = np.ascontiguousarray(np.vstack(verts), dtype=np.float64)
    tri_array = np.ascontiguousarray(np.vstack(tris), dtype=np.uint64)
    return checked(Manifold(Mesh64(vert_properties=vert_array, tri_verts=tri_array)), "ring solid")


def from_arrays(vertices, faces, what: str) -> Manifold:
    """A Manifold from a closed triangle mesh ((v, 3) metres, (f, 3) indices)."""
    vert_array = np.ascontiguousarray(np.asarray(vertices, float))
    tri_array = np.ascontiguousarray(np.asarray(faces, dtype=np.uint64))
    return checked(Manifold(Mesh64(vert_properties=vert_array, tri_verts=tri_array)), what)


def to_arrays(solid: Manifold) -> tuple[np.ndarray, np.ndarray]:
    """Vertices (v, 3) metres and triangles (f, 3) of a solid."""
    mesh = solid.to_mesh64()
    return np.asarray(mesh.vert_properties)[:, :3].copy(), np.asarray(mesh.tri_verts).astype(np.int64)


def _nested(inner: CrossSection, outer: CrossSection, gap_m: float) -> bool:
    """True when ``inner`` grown by ``gap_m`` still lies inside ``outer``."""
    grown = inner.offset(gap_m, JoinType.Round, 2.0, 8)
    return (grown - outer).is_empty()


def _without_close_vertices(polygon: np.ndarray, merge_m: float) -> np.ndarray:
    """``polygon`` (m, 2) without each vertex within ``merge_m`` of the one before it."""
    step = np.hypot(*(polygon - np.roll(polygon, 1, axis=0)).T)
    kept = polygon[step > merge_m]
    return kept if len(kept) >= 3 else polygon


def stepped_prism(sections: Sequence[CrossSection], z_levels, what: str, gap_m: float = 1e-6,
                  merge_m: float = 1e-7) -> Manifold | None:
    """Prisms of ``sections[i]`` from ``z_levels[i]`` to ``z_levels[i + 1]``, stacked as one solid.

    The same solid as the union of the prisms, built as one mesh without a
    boolean: side walls of each prism, the bottom and top caps, and at every
    level between two prisms the ring between their outlines.  That needs
    each section strictly inside its neighbour or strictly around it (by
    more than ``gap_m``, m); when two neighbours are not so nested, None.
    A vertex within ``merge_m`` (m) of the one before it on its outline is
    dropped, so that no two vertices become one when the mesh is stored in
    single precision (a boolean merges them as it cuts).

    Parameters
    ----------
    sections : sequence of CrossSection, metres
    z_levels : (len(sections) + 1,) float, metres, strictly increasing
    """
    z = np.asarray(z_levels, float)
    if z.shape != (len(sections) + 1,) or len(sections) == 0 or np.any(np.diff(z) <= 0.0):
        raise ValueError(f"z_levels must be {len(sections) + 1} strictly increasing heights, got {z}")
    loops = []
    for section in sections:
        polygons = [_without_close_vertices(np.asarray(p, float), merge_m)
                    for p in section.to_polygons()]
        if not polygons:
            raise GeometryError(f"{what}: a section is empty")
        loops.append(polygons)
    growing = []
    for lower, upper in zip(sections[:-1], sections[1:]):
        if _nested(lower, upper, gap_m):
            growing.append(True)
        elif _nested(upper, lower, gap_m):
            growing.append(False)
        else:
            return None
    verts, tris = [], []
    count = 0

    def add_loop_pair(polygons, z0, z1):
        """Wall vertices of one prism: (bottom ids, top ids) per polygon; adds the walls."""
        nonlocal count
        ids = []
        for poly in polygons:
            m = len(poly)
            verts.append(np.column_stack([poly, np.full(m, z0)]))
            verts.append(np.column_stack([poly, np.full(m, z1)]))
            lo = count + np.arange(m)
            hi = lo + m
            # Polygons wind counter-clockwise round material: the walls face away from it.
            tris.append(np.column_stack([lo, np.roll(lo, -1), np.roll(hi, -1)]))
            tris.append(np.column_stack([lo, np.roll(hi, -1), hi]))
            count += 2 * m
            ids.append((lo, hi))
        return ids

    def add_face(polygons, ids, up: bool):
        """A flat face over ``polygons`` on the vertex ids ``ids``, facing +z when ``up``."""
        faces = np.asarray(triangulate([np.ascontiguousarray(p) for p in polygons]), np.int64)
        index = np.concatenate(ids)
        faces = index[faces]
        tris.append(faces if up else faces[:, ::-1])

    walls = [add_loop_pair(loops[i], z[i], z[i + 1]) for i in range(len(sections))]
    add_face(loops[0], [lo for lo, _ in walls[0]], up=False)
    add_face(loops[-1], [hi for _, hi in walls[-1]], up=True)
    for i, grows in enumerate(growing):
        below = [hi for _, hi in walls[i]]
        above = [lo for lo, _ in walls[i + 1]]
        if grows:
            # The ring of the section above round the one below faces down.
            polygons = loops[i + 1] + [p[::-1] for p in loops[i]]
            ids = above + [ids_[::-1] for ids_ in below]
            add_face(polygons, ids, up=False)
        else:
            polygons = loops[i] + [p[::-1] for p in loops[i + 1]]
            ids = below + [ids_[::-1] for ids_ in above]
            add_face(polygons, ids, up=True)
    return from_arrays(np.vstack(verts), np.vstack(tris), what)


def without_slivers(solid: Manifold, what: str, length_m: float = 1e-8) -> Manifold:
    """``solid`` with every edge shorter than ``length_m`` (m) collapsed.

    A boolean cutting along a coincident wall can leave edges of picometres,
    whose ends become one vertex when the mesh is stored in single
    precision (and the stored mesh is then not watertight); only a solid
    that has such an edge is simplified, to ``length_m``.
    """
    vertices, faces = to_arrays(solid)
    if not len(faces):
        return solid
    corners = vertices[faces]
    shortest = min(float(np.min(np.linalg.norm(corners[:, k] - corners[:, (k + 1) % 3], axis=1)))
                   for k in range(3))
    if shortest >= length_m:
        return solid
    return checked(solid.simplify(length_m), what)
