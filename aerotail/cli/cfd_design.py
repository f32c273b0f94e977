"""The ``--design`` file of ``aerotail cfd case``: a design record and its body STL.

The record is read by :class:`drag_inducers.design_record.DesignRecord`, the
one reader of ``design.json``; every fault of the record or of its body is
refused here in one line against ``--design``, naming the file and saying
which option would stand in for a missing value.
"""

from __future__ import annotations

from pathlib import Path

from aerotail.cli._common import fail
from aerotail.cli.cfd_options import path_kind
from drag_inducers.design_record import DesignRecord
from geomtools.records import RecordFileError

__all__ = ["read_design"]

#: The option that stands in for each reference value of a record.
_STAND_IN = {"reference_area_m2": "--frontal-area", "reference_length_m": "--ref-length"}


def _hint(exc: RecordFileError) -> str:
    """What the user can give instead, for a refusal of the record."""
    if exc.field in _STAND_IN:
        return f"; give {_STAND_IN[exc.field]}"
    if exc.reason.startswith("is an STL file"):
        return ": give it with --stl (with --frontal-area and --ref-length)"
    return ""


def read_design(path: Path, frontal_area_m2, ref_length_m):
    """The design record at ``path``, its body (metres), its path and the reference area and length.

    Options given on the command line win over the record's values.
    """
    option = "--design"
    shown = str(path)
    kind = path_kind(option, path)
    if kind == "folder":
        hint = f"; give {path / 'design.json'}" if path_kind(option, path / "design.json") == "file" else ""
        fail(option, shown, f"is a folder, not a design record (design.json){hint}")
    if kind == "missing":
        fail(option, shown, "no such file")
    try:
        record = DesignRecord.from_record(path, reference_area_m2=frontal_area_m2,
                                          reference_length_m=ref_length_m)
        body = record.read_body()
    except RecordFileError as exc:
        fail(option, shown, exc.reason + _hint(exc))
    return record.record, body, record.body_path, record.reference_area_m2, record.reference_length_m
