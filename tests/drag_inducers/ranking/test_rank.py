"""rank_designs: the rank rules, the metrics, the measured errors, the record.

The rig check: at the effective C_d of each rig design (the point model
inverted on its measured torque, spec section 6) the point model gives back
the measured torque and hence the measured ranking; the other models scale
each design's torque by a factor of its geometry alone.
"""

import csv
import io

import pytest

from drag_inducers.frame import FrameDesign
from drag_inducers.ranking.output import ranking_csv
from drag_inducers.ranking.rank import rank_designs
from drag_inducers.ranking.rows import DEFAULT_METRIC, METRICS, OperatingPoint, RankRow
from drag_inducers.ranking.torque import effective_cd, max_balance_angle_deg, tail_torques
from drag_inducers.rig import RIG_OMEGA_RAD_PER_S, RIG_TAIL_RADIUS_M, RIG_TORQUE_NM
from geomtools.errors import InvalidDesign


RIG = OperatingPoint(RIG_OMEGA_RAD_PER_S, RIG_TAIL_RADIUS_M)


#: The rig's measured order, largest torque first (spec section 7).
MEASURED_ORDER = ["a.2", "a.1", "b.2", "b.1", "d.2", "d.1", "c.2", "c.1", "e.2", "e.1"]


def test_measured_order_is_the_spec_table():
    assert sorted(RIG_TORQUE_NM, key=RIG_TORQUE_NM.get, reverse=True) == MEASURED_ORDER


@pytest.mark.parametrize("metric", ["tau_distributed", "tau_amv"])
def test_strip_models_swap_only_a1_and_b2(rig_rows, metric):
    ranking = rank_designs(rig_rows, RIG, metric=metric, measured_torques_Nm=RIG_TORQUE_NM)
    comparison = ranking.comparison
    # At C_dE each strip model multiplies a design's measured torque by a factor
    # of its geometry; style 2 of the I frame gains most (its long side is
    # radial), which lifts b.2 (23.02 mN m) past a.1 (24.98).
    assert comparison.discordant_pairs == (("a.1", "b.2"),)
    assert set(comparison.moved) == {"a.1", "b.2"}
    assert comparison.model_rank["b.2"] == 2 and comparison.measured_rank["b.2"] == 3
    # Hand computation: d = 1 for a.1 and b.2, 0 for the rest.
    assert comparison.spearman_rho == pytest.approx(1 - 6 * 2 / (10 * (10 ** 2 - 1)), rel=1e-12)
    text = comparison.summary()
    assert "Agrees on a.2 (1), b.1 (4)" in text and "disagrees on a.1 (model 3, measured 2)" in text


def test_strip_models_exceed_the_point_model_at_cd_e(rig_rows):
    ranking = rank_designs(rig_rows, RIG, measured_torques_Nm=RIG_TORQUE_NM)
    for item in ranking.designs:
        assert item.rel_error["tau_distributed"] > 0 and item.rel_error["tau_amv"] > 0
    errors = ranking.mean_abs_rel_error
    assert errors["tau_point"] == pytest.approx(0.0, abs=1e-12)
    assert 0.10 < errors["tau_distributed"] < errors["tau_amv"] < 0.25


def test_default_metric_is_the_mass_averaged_velocity(rig_rows):
    assert DEFAULT_METRIC == "tau_amv"
    assert rank_designs(rig_rows, RIG).metric == "tau_amv"


@pytest.mark.parametrize("metric", METRICS)
def test_rank_one_is_the_largest_torque_of_the_metric(rig_rows, metric):
    ranking = rank_designs(list(reversed(rig_rows)), RIG, metric=metric)
    torques = [d.torque_Nm(metric) for d in ranking.designs]
    assert torques == sorted(torques, reverse=True)
    assert [d.rank for d in ranking.designs] == list(range(1, len(rig_rows) + 1))
    for item in ranking.designs:
        assert item.rank_by_metric[metric] == item.rank
        # Each torque is tail_torques at the operating point.
        direct = tail_torques(item.row.frame, item.row.style, cd=item.row.cd, omega_rad_per_s=150.0,
                              tail_radius_m=0.05)
        assert item.torque_Nm(metric) == pytest.approx(getattr(direct, f"{metric}_Nm"), rel=1e-12)
        assert item.frontal_area_m2 == pytest.approx(item.row.frame.frontal_area_m2, rel=1e-12)


def test_equal_torques_share_a_rank(rig):
    frame, style, _ = rig["a.1"]
    rows = [RankRow("x", frame, style, 1.4, "csv"), RankRow("w", frame, style, 1.4, "csv"),
            RankRow("big", frame, style, 2.0, "csv"), RankRow("small", frame, style, 1.0, "csv")]
    ranking = rank_designs(rows, RIG)
    assert [(d.design, d.rank) for d in ranking.designs] == [("big", 1), ("w", 2), ("x", 2), ("small", 4)]


@pytest.mark.parametrize("family, n_ribs", [("a", 2), ("c", 3), ("d", 4), ("e", 5)])
def test_connection_style_ties_where_a_model_cannot_see_it(rig, family, n_ribs):
    # Both styles of one DI at one C_d, as a uniform-flow CFD C_d gives them.
    # tau_dist = q omega^2 int (L + x)^3 dA, with x the radial offset from the
    # DI centre: the point model keeps only the area; the amv model, whose
    # lever is M2 / M1 = L + int x^2 dA / (L A), adds the second moment; the
    # distributed model adds the second and third.  n-fold symmetry makes the
    # moments of order < n the same in every direction (odd ones zero), so
    # the style drops out of the amv model for n >= 3 and of the distributed
    # one for n >= 4; both torques then differ only by round-off.
    frame, _, _ = rig[f"{family}.1"]
    assert frame.n_ribs == n_ribs
    rows = [RankRow(f"{family}.{s}", frame, s, 1.4, "cfd (ci preset)") for s in (1, 2)]
    sees_style = {"tau_point": False, "tau_amv": n_ribs == 2, "tau_distributed": n_ribs <= 3}
    for metric, sees in sees_style.items():
        ranking = rank_designs(rows, RIG, metric=metric)
        one, two = (ranking.design(f"{family}.{s}").torque_Nm(metric) for s in (1, 2))
        if sees:
            # Style 2 gains for the I frame (its long side is radial); for
            # n = 3 the distributed model favours style 1, by 0.6 %.
            assert abs(two - one) > 1e-3 * one, metric
            assert sorted(d.rank for d in ranking.designs) == [1, 2]
        else:
            assert two == pytest.approx(one, rel=1e-12), metric
            assert [d.rank for d in ranking.designs] == [1, 1], metric
            assert [d.design for d in ranking.designs] == [f"{family}.1", f"{family}.2"]


def test_failed_and_cd_less_rows_keep_their_status_and_are_not_ranked(rig):
    rows = []
    for name, (frame, style, cd) in rig.items():
        if name == "a.2":
            rows.append(RankRow(name, frame, style, None, "cfd (ci preset)", status="failed",
                                reason="simpleFoam failed: the solver diverged"))
        elif name == "c.1":
            rows.append(RankRow(name, frame, style, None, "csv", status="no_cd"))
        else:
            rows.append(RankRow(name, frame, style, cd, "csv"))
    ranking = rank_designs(rows, OperatingPoint(150.0, 0.05, pendulum_moment_Nm=0.048),
                           measured_torques_Nm=RIG_TORQUE_NM)
    assert [d.design for d in ranking.unranked] == ["a.2", "c.1"]
    assert [d.design for d in ranking.designs[-2:]] == ["a.2", "c.1"]
    for item in ranking.unranked:
        assert item.rank is None and item.torques is None and item.rel_error is None
        assert item.max_balance_angle_deg is None
        assert item.rank_by_metric == {m: None for m in METRICS}
        # The measurement and its C_dE need no C_d of ours.
        assert item.measured_torque_Nm == RIG_TORQUE_NM[item.design] and item.cd_effective > 0
    assert ranking.design("a.2").status == "failed"
    assert ranking.design("a.2").to_record()["reason"] == "simpleFoam failed: the solver diverged"
    assert [d.rank for d in ranking.ranked] == list(range(1, 9))
    assert "a.2" not in ranking.comparison.designs and len(ranking.comparison.designs) == 8
    assert ranking.to_record()["not_ranked"] == ["a.2", "c.1"]


def test_not_converged_cfd_is_ranked_with_its_status(rig):
    frame, style, _ = rig["d.2"]
    ranking = rank_designs([RankRow("d.2", frame, style, 1.3, "cfd (ci preset)", status="not_converged")], RIG)
    assert ranking.designs[0].rank == 1 and ranking.designs[0].status == "not_converged"


def test_names_must_be_unique_and_rows_given(rig_rows):
    with pytest.raises(InvalidDesign, match="a.1 appears twice"):
        rank_designs(rig_rows + rig_rows[:1], RIG)
    with pytest.raises(InvalidDesign, match="no designs"):
        rank_designs([], RIG)
    with pytest.raises(InvalidDesign) as err:
        rank_designs(rig_rows, RIG, metric="tau_max")
    assert err.value.field == "metric"


def test_a_di_across_the_axis_is_an_error_naming_the_design(rig_rows):
    with pytest.raises(InvalidDesign, match="design a.1: tail radius") as err:
        rank_designs(rig_rows, OperatingPoint(150.0, 0.01))
    assert err.value.field == "tail_radius_m"


@pytest.mark.parametrize("metric", METRICS)
def test_balance_angle_is_that_of_the_metric_torque(rig_rows, metric):
    moment = 0.020
    ranking = rank_designs(rig_rows, OperatingPoint(150.0, 0.05, pendulum_moment_Nm=moment), metric=metric)
    for item in ranking.designs:
        tau = item.torque_Nm(metric)
        assert item.max_balance_angle_deg == pytest.approx(max_balance_angle_deg(tau, moment), rel=1e-12)
        if tau >= moment:
            assert item.max_balance_angle_deg == 90.0
    assert rank_designs(rig_rows, RIG).designs[0].max_balance_angle_deg is None


def test_measured_errors_are_relative_to_the_measurement(rig):
    frame, style, _ = rig["c.2"]
    ranking = rank_designs([RankRow("c.2", frame, style, 1.4, "csv"), RankRow("mine", frame, style, 1.5, "csv")],
                           RIG, measured_torques_Nm={"c.2": 0.01546, "elsewhere": 0.5})
    item = ranking.design("c.2")
    for metric in METRICS:
        model = item.torque_Nm(metric)
        assert item.rel_error[metric] == pytest.approx((model - 0.01546) / 0.01546, rel=1e-12)
    assert item.cd_effective == pytest.approx(effective_cd(0.01546, frame.frontal_area_m2, 150.0, 0.05), rel=1e-12)
    mine = ranking.design("mine")
    assert mine.measured_torque_Nm is None and mine.rel_error is None and mine.cd_effective is None
    # One measured design is no ranking to compare with.
    assert ranking.comparisons == {} and ranking.comparison is None
    assert ranking.mean_abs_rel_error["tau_point"] == pytest.approx(abs(item.rel_error["tau_point"]), rel=1e-12)
    with pytest.raises(InvalidDesign, match="measured torque of c.2"):
        rank_designs([RankRow("c.2", frame, style, 1.4, "csv")], RIG, measured_torques_Nm={"c.2": -1.0})


def test_record_is_plain_data(rig_rows):
    import json

    record = rank_designs(rig_rows, OperatingPoint(150.0, 0.05, pendulum_moment_Nm=0.048),
                          measured_torques_Nm=RIG_TORQUE_NM).to_record()
    text = json.dumps(record, allow_nan=False)
    assert json.loads(text)["agreement"]["metric"] == "tau_amv"
    assert set(record["agreement_by_metric"]) == set(METRICS)
    row = record["rows"][0]
    for key in ("design", "status", "rank", "cd", "cd_source", "frontal_area_m2", "tau_point_Nm",
                "tau_distributed_Nm", "tau_amv_Nm", "max_balance_angle_deg", "measured_torque_Nm",
                "cd_effective", "rel_error_amv", "n_ribs", "rim_m", "frame_length_m", "style"):
        assert key in row, key


def rows_with(rig, relative: float | None, **extra):
    """The rig rows at their C_dE, each with an uncertainty of ``relative`` of its C_d."""
    return [RankRow(name, frame, style, cd, "test", cd_uncertainty=None if relative is None else relative * cd,
                    cd_uncertainty_source=None if relative is None else "test band", **extra)
            for name, (frame, style, cd) in rig.items()]


def brute_overlaps(torque, spread):
    n = len(torque)
    return [[j for j in range(n) if j != i and torque[i] - spread[i] <= torque[j] + spread[j]
             and torque[j] - spread[j] <= torque[i] + spread[i]] for i in range(n)]


def test_designs_whose_intervals_overlap_are_marked_not_separated(rig):
    """At C_dE the point torques are the rig's measurements; with 3 % on each
    C_d only d.2/d.1 (17.93, 17.25 mN m) and c.2/c.1 (15.46, 14.78) overlap
    (e.2's 12.49 - 3 % = 12.12 is above e.1's 11.72 + 3 % = 12.07).  A
    design with no stated uncertainty is not marked and no one lists it."""
    rows = rows_with(rig, 0.03)
    frame, style, _ = rig["d.2"]
    rows.append(RankRow("catalogue", frame, style, rig["d.2"][2] * 0.99, "catalogue"))
    ranking = rank_designs(rows, RIG, metric="tau_point")
    expected = {"d.2": ("d.1",), "d.1": ("d.2",), "c.2": ("c.1",), "c.1": ("c.2",)}
    for design in ranking.ranked:
        if design.design == "catalogue":
            assert design.not_separated_count is None and design.not_separated_from is None
            assert design.to_record()["torque_uncertainty_Nm"] is None
            continue
        assert design.not_separated_from == expected.get(design.design, ()), design.design
        assert design.not_separated_count == len(expected.get(design.design, ()))
    separation = ranking.to_record()["separation"]
    assert separation["designs_ranked"] == 11 and separation["designs_with_uncertainty"] == 10
    assert separation["pairs"] == 45 and separation["not_separated_pairs"] == 2
    table = {r["design"]: r for r in csv.DictReader(io.StringIO(ranking_csv(ranking)))}
    assert table["d.2"]["not_separated_count"] == "1" and table["d.2"]["not_separated_from"] == "d.1"
    assert table["a.2"]["not_separated_count"] == "0" and table["a.2"]["not_separated_from"] == ""
    assert float(table["a.2"]["torque_uncertainty_Nm"]) == pytest.approx(0.03 * RIG_TORQUE_NM["a.2"], rel=1e-9)
    assert table["catalogue"]["cd_uncertainty"] == table["catalogue"]["not_separated_count"] == ""


def test_the_listing_names_every_overlap_and_joins_them_in_rank_order(rig):
    ranking = rank_designs(rows_with(rig, 0.25), RIG, metric="tau_point")
    names = [d.design for d in ranking.ranked]
    torque = [d.torque_Nm("tau_point") for d in ranking.ranked]
    spread = [d.torque_uncertainty_Nm("tau_point") for d in ranking.ranked]
    for design, partners in zip(ranking.ranked, brute_overlaps(torque, spread)):
        assert design.not_separated_from == tuple(names[j] for j in partners)
    table = {r["design"]: r for r in csv.DictReader(io.StringIO(ranking_csv(ranking)))}
    assert table["a.1"]["not_separated_from"] == ";".join(ranking.design("a.1").not_separated_from)


def test_an_operating_point_that_overflows_the_torques_is_refused():
    rows = [RankRow("x", FrameDesign(2, 0.035, 0.12), 2, 1.4, "csv")]
    for point in (OperatingPoint(1e200, 0.05), OperatingPoint(150.0, 1e120), OperatingPoint(1e-200, 0.05)):
        with pytest.raises(InvalidDesign, match="design x: .*not positive finite torques") as err:
            rank_designs(rows, point)
        assert err.value.field == "operating_point"

