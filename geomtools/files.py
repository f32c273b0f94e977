"""Reading an input file whole, in bounded time and memory.

A path a user names may be anything: a folder, a pipe that never ends, a
device such as ``/dev/zero`` that yields bytes for ever, or a regular file
far larger than any input of this toolkit.  :func:`read_regular_file` opens
it without blocking (a pipe with no writer would stall ``open``), refuses
anything that is not a regular file, refuses a file longer than the caller's
bound before reading it, and reads at most one byte past the bound, so a
file that grows while it is read is refused too.  The readers of STL files
(:mod:`geomtools.export`) and of JSON records (:mod:`geomtools.records`)
read through it; each states its own bound.
"""

from __future__ import annotations

import os
import stat
from pathlib import Path

from geomtools.errors import AerotailError

__all__ = ["FileRefused", "read_regular_file"]

#: Bytes read at a time.
_CHUNK = 1 << 20


class FileRefused(AerotailError):
    """A file :func:`read_regular_file` will not read.

    Attributes
    ----------
    path : Path
    reason : str
        What is wrong with it ("is not a regular file (a character device)").
    """

    def __init__(self, path, reason: str):
        self.path = Path(path)
        self.reason = reason
        super().__init__(f"{path}: {reason}")


def _kind(mode: int) -> str:
    """What a file that is not regular is, in words."""
    for test, words in ((stat.S_ISCHR, "a character device"), (stat.S_ISBLK, "a block device"),
                        (stat.S_ISFIFO, "a pipe"), (stat.S_ISSOCK, "a socket")):
        if test(mode):
            return words
    return "of an unknown kind"


def read_regular_file(path, max_bytes: int, what: str) -> bytes:
    """The bytes of the regular file at ``path``, at most ``max_bytes`` of them.

    Parameters
    ----------
    path : path-like
    max_bytes : int
        The longest file accepted, bytes.
    what : str
        What the file should be, with its article, for the refusals ("an STL
        file", "a record file").

    Raises
    ------
    FileRefused
        For a missing file, a folder, anything that is not a regular file (a
        device, a pipe, a socket), a file longer than ``max_bytes`` (both
        sizes quoted) and a file the system will not open or read.
    """
    path = Path(path)
    flags = os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_NOCTTY", 0)
    try:
        fd = os.open(path, flags)
    except FileNotFoundError:
        raise FileRefused(path, "no such file") from None
    except IsADirectoryError:
        raise FileRefused(path, f"is a folder, not {what}") from None
    except OSError as exc:
        raise FileRefused(path, f"cannot be read ({(exc.strerror or str(exc)).lower()})") from None
    try:
        info = os.fstat(fd)
        if stat.S_ISDIR(info.st_mode):
            raise FileRefused(path, f"is a folder, not {what}")
        if not stat.S_ISREG(info.st_mode):
            raise FileRefused(path, f"is {_kind(info.st_mode)}, not a regular file; {what} must be one")
        too_long = f"more than the {max_bytes:,} bytes {what} may hold"
        if info.st_size > max_bytes:
            raise FileRefused(path, f"is {info.st_size:,} bytes long, {too_long}")
        chunks, total = [], 0
        while total <= max_bytes:
            try:
                chunk = os.read(fd, min(_CHUNK, max_bytes + 1 - total))
            except OSError as exc:
                raise FileRefused(path, f"cannot be read ({(exc.strerror or str(exc)).lower()})") from None
            if not chunk:
                break
            chunks.append(chunk)
            total += len(chunk)
        if total > max_bytes:
            raise FileRefused(path, f"grew past {max_bytes:,} bytes while it was read: {too_long}")
        return b"".join(chunks)
    finally:
        os.close(fd)
