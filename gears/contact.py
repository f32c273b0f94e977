"""Where two posed gear outlines overlap and first touch as the driven one turns.

The geometry under :func:`gears.meshing.check_meshing` (frame convention as
there: the driving gear about the origin, the driven gear about ``(A, 0)``,
both outlines in their own frames as posed at ``theta = 0``).  The meshing
check asks, at each pose, for the outlines' overlap
(:meth:`OutlinePair.overlap`) and for the turns of the driven gear either
way at which the overlap first exceeds the area tolerance
(:meth:`OutlinePair.contact`).

Both outlines are polygons, kept as their vertices and
their edges cut into short pieces.

- Interference: two polygons overlap only where their edges cross, or where
  one holds the other.  Pieces whose midpoints lie within a piece length of
  each other are paired (a k-d tree) and tested; without a crossing, and
  with neither outline's first vertex inside the other, the overlap is
  exactly 0; otherwise it is the manifold3d boolean of the posed outlines.
- First touches: turned about the driven axis, a vertex of the driven
  outline runs on a circle about it, and a vertex of the driving outline,
  seen from the driven gear, on a circle the other way.  Two polygons that
  do not overlap first touch where a vertex meets an edge, so the turns at
  which each circle crosses the other outline's pieces (a quadratic on each
  piece; circles and pieces paired through polar cells) are exactly the
  candidates, and the direction of travel there says whether the vertex
  enters the other region.  The search covers an eighth of the half pitch
  first and the whole half pitch only for a side without contact that near.
- Overlap after a touch: near each touch the overlap's boundary is the part
  of each outline inside the other, between alternate crossings along each
  run of pieces, and its area and centroid are the shoelace sums over those
  parts.  The play is bracketed from the first touch: mostly the overlap is
  above the area tolerance one resolution later; where it grows slowly (a
  corner sliding over a flank) the bracket is widened and bisected.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from manifold3d import CrossSection
from scipy.spatial import cKDTree

__all__ = ["MESHING_TOL", "MeshingTolerances", "Outline", "OutlinePair", "Pose", "overlap_near"]

@dataclass(frozen=True)
class MeshingTolerances:
    """What the meshing check counts as contact, play and a transmitted ratio.

    Every field but :attr:`zero` is a share of the module (or of its square
    for an area), so the check reads the same at any size of gear.
    """

    #: Overlap area below this share of the squared module is contact, not
    #: interference: the booleans of touching outlines leave slivers.
    area_rel: float = 1e-6
    #: A play is the upper end of a bracket, as arc at the pitch point, of at
    #: most this share of the module, holding the turn at which the overlap
    #: first exceeds :attr:`area_rel`; the tooth pairs overlapping at that
    #: upper end are the ones in contact.
    angle_resolution_rel: float = 1e-4
    #: A driving flank that must travel more than the pair's backlash plus
    #: this share of the module before it touches has lost contact.
    play_margin_rel: float = 0.02
    #: A contact whose normal misses the pitch point by more than this share
    #: of the module does not transmit the designed ratio.  The fitted
    #: normals scatter by up to about 0.05 m on correct flanks (measured on
    #: the published pair with 20 and 200 teeth); contacts at a sector's edge
    #: miss by 0.3 m and more.
    conjugacy_rel: float = 0.1
    #: Radius, over the module, of the flank stretch fitted for a contact normal.
    normal_fit_rel: float = 0.1
    #: A unit contact normal whose component along the pitch point's
    #: velocity is below this is parallel to the line of centres and never
    #: crosses it (unitless).
    parallel_normal: float = 1e-9
    #: Divisors below this are zero (an area in m^2 or a singular value in
    #: m of a degenerate set of points): only an exact degeneracy falls under it.
    zero: float = 1e-300


MESHING_TOL = MeshingTolerances()


# -- outlines as edges ------------------------------------------------------------

#: Edges are cut into pieces no longer than this share of the module: the
#: searches pair pieces, not whole edges, so a long straight edge enters only
#: the cells it passes through.  It sets the work, not the answer.
_PIECE_REL = 0.05
#: Radial width, over the module, of the polar cells that pair each circle
#: with the pieces it can cross; it sets the work, not the answer.
_RADIUS_BIN_REL = 0.05
#: The first search for contact turns the driven gear by this share of the
#: half pitch either way; a side without contact that near is searched
#: again over the whole half pitch.  It sets the work, not the answer.
_FIRST_SWEEP = 0.125
#: The overlap near a touch is measured from the pieces within this share
#: of the module of it (doubled, twice, when the overlap reaches past them):
#: an overlap of the area tolerance spans a few micrometres.
_LOCAL_REL = 0.2


def _turn(x, y, angle_rad: float):
    """Points ``(x, y)`` turned counter-clockwise by ``angle_rad`` about the origin."""
    c, s = math.cos(angle_rad), math.sin(angle_rad)
    return c * x - s * y, s * x + c * y


class Outline:
    """An outline in its own frame, as vertices and pieces of edges.

    The region lies on the left of every edge (manifold3d gives outer
    contours counter-clockwise and holes clockwise).  Each edge is cut into
    pieces of at most ``piece_m``; the pieces keep the edge's direction and
    run in order along each contour.
    """

    def __init__(self, section: CrossSection, piece_m: float) -> None:
        contours = [np.asarray(c, float) for c in section.to_polygons()]
        start = np.concatenate(contours)
        end = np.concatenate([np.roll(c, -1, axis=0) for c in contours])
        self.x, self.y = start[:, 0].copy(), start[:, 1].copy()
        self.ex, self.ey = end[:, 0].copy(), end[:, 1].copy()
        dx, dy = self.ex - self.x, self.ey - self.y
        self.reach_m = float(np.max(np.hypot(self.x, self.y)))
        count = np.maximum(1, np.ceil(np.hypot(dx, dy) / piece_m)).astype(np.int64)
        edge = np.repeat(np.arange(len(start)), count)
        k = np.arange(count.sum()) - np.repeat(np.cumsum(count) - count, count)
        lo, hi = k / count[edge], (k + 1) / count[edge]
        self.px, self.py = self.x[edge] + lo * dx[edge], self.y[edge] + lo * dy[edge]
        self.pdx, self.pdy = (hi - lo) * dx[edge], (hi - lo) * dy[edge]
        self.pdd = self.pdx * self.pdx + self.pdy * self.pdy
        # Which contour each piece is on, and where each contour's pieces start.
        vertex_contour = np.repeat(np.arange(len(contours)), [len(c) for c in contours])
        self.piece_contour = vertex_contour[edge]
        self.contour_pieces = np.bincount(self.piece_contour, minlength=len(contours))
        self.contour_first = np.cumsum(self.contour_pieces) - self.contour_pieces

    def near_pieces(self, cx: float, cy: float, distance_m: float) -> np.ndarray:
        """Indices of the pieces within ``distance_m`` of the point ``(cx, cy)``."""
        rx, ry = cx - self.px, cy - self.py
        t = np.clip((rx * self.pdx + ry * self.pdy) / np.where(self.pdd > 0.0, self.pdd, 1.0),
                    0.0, 1.0)
        gx, gy = rx - t * self.pdx, ry - t * self.pdy
        return np.flatnonzero(gx * gx + gy * gy <= distance_m * distance_m)

    def near_vertices(self, cx: float, cy: float, distance_m: float) -> np.ndarray:
        """Indices of the vertices within ``distance_m`` of ``(cx, cy)``."""
        gx, gy = self.x - cx, self.y - cy
        return np.flatnonzero(gx * gx + gy * gy <= distance_m * distance_m)

    def contains(self, cx: float, cy: float) -> bool:
        """Whether ``(cx, cy)`` lies inside (even-odd rule along +x)."""
        up = (self.y > cy) != (self.ey > cy)
        sx, sy, ex, ey = self.x[up], self.y[up], self.ex[up], self.ey[up]
        return bool(np.count_nonzero(sx + (cy - sy) * (ex - sx) / (ey - sy) > cx) % 2)

    def runs(self, pieces: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The pieces ``pieces`` (sorted indices) as runs along their contours.

        Returns
        -------
        order : (k,) int
            ``pieces[order]`` runs along each run in turn.
        run : (k,) int
            The run of each piece of ``pieces[order]``.
        first : (k,) bool
            Where a run starts in ``pieces[order]``.
        """
        contour = self.piece_contour[pieces]
        if contour[0] == contour[-1] and pieces[-1] - pieces[0] == len(pieces) - 1:
            # One stretch of one contour, not round its seam (it would hold
            # the whole contour).
            first = np.zeros(len(pieces), bool)
            first[0] = True
            return np.arange(len(pieces)), np.zeros(len(pieces), np.int64), first
        position = pieces - self.contour_first[contour]
        order = None
        if np.any(position == 0):
            for c in np.unique(contour[position == 0]):
                here = np.flatnonzero(contour == c)
                count = int(self.contour_pieces[c])
                p = position[here]
                if len(p) < count and p[-1] == count - 1:
                    # A run over the contour's seam: count from after a gap.
                    gap = int(np.flatnonzero(np.diff(p) > 1)[0])
                    position[here] = (p - p[gap + 1]) % count
                    order = np.lexsort((position, contour))
        if order is None:
            order = np.arange(len(pieces))
        else:
            contour, position = contour[order], position[order]
        first = np.ones(len(pieces), bool)
        first[1:] = (contour[1:] != contour[:-1]) | (position[1:] - position[:-1] != 1)
        return order, np.cumsum(first) - 1, first


def _crossing(ax, ay, adx, ady, bx, by, bdx, bdy) -> np.ndarray:
    """``(q,)`` True where segment ``a`` meets segment ``b`` (touching counts)."""
    def side(px, py, dx, dy, qx, qy):
        return dx * (qy - py) - dy * (qx - px)

    boxes = ((np.minimum(ax, ax + adx) <= np.maximum(bx, bx + bdx))
             & (np.minimum(bx, bx + bdx) <= np.maximum(ax, ax + adx))
             & (np.minimum(ay, ay + ady) <= np.maximum(by, by + bdy))
             & (np.minimum(by, by + bdy) <= np.maximum(ay, ay + ady)))
    return (boxes
            & (side(ax, ay, adx, ady, bx, by) * side(ax, ay, adx, ady, bx + bdx, by + bdy) <= 0.0)
            & (side(bx, by, bdx, bdy, ax, ay) * side(bx, by, bdx, bdy, ax + adx, ay + ady) <= 0.0))


def _circle_crossings(radius, angle, circle_group, x, y, dx, dy, edge_group, bin_m: float,
                      sweep_rad: float):
    """Where circles about the origin cross segments of their group, near their start.

    Circles and segments are paired through polar cells (``bin_m`` of
    radius by at least ``sweep_rad`` of angle): a circle meets the segments
    in its own ring of cells, in its own cell and the two either side, so
    every crossing within ``sweep_rad`` of the circle's start is found (and
    some farther ones).

    Parameters
    ----------
    radius, angle : (n,) float
        Each circle's radius (m) and the polar angle of its start (rad,
        from -x, in (-pi, pi]).
    circle_group : (n,) int
        Circles meet only segments of the same group.
    x, y, dx, dy : (k,) float, m
        Segment starts and vectors.
    edge_group : (k,) int
    bin_m, sweep_rad : float

    Returns
    -------
    circle, edge : (q,) int
    hx, hy : (q,) float, m
        The crossing point, on circle ``circle`` and segment ``edge``.
    """
    dd = dx * dx + dy * dy
    sd = x * dx + y * dy
    ss = x * x + y * y
    ex, ey = x + dx, y + dy
    along = np.clip(-sd / np.where(dd > 0.0, dd, 1.0), 0.0, 1.0)
    near = np.hypot(x + along * dx, y + along * dy)
    far = np.sqrt(np.maximum(ss, ex * ex + ey * ey))
    # Rounding must not move a crossing out of its cell: pad every span.
    pad = 1e-9 * bin_m
    r_low = np.floor((near - pad) / bin_m).astype(np.int64)
    r_span = np.floor((far + pad) / bin_m).astype(np.int64) - r_low + 1
    rings = int((max(float(far.max(initial=0.0)), float(radius.max(initial=0.0))) + pad) / bin_m) + 2
    n_angle = int(2.0 * math.pi / sweep_rad)
    if n_angle < 3:
        n_angle = 1
    width = 2.0 * math.pi / n_angle
    if n_angle > 1:
        a0 = np.arctan2(-y, -x) + math.pi
        a1 = np.arctan2(-ey, -ex) + math.pi
        lo, hi = np.minimum(a0, a1), np.maximum(a0, a1)
        # A segment across the cut at +x runs from its larger angle past 2 pi.
        wrap = hi - lo > math.pi
        lo, hi = np.where(wrap, hi, lo), np.where(wrap, lo + 2.0 * math.pi, hi)
        a_low = np.floor((lo - 1e-9) / width).astype(np.int64)
        a_span = np.floor((hi + 1e-9) / width).astype(np.int64) - a_low + 1
    else:
        a_low = np.zeros(len(x), np.int64)
        a_span = np.ones(len(x), np.int64)
    cells = r_span * a_span
    entry = np.repeat(np.arange(len(x)), cells)
    local = np.arange(cells.sum()) - np.repeat(np.cumsum(cells) - cells, cells)
    ring = r_low[entry] + local // a_span[entry]
    sector = (a_low[entry] + local % a_span[entry]) % n_angle
    entry_key = (edge_group[entry] * rings + ring) * n_angle + sector
    order = np.argsort(entry_key, kind="stable")
    entry_key, entry = entry_key[order], entry[order]
    base = (circle_group * rings + np.floor(radius / bin_m).astype(np.int64)) * n_angle
    if n_angle > 1:
        own = np.floor((angle + math.pi) / width).astype(np.int64)
        key = np.concatenate([base + (own + k) % n_angle for k in (-1, 0, 1)])
        which = np.tile(np.arange(len(radius)), 3)
    else:
        key, which = base, np.arange(len(radius))
    first = np.searchsorted(entry_key, key, "left")
    count = np.searchsorted(entry_key, key, "right") - first
    circle = np.repeat(which, count)
    edge = entry[np.repeat(first - np.cumsum(count) + count, count) + np.arange(count.sum())]
    # |start + s d| = radius: dd s^2 + 2 sd s + c = 0, roots by the stable formula.
    a, b = dd[edge], sd[edge]
    c = ss[edge] - radius[circle] ** 2
    disc = b * b - a * c
    real = (disc >= 0.0) & (a > 0.0)
    circle, edge, a, b, c, disc = circle[real], edge[real], a[real], b[real], c[real], disc[real]
    q = -(b + np.copysign(np.sqrt(disc), b))
    with np.errstate(divide="ignore", invalid="ignore"):
        s = np.concatenate([q / a, np.where(q != 0.0, c / q, np.nan)])
    circle, edge = np.tile(circle, 2), np.tile(edge, 2)
    hit = (s >= 0.0) & (s <= 1.0)
    circle, edge, s = circle[hit], edge[hit], s[hit]
    return circle, edge, x[edge] + s * dx[edge], y[edge] + s * dy[edge]

def overlap_near(one: Outline, i1, x1, y1, dx1, dy1, two: Outline, i2, x2, y2, dx2, dy2):
    """Area and centroid of where two outlines overlap, from their pieces near it.

    The overlap's boundary is the part of each outline inside the other;
    along a run of pieces that starts outside, the parts inside lie between
    the odd and the next even crossing.  A straight piece ``p(t) = s + t d``
    adds ``cross(p(a), p(b)) = (b - a) cross(s, d)`` to twice the area and
    ``cross(s, d) [2 s_x (b - a) + d_x (b^2 - a^2)]`` to the first moment of
    ``x`` (the shoelace sums), so each run needs only its running sums at
    the crossings.

    Parameters
    ----------
    one, two : Outline
    i1, i2 : (k,) int
        Sorted indices of the pieces used, which must hold the overlap's
        whole boundary, each run of them starting outside the other outline.
    x1, y1, dx1, dy1, x2, y2, dx2, dy2 : (k,) float, m
        Those pieces, posed in one frame.

    Returns
    -------
    area : float, m^2
    centroid : (2,) float or None, m
    Or None if a run crosses the other outline an odd number of times (the
    overlap reaches past the pieces).
    """
    if not len(i1) or not len(i2):
        return 0.0, None
    rx, ry = x2[None, :] - x1[:, None], y2[None, :] - y1[:, None]
    den = dx1[:, None] * dy2[None, :] - dy1[:, None] * dx2[None, :]
    with np.errstate(divide="ignore", invalid="ignore"):
        s = (rx * dy2[None, :] - ry * dx2[None, :]) / den
        u = (rx * dy1[:, None] - ry * dx1[:, None]) / den
    # Half-open pieces: a crossing at a shared end counts once.
    a, b = np.nonzero((den != 0.0) & (s >= 0.0) & (s < 1.0) & (u >= 0.0) & (u < 1.0))
    if not len(a):
        return 0.0, None
    total = np.zeros(3)
    for outline, pieces, x, y, dx, dy, local, t in ((one, i1, x1, y1, dx1, dy1, a, s[a, b]),
                                                    (two, i2, x2, y2, dx2, dy2, b, u[a, b])):
        order, run, first = outline.runs(pieces)
        # Twice the area and the first moments of each whole piece, summed
        # along each run up to (not including) the piece.
        w = x * dy - y * dx
        whole = np.stack([w, w * (2.0 * x + dx), w * (2.0 * y + dy)])[:, order]
        before = np.cumsum(whole, axis=1) - whole
        before -= before[:, np.flatnonzero(first)[run]]
        rank = np.empty(len(pieces), np.int64)
        rank[order] = np.arange(len(pieces))
        k = rank[local]
        at = np.argsort(k + t, kind="stable")
        k, t, p = k[at], t[at], local[at]
        crossing_run = run[k]
        if np.any(np.bincount(crossing_run) % 2):
            return None
        # Inside between the odd and the next even crossing of each run.
        ordinal = np.arange(len(k)) - np.searchsorted(crossing_run, crossing_run, "left")
        sign = np.where(ordinal % 2 == 1, 1.0, -1.0)
        wp = w[p]
        part = before[:, k] + np.stack([t * wp, wp * (2.0 * x[p] + dx[p] * t) * t,
                                        wp * (2.0 * y[p] + dy[p] * t) * t])
        total += part @ sign
    twice, moment_x, moment_y = (float(v) for v in total)
    if twice <= 0.0:
        return max(0.0, twice / 2.0), None
    return twice / 2.0, np.array([moment_x, moment_y]) / (3.0 * twice)


class Pose:
    """One pose of the pair, worked in the frame centred on the driven axis.

    Holds the pieces of both outlines near the contact window (the driven
    gear's at ``delta = 0``), and every turn ``delta`` of the driven gear
    at which a vertex of one outline meets the other.
    """

    def __init__(self, pair: OutlinePair, theta: float, phi: float, r: float, reach: float,
                 sweep: float) -> None:
        one, two = pair.driving, pair.driven
        self.pair, self.theta, self.phi = pair, theta, phi
        self.r, self.reach, self.sweep = r, reach, sweep
        m = pair.m
        fit = 3.0 * MESHING_TOL.normal_fit_rel * m
        # The driven outline keeps all it could swing into the window.
        wider = reach + sweep * two.reach_m
        # The pitch point in each gear's own frame.
        p1x, p1y = _turn(pair.a - r, 0.0, -theta)
        p2x, p2y = _turn(-r, 0.0, phi)
        self.e1 = one.near_pieces(p1x, p1y, reach)
        self.e2 = two.near_pieces(p2x, p2y, wider)
        # Vertices a little beyond the window, so that a fitted normal sees
        # every vertex it would see on the whole outline.
        v1 = one.near_vertices(p1x, p1y, reach + fit)
        v2 = two.near_vertices(p2x, p2y, wider + fit)
        self.x1, self.y1 = _turn(one.px[self.e1], one.py[self.e1], theta)
        self.x1 = self.x1 - pair.a
        self.dx1, self.dy1 = _turn(one.pdx[self.e1], one.pdy[self.e1], theta)
        self.x2, self.y2 = _turn(two.px[self.e2], two.py[self.e2], -phi)
        self.dx2, self.dy2 = _turn(two.pdx[self.e2], two.pdy[self.e2], -phi)
        self.mx2, self.my2 = self.x2 + self.dx2 / 2.0, self.y2 + self.dy2 / 2.0
        self.mx1, self.my1 = self.x1 + self.dx1 / 2.0, self.y1 + self.dy1 / 2.0
        w1x, w1y = _turn(one.x[v1], one.y[v1], theta)
        self.w1x, self.w1y = w1x - pair.a, w1y
        self.w2x, self.w2y = _turn(two.x[v2], two.y[v2], -phi)
        # Group 0: driven vertices, turning with the driven gear, against
        # driving pieces; group 1: driving vertices, which the driven gear
        # sees turning the other way, against driven pieces.  Only what can
        # reach the other gear within the sweep takes part: a circle about
        # the driven axis beyond the driven outline's reach meets nothing,
        # and a driven point moves by at most its radius times the sweep.
        r1, r2 = one.reach_m, two.reach_m
        half = pair.piece_m / 2.0
        q1 = np.flatnonzero(np.hypot(self.mx1, self.my1) <= r2 + half)
        q2 = np.flatnonzero(np.hypot(self.mx2 + pair.a, self.my2) <= r1 + sweep * r2 + half)
        c2 = np.flatnonzero(np.hypot(self.w2x + pair.a, self.w2y)
                            <= r1 + sweep * np.hypot(self.w2x, self.w2y))
        c1 = np.flatnonzero(np.hypot(self.w1x, self.w1y) <= r2)
        ux = np.concatenate([self.w2x[c2], self.w1x[c1]])
        uy = np.concatenate([self.w2y[c2], self.w1y[c1]])
        circle_group = np.repeat([0, 1], [len(c2), len(c1)])
        px, py = np.concatenate([self.x1[q1], self.x2[q2]]), np.concatenate([self.y1[q1], self.y2[q2]])
        dx = np.concatenate([self.dx1[q1], self.dx2[q2]])
        dy = np.concatenate([self.dy1[q1], self.dy2[q2]])
        circle, edge, hx, hy = _circle_crossings(
            np.hypot(ux, uy), np.arctan2(-uy, -ux), circle_group, px, py, dx, dy,
            np.repeat([0, 1], [len(q1), len(q2)]), pair.bin_m, sweep)
        # A driven vertex u reaches the crossing h after delta = angle(u -> h);
        # a driving vertex u meets the driven piece at h after delta =
        # angle(h -> u).  A point turned about the axis moves along J x and
        # the other region lies left of its piece d, so the vertex enters it
        # as delta grows when J h . J d = h . d > 0 (group 0), or when
        # -h . d > 0 (group 1).
        sign = np.where(circle_group[circle] == 0, 1.0, -1.0)
        cx, cy = ux[circle], uy[circle]
        delta = sign * np.arctan2(cx * hy - cy * hx, cx * hx + cy * hy)
        entering = sign * (hx * dx[edge] + hy * dy[edge])
        # Where they touch, on the driving outline.
        tx, ty = np.where(sign > 0.0, hx, cx), np.where(sign > 0.0, hy, cy)
        keep = ((tx + r) ** 2 + ty * ty <= reach * reach) & (np.abs(delta) <= sweep)
        self.delta, self.entering = delta[keep], entering[keep]
        self.tx, self.ty = tx[keep], ty[keep]

    def area(self, delta: float, points) -> list:
        """``(area, centroid)`` of the overlap near each of ``points`` ((2,) m,
        this frame) with the driven gear turned by ``delta``."""
        pair = self.pair
        out = []
        for point in points:
            radius = _LOCAL_REL * pair.m
            while True:
                near1 = np.flatnonzero((self.mx1 - point[0]) ** 2 + (self.my1 - point[1]) ** 2
                                       <= radius * radius)
                # The driven pieces that turning by delta brings near the point.
                qx, qy = _turn(point[0], point[1], -delta)
                near2 = np.flatnonzero((self.mx2 - qx) ** 2 + (self.my2 - qy) ** 2 <= radius * radius)
                x2, y2 = _turn(self.x2[near2], self.y2[near2], delta)
                dx2, dy2 = _turn(self.dx2[near2], self.dy2[near2], delta)
                found = overlap_near(pair.driving, self.e1[near1], self.x1[near1], self.y1[near1],
                                      self.dx1[near1], self.dy1[near1], pair.driven, self.e2[near2],
                                      x2, y2, dx2, dy2)
                if found is not None or radius >= 4.0 * _LOCAL_REL * pair.m:
                    break
                radius *= 2.0
            if found is None:
                # The overlap reaches past the pieces near the point (not
                # seen on any pair checked): the whole outlines' boolean.
                found = (pair.boolean_area(delta, self), None)
            out.append(found)
        return out

    def first_touch(self, side: float):
        """The first turn to ``side`` (+1: counter-clockwise, onto the driving
        flanks; -1 onto the coasting flanks) at which the overlap exceeds the
        area tolerance, as the upper end of a bracket of the angle resolution
        (module notes); and the contacts there as ``(area, point)`` (pair frame).
        None where there is none within the sweep."""
        pair, m, r = self.pair, self.pair.m, self.r
        tol = MESHING_TOL.area_rel * m * m
        resolution = MESHING_TOL.angle_resolution_rel * m / r
        ahead = np.flatnonzero((side * self.delta >= 0.0) & (side * self.entering > 0.0))
        if not len(ahead):
            return None
        ahead = ahead[np.argsort(side * self.delta[ahead], kind="stable")]
        turns = side * self.delta[ahead]
        points = np.column_stack([self.tx[ahead], self.ty[ahead]])
        # Touches within a module of an earlier one belong to its contact.
        clusters = []
        done = [0]

        def open_upto(turn: float) -> list:
            while done[0] < len(turns) and turns[done[0]] <= turn:
                point = points[done[0]]
                if all(np.hypot(*(point - q)) > m for q in clusters):
                    clusters.append(point)
                done[0] += 1
            return clusters

        def overlap(turn: float):
            found = self.area(side * turn, open_upto(turn))
            return sum(a for a, _ in found), found

        start = float(turns[0])
        # Bracket the first turn at which the overlap exceeds the tolerance
        # between lo (not above it) and hi (above it), to the resolution.
        # Mostly the overlap grows fast enough that one resolution past the
        # first touch is already above; where it grows slowly (a corner
        # sliding over a flank) the next trial assumes it grows with the
        # square of the turn, as a corner's does, a tenth beyond (at most
        # eight times as far from the first touch).
        lo, hi = start, start + resolution
        if hi > self.sweep:
            return None
        total, found = overlap(hi)
        while total <= tol:
            if hi >= self.sweep:
                return None
            lo, below = hi, total
            grow = min(8.0, 1.1 * math.sqrt(tol / below)) if below > 0.0 else 2.0
            hi = min(self.sweep, max(start + grow * (hi - start), lo + resolution))
            total, found = overlap(hi)
        while hi - lo > resolution:
            # Try just below the top first: a good guess closes the bracket.
            mid = max((lo + hi) / 2.0, hi - resolution) if hi - lo < 4.0 * resolution else (lo + hi) / 2.0
            total_mid, found_mid = overlap(mid)
            if total_mid > tol:
                hi, found = mid, found_mid
            else:
                lo = mid
        contacts = [(a, (point if c is None else c) + np.array([pair.a, 0.0]))
                    for (a, c), point in zip(found, clusters) if a > 0.0]
        return side * hi, contacts

    def posed_vertices(self, delta: float) -> tuple[np.ndarray, np.ndarray]:
        """Both outlines' vertices near the window ((k, 2) m, pair frame), the
        driven gear turned by ``delta``."""
        nx, ny = _turn(self.w2x, self.w2y, delta)
        return (np.column_stack([self.w1x + self.pair.a, self.w1y]),
                np.column_stack([nx + self.pair.a, ny]))


class OutlinePair:
    """Both outlines, and what is searched at every pose (module notes).

    Each outline is stored in its own frame; a pose turns the driving gear
    by ``theta`` and the driven gear by ``-phi``.
    """

    def __init__(self, driving: CrossSection, driven: CrossSection, centre_distance_m: float,
                 module_m: float) -> None:
        self.a = centre_distance_m
        self.m = module_m
        self.piece_m = _PIECE_REL * module_m
        self.bin_m = _RADIUS_BIN_REL * module_m
        self.driving_section, self.driven_section = driving, driven
        self.driving = Outline(driving, self.piece_m)
        self.driven = Outline(driven, self.piece_m)
        self.driven_tree = cKDTree(np.column_stack([self.driven.px + self.driven.pdx / 2.0,
                                                    self.driven.py + self.driven.pdy / 2.0]))

    def posed(self, theta: float, phi: float) -> tuple[CrossSection, CrossSection]:
        return (self.driving_section.rotate(math.degrees(theta)),
                self.driven_section.rotate(-math.degrees(phi)).translate((self.a, 0.0)))

    def boolean_area(self, delta: float, pose: Pose) -> float:
        d1, d2 = self.posed(pose.theta, pose.phi - delta)
        return (d1 ^ d2).area()

    def overlap(self, theta: float, phi: float) -> float:
        """Area of the posed outlines' overlap, m^2: 0 when no edges cross
        and neither holds the other, else the boolean's."""
        one, two = self.driving, self.driven
        # Two pieces can only meet when their midpoints are within a piece
        # length; the driving pieces the driven outline can reach are taken
        # into the driven frame and paired with the driven pieces there.
        cx, cy = _turn(self.a, 0.0, -theta)
        mx, my = one.px + one.pdx / 2.0 - cx, one.py + one.pdy / 2.0 - cy
        lens = np.flatnonzero(mx * mx + my * my <= (two.reach_m + self.piece_m) ** 2)
        crossed = False
        if len(lens):
            sx, sy = _turn(mx[lens], my[lens], theta + phi)
            pairs = cKDTree(np.column_stack([sx, sy])).sparse_distance_matrix(
                self.driven_tree, self.piece_m, output_type="ndarray")
            if len(pairs):
                i, j = lens[pairs["i"]], pairs["j"]
                ax, ay = _turn(one.px[i] - cx, one.py[i] - cy, theta + phi)
                adx, ady = _turn(one.pdx[i], one.pdy[i], theta + phi)
                crossed = bool(np.any(_crossing(ax, ay, adx, ady, two.px[j], two.py[j],
                                                two.pdx[j], two.pdy[j])))
        if not crossed:
            # Without crossing edges the outlines are apart unless one holds the other.
            qx, qy = _turn(two.x[0], two.y[0], -phi)
            qx, qy = _turn(qx + self.a, qy, -theta)
            rx, ry = _turn(one.x[0], one.y[0], theta)
            rx, ry = _turn(rx - self.a, ry, phi)
            if not (one.contains(qx, qy) or two.contains(rx, ry)):
                return 0.0
        d1, d2 = self.posed(theta, phi)
        return (d1 ^ d2).area()

    def contact(self, theta: float, phi: float, r: float, reach: float, half_pitch: float):
        """``(drive, coast, contacts, pose)``: the first touches turning the
        driven gear either way within ``half_pitch`` (rad; None where there
        is none), the contacts at ``drive``, and the pose searched."""
        sweep = min(half_pitch, _FIRST_SWEEP * half_pitch)
        while True:
            pose = Pose(self, theta, phi, r, reach, sweep)
            drive, coast = pose.first_touch(1.0), pose.first_touch(-1.0)
            if (drive is not None and coast is not None) or sweep >= half_pitch:
                break
            sweep = half_pitch
        return (None if drive is None else drive[0], None if coast is None else coast[0],
                [] if drive is None else drive[1], pose)
