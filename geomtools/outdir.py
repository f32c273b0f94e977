"""The one rule for the folders aerotail writes into.

Every command that writes a folder of results (``--out``) goes through
:func:`claim_folder` before it writes anything, and then writes the run
through :func:`staged_folder` (or, for the kinds that are not staged, into
the folder itself and through :func:`remove_stale` after it has written):

- the path must name a folder: not empty, not an existing file;
- an absent folder is created (with its parents);
- an existing folder is written into only if it is empty or recognisably the
  same kind of output: it holds the kind's record file (``design.json``,
  ``case.json``, ...; where two kinds share a record's name, one whose
  ``schema`` or ``kind`` is this kind's, :attr:`OutputKind.marks`), or
  nothing but names that kind writes (what a run killed before its record
  leaves behind);
- a folder holding another kind's record (of the ``known`` kinds a caller
  names) is refused in one line that says what it holds, unless
  ``overwrite``: then it is emptied, as is a folder of the same kind;
- ``overwrite`` never empties the current directory, one of its parents,
  the home directory or the file-system root, nor a folder with files of no
  known kind;
- after a run, files of the kind that the run did not produce are removed,
  so that no result stands beside a failure it does not belong to.

A staged kind (``OutputKind(staged=True)``) never writes into the folder: a
run is built whole in a hidden folder beside it,
``.<name>.aerotail-<pid>-<token>.new``, and swapped in at the end (the
earlier folder renamed aside to ``...old``, the new one renamed in, the
earlier one removed), so that the folder holds, at every instant, the whole
earlier run or the whole new one, never a mix or a part.  Names the kind
does not own (a user's notes beside a record) are carried over.  An
interrupted run removes its hidden folder; a killed one may leave one,
which the next run's :func:`claim_folder` or :func:`staged_folder` clears
(and a swap cut short between its two renames, it completes).  Because the
folder itself is replaced, a staged kind refuses the current directory, its
parents, the home directory and the root as output folders, and needs to
write in the folder's parent.

A refusal is an :class:`~geomtools.errors.InvalidDesign` on field ``out``
whose message names the folder and the reason, so that a command can report
it as one line against its ``--out`` option.
"""

from __future__ import annotations

import hashlib
import json
import os
import re
import secrets
import shutil
import stat
from collections.abc import Callable, Iterable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

from geomtools.errors import InvalidDesign
from geomtools.processes import check_interrupt
from geomtools.signals import held_signals

__all__ = ["OutputKind", "claim_folder", "remove_stale", "staged_folder"]

#: How many unrelated names a refusal lists before it says "and N more".
_SHOWN = 3

#: Longest record file read for its marks (:attr:`OutputKind.marks`), bytes;
#: a longer one is judged by its name alone.
_MARK_BYTES_MAX = 20_000_000

#: The hidden folders :func:`staged_folder` makes beside an output folder:
#: ``.<stem>.aerotail-<pid>-<token>.new`` holds the run being written,
#: ``.<stem>.aerotail-<pid>-<token>.old`` the earlier run during the swap.
_STAGED = re.compile(r"\.(?P<stem>.+)\.aerotail-(?P<pid>[0-9]+)-(?P<token>[0-9a-f]{8})\.(?P<role>new|old)")

#: Longest folder name (bytes) kept whole in a hidden folder's name; a longer
#: one is cut and given a digest, so that the hidden name stays within the
#: 255 bytes a file-system name may have.
_STEM_BYTES = 160

#: The staged folders of this process now being written (never cleared as
#: left-overs, although their process is alive by definition).
_building: set[str] = set()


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
    staged : bool
        A run of this kind is written through :func:`staged_folder`, which
        replaces the folder whole (module notes).
    marks : tuple of (record, key, value)
        What sets this kind's record apart from another kind's of the same
        name: the JSON record file ``record`` holds ``value`` under ``key``
        (a ``schema`` key compared by the schema's name, before its
        ``/version``).  A record without ``key`` (written before it was)
        still counts as this kind's.
    """

    what: str
    records: tuple[str, ...]
    owned: tuple[str, ...]
    #: Runs are built beside the folder and swapped in whole (:func:`staged_folder`).
    staged: bool = False
    marks: tuple[tuple[str, str, str], ...] = ()

    def __post_init__(self) -> None:
        if not self.records or not set(self.records) <= set(self.owned):
            raise ValueError(f"{self.what}: every record file must be among the owned names")
        if not {mark[0] for mark in self.marks} <= set(self.records):
            raise ValueError(f"{self.what}: every marked file must be a record file")

    def held_by(self, folder) -> bool | None:
        """Whether ``folder`` holds this kind's record: True, False (a record
        of its name that another kind wrote, by :attr:`marks`), or None (no
        record of its name at all)."""
        folder = Path(folder)
        try:
            present = [name for name in self.records if (folder / name).is_file()]
        except OSError:  # a name too long, say: the claim says what is wrong
            return None
        if not present:
            return None
        marked = [name for name in present if any(mark[0] == name for mark in self.marks)]
        return any(self._marked(folder / name) for name in marked) if marked else True

    def _marked(self, path: Path) -> bool:
        wanted = [(key, value) for record, key, value in self.marks if record == path.name]
        if not wanted:
            return True
        try:
            record = json.loads(path.read_bytes()) if path.stat().st_size <= _MARK_BYTES_MAX else None
        except (OSError, ValueError):
            return True  # unreadable: judged by its name, as before marks
        if not isinstance(record, dict):
            return True
        for key, value in wanted:
            held = record.get(key)
            if key == "schema" and isinstance(held, str):
                held = held.split("/", 1)[0]
            if held is not None and held != value:
                return False
        return True

    def is_own(self, name: str) -> bool:
        """``name`` is one this kind writes, a temporary of an atomic write of
        one, or a hidden folder of a staged write of one (``best/``'s beside it)."""
        if name in self.owned:
            return True
        staged = _STAGED.fullmatch(name)
        if staged is not None:
            return staged["stem"] in {_stem(own) for own in self.owned}
        # geomtools.atomic.atomic_write_* leave ".NAME.<random>" only when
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


def claim_folder(path, kind: OutputKind, overwrite: bool = False,
                 known: Callable[[], Iterable[OutputKind]] | None = None) -> Path:
    """Check ``path`` against the rule (module notes), create it, and return it.

    Parameters
    ----------
    path : path-like or str
        The folder a command was told to write into.
    kind : OutputKind
        What the command writes.
    overwrite : bool
        Empty an existing folder of this kind, or of one of the ``known``
        kinds, first.
    known : callable returning OutputKind instances, optional
        The other kinds of output the folder may hold (each with ``what``
        saying how to make one), called only for a folder that holds
        something not of ``kind``: one holding such a kind's record is
        refused naming it, or emptied when ``overwrite``.

    Raises
    ------
    InvalidDesign
        On field ``out``, for an empty path, a file, a folder with other
        content, a protected folder to overwrite (of a staged kind: to write
        at all), or one that cannot be made or written (permissions, a name
        too long; of a staged kind, also its parent).
    Interrupted
        (:mod:`geomtools.processes`) For an interrupt that has arrived but
        was swallowed on its way (see :func:`staged_folder`).
    """
    # An interrupt a library swallowed while the command's modules loaded
    # (trimesh imports its optional parts under ``except BaseException``)
    # ends the run here, before any work.
    check_interrupt()
    text = os.fspath(path) if not isinstance(path, str) else path
    if not text.strip():
        raise InvalidDesign("out", "the output folder is empty; name a folder")
    folder = Path(text)
    try:
        if folder.exists() and not folder.is_dir():
            raise InvalidDesign("out", f"{folder} exists and is not a folder")
        if kind.staged:
            _refuse_to_replace(folder)
            _recover(_real(folder), kind)
        if folder.is_dir():
            entries = sorted(os.listdir(folder))
            foreign = [name for name in entries if not kind.is_own(name)]
            held = kind.held_by(folder) if entries else None
            # Without a record of its own, a folder holding another kind's
            # record is that kind's, though its names be this kind's too.
            other = None if held is True or not entries else next(
                (other for other in (known() if known is not None else ()) if other.held_by(folder) is True), None)
            own = held is True or (held is None and other is None and entries and not foreign)
            if entries and not own:
                if other is None:
                    shown = ", ".join(foreign[:_SHOWN]) + (f" and {len(foreign) - _SHOWN} more"
                                                          if len(foreign) > _SHOWN else "")
                    raise InvalidDesign("out", f"{folder} holds files that are not a {kind.what}'s "
                                               f"({shown or ', '.join(kind.records)}); choose a new or empty folder")
                record = next(name for name in other.records if (folder / name).is_file())
                if not overwrite:
                    raise InvalidDesign("out", f"{folder} holds a {other.what} ({record}), not a {kind.what}; "
                                               f"choose another folder or overwrite it (--overwrite)")
            if entries and overwrite:
                why = _protected(folder)
                if why is not None:
                    raise InvalidDesign("out", f"will not empty {folder}: {why}")
                shutil.rmtree(folder)
        folder.mkdir(parents=True, exist_ok=True)
        if not os.access(folder, os.W_OK | os.X_OK):
            raise InvalidDesign("out", f"{folder} is not writable")
        if kind.staged and not os.access(_real(folder).parent, os.W_OK | os.X_OK):
            raise InvalidDesign("out", f"cannot write beside {folder}: {_real(folder).parent} is not "
                                       f"writable, and a run is built there before it replaces the folder")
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


# ---------------------------------------------------------------------------
# Staged runs: built beside the folder, swapped in whole


def _stem(name: str) -> str:
    """The folder name as it appears in its hidden folders' names."""
    raw = name.encode("utf-8", "surrogateescape")
    if len(raw) <= _STEM_BYTES:
        return name
    digest = hashlib.sha256(raw).hexdigest()[:16]
    return raw[:100].decode("utf-8", "ignore") + "~" + digest


def _real(folder: Path) -> Path:
    """The folder a staged run replaces: a symbolic link's target (the link is kept)."""
    return Path(os.path.realpath(folder))


def _refuse_to_replace(folder: Path) -> None:
    why = _protected(folder)
    if why is not None:
        raise InvalidDesign("out", f"will not replace {folder}: {why}; name a folder inside it")


def _alive(pid: int) -> bool:
    """A process of this number runs (on this machine)."""
    if pid <= 0:
        return False
    try:
        os.kill(pid, 0)
    except (ProcessLookupError, OverflowError):
        return False
    except PermissionError:  # another user's
        return True
    return True


def _retire(aside: Path, folder: Path, kind: OutputKind) -> None:
    """Remove the earlier run's folder ``aside``, carrying into ``folder``
    first the names ``kind`` does not own (a user's notes beside a record)."""
    for name in sorted(os.listdir(aside)):
        if not kind.is_own(name) and not os.path.lexists(folder / name):
            os.rename(aside / name, folder / name)
    shutil.rmtree(aside)


def _leftovers(folder: Path) -> list[tuple[re.Match, Path]]:
    """The hidden folders beside ``folder`` that killed staged runs left."""
    stem = _stem(folder.name)
    found = []
    for entry in os.scandir(folder.parent):
        match = _STAGED.fullmatch(entry.name)
        if match is None or match["stem"] != stem or not entry.is_dir(follow_symlinks=False):
            continue
        if entry.path in _building:
            continue
        pid = int(match["pid"])
        if pid != os.getpid() and _alive(pid):
            continue  # another run's, still at work
        found.append((match, Path(entry.path)))
    return found


def _recover(folder: Path, kind: OutputKind) -> None:
    """Put right what killed staged runs left beside ``folder``.

    A swap cut short between its two renames left the folder absent, the
    earlier run aside (``...old``) and the new run whole (``...new``): the
    swap is completed.  Then the earlier runs aside are retired (the names
    the kind does not own carried into the folder) and the unfinished new
    runs removed.
    """
    if not folder.parent.is_dir():
        return
    found = _leftovers(folder)
    for match, path in found:
        if match["role"] == "old" and not os.path.lexists(folder):
            whole = path.with_name(path.name[: -len("old")] + "new")
            os.rename(whole if whole.is_dir() else path, folder)
    for match, path in found:
        if not path.is_dir():
            continue  # renamed into place above
        if match["role"] == "old" and folder.is_dir():
            _retire(path, folder, kind)
        else:
            shutil.rmtree(path)


def _empty(folder: Path) -> bool:
    with os.scandir(folder) as entries:
        return next(entries, None) is None


def _swap(build: Path, made: os.stat_result, folder: Path, kind: OutputKind) -> None:
    """Put the run written in ``build`` in the place of ``folder`` (module notes)."""
    now = os.stat(build)
    if (now.st_dev, now.st_ino) != (made.st_dev, made.st_ino):
        raise InvalidDesign("out", f"the run's folder {build} was removed while it was written (is another "
                                   f"run writing {folder} at the same time?); nothing was replaced")
    aside = build.with_name(build.name[: -len("new")] + "old")
    if folder.is_dir():
        os.chmod(build, stat.S_IMODE(os.stat(folder).st_mode))
    # Between the two renames the folder is absent: no interrupt may land there.
    with held_signals():
        if folder.is_dir() and not _empty(folder):
            os.rename(folder, aside)
            try:
                os.rename(build, folder)
            except OSError:
                os.rename(aside, folder)
                raise
        else:  # absent or empty: one rename replaces it
            os.rename(build, folder)
    if aside.is_dir():
        _retire(aside, folder, kind)


@contextmanager
def staged_folder(path, kind: OutputKind) -> Iterator[Path]:
    """Write a whole run of ``kind`` for the folder ``path``; swap it in when the block ends.

    The block writes into the folder this yields, a hidden one beside
    ``path`` (module notes), and only there.  When the block ends normally,
    the new folder takes the place of ``path`` (the earlier folder's
    permissions kept, the names ``kind`` does not own carried over, every
    other name of the earlier run gone); when it raises (an error, an
    interrupt), the new folder is removed and ``path`` is left as it was.
    Hidden folders that killed runs left beside ``path`` are cleared first.

    ``path`` itself is not checked against the rule: that is
    :func:`claim_folder`'s, called before the work.

    Raises
    ------
    InvalidDesign
        On field ``out``, for a folder that may not be replaced (the current
        directory, one of its parents, the home directory, the root), or one
        beside which nothing can be written.
    Interrupted
        (:mod:`geomtools.processes`) When an interrupt has arrived during the
        block but was swallowed on its way (trimesh catches ``BaseException``
        in places): the run is then not swapped in.
    """
    given = Path(path)
    folder = _real(given)
    _refuse_to_replace(folder)
    try:
        folder.parent.mkdir(parents=True, exist_ok=True)
        _recover(folder, kind)
        while True:
            build = folder.parent / f".{_stem(folder.name)}.aerotail-{os.getpid()}-{secrets.token_hex(4)}.new"
            try:
                build.mkdir()  # 0o777 under the umask, as any folder
                break
            except FileExistsError:
                continue
    except OSError as exc:
        raise InvalidDesign("out", f"cannot write beside {given} (in {folder.parent}), where a run is "
                                   f"built before it replaces the folder: {exc.strerror or exc}") from None
    made = os.stat(build)
    _building.add(str(build))
    try:
        yield build
        check_interrupt()
        _swap(build, made, folder, kind)
    except BaseException:
        try:
            if build.is_dir() and os.path.samestat(os.stat(build), made):
                shutil.rmtree(build)
        except OSError:
            pass  # what is left is a hidden folder, which the next run clears
        raise
    finally:
        _building.discard(str(build))
