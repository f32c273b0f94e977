"""Ranking DI designs by their drag torque on the spinning tail.

The :class:`~drag_inducers.ranking.rows.RankRow` of each design (its frame,
connection style and C_d) goes in with an
:class:`~drag_inducers.ranking.rows.OperatingPoint`; :func:`rank_designs` gives
each design its frontal area, its torque by the three models of spec
section 6 (:func:`~drag_inducers.ranking.batch_torques.batch_torques`), its
balancing angle, and its rank by one of them.

Choices, stated once (the inputs' own are in ``drag_inducers.ranking.rows``):

* Rank 1 is the largest torque.  Equal torques (within
  ``drag_inducers.ranking.agreement.TIE_REL_TOL``) share a rank, and the next rank
  skips ("1, 2, 2, 4"); the listing breaks such ties by name.
* Rows that are not rankable keep their status and get no torque and no
  rank; the status column shows ``not_converged`` for a ranked case that
  reached its iteration cap.
* The balancing angle is that of the metric's torque (the one the rank is
  by); the record holds it for every model too.
* Measured torques, when given, add to each design the measurement, its
  effective C_d (the point model inverted) and each model's relative error
  ``(model - measured) / measured``; the model rankings are set against the
  measured one (``drag_inducers.ranking.agreement``).
* A measured torque must be a positive finite number; an operating point at
  which a design's torques are not positive finite numbers (an overflow) is
  refused.
* A C_d with an uncertainty gives every model's torque the same relative
  uncertainty (the models are linear in C_d, ``drag_inducers.ranking.separation``);
  ranked designs whose intervals of the metric's torque overlap are marked
  as not separated from each other, and the comparisons with a measurement
  count such pairs.  A design without an uncertainty is not marked.
* A design's tail case (:class:`~drag_inducers.ranking.rows.TailTorque`) gives
  its CFD torque, ``tau_cfd``, with the case's own uncertainty, beside the
  models' torques; ranked by ``tau_cfd`` the designs with a finished tail
  case are ranked, by a model those with a C_d.  A tail case must have run
  at the operating point: its ``|omega|``, DI radius, DI count and air
  density must be the point's (within :data:`TAIL_POINT_REL_TOL`), else the
  ranking is refused (a CFD torque is not rescaled to another density: see
  ``_check_tail_point``), and its torque must imply an effective C_d within
  :data:`TAIL_CD_RANGE`.  Every torque with a measurement gets its error; the comparison
  with the measurement, the mean error and the style pairs
  (``drag_inducers.ranking.style_pairs``) are made for every metric that has
  torques, each over the designs that have that torque.

Scale: ``O(n log n)`` in the number ``n`` of designs.  The files a ranking
is written to are made by ``drag_inducers.ranking.output``.  Pure; SI
throughout; torques in N m.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field, replace

import numpy as np

from drag_inducers.ranking.agreement import LISTED_MAX, RankComparison, compare_rankings, competition_ranks, listing
from drag_inducers.ranking.batch_torques import DesignTorques, batch_torques
from drag_inducers.ranking.rows import (CFD_METRIC, CFD_WORDS, DEFAULT_METRIC, METRICS, RANKABLE_STATUSES, OperatingPoint, RankRow,
                                     check_metric)
from drag_inducers.ranking.separation import (overlap_counts, overlap_listing, overlapping_pairs, pair_count,
                                      torque_uncertainty_Nm)
from drag_inducers.ranking.style_pairs import style_comparison, style_pairs
from drag_inducers.ranking.torque import MEASURED_KEY, TorqueModel, max_balance_angle_deg, point_factor_Nm
from geomtools.errors import InvalidDesign
from geomtools.validate import MAX_CD, require_positive

__all__ = [
    "TAIL_CD_RANGE",
    "TAIL_POINT_REL_TOL",
    "RankedDesign",
    "Ranking",
    "error_key",
    "rank_designs",
]

#: How far a tail case's ``|omega|`` and DI radius may differ, relatively,
#: from the ranking's operating point: a parse of "150rad/s" or "5cm" rounds,
#: another operating point does not.
TAIL_POINT_REL_TOL = 1e-6


#: The effective C_d (the point model inverted at the operating point,
#: ``tau / (N 0.5 rho (omega L)^2 A L)``) a finished tail case's CFD torque
#: may imply.  Above, as for a measured torque, no drag coefficient
#: (:data:`~geomtools.validate.MAX_CD`).  Below a hundredth, a torque a
#: hundred times under a flat plate's drag (C_d 1.17) at the DIs' size and
#: speed, and under the convex side of a cup met head-on (about 0.4): the
#: spinning tail's measured effective C_d is 2.8 to 4.9, its CFD's about 2.
TAIL_CD_RANGE = (0.01, MAX_CD)


def error_key(metric) -> str:
    """Key of a metric's relative error in a design's record: ``rel_error_point``,
    ``rel_error_distributed``, ``rel_error_amv`` or ``rel_error_cfd``."""
    return _ERROR_KEYS[check_metric(metric)]


_ERROR_KEYS = {**{model.metric: f"rel_error_{model}" for model in TorqueModel}, CFD_METRIC: "rel_error_cfd"}
#: (metric, error key) of each model, in the models' order.
_MODEL_ERROR_KEYS = tuple((model.metric, _ERROR_KEYS[model.metric]) for model in TorqueModel)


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
        Every model's torque at the operating point (``None`` without a
        ranked C_d).
    metric : str
        The ranking metric.
    rank : int or None
        1 for the largest torque by the metric; ``None`` if not ranked.
    rank_by_metric : dict
        The rank this design would have by each metric (``None`` values if
        not ranked); ``tau_cfd`` only in a ranking with tail cases.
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
        Those designs among the :data:`~drag_inducers.ranking.agreement.LISTED_MAX`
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
        """The torque by ``metric`` (``"tau_amv"``, ``"tau_cfd"``), N m, or None
        when the design has none (no ranked C_d, no finished tail case)."""
        if check_metric(metric) == CFD_METRIC:
            return self.row.tail_torque_Nm
        return None if self.torques is None else self.torques.torque_Nm(metric)

    def torque_uncertainty_Nm(self, metric) -> float | None:
        """The uncertainty of the torque by ``metric`` (a metric or a ``TorqueModel``), N m.

        A model's: that torque times the C_d's relative uncertainty (None
        without a ranked C_d or when the C_d has none); ``tau_cfd``'s: the
        tail case's own (None without a finished one).
        """
        if check_metric(metric) == CFD_METRIC:
            tail = self.row.tail
            return None if tail is None or tail.torque_Nm is None else tail.uncertainty_Nm
        if self.torques is None or self.row.cd_uncertainty is None:
            return None
        return torque_uncertainty_Nm(self.torques.torque_Nm(metric), self.row.cd, self.row.cd_uncertainty)

    def to_record(self) -> dict:
        """Plain-data record, SI with the unit in the keys; missing values are None."""
        t = self.torques
        frame = self.row.frame
        tail = self.row.tail
        parts = {} if tail is None else tail.parts_Nm
        errors = self.rel_error or {}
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
            **{key: errors.get(metric) for metric, key in _MODEL_ERROR_KEYS},
            "n_ribs": int(frame.n_ribs),
            "rim_m": float(frame.rim_m),
            "frame_length_m": float(frame.frame_length_m),
            "section_diameter_m": float(frame.section_diameter_m),
            "style": int(self.row.style),
            "style_name": self.row.style.name.lower().replace("_", "-"),
            "reference_area_m2": self.row.reference_area_m2,
            "reason": self.row.reason,
            "origin": self.row.origin,
            "tau_cfd_Nm": self.row.tail_torque_Nm,
            "tau_cfd_uncertainty_Nm": self.torque_uncertainty_Nm(CFD_METRIC),
            "tau_cfd_uncertainty_source": None if tail is None or tail.torque_Nm is None else tail.uncertainty_source,
            "tau_cfd_parts_Nm": dict(parts) if parts else None,
            "tau_cfd_di_Nm": parts.get("di"),
            "tau_cfd_rod_hub_Nm": parts.get("rod_hub"),
            "cfd_status": None if tail is None else tail.status,
            "cfd_reason": None if tail is None else tail.reason,
            "cfd_case": None if tail is None else tail.origin,
            "cfd_preset": None if tail is None else tail.preset,
            error_key(CFD_METRIC): errors.get(CFD_METRIC),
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
        Metric -> its ranking against the measured one, over the designs
        with that metric's torque and a measurement; a metric with fewer
        than two such designs has none.
    mean_abs_rel_error : dict of str to float or None
        Metric -> mean of ``|torque - measured| / measured`` over the same
        designs (the figure the spec quotes as 14.4 % and 6.6 %).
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

    @property
    def has_tail_cases(self) -> bool:
        """Some design came with a tail case (finished or not)."""
        return any(d.row.tail is not None for d in self.designs)

    def metrics_with_torques(self) -> tuple[str, ...]:
        """The metrics some design has a torque by: the models' when a C_d is
        ranked, ``tau_cfd`` when a tail case finished."""
        found = tuple(m for m in METRICS if any(d.torques is not None for d in self.designs))
        if any(d.row.tail_torque_Nm is not None for d in self.designs):
            found += (CFD_METRIC,)
        return found

    def tail_record(self) -> dict | None:
        """The CFD torques of the tail cases: how many, and which pairs their
        uncertainty cannot separate (the first :data:`LISTED_MAX`, in order of
        the CFD torque); None without tail cases."""
        if not self.has_tail_cases:
            return None
        with_torque = sorted((d for d in self.designs if d.row.tail_torque_Nm is not None),
                             key=lambda d: (-d.row.tail_torque_Nm, d.design))
        known = [d for d in with_torque if d.torque_uncertainty_Nm(CFD_METRIC) is not None]
        listed: list[list[str]] = []
        count = 0
        if len(known) > 1:
            torque = np.array([d.row.tail_torque_Nm for d in known])
            spread = np.array([d.torque_uncertainty_Nm(CFD_METRIC) for d in known])
            count = int(overlap_counts(torque, spread).sum()) // 2
            pairs = overlapping_pairs(torque, spread)
            if pairs is not None:
                # Positions in order of the CFD torque: each pair (higher, lower), in that order.
                first, second = pairs
                ordered = sorted(zip(np.minimum(first, second).tolist(), np.maximum(first, second).tolist()))
                listed = [[known[i].design, known[j].design] for i, j in ordered[:LISTED_MAX]]
        return {"designs_with_tail_case": sum(1 for d in self.designs if d.row.tail is not None),
                "designs_with_torque": len(with_torque), "designs_with_uncertainty": len(known),
                "pairs": pair_count(len(known)), "not_separated_pairs": count,
                "not_separated": listed, "listed_max": LISTED_MAX,
                "rule": "two tail torques are not separated when their intervals torque +- uncertainty overlap"}

    def style_record(self) -> dict | None:
        """Style 2 against style 1 per frame (``drag_inducers.ranking.style_pairs``),
        for every metric with torques and the measurement; None without a pair."""
        paired = style_pairs(d.design for d in self.designs)
        if not paired:
            return None
        wanted = [self.design(name) for _, *names in paired for name in names]
        torques = {m: {d.design: d.torque_Nm(m) for d in wanted if d.torque_Nm(m) is not None}
                   for m in self.metrics_with_torques()}
        spread = {m: {d.design: d.torque_uncertainty_Nm(m) for d in wanted} for m in torques}
        measured = {d.design: d.measured_torque_Nm for d in wanted if d.measured_torque_Nm is not None}
        if measured:
            torques[MEASURED_KEY] = measured
        return style_comparison(torques, spread)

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
            "metric_model": (CFD_WORDS if self.metric == CFD_METRIC
                             else TorqueModel.from_metric(self.metric).words),
            "rank_rule": "rank 1 = largest torque by the metric; equal torques share a rank",
            "ranked_statuses": sorted(RANKABLE_STATUSES),
            "rows": [d.to_record() for d in self.designs],
            "not_ranked": [d.design for d in self.unranked],
            "measured": self.measured,
            "separation": self.separation_record(),
            "mean_abs_rel_error": None if self.mean_abs_rel_error is None else dict(self.mean_abs_rel_error),
            "agreement": None if self.comparison is None else self.comparison.to_record(),
            "agreement_by_metric": {m: c.to_record() for m, c in self.comparisons.items()},
            "tail_cfd": self.tail_record(),
            "style_pairs": self.style_record(),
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
    metric : {"tau_point", "tau_distributed", "tau_amv", "tau_cfd"}
        The torque that ranks the designs: a model's, or the CFD's of the
        rows' tail cases; ``tau_amv`` by default (see the module notes).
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
        positive finite numbers; ``omega_rad_per_s``, ``tail_radius_m`` or
        ``count`` for a tail case run at another operating point; each naming
        the design.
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
    for row in rows:
        _check_tail_point(row, point)

    rankable = [row for row in rows if row.rankable]
    torques = dict(zip((row.design for row in rankable), batch_torques(rankable, point)))
    ranks = {m: competition_ranks({name: t.torque_Nm(m) for name, t in torques.items()})
             for m in METRICS}
    if metric == CFD_METRIC or any(row.tail is not None for row in rows):
        ranks[CFD_METRIC] = competition_ranks({row.design: row.tail_torque_Nm for row in rows
                                               if row.tail_torque_Nm is not None})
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
        cfd = row.tail_torque_Nm
        if metric == CFD_METRIC:
            if cfd is not None and point.pendulum_moment_Nm is not None:
                angle = max_balance_angle_deg(cfd, point.pendulum_moment_Nm)
        elif t is not None and t.max_balance_angle_by_model_deg is not None:
            angle = t.max_balance_angle_by_model_deg[TorqueModel.from_metric(metric)]
        if tau_e is not None and (t is not None or cfd is not None):
            errors = {} if t is None else {m: (t.torque_Nm(m) - tau_e) / tau_e for m in METRICS}
            if cfd is not None:
                errors[CFD_METRIC] = (cfd - tau_e) / tau_e
        items.append(RankedDesign(
            row=row, frontal_area_m2=float(area), torques=t, metric=metric,
            rank=ranks[metric].get(row.design),
            rank_by_metric={m: ranks[m].get(row.design) for m in ranks},
            max_balance_angle_deg=angle, measured_torque_Nm=tau_e,
            cd_effective=None if cd_e is None else float(cd_e), rel_error=errors))

    ranked = _separated(sorted((d for d in items if d.ranked), key=lambda d: (d.rank, d.design)), metric)
    unranked = [d for d in items if not d.ranked]

    comparisons = {}
    mean_errors = {}
    for m in ranks:
        # In rank order by the metric: a comparison lists its designs so.
        common = sorted((d for d in items if d.measured_torque_Nm is not None and d.torque_Nm(m) is not None),
                        key=lambda d: (ranks[m][d.design], d.design))
        if common:
            mean_errors[m] = float(np.mean([abs(d.rel_error[m]) for d in common]))
        if len(common) >= 2:
            truth = {d.design: d.measured_torque_Nm for d in common}
            comparisons[m] = compare_rankings({d.design: d.torque_Nm(m) for d in common}, truth, m,
                                              {d.design: d.torque_uncertainty_Nm(m) for d in common})
    mean_errors = mean_errors or None
    return Ranking(point=point, metric=metric, designs=tuple(ranked + unranked), comparisons=comparisons,
                   mean_abs_rel_error=mean_errors)


def _check_tail_point(row: RankRow, point: OperatingPoint) -> None:
    """Refuse a finished tail case run at another speed, DI radius, DI count or air density than
    ``point``, or whose torque implies an effective C_d outside :data:`TAIL_CD_RANGE`."""
    tail = row.tail
    if tail is None or tail.torque_Nm is None:
        return
    where = f"design {row.design}: its tail case" + (f" {tail.origin}" if tail.origin else "")

    def off(a: float, b: float) -> bool:
        return abs(a - b) > TAIL_POINT_REL_TOL * max(abs(a), abs(b))

    if tail.omega_rad_per_s is not None and off(abs(tail.omega_rad_per_s), point.omega_rad_per_s):
        raise InvalidDesign("omega_rad_per_s", f"{where} spun at {abs(tail.omega_rad_per_s):g} rad/s, but the "
                                               f"ranking is at omega = {point.omega_rad_per_s:g} rad/s; a CFD "
                                               "torque is only that of its own speed")
    if tail.di_radius_m is not None and off(tail.di_radius_m, point.tail_radius_m):
        raise InvalidDesign("tail_radius_m", f"{where} carries its DIs at {tail.di_radius_m * 100:g} cm from the "
                                             f"axis, but the ranking's tail radius is {point.tail_radius_m * 100:g} cm")
    if tail.di_count is not None and tail.di_count != point.count:
        raise InvalidDesign("count", f"{where} carries {tail.di_count} DIs, but the ranking is of "
                                     f"{point.count} DIs on the tail")
    if tail.rho_kg_per_m3 is not None and off(tail.rho_kg_per_m3, point.rho_kg_per_m3):
        # Not rescaled: the solver's torque is rho times its kinematic one only at
        # the same kinematic viscosity, and air of another density has another
        # (another Reynolds number), which the case did not solve.
        raise InvalidDesign("rho_kg_per_m3", f"{where} ran in air of {tail.rho_kg_per_m3:g} kg/m^3, but the "
                                             f"ranking is at rho = {point.rho_kg_per_m3:g} kg/m^3; a CFD torque "
                                             f"is that of its own air (at another density the Reynolds number "
                                             f"differs too), so it is not rescaled: rank at "
                                             f"{tail.rho_kg_per_m3:g} kg/m^3")
    area = row.frame.frontal_area_m2
    cd_e = tail.torque_Nm / point_factor_Nm(area, point.omega_rad_per_s, point.tail_radius_m, point.count,
                                            point.rho_kg_per_m3)
    low, high = TAIL_CD_RANGE
    if not low <= cd_e <= high:
        raise InvalidDesign("tail_case", f"{where}: its torque of {tail.torque_Nm:g} N m, read from its moment "
                                         f"files, implies an effective C_d of {cd_e:.4g} for {point.count} DIs of "
                                         f"{area * 1e4:.4g} cm^2 at omega = {point.omega_rad_per_s:g} rad/s, "
                                         f"L = {point.tail_radius_m * 100:g} cm: outside [{low:g}, {high:g}], no "
                                         f"drag torque of this tail (edited or broken moment files?)")


def _separated(ranked: list[RankedDesign], metric: str) -> list[RankedDesign]:
    """``ranked`` (in rank order) with the designs each is not separated from, by ``metric``."""
    known = [i for i, d in enumerate(ranked) if d.torque_uncertainty_Nm(metric) is not None]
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

