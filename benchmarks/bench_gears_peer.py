"""Times ``aerotail gears build`` of the published pair against ncgears' 2D outlines of it, in one run.

Run: .venv/bin/python benchmarks/bench_gears_peer.py [--repeat 3] [--before f42e4b5] [--pictures]

The published pair: Gr = 1.96 - 0.306 theta, centre distance 3 cm, 20 teeth
(module 1.445 mm), 14.5 deg, 6 mm thick, hex bore for a 5.5 mm nut.

(a) ``aerotail gears build`` as a user runs it (the console script in a new
process, the whole command's wall time): pitch curves, both gears cut with
their tooth checks, the mesh check, both 3D bodies, both STL files and the
CSV and JSON records; ``--no-pictures`` unless ``--pictures``.  With
``--before COMMIT`` the packages as they were at that commit (``git
archive``) are timed the same way, first on the path.

(b) ncgears 0.3.1 making only the 2D outlines of the same pair (a new
process: import, ``ncgears.generate_from_transmission`` and the CSV and
JSON files it always writes).  ncgears is a benchmark-only dependency, not
in the lock: when it is not importable it is installed with pip into a
temporary ``--target`` folder (``--no-deps``, with whichever of its
dependencies are missing), and the folder is removed afterwards.

The same pair in ncgears' terms: the motion law ``psi(phi) = 1.96 phi -
0.153 phi^2`` (d psi / d phi = Gr), open, with the same module, pressure
angle, addendum 1, dedendum 1.25 and cutter tip radius 0.25 module.  The
mismatches, which its API imposes: ncgears takes whole teeth over its
active drive interval and derives the centre distance from them, so the
interval is the 17 pitches from theta = 0 (to 272.5 deg) that carry
aerotail's 17 cut teeth, which gives 30.000 mm; it pads that interval by
``padding_pitches`` = 4 pitches (its default of 7 runs past theta = 6.4 rad,
where Gr reaches 0; 2.5 puts its tooth curves outside the padded domain);
its clearance is a normal face offset, set to ``j cos(alpha) / (4 m)``
(0.0168) so the backlash along the pitch line is aerotail's 0.1 mm.

After one untimed run of each (which compiles the bytecode), runs
alternate (ours, [before,] ncgears, ours, ...), so the machine's load
weighs on all; each time is the median of ``--repeat`` runs.  The stages of
our pipeline are timed in one process, one after another, by
``benchmarks/bench_gears.py``'s worker (median of the same repeats), and
the start-up (Python, the CLI and the gears modules imported) as the wall
time of ``aerotail gears build --help``.
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import math
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("aerotail", "geomtools", "gears", "drag_inducers", "cfd_cases", "prints")
NCGEARS = "ncgears==0.3.1"
#: ncgears' dependencies as (module, pip requirement); numpy and scipy are
#: the project's own.
NCGEARS_DEPS = (("ezdxf", "ezdxf>=1.4,<2"), ("shapely", "shapely>=2.1"), ("sympy", "sympy>=1.12"),
                ("mpmath", "mpmath"), ("pyparsing", "pyparsing"), ("fontTools", "fonttools"),
                ("typing_extensions", "typing_extensions"))

BUILD_ARGS = ("gears", "build", "--g0", "1.96", "--slope", "0.306/rad", "--centre-distance", "3cm",
              "--teeth", "20", "--pressure-angle", "14.5deg", "--thickness", "6mm",
              "--bore", "hex:5.5mm")

#: The published pair, as in the README.
G0, SLOPE_PER_RAD, CENTRE_MM, TEETH, PRESSURE_DEG, BACKLASH_MM = 1.96, 0.306, 30.0, 20, 14.5, 0.1
ADDENDUM, DEDENDUM, TIP_RADIUS = 1.0, 1.25, 0.25
PADDING_PITCHES = 4.0

STAGES = ("pitch curves", "cut teeth + tooth checks", "mesh check", "bodies (3D)", "STL files")

PEER_SCRIPT = """
import json, sys, time
start = time.perf_counter()
import ncgears
imported = time.perf_counter()
kwargs = json.loads(sys.argv[1])
pair = ncgears.generate_from_transmission(kwargs.pop("law"), **kwargs)
done = time.perf_counter()
print(json.dumps({"version": ncgears.__version__, "import_s": imported - start,
                  "generate_s": done - imported, "centre_distance_mm": pair.center_distance,
                  "teeth": [pair.drive_teeth, pair.driven_teeth],
                  "outline_points": [len(pair.drive_outline), len(pair.driven_outline)],
                  "max_transmission_error_deg": pair.maximum_transmission_error,
                  "backlash_deg": [pair.minimum_backlash_deg, pair.maximum_backlash_deg]}))
"""


# -- the same pair in ncgears' terms --------------------------------------------------

def _pitch_arc(theta_end: float, steps: int = 200_000) -> float:
    """Length of the driving pitch curve from theta = 0 to ``theta_end``, mm (trapezoid)."""
    import numpy as np

    theta = np.linspace(0.0, theta_end, steps + 1)
    ratio = G0 - SLOPE_PER_RAD * theta
    r1 = CENTRE_MM * ratio / (1.0 + ratio)
    dr1 = -CENTRE_MM * SLOPE_PER_RAD / (1.0 + ratio) ** 2
    speed = np.hypot(r1, dr1)
    return float(np.sum(np.diff(theta) * (speed[1:] + speed[:-1]) / 2.0))


def peer_arguments(teeth_cut: int) -> dict:
    """Keyword arguments of ``ncgears.generate_from_transmission`` for the published pair."""
    module_mm = _pitch_arc(2.0 * math.pi) / (math.pi * TEETH)
    target = teeth_cut * math.pi * module_mm
    low, high = 0.0, 2.0 * math.pi
    for _ in range(60):
        mid = 0.5 * (low + high)
        low, high = (mid, high) if _pitch_arc(mid) < target else (low, mid)
    alpha = math.radians(PRESSURE_DEG)
    return {"law": f"{G0!r}*phi - {SLOPE_PER_RAD / 2.0!r}*phi**2", "teeth": teeth_cut,
            "module": module_mm, "pressure_angle_deg": PRESSURE_DEG, "addendum_factor": ADDENDUM,
            "dedendum_factor": DEDENDUM, "fillet_factor": TIP_RADIUS,
            "clearance": BACKLASH_MM * math.cos(alpha) / (4.0 * module_mm), "open_": True,
            "drive_start": 0.0, "drive_end": 0.5 * (low + high), "padding_pitches": PADDING_PITCHES,
            "name": "published"}


# -- installing the peer ---------------------------------------------------------------

def _importable(module: str) -> bool:
    return importlib.util.find_spec(module) is not None


def ensure_ncgears(folder: Path) -> str | None:
    """The folder to put on the path for ncgears, or None when it is importable already."""
    if _importable("ncgears"):
        import ncgears

        if ncgears.__version__ != "0.3.1":
            raise SystemExit(f"ncgears {ncgears.__version__} is importable; this benchmark times 0.3.1")
        return None
    missing = [req for module, req in NCGEARS_DEPS if not _importable(module)]
    print(f"ncgears is not importable: installing {NCGEARS} (benchmark only, not in the lock) "
          f"into {folder}" + (f", with {', '.join(missing)}" if missing else ""), flush=True)
    subprocess.run([sys.executable, "-m", "pip", "install", "--quiet", "--no-deps", "--target",
                    str(folder), NCGEARS, *missing], check=True)
    return str(folder)


# -- the timed runs ----------------------------------------------------------------------

def _console_command() -> list[str]:
    script = Path(sys.executable).parent / "aerotail"
    if script.exists():
        return [str(script)]
    return [sys.executable, "-c", "import sys; from aerotail.console import main; sys.exit(main())"]


def time_ours(code_root: Path, scratch: Path, pictures: bool) -> float:
    """Wall time of ``aerotail gears build`` of the published pair, s."""
    out = scratch / "pair"
    shutil.rmtree(out, ignore_errors=True)
    command = [*_console_command(), *BUILD_ARGS, "--out", str(out)]
    if not pictures:
        command.append("--no-pictures")
    env = dict(os.environ, PYTHONPATH=str(code_root))
    start = time.perf_counter()
    subprocess.run(command, check=True, env=env, cwd=scratch, stdout=subprocess.DEVNULL,
                   stderr=subprocess.DEVNULL)
    seconds = time.perf_counter() - start
    if not (out / "driving.stl").is_file() or not (out / "driven.stl").is_file():
        raise RuntimeError(f"aerotail gears build wrote no STLs in {out}")
    return seconds


def time_startup(code_root: Path, scratch: Path) -> float:
    """Wall time of ``aerotail gears build --help``: Python, the CLI and the gears modules imported, s."""
    env = dict(os.environ, PYTHONPATH=str(code_root))
    start = time.perf_counter()
    subprocess.run([*_console_command(), "gears", "build", "--help"], check=True, env=env, cwd=scratch,
                   stdout=subprocess.DEVNULL)
    return time.perf_counter() - start


def time_peer(path: str | None, scratch: Path, arguments: dict) -> tuple[float, dict]:
    """Wall time of ncgears making the pair's outlines, s, and what it reports."""
    out = scratch / "ncgears"
    shutil.rmtree(out, ignore_errors=True)
    kwargs = dict(arguments, output_directory=str(out))
    env = dict(os.environ)
    if path is not None:
        env["PYTHONPATH"] = path
    else:
        env.pop("PYTHONPATH", None)
    start = time.perf_counter()
    done = subprocess.run([sys.executable, "-c", PEER_SCRIPT, json.dumps(kwargs)], check=True,
                          env=env, cwd=scratch, capture_output=True, text=True)
    seconds = time.perf_counter() - start
    return seconds, json.loads(done.stdout.strip().splitlines()[-1])


def time_stages(code_root: Path, scratch: Path) -> dict:
    """Our in-process stage times of the published pair (``bench_gears.py``'s worker)."""
    out = scratch / "stages.json"
    env = dict(os.environ, PYTHONPATH=str(code_root))
    subprocess.run([sys.executable, str(ROOT / "benchmarks" / "bench_gears.py"), "--worker", str(out),
                    "--published-only"], check=True, env=env, cwd=scratch)
    return json.loads(out.read_text())["published"]


def _unpack(commit: str, folder: Path) -> None:
    archive = subprocess.run(["git", "-C", str(ROOT), "archive", commit, *PACKAGES],
                             check=True, capture_output=True).stdout
    subprocess.run(["tar", "-x", "-C", str(folder)], input=archive, check=True)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--before", help="also time `gears build` of this git commit's packages")
    parser.add_argument("--pictures", action="store_true",
                        help="time `gears build` with its pictures (default: --no-pictures)")
    args = parser.parse_args()
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    mode = "with pictures" if args.pictures else "--no-pictures"
    print(f"aerotail gears build of the published pair ({mode}) against ncgears' outlines; "
          f"median of {args.repeat} alternating run(s), load average {load:.2f}", flush=True)
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        peer_path = ensure_ncgears(tmp / "ncgears-target")
        codes = {"ours": ROOT}
        if args.before:
            codes["before"] = tmp / "before"
            codes["before"].mkdir()
            _unpack(args.before, codes["before"])
        stages = time_stages(ROOT, tmp)
        arguments = peer_arguments(stages["teeth"][0])
        # Untimed first runs: they compile every module's bytecode (a fresh
        # --target folder and the unpacked commit have none).
        for code in codes.values():
            time_ours(code, tmp, args.pictures)
        time_peer(peer_path, tmp, arguments)
        times = {label: [] for label in (*codes, "ncgears")}
        stage_runs, peer_report, startup = [stages], None, []
        for k in range(args.repeat):
            startup.append(time_startup(ROOT, tmp))
            for label, code in codes.items():
                times[label].append(time_ours(code, tmp, args.pictures))
            seconds, peer_report = time_peer(peer_path, tmp, arguments)
            times["ncgears"].append(seconds)
            if k > 0:
                stage_runs.append(time_stages(ROOT, tmp))
    median = {label: statistics.median(values) for label, values in times.items()}
    peer = peer_report
    print(f"\nncgears {peer['version']}: {peer['teeth'][0]} + {peer['teeth'][1]} teeth, module "
          f"{arguments['module']:.4f} mm, drive 0 to {math.degrees(arguments['drive_end']):.1f} deg, "
          f"centre distance {peer['centre_distance_mm']:.3f} mm, outlines of "
          f"{peer['outline_points'][0]} + {peer['outline_points'][1]} points, backlash "
          f"{peer['backlash_deg'][0]:.3f} to {peer['backlash_deg'][1]:.3f} deg "
          f"(import {peer['import_s']:.2f} s, generate {peer['generate_s']:.2f} s in the last run)")
    print(f"aerotail: {stages['teeth'][0]} + {stages['teeth'][1]} teeth, module "
          f"{stages['module_m'] * 1e3:.4f} mm, verdict {stages['mesh']['verdict']}, "
          f"{stages['triangles']} triangles\n")
    print(f"  {'run':<44}{'median':>9}{'ratio to ncgears':>18}   all runs")
    for label, value in median.items():
        what = {"ours": "aerotail gears build (working tree)", "before": f"aerotail gears build at {args.before}",
                "ncgears": "ncgears 2D outlines only"}[label]
        runs = ", ".join(f"{v:.2f}" for v in times[label])
        print(f"  {what:<44}{value:>8.2f}s{value / median['ncgears']:>18.3f}   {runs}")
    print("\n  where the working tree's time goes (median):")
    print(f"    {'start-up and imports':<28}{statistics.median(startup):>7.2f}s  (aerotail gears build --help)")
    total = 0.0
    for stage in STAGES:
        value = statistics.median(run["seconds"][stage] for run in stage_runs)
        total += value
        print(f"    {stage:<28}{value:>7.2f}s")
    print(f"    {'sum of the stages':<28}{total:>7.2f}s  (in one process, one after another; the command "
          f"cuts both gears at once, builds the bodies beside the checks, checks every other mesh "
          f"sample in a second process and writes both STLs at once)")


if __name__ == "__main__":
    main()
