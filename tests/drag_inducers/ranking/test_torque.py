"""The rotating-tail torque models: point, distributed and mass-averaged velocity."""

import json
import math

import numpy as np
import pytest

from di_shapes import CM, L_RIG, RIG_FRAMES, STYLES, frame_for
from drag_inducers.layout import ConnectionStyle, placed_polygon, width_profile
from drag_inducers.ranking.torque import effective_cd, max_balance_angle_deg, polygon_torques, tail_torques
from geomtools.chords import chord_moment, chord_profile
from geomtools.errors import InvalidDesign


OMEGA_RIG = 150.0
RHO = 1.225
def rectangle(inner, height, width):
    return np.array([[inner, -width / 2], [inner + height, -width / 2],
                     [inner + height, width / 2], [inner, width / 2]])


@pytest.mark.parametrize("inner, height, width", [(0.025, 0.05, 0.035), (0.0325, 0.035, 0.05),
                                                  (0.01, 0.08, 0.02)])
def test_rectangle_mass_averaged_velocity_and_distributed_torque(inner, height, width):
    cd, omega, count = 1.3, 150.0, 2
    res = polygon_torques(rectangle(inner, height, width), cd=cd, omega_rad_per_s=omega,
                          tail_radius_m=inner + height / 2, count=count)
    k, H, U0 = omega, height, omega * inner
    u_avg = (U0 ** 2 * H + U0 * k * H ** 2 + k ** 2 * H ** 3 / 3) / (U0 * H + k * H ** 2 / 2)
    assert res.u_mass_avg_m_per_s == pytest.approx(u_avg, rel=1e-12)
    assert res.lever_arm_from_inner_edge_m == pytest.approx((u_avg - U0) / k, rel=1e-12)
    assert res.lever_arm_m == pytest.approx(u_avg / omega, rel=1e-12)
    outer = inner + height
    tau_dist = count * 0.5 * RHO * cd * omega ** 2 * width * (outer ** 4 - inner ** 4) / 4
    assert res.tau_distributed_Nm == pytest.approx(tau_dist, rel=1e-12)
    area = width * height
    assert res.area_m2 == pytest.approx(area, rel=1e-12)
    assert res.tau_amv_Nm == pytest.approx(count * 0.5 * RHO * cd * u_avg ** 2 * area * u_avg / omega,
                                           rel=1e-12)
    L = inner + H / 2
    assert res.tau_point_Nm == pytest.approx(count * 0.5 * RHO * cd * (omega * L) ** 2 * area * L,
                                             rel=1e-12)


@pytest.mark.parametrize("n", range(2, 9))
@pytest.mark.parametrize("style", STYLES)
def test_width_profile_integrates_to_frontal_area(n, style):
    frame = frame_for(n)
    x, w = width_profile(frame, style, L_RIG)
    assert np.trapezoid(w, x) == pytest.approx(frame.frontal_area_m2, rel=1e-12)
    res = tail_torques(frame, style, cd=1.4, omega_rad_per_s=OMEGA_RIG)
    assert res.area_m2 == pytest.approx(frame.frontal_area_m2, rel=1e-12)


def test_point_model_reproduces_rig_design_c2():
    frame = RIG_FRAMES["c"]
    res = tail_torques(frame, ConnectionStyle.ALONG_RIB, cd=2.88, omega_rad_per_s=OMEGA_RIG,
                       tail_radius_m=L_RIG, count=2)
    assert res.tau_point_Nm == pytest.approx(15.46e-3, rel=0.01)
    cd_e = effective_cd(15.46e-3, frame.frontal_area_m2, OMEGA_RIG, L_RIG)
    assert cd_e == pytest.approx(2.88, rel=0.01)
    # effective_cd is the exact inverse of the point model.
    assert effective_cd(res.tau_point_Nm, res.area_m2, OMEGA_RIG, L_RIG, 2, RHO) == pytest.approx(2.88,
                                                                                              rel=1e-12)
    measured = tail_torques(frame, 2, cd=2.88, omega_rad_per_s=OMEGA_RIG, measured_torque_Nm=15.46e-3)
    assert measured.cd_effective == pytest.approx(cd_e, rel=1e-12)


@pytest.mark.parametrize("design", sorted(RIG_FRAMES))
@pytest.mark.parametrize("style", STYLES)
def test_distributed_exceeds_point(design, style):
    # The polygon's centroid is the DI centre L (it has n-fold symmetry), so
    # Jensen's inequality for the convex l^3 on l > 0 gives
    # int l^3 dA >= A L^3, strictly for a polygon of positive radial extent.
    res = tail_torques(RIG_FRAMES[design], style, cd=1.4, omega_rad_per_s=OMEGA_RIG)
    assert res.tau_distributed_Nm > res.tau_point_Nm * (1 + 1e-3)


@pytest.mark.parametrize("design", sorted(RIG_FRAMES))
def test_style_effect_is_what_the_geometry_implies(design):
    # Write l = L + s.  With the centroid at L,
    #   int l^3 dA = A L^3 + 3 L int s^2 dA + int s^3 dA.
    # An outline with n-fold symmetry has an isotropic second-moment tensor for
    # n >= 3 and a vanishing third-moment tensor for n = 4 and n >= 5 (n = 4
    # is centrally symmetric; for n >= 5 the angular harmonics 1 and 3 are not
    # multiples of n).  So turning the DI changes the distributed torque only
    # for n = 2 (second moment) and n = 3 (third moment); for n = 3 and 5,
    # turning by pi/n is the mirror image s -> -s of style 2.  The point model
    # never depends on the style.
    #   n = 2: style 2 puts the longer side 2a = 5 cm radial (style 1: b =
    #     3.5 cm), a larger int s^2 dA, so style 2 gives more torque.
    #   n = 3: style 1 points a rib outward (outer reach a = 2.45 cm, inner
    #     reach 1.90 cm), so int s^3 dA > 0 and style 1 gives slightly more
    #     torque (about 0.6 %) than style 2, its mirror image, which points
    #     rim 0 at the axis.  The rig's style-2 advantage (spec section 7) is
    #     aerodynamic and is not in these strip models.
    frame = RIG_FRAMES[design]
    r1 = tail_torques(frame, ConnectionStyle.BETWEEN_RIBS, cd=1.4, omega_rad_per_s=OMEGA_RIG)
    r2 = tail_torques(frame, ConnectionStyle.ALONG_RIB, cd=1.4, omega_rad_per_s=OMEGA_RIG)
    assert r1.tau_point_Nm == pytest.approx(r2.tau_point_Nm, rel=1e-12)
    if frame.n_ribs == 2:
        assert r2.tau_distributed_Nm > r1.tau_distributed_Nm * (1 + 1e-3)
    elif frame.n_ribs == 3:
        assert r1.tau_distributed_Nm > r2.tau_distributed_Nm * (1 + 1e-3)
        # Central third moments, int s^3 dA about the DI centre: opposite.
        s3 = {style: chord_moment(placed_polygon(frame, style, L_RIG) - [L_RIG, 0.0], 3)
              for style in STYLES}
        assert s3[ConnectionStyle.BETWEEN_RIBS] > 0
        assert s3[ConnectionStyle.ALONG_RIB] == pytest.approx(-s3[ConnectionStyle.BETWEEN_RIBS],
                                                              rel=1e-9)
    else:
        assert r2.tau_distributed_Nm == pytest.approx(r1.tau_distributed_Nm, rel=1e-12)
    # The mass-averaged model uses moments up to order 2 only.
    if frame.n_ribs == 2:
        assert r2.tau_amv_Nm > r1.tau_amv_Nm * (1 + 1e-3)
    else:
        assert r2.tau_amv_Nm == pytest.approx(r1.tau_amv_Nm, rel=1e-12)


@pytest.mark.parametrize("n", range(4, 9))
def test_distributed_torque_is_style_independent_for_n_at_least_4(n):
    frame = frame_for(n)
    r1 = tail_torques(frame, 1, cd=1.4, omega_rad_per_s=OMEGA_RIG)
    r2 = tail_torques(frame, 2, cd=1.4, omega_rad_per_s=OMEGA_RIG)
    assert r2.tau_distributed_Nm == pytest.approx(r1.tau_distributed_Nm, rel=1e-12)


def test_balance_angle():
    assert max_balance_angle_deg(0.0111, 0.0222) == pytest.approx(30.0, abs=1e-9)
    assert max_balance_angle_deg(0.01, 0.04) == pytest.approx(math.degrees(math.asin(0.25)), abs=1e-12)
    assert max_balance_angle_deg(0.05, 0.04) == 90.0
    assert max_balance_angle_deg(0.04, 0.04) == 90.0


def test_balance_angles_in_the_result():
    frame = RIG_FRAMES["c"]
    res = tail_torques(frame, 2, cd=2.88, omega_rad_per_s=OMEGA_RIG, measured_torque_Nm=15.46e-3,
                       pendulum_moment_Nm=48e-3)
    assert res.max_balance_angle_deg == pytest.approx(math.degrees(math.asin(res.tau_amv_Nm / 48e-3)),
                                                      abs=1e-12)
    assert res.rights_from_any_angle is False
    by_model = res.max_balance_angle_by_model_deg
    assert set(by_model) == {"point", "distributed", "amv", "measured"}
    assert by_model["measured"] == pytest.approx(math.degrees(math.asin(15.46 / 48)), abs=1e-12)
    strong = tail_torques(frame, 2, cd=2.88, omega_rad_per_s=OMEGA_RIG, pendulum_moment_Nm=1e-3)
    assert strong.max_balance_angle_deg == 90.0
    assert strong.rights_from_any_angle is True
    plain = tail_torques(frame, 2, cd=2.88, omega_rad_per_s=OMEGA_RIG)
    assert plain.max_balance_angle_deg is None and plain.rights_from_any_angle is None


def test_record_is_plain_si_data():
    res = tail_torques(RIG_FRAMES["c"], 2, cd=2.88, omega_rad_per_s=OMEGA_RIG,
                       measured_torque_Nm=15.46e-3, pendulum_moment_Nm=48e-3)
    record = json.loads(json.dumps(res.to_record()))
    assert record["radial_extent_m"] == pytest.approx([2.55 * CM, res.radial_extent_m[1]], abs=1e-12)
    for key in ("area_m2", "tau_point_Nm", "tau_distributed_Nm", "u_mass_avg_m_per_s", "lever_arm_m",
                "lever_arm_from_inner_edge_m", "tau_amv_Nm", "cd_effective", "max_balance_angle_deg"):
        assert record[key] == pytest.approx(getattr(res, key), rel=1e-15)
    assert record["width_profile"]["radius_m"][0] == pytest.approx(2.55 * CM, abs=1e-12)
    plain = tail_torques(RIG_FRAMES["c"], 2, cd=2.88, omega_rad_per_s=OMEGA_RIG).to_record()
    assert "cd_effective" not in plain and "max_balance_angle_deg" not in plain


def test_two_dis_give_twice_the_torque_of_one():
    one = tail_torques(RIG_FRAMES["d"], 2, cd=1.4, omega_rad_per_s=OMEGA_RIG, count=1)
    two = tail_torques(RIG_FRAMES["d"], 2, cd=1.4, omega_rad_per_s=OMEGA_RIG, count=2)
    for key in ("tau_point_Nm", "tau_distributed_Nm", "tau_amv_Nm"):
        assert getattr(two, key) == pytest.approx(2 * getattr(one, key), rel=1e-14)


# --- bad input ----------------------------------------------------------------

@pytest.mark.parametrize("kwargs, field", [
    ({"cd": 0.0}, "cd"),
    ({"cd": -1.4}, "cd"),
    ({"cd": math.nan}, "cd"),
    ({"omega_rad_per_s": 0.0}, "omega_rad_per_s"),
    ({"omega_rad_per_s": -150.0}, "omega_rad_per_s"),
    ({"tail_radius_m": -0.05}, "tail_radius_m"),
    ({"tail_radius_m": 0.0}, "tail_radius_m"),
    ({"tail_radius_m": 0.02}, "tail_radius_m"),     # inside the DI's inner reach a = 2.45 cm
    ({"count": 0}, "count"),
    ({"count": 1.5}, "count"),
    ({"count": True}, "count"),
    ({"rho_kg_per_m3": 0.0}, "rho_kg_per_m3"),
    ({"measured_torque_Nm": 0.0}, "measured_torque_Nm"),
    ({"pendulum_moment_Nm": -1e-3}, "pendulum_moment_Nm"),
])
def test_tail_torques_rejects_bad_input(kwargs, field):
    args = {"cd": 1.4, "omega_rad_per_s": OMEGA_RIG, "tail_radius_m": L_RIG} | kwargs
    with pytest.raises(InvalidDesign) as info:
        tail_torques(RIG_FRAMES["c"], 2, **args)
    assert info.value.field == field
    value = list(kwargs.values())[0]
    assert f"{value:g}" in str(info.value) or field in ("tail_radius_m", "count")


def test_tail_radius_inside_the_inner_reach_quotes_the_values():
    with pytest.raises(InvalidDesign, match=r"L = 20 mm.*inner reach in style 2 is 24.5 mm"):
        tail_torques(RIG_FRAMES["c"], 2, cd=1.4, omega_rad_per_s=OMEGA_RIG, tail_radius_m=0.02)


def test_bad_style_is_refused():
    with pytest.raises(InvalidDesign) as info:
        tail_torques(RIG_FRAMES["c"], 3, cd=1.4, omega_rad_per_s=OMEGA_RIG)
    assert info.value.field == "style"


def test_polygon_torques_rejects_bad_outlines():
    notched = np.array([[0.03, -0.01], [0.07, -0.01], [0.07, 0.01], [0.05, 0.0], [0.03, 0.01]])
    with pytest.raises(InvalidDesign) as info:
        polygon_torques(notched, cd=1.4, omega_rad_per_s=150.0, tail_radius_m=0.05)
    assert info.value.field == "placed_polygon"
    across = rectangle(-0.01, 0.05, 0.02)
    with pytest.raises(InvalidDesign) as info:
        polygon_torques(across, cd=1.4, omega_rad_per_s=150.0, tail_radius_m=0.015)
    assert info.value.field == "placed_polygon"
    with pytest.raises(InvalidDesign) as info:
        polygon_torques(rectangle(0.03, 0.02, 0.02), cd=1.4, omega_rad_per_s=150.0, tail_radius_m=0.06)
    assert info.value.field == "tail_radius_m"


@pytest.mark.parametrize("args, field", [
    ((0.0, 1e-3, 150.0, 0.05), "measured_torque_Nm"),
    ((1e-2, 0.0, 150.0, 0.05), "area_m2"),
    ((1e-2, 1e-3, 0.0, 0.05), "omega_rad_per_s"),
    ((1e-2, 1e-3, 150.0, -0.05), "tail_radius_m"),
])
def test_effective_cd_rejects_bad_input(args, field):
    with pytest.raises(InvalidDesign) as info:
        effective_cd(*args)
    assert info.value.field == field


def test_balance_angle_rejects_non_positive_moments():
    with pytest.raises(InvalidDesign) as info:
        max_balance_angle_deg(0.01, 0.0)
    assert info.value.field == "pendulum_moment_Nm"
    with pytest.raises(InvalidDesign) as info:
        max_balance_angle_deg(-0.01, 0.02)
    assert info.value.field == "torque_Nm"


def test_collinear_vertices_are_accepted_and_change_nothing():
    square = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    with_midpoints = np.array([[0.0, 0.0], [0.5, 0.0], [1.0, 0.0], [1.0, 1.0], [0.5, 1.0], [0.0, 1.0]])
    x, w = chord_profile(with_midpoints)
    np.testing.assert_allclose(x, [0.0, 0.5, 1.0])
    np.testing.assert_allclose(w, [1.0, 1.0, 1.0])
    for k in range(4):
        assert chord_moment(with_midpoints, k) == pytest.approx(chord_moment(square, k), rel=1e-14)
