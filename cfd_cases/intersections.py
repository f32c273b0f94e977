"""Faces of a closed surface that cross each other.

A body can be closed, consistently oriented and of positive volume and still
pass through itself (a vertex pulled through the opposite face, a fold).
snappyHexMesh cannot tell inside from outside on such a surface, so the case
writer refuses it.  The test here:

- broad phase: only faces whose bounding boxes overlap are compared, found
  by walking a tree of boxes (faces ordered along a Morton curve) against
  itself;
- faces that share an edge are never a crossing (they meet along it); faces
  that share one vertex, or none, are tested;
- narrow phase (Moeller's interval test): two triangles that are not
  coplanar cross when each reaches to both sides of the other's plane and
  the segments in which they meet the line common to both planes overlap.
  Both must hold by more than a depth, so that faces which merely touch at
  an edge or a vertex, or cross by a rounding error, do not count.

Coplanar overlapping faces are not detected; the mesh checks of
:mod:`geomtools.meshcheck` and snappyHexMesh's own surface checks see most of
those.
"""

from __future__ import annotations

import numpy as np

__all__ = ["crossing_faces"]

#: Boxes per leaf of the broad phase's tree.
_LEAF = 4
#: Pairs tested per vectorised chunk (memory: about 1 kB per pair).
_CHUNK = 200_000
#: Sine of the angle between two faces below which they count as parallel.
_PARALLEL = 1e-9
#: Default crossing depth, as a share of the body's diagonal: two faces that
#: pass through each other by less are touching, not crossing.
_DEPTH_REL = 1e-6


def _overlap(lo: np.ndarray, hi: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Whether boxes ``a`` and ``b`` (index arrays into ``lo``, ``hi``) overlap."""
    return np.all((lo[a] <= hi[b]) & (lo[b] <= hi[a]), axis=1)


def _box_pairs(lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """Pairs ``(k, 2)`` with ``i < j`` of boxes that overlap.

    The boxes are ordered along a Morton (Z-order) curve of their centres and
    gathered into leaves of :data:`_LEAF` boxes, leaves into a binary tree of
    bounding boxes; the tree is walked against itself one level at a time,
    keeping only node pairs whose boxes overlap, so the work follows the
    overlaps there are rather than the square of the count.
    """
    n = len(lo)
    centre = 0.5 * (lo + hi)
    low, span = centre.min(axis=0), np.ptp(centre, axis=0)
    cells = np.zeros((n, 3), dtype=np.int64)
    moving = span > 0
    cells[:, moving] = np.minimum(((centre[:, moving] - low[moving]) / span[moving] * 1023).astype(np.int64),
                                  1023)
    code = np.zeros(n, dtype=np.int64)
    for bit in range(10):
        for axis in range(3):
            code |= ((cells[:, axis] >> bit) & 1) << (3 * bit + axis)
    order = np.argsort(code, kind="stable")
    lo, hi = lo[order], hi[order]
    # Level 0: the leaves; each level above merges neighbouring pairs.
    leaves = -(-n // _LEAF)
    pad = leaves * _LEAF - n
    lo_pad = np.concatenate([lo, np.repeat(lo[-1:], pad, axis=0)]).reshape(leaves, _LEAF, 3)
    hi_pad = np.concatenate([hi, np.repeat(hi[-1:], pad, axis=0)]).reshape(leaves, _LEAF, 3)
    levels = [(lo_pad.min(axis=1), hi_pad.max(axis=1))]
    while len(levels[-1][0]) > 1:
        below_lo, below_hi = levels[-1]
        if len(below_lo) % 2:
            below_lo = np.concatenate([below_lo, below_lo[-1:]])
            below_hi = np.concatenate([below_hi, below_hi[-1:]])
        levels.append((np.minimum(below_lo[0::2], below_lo[1::2]), np.maximum(below_hi[0::2], below_hi[1::2])))
    a = b = np.zeros(1, dtype=np.int64)
    for depth in range(len(levels) - 1, -1, -1):
        keep = _overlap(*levels[depth], a, b)
        a, b = a[keep], b[keep]
        if depth == 0:
            break
        count = len(levels[depth - 1][0])
        same = a == b
        kids_a = np.concatenate([2 * a[same], 2 * a[same], 2 * a[same] + 1,
                                 2 * a[~same], 2 * a[~same], 2 * a[~same] + 1, 2 * a[~same] + 1])
        kids_b = np.concatenate([2 * b[same], 2 * b[same] + 1, 2 * b[same] + 1,
                                 2 * b[~same], 2 * b[~same] + 1, 2 * b[~same], 2 * b[~same] + 1])
        exists = (kids_a < count) & (kids_b < count)
        a, b = kids_a[exists], kids_b[exists]
    # Leaf pairs to box pairs.
    offsets = np.arange(_LEAF)
    di, dj = np.repeat(offsets, _LEAF), np.tile(offsets, _LEAF)
    i = (a[:, None] * _LEAF + di[None, :]).ravel()
    j = (b[:, None] * _LEAF + dj[None, :]).ravel()
    first = np.repeat(a == b, _LEAF * _LEAF)
    valid = (i < n) & (j < n) & (~first | (i < j))
    i, j = i[valid], j[valid]
    keep = _overlap(lo, hi, i, j)
    i, j = order[i[keep]], order[j[keep]]
    return np.column_stack([np.minimum(i, j), np.maximum(i, j)])


def _interval(tri: np.ndarray, dist: np.ndarray, line: np.ndarray, depth: float) -> tuple[np.ndarray, np.ndarray]:
    """Where each triangle meets the other's plane, as an interval along ``line``.

    ``dist`` holds the signed distances of the corners from that plane.
    The interval is spanned by the points where edges cross the plane and by
    the corners within ``depth`` of it.
    """
    along = np.einsum("kij,kj->ki", tri, line)
    low = np.where(np.abs(dist) <= depth, along, np.inf).min(axis=1)
    high = np.where(np.abs(dist) <= depth, along, -np.inf).max(axis=1)
    for i, j in ((0, 1), (1, 2), (2, 0)):
        di, dj = dist[:, i], dist[:, j]
        crosses = di * dj < 0
        share = np.divide(di, di - dj, out=np.zeros_like(di), where=crosses)
        point = along[:, i] + share * (along[:, j] - along[:, i])
        low = np.where(crosses, np.minimum(low, point), low)
        high = np.where(crosses, np.maximum(high, point), high)
    return low, high


def _face_normals(corners: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Unit normals ``(f, 3)`` of triangles ``(f, 3, 3)`` (zero for a degenerate one), and which are usable."""
    normal = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
    size = np.linalg.norm(normal, axis=1)
    usable = size > 0
    return np.divide(normal, size[:, None], out=np.zeros_like(normal), where=usable[:, None]), usable


def _triangles_cross(a: np.ndarray, b: np.ndarray, unit_a: np.ndarray, unit_b: np.ndarray,
                     depth: float) -> np.ndarray:
    """Whether each pair of triangles ``a[k]``, ``b[k]`` ``(k, 3, 3)`` passes through each other.

    Each must reach more than ``depth`` to both sides of the other's plane,
    and the two segments in which they meet the line common to both planes
    must overlap by more than ``depth`` (Moeller's interval test).
    Coplanar and degenerate triangles (a zero ``unit_a`` or ``unit_b``,
    their :func:`_face_normals`) do not count.  Each test is made only on
    the pairs that passed the ones before.
    """
    usable_a, usable_b = np.any(unit_a != 0, axis=1), np.any(unit_b != 0, axis=1)
    result = np.zeros(len(a), dtype=bool)
    pick = np.flatnonzero(usable_a & usable_b)
    a, b, unit_a, unit_b = a[pick], b[pick], unit_a[pick], unit_b[pick]
    dist_a = np.einsum("kij,kj->ki", a - b[:, :1], unit_b)
    keep = (dist_a.max(axis=1) > depth) & (dist_a.min(axis=1) < -depth)
    pick, a, b, unit_a, unit_b, dist_a = pick[keep], a[keep], b[keep], unit_a[keep], unit_b[keep], dist_a[keep]
    dist_b = np.einsum("kij,kj->ki", b - a[:, :1], unit_a)
    keep = (dist_b.max(axis=1) > depth) & (dist_b.min(axis=1) < -depth)
    pick, a, b, unit_a, unit_b, dist_a, dist_b = (pick[keep], a[keep], b[keep], unit_a[keep], unit_b[keep],
                                                  dist_a[keep], dist_b[keep])
    line = np.cross(unit_a, unit_b)
    length = np.linalg.norm(line, axis=1)
    keep = length > _PARALLEL
    if not keep.any():
        return result
    pick, a, b, dist_a, dist_b = pick[keep], a[keep], b[keep], dist_a[keep], dist_b[keep]
    line = line[keep] / length[keep][:, None]
    low_a, high_a = _interval(a, dist_a, line, depth)
    low_b, high_b = _interval(b, dist_b, line, depth)
    overlap = np.minimum(high_a, high_b) - np.maximum(low_a, low_b)
    result[pick] = overlap > depth
    return result


def crossing_faces(vertices, faces, depth: float | None = None, limit: int | None = None) -> np.ndarray:
    """Pairs of faces that pass through each other.

    Parameters
    ----------
    vertices : (v, 3) float array
    faces : (f, 3) int array
        Triangles; vertices shared by neighbouring faces must be merged (the
        same index), as a reader of an STL file merges them.
    depth : float, optional
        Crossings shallower than this (in the vertices' unit; by default a
        millionth of the mesh's bounding-box diagonal) do not count:
        each face must reach more than ``depth`` to both sides of the other's
        plane, and their common segment be longer than ``depth``.  Booleans
        leave slivers whose rounding to an STL's float32 crosses a neighbour
        by a few nanometres; no mesher sees those.
    limit : int, optional
        Stop once this many crossing pairs are found.

    Returns
    -------
    (k, 2) int ndarray
        Face indices ``i < j`` of each crossing pair, in order of ``i``.
    """
    vertices = np.asarray(vertices, dtype=float)
    faces = np.asarray(faces, dtype=np.int64)
    if len(faces) < 2:
        return np.zeros((0, 2), dtype=np.int64)
    corners = vertices[faces]
    if depth is None:
        depth = _DEPTH_REL * float(np.linalg.norm(np.ptp(vertices, axis=0)))
    pairs = _box_pairs(corners.min(axis=1), corners.max(axis=1))
    if len(pairs):
        shared = (faces[pairs[:, 0]][:, :, None] == faces[pairs[:, 1]][:, None, :]).sum(axis=(1, 2))
        pairs = pairs[shared < 2]
    unit, _ = _face_normals(corners)
    found = []
    total = 0
    for begin in range(0, len(pairs), _CHUNK):
        chunk = pairs[begin:begin + _CHUNK]
        hit = _triangles_cross(corners[chunk[:, 0]], corners[chunk[:, 1]], unit[chunk[:, 0]], unit[chunk[:, 1]],
                               depth)
        found.append(chunk[hit])
        total += int(hit.sum())
        if limit is not None and total >= limit:
            break
    result = np.concatenate(found) if found else np.zeros((0, 2), dtype=np.int64)
    return result[:limit] if limit is not None else result
