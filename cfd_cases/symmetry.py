"""Mirror planes of a body through the flow axis, for a half or quarter tunnel.

The flow runs along +z.  A body that is its own mirror image in a plane
holding the flow axis gives a flow with the same symmetry in the mean, so the
tunnel may be cut there and the cut closed with a symmetry patch: half the
cells per plane, a quarter for two planes at right angles.  A mirror plane
passes through the body's centroid; its normal is tried along the principal
axes of the body's outline and along and between the directions of its
outermost points (the ends of ribs), which holds every plane of a body with
a finite number of them.  The body is then turned about the flow axis so the
plane is ``x = c_x`` (and the second ``y = c_y``): uniform flow does not see
the turn (the orientation test checks it).  What is lost
is the flow's freedom to break the symmetry (an asymmetric wake), which is
why the choice is offered and measured (docs/cfd-validation.md), not assumed.

A plane counts when the mirror image of every vertex lies on the body's
surface, and every vertex on the mirrored surface, within :data:`MIRROR_TOL`
of the body's size: the triangulation need not mirror (a boolean's triangles
seldom do), only the surface it describes.  Both ways round, so a bump on one
side only is caught whichever side carries its vertices.

The same planes are found on a body in memory and on the body read back from
its STL, whose coordinates are float32: the search for candidate directions
treats distances under :data:`ROUNDING_TOL` of the body's size as none (an
outline point that close to the edge of a degree bin, two directions whose
outline signatures differ by less), breaks the ties that leaves towards the
x and y axes, and tries the plane at right angles to every plane it finds.
A body with many planes (a cup of 64 segments has 64) once kept whichever six
directions rounding ranked first: the cup read from its STL got no pair at
right angles and a half tunnel where the body in memory got a quarter.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import trimesh
from scipy.optimize import minimize_scalar
from scipy.spatial import cKDTree

__all__ = ["MIRROR_TOL", "ROUNDING_TOL", "SYMMETRY_SETTINGS", "Symmetry", "mirror_planes", "symmetry_of", "turned"]

#: Largest distance, relative to the body's diagonal, of a mirrored vertex
#: from the surface: 1e-3 of a 6 cm body is 60 um, room for the chords of two
#: triangulations of one curved surface (tens of um on the rig's domes) and
#: under a tenth of the finest body cell of any preset.
MIRROR_TOL = 1e-3
#: Distance, relative to the body's diagonal, under which the candidate search
#: takes two outline radii, or a point and a bin edge, as the same.  A float32
#: STL rounds each coordinate to 2**-24 (6e-8) of its magnitude, 6e-8 of the
#: diagonal for a body drawn about its origin and still under 1e-5 for one
#: drawn 100 of its sizes away; 1e-5 of a 6 cm body is 0.6 um, a hundredth of
#: :data:`MIRROR_TOL` and 60 times under the signature of the nearest
#: direction that is no plane on the catalogue's 12 cm cup (35 um, between
#: two of its 64 planes).
ROUNDING_TOL = 1e-5
#: Values of the ``symmetry`` setting: ``auto`` cuts the tunnel at every
#: mirror plane found, ``off`` never cuts it.
SYMMETRY_SETTINGS = ("off", "auto")
#: Triangles measured first for each point: those of its nearest centroids.
_NEAREST = 8
#: The axes a mirror plane may be normal to (across the flow).
AXES = ("x", "y")


@dataclass(frozen=True)
class Symmetry:
    """The planes a case's tunnel is cut at.

    Attributes
    ----------
    planes : tuple of str
        ``"x"`` for the plane ``x = centre_m[0]``, ``"y"`` likewise (after the
        turn); empty for the whole tunnel.
    centre_m : tuple of 2 float
        Where the planes cross (x and y of the body's centroid).
    normal_deg : float
        Angle from x of the first plane's normal before the turn: the body is
        turned by ``-normal_deg`` about the flow axis through ``centre_m``.
    """

    planes: tuple[str, ...]
    centre_m: tuple[float, float]
    normal_deg: float = 0.0

    @property
    def factor(self) -> int:
        """How many copies of the computed part make the whole body: 1, 2 or 4."""
        return 2 ** len(self.planes)

    def to_record(self) -> dict:
        return {"planes": list(self.planes), "centre_m": list(self.centre_m), "factor": self.factor,
                "body_turned_deg": -self.normal_deg if self.planes else 0.0}


def point_triangle_distance(points: np.ndarray, a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
    """Distance of each point to its triangle ``(a, b, c)`` (arrays of shape (n, 3)).

    The closest point is found by the region of the triangle's plane the
    point projects into (a vertex, an edge or the face), from the signs of
    the barycentric-like dot products.
    """
    ab, ac, ap = b - a, c - a, points - a
    d1, d2 = np.einsum("ij,ij->i", ab, ap), np.einsum("ij,ij->i", ac, ap)
    bp = points - b
    d3, d4 = np.einsum("ij,ij->i", ab, bp), np.einsum("ij,ij->i", ac, bp)
    cp = points - c
    d5, d6 = np.einsum("ij,ij->i", ab, cp), np.einsum("ij,ij->i", ac, cp)
    va, vb, vc = d3 * d6 - d5 * d4, d5 * d2 - d1 * d6, d1 * d4 - d3 * d2
    with np.errstate(divide="ignore", invalid="ignore"):
        denom = va + vb + vc
        v_face, w_face = vb / denom, vc / denom
        closest = a + v_face[:, None] * ab + w_face[:, None] * ac
        # Edges: ab, ac and bc, each where the point lies outside it between its ends.
        on_ab = (vc <= 0) & (d1 >= 0) & (d3 <= 0)
        closest = np.where(on_ab[:, None], a + (d1 / (d1 - d3))[:, None] * ab, closest)
        on_ac = (vb <= 0) & (d2 >= 0) & (d6 <= 0)
        closest = np.where(on_ac[:, None], a + (d2 / (d2 - d6))[:, None] * ac, closest)
        on_bc = (va <= 0) & ((d4 - d3) >= 0) & ((d5 - d6) >= 0)
        t_bc = (d4 - d3) / ((d4 - d3) + (d5 - d6))
        closest = np.where(on_bc[:, None], b + t_bc[:, None] * (c - b), closest)
    # Vertices last: they win where the point is beyond both edges meeting there.
    closest = np.where(((d1 <= 0) & (d2 <= 0))[:, None], a, closest)
    closest = np.where(((d3 >= 0) & (d4 <= d3))[:, None], b, closest)
    closest = np.where(((d6 >= 0) & (d5 <= d6))[:, None], c, closest)
    return np.linalg.norm(points - closest, axis=1)


def _off_surface(points: np.ndarray, vertices: np.ndarray, faces: np.ndarray, tol: float) -> float:
    """Largest distance of ``points`` from the surface, exact up to ``tol``
    (a value above ``tol`` says only that some point is farther than ``tol``).

    Each point is measured against the triangles of its :data:`_NEAREST`
    nearest centroids first; a point still farther than ``tol`` is measured
    against every triangle whose bounding sphere comes within ``tol`` of it.
    """
    corners = vertices[faces]
    centres = corners.mean(axis=1)
    radii = np.linalg.norm(corners - centres[:, None, :], axis=2).max(axis=1)
    tree = cKDTree(centres)
    k = min(_NEAREST, len(faces))
    _, nearest = tree.query(points, k=k)
    nearest = nearest.reshape(len(points), k)
    tri = corners[nearest.ravel()]
    many = np.repeat(points, k, axis=0)
    distance = point_triangle_distance(many, tri[:, 0], tri[:, 1], tri[:, 2]).reshape(len(points), k).min(axis=1)
    worst = 0.0
    reach = float(radii.max()) + tol
    for index in np.flatnonzero(distance > tol):
        point = points[index]
        near = np.asarray(tree.query_ball_point(point, reach), dtype=int)
        near = near[np.linalg.norm(centres[near] - point, axis=1) <= radii[near] + tol] if len(near) else near
        if not len(near):
            return float("inf")
        tri = corners[near]
        exact = point_triangle_distance(np.repeat(point[None, :], len(near), axis=0),
                                        tri[:, 0], tri[:, 1], tri[:, 2]).min()
        worst = max(worst, float(exact))
        if worst > tol:
            return worst
    return max(worst, float(distance[distance <= tol].max(initial=0.0)))


def _mirror(points: np.ndarray, centre: np.ndarray, angle: float) -> np.ndarray:
    """``points`` mirrored in the plane through ``centre`` holding z whose normal is at ``angle`` from x."""
    normal = np.array([np.cos(angle), np.sin(angle), 0.0])
    offset = (points - centre) @ normal
    return points - 2.0 * offset[:, None] * normal


class _NearestVertex:
    """Distance of each of a moving set of points to its nearest vertex, the
    same, to the bit, as ``cKDTree(vertices).query(points)[0]``.

    Where a point stood when it was last looked up, the tree gave its
    :attr:`KEPT` nearest vertices; the farthest of them was at ``d_far``,
    and every other vertex farther.  Moved by ``m`` since, the point is
    still farther than ``d_far - m`` from every vertex not kept, so when
    the nearest of the kept ones is nearer than that, it is the nearest of
    all: its distance is computed as the tree computes it (the root of the
    squares summed x, y, z), and only the other points are looked up again.
    """

    #: Vertices kept per point.
    KEPT = 2
    #: Relative margin of the test, far above the rounding of its lengths.
    MARGIN = 1e-9

    def __init__(self, tree: cKDTree, count: int):
        self.tree = tree
        self.vertices = tree.data
        self.kept = min(self.KEPT, len(self.vertices))
        self.at = np.full((count, 3), np.inf)  # nowhere yet: every point is looked up first
        self.near = np.zeros((count, self.kept), dtype=int)
        self.far = np.zeros(count)

    def __call__(self, points: np.ndarray) -> np.ndarray:
        step = points - self.at
        moved = np.sqrt(step[:, 0] * step[:, 0] + step[:, 1] * step[:, 1] + step[:, 2] * step[:, 2])
        gap = points[:, None, :] - self.vertices[self.near]
        kept = np.sqrt(gap[..., 0] * gap[..., 0] + gap[..., 1] * gap[..., 1] + gap[..., 2] * gap[..., 2])
        distance = kept.min(axis=1)
        # Fewer vertices than kept: none is left out, nothing can be nearer.
        bound = self.far if self.kept == self.KEPT else np.inf
        again = ~(distance + moved < bound * (1.0 - self.MARGIN))
        if again.any():
            found, index = self.tree.query(points[again], k=self.kept)
            found, index = found.reshape(-1, self.kept), index.reshape(-1, self.kept)
            distance[again], self.far[again], self.near[again] = found[:, 0], found[:, -1], index
            self.at[again] = points[again]
        return distance


def _candidate_angles(vertices: np.ndarray, centre: np.ndarray, same: float, keep: int = 6) -> list[float]:
    """Normal directions (radians, 0 to pi) most likely to be mirror planes' normals.

    The body's outline as seen along the flow is summed up by the largest
    radius in each degree of direction round the centroid; a mirror plane
    makes that signature even about the plane's direction.  The ``keep``
    directions where it is most nearly even are then set exactly, each by
    the turn that best maps the vertices onto vertices.

    ``same`` (metres) is the distance taken as none: a point within it of a
    bin's edge counts in both bins (a point built on a whole degree is
    binned alike whichever way rounding moves it), a point within about
    100 of it of the axis is left out (rounding turns it by more than half a
    bin), signatures within it of even are ties, broken towards the x and y
    axes, and a fitted turn within it of the bin's direction (at the body's
    outermost point) is that direction.
    """
    xy = vertices[:, :2] - centre[:2]
    radius = np.linalg.norm(xy, axis=1)
    # The angle ``same`` turns each point by; a point it turns by more than
    # half a bin (one near the axis) has no direction and is left out.
    room = np.degrees(same / np.maximum(radius, same))
    directed = room <= 0.5
    xy, radius, room = xy[directed], radius[directed], room[directed]
    degrees = np.degrees(np.arctan2(xy[:, 1], xy[:, 0]))
    signature = np.full(360, -np.inf)
    # A point within ``same`` of a bin edge counts in both bins: mirrored, an
    # edge is an edge again, so the signature of a mirror-image body is even.
    for shift in (-room, room):
        np.maximum.at(signature, np.mod(np.floor(degrees + shift).astype(int), 360), radius)
    signature[np.isinf(signature)] = np.nan
    scores = []
    for twice in range(360):  # plane direction at twice / 2 degrees
        mirrored = np.mod(twice - 1 - np.arange(360), 360)  # bin i mirrors onto bin (2a - 1 - i)
        diff = np.abs(signature - signature[mirrored])
        scores.append(np.nanmean(diff) if np.isfinite(diff).any() else np.inf)
    scores = np.where(np.asarray(scores) <= same, 0.0, scores)
    halves = np.arange(360) / 2.0
    off_axes = np.abs(((halves + 45.0) % 90.0) - 45.0)  # degrees from the nearest of x and y
    order = np.lexsort((off_axes, scores))[:keep]
    tree = cKDTree(vertices)
    reach = float(radius.max()) or 1.0
    angles = []
    for twice in order:
        direction = np.radians(twice / 2.0)
        normal = direction + np.pi / 2
        nearest = _NearestVertex(tree, len(vertices))
        fit = minimize_scalar(lambda a: float(np.mean(nearest(_mirror(vertices, centre, a)))),
                              bounds=(normal - 0.02, normal + 0.02), method="bounded", options={"xatol": 1e-7})
        # A turn of d moves the outermost point's image by 2 reach d.
        angle = normal if 2.0 * reach * abs(float(fit.x) - normal) <= same else float(fit.x)
        angles.append(float(np.mod(angle, np.pi)))
    return angles


def _is_plane(vertices: np.ndarray, faces: np.ndarray, centre: np.ndarray, angle: float, limit: float) -> bool:
    """Whether the plane through ``centre`` with its normal at ``angle`` mirrors
    the surface onto itself within ``limit`` (metres), both ways round."""
    mirrored = _mirror(vertices, centre, angle)
    return (_off_surface(mirrored, vertices, faces, limit) <= limit
            and _off_surface(vertices, mirrored, faces, limit) <= limit)


def _apart(a: float, b: float) -> float:
    """Angle between two normals (radians, 0 to pi/2)."""
    d = abs(a - b) % np.pi
    return min(d, np.pi - d)


def mirror_planes(mesh_m: trimesh.Trimesh, tol: float = MIRROR_TOL,
                  rounding: float = ROUNDING_TOL) -> tuple[list[float], np.ndarray]:
    """Normal angles (radians from x, 0 to pi) of the body's mirror planes
    holding the flow axis through its centroid, and that centroid (metres).

    ``tol`` bounds a mirrored vertex's distance from the surface and
    ``rounding`` the distances the candidate search takes as none, both as
    fractions of the body's diagonal (:data:`MIRROR_TOL`, :data:`ROUNDING_TOL`).
    The plane at right angles to each plane found is tried too.
    """
    vertices = np.asarray(mesh_m.vertices, dtype=float)
    faces = np.asarray(mesh_m.faces, dtype=int)
    bounds = np.asarray(mesh_m.bounds, dtype=float)
    size = float(np.linalg.norm(bounds[1] - bounds[0]))
    centre = np.asarray(mesh_m.center_mass, dtype=float)
    limit = tol * size
    found: list[float] = []
    tried: list[float] = []
    candidates = _candidate_angles(vertices, centre, rounding * size)
    while candidates:
        angle = candidates.pop(0)
        if any(_apart(angle, a) < 1e-3 for a in tried):
            continue
        tried.append(angle)
        if _is_plane(vertices, faces, centre, angle, limit):
            found.append(angle)
            candidates.append(float(np.mod(angle + np.pi / 2, np.pi)))
    return sorted(found), centre


def symmetry_of(mesh_m: trimesh.Trimesh, setting: str) -> Symmetry:
    """The cut of the tunnel that ``setting`` (:data:`SYMMETRY_SETTINGS`) asks for on this body.

    ``auto`` takes two planes at right angles where the body has them, else one.
    """
    if setting == "off":
        return Symmetry((), (0.0, 0.0), 0.0)
    angles, centre = mirror_planes(mesh_m)
    xy = (float(centre[0]), float(centre[1]))
    if not angles:
        return Symmetry((), xy, 0.0)

    def turn(a: float) -> float:
        """The normal's angle as the smallest turn, -90 to 90 degrees."""
        degrees = float(np.degrees(a))
        return degrees - 180.0 if degrees > 90.0 else degrees

    pairs = [(a, b) for a in angles for b in angles if abs(abs(a - b) - np.pi / 2) < 1e-3]
    if pairs:
        first = min((a for a, _ in pairs), key=lambda a: abs(turn(a)))
        return Symmetry(("x", "y"), xy, turn(first))
    first = min(angles, key=lambda a: abs(turn(a)))
    return Symmetry(("x",), xy, turn(first))


def turned(mesh_m: trimesh.Trimesh, symmetry: Symmetry) -> trimesh.Trimesh:
    """The body turned about the flow axis through the symmetry's centre so its
    first plane's normal lies along x (the body itself for no turn)."""
    if not symmetry.planes or symmetry.normal_deg == 0.0:
        return mesh_m
    centre = np.array([*symmetry.centre_m, 0.0])
    rotation = trimesh.transformations.rotation_matrix(-np.radians(symmetry.normal_deg), [0, 0, 1], centre)
    return mesh_m.copy().apply_transform(rotation)
