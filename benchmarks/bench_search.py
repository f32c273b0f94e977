"""Trials an hour of ``aerotail di search`` at each fidelity, and how well the model screen ranks the CFD.

Run: .venv/bin/python benchmarks/bench_search.py [--trials 30] [--cfd-trials 4] [--jobs 2] [--out DIR]
     .venv/bin/python benchmarks/bench_search.py --from SEARCH_DIR
     .venv/bin/python benchmarks/bench_search.py --screens SEARCH_DIR [--jobs 2]

Runs, each in a fresh folder and through the real command:

- ``model``: ``--fidelity model`` (the design's checks and the
  mass-averaged-velocity torque, no CFD), ``--trials`` trials;
- ``tiny``: tail cases of the suite's tiny mesh (base 1.2 cells per D,
  levels 2, 40 iterations), ``--cfd-trials`` trials;
- ``ci``: tail cases at the ``ci`` preset, ``--cfd-trials`` trials
  (``--skip-ci`` leaves it out: about 80 s a trial on one core);

all without the confirmation, on ``--jobs`` cores, and prints for each the
wall seconds, trials an hour and the seconds a trial took (median).  With
``--from DIR``, reads a finished search instead (a 40-trial ``ci`` search,
say): its trials an hour from the first trial's start to the last one's end
in the journal, and, over its complete trials, the Spearman rank correlation
of the model torque each trial also recorded with its CFD torque, the
measure by which the model screen (``--screen model``) is chosen or not.
With ``--screens DIR``, also runs the coarse screen's tail case
(``--screen coarse``) of every complete trial's design and prints both
screens' rank correlations with the search's CFD torque, whether a screen
keeping the upper half would keep the CFD's best, and the coarse case's
time against the trials'.
"""

from __future__ import annotations

import argparse
import csv
import json
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from scipy.stats import spearmanr

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
TINY = ["--set", "base_cells_per_length=1.2", "--set", "surface_level=2", "--set", "wake_level=2",
        "--set", "max_iterations=40", "--set", "cd_rule_start=20", "--set", "cd_window=10"]


def run_search(out: Path, trials: int, jobs: int, extra: list[str]) -> dict:
    command = [sys.executable, "-m", "aerotail.cli", "di", "search", "--out", str(out), "--trials", str(trials),
               "--jobs", str(jobs), "--seed", "1", "--no-confirm", "--json", *extra]
    t0 = time.monotonic()
    done = subprocess.run(command, capture_output=True, text=True, cwd=ROOT)
    wall = time.monotonic() - t0
    if done.returncode != 0:
        raise SystemExit(f"the search failed: {done.stderr.strip()[-500:]}")
    rows = list(csv.DictReader((out / "trials.csv").open()))
    seconds = [float(r["seconds"]) for r in rows if r["seconds"]]
    return {"trials": len(rows), "wall_s": wall, "per_hour": 3600.0 * len(rows) / wall,
            "median_trial_s": statistics.median(seconds) if seconds else None}


def from_folder(folder: Path) -> dict:
    rows = list(csv.DictReader((folder / "trials.csv").open()))
    starts, ends = [], []
    for line in (folder / "search.journal").read_text().splitlines():
        record = json.loads(line)
        if record.get("datetime_start"):
            starts.append(record["datetime_start"])
        if record.get("datetime_complete"):
            ends.append(record["datetime_complete"])
    from datetime import datetime
    span = (datetime.fromisoformat(max(ends)) - datetime.fromisoformat(min(starts))).total_seconds()
    complete = [r for r in rows if r["status"] == "complete" and r["torque_Nm"] and r["model_torque_Nm"]]
    cfd = np.array([float(r["torque_Nm"]) for r in complete])
    model = np.array([float(r["model_torque_Nm"]) for r in complete])
    rho, p = spearmanr(model, cfd) if len(complete) >= 3 else (float("nan"), float("nan"))
    kept = np.argsort(-model)[: max(1, len(model) // 2)]
    best = int(np.argmax(cfd)) if len(cfd) else None
    return {"trials": len(rows), "counted": sum(r["counted"] == "True" for r in rows), "span_s": span,
            "per_hour": 3600.0 * len(rows) / span if span > 0 else None,
            "median_trial_s": statistics.median(float(r["seconds"]) for r in rows if r["seconds"]),
            "complete": len(complete), "spearman_model_cfd": float(rho), "spearman_p": float(p),
            "best_kept_by_a_half_screen": bool(best is not None and best in set(kept.tolist()))}


def screens(folder: Path, jobs: int) -> None:
    """Both screens of a finished search's designs against its CFD (see the module notes)."""
    from design_search.di_search import DISearch, coarse_mesh, run_tail_case
    from drag_inducers.design_record import DesignRecord
    from geomtools.cores import side_by_side

    record = json.loads((folder / "search.json").read_text())
    signature = record["signature"]
    search = DISearch(preset=signature["preset"], omega_rad_per_s=signature["omega_rad_per_s"])
    rows = [r for r in csv.DictReader((folder / "trials.csv").open()) if r["status"] == "complete" and r["folder"]]
    mesh = coarse_mesh(search.mesh())

    def coarse(row):
        t0 = time.monotonic()
        design = DesignRecord.from_record(folder / row["folder"] / "design" / "design.json")
        torque = run_tail_case(search, design, folder / row["folder"] / "screen-check", mesh, f"screen-{row['trial']}")
        return torque, time.monotonic() - t0

    results = side_by_side(rows, coarse, jobs)
    kept = [(r, t) for r, (t, _) in zip(rows, results) if t is not None]
    cfd = np.array([float(r["torque_Nm"]) for r, _ in kept])
    best = int(np.argmax(cfd))
    for name, values in (("model", np.array([float(r["model_torque_Nm"]) for r, _ in kept])),
                         ("coarse", np.array([t for _, t in kept]))):
        rho, p = spearmanr(values, cfd)
        upper = set(np.argsort(-values)[: max(1, len(values) // 2)].tolist())
        print(f"{name:>6} screen: Spearman {rho:+.3f} (p {p:.2g}) over {len(kept)} designs; the upper half by it "
              f"{'keeps' if best in upper else 'drops'} the CFD's best (trial {kept[best][0]['trial']})")
    seconds = [s_ for _, s_ in results]
    trial_seconds = [float(r["seconds"]) for r in rows]
    print(f"coarse case: median {statistics.median(seconds):.1f} s against the trials' {statistics.median(trial_seconds):.1f} s "
          f"({len(rows) - len(kept)} failed)")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=30, help="trials of the model search")
    parser.add_argument("--cfd-trials", type=int, default=4, help="trials of each CFD search")
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--skip-ci", action="store_true")
    parser.add_argument("--out", type=Path, default=None, help="keep the searches here")
    parser.add_argument("--from", dest="source", type=Path, default=None, help="read a finished search")
    parser.add_argument("--screens", type=Path, default=None, help="measure both screens on a finished search")
    args = parser.parse_args()
    if args.screens is not None:
        screens(args.screens, args.jobs)
        return
    if args.source is not None:
        figures = from_folder(args.source)
        print(f"search {args.source}: {figures['trials']} trials ({figures['counted']} counted) in "
              f"{figures['span_s']:.0f} s: {figures['per_hour']:.1f} trials an hour, median trial "
              f"{figures['median_trial_s']:.1f} s")
        print(f"model screen: Spearman {figures['spearman_model_cfd']:+.3f} (p {figures['spearman_p']:.3g}) over "
              f"{figures['complete']} complete trials; a screen keeping the upper half by the model "
              f"{'keeps' if figures['best_kept_by_a_half_screen'] else 'drops'} the CFD's best")
        return
    root = args.out or Path(tempfile.mkdtemp(prefix="bench-search-"))
    runs = [("model", args.trials, ["--fidelity", "model"]), ("tiny", args.cfd_trials, TINY)]
    if not args.skip_ci:
        runs.append(("ci", args.cfd_trials, []))
    print(f"di search on {args.jobs} job(s), folders in {root}")
    for name, trials, extra in runs:
        figures = run_search(root / name, trials, args.jobs, extra)
        median = figures["median_trial_s"]
        print(f"{name:>6}: {figures['trials']:3d} trials in {figures['wall_s']:7.1f} s: "
              f"{figures['per_hour']:8.1f} trials an hour (median trial {median:.1f} s)")


if __name__ == "__main__":
    main()
