"""Openings of the catalogue at a given perimeter: centred, counter-clockwise, with their nominal sizes."""

import math

import numpy as np
import pytest

from drag_inducers import shape_outlines as outlines
from geomtools import profiles

P = 0.12  # opening perimeter, m

OUTLINES = {
    "circle": lambda: outlines.circle(P, 64),
    "triangle": lambda: outlines.triangle(P / 3),
    "square": lambda: outlines.square(P / 4),
    "long triangle": lambda: outlines.long_triangle(P),
    "stadium": lambda: outlines.stadium(P, 0.1, 64),
    "rhombus": lambda: outlines.rhombus(P / 4),
}


@pytest.mark.parametrize("name", list(OUTLINES))
def test_outlines_are_counter_clockwise_about_their_centroid(name):
    outline = OUTLINES[name]()
    assert profiles.is_counter_clockwise(outline)
    np.testing.assert_allclose(profiles.centroid(outline), 0.0, atol=1e-15)


@pytest.mark.parametrize("name", ["triangle", "square", "long triangle", "rhombus"])
def test_straight_outlines_have_the_nominal_perimeter(name):
    assert profiles.perimeter(OUTLINES[name]()) == pytest.approx(P, rel=1e-12)


def test_circle_and_stadium_are_area_matched():
    radius = P / (2 * math.pi)
    assert profiles.area(outlines.circle(P, 16)) == pytest.approx(math.pi * radius ** 2, rel=1e-12)
    r = 0.1 * P
    assert profiles.area(outlines.stadium(P, 0.1, 16)) == pytest.approx(2 * r * (P / 2 - math.pi * r)
                                                                         + math.pi * r ** 2, rel=1e-12)
    square = profiles.rectangle(1.0, 1.0)
    np.testing.assert_allclose(outlines.area_matched(square, 4.0), 2 * square, rtol=1e-15)


def test_rhombus_inradius_and_semi_rectangle_sides():
    side = P / 4
    rhombus = outlines.rhombus(side)
    # inradius = area / half the perimeter
    assert outlines.rhombus_inradius(side) == pytest.approx(profiles.area(rhombus) / (2 * side), rel=1e-12)
    length, height = outlines.semi_rectangle(P, 0.4)
    assert (length, height) == pytest.approx((0.036, 0.024), rel=1e-12)
    assert length + height == pytest.approx(P / 2, rel=1e-12)
