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

Everything here is pure but :func:`write_ranking_csv` and :func:`plot_ranking`.
SI throughout; torques in N m.
"""

from __future__ import annotations

import csv
import io
import math
import numbers
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from drag_inducers.frame import FrameDesign
from drag_inducers.layout import ConnectionStyle
from drag_inducers.torque import RHO_AIR_KG_PER_M3, TorqueResult, effective_cd, tail_torques
from geomtools.errors import InvalidDesign
from geomtools.export import atomic_write_bytes, atomic_write_text
from geomtools.validate import require_positive

__all__ = [
    "AREA_REL_TOL",
    "CSV_COLUMNS",
    "DEFAULT_METRIC",
    "METRICS",
    "MODEL_KEYS",
    "MODEL_NAMES",
    "RANKABLE_STATUSES",
    "TIE_REL_TOL",
    "OperatingPoint",
    "RankComparison",
    "RankRow",
    "RankedDesign",
    "Ranking",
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


def _check_metric(metric) -> str:
    if metric not in METRICS:
        raise InvalidDesign("metric", f"ranking metric must be one of {', '.join(METRICS)}, got {metric!r}")
    return metric


def _check_count(count) -> int:
    if isinstance(count, bool) or not isinstance(count, numbers.Integral) or count < 1:
        raise InvalidDesign("count", f"DI count must be an integer >= 1, got {count!r}")
    return int(count)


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
        not an integer >= 1), the field named as here.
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
        Drag coefficient referred to the frame's frontal area; required when
        ``status`` is rankable.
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
        empty status, ``cd`` for a rankable row without a positive C_d,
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
                object.__setattr__(self, "cd", require_positive("cd", self.cd, "drag coefficient C_d"))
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
class RankedDesign:
    """A design with its torques and its rank; torques ``None`` when not ranked.

    Attributes
    ----------
    row : RankRow
        The input.
    frontal_area_m2 : float
        Frontal area of one DI (the frame's hull).
    torques : TorqueResult or None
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
    torques: TorqueResult | None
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
            "tau_point_Nm": self.torque_Nm("tau_point"),
            "tau_distributed_Nm": self.torque_Nm("tau_distributed"),
            "tau_amv_Nm": self.torque_Nm("tau_amv"),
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


def _average_ranks(values: np.ndarray) -> np.ndarray:
    """Ranks 1..n of ``values`` from the largest down; ties (within
    :data:`TIE_REL_TOL` of a group's largest value) get their mean rank."""
    order = np.argsort(-values, kind="stable")
    ranks = np.empty(len(values), float)
    sorted_values = values[order]
    start = 0
    while start < len(values):
        stop = start
        while stop + 1 < len(values) and _tied(sorted_values[stop + 1], sorted_values[start]):
            stop += 1
        ranks[order[start:stop + 1]] = 0.5 * (start + stop) + 1.0
        start = stop + 1
    return ranks


def _competition_ranks(values: Mapping[str, float]) -> dict[str, int]:
    """Rank 1 for the largest value; values tied (within :data:`TIE_REL_TOL` of
    their group's largest) share the group's rank.  Ties are listed by name."""
    ordered = sorted(values.items(), key=lambda item: -item[1])
    groups: list[list[tuple[str, float]]] = []
    for name, value in ordered:
        if groups and _tied(value, groups[-1][0][1]):
            groups[-1].append((name, value))
        else:
            groups.append([(name, value)])
    ranks = {}
    position = 1
    for group in groups:
        for name, _ in group:
            ranks[name] = position
        position += len(group)
    return ranks


def spearman_rho(x, y) -> float | None:
    """Spearman rank correlation of two samples of the same designs.

    The Pearson correlation of their ranks, tied values (within
    :data:`TIE_REL_TOL`) taking their mean rank; without ties it equals ``1 - 6 sum d^2 / (n (n^2 - 1))``.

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
    return float(dx @ dy) / norm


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
    discordant_pairs : tuple of (str, str)
        Pairs the model orders the other way round from the measurement,
        each as (measured higher, measured lower).  A pair tied in one of the
        two orders (within :data:`TIE_REL_TOL`) is not counted as discordant.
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
    discordant_pairs: tuple[tuple[str, str], ...]
    same_place: tuple[str, ...]
    moved: tuple[str, ...]

    @property
    def agrees(self) -> bool:
        """The model orders every pair as the measurement does."""
        return not self.discordant_pairs

    def summary(self) -> str:
        """One paragraph a report can print."""
        name = MODEL_NAMES.get(self.metric, self.metric)
        rho = "undefined" if self.spearman_rho is None else f"{self.spearman_rho:.3f}"
        head = (f"The {name} model against the measurement, {len(self.designs)} designs: "
                f"Spearman rho = {rho}; ")
        if not self.discordant_pairs:
            head += f"all {self.n_pairs} pairs ordered alike."
        else:
            pairs = ", ".join(f"{low} above {high}" for high, low in self.discordant_pairs)
            head += (f"{len(self.discordant_pairs)} of {self.n_pairs} pairs ordered differently "
                     f"(the model puts {pairs}).")
        agree = ", ".join(f"{d} ({self.measured_rank[d]})" for d in self.same_place) or "none"
        text = f"{head} Agrees on {agree}"
        if self.moved:
            disagree = ", ".join(f"{d} (model {self.model_rank[d]}, measured {self.measured_rank[d]})"
                                 for d in self.moved)
            text += f"; disagrees on {disagree}"
        return text + "."

    def to_record(self) -> dict:
        return {"metric": self.metric, "designs": list(self.designs),
                "model_rank": dict(self.model_rank), "measured_rank": dict(self.measured_rank),
                "spearman_rho": self.spearman_rho, "n_pairs": self.n_pairs,
                "discordant_pairs": [list(pair) for pair in self.discordant_pairs],
                "same_place": list(self.same_place), "moved": list(self.moved),
                "agrees": self.agrees, "text": self.summary()}


def compare_rankings(model_Nm: Mapping[str, float], measured_Nm: Mapping[str, float],
                     metric: str = DEFAULT_METRIC) -> RankComparison:
    """Set a model's torques against measured ones, over the designs in both.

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
        raise ValueError(f"a ranking comparison needs two designs in both, got {names}")
    model = {n: float(model_Nm[n]) for n in names}
    measured = {n: float(measured_Nm[n]) for n in names}
    model_rank = _competition_ranks(model)
    measured_rank = _competition_ranks(measured)
    ordered = sorted(names, key=lambda n: (measured_rank[n], n))
    discordant = []
    for i, a in enumerate(ordered):
        for b in ordered[i + 1:]:
            if _tied(measured[a], measured[b]) or _tied(model[a], model[b]):
                continue
            if (measured[a] - measured[b]) * (model[a] - model[b]) < 0:
                discordant.append((a, b) if measured[a] > measured[b] else (b, a))
    rho = spearman_rho([model[n] for n in ordered], [measured[n] for n in ordered])
    same = tuple(n for n in ordered if model_rank[n] == measured_rank[n])
    moved = tuple(n for n in ordered if model_rank[n] != measured_rank[n])
    return RankComparison(metric=_check_metric(metric), designs=tuple(ordered), model_rank=model_rank,
                          measured_rank=measured_rank, spearman_rho=rho,
                          n_pairs=len(names) * (len(names) - 1) // 2,
                          discordant_pairs=tuple(discordant), same_place=same, moved=moved)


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
        for item in self.designs:
            if item.design == name:
                return item
        raise KeyError(f"no design {name!r} in the ranking; designs: {', '.join(d.design for d in self.designs)}")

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


def rank_designs(rows: Iterable[RankRow], point: OperatingPoint, *, metric: str = DEFAULT_METRIC,
                 measured_torques_Nm: Mapping[str, float] | None = None) -> Ranking:
    """Torques of every design at ``point`` and their rank by ``metric``.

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
        rows are ignored; rows without one get no measured columns.

    Returns
    -------
    Ranking

    Raises
    ------
    InvalidDesign
        ``metric`` for an unknown metric, ``design`` for no rows or a
        repeated name, ``measured_torque_Nm`` for a measurement that is not
        positive, and the torque models' errors (``tail_radius_m`` for a DI
        that reaches across the rotation axis), each naming the design.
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

    torques: dict[str, TorqueResult] = {}
    for row in rows:
        if not row.rankable:
            continue
        try:
            torques[row.design] = tail_torques(
                row.frame, row.style, cd=row.cd, omega_rad_per_s=point.omega_rad_per_s,
                tail_radius_m=point.tail_radius_m, count=point.count, rho_kg_per_m3=point.rho_kg_per_m3,
                pendulum_moment_Nm=point.pendulum_moment_Nm)
        except InvalidDesign as exc:
            raise InvalidDesign(exc.field, f"design {row.design}: {exc}") from exc

    ranks = {m: _competition_ranks({name: getattr(t, f"{m}_Nm") for name, t in torques.items()})
             for m in METRICS}
    items = []
    for row in rows:
        t = torques.get(row.design)
        area = row.frame.frontal_area_m2
        tau_e = measured.get(row.design)
        cd_e = None
        if tau_e is not None:
            cd_e = effective_cd(tau_e, area, point.omega_rad_per_s, point.tail_radius_m, point.count,
                                point.rho_kg_per_m3)
        angle = errors = None
        if t is not None and t.max_balance_angle_by_model_deg is not None:
            angle = t.max_balance_angle_by_model_deg[MODEL_KEYS[metric]]
        if t is not None and tau_e is not None:
            errors = {m: (getattr(t, f"{m}_Nm") - tau_e) / tau_e for m in METRICS}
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


def ranking_csv(ranking: Ranking) -> str:
    """The text of ``ranking.csv``: :data:`CSV_COLUMNS`, one row per design in
    the ranking's order, SI numbers written round-trip exact, empty cells for
    missing values."""
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(CSV_COLUMNS)
    for item in ranking.designs:
        record = item.to_record()
        writer.writerow([_csv_value(record[column]) for column in CSV_COLUMNS])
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


def plot_ranking(ranking: Ranking, out_png, title: str | None = None) -> Path:
    """Grouped bar chart of torque by design and model, written as PNG.

    Three bars per ranked design (point, distributed, mass-averaged
    velocity) and, where a design was measured, a fourth, hatched, for the
    measurement; designs in rank order, torques in mN m.  Unranked designs
    are listed under the chart with their status.  Drawn on a
    :class:`matplotlib.figure.Figure` with an Agg canvas (no pyplot), and
    written atomically.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    ranked = ranking.ranked
    series = list(METRICS) + (["measured"] if any(d.measured_torque_Nm is not None for d in ranked) else [])
    width = 0.8 / len(series)
    figure = Figure(figsize=(max(6.0, 1.0 + 0.9 * len(ranked)), 4.8))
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
    axes.set_title(title or (f"torque by design and model: omega = {p.omega_rad_per_s:g} rad/s, "
                             f"L = {p.tail_radius_m * 100:g} cm, {p.count} DIs"))
    axes.grid(axis="y", alpha=0.3)
    axes.set_axisbelow(True)
    if ranked:
        # Head room above the tallest bar for the legend.
        axes.set_ylim(0.0, 1.3 * tallest)
        axes.legend(loc="upper right", fontsize="small", ncol=2)
    else:
        axes.text(0.5, 0.5, "no design could be ranked", ha="center", va="center", transform=axes.transAxes)
    if ranking.unranked:
        listed = ", ".join(f"{d.design} ({d.status})" for d in ranking.unranked)
        figure.text(0.01, 0.01, f"not ranked: {listed}", fontsize="small", ha="left", va="bottom")
    figure.tight_layout(rect=(0, 0.04 if ranking.unranked else 0, 1, 1))
    buffer = io.BytesIO()
    figure.savefig(buffer, format="png", dpi=110)
    out = Path(out_png)
    atomic_write_bytes(out, buffer.getvalue())
    return out
