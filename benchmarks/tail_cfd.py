"""The spinning tail in CFD: the ten rig designs at 150 rad/s, against the rig.

Run: .venv/bin/python benchmarks/tail_cfd.py --out tail-cfd [--cores 1] [--jobs 2]
     [--what rig mesh-study zone box mirror stationary]

The set-up is fixed before any comparison: the ``ci`` preset, realizable
k-epsilon with wall functions, a rotating zone of 1.3 tip radii, a box of
still air of 3 tip radii each way (``cfd_cases.rotor``'s defaults).  Each
part of the run writes its cases under ``--out``, runs them (a case that
finished from the same inputs is not run again, so a stopped run resumes)
and prints a table:

- ``rig``: every design a.1 .. e.2 (built from the built-in study's optimal
  frames): cells, iterations, wall time, torque with its window spread, the
  torque of the DIs and of rod and hub, the rig's tau_e and the % error;
  then Spearman's rho, the pairs whose torques differ by less than their
  combined spread, and for each frame whether style 2 beats style 1.
- ``mesh-study``: a.2 on three levels (base cells of D/1.54, D/2 and
  D/2.6: ratio 1.3 as the tunnel's study), with the grid convergence index.
- ``zone``: a.2 with the zone at 1.2 and 1.5 tip radii, and reaching 0.15 D
  past the tail along the axis instead of 0.5 D (``gap``: 1.0 D); ``box``: with the box
  at 4.5 tip radii; ``mirror``: a.2 mirrored in its plane of rotation.
- ``timing``: a.2 on the ``ci`` preset on two cores, run afresh, with the
  seconds of each step.
- ``model``: a.2 with k-omega SST (Spalding's wall law); ``transient``: a.2
  with pimpleFoam in the same rotating frame, the last turn averaged.
- ``stationary``: a.2 beside the rig's stationary parts (a pendulum arm and a
  motor housing, sizes assumed, see :data:`STATIONARY`) outside the zone.

Results go to ``--out/results.json`` as each part finishes.
"""

from __future__ import annotations

import argparse
import json
import math
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import trimesh

from aerotail.studyfile import default_study
from cfd_cases.gci import grid_convergence
from cfd_cases.rotor import RotorSpec, split_by_radius, write_rotor_case
from cfd_cases.rotor_results import rotor_result
from cfd_cases.runner import run_case
from cfd_cases.spec import preset
from drag_inducers.ranking.agreement import spearman_rho
from drag_inducers.build import build_di_set
from drag_inducers.optimise import optimise_frames
from drag_inducers.rig import RIG_OMEGA_RAD_PER_S, RIG_TAIL_RADIUS_M, RIG_TORQUE_NM, rig_designs

#: The rig's stationary parts beside the tail, as assumed here (no drawing of
#: the rig gives them): a motor housing, a cylinder of 12 mm diameter and 20
#: mm length on the axis below the hub, and the pendulum arm, a 10 x 4 mm bar
#: along the axis from the housing away from the tail for 100 mm.  Both sit
#: below the rotating zone.
STATIONARY = {"housing_diameter_m": 0.012, "housing_length_m": 0.020, "arm_width_m": 0.010,
              "arm_thickness_m": 0.004, "arm_length_m": 0.100, "gap_m": 0.004}


def _designs() -> dict:
    spec = default_study()
    return {d.name: build_di_set(d.design) for d in rig_designs(optimise_frames(spec.limits))}


def _write(built, out: Path, cores: int, mesh=None, mirror: bool = False, stationary=None, **options) -> Path:
    record = built.record["rotor"]
    body = built.parts["rotor"].copy()
    if mirror:
        body.apply_transform(np.diag([1.0, -1.0, 1.0, 1.0]))  # trimesh keeps the faces outward
    parts = split_by_radius(body, "y", record["split_radius_m"], "rod_hub", "di")
    spec = RotorSpec(name=out.name, omega_rad_per_s=RIG_OMEGA_RAD_PER_S,
                     ref_length_m=built.record["reference_length_m"], mesh=mesh or preset("ci"), n_procs=cores,
                     design=built.record, di_centres_m=tuple(map(tuple, record["di_centres_m"])), **options)
    if (out / "case.json").is_file():
        return out
    return write_rotor_case(spec, body, out, parts=parts, stationary=stationary)


def _run(cases: list[Path], jobs: int) -> list[dict]:
    def one(case):
        t0 = time.time()
        outcome = run_case(case)
        result = rotor_result(case)
        design = json.loads((case / "case.json").read_text()).get("design") or {}
        result["frontal_area_m2"] = design.get("frontal_area_m2")
        print(f"  {case.name}: {outcome.status}{' (not rerun)' if outcome.skipped else ''} "
              f"{result.get('torque_Nm', 0) or 0:.5g} N m in {time.time() - t0:.0f} s", flush=True)
        return result
    with ThreadPoolExecutor(max_workers=jobs) as pool:
        return list(pool.map(one, cases))


def _row(name: str, r: dict) -> dict:
    torque = r.get("torque_Nm")
    rig = RIG_TORQUE_NM.get(name)
    return {"design": name, "status": str(r["status"]), "cells": r.get("cells"), "iterations": r.get("iterations"),
            "wall_time_s": r.get("wall_time_s"), "torque_Nm": torque, "torque_window_std_Nm": r.get("torque_window_std_Nm"),
            "torque_uncertainty_Nm": r.get("torque_uncertainty_Nm"),
            "di_torque_Nm": (r.get("parts") or {}).get("di", {}).get("torque_Nm"),
            "rod_hub_torque_Nm": (r.get("parts") or {}).get("rod_hub", {}).get("torque_Nm"),
            "rig_torque_Nm": rig,
            # The DIs' own coefficient in the rotating frame: their torque through the point model's inverse.
            "di_cd_rotating": ((r.get("parts") or {}).get("di", {}).get("torque_Nm") or 0.0)
            / (2 * 0.5 * 1.225 * (RIG_OMEGA_RAD_PER_S * RIG_TAIL_RADIUS_M) ** 2
               * r["frontal_area_m2"] * RIG_TAIL_RADIUS_M) if r.get("frontal_area_m2") else None,
            "error": (torque / rig - 1) if torque is not None and rig else None,
            "y_plus": r.get("y_plus"), "reason": r.get("reason")}


def _print_rows(rows: list[dict]) -> None:
    print(f"{'design':8} {'status':14} {'cells':>7} {'it':>4} {'wall s':>6} {'torque mN m':>12} {'std':>6} "
          f"{'DIs':>6} {'rod+hub':>7} {'tau_e':>6} {'error':>7}")
    for row in rows:
        t = row["torque_Nm"]
        print(f"{row['design']:8} {row['status']:14} {row['cells'] or 0:7d} {row['iterations'] or 0:4d} "
              f"{row['wall_time_s'] or 0:6.0f} {t * 1e3 if t else float('nan'):12.3f} "
              f"{(row['torque_window_std_Nm'] or 0) * 1e3:6.3f} {(row['di_torque_Nm'] or 0) * 1e3:6.2f} "
              f"{(row['rod_hub_torque_Nm'] or 0) * 1e3:7.3f} "
              f"{row['rig_torque_Nm'] * 1e3 if row['rig_torque_Nm'] else float('nan'):6.2f} "
              f"{row['error'] * 100 if row['error'] is not None else float('nan'):6.1f}%")


def _agreement(rows: list[dict]) -> dict:
    done = [r for r in rows if r["torque_Nm"] is not None and r["rig_torque_Nm"]]
    names = [r["design"] for r in done]
    cfd = {r["design"]: r["torque_Nm"] for r in done}
    spread = {r["design"]: r["torque_uncertainty_Nm"] or 0.0 for r in done}
    rig = {r["design"]: r["rig_torque_Nm"] for r in done}
    rho = spearman_rho([cfd[n] for n in names], [rig[n] for n in names]) if len(names) > 2 else None
    errors = [abs(r["error"]) for r in done]
    unseparated = [[a, b] for i, a in enumerate(names) for b in names[i + 1:]
                   if abs(cfd[a] - cfd[b]) <= spread[a] + spread[b]]
    styles = {}
    for letter in "abcde":
        one, two = f"{letter}.1", f"{letter}.2"
        if one in cfd and two in cfd:
            styles[letter] = {"style_2_over_style_1": cfd[two] / cfd[one] - 1, "rig": rig[two] / rig[one] - 1,
                              "style_2_beats_style_1": cfd[two] > cfd[one]}
    return {"designs": len(done), "mean_abs_error": float(np.mean(errors)) if errors else None,
            "max_abs_error": float(np.max(errors)) if errors else None, "spearman_rho": rho,
            "unseparated_pairs": unseparated, "style_pairs": styles,
            "style_2_wins": sum(s["style_2_beats_style_1"] for s in styles.values())}


def _print_agreement(a: dict) -> None:
    if a["mean_abs_error"] is None:
        print("no finished design to compare")
        return
    rho = "-" if a["spearman_rho"] is None else f"{a['spearman_rho']:.3f}"
    print(f"{a['designs']} designs: mean |error| {a['mean_abs_error'] * 100:.1f} %, max {a['max_abs_error'] * 100:.1f} %, "
          f"Spearman rho {rho}; pairs within their spread: "
          f"{', '.join('/'.join(p) for p in a['unseparated_pairs']) or 'none'}")
    for letter, s in a["style_pairs"].items():
        print(f"  frame {letter}: style 2 over style 1 {s['style_2_over_style_1'] * 100:+.1f} % "
              f"(rig {s['rig'] * 100:+.1f} %)")
    print(f"style 2 beats style 1 for {a['style_2_wins']} of {len(a['style_pairs'])} frames")


def _stationary_parts() -> dict:
    s = STATIONARY
    housing = trimesh.creation.cylinder(radius=s["housing_diameter_m"] / 2, height=s["housing_length_m"], sections=32)
    housing.apply_transform(trimesh.transformations.rotation_matrix(math.pi / 2, [1, 0, 0]))
    arm = trimesh.creation.box(extents=(s["arm_thickness_m"], s["arm_length_m"], s["arm_width_m"]))
    return housing, arm


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", type=Path, required=True)
    parser.add_argument("--cores", type=int, default=1, help="cores per case")
    parser.add_argument("--jobs", type=int, default=1, help="cases run at the same time")
    parser.add_argument("--stationary-gap", type=float, default=0.5,
                        help="how far (in D) the zone reaches past the tail along the axis in the stationary run")
    parser.add_argument("--what", nargs="+", default=["rig"],
                        choices=["rig", "mesh-study", "zone", "box", "gap", "mirror", "model", "transient",
                                 "stationary", "timing"])
    args = parser.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    results_path = args.out / "results.json"
    results = json.loads(results_path.read_text()) if results_path.is_file() else {}
    designs = _designs()
    a2 = designs["a.2"]

    def save():
        results_path.write_text(json.dumps(results, indent=2, default=str) + "\n")

    if "rig" in args.what:
        print("the ten rig designs, ci preset, 150 rad/s", flush=True)
        cases = [_write(built, args.out / "rig" / name, args.cores) for name, built in designs.items()]
        rows = [_row(name, r) for name, r in zip(designs, _run(cases, args.jobs))]
        results["rig"] = {"rows": rows, "agreement": _agreement(rows)}
        save()
        _print_rows(rows)
        _print_agreement(results["rig"]["agreement"])
    if "mesh-study" in args.what:
        print("a.2 on three levels (ratio 1.3)", flush=True)
        levels = {"coarse": 2.0 / 1.3, "ci": 2.0, "fine": 2.0 * 1.3}
        cases = [_write(a2, args.out / "mesh" / f"a.2-{key}", args.cores,
                        mesh=preset("ci", base_cells_per_length=b, max_iterations=800)) for key, b in levels.items()]
        rows = [_row("a.2", r) | {"level": key, "base_cells_per_length": levels[key]}
                for key, r in zip(levels, _run(cases, args.jobs))]
        study = {"rows": rows}
        if all(r["torque_Nm"] for r in rows):
            g = grid_convergence([r["cells"] for r in rows], [r["torque_Nm"] for r in rows])
            study["gci"] = {"convergence": str(g.converging), "order": g.observed_order,
                            "extrapolated": g.extrapolated, "gci_fine": g.gci_fine, "gci_coarse": g.gci_coarse,
                            "asymptotic_ratio": g.asymptotic_ratio}
        results["mesh_study"] = study
        save()
        _print_rows(rows)
        print(json.dumps(study.get("gci"), default=str))
    variants = {"zone": [("zone-1.2", {"zone_radius_factor": 1.2}), ("zone-1.5", {"zone_radius_factor": 1.5}),
                         ("gap-0.15", {"zone_gap_factor": 0.15})],
                "box": [("box-4.5", {"box_factor": 4.5}), ("box-6", {"box_factor": 6.0})],
                "gap": [("gap-1.0", {"zone_gap_factor": 1.0})],
                "mirror": [("mirrored", {"mirror": True})],
                "model": [("sst", {"mesh": preset("ci", turbulence_model="kOmegaSST")})],
                # pimpleFoam in the same rotating frame: 700 steps at Courant 2 on the
                # smallest cell at twice the tip speed, 4.5 turns, the last turn averaged.
                "transient": [("pimple", {"mesh": preset("ci", solver="pimpleFoam", courant=2.0, max_iterations=700,
                                                         cd_window=155, cd_rule_start=300)})]}
    for what, items in variants.items():
        if what not in args.what:
            continue
        print(f"a.2: {what}", flush=True)
        cases = [_write(a2, args.out / what / name, args.cores, **options) for name, options in items]
        rows = [_row("a.2", r) | {"variant": name} for (name, _), r in zip(items, _run(cases, args.jobs))]
        results[what] = {"rows": rows}
        save()
        _print_rows(rows)
    if "timing" in args.what:
        print("a.2 on the ci preset, two cores, run afresh", flush=True)
        case = _write(a2, args.out / "timing" / "a.2", 2)
        t0 = time.time()
        outcome = run_case(case, force=True)
        wall = time.time() - t0
        status = json.loads((case / "status.json").read_text())
        r = rotor_result(case)
        results["timing"] = {"wall_time_s": wall, "status": str(outcome.status), "cells": r.get("cells"),
                             "iterations": r.get("iterations"), "step_seconds": status.get("step_seconds"),
                             "torque_Nm": r.get("torque_Nm")}
        save()
        print(json.dumps(results["timing"], indent=1, default=str))
    if "stationary" in args.what:
        print("a.2 beside the stationary parts (assumed sizes)", flush=True)
        housing, arm = _stationary_parts()
        tip = float(np.max(np.linalg.norm(a2.parts["rotor"].vertices[:, [0, 2]], axis=1)))
        # The zone reaches args.stationary_gap D past the tail along the axis
        # (compare with the "gap" and "zone" variants of that gap alone).
        y_low = float(a2.parts["rotor"].vertices[:, 1].min()) - args.stationary_gap * a2.record["reference_length_m"]
        s = STATIONARY
        housing.apply_translation([0.0, y_low - s["gap_m"] - s["housing_length_m"] / 2, 0.0])
        arm.apply_translation([0.0, y_low - s["gap_m"] - s["housing_length_m"] - s["arm_length_m"] / 2,
                               s["housing_diameter_m"] / 2 + s["arm_width_m"] / 2])
        case = _write(a2, args.out / "stationary" / f"a.2-stationary-gap-{args.stationary_gap:g}", args.cores,
                      box_factor=4.0, zone_gap_factor=args.stationary_gap,
                      stationary={"housing": housing, "arm": arm})
        rows = [_row("a.2", r) | {"variant": "stationary parts"} for r in _run([case], 1)]
        results["stationary"] = {"rows": rows, "assumed": STATIONARY, "tip_radius_m": tip,
                                 "zone_gap_factor": args.stationary_gap}
        save()
        _print_rows(rows)


if __name__ == "__main__":
    main()
