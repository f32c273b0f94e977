"""Ranking DI designs by their drag torque on the spinning tail.

The :class:`~drag_inducers.rank_rows.RankRow` of each design (its frame,
connection style and C_d) goes in with an
:class:`~drag_inducers.rank_rows.OperatingPoint`; :func:`rank_designs` gives
each design its frontal area, its torque by the three models of spec
section 6 (:func:`~drag_inducers.batch_torques.batch_torques`), its
balancing angle, and its rank by one of them.

Choices, stated once (the inputs' own are in ``drag_inducers.rank_rows``):

* Rank 1 is the largest torque.  Equal torques (within
  ``drag_inducers.agreement.TIE_REL_TOL``) share a rank, and the next rank
  skips ("1, 2, 2, 4"); the listing breaks such ties by name.
* Rows that are not rankable keep their status and get no torque and no
  rank; the status column shows ``not_converged`` for a ranked case that
  reached its iteration cap.
* The balancing angle is that of the metric's torque (the one the rank is
  by); the record holds it for every model too.
* Measured torques, when given, add to each design the measurement, its
  effective C_d (the point model inverted) and each model's relative error
  ``(model - measured) / measured``; the model rankings are set against the
  measured one (``drag_inducers.agreement``).
* A measured torque must be a positive finite number; an operating point at
  which a design's torques are not positive finite numbers (an overflow) is
  refused.
* A C_d with an uncertainty gives every model's torque the same relative
  uncertainty (the models are linear in C_d, ``drag_inducers.separation``);
  ranked designs whose intervals of the metric's torque overlap are marked
  as not separated from each other, and the comparisons with a measurement
  count such pairs.  A design without an uncertainty is not marked.

Scale: ``O(n log n)`` in the number ``n`` of designs.  The files a ranking
is written to are made by ``drag_inducers.ranking_io``.  Pure; SI
throughout; torques in N m.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field, replace

import numpy as np

from drag_inducers.agreement import LISTED_MAX, RankComparison, compare_rankings, competition_ranks, listing
from drag_inducers.batch_torques import DesignTorques, batch_torques
from drag_inducers.rank_rows import DEFAULT_METRIC, METRICS, RANKABLE_STATUSES, OperatingPoint, RankRow, check_metric
from drag_inducers.separation import overlap_listing, pair_count, torque_uncertainty_Nm
from drag_inducers.torque import TorqueModel, point_factor_Nm
from geomtools.errors import InvalidDesign
from geomtools.validate import require_positive

__all__ = [
    "RankedDesign",
    "Ranking",
    "rank_designs",
]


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
    not_separated_count : int or None
        How many other ranked designs its interval of the metric's torque
        overlaps; None when it is not ranked or its C_d has no uncertainty.
    not_separated_from : tuple of str or None
        Those designs among the :data:`~drag_inducers.agreement.LISTED_MAX`
        ranked above and below it, in rank order (all of them in a ranking
        of up to ``LISTED_MAX + 1`` designs); None as for the count.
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
    not_separated_count: int | None = None
    not_separated_from: tuple[str, ...] | None = None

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
        check_metric(metric)
        return None if self.torques is None else self.torques.torque_Nm(metric)

    def torque_uncertainty_Nm(self, metric) -> float | None:
        """The uncertainty of the torque by ``metric`` (a metric or a ``TorqueModel``), N m:
        that torque times the C_d's relative uncertainty; None if not ranked or the C_d has none."""
        if self.torques is None or self.row.cd_uncertainty is None:
            return None
        return torque_uncertainty_Nm(self.torques.torque_Nm(metric), self.row.cd, self.row.cd_uncertainty)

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
            "cd_uncertainty": self.row.cd_uncertainty,
            "cd_uncertainty_source": self.row.cd_uncertainty_source,
            **{model.torque_key: None if t is None else t.torque_Nm(model) for model in TorqueModel},
            "torque_uncertainty_Nm": self.torque_uncertainty_Nm(self.metric),
            **{f"{model.metric}_uncertainty_Nm": self.torque_uncertainty_Nm(model) for model in TorqueModel},
            "not_separated_count": self.not_separated_count,
            "not_separated_from": None if self.not_separated_from is None else list(self.not_separated_from),
            "lever_arm_m": None if t is None else t.lever_arm_m,
            "u_mass_avg_m_per_s": None if t is None else t.u_mass_avg_m_per_s,
            "radial_extent_m": None if t is None else list(t.radial_extent_m),
            "max_balance_angle_deg": self.max_balance_angle_deg,
            "max_balance_angle_by_model_deg": (None if t is None or t.max_balance_angle_by_model_deg is None
                                               else dict(t.max_balance_angle_by_model_deg)),
            "rank_by_metric": dict(self.rank_by_metric),
            "measured_torque_Nm": self.measured_torque_Nm,
            "cd_effective": self.cd_effective,
            **{f"rel_error_{model}": None if self.rel_error is None else self.rel_error[model.metric]
               for model in TorqueModel},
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

    def separation_record(self) -> dict:
        """How far the torque uncertainty separates the ranked designs, by the metric.

        ``designs_with_uncertainty`` of the ``designs_ranked``, the ``pairs``
        of those and how many are ``not_separated``; ``listed_max`` names
        per design at most.
        """
        known = [d for d in self.ranked if d.not_separated_count is not None]
        return {"metric": self.metric, "designs_ranked": len(self.ranked),
                "designs_with_uncertainty": len(known), "pairs": pair_count(len(known)),
                "not_separated_pairs": sum(d.not_separated_count for d in known) // 2,
                "listed_max": LISTED_MAX,
                "rule": "two designs are not separated when their intervals torque +- uncertainty overlap; "
                        "a design whose C_d has no stated uncertainty is not marked"}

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
                           f"{listing(d.design for d in self.designs)}") from None

    def to_record(self) -> dict:
        """Plain-data record of the whole ranking (what ``ranking.json`` holds)."""
        return {
            "kind": "aerotail-ranking",
            "operating_point": self.point.to_record(),
            "metric": self.metric,
            "metric_model": TorqueModel.from_metric(self.metric).words,
            "rank_rule": "rank 1 = largest torque by the metric; equal torques share a rank",
            "ranked_statuses": sorted(RANKABLE_STATUSES),
            "rows": [d.to_record() for d in self.designs],
            "not_ranked": [d.design for d in self.unranked],
            "measured": self.measured,
            "separation": self.separation_record(),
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
    metric = check_metric(metric)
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
    torques = dict(zip((row.design for row in rankable), batch_torques(rankable, point)))
    ranks = {m: competition_ranks({name: t.torque_Nm(m) for name, t in torques.items()})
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
            cd_e = tau_e / point_factor_Nm(area, point.omega_rad_per_s, point.tail_radius_m, point.count,
                                           point.rho_kg_per_m3)
            if not (math.isfinite(cd_e) and cd_e > 0):
                raise InvalidDesign(
                    "measured_torque_Nm",
                    f"design {row.design}: a measured torque of {tau_e:g} N m gives an effective C_d of "
                    f"{cd_e:g} at omega = {point.omega_rad_per_s:g} rad/s, L = {point.tail_radius_m:g} m; "
                    "no torque the operating point can give")
        angle = errors = None
        if t is not None and t.max_balance_angle_by_model_deg is not None:
            angle = t.max_balance_angle_by_model_deg[TorqueModel.from_metric(metric)]
        if t is not None and tau_e is not None:
            errors = {m: (t.torque_Nm(m) - tau_e) / tau_e for m in METRICS}
        items.append(RankedDesign(
            row=row, frontal_area_m2=float(area), torques=t, metric=metric,
            rank=ranks[metric].get(row.design),
            rank_by_metric={m: ranks[m].get(row.design) for m in METRICS},
            max_balance_angle_deg=angle, measured_torque_Nm=tau_e,
            cd_effective=None if cd_e is None else float(cd_e), rel_error=errors))

    ranked = _separated(sorted((d for d in items if d.ranked), key=lambda d: (d.rank, d.design)), metric)
    unranked = [d for d in items if not d.ranked]

    comparisons = {}
    mean_errors = None
    common = [d for d in ranked if d.measured_torque_Nm is not None]
    if common:
        mean_errors = {m: float(np.mean([abs(d.rel_error[m]) for d in common])) for m in METRICS}
    if len(common) >= 2:
        truth = {d.design: d.measured_torque_Nm for d in common}
        for m in METRICS:
            comparisons[m] = compare_rankings({d.design: d.torque_Nm(m) for d in common}, truth, m,
                                              {d.design: d.torque_uncertainty_Nm(m) for d in common})
    return Ranking(point=point, metric=metric, designs=tuple(ranked + unranked), comparisons=comparisons,
                   mean_abs_rel_error=mean_errors)


def _separated(ranked: list[RankedDesign], metric: str) -> list[RankedDesign]:
    """``ranked`` (in rank order) with the designs each is not separated from, by ``metric``."""
    known = [i for i, d in enumerate(ranked) if d.row.cd_uncertainty is not None]
    if not known:
        return ranked
    torque = np.array([ranked[i].torque_Nm(metric) for i in known])
    spread = np.array([ranked[i].torque_uncertainty_Nm(metric) for i in known])
    counts, listed = overlap_listing(torque, spread, LISTED_MAX)
    out = list(ranked)
    for k, i in enumerate(known):
        out[i] = replace(ranked[i], not_separated_count=int(counts[k]),
                         not_separated_from=tuple(ranked[known[j]].design for j in listed[k]))
    return out

