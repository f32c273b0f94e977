"""How far a model's ranking agrees with a measured one.

:func:`compare_rankings` sets a model's torques against measured ones (the
rig's, spec section 7) over the designs both have: Spearman's rank
correlation, the pairs the model orders the other way round, and the
designs each puts at the same place.  Ranks are competition ranks
(:func:`competition_ranks`: rank 1 for the largest torque, equal torques
within :data:`TIE_REL_TOL` share a rank and the next rank skips,
"1, 2, 2, 4").

Scale: nothing here is quadratic in the number ``n`` of designs.  Ranks and
Spearman's rho are sorts, the discordant pairs a vectorised merge count
(``O(n log^2 n)``), and a comparison lists only its first
:data:`LISTED_MAX` discordant pairs (it counts all of them).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from drag_inducers.ranking.rows import CFD_METRIC, DEFAULT_METRIC, check_metric, metric_words
from drag_inducers.ranking.separation import overlap_counts, overlapping_pairs, pair_count

__all__ = [
    "LISTED_MAX",
    "TIE_REL_TOL",
    "RankComparison",
    "compare_rankings",
    "competition_ranks",
    "listing",
    "spearman_rho",
]

#: Two torques closer than this share of the larger are equal (one rank, no
#: order in a comparison).  The same DI in both connection styles can give
#: torques that differ only by round-off: the point model never sees the style,
#: and for n >= 3 ribs the n-fold symmetry makes the polygon's second moment
#: the same in every direction, so the mass-averaged-velocity model does not
#: either (nor, for n >= 4, the distributed one, whose third moment vanishes).
TIE_REL_TOL = 1e-9

#: Most discordant pairs a :class:`RankComparison` lists, and most names its
#: summary spells out per list; it counts all of them.
LISTED_MAX = 20


def listing(names, limit: int = LISTED_MAX) -> str:
    """``names`` joined by commas, the first ``limit`` of them and "and N more"."""
    names = list(names)
    shown = ", ".join(names[:limit])
    if len(names) > limit:
        shown += f" and {len(names) - limit:,} more"
    return shown


def _tied(a: float, b: float) -> bool:
    """``a`` and ``b`` are equal within :data:`TIE_REL_TOL`."""
    return abs(a - b) <= TIE_REL_TOL * max(abs(a), abs(b))


def _tie_starts(descending: np.ndarray) -> np.ndarray:
    """Where each group of tied values starts, in values sorted from the largest down.

    A value joins the group before it when it is tied (within
    :data:`TIE_REL_TOL`) with that group's first, largest value.  Neighbours
    that are not even tied with each other start groups, so the rule is
    applied one value at a time only along runs of near-equal neighbours.

    Returns
    -------
    (n,) bool
        True where a group starts.
    """
    values = np.asarray(descending, float)
    starts = np.ones(len(values), bool)
    if len(values) < 2:
        return starts
    before, after = values[:-1], values[1:]
    close = np.abs(before - after) <= TIE_REL_TOL * np.maximum(np.abs(before), np.abs(after))
    if not close.any():
        return starts
    first = 0
    for k in (np.flatnonzero(close) + 1).tolist():
        if starts[k - 1]:
            first = k - 1
        starts[k] = not _tied(float(values[k]), float(values[first]))
    return starts


def _group_bounds(starts: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Group index of each position, and each group's first and last position."""
    group = np.cumsum(starts) - 1
    first = np.flatnonzero(starts)
    last = np.append(first[1:], len(starts)) - 1
    return group, first, last


def _average_ranks(values: np.ndarray) -> np.ndarray:
    """Ranks 1..n of ``values`` from the largest down; ties (within
    :data:`TIE_REL_TOL` of a group's largest value) get their mean rank."""
    values = np.asarray(values, float)
    order = np.argsort(-values, kind="stable")
    group, first, last = _group_bounds(_tie_starts(values[order]))
    ranks = np.empty(len(values), float)
    ranks[order] = (0.5 * (first + last) + 1.0)[group]
    return ranks


def competition_ranks(values: Mapping[str, float]) -> dict[str, int]:
    """Rank 1 for the largest value; values tied (within :data:`TIE_REL_TOL` of
    their group's largest) share the group's rank, and the next rank skips."""
    names = list(values)
    if not names:
        return {}
    numbers_ = np.fromiter((values[name] for name in names), float, len(names))
    order = np.argsort(-numbers_, kind="stable")
    group, first, _ = _group_bounds(_tie_starts(numbers_[order]))
    rank = (first + 1)[group]
    return {names[i]: r for i, r in zip(order.tolist(), rank.tolist())}


def spearman_rho(x, y) -> float | None:
    """Spearman rank correlation of two samples of the same designs.

    The Pearson correlation of their ranks, tied values (within
    :data:`TIE_REL_TOL`) taking their mean rank; without ties it equals
    ``1 - 6 sum d^2 / (n (n^2 - 1))``.  Vectorised: a sort per sample.

    Parameters
    ----------
    x, y : (n,) float
        Two measures of the same ``n >= 2`` items, in the same order.

    Returns
    -------
    float or None
        In [-1, 1]; ``None`` when one sample is all ties (no order at all).
    """
    x = np.asarray(x, float)
    y = np.asarray(y, float)
    if x.ndim != 1 or x.shape != y.shape or len(x) < 2:
        raise ValueError(f"x and y must be (n,) arrays of the same n >= 2, got shapes {x.shape} and {y.shape}")
    rx, ry = _average_ranks(x), _average_ranks(y)
    dx, dy = rx - rx.mean(), ry - ry.mean()
    norm = math.sqrt(float(dx @ dx) * float(dy @ dy))
    if norm == 0.0:
        return None
    return max(-1.0, min(1.0, float(dx @ dy) / norm))


def _smaller_later(values: np.ndarray) -> np.ndarray:
    """For each position, how many later positions hold a smaller value.

    A bottom-up merge count, vectorised: at the level of blocks of size
    ``s``, each element of a left block counts the smaller elements of the
    right block beside it, all blocks at once (the right blocks' values,
    offset by their block number, are sorted once and searched).  Every pair
    of positions meets at exactly one level, so the sums over the
    ``ceil(log2 n)`` levels are the counts; ``O(n log^2 n)`` in numpy.
    """
    values = np.asarray(values, np.int64)
    n = len(values)
    counts = np.zeros(n, np.int64)
    if n < 2:
        return counts
    shifted = values - values.min()
    span = int(shifted.max()) + 1
    position = np.arange(n)
    size = 1
    while size < n:
        pair = position // (2 * size)
        right = (position // size) % 2 == 1
        keys = np.sort(pair[right] * span + shifted[right])
        left = ~right
        base = pair[left] * span
        counts[left] += (np.searchsorted(keys, base + shifted[left], "left")
                         - np.searchsorted(keys, base, "left"))
        size *= 2
    return counts


def _discordant_counts(measured_rank, model_rank) -> np.ndarray:
    """Per item, how many items the measurement puts strictly below it and the
    model strictly above it.

    Parameters
    ----------
    measured_rank, model_rank : (n,) int
        Competition ranks of the same ``n`` items.

    Returns
    -------
    (n,) int
        ``c[i] = #{j : measured_rank[j] > measured_rank[i], model_rank[j] < model_rank[i]}``;
        their sum is the number of discordant pairs.  The items are put in
        measured order, measured ties by model rank (so no measured tie is
        counted) and :func:`_smaller_later` counts, ``O(n log^2 n)``.
    """
    measured = np.asarray(measured_rank, np.int64)
    model = np.asarray(model_rank, np.int64)
    order = np.lexsort((model, measured))
    counts = np.empty(len(model), np.int64)
    counts[order] = _smaller_later(model[order])
    return counts


@dataclass(frozen=True)
class RankComparison:
    """A model ranking set against a measured one, over the designs both have.

    Attributes
    ----------
    metric : str
        The model's metric (``"tau_amv"``).
    designs : tuple of str
        The designs compared, in measured order (largest torque first).
    model_rank, measured_rank : dict of str to int
        Ranks among the compared designs (1 = largest).
    spearman_rho : float or None
        Spearman rank correlation of model and measured torques.
    n_pairs : int
        ``n (n - 1) / 2``.
    n_discordant : int
        Pairs the model orders the other way round from the measurement.  A
        pair that shares a rank in one of the two orders (equal within
        :data:`TIE_REL_TOL`) is not discordant.
    discordant_pairs : tuple of (str, str)
        The first :data:`LISTED_MAX` of them, each as (measured higher,
        measured lower), in measured order of the first design, then of the
        second.
    same_place : tuple of str
        Designs at the same rank in both orders, in measured order.
    moved : tuple of str
        The other designs, in measured order.
    n_with_uncertainty : int
        Compared designs whose model torque has a stated uncertainty; the
        counts below are over the pairs of these
        (``drag_inducers.ranking.separation``).  0 when none has one.
    n_not_separated : int or None
        Pairs of them whose torque intervals overlap: the model cannot tell
        which is larger.  None when no design has an uncertainty.
    n_discordant_not_separated : int or None
        Discordant pairs among those; None when no design has an
        uncertainty or when more than
        :data:`~drag_inducers.ranking.separation.PAIR_BUDGET` pairs overlap (they are
        then counted, not examined).
    discordant_not_separated : tuple of bool
        For each listed discordant pair, whether its intervals overlap
        (False also when one of the two has no uncertainty).
    """

    metric: str
    designs: tuple[str, ...]
    model_rank: dict
    measured_rank: dict
    spearman_rho: float | None
    n_pairs: int
    n_discordant: int
    discordant_pairs: tuple[tuple[str, str], ...]
    same_place: tuple[str, ...]
    moved: tuple[str, ...]
    n_with_uncertainty: int = 0
    n_not_separated: int | None = None
    n_discordant_not_separated: int | None = None
    discordant_not_separated: tuple[bool, ...] = ()

    @property
    def n_pairs_with_uncertainty(self) -> int:
        """Pairs of the designs with an uncertainty: those the separation counts cover."""
        return pair_count(self.n_with_uncertainty)

    @property
    def agrees(self) -> bool:
        """The model orders every pair as the measurement does."""
        return self.n_discordant == 0

    def summary(self) -> str:
        """One paragraph a report can print; long lists name their first
        :data:`LISTED_MAX` items and count the rest."""
        name = metric_words(self.metric)
        who = "the CFD" if self.metric == CFD_METRIC else "the model"
        rho = "undefined" if self.spearman_rho is None else f"{self.spearman_rho:.3f}"
        head = (f"The {name} against the measurement, {len(self.designs):,} designs: "
                f"Spearman rho = {rho}; ")
        if not self.n_discordant:
            head += f"all {self.n_pairs:,} pairs ordered alike."
        else:
            marks = self.discordant_not_separated or (False,) * len(self.discordant_pairs)
            pairs = ", ".join(f"{low} above {high}" + (" (not separated)" if close else "")
                              for (high, low), close in zip(self.discordant_pairs, marks))
            if self.n_discordant > len(self.discordant_pairs):
                pairs += f" and {self.n_discordant - len(self.discordant_pairs):,} more"
            head += (f"{self.n_discordant:,} of {self.n_pairs:,} pairs ordered differently "
                     f"({who} puts {pairs}).")
        head += self.separation_summary()
        agree = listing(f"{d} ({self.measured_rank[d]})" for d in self.same_place) or "none"
        text = f"{head} Agrees on {agree}"
        if self.moved:
            label = "cfd" if self.metric == CFD_METRIC else "model"
            disagree = listing(f"{d} ({label} {self.model_rank[d]}, measured {self.measured_rank[d]})"
                                for d in self.moved)
            text += f"; disagrees on {disagree}"
        return text + "."

    def separation_summary(self) -> str:
        """The sentence on the pairs the uncertainty cannot separate (empty when no design has one)."""
        if self.n_not_separated is None:
            return ""
        known = self.n_pairs_with_uncertainty
        text = (f" Within the torque uncertainty, {self.n_not_separated:,} of "
                f"{known:,} pairs are not separated (their intervals overlap)")
        if self.n_discordant:
            if self.n_discordant_not_separated is None:
                text += ", the discordant ones among them not counted (too many overlapping pairs)"
            else:
                text += (f", {self.n_discordant_not_separated:,} of the {self.n_discordant:,} discordant "
                         "pairs among them")
        unknown = self.n_pairs - known
        if unknown:
            missing = len(self.designs) - self.n_with_uncertainty
            whose = "torque" if self.metric == CFD_METRIC else "C_d"
            text += (f"; {unknown:,} pairs involve a design whose {whose} has no stated uncertainty "
                     f"({missing:,} design{'s' if missing != 1 else ''})")
        return text + "."

    def to_record(self) -> dict:
        return {"metric": self.metric, "designs": list(self.designs),
                "model_rank": dict(self.model_rank), "measured_rank": dict(self.measured_rank),
                "spearman_rho": self.spearman_rho, "n_pairs": self.n_pairs,
                "n_discordant_pairs": self.n_discordant,
                "discordant_pairs": [list(pair) for pair in self.discordant_pairs],
                "discordant_pairs_listed_max": LISTED_MAX,
                "same_place": list(self.same_place), "moved": list(self.moved),
                "agrees": self.agrees, "designs_with_uncertainty": self.n_with_uncertainty,
                "pairs_with_uncertainty": self.n_pairs_with_uncertainty,
                "not_separated_pairs": self.n_not_separated,
                "discordant_not_separated_pairs": self.n_discordant_not_separated,
                "discordant_pairs_not_separated": list(self.discordant_not_separated),
                "text": self.summary()}


def compare_rankings(model_Nm: Mapping[str, float], measured_Nm: Mapping[str, float],
                     metric: str = DEFAULT_METRIC,
                     uncertainty_Nm: Mapping[str, float | None] | None = None) -> RankComparison:
    """Set a model's torques against measured ones, over the designs in both.

    ``O(n log n)`` in the number of designs compared (and, with
    uncertainties, in the pairs that overlap, up to
    :data:`~drag_inducers.ranking.separation.PAIR_BUDGET`).

    Parameters
    ----------
    model_Nm, measured_Nm : mapping of str to float
        Design name -> torque, N m (any common scale works: only the orders
        matter).
    metric : str
        Label of the model (one of ``drag_inducers.ranking.rows.RANK_METRICS``).
    uncertainty_Nm : mapping of str to float or None, optional
        Design name -> uncertainty of its model torque, N m (in the scale of
        ``model_Nm``); a design missing or None has none.  Adds the counts of
        the pairs the uncertainty cannot separate.

    Raises
    ------
    ValueError
        If fewer than two designs are in both.
    """
    names = [name for name in measured_Nm if name in model_Nm]
    if len(names) < 2:
        shown = listing(names) or "none"
        raise ValueError(f"a ranking comparison needs two designs in both, got {len(names)} ({shown})")
    model = {n: float(model_Nm[n]) for n in names}
    measured = {n: float(measured_Nm[n]) for n in names}
    model_rank = competition_ranks(model)
    measured_rank = competition_ranks(measured)
    ordered = sorted(names, key=lambda n: (measured_rank[n], n))
    by_measured = np.array([measured_rank[n] for n in ordered])
    by_model = np.array([model_rank[n] for n in ordered])
    counts = _discordant_counts(by_measured, by_model)
    listed: list[tuple[str, str]] = []
    for i in np.flatnonzero(counts).tolist():
        below = np.flatnonzero((by_measured[i + 1:] > by_measured[i]) & (by_model[i + 1:] < by_model[i]))
        listed += [(ordered[i], ordered[i + 1 + j]) for j in below[:LISTED_MAX - len(listed)].tolist()]
        if len(listed) >= LISTED_MAX:
            break
    rho = spearman_rho([model[n] for n in ordered], [measured[n] for n in ordered])
    same = tuple(n for n in ordered if model_rank[n] == measured_rank[n])
    moved = tuple(n for n in ordered if model_rank[n] != measured_rank[n])
    separation = _separation(ordered, model, measured_rank, model_rank, uncertainty_Nm or {}, listed)
    return RankComparison(metric=check_metric(metric), designs=tuple(ordered), model_rank=model_rank,
                          measured_rank=measured_rank, spearman_rho=rho,
                          n_pairs=pair_count(len(names)), n_discordant=int(counts.sum()),
                          discordant_pairs=tuple(listed), same_place=same, moved=moved, **separation)


def _separation(ordered: list[str], model: dict, measured_rank: dict, model_rank: dict,
                uncertainty_Nm: Mapping[str, float | None], listed: list[tuple[str, str]]) -> dict:
    """The separation fields of a :class:`RankComparison` (see there)."""
    spread = {n: float(uncertainty_Nm[n]) for n in ordered if uncertainty_Nm.get(n) is not None}
    if not spread:
        return {}
    known = list(spread)
    torque = np.array([model[n] for n in known])
    width = np.array([spread[n] for n in known])
    not_separated = int(overlap_counts(torque, width).sum()) // 2
    discordant = None
    pairs = overlapping_pairs(torque, width)
    if pairs is not None:
        first, second = pairs
        measured = np.array([measured_rank[n] for n in known])
        modelled = np.array([model_rank[n] for n in known])
        discordant = int(np.count_nonzero((measured[first] - measured[second])
                                          * (modelled[first] - modelled[second]) < 0))

    def overlap(a: str, b: str) -> bool:
        # The comparisons of drag_inducers.ranking.separation, so that a pair reads the same here and there.
        return (a in spread and b in spread and model[a] - spread[a] <= model[b] + spread[b]
                and model[b] - spread[b] <= model[a] + spread[a])

    return {"n_with_uncertainty": len(known), "n_not_separated": not_separated,
            "n_discordant_not_separated": discordant,
            "discordant_not_separated": tuple(overlap(a, b) for a, b in listed)}

