"""CSV tables of the gear tools: ratio tables read, pitch curves and outlines written.

- a *ratio table* (:func:`read_ratio_table`) is the input of
  :func:`gears.transmission.table_ratio`: the header ``theta_rad,ratio`` and
  one row per driving angle;
- the *pitch curves* of a pair (:func:`write_pitch_csv`, read back by
  :func:`read_pitch_csv`) are its samples,
  ``theta_rad,r1_m,r2_m,phi_rad``, exact on read-back;
- an *outline* (:func:`write_outline_csv`) is a closed gear or rack outline,
  ``x_mm,y_mm``, for CAD.

Every file is written atomically (:func:`geomtools.atomic.atomic_write_text`).
"""

from __future__ import annotations

import math
import os
import stat
from io import StringIO
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from gears.limits import MAX_TABLE_BYTES
from geomtools.errors import InvalidDesign
from geomtools.atomic import atomic_write_text
from geomtools.records import RecordFileError

if TYPE_CHECKING:  # for the annotation only: this module needs no pitch geometry
    from gears.pitch import PitchPair

__all__ = ["MAX_TABLE_BYTES", "PITCH_COLUMNS", "read_pitch_csv", "read_ratio_table", "write_outline_csv",
           "write_pitch_csv"]

#: The header of a pitch-curve table, in order.
PITCH_COLUMNS = ("theta_rad", "r1_m", "r2_m", "phi_rad")


def write_pitch_csv(pair: PitchPair, path) -> str:
    """Write the samples of ``pair`` as plain CSV.

    Columns ``theta_rad,r1_m,r2_m,phi_rad`` after one header line, SI units,
    17 significant digits (a read-back is exact).

    Parameters
    ----------
    pair : PitchPair
    path : str or os.PathLike
        File to write (replaced atomically if present).

    Returns
    -------
    str
        The path written.
    """
    table = np.column_stack([pair.theta, pair.r1, pair.r2, pair.phi])
    target = os.fspath(path)
    text = StringIO()
    np.savetxt(text, table, delimiter=",", fmt="%.17g", header=",".join(PITCH_COLUMNS),
               comments="")
    atomic_write_text(Path(target), text.getvalue())
    return target


def read_pitch_csv(path) -> np.ndarray:
    """The ``(n, 4)`` rows of a pitch-curve table of :func:`write_pitch_csv`, checked.

    The file must be a regular UTF-8 file of at most :data:`MAX_TABLE_BYTES`
    with the header :data:`PITCH_COLUMNS` and at least two rows of four
    finite numbers; ``theta_rad`` and ``phi_rad`` must rise strictly and both
    radii be positive.

    Raises
    ------
    geomtools.records.RecordFileError
        Naming the file and the first thing wrong with it.
    """
    path = Path(path)

    def fail(reason: str):
        raise RecordFileError(path, reason, "pair")

    try:
        info = os.stat(path)
    except FileNotFoundError:
        fail("no such file; the folder is not a built pair (aerotail gears build writes it)")
    except OSError as exc:
        fail(f"cannot be read ({(exc.strerror or str(exc)).lower()})")
    if not stat.S_ISREG(info.st_mode):
        fail("is not a regular file")
    if info.st_size > MAX_TABLE_BYTES:
        fail(f"is {info.st_size:,} bytes long, more than the {MAX_TABLE_BYTES:,} a table may hold")
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        fail(f"cannot be read as UTF-8 text ({exc})")
    lines = [line for line in text.splitlines() if line.strip()]
    if not lines or [part.strip() for part in lines[0].split(",")] != list(PITCH_COLUMNS):
        fail(f"must start with the header {','.join(PITCH_COLUMNS)}")
    rows = []
    for number, line in enumerate(lines[1:], start=2):
        try:
            values = [float(part) for part in line.split(",")]
        except ValueError:
            values = []
        if len(values) != 4 or not all(math.isfinite(v) for v in values):
            fail(f"line {number}: expected four finite numbers, got {line[:60]!r}")
        rows.append(values)
    if len(rows) < 2:
        fail(f"holds {len(rows)} rows; a pitch curve needs at least 2")
    table = np.array(rows)
    theta, r1, r2, phi = table.T
    for name, column in (("theta_rad", theta), ("phi_rad", phi)):
        steps = np.diff(column)
        if np.any(steps <= 0.0):
            i = int(np.argmax(steps <= 0.0)) + 1
            fail(f"'{name}' must rise strictly: row {i + 1} ({column[i]:.9g}) follows "
                 f"{column[i - 1]:.9g}" + ("; the driven gear would turn back" if name == "phi_rad"
                                           else ""))
    for name, column in (("r1_m", r1), ("r2_m", r2)):
        if np.any(column <= 0.0):
            i = int(np.argmax(column <= 0.0))
            fail(f"'{name}' must be positive: row {i + 1} has {column[i]:g}")
    return table


def read_ratio_table(path) -> tuple[np.ndarray, np.ndarray]:
    """Read a ratio table: CSV with the header ``theta_rad,ratio``.

    Parameters
    ----------
    path : str or os.PathLike
        A regular file of UTF-8 text (a byte-order mark is allowed), at most
        :data:`MAX_TABLE_BYTES` long; blank lines and lines starting with
        ``#`` are skipped.

    Returns
    -------
    theta_rad, ratio : (n,) float arrays

    Raises
    ------
    InvalidDesign
        On ``ratio_table`` for a missing or unreadable file, a folder, a
        device or pipe, a file that is too long or not text, a wrong
        header, a row that is not two finite numbers (``file:line`` is
        quoted), or fewer than two rows; every message names the file.
        The values themselves are checked by :func:`table_ratio`.
    """
    target = os.fspath(path)
    try:
        info = os.stat(target)
        if stat.S_ISDIR(info.st_mode):
            raise InvalidDesign("ratio_table", f"ratio table {target} is a folder, not a file")
        if not stat.S_ISREG(info.st_mode):
            raise InvalidDesign("ratio_table", f"ratio table {target} is not a regular file "
                                               f"(a device or a pipe)")
        if info.st_size > MAX_TABLE_BYTES:
            raise InvalidDesign("ratio_table", f"ratio table {target} is {info.st_size:,} bytes "
                                               f"long, more than the {MAX_TABLE_BYTES:,} a table "
                                               f"may hold")
        with open(target, "rb") as handle:
            data = handle.read(MAX_TABLE_BYTES + 1)
    except OSError as exc:
        raise InvalidDesign("ratio_table", f"cannot read ratio table {target}: "
                                           f"{(exc.strerror or str(exc)).lower()}") from None
    if b"\0" in data:
        raise InvalidDesign("ratio_table", f"ratio table {target} is not text (it holds NUL "
                                           f"bytes); expected CSV with the header theta_rad,ratio")
    try:
        lines = data.decode("utf-8-sig").splitlines()
    except UnicodeDecodeError as exc:
        raise InvalidDesign("ratio_table", f"ratio table {target} is not UTF-8 text (byte "
                                           f"{exc.start}); expected CSV with the header "
                                           f"theta_rad,ratio") from None
    rows = [(number, line) for number, line in enumerate(lines, start=1)
            if line.strip() and not line.lstrip().startswith("#")]
    if not rows:
        raise InvalidDesign("ratio_table", f"{target} is empty; expected the header theta_rad,ratio")
    number, header = rows[0]
    names = [part.strip() for part in header.split(",")]
    if names != ["theta_rad", "ratio"]:
        raise InvalidDesign("ratio_table", f"{target}:{number}: header must be theta_rad,ratio, "
                                           f"got {_excerpt(header)}")
    theta, ratio = [], []
    for number, line in rows[1:]:
        parts = [part.strip() for part in line.split(",")]
        try:
            if len(parts) != 2:
                raise ValueError
            t, r = float(parts[0]), float(parts[1])
        except ValueError:
            raise InvalidDesign("ratio_table", f"{target}:{number}: expected two numbers "
                                               f"theta_rad,ratio, got {_excerpt(line)}") from None
        if not (math.isfinite(t) and math.isfinite(r)):
            raise InvalidDesign("ratio_table", f"{target}:{number}: values must be finite, got "
                                               f"{_excerpt(line)}")
        theta.append(t)
        ratio.append(r)
    if len(theta) < 2:
        raise InvalidDesign("ratio_table", f"{target} holds {len(theta)} data rows; at least 2 "
                                           f"are needed")
    return np.array(theta), np.array(ratio)


def _excerpt(line: str, chars: int = 60) -> str:
    """``line`` quoted for a message, cut to ``chars`` characters."""
    text = line.strip()
    return repr(text if len(text) <= chars else text[:chars] + "...")


def write_outline_csv(points: np.ndarray, path) -> None:
    """Write a closed outline (``(k, 2)`` m) as CSV ``x_mm,y_mm``, 9 significant digits.

    Parameters
    ----------
    points : (k, 2) float, m
        The outline's vertices in order (the last does not repeat the first).
    path : str or os.PathLike
        File to write (replaced atomically if present).
    """
    rows = ["x_mm,y_mm"] + [f"{x * 1e3:.9g},{y * 1e3:.9g}" for x, y in points]
    atomic_write_text(Path(path), "\n".join(rows) + "\n")
