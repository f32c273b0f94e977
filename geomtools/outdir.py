"""The one rule for the folders aerotail writes into.

Every command that writes a folder of results (``--out``) goes through
:func:`claim_folder` before it writes anything, and through
:func:`remove_stale` after it has written:

- the path must name a folder: not empty, not an existing file;
- an absent folder is created (with its parents);
- an existing folder is written into only if it is empty or recognisably the
  same kind of output: it holds the kind's record file (``design.json``,
  ``case.json``, ...), or nothing but names that kind writes (what a run
  killed before its record leaves behind);
- ``overwrite`` empties only such a folder, and never the current directory,
  one of its parents, the home directory or the file-system root;
- after a run, files of the kind that the run did not produce are removed,
  so that no result stands beside a failure it does not belong to.

A refusal is an :class:`~geomtools.errors.InvalidDesign` on field ``out``
whose message names the folder and the reason, so that a command can report
it as one line against its ``--out`` option.
"""

from __future__ import annotations

import os
import shutil
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

from geomtools.errors import InvalidDesign

__all__ = ["OutputKind", "claim_folder", "remove_stale"]

#: How many unrelated names a refusal lists before it says "and N more".
_SHOWN = 3


@dataclass(frozen=True)
class OutputKind:
    """What one kind of output folder holds.

    Parameters
    ----------
    what : str
        The kind in words, for messages ("design folder").
    records : tuple of str
        File names that mark a folder as this kind's output; any one will do.
    owned : tuple of str
        Every top-level name this kind writes (files or sub-folders), records
        included.  Only these are ever removed as stale.
    """

    what: str
    records: tuple[str, ...]
    owned: tuple[str, ...]

    def __post_init__(self) -> None:
        if not self.records or not set(self.records) <= set(self.owned):
            raise ValueError(f"{self.what}: every record file must be among the owned names")

    def is_own(self, name: str) -> bool:
        """``name`` is one this kind writes, or a temporary of an atomic write of one."""
        if name in self.owned:
            return True
        # geomtools.export.atomic_write_* leave ".NAME.<random>" only when
        # killed mid-write.
        return name.startswith(".") and any(name[1:].startswith(own + ".") for own in self.owned)


def _protected(folder: Path) -> str | None:
    """Why ``folder`` may never be emptied, or None."""
    resolved = folder.resolve()
    here = Path.cwd().resolve()
    if resolved == here:
        return "it is the current directory"
    if resolved in here.parents:
        return "it is a parent of the current directory"
    home = Path(os.path.expanduser("~")).resolve()
    if resolved == home:
        return "it is the home directory"
    if resolved == Path(resolved.anchor):
        return "it is the file-system root"
    return None


def claim_folder(path, kind: OutputKind, overwrite: bool = False) -> Path:
    """Check ``path`` against the rule (module notes), create it, and return it.

    Parameters
    ----------
    path : path-like or str
        The folder a command was told to write into.
    kind : OutputKind
        What the command writes.
    overwrite : bool
        Empty an existing folder of this kind first.

    Raises
    ------
    InvalidDesign
        On field ``out``, for an empty path, a file, a folder with other
        content, a protected folder to overwrite, or one that cannot be made
        or written (permissions, a name too long).
    """
    text = os.fspath(path) if not isinstance(path, str) else path
    if not text.strip():
        raise InvalidDesign("out", "the output folder is empty; name a folder")
    folder = Path(text)
    try:
        if folder.exists() and not folder.is_dir():
            raise InvalidDesign("out", f"{folder} exists and is not a folder")
        if folder.is_dir():
            entries = sorted(os.listdir(folder))
            foreign = [name for name in entries if not kind.is_own(name)]
            own = any(name in kind.records for name in entries) or (entries and not foreign)
            if entries and not own:
                shown = ", ".join(foreign[:_SHOWN]) + (f" and {len(foreign) - _SHOWN} more"
                                                      if len(foreign) > _SHOWN else "")
                raise InvalidDesign("out", f"{folder} holds files that are not a {kind.what}'s "
                                           f"({shown}); choose a new or empty folder")
            if entries and overwrite:
                why = _protected(folder)
                if why is not None:
                    raise InvalidDesign("out", f"will not empty {folder}: {why}")
                shutil.rmtree(folder)
        folder.mkdir(parents=True, exist_ok=True)
        if not os.access(folder, os.W_OK | os.X_OK):
            raise InvalidDesign("out", f"{folder} is not writable")
    except OSError as exc:
        raise InvalidDesign("out", f"cannot use {folder} as the output folder: "
                                   f"{exc.strerror or exc}") from None
    return folder


def remove_stale(folder, kind: OutputKind, produced: Iterable[str]) -> list[str]:
    """Remove the names of ``kind`` in ``folder`` that this run did not produce.

    Returns the names removed, sorted.  Names the kind does not own are never
    touched.
    """
    folder = Path(folder)
    keep = set(produced)
    removed = []
    for name in sorted(os.listdir(folder)):
        if name in keep or not kind.is_own(name):
            continue
        target = folder / name
        if target.is_dir() and not target.is_symlink():
            shutil.rmtree(target)
        else:
            target.unlink()
        removed.append(name)
    return removed
