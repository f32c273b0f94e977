"""A rotor case's result: the torque about its axis, from its moment files.

The ``forces`` object writes the moment about ``CofR`` (the origin, on the
axis); the moment about the axis is its projection on the axis.  A drag
torque opposes the spin: for omega > 0 about the axis the projection is
negative.  ``torque_Nm`` is reported positive when it opposes the spin,
whatever the sign of omega; ``moment_about_axis_Nm`` keeps the sign
OpenFOAM gives.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from cfd_cases.forces import window_stats
from cfd_cases.records import CaseState, CaseStatus, RotorRecord, read_case_record
from cfd_cases.results import case_result, mesh_summary, status_figures
from cfd_cases.spec import model_cd_error, model_error_text
from cfd_cases.tables import ColumnNotFound, ForceFileError, Series, function_object_dir, read_function_object
from cfd_cases.wall import y_plus
from geomtools.records import RecordFileError

__all__ = ["PRESET_TORQUE_UNCERTAINTY", "any_case_result", "moment_history", "opposing_torque", "rotor_result"]

#: Relative numerical uncertainty of a tail case's torque on each preset's
#: mesh.  Measured by ``python benchmarks/tail_cfd.py --what mesh-study`` on
#: rig design a.2 (docs/tail-cfd.md): base cells of D/1.54,
#: D/2 (ci) and D/2.6 read 13.225, 13.879 and 13.679 mN m, which oscillates,
#: so, as for the tunnel's plate, the band is the safety factor 1.25 times
#: half the range of the three levels: 0.409 mN m, 2.95 % of the ci level's
#: torque and 2.99 % of the finest.  ``standard`` and ``accurate`` are finer
#: than any level measured and take the finest level's band, not one of
#: their own.
PRESET_TORQUE_UNCERTAINTY: dict[str, float] = {"ci": 0.030, "standard": 0.030, "accurate": 0.030}

#: Moment tables of a ``forces`` object, in the layouts of :mod:`cfd_cases.tables`.
MOMENT_TABLES = ("moment", "moments")


def _total(series: Series) -> np.ndarray:
    if all(series.has(f"total_{c}") for c in "xyz"):
        return np.column_stack([series.column(f"total_{c}") for c in "xyz"])
    parts = [part for part in ("pressure", "viscous", "porous") if series.has(f"{part}_x")]
    if "pressure" not in parts or "viscous" not in parts:
        raise ColumnNotFound(series._where(), None, f"no total_x/y/z nor pressure_* and viscous_* columns; "
                                                   f"columns are: {', '.join(series.columns)}")
    return sum(np.column_stack([series.column(f"{part}_{c}") for c in "xyz"]) for part in parts)


def moment_history(case_dir, name: str, axis) -> tuple[np.ndarray, np.ndarray]:
    """Times and the moment about ``axis`` (N m, OpenFOAM's sign) of ``forces`` object ``name``.

    Raises
    ------
    ForceFileError
        When the object wrote nothing or its moment table is malformed.
    """
    if not function_object_dir(case_dir, name).is_dir():
        raise ForceFileError(Path(case_dir) / "postProcessing" / name, None, "no output of this forces object")
    series = read_function_object(case_dir, name, preference=MOMENT_TABLES, strict=True)
    return np.asarray(series.time, float), _total(series) @ np.asarray(axis, float)


def opposing_torque(moment_about_axis, omega: float):
    """The moment about the axis as the torque opposing a spin ``omega`` (positive for drag)."""
    return -np.sign(omega) * np.asarray(moment_about_axis, float)


def rotor_result(case_dir) -> dict:
    """The figures of one rotor case, SI with the unit in each key.

    ``torque_Nm`` (opposing the spin), ``moment_about_axis_Nm`` and
    ``power_W`` (torque times |omega|) are means over the stopping window,
    ``torque_window_std_Nm`` the spread there.  ``parts`` gives each part's
    torque on the same window.  ``torque_uncertainty_Nm`` adds the preset's
    measured relative band (:data:`PRESET_TORQUE_UNCERTAINTY`) times the
    torque and the window spread in quadrature; without a band it is the
    window spread alone and ``torque_uncertainty_source`` says so.

    Raises
    ------
    RecordFileError
        For a broken ``case.json`` or ``status.json``, or a finished case
        whose moment files are missing or malformed.
    """
    case = Path(case_dir)
    record = RotorRecord.from_record(case)
    status = CaseStatus.from_record(case)
    state = status.state
    omega = record.omega_rad_per_s
    result = {"case": str(case), "name": record.name, "kind": "rotor", "status": state, "preset": record.preset,
              "omega_rad_per_s": omega, "axis": list(record.axis), "tip_radius_m": record.tip_radius_m,
              "iterations": status.iterations, "wall_time_s": status.wall_time_s,
              "openfoam_time_s": status.openfoam_time_s, "openfoam_version": status.openfoam_version,
              "n_procs": status.n_procs, **mesh_summary(case)}
    for key in ("expected_torque_Nm",):
        if key in record.rotor:
            result[key] = record.rotor[key]
    result.update(status_figures(status))
    if state is CaseState.FAILED:
        result["log"] = str(case / status.log) if status.log else None
    if not state.finished:
        result.update(torque_Nm=None, torque_uncertainty_Nm=None, torque_uncertainty_source=None)
        return result
    window = record.mesh.cd_window
    try:
        _, moment = moment_history(case, "forces", record.axis)
        parts = {name: moment_history(case, forces, record.axis)[1] for name, forces in record.parts.items()}
    except ForceFileError as exc:
        raise RecordFileError(exc.path or case / "postProcessing", f"the status says {state} but the moment "
                              f"files cannot be read: {str(exc).removeprefix(f'{exc.path}').lstrip(', :')}",
                              "case") from None
    if len(moment) == 0:
        raise RecordFileError(case / "postProcessing" / "forces", f"the status says {state} but there is no "
                              "moment history", "case")
    n = min(window, len(moment))
    mean, std = window_stats(moment, n)
    torque = float(opposing_torque(mean, omega))
    result.update(moment_about_axis_Nm=mean, torque_Nm=torque, torque_window_std_Nm=std,
                  torque_last_Nm=float(opposing_torque(moment[-1], omega)), power_W=torque * abs(omega),
                  parts={name: {"torque_Nm": float(opposing_torque(window_stats(values, min(n, len(values)))[0],
                                                                   omega))}
                         for name, values in parts.items()})
    band = PRESET_TORQUE_UNCERTAINTY.get(record.preset)
    # A rotor case adds no wall layers (cfd_cases.rotor): its model error is
    # that of its model without them.
    model = model_cd_error(record.mesh, layers=False) or 0.0
    model_text = model_error_text(record.mesh, layers=False)
    if band is None:
        result["torque_uncertainty_Nm"] = math.hypot(model * abs(torque), std)
        result["torque_uncertainty_source"] = (f"no mesh band: preset {record.preset!r} has no measured "
                                               f"torque band; {model_text}; the window spread")
    else:
        result["torque_uncertainty_Nm"] = math.hypot(band * abs(torque), model * abs(torque), std)
        result["torque_uncertainty_source"] = (f"preset {record.preset} ({band:.1%}); {model_text}; "
                                               "the window spread")
    try:
        result["y_plus"] = y_plus(case)
    except ForceFileError:
        result["y_plus"] = None
    return result


def any_case_result(case_dir) -> dict:
    """:func:`rotor_result` of a rotor case, :func:`cfd_cases.results.case_result` of a tunnel case."""
    if isinstance(read_case_record(case_dir), RotorRecord):
        return rotor_result(case_dir)
    return case_result(case_dir)
