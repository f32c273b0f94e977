"""One case's result, from its status file, its logs and its force files."""

from __future__ import annotations

import re
from pathlib import Path

from cfd_cases.forces import force_history, window_stats
from cfd_cases.records import CaseRecord, CaseState, CaseStatus
from cfd_cases.tables import ForceFileError
from cfd_cases.writer import COEFFS, FORCES
from geomtools.records import RecordFileError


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
    record = CaseRecord.from_record(case)
    status = CaseStatus.from_record(case)
    state = status.state
    result = {"case": str(case), "name": record.name, "status": state,
              "frontal_area_m2": record.frontal_area_m2, "speed_m_per_s": record.speed_m_per_s,
              "preset": record.preset, "iterations": status.iterations, "wall_time_s": status.wall_time_s,
              "openfoam_time_s": status.openfoam_time_s, "openfoam_version": status.openfoam_version,
              "n_procs": status.n_procs, **mesh_summary(case)}
    if state is CaseState.FAILED:
        result["reason"] = status.reason
        result["log"] = str(case / status.log) if status.log else None
    if state.finished:
        result.update(_drag(case, record, state))
    return result


def _drag(case: Path, record: CaseRecord, state: CaseState) -> dict:
    """C_d and drag of a finished case: means over the stopping window and the last C_d.

    Raises
    ------
    RecordFileError
        When the force files are missing, malformed or hold no C_d.
    """
    try:
        history = force_history(case, forces_name=FORCES, coeffs_name=COEFFS, drag_dir=record.flow_direction)
    except ForceFileError as exc:
        raise RecordFileError(exc.path or case / "postProcessing",
                              f"the status says {state} but the force files cannot be read: "
                              f"{str(exc).removeprefix(f'{exc.path}').lstrip(', :')}", "case") from None
    if history.cd is None or len(history.cd) == 0:
        raise RecordFileError(case / "postProcessing" / COEFFS, f"the status says {state} but there "
                              "is no drag coefficient history (no rows of Cd)", "case")
    window = record.mesh.cd_window
    cd_mean, cd_std = window_stats(history.cd, min(window, len(history.cd)))
    drag_mean = None
    if history.drag_N is not None and len(history.drag_N):
        drag_mean, _ = window_stats(history.drag_N, min(window, len(history.drag_N)))
    return {"cd": cd_mean, "cd_window_std": cd_std, "drag_N": drag_mean, "cd_last": float(history.cd[-1])}


#: The figures of a summary line, in order: the result's key and how it is written.
SUMMARY_FIGURES = (("cd", "C_d {:.4g}"), ("iterations", "{} iterations"), ("cells", "{:,} cells"),
                   ("wall_time_s", "{:.0f} s"))


def summary_line(result: dict, label: str) -> str:
    """One line on a finished case (a :func:`case_result` or the study's entry):
    ``label`` (such as ``case a.1``), its status, C_d, iterations, cells and
    seconds, or why it failed."""
    status = str(result.get("status")).replace("_", " ")
    if result.get("status") == CaseState.FAILED:
        return f"{label} failed: {result.get('reason') or 'no reason recorded'}"
    parts = [form.format(result[key]) for key, form in SUMMARY_FIGURES if result.get(key) is not None]
    return f"{label} {status}" + (f": {', '.join(parts)}" if parts else "")
