"""Fixtures shared by the test folders.

Helpers called as plain functions stay in their own modules (``cli_helpers``,
``plate_cases``, ``print_cases`` ...); only fixtures live here.  A module may
still define a fixture of the same name for its own use (``published`` in
``tests/gears/test_pitch.py`` is a pitch pair): the nearer one wins.
"""

import json
import math
from pathlib import Path

import pytest

#: Each test file's seconds in a whole run (``scripts/test_durations.py`` writes it).
DURATIONS = Path(__file__).with_name("durations.json")


def pytest_collection_modifyitems(session, config, items):
    """Order the test files longest first, each file's tests in their own order.

    Run alone, the suite starts its longest files first; under ``-n`` with
    ``--dist loadfile --no-loadscope-reorder`` (pyproject.toml), xdist hands
    the files out in this order.  A file the durations do not know yet goes
    first: it may be long.
    """
    try:
        seconds = json.loads(DURATIONS.read_text())
    except (OSError, ValueError):
        return
    root = Path(str(config.rootpath))
    first = float("inf")

    def weight(item):
        try:
            path = Path(str(item.path)).relative_to(root).as_posix()
        except ValueError:
            return first
        return seconds.get(path, first)

    order = {id(item): index for index, item in enumerate(items)}
    items.sort(key=lambda item: (-weight(item), str(item.path), order[id(item)]))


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
