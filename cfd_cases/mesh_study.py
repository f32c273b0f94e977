"""Mesh independence of a case: the same case on systematically coarsened meshes.

The given case is the finest mesh.  Level ``i`` (1 the finest) has every cell
size, base, body and wake alike, ``ratio^(i-1)`` times larger: only the base
cell count per reference length changes, the refinement levels stay.  Each
level is a sibling case folder ``<case>-mesh<i>`` written from the same
body, run, and read back (a sibling that holds anything but a case is
refused, never overwritten); C_d on the three meshes gives the observed order
and Roache's grid convergence index (:mod:`cfd_cases.gci`).
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

from cfd_cases.gci import grid_convergence
from cfd_cases.plots import mesh_study_plot
from cfd_cases.records import CASE_FILE, MESH_STUDY_FILE, MESH_STUDY_SCHEMA, CaseRecord
from cfd_cases.results import case_result
from cfd_cases.runner import run_case
from cfd_cases.spec import SETTING_RANGES, CfdCaseSpec
from cfd_cases.writer import write_case
from geomtools.errors import InvalidDesign
from geomtools.export import read_stl
from geomtools.records import RecordFileError, write_record
from geomtools.validate import require_count


#: Meshes a study may have (the case itself and its coarser copies).
LEVELS_RANGE = (3, 6)
#: Cell-size ratios between neighbouring levels, ends excluded / included:
#: Celik et al. ask for more than 1.1 (closer meshes give differences
#: drowned by iteration error); beyond 2 the coarse levels lose the body.
RATIO_RANGE = (1.1, 2.0)


def level_folder(case: Path, level: int) -> Path:
    """The folder of level ``level`` (2 and on) of a study of ``case``: its sibling ``<case>-mesh<level>``."""
    here = case if case.name not in ("", ".", "..") else case.resolve()
    return here.parent / f"{here.name}-mesh{level}"


def level_cases(case_dir, levels: int = 3, ratio: float = 1.5) -> list[Path]:
    """Write the coarser siblings of a case and return all levels, finest first.

    Raises
    ------
    InvalidDesign
        On ``levels`` or ``ratio`` out of :data:`LEVELS_RANGE` and
        :data:`RATIO_RANGE`, or when the coarsest level would leave the
        range of ``base_cells_per_length``; a
        :class:`~geomtools.records.RecordFileError` for a broken case;
        on ``out`` when a sibling folder holds something other than a case.
    """
    require_count("levels", levels, "the number of meshes of a study (at least 3 for a grid convergence index)",
                  *LEVELS_RANGE)
    low, high = RATIO_RANGE
    if isinstance(ratio, bool) or not isinstance(ratio, (int, float)) or not low < ratio <= high:
        raise InvalidDesign("ratio", f"the refinement ratio must exceed {low:g} (Celik et al.) and be at most "
                                     f"{high:g}, got {ratio!r}")
    case = Path(case_dir)
    record = CaseRecord.from_record(case)
    mesh = record.mesh
    coarsest = mesh.base_cells_per_length / ratio ** (levels - 1)
    least = SETTING_RANGES["base_cells_per_length"][0]
    if coarsest < least:
        raise InvalidDesign("levels", f"level {levels} would have {coarsest:.3g} base cells per reference length "
                                      f"({mesh.base_cells_per_length:g} / {ratio:g}^{levels - 1}), fewer than "
                                      f"{least:g}: use fewer levels or a smaller ratio")
    body = read_stl(case / "constant" / "triSurface" / "body.stl", "m", field="case")
    folders = [case]
    for level in range(2, levels + 1):
        coarse = mesh.refined(1 / ratio ** (level - 1))
        spec = replace(record.spec(), name=f"{record.name}-mesh{level}", mesh=coarse)
        folder = level_folder(case, level)
        if not _holds(folder, spec):
            write_case(spec, body, folder, overwrite=True)
        folders.append(folder)
    return folders


def _holds(folder: Path, spec: CfdCaseSpec) -> bool:
    """``folder`` holds the case of ``spec`` already (a broken record counts as not)."""
    if not (folder / CASE_FILE).is_file():
        return False
    try:
        return CaseRecord.from_record(folder).inputs == spec.to_record()
    except RecordFileError:
        return False


def run_mesh_study(case_dir, levels: int = 3, ratio: float = 1.5, n_procs: int | None = None,
                   on_progress=None, on_level=None) -> dict:
    """Run every level (finished ones are not rerun) and write ``mesh_study.json`` and a plot.

    ``on_progress(level, step, iteration, cap)`` is told what a level's run
    is doing; ``on_level(row)`` gets each level's row as it finishes.

    Returns
    -------
    dict
        Per level: cells, C_d, status, wall time; and the grid convergence of
        the three finest levels that finished.
    """
    case = Path(case_dir)
    folders = level_cases(case, levels, ratio)
    rows = []
    for index, folder in enumerate(folders, start=1):
        outcome = run_case(folder, n_procs=n_procs,
                           on_progress=(lambda step, it, cap, i=index: on_progress(i, step, it, cap))
                           if on_progress else None)
        result = case_result(folder)
        rows.append({"level": index, "case": str(folder), "status": outcome.status,
                     "cells": result.get("cells"), "cd": result.get("cd"),
                     "cd_window_std": result.get("cd_window_std"), "iterations": result.get("iterations"),
                     "wall_time_s": result.get("wall_time_s"), "reason": result.get("reason")})
        if on_level is not None:
            on_level(rows[-1])
    usable = [r for r in rows if r["cd"] is not None and r["cells"]]
    study = {"case": str(case), "ratio": ratio, "levels": rows}
    if len(usable) >= 3:
        finest = usable[:3]
        gci = grid_convergence([r["cells"] for r in finest], [r["cd"] for r in finest])
        study["grid_convergence"] = {
            "observed_order": gci.observed_order, "cd_extrapolated": gci.extrapolated,
            "gci_fine": gci.gci_fine, "gci_coarse": gci.gci_coarse,
            "asymptotic_ratio": gci.asymptotic_ratio, "convergence": gci.converging,
            "valid": gci.converging == "monotonic"}
        if gci.converging != "monotonic":
            study["grid_convergence"]["note"] = (
                f"{gci.converging} convergence: the differences between meshes do not shrink "
                "monotonically, so the observed order, the extrapolate and the GCI are formal "
                "numbers only, not an error estimate")
        plot = case / "mesh_study.png"
        mesh_study_plot([r["cells"] for r in usable], [r["cd"] for r in usable], gci, plot)
        study["plot"] = str(plot)
    else:
        study["grid_convergence"] = None
        study["note"] = "fewer than three levels finished: no grid convergence index"
    write_record(case / MESH_STUDY_FILE, MESH_STUDY_SCHEMA, study)
    return study
