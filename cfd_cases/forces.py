"""Drag of a case from its force and coefficient function objects.

The tables are read by :mod:`cfd_cases.tables` (by column name, whatever the
OpenFOAM release); here they become a drag history: ``Cd`` per iteration and
the total force along the drag direction, on the times both tables hold.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from cfd_cases.tables import ColumnNotFound, ForceFileError, Series, function_object_dir, read_function_object

__all__ = ["COEFFICIENT_TABLES", "FORCE_TABLES", "ForceHistory", "force_history", "window_stats"]

#: Tables holding the coefficients, and the forces, in the layouts of :mod:`cfd_cases.tables`.
COEFFICIENT_TABLES = ("coefficient", "forceCoeffs")
FORCE_TABLES = ("force", "forces")


@dataclass(frozen=True, eq=False)
class ForceHistory:
    """Drag coefficient and drag force per written time (iteration, when steady).

    Attributes
    ----------
    time : (n,) float ndarray
        Times present in every table read.
    cd : (n,) float ndarray or None
        The coefficient table's ``Cd`` column; None without a coefficient object.
    drag_N : (n,) float ndarray or None
        Total force on the patches along the unit drag direction, newtons;
        None without a forces object.
    """

    time: np.ndarray
    cd: np.ndarray | None
    drag_N: np.ndarray | None


def _total_force(series: Series) -> np.ndarray:
    """``(rows, 3)`` total force: ``total_*`` or, without it, the sum of the parts."""
    if all(series.has(f"total_{c}") for c in "xyz"):
        return np.column_stack([series.column(f"total_{c}") for c in "xyz"])
    parts = [part for part in ("pressure", "viscous", "porous") if series.has(f"{part}_x")]
    if "pressure" not in parts or "viscous" not in parts:
        raise ColumnNotFound(series._where(), None,
                             f"no total_x/y/z nor pressure_* and viscous_* columns; columns are: "
                             f"{', '.join(series.columns)}")
    return sum(np.column_stack([series.column(f"{part}_{c}") for c in "xyz"]) for part in parts)


def force_history(case_dir, forces_name: str = "forces", coeffs_name: str = "forceCoeffs",
                  drag_dir=(0.0, 0.0, 1.0)) -> ForceHistory:
    """Drag coefficient and drag force of a case, from whichever objects it ran.

    Parameters
    ----------
    case_dir : path-like
        The OpenFOAM case.
    forces_name, coeffs_name : str
        Names of the ``forces`` and ``forceCoeffs`` function objects.
    drag_dir : (3,) float
        Drag direction (normalised here); the force is projected on it.

    Raises
    ------
    ValueError
        When ``drag_dir`` is not a non-zero 3-vector.
    ForceFileError
        When the case has neither object's output, or a table is malformed.
    """
    direction = np.asarray(drag_dir, dtype=float)
    if direction.shape != (3,) or not np.all(np.isfinite(direction)) or not np.linalg.norm(direction) > 0:
        raise ValueError(f"drag_dir must be a non-zero (3,) vector, got {drag_dir!r}")
    direction = direction / np.linalg.norm(direction)
    coeffs = forces = None
    if function_object_dir(case_dir, coeffs_name).is_dir():
        coeffs = read_function_object(case_dir, coeffs_name, preference=COEFFICIENT_TABLES, strict=True)
    if function_object_dir(case_dir, forces_name).is_dir():
        forces = read_function_object(case_dir, forces_name, preference=FORCE_TABLES, strict=True)
    if coeffs is None and forces is None:
        raise ForceFileError(Path(case_dir) / "postProcessing", None,
                             f"neither {forces_name}/ nor {coeffs_name}/ output found")
    cd = drag = None
    if coeffs is not None and forces is not None:
        time, ic, jf = np.intersect1d(coeffs.time, forces.time, return_indices=True)
        cd = coeffs.column("Cd")[ic]
        drag = (_total_force(forces) @ direction)[jf]
    elif coeffs is not None:
        time, cd = coeffs.time, coeffs.column("Cd")
    else:
        time, drag = forces.time, _total_force(forces) @ direction
    return ForceHistory(np.asarray(time, dtype=float), cd, drag)


def window_stats(values, window: int) -> tuple[float, float]:
    """Mean and standard deviation (population, ddof 0) of the last ``window`` values.

    Raises
    ------
    ValueError
        When ``window`` is not a positive integer or there are fewer values.
    """
    values = np.asarray(values, dtype=float)
    if values.ndim != 1:
        raise ValueError(f"values must be a (n,) array, got shape {values.shape}")
    if isinstance(window, bool) or not isinstance(window, (int, np.integer)) or window < 1:
        raise ValueError(f"window must be an integer >= 1, got {window!r}")
    if len(values) < window:
        raise ValueError(f"a window of {window} needs at least {window} values, got {len(values)}")
    tail = values[-window:]
    return float(np.mean(tail)), float(np.std(tail))

