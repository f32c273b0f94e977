"""Shared fixtures of the drag-inducer tests: the rig designs at their effective C_d."""

import pytest

from drag_inducers.optimise import optimise_frames
from drag_inducers.ranking.rows import RankRow
from drag_inducers.ranking.torque import effective_cd
from drag_inducers.rig import PUBLISHED_LIMITS, RIG_OMEGA_RAD_PER_S, RIG_TAIL_RADIUS_M, RIG_TORQUE_NM, rig_designs


@pytest.fixture(scope="module")
def rig():
    """Rig design name -> (frame, style, C_dE)."""
    out = {}
    for item in rig_designs(optimise_frames(PUBLISHED_LIMITS)):
        frame = item.design.frame
        cd_e = effective_cd(RIG_TORQUE_NM[item.name], frame.frontal_area_m2, RIG_OMEGA_RAD_PER_S,
                            RIG_TAIL_RADIUS_M)
        out[item.name] = (frame, item.design.style, cd_e)
    return out


@pytest.fixture(scope="module")
def rig_rows(rig):
    return [RankRow(name, frame, style, cd, "effective C_d of the rig") for name, (frame, style, cd) in rig.items()]

