"""A mesh study's levels: the case and its coarser copies."""

import json

import pytest

from geomtools.errors import InvalidDesign


def test_mesh_study_levels_coarsen_every_cell_by_the_ratio(hemisphere_case):
    from cfd_cases.mesh_study import level_cases

    case, record = hemisphere_case
    folders = level_cases(case, levels=3, ratio=1.5)
    assert folders[0] == case and len(folders) == 3
    assert all((f / "case.foam").is_file() for f in folders)  # each level opens in ParaView
    sizes = [json.loads((f / "case.json").read_text())["inputs"]["cell_sizes"] for f in folders]
    for finer, coarser in zip(sizes, sizes[1:]):
        for key in ("base_cell_m", "surface_cell_m", "wake_cell_m"):
            assert coarser[key] / finer[key] == pytest.approx(1.5)
    with pytest.raises(InvalidDesign):
        level_cases(case, levels=2)
