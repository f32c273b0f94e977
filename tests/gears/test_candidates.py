"""The candidates of a search (gears.candidates): the ranking rule on hand-made candidates, the grid."""

import math
from dataclasses import replace

import pytest

from gears.candidates import RANGE_TIE_REL, Candidate, CandidateGrid, rank_candidates
from geomtools.errors import InvalidDesign

def cand(order, sf=3.0, span_deg=300.0, width_mm=6.0, undercut=(0, 0), teeth=20, **more):
    """A rated candidate that meshes, built by hand."""
    return Candidate(teeth=teeth, pressure_angle_rad=math.radians(20.0), addendum_coef=1.0,
                     face_width_m=width_mm * 1e-3, module_m=1e-3, meshes=True,
                     working_range_rad=(0.0, math.radians(span_deg)), min_safety_factor=sf,
                     weakest_tooth={"gear": "driving", "index": 1}, weakest_theta_rad=0.5,
                     undercut_driving=undercut[0], undercut_driven=undercut[1], order=order, **more)


def ranks(candidates, min_safety=2.0):
    ranked, why = rank_candidates(candidates, min_safety)
    return [c.rank for c in ranked], why


def test_safety_first_then_range_then_width_then_undercut_then_safety():
    pool = [
        cand(0, sf=1.5, span_deg=340.0, width_mm=4.0),           # too weak: last of the strong
        cand(1, sf=2.5, span_deg=300.0, width_mm=6.0),           # long range, wide
        cand(2, sf=2.2, span_deg=296.0, width_mm=4.0, undercut=(3, 2)),  # in the tie band, thin
        cand(3, sf=2.1, span_deg=297.0, width_mm=4.0, undercut=(1, 1)),  # as thin, fewer undercut
        cand(4, sf=9.0, span_deg=250.0, width_mm=2.0),           # strong and thin, range too short
    ]
    got, why = ranks(pool)
    # 3 (fewest undercut among the thinnest in the band), 2, 1 (the band's widest),
    # 4 (shorter range), 0 (below the minimum safety factor).
    assert got == [5, 3, 2, 1, 4]
    assert why.startswith("20 teeth, 20 deg, addendum 1, 4 mm wide is best")
    assert "of the 5 candidates that mesh, 4 reach the minimum safety factor 2" in why
    assert "3 turn within 2% of the longest working range (300.0 deg)" in why
    assert "2 have the thinnest face width (4 mm)" in why
    assert "it alone has the fewest undercut teeth (2)" in why


def test_tie_band_is_relative_to_the_longest_range():
    inside = 300.0 * (1.0 - RANGE_TIE_REL) + 0.01
    outside = 300.0 * (1.0 - RANGE_TIE_REL) - 0.01
    wide = cand(0, span_deg=300.0, width_mm=6.0)
    assert ranks([wide, cand(1, span_deg=inside, width_mm=4.0)])[0] == [2, 1]
    assert ranks([wide, cand(1, span_deg=outside, width_mm=4.0)])[0] == [1, 2]


def test_without_a_strong_candidate_the_strongest_wins():
    got, why = ranks([cand(0, sf=1.2, span_deg=340.0), cand(1, sf=1.8, span_deg=200.0),
                      cand(2, sf=1.5)])
    assert got == [3, 1, 2]
    assert "it alone has the highest safety factor (1.8; none reaches 2)" in why


def test_full_ties_fall_back_to_the_grid_order_and_unrankable_rows_keep_no_rank():
    refused = Candidate(teeth=6, pressure_angle_rad=0.3, addendum_coef=1.0, face_width_m=6e-3,
                        reason="refused: module too small", order=0)
    unmeshed = replace(cand(1), meshes=False, working_range_rad=None, min_safety_factor=None,
                       reason="does not mesh: contact is lost")
    got, why = ranks([refused, unmeshed, cand(3), cand(2)])
    assert got == [None, None, 2, 1]
    assert "it alone comes first in the grid" in why
    assert ranks([refused, unmeshed]) == ([None, None], "")


def test_the_rule_is_a_strict_ranking_on_a_crowd():
    """Every rank 1..n once; each candidate beats or ties every later one on safety."""
    pool = [cand(i, sf=1.0 + (i * 7 % 11) / 3.0, span_deg=280.0 + (i * 5 % 9) * 3.0,
                 width_mm=(4.0, 6.0, 8.0)[i % 3], undercut=(i % 4, i % 2)) for i in range(30)]
    ranked, _ = rank_candidates(pool, 2.0)
    order = sorted(ranked, key=lambda c: c.rank)
    assert [c.rank for c in order] == list(range(1, 31))
    strong = [c.min_safety_factor >= 2.0 for c in order]
    assert strong == sorted(strong, reverse=True)  # every strong one before every weak one


def test_default_grid():
    grid = CandidateGrid.default(8e-3)
    assert grid.teeth == (14, 16, 18, 20, 24)
    assert [round(math.degrees(a), 6) for a in grid.pressure_angles_rad] == [14.5, 20.0, 25.0]
    assert grid.addendum_coefs == (1.0, 0.8)
    assert grid.face_widths_m == pytest.approx((4e-3, 6e-3, 8e-3))
    assert len(grid.geometries) == 30


@pytest.mark.parametrize("kwargs, field, fragment", [
    (dict(teeth=()), "teeth", "non-empty"),
    (dict(teeth=(14, 14)), "teeth", "more than once"),
    (dict(teeth=(5,)), "teeth", "outside 6 to 100"),
    (dict(teeth=(14.5,)), "teeth", "not a whole number"),
    (dict(pressure_angles_deg=(40.0,)), "pressure_angle_rad", "outside 5 to 35 deg"),
    (dict(addendum_coefs=(0.0,)), "addendum_coef", "outside (0, 2]"),
    (dict(face_widths_m=(9e-3,)), "thickness_m", "above the largest allowed, 8 mm"),
    (dict(face_widths_m=(0.0,)), "thickness_m", "outside"),
    (dict(teeth=tuple(range(10, 31))), "teeth", "more than the 60"),
])
def test_grid_refusals_name_the_field_and_quote_the_value(kwargs, field, fragment):
    with pytest.raises(InvalidDesign) as info:
        CandidateGrid.default(8e-3, **kwargs)
    assert info.value.field == field
    assert fragment in str(info.value)
