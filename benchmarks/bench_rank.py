"""Times ``aerotail rank`` on 100, 1,000 and 10,000 designs, with and without the chart.

Run: .venv/bin/python benchmarks/bench_rank.py [--sizes 100 1000 10000] [--repeats 1] [--phases]

For each size, writes a results CSV of that many designs (T frames of 2 to
5 ribs, rims drawn at random within what each rib count allows, both
connection styles, C_d from 1 to 2) and a CSV of measured torques for all of
them, then runs the real command in a fresh process, ``aerotail rank
RESULTS --omega 150rad/s --tail-radius 8cm --measured M --out DIR``, once
with the chart and once with ``--no-plot``, and prints the wall time of each
(the fastest of ``--repeats``).  The start-up of the command alone
(``aerotail --version``: Python and the imports of every subcommand) is
timed too, and the machine's load average printed, since both weigh on the
figures.  ``--phases`` adds, for the largest size, the time of each step in
one process: reading, ranking, the records, ranking.csv, ranking.json and
the chart.
"""

from __future__ import annotations

import argparse
import os
import random
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from cfd_cases.rank_cases import read_results
from drag_inducers.ranking.inputs import read_measured_csv
from drag_inducers.ranking.rows import OperatingPoint
from drag_inducers.ranking.rank import rank_designs
from drag_inducers.ranking.output import chart_record, plot_ranking, ranking_csv
from geomtools.records import record_text
from aerotail.cli.rank import RANK_SCHEMA

ROOT = Path(__file__).resolve().parents[1]

#: Operating point of the runs; 8 cm keeps every drawn DI off the rotation axis.
OMEGA = "150rad/s"
TAIL_RADIUS = "8cm"
FRAME_LENGTH_M = 0.12


def write_inputs(folder: Path, count: int, seed: int = 1) -> tuple[Path, Path]:
    """A results CSV of ``count`` designs and a CSV of their measured torques."""
    rng = random.Random(seed)
    results = ["design,cd,ribs,rim_m,frame_length_m,style"]
    measured = ["design,torque_Nm"]
    for i in range(count):
        ribs = rng.choice([2, 3, 4, 5])
        # Rims that leave a rib and keep neighbouring rim tips apart.
        rim_m = rng.uniform(0.002, 0.034) if ribs == 2 else rng.uniform(0.002, 0.005)
        style = rng.choice(["along-rib", "between-ribs"])
        results.append(f"d{i:05d},{rng.uniform(1.0, 2.0)!r},{ribs},{rim_m!r},{FRAME_LENGTH_M!r},{style}")
        measured.append(f"d{i:05d},{rng.uniform(0.005, 0.03)!r}")
    results_path = folder / f"results-{count}.csv"
    measured_path = folder / f"measured-{count}.csv"
    results_path.write_text("\n".join(results) + "\n")
    measured_path.write_text("\n".join(measured) + "\n")
    return results_path, measured_path


def run(args: list[str]) -> tuple[float, int, str]:
    """Wall seconds, exit status and last stderr line of ``aerotail ARGS``."""
    t0 = time.perf_counter()
    done = subprocess.run([sys.executable, "-m", "aerotail.cli", *args], cwd=ROOT, capture_output=True,
                          text=True)
    wall = time.perf_counter() - t0
    return wall, done.returncode, (done.stderr.strip().splitlines() or [""])[-1]


def phases(results: Path, measured: Path, folder: Path) -> None:
    """Time each step of one ranking in this process."""
    steps = []

    def timed(name, call):
        t0 = time.perf_counter()
        value = call()
        steps.append((name, time.perf_counter() - t0))
        return value

    rows = timed("read RESULTS", lambda: read_results(results))
    torques = timed("read --measured", lambda: read_measured_csv(measured, designs=[r.design for r in rows]))
    ranking = timed("rank (torques, ranks, comparisons)",
                    lambda: rank_designs(rows, OperatingPoint(150.0, 0.08), measured_torques_Nm=torques))
    record = timed("records", lambda: {"plot": chart_record(ranking), **ranking.to_record()})
    timed("ranking.csv text", lambda: ranking_csv(ranking, records=record["rows"]))
    timed("ranking.json text", lambda: record_text(RANK_SCHEMA, record, rows_per_line=True))
    timed("chart (matplotlib import and draw)", lambda: plot_ranking(ranking, folder / "phases.png"))
    print(f"\nsteps in one process, {len(rows):,} designs:")
    for name, seconds in steps:
        print(f"  {name:<36} {seconds:7.3f} s")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[100, 1000, 10000], help="designs per run")
    parser.add_argument("--repeats", type=int, default=1, help="runs of each case; the fastest is shown")
    parser.add_argument("--phases", action="store_true", help="time each step for the largest size")
    args = parser.parse_args()

    load = os.getloadavg() if hasattr(os, "getloadavg") else None
    print(f"{os.cpu_count()} cores; load average {' '.join(f'{v:.2f}' for v in load) if load else 'unknown'}")
    startup = min(run(["--version"])[0] for _ in range(args.repeats))
    print(f"start-up of the command alone (aerotail --version): {startup:.2f} s")
    print(f"\n{'designs':>8} {'chart s':>9} {'--no-plot s':>12}")
    with tempfile.TemporaryDirectory(prefix="bench-rank-") as tmp:
        folder = Path(tmp)
        for count in args.sizes:
            results, measured = write_inputs(folder, count)
            times = {}
            for label, extra in (("chart", []), ("no-plot", ["--no-plot"])):
                best = None
                for k in range(args.repeats):
                    out = folder / f"out-{count}-{label}-{k}"
                    wall, status, last = run(["rank", str(results), "--omega", OMEGA, "--tail-radius", TAIL_RADIUS,
                                              "--measured", str(measured), "--out", str(out), *extra])
                    if status != 0:
                        raise SystemExit(f"rank on {count} designs ({label}) exited {status}: {last}")
                    best = wall if best is None else min(best, wall)
                times[label] = best
            print(f"{count:>8,} {times['chart']:9.2f} {times['no-plot']:12.2f}", flush=True)
        if args.phases:
            phases(*write_inputs(folder, max(args.sizes)), folder)
    load = os.getloadavg() if hasattr(os, "getloadavg") else None
    if load:
        print(f"\nload average at the end: {' '.join(f'{v:.2f}' for v in load)}")


if __name__ == "__main__":
    main()
