"""Fixtures shared by the test folders.

Helpers called as plain functions stay in their own modules (``cli_helpers``,
``plate_cases``, ``print_cases`` ...); only fixtures live here.  A module may
still define a fixture of the same name for its own use (``published`` in
``tests/gears/test_pitch.py`` is a pitch pair): the nearer one wins.
"""

import math

import pytest


@pytest.fixture(scope="session")
def published():
    """The published gear pair, built once: Gr = 1.96 - 0.306 theta, A = 3 cm, 20 pitches,
    14.5 deg, 6 mm thick, hex:5.5mm nut bore (the default clearance, hub and chamfer)."""
    # Deferred: the gear kernel is loaded only by the tests that ask for the pair.
    from gears.body import BodySpec, Bore, BoreKind
    from gears.pair import GearPairDesign, build_pair

    return build_pair(GearPairDesign(centre_distance_m=0.03, teeth=20,
                                     pressure_angle_rad=math.radians(14.5),
                                     body=BodySpec(6e-3, Bore(BoreKind.HEX, 5.5e-3)),
                                     g0=1.96, slope_per_rad=0.306))
