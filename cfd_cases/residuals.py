"""Initial residuals of a run: from its solverInfo/residuals output or its solver log."""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np

from cfd_cases.tables import COMPONENTS, ForceFileError, Series, function_object_dir, read_function_object

__all__ = ["read_residuals", "solver_log_residuals"]

#: Function object names tried by :func:`read_residuals` after the one asked for.
RESIDUAL_OBJECTS = ("solverInfo", "residuals")

_LOG_TIME = re.compile(r"^Time = ([-+0-9.eE]+)s?\s*$")
_LOG_SOLVE = re.compile(
    r"Solving for ([\w.:]+), Initial residual = (\([^)]*\)|[^,\s]+), "
    r"Final residual = (\([^)]*\)|[^,\s]+), No Iterations (\d+)")


def read_residuals(case_dir, name: str = "solverInfo") -> Series | None:
    """Initial residuals per field and iteration, from the case's function objects.

    Reads ``postProcessing/<name>``, else ``solverInfo``, else ``residuals``.
    ``solverInfo.dat`` (ESI v1906 and on) holds ``<field>_initial`` columns,
    returned under the field's name (``Ux``, ``p``...); ``residuals.dat``
    (``residuals`` object of openfoam.org and of ESI before v1906) holds the
    initial residuals under the field names already, ``N/A`` read as NaN.

    Returns
    -------
    Series or None
        Columns ``Time`` and one per field component; None when the case has
        none of these objects' output.
    """
    for candidate in dict.fromkeys((name, *RESIDUAL_OBJECTS)):
        if not function_object_dir(case_dir, candidate).is_dir():
            continue
        series = read_function_object(case_dir, candidate, text_as_nan=True)
        initial = [c for c in series.columns[1:] if c.endswith("_initial")]
        if not initial:
            return series
        keep = [0] + [series.columns.index(c) for c in initial]
        names = ("Time", *(c.removesuffix("_initial") for c in initial))
        return Series(names, series.data[:, keep], series.header, series.sources)
    return None


def _residual_values(text: str) -> list[float]:
    return [float(v) for v in text.strip("()").split()]


def solver_log_residuals(log_path) -> dict[str, np.ndarray]:
    """Initial residuals per field from a solver log, one value per ``Time =`` step.

    Parses lines ``<solver>:  Solving for Ux, Initial residual = 0.12, Final
    residual = ..., No Iterations 3``.  When a field is solved several times in
    a step (pressure correctors) the first solve's initial residual is kept; a
    field not solved in a step is NaN there.  A vector residual ``(a b c)``
    gives one entry per component (``U`` -> ``Ux Uy Uz``).

    Returns
    -------
    dict of str to (steps,) float ndarray
        Key ``"Time"`` holds the step times; the others are the fields in the
        order they first appear.

    Raises
    ------
    ForceFileError
        When the log cannot be read or holds no ``Time =`` line.
    """
    path = Path(log_path)
    try:
        text = path.read_text(encoding="utf-8", errors="replace")
    except OSError as exc:
        raise ForceFileError(path, None, f"cannot be read ({exc.strerror})") from exc
    times: list[float] = []
    steps: list[dict[str, float]] = []
    fields: dict[str, None] = {}
    for line in text.splitlines():
        match = _LOG_TIME.match(line)
        if match:
            times.append(float(match.group(1)))
            steps.append({})
            continue
        if not steps:
            continue
        match = _LOG_SOLVE.search(line)
        if not match:
            continue
        name, values = match.group(1), _residual_values(match.group(2))
        if len(values) == 1:
            named = {name: values[0]}
        else:
            suffixes = COMPONENTS.get(len(values), tuple(str(k) for k in range(len(values))))
            named = {name + s: v for s, v in zip(suffixes, values)}
        for key, value in named.items():
            fields.setdefault(key)
            steps[-1].setdefault(key, value)
    if not times:
        raise ForceFileError(path, None, "no 'Time = ...' line: not a solver log")
    result = {"Time": np.asarray(times, dtype=float)}
    for key in fields:
        result[key] = np.array([step.get(key, math.nan) for step in steps], dtype=float)
    return result
