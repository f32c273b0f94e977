"""Transmission functions (gears.transmission): the linear profile and a table of it, and what they refuse."""

import math

import numpy as np
import pytest

from gears.expression import expression_ratio
from gears.transmission import cumulative_trapezoid, linear_ratio, table_ratio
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


def test_linear_ratio_and_its_exact_driven_angle():
    """``Gr = g0 - R theta`` and ``phi = g0 theta - R theta^2 / 2`` (the published 1.96, 0.306)."""
    profile = linear_ratio(1.96, 0.306)
    theta = np.linspace(0.0, TWO_PI, 9)
    np.testing.assert_allclose(profile.ratio(theta), 1.96 - 0.306 * theta, rtol=0, atol=1e-15)
    np.testing.assert_allclose(profile.driven_angle(theta), 1.96 * theta - 0.306 * theta**2 / 2,
                               rtol=1e-14, atol=1e-15)
    assert profile.domain == (0.0, TWO_PI) and not profile.closed


def test_a_table_integrates_to_the_linear_driven_angle():
    """A ratio table of the linear profile is integrated numerically to the exact ``phi``."""
    theta = np.linspace(0.0, math.pi, 2001)
    table = table_ratio(theta, 1.96 - 0.306 * theta)
    np.testing.assert_allclose(table.driven_angle(theta), 1.96 * theta - 0.306 * theta**2 / 2, atol=1e-6)


def test_cumulative_trapezoid_is_scipys_to_the_bit():
    from scipy.integrate import cumulative_trapezoid as scipy_cumulative

    rng = np.random.default_rng(7)
    x = np.cumsum(rng.uniform(0.001, 0.1, 500))
    y = np.sin(x) + rng.normal(0.0, 0.1, x.size)
    assert np.array_equal(cumulative_trapezoid(y, x, initial=0.0), scipy_cumulative(y, x, initial=0.0))
    assert np.array_equal(cumulative_trapezoid(y, x), scipy_cumulative(y, x))
    with pytest.raises(ValueError, match="one shape"):
        cumulative_trapezoid(y, x[:-1])
