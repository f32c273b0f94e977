"""Polyhedral cups: the cavity is every face plane moved in by the film thickness, cut at z = 0."""

import numpy as np
import pytest

from drag_inducers.convex_cups import apex, check_depth, convex_cup, lifted, u_section
from drag_inducers.shape_outlines import square
from geomtools import profiles
from geomtools.errors import InvalidDesign

S = 0.03  # side of the square opening, m
T = 0.001  # film thickness, m
#: Cross-sections round coordinates by a few nanometres (see test_catalogue).
GRID_REL = 1e-5


def test_a_box_cup_has_walls_and_a_bottom_one_film_thick():
    cup = convex_cup(square(S), lifted(square(S), S), T)
    assert cup.depth_m == pytest.approx(S, rel=1e-12)
    assert cup.outer.volume() == pytest.approx(S ** 3, rel=1e-12)
    assert profiles.area(cup.inner_footprint) == pytest.approx((S - 2 * T) ** 2, rel=GRID_REL)
    assert cup.inner.volume() == pytest.approx((S - 2 * T) ** 2 * (S - T), rel=GRID_REL)


def test_a_cup_too_shallow_or_too_thin_for_its_film_is_refused():
    with pytest.raises(InvalidDesign) as caught:
        check_depth(2 * T, T)
    assert caught.value.field == "thickness_m"
    # A pyramid of apothem a and height H leaves a cavity scaled by
    # 1 - t sqrt(1 + a^2/H^2) / a: none at all for t = 4.9 mm, a = 5 mm, H = 20 mm.
    with pytest.raises(InvalidDesign, match="leaves no cavity") as caught:
        convex_cup(square(0.01), apex(0.02), 0.0049)
    assert caught.value.field == "thickness_m"


def test_lifted_apex_and_u_section_points():
    np.testing.assert_allclose(lifted(square(2.0), 0.5, scale=0.5, shift_x_m=1.0),
                               [[0.5, -0.5, 0.5], [1.5, -0.5, 0.5], [1.5, 0.5, 0.5], [0.5, 0.5, 0.5]],
                               atol=1e-15)
    np.testing.assert_array_equal(apex(0.2), [[0.0, 0.0, 0.2]])
    section = u_section(0.01, 0.002, 4)
    np.testing.assert_allclose(section[[0, 2, 4]], [[0.01, 0.002], [0.0, 0.012], [-0.01, 0.002]], atol=1e-15)
