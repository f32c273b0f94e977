"""Laying a part flat for printing.

A rigid part can only rest on a flat bed on a plane of its convex hull, so
the candidates are the hull's planar facets (coplanar hull faces grouped),
each with its *support area* (the hull facet's area: the polygon the part
stands on) and its *contact area* (the area of the part's own faces lying in
that plane: what actually touches the bed and holds the first layer).  The
contact area never exceeds the support area, since the faces in a hull
plane lie inside the hull's facet there.

Rule (:func:`flat_orientation`):

1. If the largest contact area is at least :data:`MIN_FLAT_SHARE` of the
   largest support area, the part has a real flat face: the plane of largest
   contact area goes down (``rule = "flat-face"``).  This is "the largest
   planar face region face down", counting coplanar regions together even
   where they are not adjacent (two feet of one part), but only regions that
   can touch the bed.
2. Otherwise the part is made of round shapes (rods, domes) that touch the
   bed along lines or points: it goes down on its widest footprint, the hull
   plane of largest support area (``rule = "footprint"``), which lays a tail
   or a frame of rods flat in its own plane.

Ties (equal areas within ``ORIENT_TOL.area_tie_rel``) go to the plane whose normal
is closest to -z (the least turn: a part already flat stays as it is), then
to the lexicographically smallest normal, so the result is deterministic.

The part is then turned about z so that the smallest rectangle round its
footprint is axis-aligned with its long side along x (the long side of both
shipped beds), lifted to ``z = 0`` and centred on the bed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import trimesh
from scipy.spatial import ConvexHull, QhullError

from geomtools.errors import GeometryError

__all__ = ["MIN_FLAT_SHARE", "ORIENT_TOL", "OrientTolerances", "Placement", "flat_orientation", "orient_flat",
           "place_on_bed"]

#: A flat face counts (rule 1) when its contact area is at least this share of
#: the largest hull facet.
MIN_FLAT_SHARE = 0.05


@dataclass(frozen=True)
class OrientTolerances:
    """Every tolerance of laying a part flat (SI: metres, radians)."""

    #: Areas within this relative difference are a tie (module notes).
    area_tie_rel: float = 1e-6
    #: A face lies in a hull plane when its normal is within this angle of
    #: the plane's (hull triangles are grouped into planes by the same angle)...
    plane_angle_rad: float = math.radians(0.1)
    #: ... and its vertices within this distance of it, m.
    plane_distance_m: float = 1e-6
    #: A normal this close to +-z (the sine of its angle to -z) needs no
    #: rotation axis: it is already down, or half a turn from it.
    parallel_sin: float = 1e-12
    #: Normals compared for a tie are rounded to this many decimals, so that
    #: float noise does not decide between equal planes.
    normal_decimals: int = 9
    #: Footprint edge directions, rad, are grouped rounded to this many decimals.
    angle_decimals: int = 12
    #: Footprint rectangles within this relative difference of area (or of
    #: side) are equal, and the smaller turn wins.
    footprint_rel: float = 1e-9
    #: A turn this far beyond a quarter turn, rad, is brought back by half a turn.
    turn_rad: float = 1e-12
    #: A matrix is a proper rotation when its determinant is 1 within this.
    rotation_det: float = 1e-9


ORIENT_TOL = OrientTolerances()

#: Hull facets examined for contact, largest first (the search stops earlier
#: once no smaller facet can beat the best contact found).
MAX_CANDIDATES = 400


@dataclass(frozen=True, eq=False)
class Placement:
    """A part as it lies on the bed.

    Attributes
    ----------
    mesh : trimesh.Trimesh
        Vertices in metres, lowest point at z = 0.
    rotation : (3, 3) float
        Proper rotation from the input frame: ``x_bed = rotation @ x + translation``.
    translation : (3,) float, m
    rule : {"flat-face", "footprint"}
        Which rule chose the plane (module notes).
    down_normal : (3,) float
        Outward normal, in the input frame, of the plane put on the bed.
    contact_area_m2, support_area_m2 : float, m^2
        Of the plane put on the bed.
    """

    mesh: trimesh.Trimesh
    rotation: np.ndarray
    translation: np.ndarray
    rule: str
    down_normal: np.ndarray
    contact_area_m2: float
    support_area_m2: float

    def to_record(self) -> dict:
        return {"rule": self.rule, "rotation": self.rotation.tolist(),
                "translation_m": self.translation.tolist(), "down_normal": self.down_normal.tolist(),
                "contact_area_m2": self.contact_area_m2, "support_area_m2": self.support_area_m2}


def _hull_planes(points: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Planar facets of the convex hull of ``points`` ((n, 3) m).

    A convex hull has one supporting plane per outward normal, so hull
    triangles are grouped by normal alone (within ``ORIENT_TOL.plane_angle_rad``),
    largest first.

    Returns
    -------
    normals : (k, 3) float
        Unit outward normals.
    offsets : (k,) float, m
        ``max(points @ normal)``: the plane is ``x . normal = offset``.
    areas : (k,) float, m^2
        Area of the hull facet in each plane.
    """
    try:
        hull = ConvexHull(points)
    except (QhullError, ValueError) as exc:
        raise GeometryError(f"cannot lay the part flat: its points span no volume ({exc})") from None
    # Qhull's equations hold the unit outward normal of each hull triangle.
    normals = hull.equations[:, :3]
    triangles = points[hull.simplices]
    areas = 0.5 * np.linalg.norm(np.cross(triangles[:, 1] - triangles[:, 0],
                                          triangles[:, 2] - triangles[:, 0]), axis=1)
    cos_tol = math.cos(ORIENT_TOL.plane_angle_rad)
    reps = np.zeros_like(normals)       # each group's first (largest) normal
    sums = np.zeros_like(normals)       # area-weighted normal sum per group
    weights = np.zeros(len(normals))    # area per group
    count = 0
    for i in np.argsort(-areas, kind="stable"):
        if count:
            dots = reps[:count] @ normals[i]
            j = int(np.argmax(dots))
            if dots[j] >= cos_tol:
                sums[j] += normals[i] * areas[i]
                weights[j] += areas[i]
                continue
        reps[count] = normals[i]
        sums[count] = normals[i] * areas[i]
        weights[count] = areas[i]
        count += 1
    normal = sums[:count] / np.linalg.norm(sums[:count], axis=1)[:, None]
    offset = (points @ normal.T).max(axis=0)
    return normal, offset, weights[:count]


def _contact_area(mesh: trimesh.Trimesh, normal: np.ndarray, offset: float) -> float:
    """Area of the mesh faces lying in the plane ``x . normal = offset``."""
    parallel = mesh.face_normals @ normal >= math.cos(ORIENT_TOL.plane_angle_rad)
    if not parallel.any():
        return 0.0
    heights = mesh.vertices[mesh.faces[parallel]] @ normal
    on_plane = (heights >= offset - ORIENT_TOL.plane_distance_m).all(axis=1)
    return float(mesh.area_faces[parallel][on_plane].sum())


def _rotation_to_minus_z(normal: np.ndarray) -> np.ndarray:
    """The smallest proper rotation (3, 3) taking the unit ``normal`` to -z."""
    target = np.array([0.0, 0.0, -1.0])
    axis = np.cross(normal, target)
    s = float(np.linalg.norm(axis))
    c = float(normal @ target)
    if s < ORIENT_TOL.parallel_sin:
        if c > 0:
            return np.eye(3)
        return np.diag([1.0, -1.0, -1.0])   # half a turn about x
    k = axis / s
    cross = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    return np.eye(3) + s * cross + (1.0 - c) * cross @ cross


def _beats(area_a: float, normal_a: np.ndarray, best: tuple | None) -> bool:
    """Whether a plane of ``area_a`` and outward ``normal_a`` beats ``best``
    (``(area, normal, index)`` or None) under the tie rules of the module notes."""
    if best is None:
        return True
    area_b, normal_b, _ = best
    if abs(area_a - area_b) > ORIENT_TOL.area_tie_rel * max(area_a, area_b):
        return area_a > area_b
    # A tie: closer to -z first, then the lexicographically smaller normal.
    decimals = ORIENT_TOL.normal_decimals
    za, zb = round(float(normal_a[2]), decimals), round(float(normal_b[2]), decimals)
    if za != zb:
        return za < zb
    return tuple(np.round(normal_a, decimals)) < tuple(np.round(normal_b, decimals))


def flat_orientation(mesh: trimesh.Trimesh) -> tuple[np.ndarray, str, np.ndarray, float, float]:
    """The rotation that lays ``mesh`` flat (module notes give the rule).

    Parameters
    ----------
    mesh : trimesh.Trimesh
        Metres.

    Returns
    -------
    rotation : (3, 3) float
        Takes the chosen plane's outward normal to -z (no turn about z yet).
    rule : {"flat-face", "footprint"}
    normal : (3,) float
        The chosen plane's outward normal, in the mesh's frame.
    contact_area_m2, support_area_m2 : float, m^2
    """
    points = np.asarray(mesh.vertices, float)
    normals, offsets, support = _hull_planes(points)
    by_support = np.argsort(-support, kind="stable")
    flattest = None     # (contact area, normal, index) of the best flat face so far
    for index in by_support[:MAX_CANDIDATES]:
        # Contact never exceeds support: no smaller facet can win any more.
        if flattest is not None and support[index] < flattest[0] * (1 - ORIENT_TOL.area_tie_rel):
            break
        contact = _contact_area(mesh, normals[index], offsets[index])
        if contact > 0 and _beats(contact, normals[index], flattest):
            flattest = (contact, normals[index], index)
    widest = None       # (support area, normal, index) of the widest footprint
    for index in by_support:
        if widest is not None and support[index] < widest[0] * (1 - ORIENT_TOL.area_tie_rel):
            break
        if _beats(support[index], normals[index], widest):
            widest = (support[index], normals[index], index)
    if flattest is not None and flattest[0] >= MIN_FLAT_SHARE * widest[0]:
        contact, normal, index = flattest
        rule = "flat-face"
    else:
        _, normal, index = widest
        contact = _contact_area(mesh, normal, offsets[index])
        rule = "footprint"
    return _rotation_to_minus_z(normal), rule, normal, float(contact), float(support[index])


def _footprint_turn(points_xy: np.ndarray) -> float:
    """Turn about z (rad, in (-pi/2, pi/2]) that makes the smallest rectangle
    round the points axis-aligned, its long side along x."""
    try:
        hull = ConvexHull(points_xy)
        ring = points_xy[hull.vertices]
    except (QhullError, ValueError):  # a footprint with no area: keep the part as it is
        return 0.0
    edges = np.roll(ring, -1, axis=0) - ring
    angles = np.mod(np.arctan2(edges[:, 1], edges[:, 0]), math.pi / 2)
    best = None
    rel = ORIENT_TOL.footprint_rel
    for angle in np.unique(np.round(angles, ORIENT_TOL.angle_decimals)):
        c, s = math.cos(-angle), math.sin(-angle)
        turned = ring @ np.array([[c, s], [-s, c]])
        size = turned.max(axis=0) - turned.min(axis=0)
        area = float(size[0] * size[1])
        # Smallest area; ties to the smallest turn.
        turn = -angle if angle <= math.pi / 4 else math.pi / 2 - angle
        if best is None or area < best[0] * (1 - rel) or (area <= best[0] * (1 + rel) and abs(turn) < abs(best[1])):
            best = (area, turn, size)
    _, turn, _ = best
    c, s = math.cos(turn), math.sin(turn)
    turned = ring @ np.array([[c, s], [-s, c]])
    size = turned.max(axis=0) - turned.min(axis=0)
    if size[1] > size[0] * (1 + rel):
        turn += math.pi / 2
    if turn > math.pi / 2 + ORIENT_TOL.turn_rad:
        turn -= math.pi
    return float(turn)


def _rotation_z(angle_rad: float) -> np.ndarray:
    c, s = math.cos(angle_rad), math.sin(angle_rad)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def place_on_bed(mesh: trimesh.Trimesh, rotation, bed_size_m=None) -> tuple[trimesh.Trimesh, np.ndarray, np.ndarray]:
    """Turn ``mesh`` by ``rotation``, lift it to z = 0 and centre it.

    Parameters
    ----------
    mesh : trimesh.Trimesh
        Metres.
    rotation : (3, 3) float
    bed_size_m : (3,) float or None, m
        Centre on this bed (its corner at the origin), turned by 90 degrees
        about z if only that way its footprint fits; None centres on the origin.

    Returns
    -------
    mesh : trimesh.Trimesh
        A new mesh, metres.
    rotation : (3, 3) float
        The rotation applied (``rotation``, or it turned by 90 degrees).
    translation : (3,) float, m
    """
    rotation = np.asarray(rotation, float)
    if rotation.shape != (3, 3) or abs(np.linalg.det(rotation) - 1.0) > ORIENT_TOL.rotation_det:
        raise ValueError(f"rotation must be a proper (3, 3) rotation, got shape {rotation.shape}")
    vertices = np.asarray(mesh.vertices, float) @ rotation.T
    if bed_size_m is not None:
        size = vertices.max(axis=0) - vertices.min(axis=0)
        bx, by = float(bed_size_m[0]), float(bed_size_m[1])
        if not (size[0] <= bx and size[1] <= by) and (size[1] <= bx and size[0] <= by):
            rotation = _rotation_z(math.pi / 2) @ rotation
            vertices = np.asarray(mesh.vertices, float) @ rotation.T
        centre = np.array([bx / 2.0, by / 2.0])
    else:
        centre = np.zeros(2)
    low, high = vertices.min(axis=0), vertices.max(axis=0)
    translation = np.array([centre[0] - (low[0] + high[0]) / 2.0, centre[1] - (low[1] + high[1]) / 2.0, -low[2]])
    placed = trimesh.Trimesh(vertices=vertices + translation, faces=np.asarray(mesh.faces), process=False)
    return placed, rotation, translation


def orient_flat(mesh: trimesh.Trimesh, bed_size_m=None) -> Placement:
    """Lay ``mesh`` flat, square its footprint to the axes and centre it.

    Parameters
    ----------
    mesh : trimesh.Trimesh
        Metres, any pose.
    bed_size_m : (3,) float or None, m
        The bed to centre on (None: centred on the origin in x and y).

    Returns
    -------
    Placement
        The placed mesh (lowest point at z = 0), the rotation and translation
        from the input frame, and why this plane went down.
    """
    if not isinstance(mesh, trimesh.Trimesh) or len(mesh.faces) == 0:
        raise GeometryError("orient_flat needs a non-empty trimesh.Trimesh")
    down, rule, normal, contact, support = flat_orientation(mesh)
    lying = np.asarray(mesh.vertices, float) @ down.T
    turn = _rotation_z(_footprint_turn(lying[:, :2]))
    placed, rotation, translation = place_on_bed(mesh, turn @ down, bed_size_m)
    return Placement(mesh=placed, rotation=rotation, translation=translation, rule=rule,
                     down_normal=np.asarray(normal, float), contact_area_m2=contact, support_area_m2=support)
