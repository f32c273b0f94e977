"""Exact chord profile of a convex polygon.

The chord ``w(x)`` of a polygon is the length of its intersection with the
line ``X = x``.  For a convex polygon that intersection is one segment whose
end points move linearly in ``x`` between two vertex abscissae, so ``w`` is
piecewise linear with its knots at the sorted vertex x-coordinates, and the
pair ``(x, w)`` is the exact profile, not a sampling of it.  Integrals
``int x^k w(x) dx`` over that profile are then polynomials in the knots and
are evaluated in closed form.

Only convex polygons are accepted: for a non-convex one the set ``X = x``
can be several segments, and at the abscissa of an interior vertical edge
the total chord jumps, which a knot list cannot represent.

Coordinates are metres by convention (knots closer than ``TOL.length_m`` are
one knot); nothing else depends on the unit.
"""

from __future__ import annotations

import math
import numbers

import numpy as np

from geomtools.tolerances import TOL

__all__ = ["chord_profile", "chord_at", "chord_moment"]


def _convex_ccw(polygon) -> np.ndarray:
    """Validate ``polygon`` and return it counter-clockwise, (m, 2) float.

    A closing vertex equal to the first one and repeated consecutive
    vertices are dropped.  Raises ``ValueError`` for a wrong shape,
    non-finite values, a degenerate (zero-area) outline, a non-convex one,
    or a self-intersecting one that turns more than once.
    """
    p = np.asarray(polygon, dtype=float)
    if p.ndim != 2 or p.shape[1] != 2:
        raise ValueError(f"polygon must be an (m, 2) array of vertices, got shape {p.shape}")
    if not np.all(np.isfinite(p)):
        raise ValueError("polygon must have finite coordinates")
    # Drop repeated vertices, including a closing copy of the first one.
    keep = np.linalg.norm(p - np.roll(p, 1, axis=0), axis=1) > TOL.length_m
    p = p[keep]
    if len(p) < 3:
        raise ValueError(
            f"polygon must have at least 3 distinct vertices, got {len(p)} (shape (m, 2), m >= 3)")
    x, y = p[:, 0], p[:, 1]
    doubled_area = float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))
    scale = float(np.ptp(p, axis=0).max())
    if abs(doubled_area) <= TOL.length_m * scale:
        raise ValueError(f"polygon is degenerate: signed area {doubled_area / 2:g}")
    if doubled_area < 0:
        p = p[::-1]
    edges = np.roll(p, -1, axis=0) - p
    nxt = np.roll(edges, -1, axis=0)
    cross = edges[:, 0] * nxt[:, 1] - edges[:, 1] * nxt[:, 0]
    dot = np.einsum("ij,ij->i", edges, nxt)
    # Vertex i + 1 turns by the angle whose sine is sin_turn[i].  A right turn
    # that sags more than TOL.length_m over the polygon's size makes it reflex;
    # smaller ones are rounding on collinear vertices.
    sin_turn = cross / (np.linalg.norm(edges, axis=1) * np.linalg.norm(nxt, axis=1))
    if np.any(sin_turn < -TOL.length_m / scale):
        bad = (int(np.argmin(sin_turn)) + 1) % len(p)
        raise ValueError(f"polygon must be convex: vertex {bad} at {p[bad].tolist()} is reflex")
    turning = float(np.sum(np.arctan2(cross, dot)))
    if abs(turning - 2.0 * math.pi) > TOL.turning_rad:
        raise ValueError(
            f"polygon must be simple and convex: its edges turn {turning / (2 * math.pi):.3g} times")
    return p


def _snap(values: np.ndarray, tol: float) -> tuple[np.ndarray, np.ndarray]:
    """Group sorted-distinct values closer than ``tol``.

    Returns the group representatives (sorted) and, for every input value,
    its representative.
    """
    order = np.argsort(values, kind="stable")
    sorted_values = values[order]
    new_group = np.concatenate([[True], np.diff(sorted_values) > tol])
    group = np.cumsum(new_group) - 1
    reps = np.bincount(group, weights=sorted_values) / np.bincount(group)
    snapped = np.empty_like(values)
    snapped[order] = reps[group]
    return reps, snapped


def chord_profile(polygon) -> tuple[np.ndarray, np.ndarray]:
    """Exact piecewise-linear chord profile of a convex polygon.

    Parameters
    ----------
    polygon : (m, 2) float
        Vertices of a convex polygon in either orientation.

    Returns
    -------
    x : (k,) float
        Sorted distinct vertex x-coordinates (the knots).  Vertex abscissae
        closer than ``TOL.length_m`` are merged into one knot, which turns a
        nearly vertical edge into a vertical one.
    w : (k,) float
        Chord at each knot: the length of the polygon's intersection with the
        line ``X = x``.  At an extreme knot carrying a vertical edge this is
        the edge's length.  Between knots ``w`` is linear.

    Raises
    ------
    ValueError
        If ``polygon`` is not an (m, 2) array of a non-degenerate convex
        polygon.
    """
    p = _convex_ccw(polygon)
    knots, xs = _snap(p[:, 0], TOL.length_m)
    ys = p[:, 1]
    xa, xb = xs, np.roll(xs, -1)
    ya, yb = ys, np.roll(ys, -1)
    lo, hi = np.minimum(xa, xb), np.maximum(xa, xb)
    xk = knots[:, None]
    hit = (lo[None, :] <= xk) & (xk <= hi[None, :])
    vertical = xa == xb
    run = np.where(vertical, 1.0, xb - xa)
    t = np.where(vertical[None, :], 0.0, (xk - xa[None, :]) / run[None, :])
    y_cut = ya[None, :] + t * (yb - ya)[None, :]
    # A vertical edge on the line contributes both its end points.
    y_low = np.where(vertical[None, :], np.minimum(ya, yb)[None, :], y_cut)
    y_high = np.where(vertical[None, :], np.maximum(ya, yb)[None, :], y_cut)
    top = np.where(hit, y_high, -np.inf).max(axis=1)
    bottom = np.where(hit, y_low, np.inf).min(axis=1)
    width = np.maximum(top - bottom, 0.0)
    return knots, width


def chord_at(polygon, x) -> np.ndarray:
    """Chord of a convex polygon at arbitrary abscissae.

    Parameters
    ----------
    polygon : (m, 2) float
        Vertices of a convex polygon.
    x : float or array_like
        Abscissae.

    Returns
    -------
    np.ndarray, same shape as ``x``
        ``w(x)``; zero outside the polygon's x-range.
    """
    xq = np.asarray(x, dtype=float)
    knots, width = chord_profile(polygon)
    return np.interp(xq, knots, width, left=0.0, right=0.0)


def chord_moment(polygon, k: int) -> float:
    """Exact ``int x^k w(x) dx`` over a convex polygon.

    ``k = 0`` is the area, ``k = 1`` the first moment about the y axis
    (area times centroid x), and so on.

    Parameters
    ----------
    polygon : (m, 2) float
        Vertices of a convex polygon.
    k : int
        Non-negative power of ``x``.

    Returns
    -------
    float
        In units of length^(k + 2).

    Notes
    -----
    On a piece ``[x0, x1]`` of length ``h`` put ``x = (1 - t) x0 + t x1`` and
    ``w = (1 - t) w0 + t w1``.  Expanding ``x^k`` binomially and integrating
    each term with the Beta integral
    ``int_0^1 t^j (1 - t)^i dt = i! j! / (i + j + 1)!`` gives

        int x^k w dx = h / ((k+1)(k+2)) *
                       sum_{j=0}^{k} x0^(k-j) x1^j ((k-j+1) w0 + (j+1) w1)

    (``k = 0`` is the trapezoid rule).  Every term is non-negative when the
    piece lies at ``x >= 0``, so the sum has no cancellation there.
    """
    if isinstance(k, bool) or not isinstance(k, numbers.Integral) or k < 0:
        raise ValueError(f"k must be a non-negative integer, got {k!r}")
    k = int(k)
    knots, width = chord_profile(polygon)
    x0, x1 = knots[:-1], knots[1:]
    w0, w1 = width[:-1], width[1:]
    j = np.arange(k + 1)[:, None]
    terms = x0[None, :] ** (k - j) * x1[None, :] ** j * ((k - j + 1) * w0 + (j + 1) * w1)
    return float(np.sum((x1 - x0) * terms.sum(axis=0)) / ((k + 1) * (k + 2)))
