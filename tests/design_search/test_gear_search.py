"""The gear search: its optimum against a brute-force grid, what ends a working range, the space's refusals.

Every pair is built, mesh-checked, rated and simulated for real (full
``gears build`` resolution); the grid is two variables (the margin, four
values, and the pressure angle, two) over an otherwise fixed published
envelope.
"""

import math

import numpy as np
import pytest

from design_search.gear_outputs import best_trial
from design_search.gear_search import GearSearch, Verdict, evaluate_point, open_gear_search, range_ends, run_search
from design_search.gear_space import WIDTH_STEP_M, GearSpace
from gears.as_cut import cut_pair_of, read_cut_pair, simulate_pair
from gears.body import BodySpec, Bore, BoreKind
from gears.pair import GearPairDesign, build_pair, write_pair
from gears.requirements import JumpRequirements
from geomtools.errors import InvalidDesign

PUBLISHED = JumpRequirements(0.1, 1.0, 0.2)
BORE = Bore(BoreKind.HEX, 5.5e-3, clearance_m=0.2e-3)
#: The grid: four margins across the range, both pressure angles; the rest fixed.
MARGINS = np.linspace(0.9, 1.5, 4)
ANGLES = (14.5, 20.0)


def grid_space() -> GearSpace:
    return GearSpace(max_centre_distance_m=0.03, thickness_max_m=8e-3, bore=BORE,
                     ranges={"margin_rad": (MARGINS[0], MARGINS[-1]), "turn_rad": (2 * math.pi, 2 * math.pi),
                             "centre_distance_m": (0.03, 0.03), "teeth": (16, 16), "addendum_coef": (1.0, 1.0),
                             "hub_wall_m": (2e-3, 2e-3)},
                     choices={"pressure_angle_deg": ANGLES})


@pytest.fixture(scope="module")
def published_pair():
    body = BodySpec(6e-3, BORE)
    return build_pair(GearPairDesign(0.03, 20, math.radians(14.5), body, g0=1.96, slope_per_rad=0.306))


def test_the_published_working_range_ends_where_the_driven_curve_turns_concave(published_pair):
    ends = range_ends(published_pair)
    # The 284.9 deg: the driven pitch curve is concave from 291.2 deg on (the
    # driving hub limit comes later, at 308 deg), and whole teeth stop a pitch short.
    assert math.degrees(published_pair.mesh.working_range_rad[1]) == pytest.approx(284.85, abs=0.2)
    assert ends["end"]["cause"] == "driven gear: concave pitch curve (a rack cannot cut it)"
    assert ends["end"]["at_deg"] == pytest.approx(291.2, abs=0.2)
    assert ends["start"]["cause"] == "the start of the turn"
    assert ends["start"]["at_deg"] == 0.0


def test_the_in_memory_cut_pair_is_the_written_one(published_pair, tmp_path):
    write_pair(published_pair, tmp_path / "pair", pictures=False)
    read = read_cut_pair(tmp_path / "pair")
    made = cut_pair_of(published_pair)
    for name in ("theta_rad", "phi_rad", "ratio", "sample_theta_rad", "sample_phi_rad", "sample_r1_m",
                 "drive_play_rad"):
        np.testing.assert_allclose(getattr(made, name), getattr(read, name), rtol=1e-12, atol=1e-15,
                                   err_msg=name)
    assert made.working_range_rad == pytest.approx(read.working_range_rad, abs=1e-15)
    assert made.circular_pitch_m == pytest.approx(read.circular_pitch_m, rel=1e-15)
    a = simulate_pair(made, PUBLISHED, 0.01)
    b = simulate_pair(read, PUBLISHED, 0.01)
    assert a.as_cut.jump_height_m == pytest.approx(b.as_cut.jump_height_m, rel=1e-12)
    # The numbers: 0.765 m as cut of 0.799 m designed.
    assert a.as_cut.jump_height_m == pytest.approx(0.765, abs=1e-3)
    assert a.ideal.jump_height_m == pytest.approx(0.799, abs=1e-3)


def test_the_face_width_is_the_thinnest_step_that_holds():
    space = grid_space()
    # Safety 4 at 8 mm goes as the width: 2 is reached at 4 mm exactly.
    assert space.face_width_for(4.0, 2.0) == pytest.approx(4e-3)
    # 2 / 3.3 * 8 mm = 4.848 mm: the next step up.
    assert space.face_width_for(3.3, 2.0) == pytest.approx(math.ceil(8e-3 * 2 / 3.3 / WIDTH_STEP_M) * WIDTH_STEP_M)
    assert space.face_width_for(100.0, 2.0) == pytest.approx(space.min_face_width_m)
    assert space.face_width_for(1.0, 2.0) == pytest.approx(8e-3)  # too weak: the largest


@pytest.mark.parametrize("kwargs, field, fragment", [
    ({"ranges": {"margin_rad": (1.5, 0.5)}}, "margin_rad", "inverted"),
    ({"ranges": {"teeth": (30, 12)}}, "teeth", "inverted"),
    ({"ranges": {"teeth": (4, 12)}}, "teeth", "must lie within 6:100"),
    ({"ranges": {"turn_rad": (1.0, 7.0)}}, "turn_rad", "must lie within"),
    ({"ranges": {"margin_rad": (0.001, 1.0)}}, "margin_rad", "must lie within"),
    ({"ranges": {"centre_distance_m": (0.01, 0.05)}}, "centre_distance_m", "must lie within"),
    ({"ranges": {"stroke": (0.1, 0.2)}}, "stroke", "no numeric variable"),
    ({"max_centre_distance_m": 0.008}, "max_centre_distance_m", "no pair fits"),
    ({"thickness_max_m": 0.5e-3}, "chamfer_m", "under a third"),
    ({"choices": {"pressure_angle_deg": (14.5, 60.0)}}, "pressure_angle_rad", "outside"),
])
def test_the_space_refuses_bad_ranges(kwargs, field, fragment):
    args = {"max_centre_distance_m": 0.03, "thickness_max_m": 8e-3, "bore": BORE, **kwargs}
    with pytest.raises(InvalidDesign) as info:
        GearSpace(**args)
    assert info.value.field == field
    assert fragment in str(info.value)


@pytest.fixture(scope="module")
def grid():
    """Every grid point, evaluated: {(margin, angle): Evaluation}."""
    search = GearSearch(space=grid_space(), requirements=PUBLISHED)
    return search, {(m, a): evaluate_point(search, search.space.point({"margin_rad": float(m),
                                                                        "pressure_angle_deg": a}))
                    for m in MARGINS for a in ANGLES}


def test_the_grid_is_measured(grid):
    _, points = grid
    for (margin, angle), result in points.items():
        assert result.verdict in (Verdict.FEASIBLE, Verdict.WEAK, Verdict.NOT_MESHING, Verdict.NOT_BUILT), result.attrs
        if result.score is not None:
            # The designed jump hardly moves with the margin (an ideal actuator); the as-cut one never beats it
            # by more than the as-cut ratio's smoothing.
            assert 0.78 < result.attrs["jump_designed_m"] < 0.81
            assert result.attrs["jump_as_cut_m"] <= result.attrs["jump_designed_m"] * 1.005
            assert result.attrs["g0"] == pytest.approx((2 * math.pi + margin) / (math.pi + margin))
    assert any(r.verdict == Verdict.FEASIBLE for r in points.values())


def test_the_search_finds_the_grid_optimum_within_its_resolution(grid, tmp_path):
    search, points = grid
    search = GearSearch(space=search.space, requirements=PUBLISHED, seed=3)
    found = open_gear_search(search, tmp_path / "search")
    run_search(search, found, 10, jobs=2)  # two worker processes sharing the folder
    best = best_trial(found.records())
    assert best is not None
    feasible = {k: r.score for k, r in points.items() if r.verdict == Verdict.FEASIBLE}
    top_key = max(feasible, key=feasible.get)
    # The grid's resolution: the most the jump changes between neighbouring margins at the best angle.
    column = [points[(m, top_key[1])] for m in MARGINS]
    scores = [r.attrs.get("jump_as_cut_m") for r in column]
    steps = [abs(a - b) for a, b in zip(scores, scores[1:]) if a is not None and b is not None]
    resolution = max(steps) if steps else 0.0
    assert best.values[0] >= feasible[top_key] - resolution - 1e-9, (best.params, best.values, feasible)
    # It cannot do better than the grid by more than the resolution either.
    assert best.values[0] <= feasible[top_key] + resolution + 1e-9
    # The same point evaluated again gives the same number (the search's trials are the grid's function).
    again = evaluate_point(search, search.space.point(best.params))
    assert again.score == pytest.approx(best.values[0], rel=1e-12)
