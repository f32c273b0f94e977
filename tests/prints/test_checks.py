"""Printability checks (prints.checks): walls against the nozzle, the part against the bed."""

from __future__ import annotations

import pytest

from print_cases import MK3S, PLA, box, thin_tube
from prints.checks import check_printable
from prints.orient import orient_flat


def test_thin_walled_part_is_flagged_against_the_nozzle():
    placed = orient_flat(thin_tube(), MK3S.bed_size_m)
    check = check_printable(placed.mesh, "tube", PLA, MK3S)
    assert check.watertight and check.fits_bed
    assert check.min_wall_m == pytest.approx(0.3e-3, rel=0.01)
    assert not check.thin_wall_ok
    assert any("walls too thin" in p and "0.4 mm minimum" in p for p in check.problems)
    assert check.wall.share_below(0.4e-3) > 0.9


def test_oversized_part_fails_the_bed_check():
    check = check_printable(orient_flat(box((300, 20, 10)), MK3S.bed_size_m).mesh, "bar", PLA, MK3S)
    assert not check.fits_bed
    assert any("300.0 x 20.0 mm does not fit the 250 x 210 mm bed" in p for p in check.problems)
    # PrusaSlicer itself slices a part taller than its max_print_height; the check does not pass it.
    too_tall = MK3S.bed_problems((0.02, 0.02, 0.25))
    assert len(too_tall) == 1 and "height 250.0 mm exceeds the 210 mm build height" in too_tall[0]
    assert MK3S.bed_problems((0.25, 0.21, 0.21)) == []
