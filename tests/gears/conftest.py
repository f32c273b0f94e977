"""Gear pairs several test modules read, each built once per session (the published
pair itself is ``tests/conftest.py``'s ``published``)."""

import math

import pytest

from gears.body import BodySpec, Bore, BoreKind
from gears.pair import GearPairDesign, build_pair, write_pair

MM = 1e-3


@pytest.fixture(scope="session")
def short_pair():
    """A short non-circular pair: Gr = 1.96 - 0.306 theta over 3/4 turn, 8 pitches, 20 deg."""
    return build_pair(GearPairDesign(0.03, 8, math.radians(20.0), BodySpec(6e-3, Bore(BoreKind.HEX, 5.5e-3)),
                                     g0=1.96, slope_per_rad=0.306, turn_rad=0.75 * math.pi))


@pytest.fixture(scope="session")
def published_files(published, tmp_path_factory):
    """The published pair written once, pictures included: (folder, record)."""
    out = tmp_path_factory.mktemp("published_pair")
    return out, write_pair(published, out)
