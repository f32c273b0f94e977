"""batch_torques: every model's torque of many designs at once, as the one-design models give it."""

import random

import pytest

from drag_inducers.frame import FrameDesign
from drag_inducers.ranking.batch_torques import batch_torques
from drag_inducers.ranking.rank import rank_designs
from drag_inducers.ranking.rows import OperatingPoint, RankRow
from drag_inducers.ranking.torque import TorqueModel, tail_torques
from drag_inducers.rig import RIG_OMEGA_RAD_PER_S, RIG_TAIL_RADIUS_M
from geomtools.errors import InvalidDesign


RIG = OperatingPoint(RIG_OMEGA_RAD_PER_S, RIG_TAIL_RADIUS_M)


@pytest.mark.parametrize("model", list(TorqueModel))
def test_every_torque_model_is_linear_in_cd(rig, model):
    """What the propagation assumes: tau(k C_d) = k tau(C_d), for one design and for a batch."""
    for name in ("a.2", "c.1", "e.2"):
        frame, style, _ = rig[name]
        base = tail_torques(frame, style, cd=1.2, omega_rad_per_s=150.0, tail_radius_m=0.05)
        rows = [RankRow(name, frame, style, 1.2 * k, "test") for k in (1.0, 0.5, 1.7, 3.0)]
        batch = batch_torques(rows, RIG)
        for k, torques in zip((1.0, 0.5, 1.7, 3.0), batch):
            scaled = tail_torques(frame, style, cd=1.2 * k, omega_rad_per_s=150.0, tail_radius_m=0.05)
            assert getattr(scaled, model.torque_key) == pytest.approx(k * getattr(base, model.torque_key), rel=1e-12)
            assert torques.torque_Nm(model) == pytest.approx(k * batch[0].torque_Nm(model), rel=1e-12)


def test_the_torques_of_all_designs_at_once_are_the_one_design_models():
    rng = random.Random(5)
    rows = []
    while len(rows) < 300:
        ribs = rng.randint(2, 9)
        length = rng.uniform(0.05, 0.3)
        try:
            frame = FrameDesign(ribs, rng.uniform(0.002, length / ribs), length)
        except InvalidDesign:
            continue
        rows.append(RankRow(f"r{len(rows)}", frame, rng.choice([1, 2]), rng.uniform(0.5, 3.0), "csv"))
    point = OperatingPoint(150.0, 0.3, count=3, rho_kg_per_m3=1.1, pendulum_moment_Nm=0.5)
    for item in rank_designs(rows, point).designs:
        one = tail_torques(item.row.frame, item.row.style, cd=item.row.cd, omega_rad_per_s=150.0, tail_radius_m=0.3,
                           count=3, rho_kg_per_m3=1.1, pendulum_moment_Nm=0.5)
        for name in ("tau_point_Nm", "tau_distributed_Nm", "tau_amv_Nm", "lever_arm_m", "u_mass_avg_m_per_s",
                     "area_m2"):
            assert getattr(item.torques, name) == pytest.approx(getattr(one, name), rel=1e-12), name
        assert item.torques.radial_extent_m == pytest.approx(one.radial_extent_m, rel=1e-14)
        for model, angle in one.max_balance_angle_by_model_deg.items():
            assert item.torques.max_balance_angle_by_model_deg[model] == pytest.approx(angle, rel=1e-12)

