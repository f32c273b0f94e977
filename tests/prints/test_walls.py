"""Wall thickness (prints.walls) by rays through the part."""

from __future__ import annotations

import pytest

from print_cases import MK3S, PLA, box
from prints.checks import check_printable
from prints.orient import orient_flat
from prints.walls import wall_thickness


@pytest.mark.parametrize("thickness_mm", [1.0, 3.0])
def test_wall_of_a_plate_is_its_thickness(thickness_mm):
    # Rays from the two 40 x 40 faces cross the plate straight; the 1 % point
    # of the samples falls among them.  1 um covers the start offset arithmetic.
    estimate = wall_thickness(box((40, 40, thickness_mm)))
    assert estimate.misses == 0
    assert estimate.wall_m == pytest.approx(thickness_mm * 1e-3, abs=1e-6)
    assert estimate.min_m == pytest.approx(thickness_mm * 1e-3, abs=1e-6)
    check = check_printable(orient_flat(box((40, 40, thickness_mm))).mesh, "plate", PLA, MK3S)
    assert check.thin_wall_ok and check.ok
