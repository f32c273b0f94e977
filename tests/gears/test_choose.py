"""The design search of :mod:`gears.choose`: refusals, one small search.

One small search (two tooth counts by two pressure angles, two face
widths, a short gentle pair cut coarsely) is built once for the module.
"""

import csv
import json
import math
from dataclasses import replace

import pytest

from gears import choose
from gears.body import BodySpec, Bore, BoreKind
from gears.candidates import RANGE_TIE_REL, CandidateGrid
from gears.choose import CHOICE_SCHEMA, choose_pair, write_choice
from gears.strength import pair_strength
from geomtools.errors import InfeasibleDesign, InvalidDesign

#: A short, gentle open pair that cuts and checks in a few seconds.
QUICK = dict(centre_distance_m=0.03, g0=1.2, slope_per_rad=0.2, turn_rad=math.pi, samples=500,
             placements_per_pitch=16, mesh_samples_per_pitch=12,
             body=BodySpec(6e-3, Bore(BoreKind.ROUND, 3e-3)))
TORQUE_N_M = 0.05


@pytest.mark.parametrize("bad", [0.0, -1.0, math.nan, "2"])
def test_the_minimum_safety_factor_must_be_a_positive_number(bad):
    with pytest.raises(InvalidDesign):
        choose_pair(QUICK, CandidateGrid.default(6e-3, teeth=(8,)), TORQUE_N_M, min_safety=bad)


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
