"""rank_designs by the CFD torque of the spinning tail (``tau_cfd``), the models beside it.

Pure: rows carry a :class:`TailTorque` as a tail case would give it; reading
real case folders is in tests/aerotail/test_rank_tail_cases.py.
"""

import pytest

from drag_inducers.optimise import optimise_frames
from drag_inducers.ranking.rank import rank_designs
from drag_inducers.ranking.rows import CFD_METRIC, OperatingPoint, RankRow, TailTorque
from drag_inducers.ranking.torque import max_balance_angle_deg
from drag_inducers.rig import PUBLISHED_LIMITS, RIG_TORQUE_NM, rig_designs
from geomtools.errors import InvalidDesign


RIG = OperatingPoint(150.0, 0.05)


@pytest.fixture(scope="module")
def rig():
    return {item.name: (item.design.frame, item.design.style)
            for item in rig_designs(optimise_frames(PUBLISHED_LIMITS))}


def tail(torque_Nm, spread_Nm=0.2e-3, **extra):
    base = dict(status="converged", torque_Nm=torque_Nm, uncertainty_Nm=spread_Nm,
                parts_Nm={"di": 0.9 * torque_Nm, "rod_hub": 0.1 * torque_Nm}, omega_rad_per_s=150.0,
                di_radius_m=0.05, di_count=2)
    return TailTorque(**{**base, **extra})


def test_ranked_by_tau_cfd_with_the_models_beside(rig):
    rows = [RankRow("a.2", *rig["a.2"], 1.40, "csv", tail=tail(14.5e-3)),
            RankRow("a.1", *rig["a.1"], 1.38, "csv", tail=tail(13.0e-3)),
            RankRow("e.1", *rig["e.1"], None, "none", status="no_cd", tail=tail(6.0e-3)),
            RankRow("c.1", *rig["c.1"], 1.30, "csv"),
            RankRow("c.2", *rig["c.2"], 1.31, "csv", tail=TailTorque("failed", reason="diverged"))]
    point = OperatingPoint(150.0, 0.05, pendulum_moment_Nm=0.048)
    ranking = rank_designs(rows, point, metric=CFD_METRIC, measured_torques_Nm=RIG_TORQUE_NM)
    assert [d.design for d in ranking.ranked] == ["a.2", "a.1", "e.1"]
    assert [d.design for d in ranking.unranked] == ["c.1", "c.2"]
    a2 = ranking.design("a.2")
    assert a2.torque_Nm(CFD_METRIC) == 14.5e-3 and a2.torque_uncertainty_Nm(CFD_METRIC) == 0.2e-3
    assert a2.rel_error[CFD_METRIC] == pytest.approx(14.5e-3 / RIG_TORQUE_NM["a.2"] - 1, rel=1e-12)
    assert a2.max_balance_angle_deg == pytest.approx(max_balance_angle_deg(14.5e-3, 0.048))
    # The models' torques are there beside the CFD's, and their ranks too.
    assert a2.torques is not None and a2.rank_by_metric["tau_amv"] in (1, 2)
    assert ranking.design("e.1").torques is None and ranking.design("e.1").rank_by_metric["tau_amv"] is None
    assert ranking.design("c.1").rank_by_metric["tau_amv"] is not None and ranking.design("c.1").rank is None
    record = ranking.design("a.2").to_record()
    assert record["tau_cfd_Nm"] == 14.5e-3 and record["torque_uncertainty_Nm"] == 0.2e-3
    assert record["tau_cfd_di_Nm"] == pytest.approx(0.9 * 14.5e-3) and record["cfd_status"] == "converged"
    assert ranking.design("c.2").to_record()["cfd_reason"] == "diverged"
    # Every metric with torques is set against the rig over its own designs.
    assert ranking.comparisons[CFD_METRIC].designs == ("a.2", "a.1", "e.1")
    assert ranking.comparisons["tau_amv"].designs == ("a.2", "a.1", "c.2", "c.1")
    errors = [14.5e-3 / RIG_TORQUE_NM["a.2"] - 1, 13e-3 / RIG_TORQUE_NM["a.1"] - 1, 6e-3 / RIG_TORQUE_NM["e.1"] - 1]
    assert ranking.mean_abs_rel_error[CFD_METRIC] == pytest.approx(sum(map(abs, errors)) / 3, rel=1e-12)
    full = ranking.to_record()
    assert full["metric_model"] == "CFD of the spinning tail"
    assert full["tail_cfd"]["designs_with_tail_case"] == 4 and full["tail_cfd"]["designs_with_torque"] == 3
    assert full["agreement"]["text"].startswith("The CFD of the spinning tail against the measurement, 3 designs")


def test_a_ranking_without_tail_cases_keeps_its_record(rig):
    ranking = rank_designs([RankRow("a.1", *rig["a.1"], 1.38, "csv")], RIG)
    record = ranking.to_record()
    assert record["tail_cfd"] is None and record["style_pairs"] is None
    assert set(ranking.designs[0].rank_by_metric) == {"tau_point", "tau_distributed", "tau_amv"}
    # Ranked by the CFD without a tail case (a study run without its CFD), nothing is ranked.
    by_cfd = rank_designs([RankRow("a.1", *rig["a.1"], 1.38, "csv")], RIG, metric=CFD_METRIC)
    assert by_cfd.ranked == () and by_cfd.designs[0].torques is not None


@pytest.mark.parametrize("extra, field", [
    ({"omega_rad_per_s": 100.0}, "omega_rad_per_s"),
    ({"di_radius_m": 0.04}, "tail_radius_m"),
    ({"di_count": 3}, "count"),
])
def test_a_tail_case_at_another_operating_point_is_refused(rig, extra, field):
    rows = [RankRow("a.1", *rig["a.1"], None, "none", status="no_cd", tail=tail(13e-3, **extra))]
    with pytest.raises(InvalidDesign, match="design a.1: its tail case") as info:
        rank_designs(rows, RIG, metric=CFD_METRIC)
    assert info.value.field == field
    # The opposite spin is the same speed.
    rows = [RankRow("a.1", *rig["a.1"], None, "none", status="no_cd", tail=tail(13e-3, omega_rad_per_s=-150.0))]
    assert rank_designs(rows, RIG, metric=CFD_METRIC).designs[0].rank == 1


def test_the_tail_separation_lists_the_pairs_in_cfd_order(rig):
    torques = {"a.2": 14.5, "a.1": 13.0, "b.2": 11.2, "b.1": 11.0, "d.2": 9.3, "d.1": 9.0}
    rows = [RankRow(name, *rig[name], None, "none", status="no_cd", tail=tail(t * 1e-3)) for name, t in torques.items()]
    record = rank_designs(rows, RIG, metric=CFD_METRIC).to_record()
    assert record["tail_cfd"]["not_separated"] == [["b.2", "b.1"], ["d.2", "d.1"]]
    assert record["tail_cfd"]["not_separated_pairs"] == 2 and record["tail_cfd"]["pairs"] == 15
    by_name = {row["design"]: row for row in record["rows"]}
    assert by_name["b.2"]["not_separated_from"] == ["b.1"] and by_name["a.2"]["not_separated_from"] == []


