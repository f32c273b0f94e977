"""Throughput of a batch of ci cases: locally, two ways, and through Slurm.

Run: .venv/bin/python benchmarks/bench_batch.py [--count 10] [--shape hemisphere] [--quick]

Writes ``--count`` copies of one catalogue shape's ci case for each of
each way of running them and times each batch from start to the last
case's end:

- ``aerotail cfd run --jobs 1 --np 2``: one case at a time, the solver on 2 cores;
- ``aerotail cfd run --jobs 2 --np 1``: two serial cases at a time (threads of
  one process; reported as crashed when it crashes, which it can: matplotlib's
  mathtext is not thread-safe, and two convergence plots drawn at once fail);
- two ``aerotail cfd run --jobs 1 --np 1`` processes side by side, each with
  half the cases: the same two-at-a-time without threads;
- ``aerotail cfd submit --slurm --ntasks-per-case 1 --max-parallel 2`` on a
  single-node Slurm cluster started for the run (tests/slurm_cluster.py, so
  Debian's slurm-wlm and munge must be installed), polled with the batch
  status until every case ended; the cluster's start is not timed.

Prints per way: cases done, wall seconds, cases per hour, and the mean and
spread of C_d (the serial ways must agree exactly; the 2-core solver's
decomposition changes C_d in the last digits).  ``--quick`` shrinks the mesh
and the run (20 iterations) to check the script in a minute or two.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from cfd_cases.results import case_result
from cfd_cases.slurm import batch_status
from cfd_cases.spec import CfdCaseSpec, preset
from cfd_cases.writer import write_case
from drag_inducers.build import ShapeDesign, build_shape_set

ROOT = Path(__file__).resolve().parents[1]
QUICK = {"max_iterations": 20, "cd_rule_start": 5, "cd_window": 5, "cd_tolerance": 1e-12,
         "surface_level": 2, "wake_level": 2}


def write_batch(folder: Path, count: int, shape: str, perimeter_m: float, overrides: dict) -> list[Path]:
    built = build_shape_set(ShapeDesign(shape, perimeter_m=perimeter_m))
    record = built.record
    cases = []
    for i in range(count):
        spec = CfdCaseSpec(f"{shape}-{i:02d}", record["frontal_area_m2"], record["reference_length_m"],
                           mesh=preset("ci", **overrides), preset_name="ci", n_procs=1, design=record)
        cases.append(write_case(spec, built.parts["di"], folder / spec.name))
    return cases


def figures(cases: list[Path]) -> tuple[int, list[float]]:
    results = [case_result(c) for c in cases]
    cds = [r["cd"] for r in results if r.get("cd") is not None]
    return sum(r["status"].finished for r in results), cds


def run_local(cases: list[Path], jobs: int, n_procs: int, processes: int = 1) -> tuple[float, str | None]:
    """Wall seconds of ``cfd run --jobs J --np N`` over the cases, split among
    ``processes`` such commands side by side; and the last error line of one
    that failed, or None."""
    t0 = time.perf_counter()
    running = [subprocess.Popen([sys.executable, "-m", "aerotail.cli", "cfd", "run", *map(str, cases[i::processes]),
                                 "--jobs", str(jobs), "--np", str(n_procs), "--json"],
                                stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
               for i in range(processes)]
    errors = [p.communicate()[1] for p in running]
    wall = time.perf_counter() - t0
    for process, err in zip(running, errors):
        if process.returncode != 0:
            lines = [line for line in err.strip().splitlines() if line.strip()]
            return wall, lines[-1] if lines else f"exit status {process.returncode}"
    return wall, None


def run_slurm(cases: list[Path], batch: Path, env: dict, max_parallel: int) -> float:
    t0 = time.perf_counter()
    done = subprocess.run([sys.executable, "-m", "aerotail.cli", "cfd", "submit", *map(str, cases), "--slurm",
                           "--ntasks-per-case", "1", "--max-parallel", str(max_parallel), "--batch-dir",
                           str(batch), "--json"], capture_output=True, text=True, env=env)
    if done.returncode != 0:
        raise SystemExit(f"cfd submit failed: {done.stderr.strip()}")
    while not batch_status(batch)["complete"]:
        time.sleep(1.0)
    return time.perf_counter() - t0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--count", type=int, default=10, help="Cases in each batch.")
    parser.add_argument("--shape", default="hemisphere", help="Catalogue shape of the bodies.")
    parser.add_argument("--perimeter", type=float, default=0.12, help="Perimeter of the shape, metres.")
    parser.add_argument("--quick", action="store_true", help="Coarse mesh, 20 iterations.")
    parser.add_argument("--no-slurm", action="store_true", help="Only the two local ways.")
    args = parser.parse_args()
    if args.count < 1:
        parser.error("--count must be at least 1")
    overrides = QUICK if args.quick else {}

    print(f"{args.count} {args.shape} cases, ci preset{' (quick)' if args.quick else ''}, "
          f"{os.cpu_count()} cores")
    print(f"{'way':<52} {'done':>5} {'wall s':>8} {'cases/h':>8} {'mean C_d':>10} {'C_d spread':>11}")
    rows = []
    with tempfile.TemporaryDirectory(prefix="bench-batch-") as tmp:
        tmp = Path(tmp)
        # (label, kind, jobs or max parallel, cores per case, local processes)
        ways = [("local: cfd run --jobs 1 --np 2", "local", 1, 2, 1),
                ("local: cfd run --jobs 2 --np 1", "local", 2, 1, 1),
                ("local: 2 x cfd run --jobs 1 --np 1 processes", "local", 1, 1, 2)]
        if not args.no_slurm:
            ways.append(("slurm: submit --ntasks-per-case 1 --max-parallel 2", "slurm", 2, 1, 0))
        cluster = None
        try:
            for label, kind, jobs, n_procs, processes in ways:
                folder = tmp / f"{kind}-j{jobs}-np{n_procs}-p{processes}"
                cases = write_batch(folder, args.count, args.shape, args.perimeter, overrides)
                if kind == "local":
                    wall, error = run_local(cases, jobs, n_procs, processes)
                    if error is not None:
                        print(f"{label:<52} crashed after {wall:.1f} s: {error[:120]}")
                        continue
                else:
                    sys.path.insert(0, str(ROOT / "tests"))
                    from slurm_cluster import SlurmCluster

                    t0 = time.perf_counter()
                    cluster = SlurmCluster().start()
                    print(f"(single-node Slurm cluster up in {time.perf_counter() - t0:.1f} s, not timed)")
                    # The status reads squeue of this cluster, in this process.
                    os.environ["SLURM_CONF"] = cluster.env["SLURM_CONF"]
                    wall = run_slurm(cases, folder, cluster.env, jobs)
                finished, cds = figures(cases)
                spread = (max(cds) - min(cds)) if cds else float("nan")
                mean = statistics.fmean(cds) if cds else float("nan")
                rows.append((label, cds))
                print(f"{label:<52} {finished:>5} {wall:>8.1f} {3600 * finished / wall:>8.1f} {mean:>10.6f} "
                      f"{spread:>11.2e}")
        finally:
            if cluster is not None:
                cluster.stop()
    serial = [cds for label, cds in rows if "--np 1" in label or "ntasks-per-case 1" in label]
    if len(serial) >= 2 and all(serial):
        worst = max(abs(a - b) / abs(b) for cds in serial[1:] for a, b in zip(serial[0], cds))
        print(f"serial ways against each other: largest relative C_d difference {worst:.2e}")


if __name__ == "__main__":
    main()
