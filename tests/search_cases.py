"""Shared by the design-search tests: the tiniest tail case a search trial can run."""

#: The smallest tail case that still meshes, solves and reports a torque
#: (about 7 s a trial here): what the search's mechanics need, not a
#: converged torque.
TINY = ["--set", "base_cells_per_length=1.2", "--set", "surface_level=2", "--set", "wake_level=2",
        "--set", "max_iterations=40", "--set", "cd_rule_start=20", "--set", "cd_window=10"]


def tiny_settings() -> dict:
    """:data:`TINY` as the mesh overrides a :class:`design_search.di_search.DISearch` takes."""
    return {k: float(v) if "." in v else int(v) for k, v in (item.split("=") for item in TINY[1::2])}
