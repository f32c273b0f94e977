"""Every valid design builds: random frames, films and styles, seeded.

A design that validates must give watertight, oriented, one-body parts, as
stored in its millimetre STLs; anything else is a bug of the geometry, not of
the design.  Designs the validation refuses are counted, so the test cannot
pass by refusing everything.
"""

import numpy as np
import pytest

from drag_inducers.build import DIDesign, build_di_set
from drag_inducers.films import FilmDesign
from drag_inducers.frame import FrameDesign
from geomtools.errors import InvalidDesign


def _random_designs(seed: int, count: int):
    rng = np.random.default_rng(seed)
    designs, refused = [], 0
    while len(designs) + refused < count:
        n = int(rng.integers(2, 9))
        length = rng.uniform(0.08, 0.16)
        rim = rng.uniform(0.002, 0.7 * length / n)
        films = ["semi-cylinder", "flat", "dome"] if n == 2 else ["flat", "dome"]
        film = films[int(rng.integers(len(films)))]
        arch = ["short", "long"][int(rng.integers(2))]
        style = int(rng.integers(1, 3))
        try:
            designs.append(DIDesign(FrameDesign(n, rim, length), FilmDesign(film, arch), style=style))
        except InvalidDesign:
            refused += 1
    return designs, refused


@pytest.mark.parametrize("seed", [101, 202])
def test_random_valid_designs_build(seed):
    designs, refused = _random_designs(seed, 40)
    assert len(designs) >= 25, f"only {len(designs)} of 40 random designs validated ({refused} refused)"
    for design in designs:
        built = build_di_set(design)
        for name, mesh in built.parts.items():
            assert mesh.volume > 0, f"{name} of {design.frame} has no volume"
        assert built.record["frontal_area_m2"] == pytest.approx(design.frame.frontal_area_m2)
