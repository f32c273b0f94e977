"""The best design of a search, confirmed against a.2 on a finer mesh and with the other turbulence model.

A search ranks its trials at one fidelity; a gain found there may be the
mesh's or the model's.  :func:`confirm` runs the best design and the rig's
a.2 again, side by side, in two more set-ups:

- ``finer``: every cell :data:`FINER_RATIO` times smaller (the mesh
  study's ratio between levels: the base cells per length times 1.5, the
  refinement levels kept), the same model;
- ``other model``: the search's mesh with the other turbulence model
  (k-omega SST and realizable k-epsilon, the two the C_d table of
  docs/cfd-validation.md compares).

A gain is claimed only where, in the search's set-up and in both of these,
the best's torque exceeds a.2's by more than the two torques' uncertainties
summed (each band: the preset's mesh band, the model's measured error and
the window spread, :func:`cfd_cases.rotor_results.rotor_result`).
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import optuna

from cfd_cases.records import CaseState
from cfd_cases.rotor import write_tail_case
from cfd_cases.rotor_results import rotor_result
from cfd_cases.runner import run_case
from design_search.di_search import DISearch, best_trial, reference_trial
from design_search.optimiser import TrialRecord
from drag_inducers.build import build_di_set, write_di_set
from drag_inducers.design_record import DesignRecord
from geomtools.cores import side_by_side

__all__ = ["CONFIRM_DIR", "FINER_RATIO", "OTHER_MODEL", "confirm", "confirm_search", "set_ups"]

CONFIRM_DIR = "confirm"
#: Cell-size ratio of the finer level (:func:`cfd_cases.mesh_study.level_cases`'s default).
FINER_RATIO = 1.5
#: Each turbulence model's other.
OTHER_MODEL = {"kOmegaSST": "realizableKE", "realizableKE": "kOmegaSST", "kEpsilon": "kOmegaSST"}


def set_ups(search: DISearch) -> dict:
    """``finer`` and ``other model``: the meshes of the confirmation."""
    mesh = search.mesh()
    other = OTHER_MODEL.get(mesh.turbulence_model, "kOmegaSST")
    layers = {} if other == "kOmegaSST" else {"wall_layers": 0}
    return {"finer": replace(mesh, base_cells_per_length=mesh.base_cells_per_length * FINER_RATIO),
            "other model": replace(mesh, turbulence_model=other, **layers)}


def _case(search: DISearch, out: Path, label: str, row: TrialRecord, set_up: str, mesh) -> Path:
    folder = out / CONFIRM_DIR / label
    design_dir = folder / "design"
    if not (design_dir / "design.json").is_file():
        write_di_set(build_di_set(search.space.suggest(optuna.trial.FixedTrial(row.params))), design_dir,
                     preview=False)
    record = DesignRecord.from_record(design_dir / "design.json")
    options = {"name": f"{label}-{set_up.replace(' ', '-')}", "omega_rad_per_s": search.omega_rad_per_s,
               "mesh": mesh, "preset_name": search.preset, "n_procs": 1}
    case = folder / set_up.replace(" ", "-")
    if (case / "case.json").is_file() and (case / "status.json").is_file():
        return case  # run_case skips it if it finished from these inputs
    return write_tail_case(record, options, case, overwrite=True)


def _figures(case: Path) -> dict:
    result = rotor_result(case)
    return {"case": str(case), "status": str(result["status"]), "torque_Nm": result.get("torque_Nm"),
            "torque_uncertainty_Nm": result.get("torque_uncertainty_Nm"), "cells": result.get("cells"),
            "iterations": result.get("iterations"), "reason": result.get("reason")}


def _verdict(best: dict, a2: dict) -> dict:
    if best["torque_Nm"] is None or a2["torque_Nm"] is None:
        return {"gain_Nm": None, "bands_Nm": None, "beyond_bands": False}
    gain = best["torque_Nm"] - a2["torque_Nm"]
    bands = (best["torque_uncertainty_Nm"] or 0.0) + (a2["torque_uncertainty_Nm"] or 0.0)
    return {"gain_Nm": gain, "gain": gain / a2["torque_Nm"] if a2["torque_Nm"] else None, "bands_Nm": bands,
            "beyond_bands": gain > bands}


def confirm(search: DISearch, out: Path, best: TrialRecord, a2: TrialRecord, jobs: int = 1,
            on_done=None) -> dict:
    """Run the confirmation (module notes); its record for ``search.json``.

    ``best`` and ``a2`` are complete trials of the search (a.2 its reference
    trial).  Returns ``set_ups`` (each with the two torques and the
    verdict), and ``claimed``: the gain holds beyond the bands everywhere.
    """
    searched = {"best": {"torque_Nm": best.attrs.get("torque_Nm"),
                         "torque_uncertainty_Nm": best.attrs.get("torque_uncertainty_Nm")},
                "a.2": {"torque_Nm": a2.attrs.get("torque_Nm"),
                        "torque_uncertainty_Nm": a2.attrs.get("torque_uncertainty_Nm")}}
    record = {"best_trial": best.number, "a2_trial": a2.number, "set_ups": {}}
    record["set_ups"]["search"] = {**searched, "mesh": "the search's", **_verdict(searched["best"], searched["a.2"])}
    jobs_list = [(name, label, row, mesh) for name, mesh in set_ups(search).items()
                 for label, row in (("best", best), ("a.2", a2))]
    cases = [_case(search, out, label, row, name, mesh) for name, label, row, mesh in jobs_list]

    def work(case: Path):
        return run_case(case, n_procs=1)

    outcomes = side_by_side(cases, work, max(1, jobs), on_done=on_done)
    for (name, label, _, mesh), case, outcome in zip(jobs_list, cases, outcomes):
        entry = record["set_ups"].setdefault(name, {"mesh": {"base_cells_per_length": mesh.base_cells_per_length,
                                                             "turbulence_model": mesh.turbulence_model}})
        entry[label] = _figures(case) if outcome.status is not CaseState.FAILED else {
            "case": str(case), "status": "failed", "torque_Nm": None, "torque_uncertainty_Nm": None,
            "reason": outcome.reason}
    for name in set_ups(search):
        entry = record["set_ups"][name]
        entry.update(_verdict(entry["best"], entry["a.2"]))
    record["claimed"] = all(entry["beyond_bands"] for entry in record["set_ups"].values())
    return record


def confirm_search(search: DISearch, found, out: Path, jobs: int = 1, on_done=None, say=None) -> dict | None:
    """Confirm a finished search's best against its a.2 trial (:func:`confirm`), or say why not.

    Returns the record (a skipped one when the best is a.2 itself), or None
    when there is nothing to confirm (no complete best, no complete a.2);
    ``say(text)`` is told why it skipped.
    """
    records = found.records()
    best, a2 = best_trial(records), reference_trial(records)
    if best is None or a2 is None:
        if say is not None:
            say("confirmation skipped: " + ("no complete trial" if best is None else "a.2 has no complete trial"))
        return None
    if best.number == a2.number:
        if say is not None:
            say("confirmation skipped: the best trial is a.2 itself")
        return {"best_trial": best.number, "a2_trial": a2.number, "claimed": False,
                "skipped": "the best trial is a.2 itself: no gain to confirm"}
    return confirm(search, out, best, a2, jobs=jobs, on_done=on_done)
