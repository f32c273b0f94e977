"""Early stops of a 2-rank solver while both cores are busy: the runner's
file request against the old signal, counted.

For each mechanism, ``--stops`` runs of the 8 cm plate's simpleFoam on 2
ranks (meshed and decomposed once), each asked to stop at a random
iteration (2 to 20) and a random moment inside it, while two CPU-bound
processes keep both cores busy.  A run that goes silent for ``--bound``
seconds is counted as hung and ended.

- ``request``: the ``stopRequest`` function object's file (what the runner does);
- ``signal``: ``OptimisationSwitches/stopAtWriteNowSignal 10`` and SIGUSR1 to
  ``mpirun``'s process group, which forwards it to each rank (what it did before).

Prints per mechanism: stops, hung, ranks that disagree on the last time,
and the slowest and median seconds from the request to the solver's end.

    python benchmarks/stop_stress.py --stops 40 --out /tmp/stop-stress
"""

from __future__ import annotations

import argparse
import os
import random
import re
import shutil
import signal
import statistics
import sys
import tempfile
import time
from pathlib import Path

from foamlib import FoamFile

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

from cfd_cases.records import read_case_record  # noqa: E402
from cfd_cases.runner import mpi_command, openfoam_environment, request_stop, steps_of  # noqa: E402
from cfd_cases.writer import STOP_REQUEST  # noqa: E402
from geomtools.processes import StallBound, Supervised  # noqa: E402
from plate_cases import EARLY, plate_case, time_folders  # noqa: E402


def _wait_for(log: Path, pattern: str, proc: Supervised, timeout_s: float) -> bool:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline and proc.process.poll() is None:
        if log.is_file() and re.search(pattern, log.read_text(errors="replace"), re.M):
            return True
        time.sleep(0.02)
    return False


def run(mechanism: str, stops: int, bound_s: float, out: Path, seed: int) -> dict:
    case = plate_case(out / mechanism, 2, **{**EARLY, "cd_rule_start": 280})
    if mechanism == "signal":
        with FoamFile(case / "system" / "controlDict") as control:
            del control["functions"][STOP_REQUEST]
            control["OptimisationSwitches"] = {"stopAtWriteNowSignal": int(signal.SIGUSR1)}
    env = openfoam_environment(2)
    steps = steps_of(read_case_record(case), 2)
    names = [name for name, _ in steps]
    solver = steps[names.index("simpleFoam")][1]
    for name, cmd in steps[:names.index("simpleFoam")]:
        Supervised(mpi_command(cmd), case / f"log.{name}", cwd=case, env=env).wait(0.1)
    rng = random.Random(seed)
    figures = {"stops": 0, "hung": 0, "disagree": 0, "seconds": []}
    load = [Supervised([sys.executable, "-c", "while True: pass"], out / f"burn-{mechanism}-{i}.log",
                       bound=StallBound(floor_s=86400)) for i in range(2)]
    try:
        for index in range(stops):
            for rank in ("processor0", "processor1"):
                for folder in time_folders(case / rank):
                    shutil.rmtree(case / rank / folder)
            log = case / f"log.run{index}"
            proc = Supervised(mpi_command(solver), log, cwd=case, env=env, bound=StallBound(floor_s=bound_s,
                                                                                          pace_factor=1))
            at = rng.randint(2, 20)
            if not _wait_for(log, rf"^Time = {at}$", proc, 300):
                proc.end()
                continue
            time.sleep(rng.uniform(0.0, 0.1))
            t0 = time.monotonic()
            if mechanism == "signal":
                os.killpg(proc.pid, signal.SIGUSR1)
            else:
                request_stop(case)
            proc.wait(0.05)
            figures["stops"] += 1
            if proc.hung_after_s is not None:
                figures["hung"] += 1
                print(f"{mechanism} run {index}: hung after the stop at iteration {at} (log {log})", flush=True)
                continue
            figures["seconds"].append(time.monotonic() - t0)
            last = [time_folders(case / rank) for rank in ("processor0", "processor1")]
            if last[0] != last[1] or len(last[0]) != 1:
                figures["disagree"] += 1
                print(f"{mechanism} run {index}: ranks wrote {last}", flush=True)
    finally:
        for burner in load:
            burner.end()
    return figures


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--stops", type=int, default=40)
    parser.add_argument("--bound", type=float, default=30.0, help="seconds of silence that count as hung")
    parser.add_argument("--what", nargs="+", default=["request", "signal"], choices=["request", "signal"])
    parser.add_argument("--out", type=Path, default=None)
    parser.add_argument("--seed", type=int, default=21)
    args = parser.parse_args(argv)
    out = args.out or Path(tempfile.mkdtemp(prefix="stop-stress-"))
    out.mkdir(parents=True, exist_ok=True)
    for mechanism in args.what:
        t0 = time.monotonic()
        f = run(mechanism, args.stops, args.bound, out, args.seed)
        s = f["seconds"]
        slowest = f"{max(s):.2f}" if s else "-"
        median = f"{statistics.median(s):.2f}" if s else "-"
        print(f"{mechanism:8s} stops {f['stops']:3d}  hung {f['hung']:3d}  ranks disagree {f['disagree']:3d}  "
              f"request->end slowest {slowest} s, median {median} s  ({time.monotonic() - t0:.0f} s)", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
