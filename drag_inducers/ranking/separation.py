"""Torque uncertainty from a C_d's uncertainty, and which designs it cannot tell apart.

Propagation.  Every torque model of spec section 6
(``drag_inducers.ranking.torque``) is ``tau = C_d G``, where ``G`` does not depend
on C_d: ``q = N 0.5 rho C_d`` times a moment of the outline at the
operating point (``(omega L)^2 A L``, ``omega^2 M_3``, ``U_avg^2 A R``), and
the mass-averaged model's ``U_avg = omega M_2 / M_1`` and ``R = M_2 / M_1``
are ratios of outline moments.  So every torque is linear in C_d, and
``[C_d - u, C_d + u]`` maps exactly (no linearisation) onto
``[tau - u_tau, tau + u_tau]`` with ``u_tau = tau u / C_d``: each model's
torque has the relative uncertainty of the C_d.  A test pins the linearity
for every :class:`~drag_inducers.ranking.torque.TorqueModel`.

Separation.  A design's torque interval is ``[tau - u_tau, tau + u_tau]``;
two designs are *not separated* when their intervals overlap,
``|tau_i - tau_j| <= u_i + u_j`` (intervals that touch count as
overlapping).  A design whose C_d has no stated uncertainty (a catalogue
value, one typed into a study file) is neither separated nor not: it is left
out of every count here.

Scale: nothing is quadratic in the number ``n`` of designs.  Each design's
count of overlaps is exact by two sorted searches (``O(n log n)``); the
names listed per design are those among its ``listed_max`` neighbours in
rank on either side (``O(n listed_max)``), which is all of them in a
ranking of up to ``listed_max + 1`` designs; the pairs themselves are
enumerated only on request and within a budget.  SI throughout; torques
in N m.
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "PAIR_BUDGET",
    "overlap_counts",
    "overlap_listing",
    "overlapping_pairs",
    "pair_count",
    "torque_uncertainty_Nm",
]

#: Most overlapping pairs :func:`overlapping_pairs` enumerates (two int64
#: arrays of this length take 32 MB); beyond it the pairs are counted, not listed.
PAIR_BUDGET = 2_000_000


def torque_uncertainty_Nm(torque_Nm: float | None, cd: float | None, cd_uncertainty: float | None) -> float | None:
    """``tau u / C_d``: the uncertainty of a torque linear in C_d (see the module notes), N m.

    None when any input is None (an unranked design, a C_d of unknown uncertainty).
    """
    if torque_Nm is None or cd is None or cd_uncertainty is None:
        return None
    return float(torque_Nm) * float(cd_uncertainty) / float(cd)


def _bounds(torque, uncertainty) -> tuple[np.ndarray, np.ndarray]:
    """``(lo, hi)`` of the intervals, refusing arrays of other shapes or bad values."""
    t = np.asarray(torque, float)
    u = np.asarray(uncertainty, float)
    if t.ndim != 1 or t.shape != u.shape:
        raise ValueError(f"torque and uncertainty must be (n,) arrays of the same n, got shapes {t.shape} "
                         f"and {u.shape}")
    if not (np.all(np.isfinite(t)) and np.all(np.isfinite(u)) and np.all(u >= 0)):
        raise ValueError("torques must be finite and uncertainties finite and not negative")
    return t - u, t + u


def overlap_counts(torque, uncertainty) -> np.ndarray:
    """How many other intervals each interval ``[t - u, t + u]`` overlaps.

    Parameters
    ----------
    torque, uncertainty : (n,) float
        Centres and half-widths (``u >= 0``).

    Returns
    -------
    (n,) int
        ``c[i] = #{j != i : lo_j <= hi_i and lo_i <= hi_j}``; their sum is
        twice the number of overlapping pairs.

    Notes
    -----
    The intervals lying wholly below ``i`` (``hi_j < lo_i``) are a subset of
    those starting at or below its top (``lo_j <= hi_i``, since
    ``lo_j <= hi_j``), so the overlaps are the difference of the two counts,
    less ``i`` itself: two sorted searches, ``O(n log n)``.
    """
    lo, hi = _bounds(torque, uncertainty)
    starting = np.searchsorted(np.sort(lo), hi, "right")
    below = np.searchsorted(np.sort(hi), lo, "left")
    return (starting - below - 1).astype(np.int64)


def overlap_listing(torque, uncertainty, listed_max: int) -> tuple[np.ndarray, list[list[int]]]:
    """Each interval's overlap count and the intervals it overlaps among its neighbours in rank.

    Parameters
    ----------
    torque, uncertainty : (n,) float
        In rank order (the largest torque first, as a ranking lists them).
    listed_max : int
        Most partners listed per interval, and how far in rank a partner is
        looked for: up to ``listed_max`` places above and below.

    Returns
    -------
    counts : (n,) int
        All the intervals each overlaps (:func:`overlap_counts`), listed or not.
    listed : list of n lists of int
        For each interval, the positions of the overlapping intervals
        nearest to it in rank, at most ``listed_max`` of them and none
        farther than ``listed_max`` places, in rank order.  All of them when
        ``n <= listed_max + 1``; otherwise ``counts`` tells how many more
        there are.

    Notes
    -----
    Each offset ``k = 1 .. listed_max`` compares every position ``p`` with
    ``p + k`` at once; the hits are sorted by design and offset and the
    first ``listed_max`` of each design kept: ``O(n listed_max)`` in numpy.
    """
    lo, hi = _bounds(torque, uncertainty)
    counts = overlap_counts(torque, uncertainty)
    n = len(lo)
    reach = max(int(listed_max), 0)
    designs, partners, offsets = [], [], []
    for k in range(1, min(reach, n - 1) + 1):
        upper = np.arange(n - k)
        hit = (lo[upper] <= hi[upper + k]) & (lo[upper + k] <= hi[upper])
        upper = upper[hit]
        designs += [upper, upper + k]
        partners += [upper + k, upper]
        offsets.append(np.full(2 * len(upper), k))
    if not designs:
        return counts, [[] for _ in range(n)]
    design, partner, offset = (np.concatenate(parts) for parts in (designs, partners, offsets))
    # Per design, the nearest partners first (ties above before below), then
    # the first ``reach`` of each design's run, put back in rank order.
    order = np.lexsort((partner, offset, design))
    design, partner = design[order], partner[order]
    place = np.arange(len(design)) - np.searchsorted(design, design, "left")
    keep = place < reach
    design, partner = design[keep], partner[keep]
    order = np.lexsort((partner, design))
    design, partner = design[order], partner[order]
    bounds = np.searchsorted(design, np.arange(n + 1), "left")
    listed = partner.tolist()
    return counts, [listed[bounds[i]:bounds[i + 1]] for i in range(n)]


def overlapping_pairs(torque, uncertainty, budget: int = PAIR_BUDGET) -> tuple[np.ndarray, np.ndarray] | None:
    """Every overlapping pair of intervals, or None when there are more than ``budget``.

    Returns
    -------
    (first, second) : two (m,) int arrays or None
        Positions of the two intervals of each of the ``m`` pairs, each pair
        once.

    Notes
    -----
    In the order of the lower ends, the intervals ``i`` overlaps among the
    later ones are exactly the run up to the last ``j`` with
    ``lo_j <= hi_i`` (a later one has ``lo_i <= lo_j <= hi_j``); the runs'
    lengths are summed before any pair is made, so the budget is checked in
    ``O(n log n)``.
    """
    lo, hi = _bounds(torque, uncertainty)
    n = len(lo)
    order = np.argsort(lo, kind="stable")
    lo_sorted, hi_sorted = lo[order], hi[order]
    ends = np.searchsorted(lo_sorted, hi_sorted, "right")
    lengths = np.maximum(ends - np.arange(n) - 1, 0)
    total = int(lengths.sum())
    if total > budget:
        return None
    first = np.repeat(np.arange(n), lengths)
    starts = np.cumsum(lengths) - lengths
    second = first + 1 + (np.arange(total) - np.repeat(starts, lengths))
    return order[first], order[second]


def pair_count(n: int) -> int:
    """``n (n - 1) / 2``, the pairs of ``n`` items."""
    return n * (n - 1) // 2 if n > 1 else 0

