"""Torque uncertainty from C_d, and the designs a ranking cannot separate.

Propagation rests on every torque model being linear in C_d, which is
checked here model by model; the overlap counts, listings and pairs are set
against their definition by brute force.
"""

import csv
import io
import itertools
import math

import numpy as np
import pytest

from drag_inducers.ranking.agreement import compare_rankings
from drag_inducers.ranking.batch_torques import batch_torques
from drag_inducers.optimise import optimise_frames
from drag_inducers.ranking.rows import OperatingPoint, RankRow
from drag_inducers.ranking.rank import rank_designs
from drag_inducers.ranking.output import plot_ranking, ranking_csv
from drag_inducers.rig import PUBLISHED_LIMITS, RIG_OMEGA_RAD_PER_S, RIG_TAIL_RADIUS_M, RIG_TORQUE_NM, rig_designs
from drag_inducers.ranking.separation import overlap_counts, overlap_listing, overlapping_pairs, torque_uncertainty_Nm
from drag_inducers.ranking.torque import TorqueModel, effective_cd, tail_torques
from geomtools.errors import InvalidDesign

RIG = OperatingPoint(RIG_OMEGA_RAD_PER_S, RIG_TAIL_RADIUS_M)


@pytest.fixture(scope="module")
def rig():
    """Rig design name -> (frame, style, C_dE): the point model at C_dE gives the measured torque."""
    out = {}
    for item in rig_designs(optimise_frames(PUBLISHED_LIMITS)):
        frame = item.design.frame
        out[item.name] = (frame, item.design.style,
                          effective_cd(RIG_TORQUE_NM[item.name], frame.frontal_area_m2, RIG_OMEGA_RAD_PER_S,
                                       RIG_TAIL_RADIUS_M))
    return out


def rows_with(rig, relative: float | None, **extra):
    """The rig rows at their C_dE, each with an uncertainty of ``relative`` of its C_d."""
    return [RankRow(name, frame, style, cd, "test", cd_uncertainty=None if relative is None else relative * cd,
                    cd_uncertainty_source=None if relative is None else "test band", **extra)
            for name, (frame, style, cd) in rig.items()]


def brute_overlaps(torque, spread):
    n = len(torque)
    return [[j for j in range(n) if j != i and torque[i] - spread[i] <= torque[j] + spread[j]
             and torque[j] - spread[j] <= torque[i] + spread[i]] for i in range(n)]


# --------------------------------------------------------------------------- propagation


@pytest.mark.parametrize("model", list(TorqueModel))
def test_every_torque_model_is_linear_in_cd(rig, model):
    """What the propagation assumes: tau(k C_d) = k tau(C_d), for one design and for a batch."""
    for name in ("a.2", "c.1", "e.2"):
        frame, style, _ = rig[name]
        base = tail_torques(frame, style, cd=1.2, omega_rad_per_s=150.0, tail_radius_m=0.05)
        rows = [RankRow(name, frame, style, 1.2 * k, "test") for k in (1.0, 0.5, 1.7, 3.0)]
        batch = batch_torques(rows, RIG)
        for k, torques in zip((1.0, 0.5, 1.7, 3.0), batch):
            scaled = tail_torques(frame, style, cd=1.2 * k, omega_rad_per_s=150.0, tail_radius_m=0.05)
            assert getattr(scaled, model.torque_key) == pytest.approx(k * getattr(base, model.torque_key), rel=1e-12)
            assert torques.torque_Nm(model) == pytest.approx(k * batch[0].torque_Nm(model), rel=1e-12)


@pytest.mark.parametrize("model", list(TorqueModel))
def test_the_torque_interval_is_the_cd_interval_carried_exactly(rig, model):
    frame, style, _ = rig["b.2"]
    cd, spread = 1.45, 0.0725
    ranking = rank_designs([RankRow("b.2", frame, style, cd, "cfd", cd_uncertainty=spread)], RIG,
                           metric=model.metric)
    design = ranking.design("b.2")
    torque = design.torque_Nm(model.metric)
    assert design.torque_uncertainty_Nm(model.metric) == pytest.approx(torque * spread / cd, rel=1e-15)
    # The ends of the C_d interval give the ends of the torque interval.
    for sign in (+1, -1):
        end = tail_torques(frame, style, cd=cd + sign * spread, omega_rad_per_s=RIG.omega_rad_per_s,
                           tail_radius_m=RIG.tail_radius_m)
        assert getattr(end, model.torque_key) == pytest.approx(
            torque + sign * design.torque_uncertainty_Nm(model.metric), rel=1e-12)
    record = design.to_record()
    assert record["cd_uncertainty"] == spread
    assert record["torque_uncertainty_Nm"] == design.torque_uncertainty_Nm(model.metric)
    for other in TorqueModel:
        assert record[f"{other.metric}_uncertainty_Nm"] == pytest.approx(
            record[other.torque_key] * spread / cd, rel=1e-15)


def test_an_unknown_uncertainty_propagates_as_unknown():
    assert torque_uncertainty_Nm(0.02, 1.4, None) is None
    assert torque_uncertainty_Nm(None, 1.4, 0.07) is None
    assert torque_uncertainty_Nm(0.02, 1.4, 0.07) == pytest.approx(0.001)


@pytest.mark.parametrize("value, words", [(-0.01, "must not be negative"), (math.nan, "finite"),
                                          (math.inf, "finite"), (True, "finite"), ("0.05", "finite")])
def test_a_row_refuses_a_bad_cd_uncertainty(rig, value, words):
    frame, style, cd = rig["a.1"]
    with pytest.raises(InvalidDesign, match=words) as caught:
        RankRow("a.1", frame, style, cd, "test", cd_uncertainty=value)
    assert caught.value.field == "cd_uncertainty" and "design a.1" in str(caught.value)


def test_a_row_refuses_an_uncertainty_without_a_cd(rig):
    frame, style, _ = rig["a.1"]
    with pytest.raises(InvalidDesign, match="no C_d") as caught:
        RankRow("a.1", frame, style, None, "cfd", status="failed", cd_uncertainty=0.05)
    assert caught.value.field == "cd_uncertainty"


# --------------------------------------------------------------------------- overlap marking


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


@pytest.mark.parametrize("seed", range(6))
def test_overlap_counts_and_listings_match_the_definition(seed):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(2, 60))
    torque = np.sort(rng.uniform(0.0, 10.0, n))[::-1]
    spread = rng.uniform(0.0, 1.5, n) * (rng.uniform(size=n) < 0.85)
    if seed % 2:  # ties and touching ends
        torque, spread = np.round(torque), np.round(spread)
    brute = brute_overlaps(torque, spread)
    assert overlap_counts(torque, spread).tolist() == [len(b) for b in brute]
    for listed_max in (0, 1, 3, n):
        counts, listed = overlap_listing(torque, spread, listed_max)
        assert counts.tolist() == [len(b) for b in brute]
        for i, (names, partners) in enumerate(zip(listed, brute)):
            near = [j for j in partners if abs(j - i) <= listed_max]
            assert names == sorted(names) and set(names) <= set(near)
            assert len(names) == min(listed_max, len(near))
            if len(names) < len(near):  # the nearest in rank were kept
                assert max(abs(j - i) for j in names) <= min(abs(j - i) for j in near if j not in names)
        if listed_max >= n - 1:
            assert listed == brute
    first, second = overlapping_pairs(torque, spread)
    assert sorted(tuple(sorted(pair)) for pair in zip(first.tolist(), second.tolist())) == [
        (i, j) for i, j in itertools.combinations(range(n), 2) if j in brute[i]]
    total = sum(map(len, brute)) // 2
    if total:
        assert overlapping_pairs(torque, spread, budget=total - 1) is None


def test_overlaps_refuse_bad_intervals():
    with pytest.raises(ValueError, match="same n"):
        overlap_counts([1.0, 2.0], [0.1])
    with pytest.raises(ValueError, match="not negative"):
        overlap_counts([1.0, 2.0], [0.1, -0.1])


# --------------------------------------------------------------------------- against the measurement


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


def test_the_chart_draws_error_bars(rig, tmp_path):
    ranking = rank_designs(rows_with(rig, 0.05), RIG, measured_torques_Nm=RIG_TORQUE_NM)
    data = plot_ranking(ranking, tmp_path / "ranking.png").read_bytes()
    assert data.startswith(b"\x89PNG\r\n\x1a\n")
