"""A small closed mesh shared by the tests of STL export and of rendering."""

import trimesh

CUBE_M = 0.01


def cube() -> trimesh.Trimesh:
    return trimesh.creation.box((CUBE_M, CUBE_M, CUBE_M)).apply_translation((0.02, 0.0, CUBE_M / 2))
