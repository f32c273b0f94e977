"""Times the hemisphere cup's ci case on 1 and 2 cores.

Run: .venv/bin/python benchmarks/bench_cfd.py [--preset ci] [--cores 1 2]

Prints, per core count: cells, meshing seconds (blockMesh, feature
extraction, snappyHexMesh, checkMesh), solver seconds (with decomposition
and reconstruction), iterations, C_d, the whole wall time of the run, and the
share of it spent outside OpenFOAM's processes (aerotail's own work: writing
the case, watching the solver, reading forces, the convergence plot).
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

from cfd_cases.records import CaseStatus
from cfd_cases.results import case_result
from cfd_cases.runner import run_case
from cfd_cases.spec import CfdCaseSpec, preset
from cfd_cases.writer import write_case
from drag_inducers.build import ShapeDesign, build_shape_set

MESH_STEPS = ("blockMesh", "surfaceFeatureExtract", "snappyHexMesh", "checkMesh")
SOLVE_STEPS = ("decomposePar", "simpleFoam", "reconstructPar")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--preset", default="ci")
    parser.add_argument("--cores", type=int, nargs="+", default=[1, 2])
    args = parser.parse_args()

    built = build_shape_set(ShapeDesign("hemisphere", perimeter_m=0.12))
    record = built.record
    print(f"hemisphere cup, {args.preset} preset, D = {record['reference_length_m'] * 1e3:.1f} mm")
    print(f"{'cores':>5} {'cells':>8} {'mesh s':>7} {'solve s':>8} {'iter':>5} {'C_d':>7} "
          f"{'wall s':>7} {'outside OpenFOAM':>17}")
    with tempfile.TemporaryDirectory() as tmp:
        for cores in args.cores:
            t0 = time.perf_counter()
            spec = CfdCaseSpec("hemisphere", record["frontal_area_m2"], record["reference_length_m"],
                               mesh=preset(args.preset), preset_name=args.preset, n_procs=cores, design=record)
            case = write_case(spec, built.parts["di"], Path(tmp) / f"np{cores}")
            outcome = run_case(case)
            result = case_result(case)
            wall = time.perf_counter() - t0
            status = CaseStatus.from_record(case)
            inside = status.openfoam_time_s
            steps = status.step_seconds
            mesh = sum(steps.get(s, 0.0) for s in MESH_STEPS)
            solve = sum(steps.get(s, 0.0) for s in SOLVE_STEPS)
            cd = f"{result['cd']:.4f}" if result.get("cd") is not None else outcome.status
            print(f"{cores:>5} {result['cells']:>8} {mesh:>7.1f} {solve:>8.1f} {result['iterations']!s:>5} "
                  f"{cd:>7} {wall:>7.1f} {100 * (wall - inside) / wall:>16.2f}%")


if __name__ == "__main__":
    main()
