"""Agreement of a ranking with a reference: Spearman's rho, discordant pairs, ties."""

import itertools

import numpy as np
import pytest
from scipy import stats

from drag_inducers.ranking.agreement import LISTED_MAX, compare_rankings, spearman_rho
from drag_inducers.ranking.agreement import competition_ranks as _competition_ranks
from drag_inducers.ranking.rank import rank_designs
from drag_inducers.ranking.rows import OperatingPoint, RankRow
from drag_inducers.rig import RIG_OMEGA_RAD_PER_S, RIG_TAIL_RADIUS_M, RIG_TORQUE_NM


def test_round_off_is_no_order_in_a_comparison():
    c = compare_rankings({"A": 1.0, "B": 1.0 + 1e-15, "C": 0.5}, {"A": 2.0, "B": 1.0, "C": 0.1}, "tau_amv")
    assert c.discordant_pairs == () and c.model_rank == {"A": 1, "B": 1, "C": 3}


def test_spearman_against_a_hand_computation():
    # Ranks of x: 1 2 3 4 5; of y: 1 3 2 5 4; d^2 = 0 1 1 1 1 -> 1 - 6 * 4 / (5 * 24) = 0.8.
    assert spearman_rho([5, 4, 3, 2, 1], [50, 30, 40, 10, 20]) == pytest.approx(0.8, rel=1e-12)
    assert spearman_rho([1, 2, 3], [30, 20, 10]) == pytest.approx(-1.0, rel=1e-12)
    assert spearman_rho([1, 1, 1], [1, 2, 3]) is None
    with pytest.raises(ValueError, match="shape"):
        spearman_rho([1, 2], [1, 2, 3])


def test_spearman_with_ties_is_that_of_scipy():
    x = [3.0, 1.0, 2.0, 2.0, 5.0, 4.0, 4.0]
    y = [2.5, 0.5, 3.0, 1.0, 6.0, 4.0, 5.0]
    assert spearman_rho(x, y) == pytest.approx(stats.spearmanr(x, y).statistic, rel=1e-12)


def test_discordant_pairs_of_a_small_case():
    measured = {"A": 4.0, "B": 3.0, "C": 2.0, "D": 1.0}
    model = {"A": 0.30, "B": 0.40, "C": 0.20, "D": 0.10}  # A and B swapped
    c = compare_rankings(model, measured, "tau_point")
    assert c.designs == ("A", "B", "C", "D") and c.n_pairs == 6
    assert c.discordant_pairs == (("A", "B"),)
    assert c.same_place == ("C", "D") and c.moved == ("A", "B") and not c.agrees
    assert c.spearman_rho == pytest.approx(0.8, rel=1e-12)
    text = c.summary()
    assert "1 of 6 pairs ordered differently (the model puts B above A)" in text
    assert "Agrees on C (3), D (4); disagrees on A (model 2, measured 1), B (model 1, measured 2)." in text
    record = c.to_record()
    assert record["discordant_pairs"] == [["A", "B"]] and record["text"] == text


def test_a_reversed_ranking_has_every_pair_discordant():
    c = compare_rankings({"A": 1.0, "B": 2.0, "C": 3.0}, {"A": 3.0, "B": 2.0, "C": 1.0}, "tau_amv")
    assert set(c.discordant_pairs) == {("A", "B"), ("A", "C"), ("B", "C")}
    assert c.spearman_rho == pytest.approx(-1.0) and c.same_place == ("B",)


def test_a_tie_is_not_a_discordant_pair_and_only_common_designs_count():
    c = compare_rankings({"A": 1.0, "B": 1.0, "C": 0.5, "extra": 9.0}, {"A": 2.0, "B": 1.0, "C": 0.1}, "tau_amv")
    assert c.designs == ("A", "B", "C") and c.discordant_pairs == () and c.agrees
    with pytest.raises(ValueError, match="two designs"):
        compare_rankings({"A": 1.0}, {"A": 1.0, "B": 2.0}, "tau_amv")


RIG = OperatingPoint(RIG_OMEGA_RAD_PER_S, RIG_TAIL_RADIUS_M)


def rows_with(rig, relative: float | None, **extra):
    """The rig rows at their C_dE, each with an uncertainty of ``relative`` of its C_d."""
    return [RankRow(name, frame, style, cd, "test", cd_uncertainty=None if relative is None else relative * cd,
                    cd_uncertainty_source=None if relative is None else "test band", **extra)
            for name, (frame, style, cd) in rig.items()]


def test_the_comparison_counts_the_pairs_the_uncertainty_cannot_separate(rig):
    # C_d 1.5 for every design: the models' own order, far from the measured one in places.
    rows = [RankRow(name, frame, style, 1.5, "cfd", cd_uncertainty=0.075) for name, (frame, style, _) in rig.items()]
    ranking = rank_designs(rows, RIG, measured_torques_Nm=RIG_TORQUE_NM)
    c = ranking.comparison
    names = list(c.designs)
    torque = {d.design: d.torque_Nm(c.metric) for d in ranking.ranked}
    spread = {d.design: d.torque_uncertainty_Nm(c.metric) for d in ranking.ranked}
    overlapping = [(a, b) for a, b in itertools.combinations(names, 2)
                   if abs(torque[a] - torque[b]) <= spread[a] + spread[b]]
    discordant = [(a, b) for a, b in overlapping
                  if (c.model_rank[a] - c.model_rank[b]) * (c.measured_rank[a] - c.measured_rank[b]) < 0]
    assert c.n_with_uncertainty == 10 and c.n_pairs_with_uncertainty == 45
    assert c.n_not_separated == len(overlapping) > 0
    assert c.n_discordant_not_separated == len(discordant) and c.n_discordant > 0
    assert c.discordant_not_separated == tuple((a, b) in overlapping or (b, a) in overlapping
                                               for a, b in c.discordant_pairs)
    record = ranking.to_record()["agreement"]
    assert record["not_separated_pairs"] == len(overlapping)
    assert record["discordant_not_separated_pairs"] == len(discordant)
    assert f"{len(overlapping)} of 45 pairs are not separated" in record["text"]
    assert f"{len(discordant)} of the {c.n_discordant} discordant pairs among them" in record["text"]


def test_without_uncertainties_the_comparison_counts_nothing_and_says_nothing(rig):
    ranking = rank_designs(rows_with(rig, None), RIG, measured_torques_Nm=RIG_TORQUE_NM)
    c = ranking.comparison
    assert c.n_not_separated is None and c.n_discordant_not_separated is None and c.n_with_uncertainty == 0
    assert "not separated" not in c.summary()
    assert ranking.to_record()["separation"]["designs_with_uncertainty"] == 0


def test_designs_without_an_uncertainty_are_counted_apart(rig):
    rows = rows_with(rig, 0.05)
    unknown = {"a.1", "e.1"}
    rows = [RankRow(r.design, r.frame, r.style, r.cd, r.cd_source) if r.design in unknown else r for r in rows]
    c = rank_designs(rows, RIG, metric="tau_point", measured_torques_Nm=RIG_TORQUE_NM).comparison
    assert c.n_with_uncertainty == 8 and c.n_pairs_with_uncertainty == 28
    assert "17 pairs involve a design whose C_d has no stated uncertainty (2 designs)" in c.summary()


def _discordant_brute(model: dict, measured: dict) -> list[tuple[str, str]]:
    """The pairs the model orders against the measurement, by the definition."""
    model_rank, measured_rank = _competition_ranks(model), _competition_ranks(measured)
    ordered = sorted(measured, key=lambda n: (measured_rank[n], n))
    pairs = []
    for i, a in enumerate(ordered):
        for b in ordered[i + 1:]:
            if measured_rank[a] < measured_rank[b] and model_rank[a] > model_rank[b]:
                pairs.append((a, b))
    return pairs


@pytest.mark.parametrize("seed", range(6))
def test_discordant_pairs_are_counted_and_listed_as_the_definition_says(seed):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(2, 400))
    levels = int(rng.integers(2, 50))  # few levels: many ties
    names = [f"x{i:03d}" for i in rng.permutation(n)]
    model = dict(zip(names, rng.integers(0, levels, n).astype(float) + 1.0))
    measured = dict(zip(names, rng.integers(0, levels, n).astype(float) + 1.0))
    comparison = compare_rankings(model, measured, "tau_amv")
    brute = _discordant_brute(model, measured)
    assert comparison.n_discordant == len(brute)
    assert list(comparison.discordant_pairs) == brute[:LISTED_MAX]
    assert comparison.agrees == (not brute)


def test_spearman_on_ten_thousand_designs_is_that_of_scipy():
    rng = np.random.default_rng(7)
    x = rng.integers(0, 2_000, 10_000).astype(float)  # ties
    y = x + rng.normal(0.0, 300.0, 10_000)
    assert spearman_rho(x, y) == pytest.approx(stats.spearmanr(x, y).statistic, rel=1e-12)

