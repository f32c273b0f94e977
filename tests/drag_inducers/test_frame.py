"""The T frame: its published areas and its frontal polygon (spec, drag_inducers section 3)."""

import pytest

from di_geometry import FRAME_LENGTH_M, RIG, rig_frame, same_outline, spec_area
from drag_inducers.frame import FrameDesign
from geomtools import profiles


@pytest.mark.parametrize("key", list(RIG))
def test_rig_frames_have_the_published_areas(key):
    frame = rig_frame(key)
    n, b = frame.n_ribs, frame.rim_m
    a = FRAME_LENGTH_M / n - b
    assert frame.rib_m == pytest.approx(a, rel=1e-12)
    assert frame.frontal_area_m2 == pytest.approx(spec_area(n, a, b), rel=1e-12)
    # the closed form is the shoelace area of the polygon
    assert profiles.area(frame.polygon()) == pytest.approx(spec_area(n, a, b), rel=1e-12)
    published_cm2 = {"a": 17.50, "b": 17.50, "d": 14.88, "e": 12.24}
    if key in published_cm2:
        assert frame.frontal_area_m2 * 1e4 == pytest.approx(published_cm2[key], abs=0.006)
    else:
        # The published 15.57 cm^2 belongs to the rounded b = 1.55 cm, which
        # breaks w <= 5 cm by 0.2 mm; A falls with b for n = 3, so the exact
        # optimum, on the bound, has a little less.
        assert frame.width_m == pytest.approx(0.05, rel=1e-12)
        assert spec_area(3, 0.04 - 0.0155, 0.0155) * 1e4 == pytest.approx(15.57, abs=0.01)
        assert FrameDesign(3, 0.0155, FRAME_LENGTH_M).width_m > 0.05
        assert 15.4 < frame.frontal_area_m2 * 1e4 < 15.56


def test_two_rib_frame_is_the_2a_by_b_rectangle():
    frame = rig_frame("a")
    assert same_outline(frame.polygon(), profiles.rectangle(0.05, 0.035))
    assert frame.width_m == pytest.approx(0.035, rel=1e-12)
    assert frame.reach_m == pytest.approx(0.05, rel=1e-12)
