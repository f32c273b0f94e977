"""Grid convergence index: Celik et al. (2008) worked example, exact synthetic data, edge cases."""

import itertools
import math

import pytest

from cfd_cases.gci import GciResult, grid_convergence
from geomtools.errors import AerotailError

# Celik, Ghia, Roache, Freitas, Coleman, Raad (2008), J. Fluids Eng. 130,
# 078001, Table 1: three 2-D grid studies of a backward-facing step, the
# published results rounded as printed (errors and GCI in per cent).
CELIK_TABLE_1 = {
    "column 1: reattachment length, monotonic": {
        "cells": (18000, 8000, 4500), "values": (6.063, 5.972, 5.863), "converging": "monotonic",
        "r21": 1.5, "r32": 1.333, "p": 1.53, "f_ext": 6.1685, "e_a": 1.5, "e_ext": 1.7, "gci": 2.2},
    "column 2: axial velocity, monotonic": {
        "cells": (18000, 4500, 980), "values": (10.7880, 10.7250, 10.6050), "converging": "monotonic",
        "r21": 2.0, "r32": 2.143, "p": 0.75, "f_ext": 10.8801, "e_a": 0.6, "e_ext": 0.8, "gci": 1.1},
    "column 3: axial velocity, oscillatory": {
        "cells": (18000, 4500, 980), "values": (6.0042, 5.9624, 6.0909), "converging": "oscillatory",
        "r21": 2.0, "r32": 2.143, "p": 1.51, "f_ext": 6.0269, "e_a": 0.7, "e_ext": 0.4, "gci": 0.5},
}


def _half_unit(printed: float) -> float:
    """Half a unit of the last printed digit of ``printed`` (plus rounding slack)."""
    text = repr(printed)
    digits = len(text.split(".")[1]) if "." in text else 0
    return 0.5 * 10.0 ** -digits + 1e-12


@pytest.mark.parametrize("study", sorted(CELIK_TABLE_1))
def test_celik_2008_table_1(study):
    row = CELIK_TABLE_1[study]
    result = grid_convergence(row["cells"], row["values"], dimension=2)
    assert result.converging == row["converging"]
    for name, computed in (("r21", result.r21), ("r32", result.r32), ("p", result.observed_order),
                           ("f_ext", result.extrapolated), ("e_a", 100 * result.approx_error),
                           ("e_ext", 100 * result.extrapolated_error), ("gci", 100 * result.gci_fine)):
        assert abs(computed - row[name]) <= _half_unit(row[name]), (name, computed, row[name])


def _exact(h, f_ext, c, p, alternate=False):
    sign = [(-1) ** i if alternate else 1 for i in range(len(h))]
    return [f_ext + s * c * x ** p for s, x in zip(sign, h)]


def _cells(h, dimension=3):
    return [x ** -dimension for x in h]


EXACT = {
    # name: (h1, r21, r32, p, dimension)
    "constant ratio 2, second order": (0.01, 2.0, 2.0, 2.0, 3),
    "constant ratio 1.5, p = 1.3": (0.02, 1.5, 1.5, 1.3, 3),
    "ratios 1.5 and 1.3, p = 1.7": (0.01, 1.5, 1.3, 1.7, 3),
    "ratios 1.3 and 1.6, p = 0.9": (0.01, 1.3, 1.6, 0.9, 3),
    # r32 > r21^2: the fixed-point iteration does not contract here
    "ratios 1.1 and 2.0, p = 2": (0.01, 1.1, 2.0, 2.0, 3),
    "2-D, ratios 1.4 and 1.2, p = 2.5": (0.01, 1.4, 1.2, 2.5, 2),
}


@pytest.mark.parametrize("name", sorted(EXACT))
def test_exact_power_law_data(name):
    h1, r21, r32, p, dimension = EXACT[name]
    h = [h1, h1 * r21, h1 * r21 * r32]
    f_ext, c = 1.2, -35.0
    f = _exact(h, f_ext, c, p)
    result = grid_convergence(_cells(h, dimension), f, dimension=dimension)
    assert result.converging == "monotonic"
    assert result.r21 == pytest.approx(r21, rel=1e-12)
    assert result.r32 == pytest.approx(r32, rel=1e-12)
    assert result.observed_order == pytest.approx(p, rel=1e-9)
    assert result.extrapolated == pytest.approx(f_ext, rel=1e-9)
    # exact data: (f1 - f2) / (r21^p - 1) = f_ext - f1, so GCI_fine = Fs |f1 - f_ext| / |f1|
    assert result.gci_fine == pytest.approx(1.25 * abs(f[0] - f_ext) / abs(f[0]), rel=1e-9)
    assert result.approx_error == pytest.approx(abs((f[0] - f[1]) / f[0]), rel=1e-12)
    # and GCI32 / (r21^p GCI21) = |f1 / f2|
    assert result.asymptotic_ratio == pytest.approx(abs(f[0] / f[1]), rel=1e-9)


def test_safety_factor_scales_both_indices():
    h = [0.01, 0.02, 0.04]
    f = _exact(h, 1.0, 3.0, 2.0)
    plain = grid_convergence(_cells(h), f)
    tripled = grid_convergence(_cells(h), f, safety=3.0)
    assert tripled.gci_fine == pytest.approx(plain.gci_fine * 3.0 / 1.25, rel=1e-12)
    assert tripled.gci_coarse == pytest.approx(plain.gci_coarse * 3.0 / 1.25, rel=1e-12)
    assert tripled.asymptotic_ratio == pytest.approx(plain.asymptotic_ratio, rel=1e-12)


@pytest.mark.parametrize("r21, r32", [(2.0, 2.0), (1.5, 1.3), (1.3, 1.8)])
def test_oscillatory_error_recovers_the_order(r21, r32):
    # f_i = f_ext + (-1)^i C h_i^p: Eq. 3 with s = -1 and |e32/e21| gives p exactly
    h = [0.01, 0.01 * r21, 0.01 * r21 * r32]
    p = 1.6
    f = _exact(h, 2.0, 40.0, p, alternate=True)
    result = grid_convergence(_cells(h), f)
    assert result.converging == "oscillatory"
    assert result.observed_order == pytest.approx(p, rel=1e-9)
    r21p = r21 ** p
    assert result.extrapolated == pytest.approx((r21p * f[0] - f[1]) / (r21p - 1), rel=1e-12)
    assert all(math.isfinite(getattr(result, name)) for name in ("gci_fine", "gci_coarse", "asymptotic_ratio"))


def test_divergent_differences_are_flagged_and_finite():
    result = grid_convergence((8000, 1000, 125), (1.0, 1.2, 1.3))   # |e21| = 0.2 > |e32| = 0.1
    assert result.converging == "divergent"
    for value in (result.observed_order, result.extrapolated, result.gci_fine, result.gci_coarse,
                  result.asymptotic_ratio, result.extrapolated_error):
        assert math.isfinite(value)


@pytest.mark.parametrize("values, pair", [((1.0, 1.0, 1.1), "fine and medium"),
                                          ((1.0, 1.1, 1.1), "medium and coarse"),
                                          ((1.0, 1.0, 1.0), "fine and medium")])
def test_equal_neighbour_values_raise(values, pair):
    with pytest.raises(AerotailError, match=f"the {pair} grids give the same value"):
        grid_convergence((8000, 1000, 125), values)


def test_zero_fine_value_raises():
    with pytest.raises(AerotailError, match="zero value"):
        grid_convergence((8000, 1000, 125), (0.0, 0.1, 0.3))


def test_equal_differences_at_constant_ratio_have_no_order():
    with pytest.raises(AerotailError, match="observed order"):
        grid_convergence((8000, 1000, 125), (1.0, 1.1, 1.2))


def test_inputs_are_ordered_fine_to_coarse():
    cells = (18000, 8000, 4500)
    values = (6.063, 5.972, 5.863)
    reference = grid_convergence(cells, values, dimension=2)
    assert reference.cells == (18000.0, 8000.0, 4500.0)
    assert reference.h[0] < reference.h[1] < reference.h[2]
    for order in itertools.permutations(range(3)):
        shuffled = grid_convergence([cells[i] for i in order], [values[i] for i in order], dimension=2)
        assert shuffled == reference


@pytest.mark.parametrize("cells, values, dimension, message", [
    ((8000, 1000), (1.0, 1.1), 3, "exactly 3"),
    ((8000, 1000, 1000), (1.0, 1.1, 1.2), 3, "distinct"),
    ((8000, -1000, 125), (1.0, 1.1, 1.2), 3, "positive"),
    ((8000, 1000, 125), (1.0, math.nan, 1.2), 3, "finite"),
    ((8000, 1000, 125), (1.0, 1.1, 1.2), 4, "dimension"),
    ((8000, 1000, 125), ("a", 1.1, 1.2), 3, "3 numbers"),
])
def test_invalid_inputs(cells, values, dimension, message):
    with pytest.raises(ValueError, match=message):
        grid_convergence(cells, values, dimension=dimension)
    with pytest.raises(ValueError, match="safety"):
        grid_convergence((8000, 1000, 125), (1.0, 1.05, 1.2), safety=0.0)


def test_result_is_frozen():
    result = grid_convergence((8000, 1000, 125), (1.0, 1.05, 1.2))
    assert isinstance(result, GciResult)
    with pytest.raises(AttributeError):
        result.gci_fine = 0.0


# --------------------------------------------------------------------------
# mesh-study picture
# --------------------------------------------------------------------------
