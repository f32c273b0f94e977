"""DI placement on the tail: connection styles, placement angles, placed outlines."""

import math

import numpy as np
import pytest

from di_shapes import CM, L_RIG, RIG_FRAMES, STYLES, frame_for, green_moment, rotation, signed_area
from drag_inducers.layout import ConnectionStyle, placed_polygon, placement_angle_rad, radial_extent_m, width_profile
from geomtools.errors import InvalidDesign


@pytest.mark.parametrize("value, expected", [
    (1, ConnectionStyle.BETWEEN_RIBS), (2, ConnectionStyle.ALONG_RIB),
    ("1", ConnectionStyle.BETWEEN_RIBS), ("2", ConnectionStyle.ALONG_RIB),
    ("between-ribs", ConnectionStyle.BETWEEN_RIBS), ("along-rib", ConnectionStyle.ALONG_RIB),
    ("ALONG_RIB", ConnectionStyle.ALONG_RIB), (ConnectionStyle.ALONG_RIB, ConnectionStyle.ALONG_RIB),
])
def test_style_parse(value, expected):
    assert ConnectionStyle.parse(value) is expected


@pytest.mark.parametrize("value", [0, 3, "3", "along", True, 2.0, None])
def test_style_parse_rejects(value):
    with pytest.raises(InvalidDesign) as info:
        ConnectionStyle.parse(value)
    assert info.value.field == "style"
    assert repr(value) in str(info.value)


@pytest.mark.parametrize("n", range(2, 9))
def test_placement_angles(n):
    assert placement_angle_rad(n, ConnectionStyle.ALONG_RIB) == pytest.approx(math.pi, abs=1e-15)
    assert placement_angle_rad(n, ConnectionStyle.BETWEEN_RIBS) == pytest.approx(math.pi + math.pi / n,
                                                                                  abs=1e-15)


@pytest.mark.parametrize("n", range(2, 9))
def test_style_2_inner_edge_is_rim_0_at_L_minus_a(n):
    frame = frame_for(n)
    inner, outer = radial_extent_m(frame, ConnectionStyle.ALONG_RIB, L_RIG)
    assert inner == pytest.approx(L_RIG - frame.rib_m, abs=1e-12)
    poly = placed_polygon(frame, ConnectionStyle.ALONG_RIB, L_RIG)
    # Rim 0 (vertices 0 and 1) is the inner edge, perpendicular to the tail.
    np.testing.assert_allclose(poly[:2, 0], L_RIG - frame.rib_m, atol=1e-12)
    assert abs(poly[1, 1] - poly[0, 1]) == pytest.approx(frame.rim_m, abs=1e-12)
    x, w = width_profile(frame, ConnectionStyle.ALONG_RIB, L_RIG)
    assert x[0] == pytest.approx(inner, abs=1e-12)
    assert w[0] == pytest.approx(frame.rim_m, abs=1e-12)


@pytest.mark.parametrize("n", range(2, 9))
@pytest.mark.parametrize("style", STYLES)
def test_placed_polygon_is_ccw_and_centred_on_L(n, style):
    poly = placed_polygon(frame_for(n), style, L_RIG)
    assert poly.shape == (2 * n, 2)
    assert signed_area(poly) > 0
    centroid_x = green_moment(poly, 1) / green_moment(poly, 0)
    assert centroid_x == pytest.approx(L_RIG, abs=1e-12)
    np.testing.assert_allclose(poly.mean(axis=0), [L_RIG, 0.0], atol=1e-12)


@pytest.mark.parametrize("n", range(2, 9))
def test_style_1_is_style_2_turned_by_pi_over_n(n):
    frame = frame_for(n)
    centre = np.array([L_RIG, 0.0])
    p2 = placed_polygon(frame, ConnectionStyle.ALONG_RIB, L_RIG)
    p1 = placed_polygon(frame, ConnectionStyle.BETWEEN_RIBS, L_RIG)
    np.testing.assert_allclose((p2 - centre) @ rotation(math.pi / n).T + centre, p1, atol=1e-12)


def test_n2_rectangle_extents_in_both_styles():
    frame = RIG_FRAMES["a"]  # a = 2.5 cm, b = 3.5 cm
    a, b = frame.rib_m, frame.rim_m
    for style, radial, across in [(ConnectionStyle.ALONG_RIB, 2 * a, b),
                                  (ConnectionStyle.BETWEEN_RIBS, b, 2 * a)]:
        inner, outer = radial_extent_m(frame, style, L_RIG)
        assert inner == pytest.approx(L_RIG - radial / 2, abs=1e-12)
        assert outer == pytest.approx(L_RIG + radial / 2, abs=1e-12)
        x, w = width_profile(frame, style, L_RIG)
        np.testing.assert_allclose(x, [inner, outer], atol=1e-12)
        np.testing.assert_allclose(w, [across, across], atol=1e-12)


def test_published_n3_style2_inner_edge():
    frame = RIG_FRAMES["c"]
    assert frame.rib_m == pytest.approx(2.45 * CM, abs=1e-12)
    inner, _ = radial_extent_m(frame, 2, L_RIG)
    assert inner == pytest.approx(2.55 * CM, abs=1e-12)


@pytest.mark.parametrize("style", STYLES)
def test_di_crossing_the_rotation_axis_is_refused(style):
    frame = RIG_FRAMES["a"]
    inner, _ = radial_extent_m(frame, style, L_RIG)
    reach = L_RIG - inner
    with pytest.raises(InvalidDesign) as info:
        radial_extent_m(frame, style, 0.9 * reach)
    assert info.value.field == "tail_radius_m"
    assert "rotation axis" in str(info.value)
    with pytest.raises(InvalidDesign) as info:
        placed_polygon(frame, style, -L_RIG)
    assert info.value.field == "tail_radius_m"

