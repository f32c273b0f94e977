"""What every stage of a study shares: its inputs, its result's form, its
progress and its stamps."""

from __future__ import annotations

import copy
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import Any, Protocol

from aerotail.study_spec import StudySpec
from geomtools.cores import CorePool
from geomtools.records import RecordFileError, Schema, read_record, write_record

__all__ = ["STAGE_SCHEMA", "Stage", "StageInputs", "StageProgress", "StageResult", "StudyProgress", "frozen", "plain",
           "stage_current", "write_stamp"]

#: Schema of a stage's stamp (``gears/stage.json``, ``prints/stage.json``,
#: ``cases/NAME/study_inputs.json``): the hash of the inputs it was made from.
STAGE_SCHEMA = Schema("aerotail-study-stage", 1)


class StudyProgress:
    """What a study tells its caller while it runs (the CLI draws bars from it).

    Stages may run at the same time, and a stage's items in threads of their
    own: each stage reports through the :class:`StageProgress` that
    :meth:`stage` returns, which may be called from any thread.
    """

    def stage(self, name: str, total: int | None) -> "StageProgress":
        """A stage starts, with ``total`` steps (None: unknown); its progress."""
        return StageProgress(self, name)

    def step(self, description: str) -> None:
        """One step of a stage is done."""

    def detail(self, description: str) -> None:
        """What a step is doing (CFD iterations)."""


@dataclass(frozen=True)
class StageProgress:
    """One stage's progress: told to its :class:`StudyProgress`."""

    owner: StudyProgress
    name: str

    def step(self, description: str) -> None:
        self.owner.step(description)

    def detail(self, description: str) -> None:
        self.owner.detail(description)


@dataclass(frozen=True)
class StageInputs:
    """What every stage is given: the checked study, its folder, whether
    designs get preview pictures, and where progress goes."""

    spec: StudySpec
    out: Path
    preview: bool = True
    progress: StudyProgress = StudyProgress()
    #: The machine's cores, shared by the stages that run side by side.
    cores: CorePool = field(default_factory=CorePool)


class StageResult(Protocol):
    """What a stage returns: frozen, its section of ``study.json`` and back,
    and the warnings the study lists for it."""

    def to_record(self) -> Any: ...

    def warnings(self) -> list[str]: ...


@dataclass(frozen=True)
class Stage:
    """One entry of the study's list of stages.

    ``run(inputs, *needed)`` is called with the :class:`StageInputs` and the
    results of the stages named in ``needs``, in that order; its result is
    the study's section ``key`` and its time is reported as ``label``.
    """

    key: str
    label: str
    run: Callable[..., StageResult]
    needs: tuple[str, ...] = ()
    #: Run in a thread beside the main chain (:mod:`aerotail.stages.graph`).
    alongside: bool = False
    #: Stages to wait for without taking their results: a stage of Python
    #: work waits for the main chain's Python work, and runs beside the
    #: external programs the chain then waits on.
    after: tuple[str, ...] = ()


def frozen(record: Mapping | None) -> Mapping:
    """A read-only copy of a section's plain data."""
    return MappingProxyType(copy.deepcopy(dict(record or {})))


def plain(value: Any) -> Any:
    """``value`` with every read-only mapping made a dict again (for records)."""
    if isinstance(value, Mapping):
        return {key: plain(item) for key, item in value.items()}
    if isinstance(value, (list, tuple)):
        return [plain(item) for item in value]
    return value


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
