"""Chord profiles of convex polygons: areas and moments against Green's theorem and brute-force sampling."""

import numpy as np
import pytest
from matplotlib.path import Path
from scipy.spatial import ConvexHull

from di_shapes import green_moment, rotation, signed_area
from geomtools.chords import chord_at, chord_moment, chord_profile


def random_convex(seed, n_points=12):
    rng = np.random.default_rng(seed)
    pts = rng.normal(size=(n_points, 2)) * [2.0, 0.7] + [0.5, -0.3]
    hull = ConvexHull(pts)
    return pts[hull.vertices]


ROTATED_SQUARE = (np.array([[0, 0], [1, 0], [1, 1], [0, 1]], float) - 0.5) @ rotation(0.3).T + [2.0, 1.0]


POLYGONS = [random_convex(seed) for seed in range(8)] + [ROTATED_SQUARE]


@pytest.mark.parametrize("poly", POLYGONS)
def test_chord_profile_area_and_moments(poly):
    area = abs(signed_area(poly))
    x, w = chord_profile(poly)
    assert np.all(np.diff(x) > 0)
    np.testing.assert_allclose(x, np.unique(poly[:, 0]), rtol=0, atol=1e-12)
    assert np.trapezoid(w, x) == pytest.approx(area, rel=1e-12)
    assert chord_moment(poly, 0) == pytest.approx(area, rel=1e-12)
    centroid_x = green_moment(poly, 1) / green_moment(poly, 0)
    assert chord_moment(poly, 1) == pytest.approx(area * centroid_x, rel=1e-11, abs=1e-12)
    for k in (2, 3, 4):
        assert chord_moment(poly, k) == pytest.approx(green_moment(poly, k), rel=1e-11, abs=1e-12)


@pytest.mark.parametrize("poly", POLYGONS)
def test_chord_profile_is_orientation_independent(poly):
    x1, w1 = chord_profile(poly)
    x2, w2 = chord_profile(poly[::-1])
    np.testing.assert_allclose(x1, x2, rtol=0, atol=1e-15)
    np.testing.assert_allclose(w1, w2, rtol=0, atol=1e-13)


@pytest.mark.parametrize("poly", POLYGONS[:4] + [ROTATED_SQUARE])
def test_chord_at_matches_brute_force_line_sampling(poly):
    path = Path(np.vstack([poly, poly[:1]]), closed=True)
    y_lo, y_hi = poly[:, 1].min() - 0.1, poly[:, 1].max() + 0.1
    samples = 20001
    ys = np.linspace(y_lo, y_hi, samples)
    dy = ys[1] - ys[0]
    x_lo, x_hi = poly[:, 0].min(), poly[:, 0].max()
    xs = np.linspace(x_lo - 0.2, x_hi + 0.2, 37)
    got = chord_at(poly, xs)
    assert got.shape == xs.shape
    for x, w in zip(xs, got):
        inside = path.contains_points(np.column_stack([np.full(samples, x), ys]))
        assert w == pytest.approx(inside.sum() * dy, abs=3 * dy)
    assert chord_at(poly, x_lo - 1.0) == 0.0
    assert chord_at(poly, x_hi + 1.0) == 0.0


def test_chord_profile_of_axis_aligned_rectangle_keeps_its_vertical_edges():
    rect = np.array([[1.0, 0.0], [3.0, 0.0], [3.0, 0.5], [1.0, 0.5]])
    x, w = chord_profile(rect)
    np.testing.assert_allclose(x, [1.0, 3.0])
    np.testing.assert_allclose(w, [0.5, 0.5])
    # A closing copy of the first vertex changes nothing.
    x2, w2 = chord_profile(np.vstack([rect, rect[:1]]))
    np.testing.assert_allclose(x2, x)
    np.testing.assert_allclose(w2, w)


@pytest.mark.parametrize("bad, match", [
    (np.zeros((4, 3)), r"\(m, 2\)"),
    (np.zeros(6), r"\(m, 2\)"),
    ([[0, 0], [1, 1]], "at least 3"),
    ([[0, 0], [1, 1], [2, 2]], "degenerate"),
    ([[0, 0], [2, 0], [2, 2], [1, 0.5], [0, 2]], "convex"),           # notched square
    ([[0, 0], [1, 0], [1, 1], [0, 1]] + [[np.nan, 0]], "finite"),
])
def test_chord_profile_rejects_bad_polygons(bad, match):
    with pytest.raises(ValueError, match=match):
        chord_profile(bad)


def test_chord_profile_rejects_a_pentagram():
    angles = np.pi / 2 + 4 * np.pi * np.arange(5) / 5
    star = np.column_stack([np.cos(angles), np.sin(angles)])
    with pytest.raises(ValueError, match="convex"):
        chord_profile(star)


@pytest.mark.parametrize("k", [-1, 1.5, True])
def test_chord_moment_rejects_bad_power(k):
    with pytest.raises(ValueError, match="k must be"):
        chord_moment(ROTATED_SQUARE, k)

