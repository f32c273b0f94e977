"""Three-level mesh studies of the candidate CFD set-ups on the two validation bodies.

Run: .venv/bin/python benchmarks/cfd_candidates.py --out cfd-candidates
     [--bodies hemisphere plate] [--candidates rke sst sst-layers pimple] [--cores 2] [--symmetry auto]

For each body (the hemisphere cup of 12 cm perimeter and the 2 x 2 cm plate)
and each steady candidate, the case is written at ``--fine`` base cells per D
(the ``ci`` preset's other numbers) and coarsened twice by ``--ratio``
(``cfd_cases.mesh_study``); every level is run and read back.  Per level it
prints cells, iterations, wall time, C_d and its window spread, y+ on the
body (min, area mean, max) and how many body-surface cells span the body's
thickness; per study the observed order, the convergence class, the
Richardson extrapolate and the fine-level GCI (Celik et al. 2008).

The transient candidate (``pimple``: pimpleFoam with realizable k-epsilon)
runs on the ``ci`` mesh only: its C_d is averaged over whole shedding
periods after a start-up, and the spread of the per-period means is printed
with the period count and the shedding Strouhal number.

Everything is written to ``--out/results.json`` as it finishes, and a study
that finished is not rerun (its cases' status says so), so a stopped run
resumes.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np
import trimesh

from cfd_cases.forces import force_history
from cfd_cases.mesh_study import run_mesh_study
from cfd_cases.records import CaseRecord
from cfd_cases.results import case_result
from cfd_cases.runner import run_case
from cfd_cases.spec import CfdCaseSpec, preset
from cfd_cases.wall import y_plus
from cfd_cases.writer import write_case
from drag_inducers.build import ShapeDesign, build_shape_set
from geomtools.records import write_record, Schema

#: Bodies: catalogue shape and opening perimeter (m), and the wind tunnel's C_d.
BODIES = {"hemisphere": ("hemisphere", 0.12, 1.42), "plate": ("plate", 0.08, 1.17)}
#: Candidates: overrides of the ``ci`` preset.
CANDIDATES = {
    "rke": ("realizable k-epsilon, wall functions", {}),
    "sst": ("k-omega SST, wall functions (Spalding)", {"turbulence_model": "kOmegaSST"}),
    "sst-layers": ("k-omega SST, 3 near-wall layers", {"turbulence_model": "kOmegaSST", "wall_layers": 3}),
    "pimple": ("pimpleFoam, realizable k-epsilon, ci mesh", {"solver": "pimpleFoam", "courant": 2.0}),
}
#: The transient run: convective times D/U of start-up and of averaging.
STARTUP_FLOWS = 30.0
AVERAGE_FLOWS = 80.0
RESULTS_SCHEMA = Schema("aerotail-cfd-candidates", 1)


def body_thickness_m(mesh: trimesh.Trimesh) -> float:
    """Mean thickness of a thin shell: its volume over half its surface area."""
    return float(abs(mesh.volume) / (0.5 * mesh.area))


def level_row(case: Path, thickness_m: float) -> dict:
    result = case_result(case)
    record = CaseRecord.from_record(case)
    surface = record.mesh.cell_sizes(record.ref_length_m)["surface_cell_m"]
    return {"case": str(case), "status": str(result["status"]), "cells": result.get("cells"),
            "iterations": result.get("iterations"), "wall_time_s": result.get("wall_time_s"),
            "cd": result.get("cd"), "cd_window_std": result.get("cd_window_std"),
            "base_cells_per_length": record.mesh.base_cells_per_length,
            "surface_cell_m": surface, "cells_across_thickness": thickness_m / surface,
            "y_plus": y_plus(case)}


def steady_study(body: str, key: str, out: Path, fine: float, ratio: float, cores: int, symmetry: str) -> dict:
    shape, perimeter, _ = BODIES[body]
    built = build_shape_set(ShapeDesign(shape, perimeter_m=perimeter))
    record = built.record
    mesh = preset("ci", base_cells_per_length=fine, symmetry=symmetry, **CANDIDATES[key][1])
    spec = CfdCaseSpec(f"{body}-{key}", record["frontal_area_m2"], record["reference_length_m"], mesh=mesh,
                       preset_name="ci", n_procs=cores, design=record)
    case = out / f"{body}-{key}"
    if not (case / "case.json").is_file():
        write_case(spec, built.parts["di"], case)
    t0 = time.time()
    study = run_mesh_study(case, levels=3, ratio=ratio, n_procs=cores,
                           on_level=lambda row: print(f"  {body} {key} level {row['level']}: {row['status']}, "
                                                      f"C_d {row['cd']}, {row['cells']} cells", flush=True))
    thickness = body_thickness_m(built.parts["di"])
    levels = [level_row(Path(row["case"]), thickness) for row in study["levels"]]
    return {"body": body, "candidate": key, "label": CANDIDATES[key][0], "ratio": ratio, "symmetry": symmetry,
            "thickness_m": thickness, "levels": levels, "grid_convergence": study["grid_convergence"],
            "study_wall_s": time.time() - t0}


def shedding(time_s: np.ndarray, cd: np.ndarray) -> tuple[float | None, np.ndarray]:
    """The dominant period of C_d(t) (from the side-force-free drag signal's
    spectrum) and the means of C_d over each whole period."""
    signal = cd - cd.mean()
    dt = float(np.median(np.diff(time_s)))
    spectrum = np.abs(np.fft.rfft(signal * np.hanning(len(signal))))
    freqs = np.fft.rfftfreq(len(signal), dt)
    if len(freqs) < 3:
        return None, np.array([cd.mean()])
    peak = int(np.argmax(spectrum[1:]) + 1)
    period = 1.0 / freqs[peak]
    per = max(1, int(round(period / dt)))
    whole = len(cd) // per
    means = cd[len(cd) - whole * per:].reshape(whole, per).mean(axis=1) if whole else np.array([cd.mean()])
    return period, means


def transient_run(body: str, out: Path, cores: int, symmetry: str) -> dict:
    shape, perimeter, _ = BODIES[body]
    built = build_shape_set(ShapeDesign(shape, perimeter_m=perimeter))
    record = built.record
    base = preset("ci", symmetry=symmetry, **CANDIDATES["pimple"][1])
    D, U = record["reference_length_m"], 16.0
    dt = base.time_step_s(D, U)
    steps = int(round((STARTUP_FLOWS + AVERAGE_FLOWS) * D / U / dt))
    window = int(round(AVERAGE_FLOWS * D / U / dt))
    # The run is planned to its end: a stopping rule that cannot be met.
    mesh = preset("ci", max_iterations=steps, cd_window=window, cd_rule_start=steps - window - 1,
                  cd_tolerance=1e-12, symmetry=symmetry, **CANDIDATES["pimple"][1])
    spec = CfdCaseSpec(f"{body}-pimple", record["frontal_area_m2"], D, speed_m_per_s=U, mesh=mesh,
                       preset_name="ci", n_procs=cores, design=record)
    case = out / f"{body}-pimple"
    if not (case / "case.json").is_file():
        write_case(spec, built.parts["di"], case)
    print(f"  {body} pimple: {steps} steps of {dt:.3g} s, averaging the last {window}", flush=True)
    run_case(case, n_procs=cores)
    row = level_row(case, body_thickness_m(built.parts["di"]))
    history = force_history(case)
    t, cd = history.time[-window:], history.cd[-window:]
    period, means = shedding(t, cd)
    row.update({"time_step_s": dt, "steps": steps, "average_window_s": float(t[-1] - t[0]),
                "cd_mean": float(cd.mean()), "cd_std": float(cd.std()), "cd_min": float(cd.min()),
                "cd_max": float(cd.max()), "period_s": period,
                "strouhal": (D / (U * period)) if period else None, "periods": int(len(means)),
                "cd_period_mean_std": float(means.std(ddof=1)) if len(means) > 1 else None})
    return {"body": body, "candidate": "pimple", "label": CANDIDATES["pimple"][0], "symmetry": symmetry,
            "levels": [row]}


def level_band(entry: dict, level: int = 2) -> float | None:
    """The numerical band of one level's C_d, relative, from its study.

    Monotonic: Roache's safety factor times the level's distance from the
    Richardson extrapolate.  Oscillatory or divergent: the safety factor times
    half the range of the three levels (Celik et al.'s advice for
    oscillatory convergence), over the level's C_d.
    """
    values = [row["cd"] for row in entry["levels"]]
    gc = entry.get("grid_convergence")
    if len(values) < 3 or any(v is None for v in values) or not gc:
        return None
    f = values[level - 1]
    if gc["convergence"] == "monotonic":
        return 1.25 * abs(f - gc["cd_extrapolated"]) / abs(f)
    return 1.25 * 0.5 * (max(values) - min(values)) / abs(f)


def print_study(entry: dict) -> None:
    print(f"\n{entry['body']}, {entry['label']}")
    print(f"{'level':>5} {'D/base':>6} {'cells':>8} {'iter':>5} {'wall s':>7} {'C_d':>7} {'std':>7} "
          f"{'y+ min/mean/max':>18} {'cells/t':>7}")
    for i, row in enumerate(entry["levels"], start=1):
        yp = row["y_plus"]
        yps = f"{yp['min']:.1f}/{yp['mean']:.1f}/{yp['max']:.0f}" if yp else "-"
        cd = f"{row['cd']:.4f}" if row["cd"] is not None else row["status"]
        std = f"{row['cd_window_std']:.4f}" if row["cd_window_std"] is not None else "-"
        wall = f"{row['wall_time_s']:.0f}" if row["wall_time_s"] is not None else "-"
        print(f"{i:>5} {row['base_cells_per_length']:>6.2f} {row['cells']!s:>8} {row['iterations']!s:>5} {wall:>7} "
              f"{cd:>7} {std:>7} {yps:>18} {row['cells_across_thickness']:>7.2f}")
    gc = entry.get("grid_convergence")
    if gc:
        print(f"  {gc['convergence']}: observed order {gc['observed_order']:.2f}, extrapolated C_d "
              f"{gc['cd_extrapolated']:.4f}, GCI fine {100 * gc['gci_fine']:.2f} %; band of level 1 "
              f"{100 * level_band(entry, 1):.2f} %, of level 2 {100 * level_band(entry, 2):.2f} %")
    if entry["candidate"] == "pimple":
        row = entry["levels"][0]
        print(f"  mean C_d {row['cd_mean']:.4f} over {row['periods']} periods (St {row['strouhal']}), "
              f"std {row['cd_std']:.4f}, period means std {row['cd_period_mean_std']}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("cfd-candidates"))
    parser.add_argument("--bodies", nargs="+", default=list(BODIES), choices=list(BODIES))
    parser.add_argument("--candidates", nargs="+", default=list(CANDIDATES), choices=list(CANDIDATES))
    parser.add_argument("--fine", type=float, default=2.6, help="base cells per D of the finest level")
    parser.add_argument("--ratio", type=float, default=1.3)
    parser.add_argument("--cores", type=int, default=2)
    parser.add_argument("--symmetry", choices=["off", "auto"], default="off",
                        help="auto: a quarter of the tunnel for these two bodies (cfd_cases.symmetry)")
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    results_file = args.out / "results.json"
    results = json.loads(results_file.read_text())["studies"] if results_file.is_file() else []
    done = {(e["body"], e["candidate"]) for e in results}
    for key in args.candidates:
        for body in args.bodies:
            if (body, key) in done:
                print_study(next(e for e in results if (e["body"], e["candidate"]) == (body, key)))
                continue
            print(f"{body}: {CANDIDATES[key][0]}", flush=True)
            entry = (transient_run(body, args.out, args.cores, args.symmetry) if key == "pimple"
                     else steady_study(body, key, args.out, args.fine, args.ratio, args.cores, args.symmetry))
            results.append(entry)
            write_record(results_file, RESULTS_SCHEMA, {"studies": results})
            print_study(entry)


if __name__ == "__main__":
    main()
