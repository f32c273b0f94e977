"""The tables OpenFOAM's function objects write, read by column name.

A function object named ``<name>`` writes whitespace-separated tables under
``postProcessing/<name>/<startTime>/<table>.dat``.  Comment lines start with
``#``; the last comment line before the data names the columns, and the
earlier ones hold ``# key : value`` pairs (``Aref``, ``magUInf``, ``CofR``...).
Columns are found by those names, never by position, because the layouts
differ between releases:

==================  ==============================================================
release             files and header
==================  ==============================================================
ESI v1912           ``coefficient.dat``: ``Time Cd Cs Cl CmRoll CmPitch CmYaw Cd(f)
                    Cd(r) Cs(f) Cs(r) Cl(f) Cl(r)``; ``force.dat`` and
                    ``moment.dat``: ``Time (total_x total_y total_z) (pressure_x
                    ...) (viscous_x ...)`` with bracketed vectors in the rows;
                    ``solverInfo.dat``: ``Time U_solver Ux_initial Ux_final
                    Ux_iters ... U_converged p_solver p_initial ...``
ESI v2206 and on    ``coefficient.dat`` with the selected coefficients in sorted
                    order (``Cd Cd(f) Cd(r) Cl ... CmPitch ...``); ``force.dat``
                    with ``total_x total_y total_z pressure_x ...`` as plain
                    numbers
openfoam.org v8     ``forces.dat``: ``Time forces(pressure viscous porous)
                    moment(pressure viscous porous)``, rows ``t ((px py pz) (vx
                    vy vz) (ox oy oz)) ((mx ...) ...)``; ``forceCoeffs.dat``:
                    ``Time Cm Cd Cl Cl(f) Cl(r)``; ``residuals.dat``: ``Time p Ux
                    Uy Uz k epsilon`` with ``N/A`` for fields not solved
openfoam.org v12    ``forces.dat``: ``Time forces(pressure viscous)
                    moments(pressure viscous)``, the porous group only when
                    porosity is on
==================  ==============================================================

Bracketed groups are flattened.  A named group in the header gives its
members' names a prefix (none for ``forces``, ``moment_`` for ``moment`` or
``moments``, ``<label>_`` otherwise) and a member that meets a vector in the
data gets the component suffixes ``_x _y _z``, so the v8 file reads as
``Time pressure_x ... porous_z moment_pressure_x ... moment_porous_z``.

A run restarted into an existing time folder writes ``<table>_<suffix>.dat``
beside the first file.  :func:`read_function_object` reads every time folder
in numeric order and every part of a folder in order (the plain file first,
then the suffixed ones by their number) and keeps the series monotonic in
time: a row at time ``t`` drops every earlier row at ``t`` or later.
"""

from __future__ import annotations

import math
import os
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from geomtools.errors import AerotailError

__all__ = [
    "COMPONENTS",
    "TABLE_PREFERENCE",
    "TIME_FOLDER",
    "ColumnNotFound",
    "ForceFileError",
    "Series",
    "function_object_dir",
    "read_function_object",
    "read_table",
]

#: Table stems tried, in order, when a function object folder holds several.
TABLE_PREFERENCE = ("coefficient", "forceCoeffs", "force", "forces", "solverInfo", "residuals")

#: Component suffixes of a vector, a symmetric tensor and a tensor.
COMPONENTS = {
    3: ("x", "y", "z"),
    6: ("xx", "xy", "xz", "yy", "yz", "zz"),
    9: ("xx", "xy", "xz", "yx", "yy", "yz", "zx", "zy", "zz"),
}

#: Entries OpenFOAM writes for a value it does not have; read as NaN.
_MISSING = frozenset({"N/A", "n/a"})

_HEADER_VALUE = re.compile(r"^\s*#\s*([^:]*?)\s*:\s*(.*?)\s*$")
_DATA_TOKEN = re.compile(r"[()]|[^\s(),]+")
_NAME_SUFFIX = re.compile(r"\(([^\s(),]+)\)")
#: The name of an OpenFOAM time folder (``0``, ``40``, ``1e-05``).
TIME_FOLDER = re.compile(r"^[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$")
_PART = re.compile(r"^(?P<stem>.+?)(?:_(?P<suffix>\d+(?:\.\d*)?(?:[eE][-+]?\d+)?))?\.dat$")


class ForceFileError(AerotailError):
    """A function object file is missing, malformed or lacks a column.

    The message starts with the file (and the line, when one is at fault),
    both also kept as attributes ``path`` and ``line``; ``nothing_written``
    is true when the function object wrote nothing at all (no output folder,
    no time folder, no table in them), as against a file that is broken.
    """

    def __init__(self, path, line: int | None, message: str, nothing_written: bool = False):
        self.path = None if path is None else Path(path)
        self.line = line
        self.nothing_written = nothing_written
        where = "" if path is None else (f"{path}" if line is None else f"{path}, line {line}")
        super().__init__(f"{where}: {message}" if where else message)


class ColumnNotFound(ForceFileError, KeyError):
    """A column asked for by name is not in the table; the message lists those that are."""

    def __str__(self) -> str:
        return Exception.__str__(self)


@dataclass(frozen=True, eq=False)
class Series:
    """A table read back from one or more function object files.

    Attributes
    ----------
    columns : tuple of str
        Column names as the header gives them (flattened, see the module
        docstring); the first is ``Time``.
    data : (rows, len(columns)) float ndarray
        The values, one row per written time, increasing in ``Time``.  Entries
        OpenFOAM wrote as ``N/A`` are NaN.
    header : mapping of str to str
        The ``# key : value`` comment lines of the (last) file, e.g.
        ``{"Aref": "5.76e-04", "dragDir": "(0 0 1)"}``.
    sources : tuple of str
        The files read, in the order they were merged.
    """

    columns: tuple[str, ...]
    data: np.ndarray
    header: Mapping[str, str] = field(default_factory=dict)
    sources: tuple[str, ...] = ()

    def __post_init__(self):
        if self.data.ndim != 2 or self.data.shape[1] != len(self.columns):
            raise ValueError(f"data must have shape (rows, {len(self.columns)}), got {self.data.shape}")

    def _where(self) -> str | None:
        """The file read, or the folder holding all the parts merged."""
        if not self.sources:
            return None
        return self.sources[0] if len(self.sources) == 1 else os.path.commonpath(self.sources)

    @property
    def time(self) -> np.ndarray:
        """``(rows,) float``: the first column."""
        return self.data[:, 0]

    def column(self, name: str) -> np.ndarray:
        """The column called ``name`` as a ``(rows,) float`` array.

        Raises
        ------
        ColumnNotFound
            When there is no such column; the message names the ones there are.
        """
        try:
            index = self.columns.index(name)
        except ValueError:
            raise ColumnNotFound(self._where(), None, f"no column {name!r}; columns are: {', '.join(self.columns)}") from None
        return self.data[:, index]

    def has(self, name: str) -> bool:
        """Whether a column called ``name`` exists."""
        return name in self.columns

    def header_number(self, key: str) -> float | np.ndarray:
        """A header value as a float, or a vector ``(x y z)`` as a float array.

        Raises
        ------
        ForceFileError
            When the header has no such key or its value is not a number.
        """
        where = self._where()
        if key not in self.header:
            raise ForceFileError(where, None, f"no header entry {key!r}; entries are: {', '.join(self.header)}")
        text = self.header[key].strip()
        try:
            if text.startswith("(") and text.endswith(")"):
                return np.array([float(v) for v in text[1:-1].split()])
            return float(text)
        except ValueError:
            raise ForceFileError(where, None, f"header entry {key!r} = {text!r} is not a number") from None


# --------------------------------------------------------------------------
# one file
# --------------------------------------------------------------------------

@dataclass
class _Group:
    """A bracketed group of a header; ``label`` is the word glued to its '('."""

    label: str | None
    children: list


def _header_tree(text: str, path, lineno: int) -> list:
    """Parse a header into names and :class:`_Group` s.

    A word glued to a bracket holding one word (``Cd(f)``) is one name; a
    word glued to a bracket holding several (``forces(pressure viscous)``) is
    the label of a group.  Commas separate like spaces.
    """
    root: list = []
    stack = [root]
    i, n = 0, len(text)
    while i < n:
        c = text[i]
        if c.isspace() or c == ",":
            i += 1
        elif c == "(":
            group = _Group(None, [])
            stack[-1].append(group)
            stack.append(group.children)
            i += 1
        elif c == ")":
            if len(stack) == 1:
                raise ForceFileError(path, lineno, "unbalanced ')' in the column header")
            stack.pop()
            i += 1
        else:
            j = i
            while j < n and not text[j].isspace() and text[j] not in "(),":
                j += 1
            word = text[i:j]
            if j < n and text[j] == "(":
                suffix = _NAME_SUFFIX.match(text, j)
                if suffix:
                    word += suffix.group(0)
                    j = suffix.end()
                else:
                    group = _Group(word, [])
                    stack[-1].append(group)
                    stack.append(group.children)
                    i = j + 1
                    continue
            stack[-1].append(word)
            i = j
    if len(stack) != 1:
        raise ForceFileError(path, lineno, "unbalanced '(' in the column header")
    return root


def _label_prefix(label: str | None) -> str:
    if label is None:
        return ""
    base = label.lower().rstrip("s")
    if base == "force":
        return ""
    if base == "moment":
        return "moment_"
    return label + "_"


def _flat_names(nodes: list, prefix: str = "") -> list[str]:
    names = []
    for node in nodes:
        if isinstance(node, _Group):
            names.extend(_flat_names(node.children, prefix + _label_prefix(node.label)))
        else:
            names.append(prefix + node)
    return names


def _data_tree(tokens: list[str]) -> list:
    """Nest the tokens of the first data row by their brackets (already balanced)."""
    root: list = []
    stack = [root]
    for token in tokens:
        if token == "(":
            child: list = []
            stack[-1].append(child)
            stack.append(child)
        elif token == ")":
            stack.pop()
        else:
            stack[-1].append(token)
    return root


def _count(node) -> int:
    return sum(_count(child) for child in node) if isinstance(node, list) else 1


def _component_names(name: str, node: list) -> list[str]:
    size = _count(node)
    flat = all(not isinstance(child, list) for child in node)
    if flat and size in COMPONENTS:
        return [f"{name}_{c}" for c in COMPONENTS[size]]
    return [f"{name}_{k}" for k in range(size)]


def _align(header: list, data: list, prefix: str = "") -> list[str] | None:
    """Names for the values of ``data`` following the nesting of ``header``, or None."""
    if len(header) != len(data):
        return None
    names: list[str] = []
    for head, value in zip(header, data):
        if isinstance(head, _Group):
            if not isinstance(value, list):
                return None
            inner = _align(head.children, value, prefix + _label_prefix(head.label))
            if inner is None:
                return None
            names.extend(inner)
        elif isinstance(value, list):
            names.extend(_component_names(prefix + head, value))
        else:
            names.append(prefix + head)
    return names


def _tokens(line: str, path, lineno: int) -> list[str]:
    tokens = _DATA_TOKEN.findall(line)
    depth = 0
    for token in tokens:
        if token == "(":
            depth += 1
        elif token == ")":
            depth -= 1
            if depth < 0:
                break
    if depth != 0:
        raise ForceFileError(path, lineno, "unbalanced brackets in the data row")
    return tokens


def _numbers(tokens: list[str], path, lineno: int, text_as_nan: bool) -> list[float]:
    values = []
    for token in tokens:
        if token in "()":
            continue
        try:
            values.append(float(token))
        except ValueError:
            if token in _MISSING or text_as_nan:
                values.append(math.nan)
            else:
                raise ForceFileError(path, lineno, f"{token!r} is not a number") from None
    return values


def read_table(path, *, text_as_nan: bool = False) -> Series:
    """Read one function object file into a :class:`Series`.

    Parameters
    ----------
    path : path-like
        A ``.dat`` file as OpenFOAM wrote it.
    text_as_nan : bool
        Read words in the data (the solver names and ``true``/``false`` of
        ``solverInfo.dat``) as NaN instead of failing.  ``N/A`` is always NaN.

    Raises
    ------
    ForceFileError
        With the file and line: no column header, a row whose number of
        values differs from the header's, a value that is not a number,
        unbalanced brackets.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8", errors="replace")
    except OSError as exc:
        raise ForceFileError(path, None, f"cannot be read ({exc.strerror})") from exc
    header: dict[str, str] = {}
    names_line: tuple[int, str] | None = None
    columns: list[str] | None = None
    rows: list[list[float]] = []
    for lineno, line in enumerate(text.splitlines(), start=1):
        stripped = line.strip()
        if not stripped:
            continue
        if stripped.startswith("#"):
            if columns is None:
                names_line = (lineno, stripped.lstrip("#"))
                pair = _HEADER_VALUE.match(stripped)
                if pair and pair.group(1):
                    header[pair.group(1)] = pair.group(2)
            continue
        tokens = _tokens(stripped, path, lineno)
        values = _numbers(tokens, path, lineno, text_as_nan)
        if columns is None:
            columns = _columns(names_line, tokens, len(values), path, lineno)
        if len(values) != len(columns):
            raise ForceFileError(path, lineno,
                                 f"{len(values)} values where the header names {len(columns)} columns")
        rows.append(values)
    if columns is None:
        if names_line is None:
            raise ForceFileError(path, None, "no column header (a '# Time ...' line) and no data")
        columns = _flat_names(_header_tree(names_line[1], path, names_line[0]))
        _check_names(columns, path, names_line[0])
    data = np.array(rows, dtype=float).reshape(len(rows), len(columns))
    return Series(tuple(columns), data, header, (str(path),))


def _columns(names_line, tokens, n_values, path, lineno) -> list[str]:
    if names_line is None:
        raise ForceFileError(path, lineno, "data before any column header (a '# Time ...' line)")
    head_no, head_text = names_line
    tree = _header_tree(head_text, path, head_no)
    flat = _flat_names(tree)
    if len(flat) == n_values:
        names = flat
    else:
        names = _align(tree, _data_tree(tokens))
        if names is None:
            raise ForceFileError(path, lineno,
                                 f"{n_values} values do not fit the header of line {head_no} "
                                 f"({' '.join(flat)})")
    _check_names(names, path, head_no)
    return names


def _check_names(names: list[str], path, lineno: int) -> None:
    if not names or names[0].lower() != "time":
        raise ForceFileError(path, lineno, f"the column header must start with 'Time', got {' '.join(names)!r}")
    seen = set()
    for name in names:
        if name in seen:
            raise ForceFileError(path, lineno, f"column {name!r} appears twice in the header")
        seen.add(name)


# --------------------------------------------------------------------------
# a function object's folder: time folders and restart parts
# --------------------------------------------------------------------------

def function_object_dir(case_dir, name: str) -> Path:
    """The output folder of function object ``name``: ``postProcessing/<name>``."""
    return Path(case_dir) / "postProcessing" / name


def _parts(folder: Path) -> dict[str, list[tuple[float, Path]]]:
    """Files of a time folder by table stem, each as (restart order, path)."""
    found: dict[str, list[tuple[float, Path]]] = {}
    for path in folder.iterdir():
        match = _PART.match(path.name)
        if not match or not path.is_file():
            continue
        suffix = match.group("suffix")
        order = -math.inf if suffix is None else float(suffix)
        found.setdefault(match.group("stem"), []).append((order, path))
    return found


def _pick_table(stems: set[str], table: str | None, where: Path, preference: Sequence[str],
                strict: bool) -> str:
    if table is not None:
        if table not in stems:
            raise ForceFileError(where, None, f"no {table}.dat in any time folder; tables are: "
                                 f"{', '.join(sorted(stems)) or 'none'}", nothing_written=not stems)
        return table
    for stem in preference:
        if stem in stems:
            return stem
    if strict:
        raise ForceFileError(where, None, f"no {' or '.join(s + '.dat' for s in preference)} in any time "
                             f"folder; tables are: {', '.join(sorted(stems)) or 'none'}", nothing_written=not stems)
    if not stems:
        raise ForceFileError(where, None, "no table in any time folder", nothing_written=True)
    if len(stems) == 1:
        return next(iter(stems))
    raise ForceFileError(where, None, f"several tables ({', '.join(sorted(stems))}): say which with table=")


def _object_files(case_dir, name: str, table: str | None, preference: Sequence[str],
                  strict: bool) -> list[Path]:
    """The files of one table of a function object, in merge order."""
    root = function_object_dir(case_dir, name)
    if not root.is_dir():
        raise ForceFileError(root, None, f"no function object output folder (is {name!r} in controlDict?)",
                             nothing_written=True)
    folders = sorted((float(p.name), p) for p in root.iterdir() if p.is_dir() and TIME_FOLDER.match(p.name))
    if not folders:
        raise ForceFileError(root, None, "no time folder", nothing_written=True)
    by_folder = [_parts(folder) for _, folder in folders]
    stems = set().union(*by_folder)
    stem = _pick_table(stems, table, root, preference, strict)
    files = []
    for parts in by_folder:
        files.extend(path for _, path in sorted(parts.get(stem, []), key=lambda item: (item[0], item[1].name)))
    return files


def _merge(tables: list[Series]) -> Series:
    """Join the parts in order, a row at time t replacing the kept rows at t or later."""
    first = tables[0]
    kept: list[np.ndarray] = []
    header: dict[str, str] = {}
    for table in tables:
        if table.columns != first.columns:
            raise ForceFileError(table.sources[0], None,
                                 f"columns ({' '.join(table.columns)}) differ from those of "
                                 f"{first.sources[0]} ({' '.join(first.columns)})")
        header.update(table.header)
        for row in table.data:
            while kept and kept[-1][0] >= row[0]:
                kept.pop()
            kept.append(row)
    data = np.array(kept, dtype=float).reshape(len(kept), len(first.columns))
    sources = tuple(source for table in tables for source in table.sources)
    return Series(first.columns, data, header, sources)


def read_function_object(case_dir, name: str, *, table: str | None = None, text_as_nan: bool = False,
                         preference: Sequence[str] = TABLE_PREFERENCE, strict: bool = False) -> Series:
    """Read every time folder and restart part of ``postProcessing/<name>``.

    Parameters
    ----------
    case_dir : path-like
        The OpenFOAM case.
    name : str
        The function object's name in ``controlDict``.
    table : str, optional
        The file stem to read (``force`` or ``moment`` of a v1912 forces
        object).  By default the first of ``preference`` present, else
        the folder's only table.
    text_as_nan : bool
        Passed to :func:`read_table`.
    preference : sequence of str
        Table stems tried in order, :data:`TABLE_PREFERENCE` by default.
    strict : bool
        Accept only a table of ``preference`` (the drag history must not
        read a lone ``moment.dat`` as forces).

    Returns
    -------
    Series
        Rows of all parts, increasing in ``Time``: time folders in numeric
        order, in each the plain file then the restart parts, and a row at
        time ``t`` replaces every row before it at ``t`` or later.
    """
    files = _object_files(case_dir, name, table, preference, strict)
    return _merge([read_table(path, text_as_nan=text_as_nan) for path in files])

