"""Cups: the film's mould is the cavity on a base."""

import pytest

from di_geometry import RIG, SNAP_M, T, rig_film, rig_frame
from drag_inducers.cups import mould_solid
from drag_inducers.films import frame_cup
from geomtools.meshcheck import check_mesh, to_trimesh


@pytest.mark.parametrize("key", list(RIG))
def test_mould_is_the_cavity_on_a_base(key):
    cup = frame_cup(rig_frame(key), rig_film(key))
    mould = to_trimesh(mould_solid(cup))
    check_mesh(mould, "mould.stl")
    inner = to_trimesh(cup.inner)
    assert mould.volume > inner.volume
    # its top is the cavity's roof
    assert mould.bounds[1, 2] == pytest.approx(cup.depth_m - T, abs=SNAP_M)
