"""The built-in study as a user runs it: wall time, solver time, the cores' use, against one case alone.

Run: .venv/bin/python benchmarks/bench_study.py [--out DIR] [--alone] [--keep]

Runs ``aerotail study run --out DIR`` (the built-in default study) in a
fresh process and reads its ``study.json``: the study's wall time, each
stage's start, wall time and the cores' utilisation while it ran (CPU time
of the study and every program it waited for over wall time x cores), the
sum of the solver steps' seconds over its cases, and each case's status.
Then, in the same run, the reference: the catalogue's hemisphere cup (12 cm
perimeter) on the ``ci`` preset, written and run alone on one core, and the
ratio of the study's wall time to it.

With ``--alone`` every case of the study is then copied and run again
alone (serial, nothing beside it), and its C_d compared with the study's:
the difference must lie within the case's own uncertainty.
"""

from __future__ import annotations

import argparse
import json
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def solver_seconds(case: Path) -> float:
    """Seconds of a finished case's solver step (``status.json``'s ``step_seconds``)."""
    from cfd_cases.records import CaseStatus
    from cfd_cases.runner import is_solver_step

    steps = CaseStatus.from_record(case).step_seconds or {}
    return sum(seconds for name, seconds in steps.items() if is_solver_step(name))


def reference_case(folder: Path) -> tuple[float, dict]:
    """The hemisphere cup's ci case written and run alone on one core: wall seconds and result."""
    from cfd_cases.results import case_result
    from cfd_cases.runner import run_case
    from cfd_cases.spec import CfdCaseSpec, preset
    from cfd_cases.writer import write_case
    from drag_inducers.build import ShapeDesign, build_shape_set

    started = time.perf_counter()
    built = build_shape_set(ShapeDesign("hemisphere", perimeter_m=0.12))
    record = built.record
    spec = CfdCaseSpec("hemisphere", record["frontal_area_m2"], record["reference_length_m"], mesh=preset("ci"),
                       n_procs=1, design=record)
    case = write_case(spec, built.parts["di"], folder / "reference")
    run_case(case)
    return time.perf_counter() - started, case_result(case)


def alone(study: dict, out: Path, folder: Path) -> list[tuple[str, float, float, float, float]]:
    """Every finished case of the study run again alone: (case, study C_d, alone C_d, difference, band)."""
    from cfd_cases.results import case_result
    from cfd_cases.runner import run_case

    rows = []
    for entry in study["cfd"]["cases"]:
        if entry.get("cd") is None:
            continue
        copy = folder / "alone" / entry["design"]
        shutil.copytree(out / entry["case"], copy, ignore=shutil.ignore_patterns("processor*", "postProcessing"))
        run_case(copy, n_procs=1, force=True)
        again = case_result(copy)
        rows.append((entry["design"], entry["cd"], again["cd"], again["cd"] - entry["cd"],
                     entry.get("cd_uncertainty") or 0.0))
        print(f"  alone {entry['design']}: {again['cd']:.4f} (study {entry['cd']:.4f})", flush=True)
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=None, help="study folder (a temporary one by default)")
    parser.add_argument("--alone", action="store_true", help="run every case again alone and compare C_d")
    parser.add_argument("--keep", action="store_true", help="keep the temporary folder")
    args = parser.parse_args()
    folder = Path(tempfile.mkdtemp(prefix="bench-study-"))
    out = args.out or folder / "study"
    try:
        started = time.perf_counter()
        done = subprocess.run([sys.executable, "-m", "aerotail.cli", "study", "run", "--out", str(out)],
                              cwd=ROOT, capture_output=True, text=True)
        wall = time.perf_counter() - started
        if done.returncode != 0:
            raise SystemExit(f"the study failed ({done.returncode}):\n{done.stderr[-3000:]}")
        study = json.loads((out / "study.json").read_text())
        cores = study["cores"]
        cases = study["cfd"]["cases"] + (study["cfd"].get("tail_cases") or [])
        settled = sum(1 for c in cases if c["status"] in ("converged", "not_converged"))
        converged = sum(1 for c in cases if c["status"] == "converged")
        solver = sum(solver_seconds(out / c["case"]) for c in cases if (out / c["case"] / "status.json").is_file())
        print(f"study: {wall:.1f} s wall as a user runs it ({cores['wall_s']:.1f} s inside run_study), "
              f"{cores['cores']} cores, utilisation {cores['utilisation']:.0%}")
        print(f"cases: {len(cases)}, {settled} settled ({converged} converged); solver seconds summed {solver:.1f} s")
        print(f"{'stage':>20} {'start s':>8} {'wall s':>8} {'cpu s':>8} {'busy':>6}")
        for label, use in cores["stages"].items():
            busy = "-" if use["utilisation"] is None else f"{use['utilisation']:.0%}"
            print(f"{label:>20} {use['started_s']:>8.1f} {use['wall_s']:>8.1f} {use['cpu_s']:>8.1f} {busy:>6}"
                  + ("  (alongside)" if use["alongside"] else ""))
        for case in cases:
            figure = f"C_d {case['cd']:.4f}" if case.get("cd") is not None else (
                f"torque {case['torque_Nm'] * 1e3:.3f} mN m" if case.get("torque_Nm") is not None else "-")
            print(f"  {case['case']:<22} {case['status']:<14} {figure:<18} {case.get('cells') or '-':>7} cells "
                  f"{case.get('iterations') or '-':>5} it {case.get('wall_time_s') or 0:>6.1f} s")
        reference_s, reference = reference_case(folder)
        print(f"reference (hemisphere cup, ci, alone on 1 core): {reference_s:.1f} s, C_d {reference['cd']:.4f}, "
              f"{reference['iterations']} iterations")
        print(f"study / reference: {wall / reference_s:.2f}")
        if args.alone:
            rows = alone(study, out, folder)
            inside = sum(1 for *_, diff, band in rows if abs(diff) <= band)
            worst = max((abs(diff) / study_cd for _, study_cd, _, diff, _ in rows), default=0.0)
            print(f"alone against the study: {inside} of {len(rows)} within their band; largest gap {worst:.2%}")
    finally:
        if args.keep or args.out:
            print(f"kept: {folder}")
        else:
            shutil.rmtree(folder, ignore_errors=True)


if __name__ == "__main__":
    main()
