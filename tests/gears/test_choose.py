"""The design search of :mod:`gears.choose`: its grid, its ranking rule, one small search.

The rule is checked on hand-made candidates (no geometry); one small
search (two tooth counts by two pressure angles, two face widths, a short
gentle pair cut coarsely) is built once for the module.
"""

import csv
import json
import math
from dataclasses import replace

import pytest

from gears import choose
from gears.body import BodySpec, Bore, BoreKind
from gears.candidates import RANGE_TIE_REL, Candidate, CandidateGrid, rank_candidates
from gears.choose import CHOICE_SCHEMA, choose_pair, write_choice
from gears.strength import pair_strength
from geomtools.errors import InfeasibleDesign, InvalidDesign

#: A short, gentle open pair that cuts and checks in a few seconds.
QUICK = dict(centre_distance_m=0.03, g0=1.2, slope_per_rad=0.2, turn_rad=math.pi, samples=500,
             placements_per_pitch=16, mesh_samples_per_pitch=12,
             body=BodySpec(6e-3, Bore(BoreKind.ROUND, 3e-3)))
TORQUE_N_M = 0.05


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


# -- the rule ------------------------------------------------------------------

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


@pytest.mark.parametrize("bad", [0.0, -1.0, math.nan, "2"])
def test_the_minimum_safety_factor_must_be_a_positive_number(bad):
    with pytest.raises(InvalidDesign):
        choose_pair(QUICK, CandidateGrid.default(6e-3, teeth=(8,)), TORQUE_N_M, min_safety=bad)


# -- the grid ------------------------------------------------------------------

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


def test_a_base_no_candidate_can_share_is_refused_before_any_build(monkeypatch):
    def no_build(design, progress=None):
        raise AssertionError("built a pair")

    monkeypatch.setattr(choose, "build_pair", no_build)
    with pytest.raises(InvalidDesign) as info:  # the ratio reaches zero inside the turn
        choose_pair({**QUICK, "slope_per_rad": 1.0}, CandidateGrid.default(6e-3, teeth=(8,)),
                    TORQUE_N_M)
    assert info.value.field not in ("teeth", "pressure_angle_rad", "addendum_coef")
    with pytest.raises(InvalidDesign, match="chamfer"):  # a width the body's chamfer refuses
        choose_pair(QUICK, CandidateGrid.default(6e-3, teeth=(8,), face_widths_m=(0.5e-3,)),
                    TORQUE_N_M)
    with pytest.raises(InvalidDesign, match="no field"):
        choose_pair({**QUICK, "colour": "red"}, CandidateGrid.default(6e-3, teeth=(8,)), TORQUE_N_M)


def test_refused_and_unbuildable_candidates_keep_their_rows(monkeypatch, tmp_path):
    def infeasible(design, progress=None):
        raise InfeasibleDesign("no whole tooth fits")

    monkeypatch.setattr(choose, "build_pair", infeasible)
    # 35 deg with a long addendum: the cutter tooth comes to a point (refused, not built).
    grid = CandidateGrid.default(6e-3, teeth=(8,), pressure_angles_deg=(14.5, 35.0),
                                 addendum_coefs=(1.6,), face_widths_m=(6e-3,))
    lines = []
    result = choose_pair(QUICK, grid, TORQUE_N_M, log=lines.append)
    reasons = [c.reason for c in result.candidates]
    assert reasons[0] == "cannot be built: no whole tooth fits"
    assert reasons[1].startswith("refused: the cutter tooth comes to a point")
    assert result.candidates[0].module_m is not None and result.candidates[1].module_m is None
    assert result.best is None and result.best_pair is None
    assert result.why == "no candidate meshes and was rated: 1 cannot be built, 1 refused."
    assert len(lines) == 2 and lines[1].startswith("8 teeth, 35 deg, addendum 1.6: refused")
    # Written: the table, no best folder (an earlier one is removed), a user's file kept.
    (tmp_path / "best").mkdir()
    (tmp_path / "best" / "mesh_check.json").write_text("{}")
    (tmp_path / "notes.txt").write_text("mine")
    record = write_choice(result, tmp_path)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["candidates.csv", "choice.json", "notes.txt"]
    assert record["best"] is None and record["best_pair"] is None


# -- one small search ----------------------------------------------------------

@pytest.fixture(scope="module")
def search():
    grid = CandidateGrid.default(6e-3, teeth=(8, 10), pressure_angles_deg=(14.5, 20.0),
                                 addendum_coefs=(1.0,), face_widths_m=(3e-3, 6e-3))
    steps = []
    result = choose_pair(QUICK, grid, TORQUE_N_M, "pla", min_safety=2.0,
                         progress=lambda stage, total: steps.append((stage, total)))
    return result, steps


def test_the_search_lists_meshing_candidates_and_reports_progress(search):
    result, steps = search
    assert len(result.candidates) == 8
    assert len(result.meshing) >= 3
    assert steps[0] == ("building the candidate pairs", 4) and steps[1:] == [(None, 1)] * 4
    for c in result.meshing:
        assert c.min_safety_factor > 0.0 and c.rank is not None
        assert c.weakest_tooth["gear"] in ("driving", "driven")
        assert c.undercut_teeth is not None


def test_face_width_scales_the_safety_factor_of_one_build(search):
    """Root stress goes as 1 / b: doubling the face width doubles the safety factor, as a
    direct rating of the pair at each width confirms."""
    result, _ = search
    by_geometry = {}
    for c in result.meshing:
        by_geometry.setdefault((c.teeth, c.pressure_angle_rad), {})[c.face_width_m] = c
    assert by_geometry
    for widths in by_geometry.values():
        thin, wide = widths[3e-3], widths[6e-3]
        assert wide.min_safety_factor == pytest.approx(2.0 * thin.min_safety_factor, rel=1e-6)
        assert wide.working_range_rad == thin.working_range_rad
        assert wide.weakest_tooth == thin.weakest_tooth
    # The scaled rating is the rating of the pair built at that width.
    best = result.best
    rated = 0
    for c in result.meshing:
        if (c.teeth, c.pressure_angle_rad) != (best.teeth, best.pressure_angle_rad):
            continue
        rated += 1
        pair = result.best_pair
        pair = replace(pair, design=replace(pair.design, body=replace(pair.design.body,
                                                                      thickness_m=c.face_width_m)))
        direct = pair_strength(pair, TORQUE_N_M, "pla")
        assert c.min_safety_factor == pytest.approx(direct.min_safety_factor, rel=1e-9)
        assert c.weakest_tooth == direct.weakest_tooth
        assert c.weakest_theta_rad == pytest.approx(direct.weakest_theta_rad)
    assert rated == 2


def test_the_best_follows_the_rule(search):
    result, _ = search
    best = result.best
    assert best is not None and best.rank == 1
    rated = result.meshing
    strong = [c for c in rated if c.min_safety_factor >= 2.0] or rated
    assert best in strong
    longest = max(c.working_span_rad for c in strong)
    band = [c for c in strong if c.working_span_rad >= longest * (1.0 - RANGE_TIE_REL)]
    assert best in band
    assert best.face_width_m == min(c.face_width_m for c in band)
    same = [c for c in band if c.face_width_m == best.face_width_m]
    assert best.undercut_teeth == min(c.undercut_teeth for c in same)
    assert best.label in result.why
    # The best pair is the build of its geometry with its own face width.
    pair = result.best_pair
    assert pair.design.body.thickness_m == best.face_width_m
    assert (pair.design.teeth, pair.design.pressure_angle_rad) == (best.teeth, best.pressure_angle_rad)
    assert pair.mesh.meshes


def test_write_choice(search, tmp_path):
    result, _ = search
    record = write_choice(result, tmp_path)
    assert record["schema"] == CHOICE_SCHEMA.tag
    on_disk = json.loads((tmp_path / "choice.json").read_text())
    assert on_disk["best"]["rank"] == 1 and on_disk["why"] == result.why
    assert on_disk["best"]["face_width_m"] == result.best.face_width_m
    assert len(on_disk["candidates"]) == len(result.candidates)
    rows = list(csv.DictReader((tmp_path / "candidates.csv").open()))
    assert len(rows) == len(result.candidates)
    assert rows[0]["rank"] == "1"
    assert float(rows[0]["face_width_mm"]) == pytest.approx(result.best.face_width_m * 1e3)
    assert float(rows[0]["module_mm"]) == pytest.approx(result.best.module_m * 1e3, rel=1e-4)
    best_dir = tmp_path / "best"
    assert {"driving.stl", "driven.stl", "mesh_check.json"} <= {p.name for p in best_dir.iterdir()}
    check = json.loads((best_dir / "mesh_check.json").read_text())
    assert check["design"]["thickness_m"] == result.best.face_width_m
    assert record["best_pair"]["files"]["mesh_check"] == "best/mesh_check.json"
