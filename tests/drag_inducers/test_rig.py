"""The published rig's ten designs: names, films and styles, on the optimal frame of each rib count."""

import pytest

from drag_inducers.layout import ConnectionStyle
from drag_inducers.optimise import FrameLimits, optimise_frames
from drag_inducers.rig import PUBLISHED_LIMITS, RIG_FAMILIES, RIG_TORQUE_NM, rig_designs, rig_entries


def test_the_ten_rig_designs_are_named_and_built_as_published():
    entries = rig_entries()
    assert [e.name for e in entries] == list(RIG_TORQUE_NM)
    optimisation = optimise_frames(PUBLISHED_LIMITS)
    best = {c.n_ribs: c for c in optimisation.candidates}
    for entry, item in zip(entries, rig_designs(optimisation), strict=True):
        n_ribs, film, arch = RIG_FAMILIES[entry.name[0]]
        assert item.name == entry.name and entry.n_ribs == n_ribs
        assert item.design.style is entry.style is ConnectionStyle(int(entry.name[-1]))
        assert (item.design.film.kind, item.design.film.arch) == (film, arch)
        assert item.design.frame.n_ribs == n_ribs
        assert item.design.frame.rim_m == pytest.approx(best[n_ribs].rim_m, rel=1e-12)


def test_a_rib_count_without_a_feasible_frame_is_named():
    only_two = optimise_frames(FrameLimits(frame_length_m=0.12, max_ribs=2))
    with pytest.raises(ValueError, match="design c.1 needs a feasible frame with n = 3"):
        rig_designs(only_two)
