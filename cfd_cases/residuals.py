"""Initial residuals of a run: from its solverInfo/residuals output or its solver log."""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np

from cfd_cases.tables import COMPONENTS, ForceFileError, Series, function_object_dir, read_function_object

__all__ = ["LatestResiduals", "read_residuals", "solver_log_residuals"]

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


def _solved(line: str) -> dict[str, float]:
    """The initial residual of each field a ``Solving for`` line names (one per component), or {}."""
    match = _LOG_SOLVE.search(line)
    if not match:
        return {}
    name, values = match.group(1), _residual_values(match.group(2))
    if len(values) == 1:
        return {name: values[0]}
    suffixes = COMPONENTS.get(len(values), tuple(str(k) for k in range(len(values))))
    return {name + s: v for s, v in zip(suffixes, values)}


class LatestResiduals:
    """The latest initial residual of each field of a solver log, read as the log grows.

    Only complete lines are read (the solver may be half-way through one).
    A field solved several times in a step (pressure correctors) counts by
    its first solve there, as in :func:`solver_log_residuals`; a field keeps
    its value from the last step that solved it.

    Attributes
    ----------
    latest : dict of str to float
        Field (``Ux``, ``p``, ``k``...) to its latest initial residual, in
        the order the fields first appear.
    steps : int
        ``Time =`` lines read.
    """

    def __init__(self, log_path):
        self.path = Path(log_path)
        self.latest: dict[str, float] = {}
        self.steps = 0
        self._offset = 0
        self._partial = b""
        self._seen: set[str] = set()

    def read(self) -> dict[str, float]:
        """Read what was added since the last call; :attr:`latest` (empty while the log is not there)."""
        try:
            with self.path.open("rb") as handle:
                handle.seek(self._offset)
                chunk = handle.read()
        except OSError:
            return self.latest
        self._offset += len(chunk)
        lines = (self._partial + chunk).split(b"\n")
        self._partial = lines.pop()
        for raw in lines:
            line = raw.decode(errors="replace")
            if _LOG_TIME.match(line):
                self.steps += 1
                self._seen = set()
                continue
            if not self.steps:
                continue
            for key, value in _solved(line).items():
                if key not in self._seen:
                    self._seen.add(key)
                    self.latest[key] = value
        return self.latest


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
        for key, value in _solved(line).items():
            fields.setdefault(key)
            steps[-1].setdefault(key, value)
    if not times:
        raise ForceFileError(path, None, "no 'Time = ...' line: not a solver log")
    result = {"Time": np.asarray(times, dtype=float)}
    for key in fields:
        result[key] = np.array([step.get(key, math.nan) for step in steps], dtype=float)
    return result
