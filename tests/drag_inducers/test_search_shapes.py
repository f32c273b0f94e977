"""The shape variables a design search adds: the arch's depth ratio, and the rims the limits allow."""

import math

import numpy as np
import pytest

from drag_inducers.build import DIDesign, build_di_set
from drag_inducers.films import ARCH_DEPTH_RATIO_RANGE, FilmDesign
from drag_inducers.frame import FrameDesign
from drag_inducers.optimise import rim_interval
from drag_inducers.rig import PUBLISHED_LIMITS
from geomtools.errors import InvalidDesign

I_FRAME = FrameDesign(n_ribs=2, rim_m=0.035, frame_length_m=0.12, section_diameter_m=0.002)


@pytest.mark.parametrize("arch", ["short", "long"])
@pytest.mark.parametrize("ratio", [ARCH_DEPTH_RATIO_RANGE[0], 1.0, ARCH_DEPTH_RATIO_RANGE[1]])
def test_an_arch_of_any_depth_ratio_builds_watertight_at_its_depth(arch, ratio):
    built = build_di_set(DIDesign(frame=I_FRAME, film=FilmDesign("semi-cylinder", arch, arch_depth_ratio=ratio)))
    half_width = I_FRAME.rim_m / 2 if arch == "short" else I_FRAME.rib_m
    assert built.record["film_depth_m"] == pytest.approx(ratio * half_width, rel=1e-12)
    for name, mesh in built.parts.items():
        assert mesh.is_watertight and mesh.is_winding_consistent and mesh.volume > 0, name
    if ratio != 1.0:
        assert built.record["inputs"]["film"]["arch_depth_ratio"] == ratio
    else:
        assert "arch_depth_ratio" not in built.record["inputs"]["film"]  # the published films' records stay as they were


def test_a_deeper_arch_holds_more_film():
    volumes = [build_di_set(DIDesign(frame=I_FRAME, film=FilmDesign("semi-cylinder", "short", arch_depth_ratio=r)))
               .record["film_volume_m3"] for r in (0.5, 1.0, 1.5)]
    assert volumes[0] < volumes[1] < volumes[2]


@pytest.mark.parametrize("film, ratio, words", [
    ("dome", 1.2, "applies to a semi-cylinder film only, not to a dome film (got 1.2)"),
    ("semi-cylinder", 0.1, "arch depth ratio must be from 0.35 to 1.5 (depth over half-width), got 0.1"),
    ("semi-cylinder", 2.0, "must be from 0.35 to 1.5"),
    ("semi-cylinder", -1.0, "arch depth ratio"),
])
def test_an_arch_depth_ratio_out_of_its_rules_is_refused_quoting_it(film, ratio, words):
    with pytest.raises(InvalidDesign, match=words.replace("(", r"\(").replace(")", r"\)")) as caught:
        FilmDesign(film, arch_depth_ratio=ratio)
    assert caught.value.field == "arch_depth_ratio"


def test_an_arch_no_deeper_than_two_film_thicknesses_is_refused():
    narrow = FrameDesign(n_ribs=2, rim_m=0.006, frame_length_m=0.12, section_diameter_m=0.002)
    with pytest.raises(InvalidDesign, match=r"an arch 1.05 mm deep .* must exceed twice the film thickness 1 mm"):
        DIDesign(frame=narrow, film=FilmDesign("semi-cylinder", "short", arch_depth_ratio=0.35))


@pytest.mark.parametrize("n_ribs", range(2, 9))
def test_every_rim_of_the_interval_meets_the_limits_and_none_just_outside_does(n_ribs):
    low, high = rim_interval(n_ribs, PUBLISHED_LIMITS)
    lim = PUBLISHED_LIMITS
    for rim in np.linspace(low, high, 7):
        frame = FrameDesign(n_ribs, float(rim), lim.frame_length_m, 0.002)
        assert frame.width_m <= lim.max_width_m + 1e-12 and frame.reach_m <= lim.max_reach_m + 1e-12
        assert rim >= lim.min_rim_m - 1e-15 and frame.tip_gap_m >= 0
    step = 1e-4
    outside = []
    for rim in (low - step, high + step):
        if rim <= 0 or rim >= lim.frame_length_m / n_ribs:
            outside.append(True)
            continue
        try:
            frame = FrameDesign(n_ribs, rim, lim.frame_length_m, 0.002)
        except InvalidDesign:  # the frame itself is impossible there (rims overlapping)
            outside.append(True)
            continue
        outside.append(frame.width_m > lim.max_width_m or frame.reach_m > lim.max_reach_m
                       or rim < lim.min_rim_m or frame.tip_gap_m <= 0)
    assert outside == [True, True]


def test_limits_that_leave_no_rim_give_none():
    from dataclasses import replace
    assert rim_interval(2, replace(PUBLISHED_LIMITS, max_width_m=0.01)) is None
    assert math.isclose(rim_interval(2, PUBLISHED_LIMITS)[0], 0.035)
