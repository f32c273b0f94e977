"""Transmission functions (gears.transmission): the ratios and driven turns they refuse."""

import math

import numpy as np
import pytest

from gears.expression import expression_ratio
from gears.transmission import linear_ratio, table_ratio
from geomtools.errors import InvalidDesign

TWO_PI = 2 * math.pi


def test_ratio_reaching_zero_inside_the_turn():
    with pytest.raises(InvalidDesign) as info:
        linear_ratio(2.0, 0.4)
    assert info.value.field == "slope_per_rad"
    assert "5 rad" in str(info.value)  # Gr = 0 at theta = 2 / 0.4
    with pytest.raises(InvalidDesign) as info:
        expression_ratio("1 - theta/4")
    assert info.value.field == "expression"
    with pytest.raises(InvalidDesign) as info:
        table_ratio([0, 1, 2], [1.0, 0.0, 1.0])
    assert info.value.field == "ratio"


def test_open_driven_turn_over_360_deg():
    with pytest.raises(InvalidDesign) as info:
        linear_ratio(2.0, 0.1)  # phi(2 pi) = 4 pi - 0.2 pi^2 = 10.592 rad
    assert info.value.field == "slope_per_rad"
    assert "606.9" in str(info.value)
    theta = np.linspace(0, TWO_PI, 11)
    with pytest.raises(InvalidDesign) as info:
        table_ratio(theta, 1 + theta / math.pi)  # phi = 4 pi
    assert info.value.field == "ratio"
    assert "720 deg" in str(info.value)
    with pytest.raises(InvalidDesign) as info:
        expression_ratio("1.2")
    assert info.value.field == "expression"
