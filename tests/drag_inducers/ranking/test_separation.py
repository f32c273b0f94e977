"""Torque uncertainty from C_d, and the designs a ranking cannot separate.

Propagation rests on every torque model being linear in C_d, which is
checked here model by model; the overlap counts, listings and pairs are set
against their definition by brute force.
"""

import itertools

import numpy as np
import pytest

from drag_inducers.ranking.rank import rank_designs
from drag_inducers.ranking.rows import OperatingPoint, RankRow
from drag_inducers.ranking.separation import overlap_counts, overlap_listing, overlapping_pairs, torque_uncertainty_Nm
from drag_inducers.ranking.torque import TorqueModel, tail_torques
from drag_inducers.rig import RIG_OMEGA_RAD_PER_S, RIG_TAIL_RADIUS_M


RIG = OperatingPoint(RIG_OMEGA_RAD_PER_S, RIG_TAIL_RADIUS_M)


def brute_overlaps(torque, spread):
    n = len(torque)
    return [[j for j in range(n) if j != i and torque[i] - spread[i] <= torque[j] + spread[j]
             and torque[j] - spread[j] <= torque[i] + spread[i]] for i in range(n)]


# --------------------------------------------------------------------------- propagation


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


# --------------------------------------------------------------------------- overlap marking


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


