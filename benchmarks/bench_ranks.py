"""When does a second MPI rank pay?  Solver seconds per iteration, 1 rank against 2, by cell count.

Run: .venv/bin/python benchmarks/bench_ranks.py [--sizes 2,3,4] [--iterations 80] [--shape hemisphere]

The shape's ``ci`` case (the default set-up) is written at several base
cell sizes (``base_cells_per_length``; every refinement level kept, so the
cell count grows about as the cube of it), meshed once, and its solver run
for ``--iterations`` iterations serial and then on two ranks
(``decomposePar`` and ``mpirun`` as the runner starts them).  The seconds
per iteration are read from the solver's own ``ExecutionTime`` lines (the
master rank's processor time: Open MPI's ranks poll while they wait, so on
an idle machine it follows the wall clock), from the tenth iteration on
(start-up excluded).  Printed per size: cells,
cells per rank, seconds per iteration on 1 and on 2 ranks, the speed-up
and the parallel efficiency (speed-up / 2).  Run it on an otherwise idle
machine: the two runs of one size follow each other, so their ratio holds
where the machine's speed does not.
"""

from __future__ import annotations

import argparse
import re
import shutil
import subprocess
import tempfile
from pathlib import Path

from cfd_cases.results import mesh_summary
from cfd_cases.runner import meshing_steps, mpi_command, openfoam_environment
from cfd_cases.records import read_case_record
from cfd_cases.case_files import solve_steps
from cfd_cases.spec import CfdCaseSpec, preset
from cfd_cases.writer import write_case
from drag_inducers.build import ShapeDesign, build_shape_set
from foamlib import FoamFile

#: Iterations before the timing starts (the solver's start-up).
SKIP = 10


def seconds_per_iteration(log: Path) -> float:
    """The mean solver time of an iteration past :data:`SKIP`, from ``ExecutionTime = t s``."""
    times = [float(t) for t in re.findall(r"^ExecutionTime = (\S+) s", log.read_text(), re.M)]
    if len(times) < SKIP + 2:
        raise SystemExit(f"{log}: only {len(times)} iterations timed")
    return (times[-1] - times[SKIP]) / (len(times) - 1 - SKIP)


def run(cmds, case: Path, env: dict, name: str) -> Path:
    log = case / f"log.{name}"
    with log.open("wb") as out:
        for cmd in cmds:
            subprocess.run(mpi_command(cmd), cwd=case, env=env, stdout=out, stderr=subprocess.STDOUT, check=True)
    return log


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", default="2,3,4", help="base cells per reference length, comma-separated")
    parser.add_argument("--iterations", type=int, default=80)
    parser.add_argument("--shape", default="hemisphere")
    parser.add_argument("--perimeter-m", type=float, default=0.12)
    args = parser.parse_args()
    built = build_shape_set(ShapeDesign(args.shape, perimeter_m=args.perimeter_m))
    record = built.record
    env = openfoam_environment(2)
    print(f"{args.shape}, ci set-up, {args.iterations} iterations per run")
    print(f"{'base/D':>7} {'cells':>8} {'cells/rank':>10} {'s/it 1':>8} {'s/it 2':>8} {'speed-up':>9} {'efficiency':>10}")
    with tempfile.TemporaryDirectory() as tmp:
        for size in (float(s) for s in args.sizes.split(",")):
            mesh = preset("ci", base_cells_per_length=size, max_iterations=args.iterations,
                          cd_rule_start=0, cd_window=3)
            spec = CfdCaseSpec(args.shape, record["frontal_area_m2"], record["reference_length_m"], mesh=mesh,
                               n_procs=2, design=record)
            case = write_case(spec, built.parts["di"], Path(tmp) / f"b{size:g}")
            case_record = read_case_record(case)
            for name, cmd in meshing_steps(case_record):
                run([cmd], case, env, name)
            cells = mesh_summary(case)["cells"]
            # Neither run may stop early: no C_d rule, no stop request.
            with FoamFile(case / "system" / "controlDict") as control:
                control["functions"] = {k: v for k, v in control["functions"].items()
                                        if k not in ("stopRequest",)}
            solver = mesh.solver
            serial = seconds_per_iteration(run([cmd for _, cmd in solve_steps(1, solver)], case, env, "serial"))
            for old in case.glob("processor*"):
                shutil.rmtree(old)
            for old in case.glob("[1-9]*"):
                shutil.rmtree(old)
            parallel_cmds = [cmd for step, cmd in solve_steps(2, solver) if step != "reconstructPar"]
            parallel = seconds_per_iteration(run(parallel_cmds, case, env, "parallel"))
            speed = serial / parallel
            print(f"{size:>7g} {cells:>8,} {cells // 2:>10,} {serial:>8.4f} {parallel:>8.4f} {speed:>9.2f} "
                  f"{speed / 2:>10.2f}", flush=True)


if __name__ == "__main__":
    main()
