"""Writing files atomically, and values made plain for JSON: no mesh library here.

Records, tables and pictures are written through a temporary file and a
rename, so a crash never leaves a half-written file under the final name.
"""

from __future__ import annotations

import math
import os
import tempfile
from pathlib import Path

import numpy as np

__all__ = ["atomic_write_bytes", "atomic_write_text", "json_ready"]


def _current_umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def atomic_write_bytes(path: Path, data: bytes) -> None:
    """Write ``data`` to ``path`` through a temporary file and a rename, so a
    crash never leaves a half-written file under the final name."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", dir=path.parent)
    try:
        # mkstemp makes the file private (0600); give it the mode a plain
        # open() would, under the process's umask.
        os.fchmod(fd, 0o666 & ~_current_umask())
        with os.fdopen(fd, "wb") as handle:
            handle.write(data)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp, path)
    finally:
        Path(tmp).unlink(missing_ok=True)


def atomic_write_text(path: Path, text: str) -> None:
    """:func:`atomic_write_bytes` of ``text`` as UTF-8."""
    atomic_write_bytes(path, text.encode("utf-8"))



def json_ready(value, non_finite: str = "raise", what: str = "record"):
    """``value`` as plain JSON data: numpy scalars and arrays become Python
    numbers and lists, paths strings, mapping keys strings.

    Parameters
    ----------
    non_finite : {"raise", "null"}
        What a NaN or infinity does: raise ``ValueError`` naming ``what``, or
        become ``None`` (JSON null).
    """
    if isinstance(value, dict):
        return {str(k): json_ready(v, non_finite, what) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [json_ready(v, non_finite, what) for v in value]
    if isinstance(value, np.ndarray):
        return json_ready(value.tolist(), non_finite, what)
    if isinstance(value, np.generic):
        return json_ready(value.item(), non_finite, what)
    if isinstance(value, Path):
        return str(value)
    if isinstance(value, float) and not math.isfinite(value):
        if non_finite == "null":
            return None
        raise ValueError(f"refusing to write a non-finite number ({value}) into a {what}")
    return value
