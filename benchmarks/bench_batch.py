"""Throughput of a batch of ci cases: locally, two ways, and through Slurm; or writing them.

Run: .venv/bin/python benchmarks/bench_batch.py [--count 10] [--shape hemisphere] [--quick]
     .venv/bin/python benchmarks/bench_batch.py --designs 100 [--jobs 2] [--before f42e4b5] [--keep DIR]

With ``--designs N``, times writing N T-frame designs (the ten rig designs,
each with ten frame lengths from 120 mm down by 2 % steps) to their STLs,
``design.json`` and ci cases with :func:`aerotail.batch.write_designs` on
``--jobs`` worker processes, against the goal of 15 s for 100; with
``--before REV``, the same designs written by the code of git revision REV
(its own calls, one design after another) in the same run, and the ratio.
Each side runs in a fresh interpreter; its imports are timed apart, and
its processor seconds (every worker's) are printed beside the wall time, as
a figure a loaded machine disturbs less.  ``--keep DIR`` keeps both trees
(``DIR/after``, ``DIR/before``) and says whether every file is the same,
byte for byte.  Without ``--designs``:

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
import filecmp
import json
import os
import resource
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
#: Seconds for 100 designs to STLs and ci cases (issue 23).
DESIGNS_GOAL_S = 15.0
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


def batch_designs(count: int) -> list:
    """``count`` named T-frame designs: the rig's ten, each at frame lengths of
    120 mm less 0, 2, 4 ... 18 %, taken in turn."""
    from drag_inducers.build import DIDesign
    from drag_inducers.frame import FrameDesign
    from drag_inducers.optimise import optimise_frames
    from drag_inducers.rig import PUBLISHED_LIMITS, rig_entries

    frames = {c.n_ribs: c.design() for c in optimise_frames(PUBLISHED_LIMITS).candidates if c.feasible}
    designs = []
    for step in range(-(-count // 10)):
        for entry in rig_entries():
            f = frames[entry.n_ribs]
            frame = FrameDesign(f.n_ribs, f.rim_m, f.frame_length_m * (1 - 0.02 * step), f.section_diameter_m)
            designs.append((f"{entry.name}-{step}", DIDesign(frame=frame, film=entry.film, style=entry.style)))
    return designs[:count]


def write_designs_here(count: int, out: Path, jobs: int, serial_calls: bool) -> dict:
    """Write the designs under ``out`` in this interpreter: with this tree's
    :func:`aerotail.batch.write_designs`, or (``serial_calls``, which any
    revision has) its three calls one design after another."""
    from cfd_cases.spec import CfdCaseSpec, preset
    from cfd_cases.writer import write_case
    from drag_inducers.build import build_di_set, write_di_set

    designs = batch_designs(count)
    t0, cpu0 = time.perf_counter(), cpu_seconds()
    errors = []
    if serial_calls:
        for name, design in designs:
            built = build_di_set(design)
            write_di_set(built, out / "designs" / name, preview=False)
            record = built.record
            spec = CfdCaseSpec(name, record["reference_area_m2"], record["reference_length_m"], mesh=preset("ci"),
                               preset_name="ci", n_procs=1, design=record)
            write_case(spec, built.parts["di"], out / "cases" / name, overwrite=True)
    else:
        from aerotail.batch import write_designs

        errors = [f"{row.name}: {row.error}" for row in write_designs(designs, out, jobs=jobs) if not row.written]
    return {"batch_s": time.perf_counter() - t0, "cpu_s": cpu_seconds() - cpu0, "designs": len(designs),
            "errors": errors}


def cpu_seconds() -> float:
    """Processor seconds (user and system) of this process and its ended children."""
    own, children = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime + children.ru_utime + children.ru_stime


def time_designs(code: Path, count: int, out: Path, jobs: int, serial_calls: bool) -> dict:
    """Run :func:`write_designs_here` in a fresh interpreter on the code in ``code``."""
    t0 = time.perf_counter()
    done = subprocess.run([sys.executable, str(Path(__file__).resolve()), "--designs", str(count), "--jobs",
                           str(jobs), "--into", str(out), *(["--serial-calls"] if serial_calls else [])],
                          env={**os.environ, "PYTHONPATH": str(code)}, cwd=code, capture_output=True, text=True)
    if done.returncode != 0:
        raise SystemExit(f"writing the designs with {code} failed:\n{done.stderr.strip()}")
    figures = json.loads(done.stdout.strip().splitlines()[-1])
    figures["process_s"] = time.perf_counter() - t0
    return figures


def same_trees(a: Path, b: Path) -> list[str]:
    """Relative paths that differ between two trees (in one only, or in content)."""
    differ = []

    def walk(cmp: filecmp.dircmp, prefix: str) -> None:
        differ.extend(prefix + name for name in cmp.left_only + cmp.right_only + cmp.funny_files)
        _, mismatch, errors = filecmp.cmpfiles(cmp.left, cmp.right, cmp.common_files, shallow=False)
        differ.extend(prefix + name for name in mismatch + errors)
        for name, sub in cmp.subdirs.items():
            walk(sub, f"{prefix}{name}/")

    walk(filecmp.dircmp(a, b), "")
    return sorted(differ)


def designs_benchmark(args) -> None:
    """The ``--designs`` way: print the time against the goal, and against ``--before``."""
    if args.into is not None:  # the child side
        figures = write_designs_here(args.designs, Path(args.into), args.jobs, args.serial_calls)
        print(json.dumps(figures))
        return
    print(f"{args.designs} T-frame designs to STLs, design.json and ci cases; {os.cpu_count()} cores, "
          f"--jobs {args.jobs}")
    keep = Path(args.keep) if args.keep else None
    with tempfile.TemporaryDirectory(prefix="bench-designs-") as tmp:
        tmp = Path(tmp)
        trees = keep if keep is not None else tmp
        rows = []
        if args.before:
            old = tmp / f"code-{args.before}"
            old.mkdir()
            archive = subprocess.run(["git", "-C", str(ROOT), "archive", args.before], capture_output=True,
                                     check=True).stdout
            subprocess.run(["tar", "-x", "-C", str(old)], input=archive, check=True)
            rows.append((f"before: {args.before}, one design after another", "before",
                         time_designs(old, args.designs, trees / "before", 1, True)))
        rows.append((f"after: aerotail.batch.write_designs, --jobs {args.jobs}", "after",
                     time_designs(ROOT, args.designs, trees / "after", args.jobs, False)))
        print(f"{'code':<52} {'batch s':>8} {'process s':>10} {'cpu s':>8} {'s/design':>9} {'goal 15 s/100':>14}")
        for label, _, f in rows:
            scaled = f["batch_s"] * 100 / f["designs"]
            print(f"{label:<52} {f['batch_s']:>8.2f} {f['process_s']:>10.2f} {f['cpu_s']:>8.2f} "
                  f"{f['batch_s'] / f['designs']:>9.3f} {'met' if scaled <= DESIGNS_GOAL_S else 'missed'} "
                  f"({scaled / DESIGNS_GOAL_S:.2f} x)")
            for error in f["errors"]:
                print(f"    {error}")
        load = os.getloadavg()[0]
        print(f"(batch s: wall time of the batch; process s: with the interpreter's start and imports; cpu s: "
              f"processor time of the batch, all workers; load average {load:.1f} at the end)")
        if len(rows) == 2:
            ratio = rows[1][2]["batch_s"] / rows[0][2]["batch_s"]
            print(f"after / before: {ratio:.3f} of the batch time ({1 / ratio:.2f} x as fast), "
                  f"{rows[1][2]['process_s'] / rows[0][2]['process_s']:.3f} of the process time, "
                  f"{rows[1][2]['cpu_s'] / rows[0][2]['cpu_s']:.3f} of the processor time")
            if keep is not None:
                differ = same_trees(keep / "before", keep / "after")
                print(f"trees in {keep}: " + ("every file the same, byte for byte" if not differ else
                      f"{len(differ)} file(s) differ: {', '.join(differ[:10])}"))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--count", type=int, default=10, help="Cases in each batch.")
    parser.add_argument("--shape", default="hemisphere", help="Catalogue shape of the bodies.")
    parser.add_argument("--perimeter", type=float, default=0.12, help="Perimeter of the shape, metres.")
    parser.add_argument("--quick", action="store_true", help="Coarse mesh, 20 iterations.")
    parser.add_argument("--no-slurm", action="store_true", help="Only the two local ways.")
    parser.add_argument("--designs", type=int, default=None,
                        help="Time writing this many designs to STLs and ci cases instead (no CFD run).")
    parser.add_argument("--jobs", type=int, default=2, help="Worker processes of --designs.")
    parser.add_argument("--before", default=None, help="With --designs: also time this git revision's code.")
    parser.add_argument("--keep", default=None, help="With --designs: keep the trees here and compare them.")
    parser.add_argument("--into", default=None, help=argparse.SUPPRESS)
    parser.add_argument("--serial-calls", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.designs is not None:
        if args.designs < 1 or args.jobs < 1:
            parser.error("--designs and --jobs must be at least 1")
        designs_benchmark(args)
        return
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
