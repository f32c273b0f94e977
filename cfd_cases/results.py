"""One case's result, from its status file, its logs and its force files."""

from __future__ import annotations

import re
from pathlib import Path

from cfd_cases.forces import ForceFileError, force_history, window_stats
from cfd_cases.records import RecordFileError, read_case_record, read_status
from cfd_cases.spec import MeshPreset
from cfd_cases.writer import COEFFS, FORCES


def mesh_summary(case: Path) -> dict:
    """Cell count and verdict of ``log.checkMesh`` (None where it has not run)."""
    log = case / "log.checkMesh"
    if not log.is_file():
        return {"cells": None, "mesh_ok": None}
    text = log.read_text(errors="replace")
    cells = re.search(r"^\s*cells:\s+(\d+)", text, re.M)
    failed = re.search(r"Failed (\d+) mesh checks", text)
    return {"cells": int(cells.group(1)) if cells else None,
            "mesh_ok": "Mesh OK." in text and not (failed and int(failed.group(1)) > 0)}


def case_result(case_dir) -> dict:
    """The figures of one case, SI with the unit in each key.

    ``cd`` and ``drag_N`` are means over the stopping rule's window (the last
    ``cd_window`` iterations), ``cd_window_std`` the spread of C_d there.

    Raises
    ------
    RecordFileError
        For a broken ``case.json`` or ``status.json``, or a finished case
        whose force files are missing or malformed.
    """
    case = Path(case_dir)
    record = read_case_record(case)
    status = read_status(case)
    state = status.get("state", "pending")
    result = {"case": str(case), "name": record["inputs"]["name"], "status": state,
              "frontal_area_m2": record["inputs"]["frontal_area_m2"],
              "speed_m_per_s": record["inputs"]["speed_m_per_s"],
              "preset": record["inputs"]["preset"],
              "iterations": status.get("iterations"), "wall_time_s": status.get("wall_time_s"),
              "openfoam_time_s": status.get("openfoam_time_s"),
              "openfoam_version": status.get("openfoam_version"), "n_procs": status.get("n_procs"),
              **mesh_summary(case)}
    if state == "failed":
        result["reason"] = status.get("reason")
        result["log"] = str(case / status["log"]) if status.get("log") else None
    if state in ("converged", "not_converged"):
        window = MeshPreset(**record["inputs"]["mesh"]).cd_window
        try:
            history = force_history(case, forces_name=FORCES, coeffs_name=COEFFS,
                                    drag_dir=tuple(record["flow_direction"]))
        except ForceFileError as exc:
            raise RecordFileError(exc.path or case / "postProcessing",
                                  f"the status says {state} but the force files cannot be read: "
                                  f"{str(exc).removeprefix(f'{exc.path}').lstrip(', :')}") from None
        if history.cd is None or len(history.cd) == 0:
            raise RecordFileError(case / "postProcessing" / COEFFS, f"the status says {state} but there "
                                  "is no drag coefficient history (no rows of Cd)")
        cd_mean, cd_std = window_stats(history.cd, min(window, len(history.cd)))
        drag_mean = None
        if history.drag_N is not None and len(history.drag_N):
            drag_mean, _ = window_stats(history.drag_N, min(window, len(history.drag_N)))
        result.update({"cd": cd_mean, "cd_window_std": cd_std, "drag_N": drag_mean,
                       "cd_last": float(history.cd[-1])})
    return result


def summary_line(result: dict, label: str) -> str:
    """One line on a finished case (a :func:`case_result` or the study's entry):
    ``label`` (such as ``case a.1``), its status, C_d, iterations, cells and
    seconds, or why it failed."""
    status = str(result.get("status")).replace("_", " ")
    if result.get("status") == "failed":
        return f"{label} failed: {result.get('reason') or 'no reason recorded'}"
    parts = []
    if result.get("cd") is not None:
        parts.append(f"C_d {result['cd']:.4g}")
    if result.get("iterations") is not None:
        parts.append(f"{result['iterations']} iterations")
    if result.get("cells") is not None:
        parts.append(f"{result['cells']:,} cells")
    if result.get("wall_time_s") is not None:
        parts.append(f"{result['wall_time_s']:.0f} s")
    return f"{label} {status}" + (f": {', '.join(parts)}" if parts else "")
