"""batch_torques: every model's torque of many designs at once, as the one-design models give it."""

import pytest

from drag_inducers.ranking.batch_torques import batch_torques
from drag_inducers.ranking.rows import OperatingPoint, RankRow
from drag_inducers.ranking.torque import TorqueModel, tail_torques
from drag_inducers.rig import RIG_OMEGA_RAD_PER_S, RIG_TAIL_RADIUS_M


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

