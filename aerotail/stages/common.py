"""What every stage of a study shares: its progress and its stamps."""

from __future__ import annotations

from enum import StrEnum
from pathlib import Path

from geomtools.records import RecordFileError, Schema, read_record, write_record

__all__ = ["STAGE_SCHEMA", "Outcome", "StudyProgress", "stage_current", "write_stamp"]

#: Schema of a stage's stamp (``gears/stage.json``, ``prints/stage.json``,
#: ``cases/NAME/study_inputs.json``): the hash of the inputs it was made from.
STAGE_SCHEMA = Schema("aerotail-study-stage", 1)


class Outcome(StrEnum):
    """How a design, a study's case entry or a stage ended, beside the case
    states of :class:`cfd_cases.records.CaseState` that a case entry also takes."""

    #: Made by this run.
    BUILT = "built"
    #: Kept: an earlier run made it from the same inputs.
    CURRENT = "current"
    #: Could not be made; the entry holds the reason.
    FAILED = "failed"
    #: A case handed to Slurm and not finished yet.
    SUBMITTED = "submitted"
    #: A ranking row with a C_d that is not from this study's CFD.
    OK = "ok"
    #: The print stage wrote and checked its parts.
    DONE = "done"


class StudyProgress:
    """What a study tells its caller while it runs (the CLI draws bars from it)."""

    def stage(self, name: str, total: int | None) -> None:
        """A stage starts, with ``total`` steps (None: unknown)."""

    def step(self, description: str) -> None:
        """One step of the current stage is done."""

    def detail(self, description: str) -> None:
        """What the current step is doing (CFD iterations)."""


def write_stamp(path: Path, record: dict) -> dict:
    """Write a stage's stamp; ``record`` holds ``inputs_sha256`` and what the stage keeps."""
    return write_record(path, STAGE_SCHEMA, record)


def stage_current(stamp: Path, digest: str) -> dict | None:
    """The stamp at ``stamp`` if it was made from ``digest``; None when it is
    missing, unreadable or of other inputs (the stage is then redone)."""
    try:
        record = read_record(stamp, STAGE_SCHEMA)
    except RecordFileError:
        return None
    return record if record.get("inputs_sha256") == digest else None
