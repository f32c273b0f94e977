"""What a gear search leaves in its folder: ``candidates.csv``, ``search.json`` and ``best/``.

The tables are rewritten from the journal after every finished trial (each
file atomically), so a search stopped at any moment leaves the record of
what it did.  ``best/`` is the best feasible pair built again from its
variables and written by :func:`gears.pair.write_pair`, exactly as ``gears
build`` writes a pair, so ``gears simulate --pair DIR/best`` and ``gears
strength DIR/best`` read it.
"""

from __future__ import annotations

import csv
import io
import json
from pathlib import Path

from design_search.gear_search import GEAR_SEARCH_SCHEMA, GearSearch, Verdict, evaluate_point
from design_search.gear_space import VARIABLES
from design_search.optimiser import Search, TrialRecord
from gears.pair import MESH_CHECK_FILE, write_pair
from geomtools.atomic import atomic_write_text
from geomtools.errors import InfeasibleDesign
from geomtools.records import write_record

__all__ = ["RESULT_COLUMNS", "best_trial", "candidate_rows", "write_best", "write_tables"]

#: Columns of ``candidates.csv`` after ``trial`` and the variables (SI, angles in degrees where named).
RESULT_COLUMNS = ("g0", "slope_per_rad", "face_width_m", "module_m", "verdict", "min_safety_factor",
                  "safety_at_max_width", "weakest_tooth", "weakest_theta_deg", "jump_as_cut_m", "jump_designed_m",
                  "jump_as_cut_rel", "liftoff_as_cut", "peak_output_force_as_cut_N",
                  "peak_output_force_designed_N", "score", "working_from_deg", "working_to_deg",
                  "working_range_deg", "turn_deg", "range_start_cause", "range_start_deg", "range_end_cause",
                  "range_end_deg", "pitch_working_from_deg", "pitch_working_to_deg", "tooth_limits",
                  "undercut_driving", "undercut_driven", "pointed_driving", "pointed_driven", "backlash_min_m",
                  "backlash_max_m", "status", "counted", "reason", "seconds", "retry_of")
#: The file in the folder naming the trial ``best/`` was built from.
BEST_KEY = "best_trial"


def _value(row: TrialRecord, key: str):
    if key in VARIABLES:
        return row.params.get(key, row.attrs.get(key))
    if key == "status":
        return row.status
    if key == "counted":
        return row.counted
    if key == "reason":
        return row.attrs.get("reason") or row.attrs.get("interrupted") or row.attrs.get("note")
    return row.attrs.get(key)


def candidate_rows(search: GearSearch, records: list[TrialRecord]) -> list[dict]:
    """One row a trial: ``trial``, every variable (the fixed ones too), the results."""
    fixed = search.space.point({}) if _all_fixed(search) else None
    rows = []
    for r in records:
        row = {"trial": r.number}
        for key in VARIABLES:
            value = _value(r, key)
            if value is None:
                span = search.space.ranges.get(key)
                if span is not None and span[0] == span[1]:
                    value = span[0]
                elif key == "pressure_angle_deg" and len(search.space.choices[key]) == 1:
                    value = search.space.choices[key][0]
                elif fixed is not None:
                    value = getattr(fixed, key)
            row[key] = value
        row.update({key: _value(r, key) for key in RESULT_COLUMNS})
        rows.append(row)
    return rows


def _all_fixed(search: GearSearch) -> bool:
    return all(low == high for low, high in search.space.ranges.values()) and \
        len(search.space.choices["pressure_angle_deg"]) == 1


def _csv(rows: list[dict]) -> str:
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=["trial", *VARIABLES, *RESULT_COLUMNS], lineterminator="\n")
    writer.writeheader()
    for row in rows:
        writer.writerow({k: ("" if v is None else (f"{v:.10g}" if isinstance(v, float) else v))
                         for k, v in row.items()})
    return buffer.getvalue()


def best_trial(records: list[TrialRecord]) -> TrialRecord | None:
    """The complete feasible trial of the highest as-cut jump, or None."""
    feasible = [r for r in records if r.status == "complete" and r.values
                and r.attrs.get("verdict") == Verdict.FEASIBLE]
    return max(feasible, key=lambda r: (r.values[0], -r.number)) if feasible else None


def _summary(row: TrialRecord | None) -> dict | None:
    if row is None:
        return None
    return {"trial": row.number, "params": row.params,
            **{key: row.attrs.get(key) for key in RESULT_COLUMNS if key in row.attrs}}


def _search_record(search: GearSearch, found: Search, budget: int, records: list[TrialRecord],
                   best_folder: str | None) -> dict:
    counts: dict[str, int] = {}
    verdicts: dict[str, int] = {}
    for r in records:
        counts[r.status] = counts.get(r.status, 0) + 1
        verdict = r.attrs.get("verdict")
        if verdict:
            verdicts[verdict] = verdicts.get(verdict, 0) + 1
    best = best_trial(records)
    seconds = [r.seconds for r in records if r.seconds is not None]
    return {"signature": found.signature, "budget": budget, "counted": sum(1 for r in records if r.counted),
            "trials": counts, "verdicts": verdicts, "storage": found.storage_url or "search.journal",
            "objective": "jump_as_cut_m (maximised; weak teeth score it less "
                         "1000 m, pairs not built or not meshing fail)",
            "trial_seconds_total": sum(seconds), "best": _summary(best), BEST_KEY: best.number if best else None,
            "best_folder": best_folder,
            "files": {"candidates": "candidates.csv", "search": "search.json",
                      **({"best": best_folder} if best_folder else {})}}


def write_tables(search: GearSearch, found: Search, budget: int, out: Path, best_folder: str | None = None) -> dict:
    """Rewrite ``candidates.csv`` and ``search.json``; the record of ``search.json``."""
    records = found.records()
    best = best_trial(records)
    if best_folder is None and best is not None and _best_is(out, best.number):
        best_folder = "best"
    atomic_write_text(out / "candidates.csv", _csv(candidate_rows(search, records)))
    return write_record(out / "search.json", GEAR_SEARCH_SCHEMA,
                        _search_record(search, found, budget, records, best_folder))


def _best_is(out: Path, number: int) -> bool:
    """Whether ``out/best`` already holds the pair of trial ``number``."""
    try:
        record = json.loads((out / "search.json").read_text())
    except (OSError, ValueError):
        return False
    return record.get(BEST_KEY) == number and record.get("best_folder") == "best" and \
        (out / "best" / MESH_CHECK_FILE).is_file()


def write_best(search: GearSearch, found: Search, budget: int, out: Path, pictures: bool = False,
               progress=None) -> dict:
    """Build the best feasible pair again and write it into ``out/best`` (as ``gears build``); the tables too.

    Raises
    ------
    InfeasibleDesign
        When the pair built again is not the one the trial measured (another
        verdict or jump): the code or the folder changed under the search.
    """
    records = found.records()
    best = best_trial(records)
    if best is None:
        return write_tables(search, found, budget, out)
    if not _best_is(out, best.number):
        result = evaluate_point(search, search.space.point(best.params))
        jump = best.attrs.get("jump_as_cut_m")
        if result.verdict != Verdict.FEASIBLE or result.pair is None or jump is None or \
                abs(result.attrs["jump_as_cut_m"] - jump) > 1e-9 * max(1.0, abs(jump)):
            raise InfeasibleDesign(f"trial {best.number} built again gives {result.verdict} and an as-cut jump of "
                                   f"{result.attrs.get('jump_as_cut_m')} m, not the {jump} m it measured")
        write_pair(result.pair, out / "best", pictures=pictures, progress=progress)
    return write_tables(search, found, budget, out, best_folder="best")
