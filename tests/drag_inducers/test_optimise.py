"""Segmented-frame area optimisation (spec, drag_inducers section 3)."""

import json
import math

import numpy as np
import pytest

from drag_inducers import optimise as opt
from drag_inducers.frame import FrameDesign, hull_area_closed_form
from drag_inducers.optimise import (
    MAX_RIB_CAP,
    FrameCandidate,
    FrameLimits,
    FrameOptimisation,
    area_coefficients,
    constraint_rows,
    optimise_frames,
)
from geomtools.errors import AerotailError, InfeasibleDesign, InvalidDesign
from geomtools.tolerances import TOL

CM = 0.01
CM2 = 1e-4
EXTENTS = ("polygon", "spec")


def published_limits(extents="polygon"):
    return FrameLimits(frame_length_m=12 * CM, max_width_m=5 * CM, max_reach_m=5 * CM,
                       min_rim_m=0.2 * CM, extents=extents)


# ------------------------------------------------------------------ published case

# n = 3: w = sqrt(3) a + b/2 = 5 cm with a = 4 cm - b.
B3_CM = (4 * math.sqrt(3) - 5) / (math.sqrt(3) - 0.5)

#: n: (b exact in cm, published b in cm, published A in cm^2)
PUBLISHED = {
    2: (3.50, 3.50, 17.50),
    3: (B3_CM, 1.55, 15.57),
    4: (0.50, 0.50, 14.88),
    5: (0.20, 0.20, 12.24),
}

ACTIVE = {
    "polygon": {2: ("max_reach",), 3: ("max_width",), 4: ("max_width", "max_reach"), 5: ("min_rim",)},
    "spec": {2: ("max_reach",), 3: ("max_width",), 4: ("max_width",), 5: ("min_rim",)},
}


@pytest.mark.parametrize("extents", EXTENTS)
def test_published_table(extents):
    result = optimise_frames(published_limits(extents))
    assert [c.n_ribs for c in result.candidates] == list(range(2, 9))
    for n, (b_cm, b_pub_cm, area_pub_cm2) in PUBLISHED.items():
        cand = result.candidates[n - 2]
        assert cand.feasible
        assert cand.method == ("qp" if n <= 4 else "endpoints")
        assert cand.rim_m == pytest.approx(b_cm * CM, abs=1e-9)
        assert cand.rib_m == pytest.approx(12 * CM / n - b_cm * CM, abs=1e-9)
        assert cand.active_constraints == ACTIVE[extents][n]
        exact_area = hull_area_closed_form(n, 12 * CM / n - b_cm * CM, b_cm * CM)
        assert cand.area_m2 == pytest.approx(exact_area, rel=1e-9)
        if n == 3:
            # The publication rounded b to 1.55 cm and its A = 15.57 cm^2 belongs
            # to that rounded rim (A(1.55 cm) = 15.56 cm^2), not to the optimum on
            # w = 5 cm, b = 1.5650 cm, A = 15.48 cm^2.
            assert b_cm == pytest.approx(1.5650, abs=5e-5)
            assert cand.area_m2 / CM2 == pytest.approx(15.48, abs=0.005)
            area_rounded = hull_area_closed_form(3, 4 * CM - b_pub_cm * CM, b_pub_cm * CM)
            assert area_rounded / CM2 == pytest.approx(area_pub_cm2, abs=0.01)
        else:
            assert cand.rim_m / CM == pytest.approx(b_pub_cm, abs=0.005)
            # Published to two decimals (14.875 -> 14.88).
            assert cand.area_m2 / CM2 == pytest.approx(area_pub_cm2, abs=0.005 + 1e-9)
        # The frame respects the limits it was optimised for (true extents: n <= 5 here).
        assert cand.width_m <= 5 * CM + 1e-9
        assert cand.reach_m <= 5 * CM + 1e-9
        assert cand.tip_gap_m > 0
    best = result.best
    assert best.n_ribs == 2
    assert (best.rim_m, best.rib_m) == pytest.approx((3.5 * CM, 2.5 * CM), abs=1e-12)
    # n = 2 is the I frame: a 2a x b = 5 x 3.5 cm rectangle.
    assert (best.reach_m, best.width_m) == pytest.approx((5 * CM, 3.5 * CM), abs=1e-12)


def test_published_records_and_designs():
    result = optimise_frames(published_limits())
    record = json.loads(json.dumps(result.to_record()))
    assert record["limits"]["frame_length_m"] == pytest.approx(0.12)   # metres, not mm or cm
    assert record["limits"]["max_width_m"] == pytest.approx(0.05)
    assert record["best"]["n_ribs"] == 2
    assert record["best"]["area_m2"] == pytest.approx(17.5 * CM2, rel=1e-12)
    assert len(record["candidates"]) == 7
    assert set(record["candidates"][0]) == {
        "n_ribs", "feasible", "rim_m", "rib_m", "area_m2", "width_m", "reach_m", "tip_gap_m",
        "active_constraints", "method"}
    assert record["candidates"][1]["active_constraints"] == ["max_width"]
    for cand in result.candidates:
        design = cand.design()
        assert isinstance(design, FrameDesign)
        assert design.frame_length_m == pytest.approx(0.12, rel=1e-12)
        assert design.frontal_area_m2 == pytest.approx(cand.area_m2, rel=1e-9)
        assert design.width_m == pytest.approx(cand.width_m, rel=1e-9)


def test_limits_record_is_si():
    lim = FrameLimits(frame_length_m=0.12, max_rim_m=0.03, min_rib_m=0.001, max_ribs=5)
    assert lim.to_record() == {
        "frame_length_m": 0.12, "max_width_m": None, "max_reach_m": None, "min_rim_m": 0.002,
        "max_rim_m": 0.03, "min_rib_m": 0.001, "min_tip_gap_m": 0.0, "min_ribs": 2, "max_ribs": 5,
        "extents": "polygon"}


# ------------------------------------------------------------------ the quadratic


@pytest.mark.parametrize("n", range(2, MAX_RIB_CAP + 1))
def test_area_coefficients_match_closed_form(n):
    l = 0.12
    q2, q1, q0 = area_coefficients(n, l)
    for b in np.linspace(0, l / n, 7):
        expected = hull_area_closed_form(n, l / n - b, b)
        assert q2 * b * b + q1 * b + q0 == pytest.approx(expected, rel=1e-12, abs=1e-18)


@pytest.mark.parametrize("n", range(2, MAX_RIB_CAP + 1))
def test_curvature_is_negative_only_for_two_to_four_ribs(n):
    """The spec calls A concave in b for every n; that holds for n = 2, 3, 4 only."""
    l = 0.12
    q2, _, _ = area_coefficients(n, l)
    second = n * (0.75 * math.sin(2 * math.pi / n) - 2 * math.sin(math.pi / n) ** 2)
    assert 2 * q2 == pytest.approx(second, rel=1e-12, abs=1e-15)
    # Second difference of the closed form, exact for a quadratic up to rounding.
    h = l / n / 4
    b = l / n / 2
    a_of = lambda bb: hull_area_closed_form(n, l / n - bb, bb)   # noqa: E731
    fd = (a_of(b + h) - 2 * a_of(b) + a_of(b - h)) / h ** 2
    assert fd == pytest.approx(second, rel=1e-6, abs=1e-9)
    assert (q2 < 0) == (n <= 4)
    if n == 5:
        assert second == pytest.approx(0.0223 * 5, rel=1e-2)


@pytest.mark.parametrize("n", range(3, MAX_RIB_CAP + 1))
def test_area_decreases_in_rim_for_three_or_more_ribs(n):
    """A'(0) = l (s^2 - t) < 0 for n >= 3 and A'(L) = -l (t/4 + s^2) < 0: A falls on [0, L]."""
    l = 0.12
    q2, q1, _ = area_coefficients(n, l)
    s, t = math.sin(math.pi / n), math.sin(2 * math.pi / n)
    assert q1 < 0
    assert 2 * q2 * l / n + q1 == pytest.approx(-l * (t / 4 + s * s), rel=1e-12)
    assert 2 * q2 * l / n + q1 < 0


def test_two_ribs_interior_optimum():
    """The I frame A = 2 a b peaks at a = b = l/4 when nothing else binds."""
    lim = FrameLimits(frame_length_m=0.12, min_ribs=2, max_ribs=2)
    cand = optimise_frames(lim).best
    assert cand.method == "qp"
    assert cand.rim_m == pytest.approx(0.03, abs=1e-8)
    assert cand.area_m2 == pytest.approx(2 * 0.03 * 0.03, rel=1e-12)
    assert cand.active_constraints == ()


@pytest.mark.parametrize("n", [5, 6, 7, 8])
@pytest.mark.parametrize("lower", ["min_rim", "max_width"])
def test_convex_counts_take_the_better_end(n, lower):
    """n >= 5: A is convex; both ends are evaluated and the lower (shorter rim) one wins.

    An optimum at the upper end cannot occur for n >= 3 (A decreases on the
    whole range, see the test above), so the test pins the lower one and
    checks that the upper end is genuinely worse.
    """
    l = 0.12
    base = l / n
    if lower == "min_rim":
        lim = FrameLimits(l, min_rim_m=0.25 * base, max_rim_m=0.6 * base, min_ribs=n, max_ribs=n)
    else:
        # A width that only a longer rim (shorter rib) can meet.
        width_at_third = FrameDesign(n, base / 3, l, section_diameter_m=1e-4).width_m
        lim = FrameLimits(l, max_width_m=width_at_third, min_rim_m=1e-4, max_rim_m=0.6 * base,
                          min_ribs=n, max_ribs=n)
    cand = optimise_frames(lim).best
    rows = constraint_rows(n, lim)
    lo = max(h / g for _, g, h in rows if g < 0)
    hi = min(h / g for _, g, h in rows if g > 0)
    assert cand.method == "endpoints"
    assert cand.rim_m == pytest.approx(lo, abs=1e-12)
    assert cand.rim_m == pytest.approx(base / 4 if lower == "min_rim" else base / 3, rel=1e-9)
    assert lower in cand.active_constraints
    q2, q1, q0 = area_coefficients(n, l)
    area_hi = q2 * hi * hi + q1 * hi + q0
    assert q2 > 0
    assert cand.area_m2 > area_hi


# ------------------------------------------------------------------ rows versus the frame


def _min_slack(rows, name, b):
    return min(h - g * b for row_name, g, h in rows if row_name == name)


@pytest.mark.parametrize("seed", range(4))
def test_polygon_rows_match_frame_design(seed):
    rng = np.random.default_rng(seed)
    for _ in range(100):
        n = int(rng.integers(2, 17))
        l = float(rng.uniform(0.06, 0.2))
        base = l / n
        # A rim whose tips do not touch: d > 0 <=> b < 2 sin(pi/n) L / (2 sin(pi/n) + cos(pi/n)).
        s, c = math.sin(math.pi / n), math.cos(math.pi / n)
        b = float(rng.uniform(0.02, 0.98)) * 2 * s * base / (2 * s + c)
        design = FrameDesign(n, b, l, section_diameter_m=1e-5)
        lim = FrameLimits(l, max_width_m=design.width_m, max_reach_m=design.reach_m, min_rim_m=1e-5)
        rows = constraint_rows(n, lim)
        # With the limits set to the frame's own extents, the tightest row is exactly active.
        assert _min_slack(rows, "max_width", b) == pytest.approx(0.0, abs=1e-12)
        assert _min_slack(rows, "max_reach", b) == pytest.approx(0.0, abs=1e-12)
        # ... and any smaller limit is broken.
        tighter = FrameLimits(l, max_width_m=design.width_m * (1 - 1e-6),
                              max_reach_m=design.reach_m * (1 - 1e-6), min_rim_m=1e-5)
        rows = constraint_rows(n, tighter)
        assert _min_slack(rows, "max_width", b) < 0
        assert _min_slack(rows, "max_reach", b) < 0
        gap_row = [(g, h) for name, g, h in rows if name == "min_tip_gap"]
        assert len(gap_row) == 1
        g, h = gap_row[0]
        assert h - g * b == pytest.approx(design.tip_gap_m - TOL.strict_margin_m, abs=1e-14)
        rib_row = [(g, h) for name, g, h in rows if name == "min_rib"]
        assert rib_row[0][1] - rib_row[0][0] * b == pytest.approx(
            design.rib_m - TOL.strict_margin_m, abs=1e-14)


@pytest.mark.parametrize("n", [2, 3])
def test_spec_rows_are_exact_for_two_and_three_ribs(n):
    rng = np.random.default_rng(n)
    l = 0.12
    base = l / n
    s, c = math.sin(math.pi / n), math.cos(math.pi / n)
    for b in rng.uniform(0.02, 0.98, 50) * 2 * s * base / (2 * s + c):
        design = FrameDesign(n, float(b), l, section_diameter_m=1e-5)
        lim = FrameLimits(l, max_width_m=design.width_m, max_reach_m=design.reach_m,
                          min_rim_m=1e-5, extents="spec")
        rows = constraint_rows(n, lim)
        assert _min_slack(rows, "max_width", b) == pytest.approx(0.0, abs=1e-12)
        assert _min_slack(rows, "max_reach", b) == pytest.approx(0.0, abs=1e-12)


def test_rows_that_cannot_bind_are_dropped():
    lim = FrameLimits(0.12, max_width_m=1.0, max_reach_m=1.0, max_rim_m=1.0)
    names = [name for name, _, _ in constraint_rows(4, lim)]
    assert names == ["min_rim", "min_rib", "min_tip_gap"]
    rows = constraint_rows(6, published_limits())
    assert len(rows) == len(set((name, round(g, 9), round(h, 12)) for name, g, h in rows))


# ------------------------------------------------------------------ brute force


def _independent_masks(n, b, lim):
    """Feasibility of every b on a grid, from the spec's definitions and the raw polygon."""
    l = lim.frame_length_m
    a = l / n - b
    d = 2 * math.sin(math.pi / n) * a - math.cos(math.pi / n) * b
    ok = (b >= lim.min_rim_m) & (a > 0) & (a >= lim.min_rib_m) & (d > lim.min_tip_gap_m)
    if lim.max_rim_m is not None:
        ok &= b <= lim.max_rim_m
    if lim.extents == "spec":
        phi = math.pi - 2 * math.pi / n
        width = 2 * math.sin(phi) * a + math.cos(phi) * b
        reach = a + math.cos(phi) * a + 0.5 * math.sin(phi) * b
    else:
        # Every rim end a u_k +/- (b/2) v_k, v_k = (-sin, cos); extents over all of them.
        x_hi, x_lo = np.full_like(b, -np.inf), np.full_like(b, np.inf)
        y_hi, y_lo = x_hi.copy(), x_lo.copy()
        for k in range(n):
            c, s = math.cos(2 * math.pi * k / n), math.sin(2 * math.pi * k / n)
            for half in (-0.5, 0.5):
                x, y = a * c - half * b * s, a * s + half * b * c
                np.maximum(x_hi, x, out=x_hi)
                np.minimum(x_lo, x, out=x_lo)
                np.maximum(y_hi, y, out=y_hi)
                np.minimum(y_lo, y, out=y_lo)
        width, reach = y_hi - y_lo, x_hi - x_lo
    if lim.max_width_m is not None:
        ok &= width <= lim.max_width_m
    if lim.max_reach_m is not None:
        ok &= reach <= lim.max_reach_m
    return ok


def _random_limits(rng, extents):
    def maybe(lo, hi, p):
        return float(rng.uniform(lo, hi)) if rng.random() < p else None

    min_rim = float(rng.uniform(0.001, 0.005))
    max_rim = maybe(0.0, 0.05, 0.3)
    return FrameLimits(
        frame_length_m=float(rng.uniform(0.06, 0.20)),
        max_width_m=maybe(0.02, 0.08, 0.8),
        max_reach_m=maybe(0.02, 0.08, 0.8),
        min_rim_m=min_rim,
        max_rim_m=None if max_rim is None else min_rim + max_rim,
        min_rib_m=maybe(0.0, 0.03, 0.3) or 0.0,
        min_tip_gap_m=maybe(0.0, 0.01, 0.3) or 0.0,
        extents=extents,
    )


GRID = 20001


@pytest.mark.parametrize("extents", EXTENTS)
def test_brute_force_scan(extents):
    rng = np.random.default_rng(20240 + len(extents))
    tally = {"feasible": 0, "infeasible": 0, "thin": 0, "unique": 0}
    for _ in range(200):
        lim = _random_limits(rng, extents)
        l = lim.frame_length_m
        result = optimise_frames(lim)
        for cand in result.candidates:
            n = cand.n_ribs
            base = l / n
            b = np.linspace(0.0, base, GRID + 2)[1:-1]
            step = base / (GRID + 1)
            ok = _independent_masks(n, b, lim)
            # The rows say the same, up to the strict margin at each end of the interval.
            rows = constraint_rows(n, lim)
            g = np.array([r[1] for r in rows])
            h = np.array([r[2] for r in rows])
            ok_rows = np.all(np.outer(b, g) <= h, axis=1)
            assert np.count_nonzero(ok_rows != ok) <= 2, (lim, n)

            q2, q1, q0 = area_coefficients(n, l)
            slope = max(abs(q1), abs(2 * q2 * base + q1))        # max |A'| on [0, L], metres
            if not ok.any():
                if cand.feasible:
                    # Only an interval thinner than the grid may hide from the scan.
                    near = _independent_masks(n, np.array([cand.rim_m - step, cand.rim_m + step]), lim)
                    assert not near.any(), (lim, n)
                    tally["thin"] += 1
                else:
                    assert cand.reason and ("needs" in cand.reason or "cannot" in cand.reason)
                    tally["infeasible"] += 1
                continue
            if not cand.feasible:
                assert np.count_nonzero(ok) <= 2, (lim, n, cand.reason)
                tally["thin"] += 1
                continue
            tally["feasible"] += 1
            area = hull_area_closed_form(n, base - b, b)
            masked = np.where(ok, area, -np.inf)
            k = int(np.argmax(masked))
            best_scan = masked[k]
            # Not worse than any feasible grid point (but for the strict margin) ...
            assert cand.area_m2 >= best_scan - 2 * slope * TOL.strict_margin_m - 1e-15, (lim, n)
            # ... and not above the true maximum: at most one step past the scan's points.
            assert cand.area_m2 <= best_scan + slope * step + 1e-15, (lim, n)
            # The frame itself meets the limits, measured independently.
            rim = np.array([cand.rim_m])
            assert _independent_masks(n, rim, lim)[0] or _independent_masks(
                n, rim + np.array([-1e-9, 1e-9]), lim).any(), (lim, n)
            design = cand.design(section_diameter_m=lim.min_rim_m)
            assert design.tip_gap_m == pytest.approx(cand.tip_gap_m, abs=1e-15)
            assert cand.tip_gap_m > lim.min_tip_gap_m
            assert cand.rib_m > 0 and cand.rib_m >= lim.min_rib_m
            assert cand.rim_m >= lim.min_rim_m
            if lim.extents == "polygon" or n <= 3:
                if lim.max_width_m is not None:
                    assert cand.width_m <= lim.max_width_m * (1 + TOL.active_rel) + TOL.length_m
                if lim.max_reach_m is not None:
                    assert cand.reach_m <= lim.max_reach_m * (1 + TOL.active_rel) + TOL.length_m
            if n >= 3:
                assert cand.active_constraints, (lim, n)   # A falls with b: the lower bound binds
            # Where the near-optimal grid points form one run, the optimum is unique: same b.
            near = np.flatnonzero(ok & (area >= best_scan - slope * step))
            if near[-1] - near[0] == len(near) - 1:
                tally["unique"] += 1
                assert abs(cand.rim_m - b[k]) <= (near[-1] - near[0] + 2) * step, (lim, n)
            assert cand.method == ("qp" if n <= 4 else "endpoints")
    # The random sets exercise both outcomes.
    assert tally["feasible"] > 200 and tally["infeasible"] > 100, tally
    assert tally["unique"] == tally["feasible"], tally


# ------------------------------------------------------------------ strict limits and reasons


def test_touching_tips_are_infeasible():
    n, l = 3, 0.12
    base = l / n
    # d = sqrt(3) a - b / 2 = 0 at b = 2 sqrt(3) L / (2 sqrt(3) + 1).
    b_touch = 2 * math.sqrt(3) * base / (2 * math.sqrt(3) + 1)
    touching = FrameLimits(l, min_rim_m=b_touch, min_ribs=n, max_ribs=n)
    cand = optimise_frames(touching).candidates[0]
    assert not cand.feasible
    assert cand.reason == (f"rim >= {b_touch * 1e3:.4g} mm needs b >= {b_touch * 1e3:.4g} mm "
                           f"but tip gap > 0 needs b < {b_touch * 1e3:.4g} mm")
    clear = FrameLimits(l, min_rim_m=b_touch * (1 - 1e-4), min_ribs=n, max_ribs=n)
    cand = optimise_frames(clear).best
    assert cand.rim_m == pytest.approx(b_touch * (1 - 1e-4), rel=1e-12)
    assert cand.tip_gap_m > TOL.strict_margin_m


def test_rib_must_stay_positive():
    lim = FrameLimits(0.12, min_rim_m=0.06, min_ribs=2, max_ribs=2)
    cand = optimise_frames(lim).candidates[0]
    assert not cand.feasible
    assert cand.reason == "rim >= 60 mm needs b >= 60 mm but rib > 0 needs b < 60 mm"
    assert cand.to_record() == {"n_ribs": 2, "feasible": False, "reason": cand.reason}


def test_no_feasible_rib_count():
    lim = FrameLimits(0.12, max_width_m=0.01, max_reach_m=0.05, min_rim_m=0.02)
    result = optimise_frames(lim)
    assert not any(c.feasible for c in result.candidates)
    for cand in result.candidates:
        assert cand.reason and "needs" in cand.reason
        assert cand.rim_m is None and cand.area_m2 is None
        with pytest.raises(InfeasibleDesign, match=f"n = {cand.n_ribs} ribs"):
            cand.design()
    with pytest.raises(InfeasibleDesign) as info:
        result.best
    message = str(info.value)
    assert "2..8" in message and "l = 120 mm" in message
    assert "n = 2: reach <= 50 mm conflicts with width <= 10 mm" in message
    assert "n = 3..5: width <= 10 mm cannot be met" in message
    assert "n = 8: rim >= 20 mm conflicts with tip gap > 0" in message
    record = json.loads(json.dumps(result.to_record()))
    assert record["best"] is None
    assert all(set(c) == {"n_ribs", "feasible", "reason"} for c in record["candidates"])


class _FixedStatus:
    """Stands in for a compiled program and always ends with one status."""

    def __init__(self, status):
        self.status = status

    def solve(self, g, h, **objective):
        return self.status, None


@pytest.mark.parametrize("status", ["unbounded", "optimal_inaccurate", "solver_error: broke"])
def test_bad_solver_status_raises(monkeypatch, status):
    monkeypatch.setattr(opt, "_program", lambda kind, m: _FixedStatus(status))
    with pytest.raises(AerotailError, match=status):
        optimise_frames(published_limits())


def test_solver_infeasible_on_a_wide_interval_raises(monkeypatch):
    monkeypatch.setattr(opt, "_program", lambda kind, m: _FixedStatus("infeasible"))
    with pytest.raises(AerotailError, match="infeasible"):
        optimise_frames(published_limits())


# n = 2, l = 12 cm: rib > 0 allows b < 60 mm - TOL.strict_margin_m; leave 5 nm of rim.
THIN = FrameLimits(0.12, min_rim_m=0.06 - TOL.strict_margin_m - 5e-9, min_ribs=2, max_ribs=2)


def test_solver_infeasible_on_a_thin_interval_is_infeasible(monkeypatch):
    monkeypatch.setattr(opt, "_program", lambda kind, m: _FixedStatus("infeasible"))
    cand = optimise_frames(THIN).candidates[0]
    assert not cand.feasible
    assert "below the solver's resolution" in cand.reason
    with pytest.raises(InfeasibleDesign, match="leave less rim than the solver resolves"):
        optimise_frames(THIN).best


def test_thin_interval_with_the_real_solver():
    cand = optimise_frames(THIN).candidates[0]
    if cand.feasible:
        assert THIN.min_rim_m <= cand.rim_m <= 0.06 - TOL.strict_margin_m
        assert cand.rib_m >= TOL.strict_margin_m
    else:
        assert "resolution" in cand.reason


def test_rib_range_is_respected():
    lim = FrameLimits(0.12, max_width_m=0.05, max_reach_m=0.05, min_ribs=3, max_ribs=4)
    result = optimise_frames(lim)
    assert isinstance(result, FrameOptimisation)
    assert [c.n_ribs for c in result.candidates] == [3, 4]
    assert result.best.n_ribs == 3
    assert isinstance(result.best, FrameCandidate)


# ------------------------------------------------------------------ input validation


@pytest.mark.parametrize("n_ribs", [1, 0, 2.0, True])
def test_invalid_rib_count_for_rows(n_ribs):
    with pytest.raises(InvalidDesign) as info:
        constraint_rows(n_ribs, published_limits())
    assert info.value.field == "n_ribs"
    with pytest.raises(InvalidDesign):
        area_coefficients(n_ribs, 0.12)


@pytest.mark.parametrize("kwargs, field", [
    ({"frame_length_m": -0.12}, "frame_length_m"),
    ({"frame_length_m": 0.0}, "frame_length_m"),
    ({"frame_length_m": math.nan}, "frame_length_m"),
    ({"frame_length_m": math.inf}, "frame_length_m"),
    ({"max_width_m": -0.05}, "max_width_m"),
    ({"max_reach_m": 0.0}, "max_reach_m"),
    ({"min_rim_m": 0.0}, "min_rim_m"),
    ({"max_rim_m": 0.001}, "max_rim_m"),
    ({"min_rib_m": -0.001}, "min_rib_m"),
    ({"min_tip_gap_m": -1e-3}, "min_tip_gap_m"),
    ({"min_ribs": 1}, "min_ribs"),
    ({"min_ribs": 2.0}, "min_ribs"),
    ({"min_ribs": 5, "max_ribs": 4}, "max_ribs"),
    ({"max_ribs": MAX_RIB_CAP + 1}, "max_ribs"),
    ({"extents": "hull"}, "extents"),
])
def test_invalid_limits(kwargs, field):
    args = {"frame_length_m": 0.12, **kwargs}
    with pytest.raises(InvalidDesign) as info:
        FrameLimits(**args)
    assert info.value.field == field
    value = kwargs.get(field)
    if field.endswith("_m") and isinstance(value, float) and math.isfinite(value):
        assert "mm" in str(info.value) and " m)" in str(info.value)
