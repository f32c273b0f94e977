"""Reading what the ranking stage ranks from CFD case folders: the one reader
of case folders for :mod:`drag_inducers.ranking`.

``RESULTS`` is one or more of

* a CFD case folder (it holds ``case.json``), or a folder whose direct
  sub-folders are case folders.  A uniform-flow (tunnel) case gives its
  design's C_d and status, from :func:`cfd_cases.results.case_result`, and
  so its C_d uncertainty (a mesh study's GCI or the preset's band).  A tail
  case (``aerotail cfd tail-case``: kind ``aerotail-cfd-rotor-case``) gives
  its design's CFD torque, from :func:`cfd_cases.rotor_results.rotor_result`:
  the torque of the whole tail opposing the spin, its uncertainty, its split
  by part, and the case's omega, DI radius and DI count
  (:class:`~drag_inducers.ranking.rows.TailTorque`).  Either kind takes its
  frame and connection style from the design record ``aerotail cfd case
  --design`` and ``aerotail cfd tail-case --design`` store under the
  top-level ``"design"`` key of ``case.json``, and its name from the case
  name.  Failed and unfinished cases keep their status and are not ranked.
* a results CSV file (:func:`drag_inducers.ranking.inputs.read_results_csv`).

What is refused, always with the case folder or its file at fault: a
``case.json`` or ``status.json`` that is not a JSON object of the expected
fields and types (a truncated file, a list, a missing key, a case state that
is none of :class:`cfd_cases.records.CaseState`), force files that give no
C_d for a finished case, a finished tail case whose moment files cannot be
read or whose torque does not oppose the spin, a design given two C_d or two
tail cases, and a tail case of another frame or connection style than its
design's C_d.  The records are read and checked by :mod:`cfd_cases.records`;
the refusals are worded here from the parts each carries
(:class:`geomtools.records.RecordFileError`), as the ranking has always put
them.

Several ``RESULTS`` are read into one row per design, matched by name
(:func:`drag_inducers.ranking.inputs.merge_rows`).  Every error raises
:class:`~geomtools.errors.InvalidDesign` with the field ``"results"``.
"""

from __future__ import annotations

from pathlib import Path

from cfd_cases.records import ROTOR_KIND, CaseRecord, CaseStatus, RotorRecord, di_placement
from cfd_cases.results import case_result
from cfd_cases.rotor_results import rotor_result
from drag_inducers.ranking.inputs import (RESULTS_FIELD, TailCase, design_frame, input_error, merge_rows,
                                          read_results_csv)
from drag_inducers.ranking.rows import RankRow, TailTorque
from geomtools.errors import AerotailError, InvalidDesign
from geomtools.records import RecordFault, RecordFileError, read_json, shown

__all__ = [
    "read_case",
    "read_cfd_results",
    "read_results",
    "read_tail_case",
    "record_refusal",
]

#: The end of the refusal of a record that lacks a key the ranking reads.
_NOT_WRITTEN = "not a record 'aerotail cfd' wrote"


def record_refusal(exc: RecordFileError, what: str) -> InvalidDesign:
    """A case-record refusal as a ``results`` error, worded from its parts.

    ``what`` names the record (``"case record"``, ``"case status"``).  A JSON
    syntax error is placed at ``file:line``; a fault that has no wording
    here keeps the reader's own reason.
    """
    where, reason = exc.path, exc.reason
    if exc.fault is RecordFault.NOT_JSON and exc.line is not None:
        where, reason = f"{exc.path}:{exc.line}", f"the {what} is not valid JSON ({exc.got}, column {exc.column})"
    elif exc.fault is RecordFault.NOT_TEXT:
        reason = f"the {what} is not text ({exc.got})"
    elif exc.fault is RecordFault.UNREADABLE and exc.got == "a folder":
        reason = f"the {what} is not a regular file (it is a folder)"
    elif exc.fault is RecordFault.NOT_OBJECT and exc.key == "":
        reason = f"the {what} holds {exc.got}, not a JSON object"
    elif exc.fault is RecordFault.MISSING:
        reason = f"no {exc.key}; {_NOT_WRITTEN}"
    elif exc.fault is RecordFault.VALUE:
        reason = f"{exc.key} is {shown(exc.got)}, expected {exc.expected}"
    elif exc.fault is RecordFault.SETTING:
        reason = f"{exc.key} is {shown(exc.got)} ({exc.expected})"
    return input_error(RESULTS_FIELD, where, reason)


def _case_record(case: Path) -> CaseRecord:
    """``case.json`` of a case folder, checked by ``cfd_cases.records``.

    Two refusals are put as the ranking sees them, which needs a look at the
    record as it is: one of no case kind that lacks the keys of a case
    record names them, and one whose ``design`` is no object is a case
    without a design record (named by its case name).
    """
    try:
        return CaseRecord.from_record(case)
    except RecordFileError as exc:
        kind_fault = exc.fault is RecordFault.SCHEMA and exc.key == "kind"
        design_fault = exc.fault is RecordFault.NOT_OBJECT and exc.key == "design"
        raw = read_json(case / "case.json") if kind_fault or design_fault else None
        if isinstance(raw, dict) and kind_fault:
            missing = [key for key in ("kind", "inputs") if key not in raw]
            if missing:
                raise input_error(RESULTS_FIELD, exc.path, ", ".join(f"no {key}" for key in missing)
                                  + f"; {_NOT_WRITTEN}") from exc
        if isinstance(raw, dict) and design_fault:
            inputs = raw.get("inputs")
            name = inputs.get("name") if isinstance(inputs, dict) else None
            raise input_error(RESULTS_FIELD, case,
                              f"case {name if isinstance(name, str) else case.name} has no design record in "
                              f"case.json ('design' holds {exc.got}), so its frame and connection style "
                              "are unknown") from exc
        raise record_refusal(exc, "case record") from exc


def _case_status(case: Path) -> CaseStatus:
    """``status.json`` of a case folder (``pending`` without one), checked by ``cfd_cases.records``."""
    try:
        return CaseStatus.from_record(case)
    except RecordFileError as exc:
        raise record_refusal(exc, "case status") from exc


def read_case(case_dir) -> RankRow:
    """One CFD case folder as a ranking row, ``cd_source`` ``"cfd (<preset> preset)"``.

    Raises
    ------
    InvalidDesign
        Field ``"results"``, naming the case folder or its file, for a
        ``case.json`` or ``status.json`` that is not what ``aerotail cfd``
        writes, a case of no T frame, and a finished case whose force files
        give no C_d or one outside ``(0, MAX_CD]``.
    """
    case = Path(case_dir)
    record = _case_record(case)
    name, preset = record.name, record.preset
    frame, style = design_frame(case, name, record.design)
    _case_status(case)
    try:
        result = case_result(case)
    except (AerotailError, ValueError, IndexError, KeyError, TypeError) as exc:
        # The records were checked above, so this is the solver's output
        # (force files missing or malformed for a finished case).
        raise input_error(RESULTS_FIELD, case, f"case {name}: its results cannot be read: {exc}") from exc
    try:
        return RankRow(design=name, frame=frame, style=style, cd=result.get("cd"),
                       cd_source=f"cfd ({preset} preset)", status=result["status"],
                       reference_area_m2=result["frontal_area_m2"], reason=result.get("reason"),
                       origin=str(case), cd_uncertainty=result.get("cd_uncertainty"),
                       cd_uncertainty_source=result.get("cd_uncertainty_source"))
    except InvalidDesign as exc:
        raise input_error(RESULTS_FIELD, case, str(exc)) from exc


def _is_tail_case(case: Path) -> bool:
    """``case.json`` names a rotor case.  A file that cannot be read as JSON is
    left to the tunnel case's reader, whose refusals the ranking has always used."""
    try:
        raw = read_json(case / "case.json", "case")
    except RecordFileError:
        return False
    return isinstance(raw, dict) and raw.get("kind") == ROTOR_KIND


def read_tail_case(case_dir) -> TailCase:
    """One tail case folder (``aerotail cfd tail-case``): its design and CFD torque.

    Raises
    ------
    InvalidDesign
        Field ``"results"``, naming the case folder or its file, for a
        ``case.json`` or ``status.json`` that is not what ``aerotail cfd``
        writes, a case of no T frame, a finished case whose moment files
        cannot be read, and a torque that does not oppose the spin.
    """
    case = Path(case_dir)
    try:
        record = RotorRecord.from_record(case)
    except RecordFileError as exc:
        raise record_refusal(exc, "case record") from exc
    name = record.name
    frame, style = design_frame(case, name, record.design, "aerotail cfd tail-case --design")
    _case_status(case)
    try:
        result = rotor_result(case)
    except (AerotailError, ValueError, IndexError, KeyError, TypeError) as exc:
        raise input_error(RESULTS_FIELD, case, f"tail case {name}: its results cannot be read: {exc}") from exc
    radius, count = di_placement(record)
    parts = {part: value["torque_Nm"] for part, value in (result.get("parts") or {}).items()}
    try:
        tail = TailTorque(status=str(result["status"]), torque_Nm=result.get("torque_Nm"),
                          uncertainty_Nm=result.get("torque_uncertainty_Nm"),
                          uncertainty_source=result.get("torque_uncertainty_source"), parts_Nm=parts,
                          omega_rad_per_s=record.omega_rad_per_s, di_radius_m=radius, di_count=count,
                          origin=str(case), reason=result.get("reason"), preset=record.preset,
                          rho_kg_per_m3=record.rho_kg_per_m3)
    except InvalidDesign as exc:
        raise input_error(RESULTS_FIELD, case, f"tail case {name}: {exc.args[0] if exc.args else exc}") from exc
    return TailCase(name=name, frame=frame, style=style, tail=tail)

def _folder_cases(folder: Path) -> tuple[list[RankRow], list[TailCase]]:
    """The tunnel cases (as rows) and the tail cases of a CFD results folder:
    the folder itself if it is a case, else its direct sub-folders that are,
    in name order."""
    if not folder.is_dir():
        raise input_error(RESULTS_FIELD, folder, "no such folder")
    if (folder / "case.json").is_file():
        cases = [folder]
    else:
        cases = sorted(p for p in folder.iterdir() if p.is_dir() and (p / "case.json").is_file())
    if not cases:
        raise input_error(RESULTS_FIELD, folder,
                     "no CFD case here: neither it nor any sub-folder holds a case.json")
    rows, tails = [], []
    for case in cases:
        if _is_tail_case(case):
            tails.append(read_tail_case(case))
        else:
            rows.append(read_case(case))
    return rows, tails




def read_cfd_results(folder) -> list[RankRow]:
    """Every case of a CFD results folder (the folder itself if it is a case,
    else its direct sub-folders that are, in name order), one row per design
    (module notes)."""
    return merge_rows(*_folder_cases(Path(folder)))


def _read_one(path) -> tuple[list[RankRow], list[TailCase]]:
    if not str(path).strip():
        raise InvalidDesign(RESULTS_FIELD, "'': empty; name a results CSV file or a CFD results folder")
    path = Path(path)
    if path.is_dir():
        return _folder_cases(path)
    if not path.exists():
        raise input_error(RESULTS_FIELD, path, "no such file or folder")
    if not path.is_file():
        raise input_error(RESULTS_FIELD, path, "is neither a regular file nor a folder; name a results CSV file "
                                          "or a CFD results folder")
    return read_results_csv(path), []


def read_results(*paths) -> list[RankRow]:
    """Rows from each of ``paths`` (CFD results folders and results CSV
    files), one per design, matched by name (module notes)."""
    if not paths:
        raise InvalidDesign(RESULTS_FIELD, "no results given; name a results CSV file or a CFD results folder")
    rows, tails = [], []
    for path in paths:
        found, tail_cases = _read_one(path)
        rows += found
        tails += tail_cases
    return merge_rows(rows, tails)
