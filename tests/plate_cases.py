"""A small plate case for tests that run the real OpenFOAM: a few seconds a run."""

import re
from pathlib import Path

from cfd_cases.spec import CfdCaseSpec, preset
from cfd_cases.writer import write_case
from drag_inducers.build import ShapeDesign, build_shape_set

#: A coarse plate whose rule is met at its first window: C_d moves by a few
#: percent per iteration at iteration 20, well inside a 100 % tolerance, and
#: its residuals, far from settled there, under a ceiling of 1.
EARLY = {"max_iterations": 300, "cd_rule_start": 20, "cd_window": 5, "cd_tolerance": 1.0, "residual_ceiling": 1.0,
         "surface_level": 2, "wake_level": 2}


def plate_case(out, n_procs: int, **settings):
    """Write the 8 cm plate's case on ``n_procs`` cores with the ``ci`` preset changed by ``settings``."""
    built = build_shape_set(ShapeDesign("plate", perimeter_m=0.08))
    record = built.record
    spec = CfdCaseSpec("plate", record["frontal_area_m2"], record["reference_length_m"],
                       mesh=preset("ci", **settings), n_procs=n_procs, design=record)
    return write_case(spec, built.parts["di"], out)


def time_folders(folder: Path) -> set[str]:
    """The written times of a case or processor folder, the initial 0 left out."""
    return {p.name for p in folder.iterdir() if p.is_dir() and re.fullmatch(r"\d+(\.\d+)?", p.name)} - {"0"}
