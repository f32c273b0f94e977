"""What the ``aerotail cfd`` commands share: count and path options, and the
checks of the case and batch folders they are given.

A fault is refused in one line naming the option or argument and the value
(exit status 2), before anything is written or run.
"""

from __future__ import annotations

import re
import stat
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import click

from aerotail.cli._common import claimed, design_errors, fail, option_label
from cfd_cases.mesh_study import LEVELS_RANGE
from cfd_cases.records import CASE_FILE
from cfd_cases.slurm import BATCH_FILE
from cfd_cases.slurm import COUNT_RANGES as SLURM_RANGES
from cfd_cases.spec import N_PROCS_RANGE, PRESETS, parse_setting
from cfd_cases.writer import CASE_FOLDER
from geomtools.export import StlFileError
from geomtools.records import RecordFileError

__all__ = ["COUNT_RANGES", "CountType", "PathText", "batch_folder", "case_folder", "claimed_case", "count_help",
           "count_type",
           "output_file", "parse_settings", "path_kind", "preset_default", "record_errors"]

#: Ranges of the count options, ends included.  Cores of a case: the
#: decomposition's limit (``cfd_cases.spec.N_PROCS_RANGE``); cases at once:
#: bounded again by this machine's cores; meshes of a study:
#: ``cfd_cases.mesh_study.LEVELS_RANGE``; Slurm counts:
#: ``cfd_cases.slurm.COUNT_RANGES``.
COUNT_RANGES = {"--np": N_PROCS_RANGE, "--jobs": N_PROCS_RANGE, "--levels": LEVELS_RANGE,
                "--ntasks-per-case": SLURM_RANGES["ntasks_per_case"],
                "--max-parallel": SLURM_RANGES["max_parallel"]}


@contextmanager
def claimed_case(out_dir: Path, overwrite: bool) -> Iterator[Path]:
    """:func:`~aerotail.cli._common.claimed` for the case folder ``out_dir``.

    A folder another command wrote is refused naming it, or emptied when
    ``overwrite``; an earlier case is left to the case writer, which keeps it
    until the new body has passed its checks.  A refused case leaves no
    folder behind.
    """
    with claimed(out_dir, CASE_FOLDER, overwrite and CASE_FOLDER.held_by(out_dir) is None):
        yield out_dir


def preset_default(setting: str) -> str:
    """What the presets (:data:`cfd_cases.spec.PRESETS`) set ``setting`` to, for an option's help:
    ``the preset's, auto`` when they agree, else each preset's value."""
    values = {name: getattr(mesh, setting) for name, mesh in PRESETS.items()}
    if len(set(values.values())) == 1:
        return f"the preset's, {next(iter(values.values()))}"
    return "the preset's: " + ", ".join(f"{value} for {name}" for name, value in values.items())


class CountType(click.types.IntParamType):
    """A whole number within a range, refused in one line otherwise."""

    def __init__(self, low: int, high: int):
        self.low = low
        self.high = high

    def convert(self, value, param, ctx):
        if isinstance(value, int) and not isinstance(value, bool):
            number = value
        else:
            text = str(value).strip()
            if not re.fullmatch(r"[+-]?[0-9]+", text):
                fail(option_label(param), value, f"must be a whole number from {self.low} to {self.high}")
            number = int(text)
        if not self.low <= number <= self.high:
            fail(option_label(param), value, f"must be from {self.low} to {self.high}")
        return number


class PathText(click.ParamType):
    """A path as given, refused when empty (click would read ``''`` as the
    current directory); whether it exists is for the command to say."""

    def __init__(self, what: str):
        self.name = what

    def convert(self, value, param, ctx):
        if isinstance(value, Path):
            return value
        if not str(value).strip():
            fail(option_label(param), value, f"is empty; name a {self.name}")
        return Path(value)


def count_type(option: str) -> CountType:
    """The type of count option ``option``, with its range of :data:`COUNT_RANGES`."""
    return CountType(*COUNT_RANGES[option])


def count_help(option: str, text: str) -> str:
    """``text`` followed by the range of count option ``option``."""
    low, high = COUNT_RANGES[option]
    return f"{text} [{low} to {high}]"


@contextmanager
def record_errors(label: str) -> Iterator[None]:
    """Refuse a broken record file or body STL in the block as one line against ``label``."""
    try:
        yield
    except (RecordFileError, StlFileError) as exc:
        fail(label, str(exc.path), exc.reason)


def path_kind(label: str, path: Path) -> str:
    """``"folder"``, ``"file"`` or ``"missing"`` for ``path``; a path the system
    refuses to look at (a name too long, a folder without permission) is
    refused against ``label``."""
    try:
        mode = path.stat().st_mode
    except (FileNotFoundError, NotADirectoryError):
        return "missing"
    except OSError as exc:
        fail(label, str(path), f"cannot be used ({(exc.strerror or str(exc)).lower()})")
    return "folder" if stat.S_ISDIR(mode) else "file"


def case_folder(label: str, case: Path) -> Path:
    """``case`` if it is a case folder (it holds ``case.json``), else refused against ``label``."""
    kind = path_kind(label, case)
    if kind == "missing":
        fail(label, str(case), "no such folder")
    if kind == "file":
        fail(label, str(case), "is a file, not a case folder")
    if path_kind(label, case / CASE_FILE) != "file":
        fail(label, str(case), f"is not a case folder (no {CASE_FILE})")
    return case


def batch_folder(label: str, batch_dir: Path) -> Path:
    """``batch_dir`` if it holds a ``batch.json``, else refused against ``label``."""
    kind = path_kind(label, batch_dir)
    if kind != "folder":
        fail(label, str(batch_dir), "no such folder" if kind == "missing" else "is a file, not a folder")
    if path_kind(label, batch_dir / BATCH_FILE) != "file":
        fail(label, str(batch_dir), f"holds no {BATCH_FILE}: not a submitted batch")
    return batch_dir


def output_file(label: str, path: Path) -> Path:
    """``path`` if a file can be written there: not a folder, in a folder that is one (or can be made)."""
    if path_kind(label, path) == "folder":
        fail(label, str(path), "is a folder; name the file to write")
    for parent in path.parents:
        kind = path_kind(label, parent)
        if kind == "file":
            fail(label, str(path), f"cannot be written: {parent} is a file, not a folder")
        if kind == "folder":
            break
    return path


def parse_settings(settings) -> dict:
    """``--set NAME=VALUE`` items as typed overrides (the last of a name wins)."""
    values = {}
    for item in settings:
        key, sep, text = item.partition("=")
        if not sep or not key.strip():
            fail("--set", item, "expected NAME=VALUE")
        name = key.strip().replace("-", "_")
        with design_errors({name: f"--set {name}"}):
            values[name] = parse_setting(name, text)
    return values
