"""y+ on the body, read back from the ``yPlus`` function object.

The wall functions of the k-epsilon cases assume the first cell centre in
the log layer, about 30 < y+ < 300; below about 11 the log law does not hold
and nutkWallFunction switches to the viscous sublayer's nu_t = 0.  Spalding's
law (k-omega SST here) holds at any y+.  The figures go into each case's
result so a user sees whether the mesh suits its wall treatment.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from cfd_cases.tables import ForceFileError, read_function_object
from cfd_cases.writer import YPLUS

__all__ = ["LOG_LAYER_Y_PLUS", "y_plus"]

#: The range of y+ the log-law wall functions are meant for.
LOG_LAYER_Y_PLUS = (30.0, 300.0)


def y_plus(case_dir) -> dict | None:
    """y+ of the body patch at the last time written: ``min``, ``mean`` (over
    its faces, as OpenFOAM averages it) and ``max``; None when the case wrote none.

    Raises
    ------
    ForceFileError
        For a y+ file that is there but malformed.
    """
    case = Path(case_dir)
    if not (case / "postProcessing" / YPLUS).is_dir():
        return None
    try:
        series = read_function_object(case, YPLUS, text_as_nan=True)
    except ForceFileError as exc:
        if exc.nothing_written:
            return None
        raise
    if not len(series.data):
        return None
    row = series.data[-1]
    names = list(series.columns)
    figures = {key: float(row[names.index(col)]) for key, col in (("min", "min"), ("mean", "average"),
                                                                   ("max", "max"))}
    if not all(np.isfinite(v) for v in figures.values()):
        return None
    return figures
