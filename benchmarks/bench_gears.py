"""Times the published gear pair before and after a change, in one run, and checks they agree.

Run: .venv/bin/python benchmarks/bench_gears.py [--before 62d2770] [--repeat 1] [--published-only]
     .venv/bin/python benchmarks/bench_gears.py --search [--search-trials 60] [--search-jobs 2] [--seed 0]

The published pair: Gr = 1.96 - 0.306 theta, centre distance 3 cm, 20 teeth,
14.5 deg, 6 mm thick, hex bore for a 5.5 mm nut.  Each stage is timed (wall
clock, median over ``--repeat`` runs): the pitch curves, cutting both gears
with their tooth checks, the mesh check, both 3D bodies and both STL files;
the total is the last four (pictures are not timed).  The same is done for
the elliptical pair (e = 0.3, 5 cm, 21 teeth, 20 deg) and a 20-tooth spur
gear (module 2 mm, 20 deg), unless ``--published-only``.

"before" is the code of a git commit: ``gears/`` and ``geomtools/`` as they
were there (``git archive``) are unpacked into a temporary folder and the
same stages run in a fresh process with that folder first on the path;
"after" runs the working tree the same way.  Runs alternate (before, after,
before, ...), so a change in the machine's load weighs on both.  The two
results are compared: the verdict, the working range, the worst overlap
(both below the interference tolerance, or within 5 %), the backlash and
the play of every sample on either flank (within the mesh check's angle
resolution, ``1e-4`` module of arc, per flank), the pressure-angle range
(0.1 deg), the teeth and the module.

``--search`` times ``aerotail gears search`` on the published requirements
instead (100 g, 1 m, 0.2 m stroke, ideal actuator of 10 g, PLA, centre
distance at most 3 cm, face width at most 8 mm, minimum safety factor 2),
in this process through the same calls the command makes: the candidates
finished a minute, and the time from the start to the first feasible pair
whose as-cut jump is at least :data:`GOAL_JUMP_M` and within
:data:`GOAL_REL` of its own designed jump (the goal of the search's issue).
The best pair is then written as the command writes ``best/`` and its
stroke simulated from that folder, as ``gears simulate --pair`` reads it.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

#: The mesh check's angle resolution as arc at the pitch point, over the
#: module (``MeshTolerances.angle_resolution_rel`` of both versions).
RESOLUTION_REL = 1e-4
#: Pressure angles agree when within this, deg: the flank normal is fitted
#: at the contact, whose point moves by a fraction of a micrometre.
PRESSURE_DEG = 0.1
#: Worst overlaps above the tolerance agree when within this share.
OVERLAP_REL = 0.05

PAIRS = ("published", "elliptical")
#: The search's goal: an as-cut jump of at least this, m, ...
GOAL_JUMP_M = 0.79
#: ... within this share of the pair's own designed jump.
GOAL_REL = 0.01
STAGES = ("pitch curves", "cut teeth + tooth checks", "mesh check", "bodies (3D)", "STL files")
TIMED = STAGES[1:]


# -- the worker: one version's stages in this process --------------------------------

def _designs():
    from gears.body import BodySpec, Bore, BoreKind
    from gears.pair import GearPairDesign

    body = BodySpec(6e-3, Bore(BoreKind.HEX, 5.5e-3))
    return {
        "published": GearPairDesign(0.03, 20, math.radians(14.5), body, g0=1.96, slope_per_rad=0.306),
        "elliptical": GearPairDesign(0.05, 21, math.radians(20.0), body, eccentricity=0.3),
    }


def _run_pair(design) -> dict:
    from gears.pair import build_pair
    from geomtools.export import write_stl
    from geomtools.meshcheck import to_trimesh

    marks = []

    def progress(stage, total):
        if stage is not None:
            marks.append(time.perf_counter())

    start = time.perf_counter()
    built = build_pair(design, progress)
    end = time.perf_counter()
    seconds = {"pitch curves": marks[0] - start, "cut teeth + tooth checks": marks[1] - marks[0],
               "mesh check": end - marks[1]}
    clock = time.perf_counter()
    bodies = built.bodies()
    seconds["bodies (3D)"] = time.perf_counter() - clock
    with tempfile.TemporaryDirectory() as tmp:
        clock = time.perf_counter()
        for name, solid in zip(("driving", "driven"), bodies):
            write_stl(to_trimesh(solid), Path(tmp) / f"{name}.stl", unit="mm")
        seconds["STL files"] = time.perf_counter() - clock
    mesh = built.check_record()["mesh"]
    keys = ("verdict", "working_range_rad", "max_interference_m2", "interference_tolerance_m2",
            "backlash_min_m", "backlash_max_m", "drive_play_min_rad", "drive_play_max_rad",
            "pressure_angle_min_rad", "pressure_angle_max_rad", "teeth_in_contact_min",
            "teeth_in_contact_max", "sampled_angles")
    return {
        "seconds": seconds,
        "mesh": {key: mesh[key] for key in keys},
        "module_m": built.cutter.module_m,
        "teeth": [len(built.driving_teeth), len(built.driven_teeth)],
        "triangles": sum(solid.num_tri() for solid in bodies),
        "r2_m": list(built.mesh.r2_m),
        "drive_play_rad": [s.drive_play_rad for s in built.mesh.samples],
        "coast_play_rad": [s.coast_play_rad for s in built.mesh.samples],
    }


def worker(out: Path, published_only: bool) -> None:
    import gears

    from gears.rack import RackCutter
    from gears.spur import spur_gear

    result = {"code": str(Path(gears.__file__).resolve().parent)}
    for name, design in _designs().items():
        if published_only and name != "published":
            continue
        result[name] = _run_pair(design)
    if not published_only:
        clock = time.perf_counter()
        spur_gear(20, RackCutter(2e-3, math.radians(20.0)))
        result["spur"] = time.perf_counter() - clock
    out.write_text(json.dumps(result))


# -- the driver ----------------------------------------------------------------------

def _unpack(commit: str, folder: Path) -> None:
    archive = subprocess.run(["git", "-C", str(ROOT), "archive", commit, "gears", "geomtools"],
                             check=True, capture_output=True).stdout
    subprocess.run(["tar", "-x", "-C", str(folder)], input=archive, check=True)


def _run(code_root: Path, published_only: bool, scratch: Path) -> dict:
    out = scratch / "result.json"
    command = [sys.executable, str(Path(__file__).resolve()), "--worker", str(out)]
    if published_only:
        command.append("--published-only")
    env = dict(os.environ, PYTHONPATH=str(code_root))
    subprocess.run(command, check=True, env=env, cwd=scratch)
    result = json.loads(out.read_text())
    if Path(result["code"]) != (code_root / "gears").resolve():
        raise RuntimeError(f"the run used {result['code']}, not {code_root / 'gears'}")
    return result


def _median(runs: list[dict], pair: str, stage: str) -> float:
    return statistics.median(run[pair]["seconds"][stage] for run in runs)


def _agreement(before: dict, after: dict) -> list[tuple[str, bool, str]]:
    """``(what, agrees, detail)`` for every compared quantity of one pair."""
    b, a = before["mesh"], after["mesh"]
    m = after["module_m"]
    res = RESOLUTION_REL * m
    rows = [("verdict", b["verdict"] == a["verdict"], f"{b['verdict']} / {a['verdict']}")]
    wb, wa = b["working_range_rad"], a["working_range_rad"]
    same = (wb is None and wa is None) or (wb is not None and wa is not None
                                           and all(abs(x - y) <= 1e-12 for x, y in zip(wb, wa)))
    rows.append(("working range", same, "none" if wb is None or wa is None else
                 f"{wb[0]:.6f} to {wb[1]:.6f} / {wa[0]:.6f} to {wa[1]:.6f} rad"))
    tol = a["interference_tolerance_m2"]
    ib, ia = b["max_interference_m2"], a["max_interference_m2"]
    rows.append(("worst overlap", (ib <= tol and ia <= tol) or abs(ib - ia) <= OVERLAP_REL * max(ib, ia),
                 f"{ib:.4g} / {ia:.4g} m^2 (tolerance {tol:.3g} m^2)"))
    for key, what in (("backlash_min_m", "smallest backlash"), ("backlash_max_m", "largest backlash")):
        vb, va = b[key], a[key]
        # The sum of two plays, each within the resolution.
        ok = (vb is None) == (va is None) and (vb is None or abs(vb - va) <= 2.0 * res)
        detail = "none" if vb is None or va is None else \
            f"{vb * 1e3:.6f} / {va * 1e3:.6f} mm ({abs(vb - va) / res:.2f} resolution)"
        rows.append((what, ok, detail))
    worst, missing = 0.0, 0
    for key in ("drive_play_rad", "coast_play_rad"):
        for pb, pa, r in zip(before[key], after[key], after["r2_m"]):
            if (pb is None) != (pa is None):
                missing += 1
            elif pb is not None:
                worst = max(worst, abs(pb - pa) * r / res)
    rows.append(("play of every sample, both flanks", missing == 0 and worst <= 1.0 and
                 len(before["drive_play_rad"]) == len(after["drive_play_rad"]),
                 f"largest difference {worst:.2f} resolution, {missing} contacts found by one only"))
    for key, what in (("pressure_angle_min_rad", "smallest pressure angle"),
                      ("pressure_angle_max_rad", "largest pressure angle")):
        vb, va = b[key], a[key]
        ok = (vb is None) == (va is None) and (vb is None or abs(math.degrees(vb - va)) <= PRESSURE_DEG)
        detail = "none" if vb is None or va is None else \
            f"{math.degrees(vb):.4f} / {math.degrees(va):.4f} deg"
        rows.append((what, ok, detail))
    rows.append(("teeth, module", before["teeth"] == after["teeth"]
                 and abs(before["module_m"] - after["module_m"]) <= 1e-12 * m,
                 f"{before['teeth']} at {before['module_m'] * 1e3:.4f} mm / "
                 f"{after['teeth']} at {after['module_m'] * 1e3:.4f} mm"))
    rows.append(("teeth in contact (min, max)", True,
                 f"{b['teeth_in_contact_min']}, {b['teeth_in_contact_max']} / "
                 f"{a['teeth_in_contact_min']}, {a['teeth_in_contact_max']}"))
    return rows


# -- the search ----------------------------------------------------------------------

def search_bench(trials: int, jobs: int, seed: int) -> None:
    """Time the gear search on the published requirements (module notes)."""
    import threading

    from design_search.gear_outputs import best_trial, write_best, write_tables
    from design_search.gear_search import GearSearch, Verdict, open_gear_search, run_search
    from design_search.gear_space import GearSpace
    from gears.as_cut import read_cut_pair, simulate_pair
    from gears.body import Bore, BoreKind
    from gears.requirements import JumpRequirements

    requirements = JumpRequirements(0.1, 1.0, 0.2)
    space = GearSpace(max_centre_distance_m=0.03, thickness_max_m=8e-3,
                      bore=Bore(BoreKind.HEX, 5.5e-3, clearance_m=0.2e-3))
    search = GearSearch(space=space, requirements=requirements, actuator_mass_kg=0.01, seed=seed)
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(f"gear search: {trials} trials, {jobs} at once, seed {seed}, load average {load:.2f}")
    finished: list[tuple[float, int, dict]] = []
    lock = threading.Lock()
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "search"
        found = open_gear_search(search, out)
        start = time.perf_counter()
        cpu = time.process_time()

        def done(trial) -> None:
            with lock:
                finished.append((time.perf_counter() - start, trial.number, dict(trial.user_attrs)))
                write_tables(search, found, trials, out)

        run_search(search, found, trials, jobs=jobs, on_done=done)
        wall = time.perf_counter() - start
        cpu = time.process_time() - cpu
        record = write_best(search, found, trials, out)
        best = best_trial(found.records())
        print(f"  {len(finished)} trials in {wall:.1f} s wall, {cpu:.1f} s CPU (this process; with more than one "
              f"job the trials run in worker processes, not counted here): "
              f"{len(finished) / wall * 60:.1f} candidates a minute")
        print(f"  verdicts: {', '.join(f'{n} {v}' for v, n in sorted(record['verdicts'].items()))}")
        goal = next(((t, n, a) for t, n, a in sorted(finished, key=lambda item: item[0])
                     if a.get("verdict") == Verdict.FEASIBLE and a.get("jump_as_cut_m", 0.0) >= GOAL_JUMP_M
                     and abs(a.get("jump_as_cut_rel", 1.0)) <= GOAL_REL), None)
        if goal is None:
            print(f"  goal (as cut >= {GOAL_JUMP_M} m, within {GOAL_REL:.0%} of designed) not reached")
        else:
            t, n, a = goal
            print(f"  goal reached by trial {n} at {t:.1f} s: {a['jump_as_cut_m']:.4f} m as cut of "
                  f"{a['jump_designed_m']:.4f} m designed")
        if best is None:
            print("  no feasible pair")
            return
        a = best.attrs
        print(f"  best: trial {best.number}, {', '.join(f'{k} {v:.4g}' if isinstance(v, float) else f'{k} {v}' for k, v in best.params.items())}")
        print(f"    G0 {a['g0']:.4f}, R {a['slope_per_rad']:.4f}/rad, face width {a['face_width_m'] * 1e3:.3g} mm, "
              f"safety {a['min_safety_factor']:.3f}, working range {a['working_from_deg']:.1f} to "
              f"{a['working_to_deg']:.1f} deg of {a['turn_deg']:.1f} (ends: {a['range_end_cause']})")
        stroke = simulate_pair(read_cut_pair(out / "best"), requirements, 0.01)
        print(f"    from best/ as gears simulate --pair reads it: {stroke.as_cut.jump_height_m:.4f} m as cut, "
              f"{stroke.ideal.jump_height_m:.4f} m designed "
              f"({stroke.as_cut.jump_height_m / stroke.ideal.jump_height_m - 1:+.2%})")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--before", default="62d2770", help="git commit of the code timed as 'before'")
    parser.add_argument("--repeat", type=int, default=1)
    parser.add_argument("--published-only", action="store_true")
    parser.add_argument("--search", action="store_true", help="time the gear search instead (module notes)")
    parser.add_argument("--search-trials", type=int, default=60)
    parser.add_argument("--search-jobs", type=int, default=2)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--worker", type=Path, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.search:
        sys.path.insert(0, str(ROOT))
        search_bench(args.search_trials, args.search_jobs, args.seed)
        return
    if args.worker is not None:
        worker(args.worker, args.published_only)
        return
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(f"before: {args.before}, after: the working tree; median of {args.repeat} run(s) each, "
          f"load average {load:.2f}")
    with tempfile.TemporaryDirectory() as tmp:
        old = Path(tmp) / "before"
        old.mkdir()
        _unpack(args.before, old)
        runs = {"before": [], "after": []}
        for _ in range(args.repeat):
            for label, code in (("before", old), ("after", ROOT)):
                scratch = Path(tmp) / f"{label}-scratch"
                scratch.mkdir(exist_ok=True)
                runs[label].append(_run(code, args.published_only, scratch))
    agree = True
    for pair in PAIRS if not args.published_only else PAIRS[:1]:
        last = runs["after"][-1][pair]
        print(f"\n{pair} pair: module {last['module_m'] * 1e3:.4g} mm, {last['teeth'][0]} + "
              f"{last['teeth'][1]} teeth, {last['mesh']['sampled_angles']} mesh samples, "
              f"{last['triangles']} triangles")
        print(f"  {'stage':<28}{'before':>10}{'after':>10}{'ratio':>9}")
        for stage in STAGES:
            b, a = _median(runs["before"], pair, stage), _median(runs["after"], pair, stage)
            print(f"  {stage:<28}{b:>9.3f}s{a:>9.3f}s{b / a:>8.1f}x")
        b = statistics.median(sum(run[pair]["seconds"][s] for s in TIMED) for run in runs["before"])
        a = statistics.median(sum(run[pair]["seconds"][s] for s in TIMED) for run in runs["after"])
        print(f"  {'total (the last four)':<28}{b:>9.3f}s{a:>9.3f}s{b / a:>8.1f}x")
        count = last["mesh"]["sampled_angles"]
        print(f"  mesh check per sample: {_median(runs['before'], pair, 'mesh check') / count * 1e3:.1f} ms "
              f"before, {_median(runs['after'], pair, 'mesh check') / count * 1e3:.1f} ms after")
        print("  agreement (before / after):")
        for what, ok, detail in _agreement(runs["before"][-1][pair], last):
            agree &= ok
            print(f"    {'same' if ok else 'DIFFERS':<8}{what}: {detail}")
    if not args.published_only:
        b = statistics.median(run["spur"] for run in runs["before"])
        a = statistics.median(run["spur"] for run in runs["after"])
        print(f"\nspur gear, 20 teeth, module 2 mm, cut and checked: {b:.3f} s before, "
              f"{a:.3f} s after ({b / a:.1f}x)")
    print("\nresults agree" if agree else "\nRESULTS DIFFER")
    if not agree:
        sys.exit(1)


if __name__ == "__main__":
    main()
