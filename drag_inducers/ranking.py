"""Ranking DI designs by their drag torque on the spinning tail.

One :class:`RankRow` per design (its frame, connection style and C_d, where
the C_d came from, and the status of the stage that made it) goes in with an
:class:`OperatingPoint`; :func:`rank_designs` gives each design its frontal
area, its torque by the three models of spec section 6 (``tail_torques``),
its balancing angle, and its rank by one of them.

Choices, stated once:

* The default metric is ``tau_amv``, the mass-averaged-velocity torque: the
  spec (section 6) reports it cut the mean error of the analytical estimates
  against the rig from 14.4 % to 6.6 %, so it is the best stand-in for the
  torque a design really gives.
* Rank 1 is the largest torque.  Equal torques (within :data:`TIE_REL_TOL`)
  share a rank, and the next rank skips ("1, 2, 2, 4"); the listing breaks
  such ties by name.
* Rows whose status is not one of :data:`RANKABLE_STATUSES` (a failed or
  unfinished CFD case, a row without C_d) keep their status and get no torque
  and no rank.  ``not_converged`` is ranked: the case reached its iteration
  cap and its C_d is the mean of the last window; the status column shows it.
* The balancing angle is that of the metric's torque (the one the rank is
  by); the record holds it for every model too.
* Measured torques, when given, add to each design the measurement, its
  effective C_d (the point model inverted) and each model's relative error
  ``(model - measured) / measured``; :func:`compare_rankings` sets the model
  ranking against the measured one.
* A C_d must be a finite number in (0, 10] (``geomtools.validate.MAX_CD``),
  a measured torque a positive finite one; an operating point at which a
  design's torques are not positive finite numbers (an overflow) is refused.

Scale: nothing here is quadratic in the number ``n`` of designs.  The
torques of every design are computed at once (:func:`_batch_torques`: the
placed outlines' moments ``int l^k w(l) dl`` by Green's theorem, the closed
forms of ``drag_inducers.torque.polygon_torques``); ranks and Spearman's rho
are sorts, the discordant pairs a vectorised merge count (``O(n log^2 n)``),
and a comparison lists only its first :data:`LISTED_MAX` discordant pairs
(it counts all of them).  :func:`plot_ranking` draws the top
:data:`PLOT_MAX_DESIGNS` designs.

Everything here is pure but :func:`write_ranking_csv` and :func:`plot_ranking`.
SI throughout; torques in N m.
"""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from drag_inducers.frame import FrameDesign, rim_vertex_coefficients
from drag_inducers.layout import ConnectionStyle, placement_angle_rad, radial_extent_m
from drag_inducers.torque import (
    MAX_DI_COUNT,
    RHO_AIR_KG_PER_M3,
    max_balance_angle_deg,
    tail_torques,
)
from geomtools.errors import InvalidDesign
from geomtools.export import atomic_write_bytes, atomic_write_text
from geomtools.validate import MAX_CD, require_cd, require_count, require_positive

__all__ = [
    "AREA_REL_TOL",
    "CSV_COLUMNS",
    "DEFAULT_METRIC",
    "LISTED_MAX",
    "MAX_CD",
    "METRICS",
    "MODEL_KEYS",
    "MODEL_NAMES",
    "PLOT_MAX_DESIGNS",
    "RANKABLE_STATUSES",
    "TIE_REL_TOL",
    "DesignTorques",
    "OperatingPoint",
    "RankComparison",
    "RankRow",
    "RankedDesign",
    "Ranking",
    "chart_record",
    "compare_rankings",
    "plot_ranking",
    "rank_designs",
    "ranking_csv",
    "spearman_rho",
    "write_ranking_csv",
]

#: Ranking metrics: the torque of each model of spec section 6.
METRICS = ("tau_point", "tau_distributed", "tau_amv")
DEFAULT_METRIC = "tau_amv"

#: Metric -> the model's short name (the keys of ``max_balance_angle_by_model_deg``).
MODEL_KEYS = {"tau_point": "point", "tau_distributed": "distributed", "tau_amv": "amv"}
#: Metric -> the model's name in words.
MODEL_NAMES = {"tau_point": "point", "tau_distributed": "distributed",
               "tau_amv": "mass-averaged velocity"}

#: Statuses whose C_d is ranked: a C_d given by hand or from a table (``ok``)
#: and CFD cases that finished (``converged``, ``not_converged``).
RANKABLE_STATUSES = frozenset({"ok", "converged", "not_converged"})

#: Largest relative difference allowed between the area a C_d refers to and
#: the frame's frontal area, which the torque models use.  A CFD case or a
#: table rounds the area; a C_d referred to another area would need a
#: rescaling the user should decide on, so it is refused rather than guessed.
AREA_REL_TOL = 0.01

#: Two torques closer than this share of the larger are equal (one rank, no
#: order in a comparison).  The same DI in both connection styles can give
#: torques that differ only by round-off: the point model never sees the style,
#: and for n >= 3 ribs the n-fold symmetry makes the polygon's second moment
#: the same in every direction, so the mass-averaged-velocity model does not
#: either (nor, for n >= 4, the distributed one, whose third moment vanishes).
TIE_REL_TOL = 1e-9

#: Columns of ``ranking.csv``, in order.
CSV_COLUMNS = ("design", "status", "frontal_area_m2", "cd", "cd_source", "tau_point_Nm",
               "tau_distributed_Nm", "tau_amv_Nm", "max_balance_angle_deg", "rank")

#: Most designs :func:`plot_ranking` draws (the top ones by rank): four bars
#: each stay readable on one chart, and a chart of thousands would take
#: minutes to draw and show nothing.
PLOT_MAX_DESIGNS = 20

#: Most discordant pairs a :class:`RankComparison` lists, and most names its
#: summary spells out per list; it counts all of them.
LISTED_MAX = 20


def _check_metric(metric) -> str:
    if metric not in METRICS:
        raise InvalidDesign("metric", f"ranking metric must be one of {', '.join(METRICS)}, got {metric!r}")
    return metric


def _check_count(count) -> int:
    return require_count("count", count, "DI count", 1, MAX_DI_COUNT)


def _listing(names, limit: int = LISTED_MAX) -> str:
    """``names`` joined by commas, the first ``limit`` of them and "and N more"."""
    names = list(names)
    shown = ", ".join(names[:limit])
    if len(names) > limit:
        shown += f" and {len(names) - limit:,} more"
    return shown


@dataclass(frozen=True)
class OperatingPoint:
    """Where the tail runs: speed, DI radius, DI count, air, and the pendulum.

    Parameters
    ----------
    omega_rad_per_s : float
        Tail speed, rad/s.
    tail_radius_m : float
        Distance ``L`` of each DI centre from the rotation axis, m.
    count : int
        Number of identical DIs on the tail (two on the rig).
    rho_kg_per_m3 : float
        Air density.
    pendulum_moment_Nm : float, optional
        Gravity moment ``M_g`` of the pendulum at horizontal; adds the
        balancing angle ``asin(tau / M_g)`` to every ranked design.

    Raises
    ------
    InvalidDesign
        For a value that is not a positive finite number (a count that is
        not an integer from 1 to ``drag_inducers.torque.MAX_DI_COUNT``), the
        field named as here.
    """

    omega_rad_per_s: float
    tail_radius_m: float = 0.05
    count: int = 2
    rho_kg_per_m3: float = RHO_AIR_KG_PER_M3
    pendulum_moment_Nm: float | None = None

    def __post_init__(self):
        set_ = object.__setattr__
        set_(self, "omega_rad_per_s",
             require_positive("omega_rad_per_s", self.omega_rad_per_s, "tail speed omega", "rad/s"))
        set_(self, "tail_radius_m", require_positive("tail_radius_m", self.tail_radius_m, "tail radius L", "m"))
        set_(self, "count", _check_count(self.count))
        set_(self, "rho_kg_per_m3", require_positive("rho_kg_per_m3", self.rho_kg_per_m3, "air density", "kg/m^3"))
        if self.pendulum_moment_Nm is not None:
            set_(self, "pendulum_moment_Nm",
                 require_positive("pendulum_moment_Nm", self.pendulum_moment_Nm, "pendulum gravity moment", "N m"))

    def to_record(self) -> dict:
        return {"omega_rad_per_s": self.omega_rad_per_s, "tail_radius_m": self.tail_radius_m,
                "count": self.count, "rho_kg_per_m3": self.rho_kg_per_m3,
                "pendulum_moment_Nm": self.pendulum_moment_Nm}


@dataclass(frozen=True)
class RankRow:
    """One design going into the ranking.

    Parameters
    ----------
    design : str
        Design name, unique in a ranking (``"a.1"``).
    frame : FrameDesign
    style : ConnectionStyle or anything ``ConnectionStyle.parse`` reads
    cd : float or None
        Drag coefficient referred to the frame's frontal area, in
        ``(0, MAX_CD]``; required when ``status`` is rankable.
    cd_source : str
        Where the C_d came from (``"cfd (ci preset)"``, ``"csv"``).
    status : str
        ``"ok"``, a CFD case state (``converged``, ``not_converged``,
        ``failed``, ``pending``, ``running``) or another word for a row
        that is not ranked (``"no_cd"``).
    reference_area_m2 : float, optional
        Area the C_d refers to, if the source states it; it must agree with
        the frame's frontal area within :data:`AREA_REL_TOL`.
    reason : str, optional
        Why the row is not ranked (a failed case's reason).
    origin : str, optional
        Where the row was read (a case folder, ``file.csv:3``).

    Raises
    ------
    InvalidDesign
        ``design`` for an empty name, ``frame`` for a frame that is not a
        ``FrameDesign``, ``style`` for an unknown style, ``status`` for an
        empty status, ``cd`` for a rankable row without a C_d or a C_d
        that is not a finite number in ``(0, MAX_CD]``,
        ``frontal_area_m2`` for a reference area that is not the frame's.
        Each message names the design.
    """

    design: str
    frame: FrameDesign
    style: ConnectionStyle
    cd: float | None
    cd_source: str
    status: str = "ok"
    reference_area_m2: float | None = None
    reason: str | None = None
    origin: str | None = None

    def __post_init__(self):
        if not isinstance(self.design, str) or not self.design.strip():
            raise InvalidDesign("design", f"design name must be a non-empty string, got {self.design!r}")
        object.__setattr__(self, "design", self.design.strip())
        who = f"design {self.design}"
        if not isinstance(self.frame, FrameDesign):
            raise InvalidDesign("frame", f"{who}: frame must be a FrameDesign, got {type(self.frame).__name__}")
        try:
            object.__setattr__(self, "style", ConnectionStyle.parse(self.style))
        except InvalidDesign as exc:
            raise InvalidDesign("style", f"{who}: {exc}") from exc
        if not isinstance(self.status, str) or not self.status.strip():
            raise InvalidDesign("status", f"{who}: status must be a non-empty string, got {self.status!r}")
        if self.cd is None:
            if self.rankable:
                raise InvalidDesign("cd", f"{who}: status {self.status!r} is ranked and needs a C_d, got none")
        else:
            try:
                object.__setattr__(self, "cd", require_cd("cd", self.cd, "drag coefficient C_d"))
            except InvalidDesign as exc:
                raise InvalidDesign("cd", f"{who}: {exc}") from exc
        if self.reference_area_m2 is not None:
            try:
                area = require_positive("frontal_area_m2", self.reference_area_m2, "reference area", "m^2")
            except InvalidDesign as exc:
                raise InvalidDesign("frontal_area_m2", f"{who}: {exc}") from exc
            frame_area = self.frame.frontal_area_m2
            if abs(area - frame_area) > AREA_REL_TOL * frame_area:
                raise InvalidDesign(
                    "frontal_area_m2",
                    f"{who}: its C_d refers to an area of {area * 1e4:.4g} cm^2 but the frame's frontal area "
                    f"is {frame_area * 1e4:.4g} cm^2 (they must agree within {AREA_REL_TOL:.0%}); "
                    "rescale the C_d to the frame's area or fix the area")
            object.__setattr__(self, "reference_area_m2", area)

    @property
    def rankable(self) -> bool:
        """The row's status is one whose C_d is ranked."""
        return self.status in RANKABLE_STATUSES


@dataclass(frozen=True)
class DesignTorques:
    """Every model's torque of one design at the operating point (SI).

    The figures of ``drag_inducers.torque.TorqueResult`` that a ranking
    needs, without the width profile.

    Attributes
    ----------
    area_m2 : float
        Frontal area of one DI, from its placed outline.
    radial_extent_m : (float, float)
        ``(L1, L0)``, inner and outer radius of the outline.
    tau_point_Nm, tau_distributed_Nm, tau_amv_Nm : float
        Point, distributed and mass-averaged-velocity torques of all DIs.
    u_mass_avg_m_per_s : float
        ``U_avg``.
    lever_arm_m : float
        ``R = U_avg / omega``, from the rotation axis.
    lever_arm_from_inner_edge_m : float
        ``R - L1``.
    max_balance_angle_by_model_deg : dict or None
        ``theta_max`` per model (``point``, ``distributed``, ``amv``), with a
        pendulum moment.
    """

    area_m2: float
    radial_extent_m: tuple[float, float]
    tau_point_Nm: float
    tau_distributed_Nm: float
    tau_amv_Nm: float
    u_mass_avg_m_per_s: float
    lever_arm_m: float
    lever_arm_from_inner_edge_m: float
    max_balance_angle_by_model_deg: dict | None = field(default=None, compare=False)


@dataclass(frozen=True)
class RankedDesign:
    """A design with its torques and its rank; torques ``None`` when not ranked.

    Attributes
    ----------
    row : RankRow
        The input.
    frontal_area_m2 : float
        Frontal area of one DI (the frame's hull).
    torques : DesignTorques or None
        Every model's torque at the operating point (``None`` if not ranked).
    metric : str
        The ranking metric.
    rank : int or None
        1 for the largest torque by the metric; ``None`` if not ranked.
    rank_by_metric : dict
        The rank this design would have by each metric (``None`` values if
        not ranked).
    max_balance_angle_deg : float or None
        Balancing angle of the metric's torque (needs a pendulum moment).
    measured_torque_Nm, cd_effective : float or None
        A measurement of this design and its effective C_d.
    rel_error : dict or None
        Metric -> ``(model - measured) / measured``, for a ranked design
        with a measurement.
    """

    row: RankRow
    frontal_area_m2: float
    torques: DesignTorques | None
    metric: str
    rank: int | None
    rank_by_metric: dict = field(default_factory=dict, compare=False)
    max_balance_angle_deg: float | None = None
    measured_torque_Nm: float | None = None
    cd_effective: float | None = None
    rel_error: dict | None = field(default=None, compare=False)

    @property
    def design(self) -> str:
        return self.row.design

    @property
    def status(self) -> str:
        return self.row.status

    @property
    def ranked(self) -> bool:
        return self.rank is not None

    def torque_Nm(self, metric: str) -> float | None:
        """The torque by ``metric`` (``"tau_amv"``), N m, or None if not ranked."""
        _check_metric(metric)
        return None if self.torques is None else getattr(self.torques, f"{metric}_Nm")

    def to_record(self) -> dict:
        """Plain-data record, SI with the unit in the keys; missing values are None."""
        t = self.torques
        frame = self.row.frame
        record = {
            "design": self.row.design,
            "status": self.row.status,
            "rank": self.rank,
            "metric": self.metric,
            "frontal_area_m2": self.frontal_area_m2,
            "cd": self.row.cd,
            "cd_source": self.row.cd_source,
            "tau_point_Nm": None if t is None else t.tau_point_Nm,
            "tau_distributed_Nm": None if t is None else t.tau_distributed_Nm,
            "tau_amv_Nm": None if t is None else t.tau_amv_Nm,
            "lever_arm_m": None if t is None else t.lever_arm_m,
            "u_mass_avg_m_per_s": None if t is None else t.u_mass_avg_m_per_s,
            "radial_extent_m": None if t is None else list(t.radial_extent_m),
            "max_balance_angle_deg": self.max_balance_angle_deg,
            "max_balance_angle_by_model_deg": (None if t is None or t.max_balance_angle_by_model_deg is None
                                               else dict(t.max_balance_angle_by_model_deg)),
            "rank_by_metric": dict(self.rank_by_metric),
            "measured_torque_Nm": self.measured_torque_Nm,
            "cd_effective": self.cd_effective,
            "rel_error_point": None if self.rel_error is None else self.rel_error["tau_point"],
            "rel_error_distributed": None if self.rel_error is None else self.rel_error["tau_distributed"],
            "rel_error_amv": None if self.rel_error is None else self.rel_error["tau_amv"],
            "n_ribs": int(frame.n_ribs),
            "rim_m": float(frame.rim_m),
            "frame_length_m": float(frame.frame_length_m),
            "section_diameter_m": float(frame.section_diameter_m),
            "style": int(self.row.style),
            "style_name": self.row.style.name.lower().replace("_", "-"),
            "reference_area_m2": self.row.reference_area_m2,
            "reason": self.row.reason,
            "origin": self.row.origin,
        }
        return record


# ---------------------------------------------------------------------------
# comparing two rankings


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


def _competition_ranks(values: Mapping[str, float]) -> dict[str, int]:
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

    @property
    def agrees(self) -> bool:
        """The model orders every pair as the measurement does."""
        return self.n_discordant == 0

    def summary(self) -> str:
        """One paragraph a report can print; long lists name their first
        :data:`LISTED_MAX` items and count the rest."""
        name = MODEL_NAMES.get(self.metric, self.metric)
        rho = "undefined" if self.spearman_rho is None else f"{self.spearman_rho:.3f}"
        head = (f"The {name} model against the measurement, {len(self.designs):,} designs: "
                f"Spearman rho = {rho}; ")
        if not self.n_discordant:
            head += f"all {self.n_pairs:,} pairs ordered alike."
        else:
            pairs = ", ".join(f"{low} above {high}" for high, low in self.discordant_pairs)
            if self.n_discordant > len(self.discordant_pairs):
                pairs += f" and {self.n_discordant - len(self.discordant_pairs):,} more"
            head += (f"{self.n_discordant:,} of {self.n_pairs:,} pairs ordered differently "
                     f"(the model puts {pairs}).")
        agree = _listing(f"{d} ({self.measured_rank[d]})" for d in self.same_place) or "none"
        text = f"{head} Agrees on {agree}"
        if self.moved:
            disagree = _listing(f"{d} (model {self.model_rank[d]}, measured {self.measured_rank[d]})"
                                for d in self.moved)
            text += f"; disagrees on {disagree}"
        return text + "."

    def to_record(self) -> dict:
        return {"metric": self.metric, "designs": list(self.designs),
                "model_rank": dict(self.model_rank), "measured_rank": dict(self.measured_rank),
                "spearman_rho": self.spearman_rho, "n_pairs": self.n_pairs,
                "n_discordant_pairs": self.n_discordant,
                "discordant_pairs": [list(pair) for pair in self.discordant_pairs],
                "discordant_pairs_listed_max": LISTED_MAX,
                "same_place": list(self.same_place), "moved": list(self.moved),
                "agrees": self.agrees, "text": self.summary()}


def compare_rankings(model_Nm: Mapping[str, float], measured_Nm: Mapping[str, float],
                     metric: str = DEFAULT_METRIC) -> RankComparison:
    """Set a model's torques against measured ones, over the designs in both.

    ``O(n log n)`` in the number of designs compared.

    Parameters
    ----------
    model_Nm, measured_Nm : mapping of str to float
        Design name -> torque, N m (any common scale works: only the orders
        matter).
    metric : str
        Label of the model (one of :data:`METRICS`).

    Raises
    ------
    ValueError
        If fewer than two designs are in both.
    """
    names = [name for name in measured_Nm if name in model_Nm]
    if len(names) < 2:
        shown = _listing(names) or "none"
        raise ValueError(f"a ranking comparison needs two designs in both, got {len(names)} ({shown})")
    model = {n: float(model_Nm[n]) for n in names}
    measured = {n: float(measured_Nm[n]) for n in names}
    model_rank = _competition_ranks(model)
    measured_rank = _competition_ranks(measured)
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
    return RankComparison(metric=_check_metric(metric), designs=tuple(ordered), model_rank=model_rank,
                          measured_rank=measured_rank, spearman_rho=rho,
                          n_pairs=len(names) * (len(names) - 1) // 2, n_discordant=int(counts.sum()),
                          discordant_pairs=tuple(listed), same_place=same, moved=moved)


# ---------------------------------------------------------------------------
# ranking


@dataclass(frozen=True)
class Ranking:
    """Designs at one operating point, ranked by one metric.

    Attributes
    ----------
    point : OperatingPoint
    metric : str
    designs : tuple of RankedDesign
        Ranked designs by rank (ties by name), then the unranked ones in
        input order.
    comparisons : dict of str to RankComparison
        Metric -> its ranking against the measured one; empty without
        measured torques or with fewer than two ranked designs measured.
    mean_abs_rel_error : dict of str to float or None
        Metric -> mean of ``|model - measured| / measured`` over the ranked,
        measured designs (the figure the spec quotes as 14.4 % and 6.6 %).
    """

    point: OperatingPoint
    metric: str
    designs: tuple[RankedDesign, ...]
    comparisons: dict = field(default_factory=dict, compare=False)
    mean_abs_rel_error: dict | None = field(default=None, compare=False)
    _by_name: dict = field(init=False, repr=False, compare=False, default=None)

    def __post_init__(self):
        object.__setattr__(self, "_by_name", {item.design: item for item in self.designs})

    @property
    def ranked(self) -> tuple[RankedDesign, ...]:
        return tuple(d for d in self.designs if d.ranked)

    @property
    def unranked(self) -> tuple[RankedDesign, ...]:
        return tuple(d for d in self.designs if not d.ranked)

    @property
    def comparison(self) -> RankComparison | None:
        """The comparison of the ranking metric with the measurement, if any."""
        return self.comparisons.get(self.metric)

    @property
    def measured(self) -> bool:
        return any(d.measured_torque_Nm is not None for d in self.designs)

    def design(self, name: str) -> RankedDesign:
        """The design called ``name``.

        Raises
        ------
        KeyError
            If there is none; the message lists the first designs.
        """
        try:
            return self._by_name[name]
        except KeyError:
            raise KeyError(f"no design {name!r} in the ranking; designs: "
                           f"{_listing(d.design for d in self.designs)}") from None

    def to_record(self) -> dict:
        """Plain-data record of the whole ranking (what ``ranking.json`` holds)."""
        return {
            "kind": "aerotail-ranking",
            "operating_point": self.point.to_record(),
            "metric": self.metric,
            "metric_model": MODEL_NAMES[self.metric],
            "rank_rule": "rank 1 = largest torque by the metric; equal torques share a rank",
            "ranked_statuses": sorted(RANKABLE_STATUSES),
            "rows": [d.to_record() for d in self.designs],
            "not_ranked": [d.design for d in self.unranked],
            "measured": self.measured,
            "mean_abs_rel_error": None if self.mean_abs_rel_error is None else dict(self.mean_abs_rel_error),
            "agreement": None if self.comparison is None else self.comparison.to_record(),
            "agreement_by_metric": {m: c.to_record() for m, c in self.comparisons.items()},
        }


def _check_measured(measured) -> dict[str, float]:
    if measured is None:
        return {}
    checked = {}
    for name, value in measured.items():
        try:
            checked[str(name)] = require_positive("measured_torque_Nm", value, f"measured torque of {name}", "N m")
        except InvalidDesign as exc:
            raise InvalidDesign("measured_torque_Nm", str(exc)) from exc
    return checked


def _point_factor(area_m2: float, point: OperatingPoint) -> float:
    """``N 0.5 rho (omega L)^2 A L``: the point-model torque per unit C_d, N m,
    as ``drag_inducers.torque.effective_cd`` divides by it."""
    L = point.tail_radius_m
    return point.count * 0.5 * point.rho_kg_per_m3 * (point.omega_rad_per_s * L) ** 2 * area_m2 * L


def _outline_moments(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Moments ``int x^j dA``, ``j = 0..3``, of counter-clockwise polygons.

    Parameters
    ----------
    x, y : (g, m) float
        Vertices of ``g`` polygons of ``m`` vertices each.

    Returns
    -------
    (g, 4) float

    Notes
    -----
    By Green's theorem ``int x^j dA = (1/(j+1)) oint x^(j+1) dy``; along an
    edge from ``(x0, y0)`` to ``(x1, y1)``,
    ``int_0^1 ((1-t) x0 + t x1)^p dt = sum_{i=0}^{p} x0^i x1^(p-i) / (p+1)``,
    so each moment is a sum over the edges, exact for the polygon.  The
    polygons are given about their DI centre, where the terms are small, and
    moved to the tail radius by the binomial theorem (:func:`_batch_torques`).
    """
    x1 = np.roll(x, -1, axis=1)
    dy = np.roll(y, -1, axis=1) - y
    moments = np.empty((x.shape[0], 4))
    for j in range(4):
        p = j + 1
        powers = sum(x ** i * x1 ** (p - i) for i in range(p + 1))
        moments[:, j] = np.sum(dy * powers, axis=1) / ((j + 1) * (j + 2))
    return moments


def _batch_torques(rows: list[RankRow], point: OperatingPoint) -> list[DesignTorques]:
    """Every model's torque of each (rankable) row at ``point``, all at once.

    The same closed forms as ``drag_inducers.torque.tail_torques``, which
    takes one design at a time: with the moments ``M_k = int l^k w(l) dl``
    of the outline placed at the tail radius ``L``,
    ``tau_point = q (omega L)^2 M_0 L``, ``tau_dist = q omega^2 M_3`` and
    ``tau_amv = q U_avg^2 M_0 R`` with ``U_avg = omega M_2 / M_1``,
    ``R = M_2 / M_1`` and ``q = N 0.5 rho C_d``.  The outlines of all frames
    with the same rib count and style are built together from
    ``rim_vertex_coefficients`` (the end points ``(l/n) u + b (-u +/- v/2)``
    are linear in the centre-line length ``l`` and the rim ``b``) and turned
    by ``placement_angle_rad``, as ``placed_polygon`` places one.

    Raises
    ------
    InvalidDesign
        ``tail_radius_m`` (from ``radial_extent_m``) for a DI that reaches
        across the rotation axis; ``operating_point`` for torques that are
        not positive finite numbers (an overflow or underflow at an extreme
        operating point); each naming the design.
    """
    count = len(rows)
    if not count:
        return []
    # numpy scalars, so that an overflow gives inf (refused below), not an exception.
    L = np.float64(point.tail_radius_m)
    omega = np.float64(point.omega_rad_per_s)
    groups: dict[tuple[int, ConnectionStyle], list[int]] = {}
    for i, row in enumerate(rows):
        groups.setdefault((int(row.frame.n_ribs), row.style), []).append(i)
    mu = np.empty((count, 4))
    inner = np.empty(count)
    outer = np.empty(count)
    for (n_ribs, style), members in groups.items():
        c0, c1 = rim_vertex_coefficients(n_ribs, 1.0)
        length = np.array([rows[i].frame.frame_length_m for i in members], float)
        rim = np.array([rows[i].frame.rim_m for i in members], float)
        own = length[:, None, None] * c0[None] + rim[:, None, None] * c1[None]
        theta = placement_angle_rad(n_ribs, style)
        c, s = math.cos(theta), math.sin(theta)
        x = own[..., 0] * c - own[..., 1] * s
        y = own[..., 0] * s + own[..., 1] * c
        inner[members] = L + x.min(axis=1)
        outer[members] = L + x.max(axis=1)
        mu[members] = _outline_moments(x, y)
    for i in np.flatnonzero(~(inner > 0)).tolist()[:1]:
        row = rows[i]
        try:
            radial_extent_m(row.frame, row.style, L)
        except InvalidDesign as exc:
            raise InvalidDesign(exc.field, f"design {row.design}: {exc}") from exc
        raise InvalidDesign("tail_radius_m", f"design {row.design}: its inner edge at "
                                             f"{inner[i] * 1e3:.4g} mm is not off the rotation axis")
    for i in np.flatnonzero(~((inner <= L) & (L <= outer))).tolist()[:1]:
        row = rows[i]  # the outline misses its own centre: let the one-design models say why
        try:
            tail_torques(row.frame, row.style, cd=row.cd, omega_rad_per_s=omega, tail_radius_m=L,
                         count=point.count, rho_kg_per_m3=point.rho_kg_per_m3)
        except InvalidDesign as exc:
            raise InvalidDesign(exc.field, f"design {row.design}: {exc}") from exc
    cd = np.array([row.cd for row in rows], float)
    with np.errstate(over="ignore", invalid="ignore", divide="ignore", under="ignore"):
        m0 = mu[:, 0]
        m1 = L * mu[:, 0] + mu[:, 1]
        m2 = L * L * mu[:, 0] + 2.0 * L * mu[:, 1] + mu[:, 2]
        m3 = L ** 3 * mu[:, 0] + 3.0 * L * L * mu[:, 1] + 3.0 * L * mu[:, 2] + mu[:, 3]
        q = point.count * 0.5 * point.rho_kg_per_m3 * cd
        tau_point = q * (omega * L) ** 2 * m0 * L
        tau_dist = q * omega ** 2 * m3
        u_avg = omega * m2 / m1
        lever = m2 / m1
        tau_amv = q * u_avg ** 2 * m0 * lever
        table = np.column_stack([tau_point, tau_dist, tau_amv, u_avg, lever, m0])
        good = np.all(np.isfinite(table) & (table > 0), axis=1)
    for i in np.flatnonzero(~good).tolist()[:1]:
        raise InvalidDesign(
            "operating_point",
            f"design {rows[i].design}: at omega = {omega:g} rad/s, L = {L:g} m, rho = "
            f"{point.rho_kg_per_m3:g} kg/m^3 and C_d {cd[i]:g} the torque models give "
            f"{tau_point[i]:g}, {tau_dist[i]:g} and {tau_amv[i]:g} N m, not positive finite torques; "
            "the operating point is beyond any the models can represent")
    results = []
    for i, row in enumerate(rows):
        by_model = None
        if point.pendulum_moment_Nm is not None:
            by_model = {"point": max_balance_angle_deg(float(tau_point[i]), point.pendulum_moment_Nm),
                        "distributed": max_balance_angle_deg(float(tau_dist[i]), point.pendulum_moment_Nm),
                        "amv": max_balance_angle_deg(float(tau_amv[i]), point.pendulum_moment_Nm)}
        results.append(DesignTorques(
            area_m2=float(m0[i]), radial_extent_m=(float(inner[i]), float(outer[i])),
            tau_point_Nm=float(tau_point[i]), tau_distributed_Nm=float(tau_dist[i]),
            tau_amv_Nm=float(tau_amv[i]), u_mass_avg_m_per_s=float(u_avg[i]), lever_arm_m=float(lever[i]),
            lever_arm_from_inner_edge_m=float(lever[i] - inner[i]), max_balance_angle_by_model_deg=by_model))
    return results


def rank_designs(rows: Iterable[RankRow], point: OperatingPoint, *, metric: str = DEFAULT_METRIC,
                 measured_torques_Nm: Mapping[str, float] | None = None) -> Ranking:
    """Torques of every design at ``point`` and their rank by ``metric``.

    ``O(n log n)`` in the number of designs (see the module notes).

    Parameters
    ----------
    rows : iterable of RankRow
        One per design, names unique.
    point : OperatingPoint
    metric : {"tau_point", "tau_distributed", "tau_amv"}
        Model whose torque ranks the designs; ``tau_amv`` by default (see
        the module notes).
    measured_torques_Nm : mapping of str to float, optional
        Design name -> measured torque of all DIs, N m.  Names not among the
        rows are ignored (a command that reads them from a file refuses
        them); rows without one get no measured columns.

    Returns
    -------
    Ranking

    Raises
    ------
    InvalidDesign
        ``metric`` for an unknown metric, ``design`` for no rows or a
        repeated name, ``measured_torque_Nm`` for a measurement that is not
        a positive finite number or whose effective C_d is not finite, the
        torque models' errors (``tail_radius_m`` for a DI that reaches across
        the rotation axis) and ``operating_point`` for torques that are not
        positive finite numbers, each naming the design.
    """
    metric = _check_metric(metric)
    if not isinstance(point, OperatingPoint):
        raise TypeError(f"point must be an OperatingPoint, got {type(point).__name__}")
    rows = list(rows)
    if not rows:
        raise InvalidDesign("design", "nothing to rank: no designs given")
    seen = set()
    for row in rows:
        if not isinstance(row, RankRow):
            raise TypeError(f"rows must be RankRow, got {type(row).__name__}")
        if row.design in seen:
            raise InvalidDesign("design", f"design {row.design} appears twice; design names must be unique")
        seen.add(row.design)
    measured = _check_measured(measured_torques_Nm)

    rankable = [row for row in rows if row.rankable]
    torques = dict(zip((row.design for row in rankable), _batch_torques(rankable, point)))
    ranks = {m: _competition_ranks({name: getattr(t, f"{m}_Nm") for name, t in torques.items()})
             for m in METRICS}
    items = []
    for row in rows:
        t = torques.get(row.design)
        area = row.frame.frontal_area_m2
        tau_e = measured.get(row.design)
        cd_e = None
        if tau_e is not None:
            # effective_cd's Cd_E = tau_e / (N 0.5 rho (omega L)^2 A L), with
            # the operating point checked once rather than for every design.
            cd_e = tau_e / _point_factor(area, point)
            if not (math.isfinite(cd_e) and cd_e > 0):
                raise InvalidDesign(
                    "measured_torque_Nm",
                    f"design {row.design}: a measured torque of {tau_e:g} N m gives an effective C_d of "
                    f"{cd_e:g} at omega = {point.omega_rad_per_s:g} rad/s, L = {point.tail_radius_m:g} m; "
                    "no torque the operating point can give")
        angle = errors = None
        if t is not None and t.max_balance_angle_by_model_deg is not None:
            angle = t.max_balance_angle_by_model_deg[MODEL_KEYS[metric]]
        if t is not None and tau_e is not None:
            errors = {"tau_point": (t.tau_point_Nm - tau_e) / tau_e,
                      "tau_distributed": (t.tau_distributed_Nm - tau_e) / tau_e,
                      "tau_amv": (t.tau_amv_Nm - tau_e) / tau_e}
        items.append(RankedDesign(
            row=row, frontal_area_m2=float(area), torques=t, metric=metric,
            rank=ranks[metric].get(row.design),
            rank_by_metric={m: ranks[m].get(row.design) for m in METRICS},
            max_balance_angle_deg=angle, measured_torque_Nm=tau_e,
            cd_effective=None if cd_e is None else float(cd_e), rel_error=errors))

    ranked = sorted((d for d in items if d.ranked), key=lambda d: (d.rank, d.design))
    unranked = [d for d in items if not d.ranked]

    comparisons = {}
    mean_errors = None
    common = [d for d in ranked if d.measured_torque_Nm is not None]
    if common:
        mean_errors = {m: float(np.mean([abs(d.rel_error[m]) for d in common])) for m in METRICS}
    if len(common) >= 2:
        truth = {d.design: d.measured_torque_Nm for d in common}
        for m in METRICS:
            comparisons[m] = compare_rankings({d.design: d.torque_Nm(m) for d in common}, truth, m)
    return Ranking(point=point, metric=metric, designs=tuple(ranked + unranked), comparisons=comparisons,
                   mean_abs_rel_error=mean_errors)


# ---------------------------------------------------------------------------
# ranking.csv and ranking.png


def _csv_value(value) -> str:
    if value is None:
        return ""
    if isinstance(value, float):
        return repr(value)
    return str(value)


def ranking_csv(ranking: Ranking, records: list[dict] | None = None) -> str:
    """The text of ``ranking.csv``: :data:`CSV_COLUMNS`, one row per design in
    the ranking's order, SI numbers written round-trip exact, empty cells for
    missing values.

    ``records`` are the designs' records if already made (the ``rows`` of
    :meth:`Ranking.to_record`), to save making them twice.
    """
    if records is None:
        records = [item.to_record() for item in ranking.designs]
    elif len(records) != len(ranking.designs):
        raise ValueError(f"{len(records)} records for a ranking of {len(ranking.designs)} designs")
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(CSV_COLUMNS)
    writer.writerows([_csv_value(record[column]) for column in CSV_COLUMNS] for record in records)
    return buffer.getvalue()


def write_ranking_csv(ranking: Ranking, path) -> Path:
    """Write :func:`ranking_csv` to ``path`` atomically."""
    path = Path(path)
    atomic_write_text(path, ranking_csv(ranking))
    return path


#: Bar colours per model, and the measurement's.
_COLOURS = {"tau_point": "#4c72b0", "tau_distributed": "#dd8452", "tau_amv": "#55a868", "measured": "#555555"}
_LABELS = {"tau_point": "point", "tau_distributed": "distributed", "tau_amv": "mass-averaged velocity",
           "measured": "measured"}


def chart_record(ranking: Ranking, max_designs: int = PLOT_MAX_DESIGNS) -> dict:
    """What :func:`plot_ranking` draws of ``ranking``: ``designs_shown`` (the
    top ones by rank), ``designs_ranked``, ``max_designs`` and whether the
    chart is ``capped``."""
    max_designs = require_count("max_designs", max_designs, "designs on the chart", 1, 10 ** 6)
    ranked = sum(1 for d in ranking.designs if d.ranked)
    return {"designs_shown": min(ranked, max_designs), "designs_ranked": ranked,
            "max_designs": max_designs, "capped": ranked > max_designs}


def plot_ranking(ranking: Ranking, out_png, title: str | None = None,
                 max_designs: int = PLOT_MAX_DESIGNS) -> Path:
    """Grouped bar chart of torque by design and model, written as PNG.

    Three bars per ranked design (point, distributed, mass-averaged
    velocity) and, where a design was measured, a fourth, hatched, for the
    measurement; designs in rank order, torques in mN m.  Only the top
    ``max_designs`` designs are drawn; the title then says so ("top 20 of
    10,000 ranked designs").  Unranked designs are listed under the chart
    with their status (the first few, and how many more).  Drawn on a
    :class:`matplotlib.figure.Figure` with an Agg canvas (no pyplot), and
    written atomically.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    extent = chart_record(ranking, max_designs)
    ranked = ranking.ranked[:extent["designs_shown"]]
    series = list(METRICS) + (["measured"] if any(d.measured_torque_Nm is not None for d in ranked) else [])
    width = 0.8 / len(series)
    width_in, height_in = max(6.0, 1.0 + 0.9 * len(ranked)), 4.8
    figure = Figure(figsize=(width_in, height_in))
    FigureCanvasAgg(figure)
    axes = figure.add_subplot(1, 1, 1)
    x = np.arange(len(ranked))
    tallest = 0.0
    for k, name in enumerate(series):
        if name == "measured":
            values = [np.nan if d.measured_torque_Nm is None else d.measured_torque_Nm * 1e3 for d in ranked]
        else:
            values = [d.torque_Nm(name) * 1e3 for d in ranked]
        tallest = max([tallest, *(v for v in values if np.isfinite(v))])
        label = _LABELS[name] + (" (ranked by)" if name == ranking.metric else "")
        axes.bar(x + (k - (len(series) - 1) / 2) * width, values, width, label=label, color=_COLOURS[name],
                 hatch="//" if name == "measured" else None, edgecolor="white" if name == "measured" else None)
    axes.set_xticks(x, [f"{d.design}\n#{d.rank}" for d in ranked])
    axes.set_ylabel("torque of all DIs (mN m)")
    p = ranking.point
    text = title or (f"torque by design and model: omega = {p.omega_rad_per_s:g} rad/s, "
                     f"L = {p.tail_radius_m * 100:g} cm, {p.count} DIs")
    if extent["capped"]:
        text += f" (top {extent['designs_shown']:,} of {extent['designs_ranked']:,} ranked designs)"
    axes.set_title(text, fontsize="medium")
    axes.grid(axis="y", alpha=0.3)
    axes.set_axisbelow(True)
    if ranked:
        # Head room above the tallest bar for the legend.
        axes.set_ylim(0.0, 1.3 * tallest)
        axes.legend(loc="upper right", fontsize="small", ncol=2)
    else:
        axes.text(0.5, 0.5, "no design could be ranked", ha="center", va="center", transform=axes.transAxes)
    unranked = ranking.unranked
    if unranked:
        listed = _listing((f"{d.design} ({d.status})" for d in unranked), 8)
        figure.text(0.01, 0.01, f"not ranked: {listed}", fontsize="small", ha="left", va="bottom")
    # Fixed margins in inches (tick labels of two lines, the y label, the
    # title, the note of unranked designs): tight_layout would draw the
    # figure once more to measure them.
    bottom_in = 0.75 + (0.3 if unranked else 0.0)
    figure.subplots_adjust(left=0.9 / width_in, right=1.0 - 0.25 / width_in, bottom=bottom_in / height_in,
                           top=1.0 - 0.45 / height_in)
    buffer = io.BytesIO()
    figure.savefig(buffer, format="png", dpi=110)
    out = Path(out_png)
    atomic_write_bytes(out, buffer.getvalue())
    return out
