"""The hemisphere cup's ci case: the default set-up beside the set-up it replaced, in one run.

Run: .venv/bin/python benchmarks/bench_cfd.py [--cores 2] [--repeat 1]

Two set-ups of the same ``ci`` mesh sizes run one after the other on the
same cores:

- ``before``: the whole tunnel (``symmetry off``), as the ``ci`` preset was
  before the mesh studies of docs/cfd-validation.md;
- ``default``: the ``ci`` preset as it is, the tunnel cut at the cup's two
  mirror planes (a quarter of it).

Prints, per set-up: cells, meshing seconds (blockMesh, feature extraction,
snappyHexMesh, checkMesh), solver seconds (with decomposition and
reconstruction), iterations, C_d with its uncertainty, the whole wall time,
and the share of it spent outside OpenFOAM's processes; then the ratios
default / before of cells, wall time and C_d.  Both are measured in the same
run, so the ratio holds even where the machine's speed does not.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

from cfd_cases.records import CaseStatus
from cfd_cases.results import case_result
from cfd_cases.runner import is_solver_step, run_case
from cfd_cases.spec import CfdCaseSpec, preset
from cfd_cases.writer import TUNNEL_MESH_STEPS, write_case
from drag_inducers.build import ShapeDesign, build_shape_set

#: The two set-ups: name and overrides of the ci preset.
SETUPS = {"before": {"symmetry": "off"}, "default": {}}


def run_setup(name: str, overrides: dict, built, cores: int, folder: Path) -> dict:
    record = built.record
    t0 = time.perf_counter()
    spec = CfdCaseSpec("hemisphere", record["frontal_area_m2"], record["reference_length_m"],
                       mesh=preset("ci", **overrides), preset_name="ci", n_procs=cores, design=record)
    case = write_case(spec, built.parts["di"], folder / name)
    outcome = run_case(case)
    result = case_result(case)
    wall = time.perf_counter() - t0
    status = CaseStatus.from_record(case)
    steps = status.step_seconds
    meshing = sum(steps.get(s, 0.0) for s, _ in TUNNEL_MESH_STEPS)
    solving = sum(seconds for s, seconds in steps.items() if s not in {m for m, _ in TUNNEL_MESH_STEPS})
    return {"name": name, "status": outcome.status, "cells": result["cells"], "mesh_s": meshing,
            "solve_s": solving, "iterations": result["iterations"], "cd": result.get("cd"),
            "cd_uncertainty": result.get("cd_uncertainty"), "wall_s": wall,
            "outside": (wall - status.openfoam_time_s) / wall, "solver_steps": [s for s in steps if is_solver_step(s)]}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cores", type=int, default=2)
    args = parser.parse_args()

    built = build_shape_set(ShapeDesign("hemisphere", perimeter_m=0.12))
    print(f"hemisphere cup, ci sizes, {args.cores} cores, D = {built.record['reference_length_m'] * 1e3:.1f} mm")
    print(f"{'set-up':>8} {'cells':>7} {'mesh s':>7} {'solve s':>8} {'iter':>5} {'C_d':>15} {'wall s':>7} "
          f"{'outside OpenFOAM':>17}")
    rows = {}
    with tempfile.TemporaryDirectory() as tmp:
        for name, overrides in SETUPS.items():
            row = run_setup(name, overrides, built, args.cores, Path(tmp))
            rows[name] = row
            # The preset's band is measured for the default set-up only.
            band = f" ± {row['cd_uncertainty']:.3f}" if name == "default" and row["cd_uncertainty"] else ""
            cd = f"{row['cd']:.4f}{band}" if row["cd"] is not None else str(row["status"])
            print(f"{name:>8} {row['cells']:>7} {row['mesh_s']:>7.1f} {row['solve_s']:>8.1f} {row['iterations']!s:>5} "
                  f"{cd:>15} {row['wall_s']:>7.1f} {100 * row['outside']:>16.2f}%", flush=True)
    before, now = rows["before"], rows["default"]
    print(f"default / before: cells {now['cells'] / before['cells']:.3f}, wall time "
          f"{now['wall_s'] / before['wall_s']:.3f}, C_d {now['cd'] / before['cd']:.4f}")


if __name__ == "__main__":
    main()
