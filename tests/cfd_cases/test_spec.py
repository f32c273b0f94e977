"""Presets, their overrides and ranges, and the decomposition of a case's cores."""

import pytest

from cfd_cases.spec import PRESETS, CfdCaseSpec, decomposition, preset
from cfd_cases.stopping import MIN_WINDOW
from geomtools.errors import InvalidDesign


def test_presets_validate_and_override():
    assert preset("ci", max_iterations=400).max_iterations == 400
    with pytest.raises(InvalidDesign) as err:
        preset("ci", wake_levl=3)
    assert err.value.field == "wake_levl"
    with pytest.raises(InvalidDesign):
        preset("huge")
    with pytest.raises(InvalidDesign):
        preset("ci", max_iterations=100)


@pytest.mark.parametrize("n, split", [(1, (1, 1, 1)), (2, (1, 1, 2)), (4, (1, 2, 2)), (8, (2, 2, 2))])
def test_decomposition_multiplies_to_the_core_count(n, split):
    assert decomposition(n) == split


def test_preset_ranges_hold_in_the_library():
    with pytest.raises(InvalidDesign) as err:
        preset("ci", max_iterations=10 ** 9)
    assert err.value.field == "max_iterations"
    with pytest.raises(InvalidDesign) as err:
        preset("ci", relaxation_turbulence=2.5)
    assert err.value.field == "relaxation_turbulence"
    with pytest.raises(InvalidDesign) as err:
        CfdCaseSpec("x", 4e-4, 0.02, speed_m_per_s=1000.0)
    assert err.value.field == "speed_m_per_s"


def test_preset_window_and_tolerance_ranges():
    from geomtools.errors import InvalidDesign

    assert preset("ci").cd_tolerance == 1e-3
    assert preset("ci", cd_window=MIN_WINDOW).cd_window == MIN_WINDOW
    with pytest.raises(InvalidDesign, match="cd_window"):
        preset("ci", cd_window=MIN_WINDOW - 1)


def test_the_residual_ceiling_is_a_checked_setting():
    from cfd_cases.stopping import RESIDUAL_CEILING
    from geomtools.errors import InvalidDesign

    assert all(mesh.residual_ceiling == RESIDUAL_CEILING for mesh in PRESETS.values())
    assert preset("ci", residual_ceiling=1e-4).residual_ceiling == 1e-4
    for bad in (0.0, -1e-3, 2.0):
        with pytest.raises(InvalidDesign) as err:
            preset("ci", residual_ceiling=bad)
        assert err.value.field == "residual_ceiling"
