"""One case's result, from its status file, its logs and its force files."""

from __future__ import annotations

import math
import re
from dataclasses import asdict
from pathlib import Path

from cfd_cases.forces import force_history, window_stats
from cfd_cases.records import MESH_STUDY_FILE, MESH_STUDY_SCHEMA, CaseRecord, CaseState, CaseStatus
from cfd_cases.spec import PRESET_CD_UNCERTAINTY, PRESETS, model_cd_error, model_error_text, preset_cd_uncertainty
from cfd_cases.tables import ForceFileError
from cfd_cases.wall import y_plus
from cfd_cases.writer import COEFFS, FORCES
from geomtools.records import Fields, RecordFileError, read_record, shown

#: Largest relative difference between the C_d a mesh study recorded for its
#: finest level and the case's C_d now for the study to count as the case's:
#: both are the same mean of the same force file, so anything above rounding
#: means the case ran again after the study.
STUDY_CD_REL_TOL = 1e-9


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


def status_figures(status: CaseStatus) -> dict:
    """What a result takes from the status beside its figures: why it failed
    or did not converge (``reason``), and the latest initial residuals with
    their ceiling where the run recorded them."""
    figures = {}
    if status.state in (CaseState.FAILED, CaseState.NOT_CONVERGED):
        figures["reason"] = status.reason
    if status.residuals is not None:
        figures.update(residuals=dict(status.residuals), residual_ceiling=status.residual_ceiling)
    return figures


def case_result(case_dir) -> dict:
    """The figures of one case, SI with the unit in each key.

    ``cd`` and ``drag_N`` are means over the stopping rule's window (the last
    ``cd_window`` iterations), ``cd_window_std`` the spread of C_d there.

    ``cd_uncertainty`` (same units as ``cd``) is the uncertainty of a
    finished case's C_d: the discretisation part, the model's error measured
    on the validation bodies (:func:`cfd_cases.spec.model_cd_error`, left out
    and said so for a model not measured) and the iterative scatter
    ``cd_window_std`` added in quadrature,
    ``sqrt((u_rel cd)^2 + (u_model cd)^2 + cd_window_std^2)``.  The relative discretisation
    part ``u_rel`` is the fine-grid GCI of the case's own mesh study (its
    ``mesh_study.json``) when that study is valid (monotonic convergence) and
    this case is its finest level, with the C_d the study recorded for it;
    otherwise the band of the case's preset
    (:func:`cfd_cases.spec.preset_cd_uncertainty`).  The GCI is a band of
    about 95 % coverage (Roache's safety factor) and the window spread one
    standard deviation, so the sum is an estimate of the numerical error, not
    a confidence interval.  ``cd_uncertainty_source`` says which:
    ``"gci <mesh_study.json>"`` or ``"preset <name>"``, followed by why a
    study was not used or which of the preset's settings the case overrides,
    then the model's part and the window spread;
    a case of a preset with no band has ``cd_uncertainty`` None and a source
    saying so.  Both are None for a case that has not finished.

    Raises
    ------
    RecordFileError
        For a broken ``case.json`` or ``status.json``, or a finished case
        whose force files are missing or malformed (a broken
        ``mesh_study.json`` is not used, and the source says why).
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
    result.update(status_figures(status))
    if state is CaseState.FAILED:
        result["log"] = str(case / status.log) if status.log else None
    if state.finished:
        result.update(_drag(case, record, state))
        result["y_plus"] = _y_plus(case)
        result.update(_cd_uncertainty(case, record, result["cd"], result["cd_window_std"]))
    else:
        result.update(cd_uncertainty=None, cd_uncertainty_source=None)
    return result


def _cd_uncertainty(case: Path, record: CaseRecord, cd: float, window_std: float) -> dict:
    """``cd_uncertainty`` and ``cd_uncertainty_source`` of a finished case (see :func:`case_result`)."""
    relative, source = _study_gci(case, cd)
    if relative is None:
        name = record.preset
        if name not in PRESETS or name not in PRESET_CD_UNCERTAINTY:
            why = "no such preset" if name not in PRESETS else "the preset has no measured band"
            return {"cd_uncertainty": None,
                    "cd_uncertainty_source": f"unknown: preset {name!r} ({why})" + (f"; {source}" if source else "")}
        relative = preset_cd_uncertainty(name)
        notes = []
        preset_values, case_values = asdict(PRESETS[name]), asdict(record.mesh)
        changed = [key for key, value in case_values.items() if preset_values.get(key) != value]
        if changed:
            notes.append(f"the case overrides {', '.join(changed)}")
        if source:
            notes.append(source)
        source = f"preset {name}" + (f" ({'; '.join(notes)})" if notes else "")
    model = model_cd_error(record.mesh) or 0.0
    return {"cd_uncertainty": math.hypot(relative * abs(cd), model * abs(cd), window_std or 0.0),
            "cd_uncertainty_source": f"{source}; {model_error_text(record.mesh)}; the window spread"}


def _study_gci(case: Path, cd: float) -> tuple[float | None, str | None]:
    """``(gci_fine, "gci <path>")`` of the case's own mesh study if it applies, else
    ``(None, why not)``; ``(None, None)`` without a study.

    A ``mesh_study.json`` that is not what a mesh study writes is not used,
    and the reason names its fault: refusing the case for it would also stop
    the mesh study that writes it anew.
    """
    path = case / MESH_STUDY_FILE
    if not path.exists():
        return None, None
    try:
        return _checked_gci(path, cd)
    except RecordFileError as exc:
        return None, f"mesh study {path} not used: {exc.reason}"


def _checked_gci(path: Path, cd: float) -> tuple[float | None, str]:
    """:func:`_study_gci` of an existing study file; raises ``RecordFileError`` for a broken one."""
    study = read_record(path, MESH_STUDY_SCHEMA, "case")
    check = Fields(path, "case")
    levels = check.entry(study, "levels")
    if not isinstance(levels, list) or not levels:
        check.fail(f"'levels' must be a non-empty list, got {shown(levels)}")
    finest = check.mapping(levels[0], "levels[0]")
    level_cd = check.number(finest.get("cd"), "levels[0].cd", optional=True)
    gci = study.get("grid_convergence")
    unused = f"mesh study {path} not used"
    if gci is None:
        return None, f"{unused}: fewer than three of its levels finished"
    check.mapping(gci, "grid_convergence")
    if not check.flag(check.entry(gci, "valid", "grid_convergence"), "grid_convergence.valid"):
        convergence = gci.get("convergence") if isinstance(gci.get("convergence"), str) else "not monotonic"
        return None, f"{unused}: {convergence} convergence, no error estimate"
    if level_cd is None or abs(level_cd - cd) > STUDY_CD_REL_TOL * abs(cd):
        return None, (f"{unused}: it recorded C_d {level_cd!r} for this case, which now reads {cd!r} "
                      "(run again after the study)")
    fine = check.number(check.entry(gci, "gci_fine", "grid_convergence"), "grid_convergence.gci_fine",
                        nonnegative=True)
    return fine, f"gci {path}"


def _y_plus(case: Path) -> dict | None:
    """y+ on the body (:func:`cfd_cases.wall.y_plus`); a malformed file is the case's fault."""
    try:
        return y_plus(case)
    except ForceFileError as exc:
        raise RecordFileError(exc.path or case / "postProcessing", f"the y+ file cannot be read: {exc}",
                              "case") from None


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
        # A tunnel cut at mirror planes holds 1/2 or 1/4 of the body.
        drag_mean *= 2 ** len((record.tunnel or {}).get("symmetry_planes", []))
    return {"cd": cd_mean, "cd_window_std": cd_std, "drag_N": drag_mean, "cd_last": float(history.cd[-1])}


#: The figures of a summary line, in order: the result's key and how it is written.
SUMMARY_FIGURES = (("cd", "C_d {:.4g}"), ("torque_Nm", "torque {:.4g} N m"), ("iterations", "{} iterations"), ("cells", "{:,} cells"),
                   ("wall_time_s", "{:.0f} s"))


def largest_residual(result: dict) -> str | None:
    """The largest latest initial residual of a result and its field (``Ux 2.1e-05``), or None."""
    residuals = {k: v for k, v in (result.get("residuals") or {}).items() if v is not None}
    if not residuals:
        return None
    name = max(residuals, key=residuals.get)
    return f"{name} {residuals[name]:.2g}"


def summary_line(result: dict, label: str) -> str:
    """One line on a finished case (a :func:`case_result` or the study's entry):
    ``label`` (such as ``case a.1``), its status, C_d, iterations, cells,
    seconds and largest residual, then why it did not converge; or why it failed."""
    status = str(result.get("status")).replace("_", " ")
    if result.get("status") == CaseState.FAILED:
        return f"{label} failed: {result.get('reason') or 'no reason recorded'}"
    parts = [form.format(result[key]) for key, form in SUMMARY_FIGURES if result.get(key) is not None]
    residual = largest_residual(result)
    if residual is not None:
        parts.append(f"largest residual {residual}")
    line = f"{label} {status}" + (f": {', '.join(parts)}" if parts else "")
    if result.get("status") == CaseState.NOT_CONVERGED and result.get("reason"):
        line += f"; {result['reason']}"
    return line
