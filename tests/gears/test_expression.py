"""Ratios written as expressions in theta (gears.expression)."""

import math

import numpy as np
import pytest

from gears.expression import expression_ratio
from gears.pitch import pitch_pair
from gears.transmission import linear_ratio
from geomtools.errors import InvalidDesign

CM = 1e-2
A_PUBLISHED = 3 * CM
G0, SLOPE = 1.96, 0.306
TWO_PI = 2 * math.pi


def test_expression_matches_linear():
    expr = pitch_pair(expression_ratio("1.96 - 0.306*theta"), A_PUBLISHED, samples=300)
    linear = pitch_pair(linear_ratio(G0, SLOPE), A_PUBLISHED, samples=300)
    np.testing.assert_allclose(expr.r1, linear.r1, rtol=1e-12)
    np.testing.assert_allclose(expr.phi, linear.phi, atol=1e-7)


def test_expression_with_functions():
    func = expression_ratio("exp(-theta/(2*pi)) * (1 + 0.1*sin(theta)**2) + sqrt(0.01)")
    pair = pitch_pair(func, A_PUBLISHED, samples=200)
    t = pair.theta
    np.testing.assert_allclose(
        pair.ratio, np.exp(-t / TWO_PI) * (1 + 0.1 * np.sin(t) ** 2) + 0.1, rtol=1e-12)


@pytest.mark.parametrize("text", [
    "__import__('os')",
    "__import__('os').system('true')",
    "theta.real",
    "np.sin(theta)",
    "sin.__call__(theta)",
    "(lambda: 1)()",
    "[1][0]",
    "open('x')",
    "sin(theta, out=theta)",
    "'1'",
    "x + 1",
    "1 if theta else 2",
    "theta == 1",
    "1 +",
])
def test_expression_refuses_anything_else(text):
    with pytest.raises(InvalidDesign) as info:
        expression_ratio(text)
    assert info.value.field == "expression"
