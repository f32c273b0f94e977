"""Writing meshes: metres inside, millimetres at the print boundary.

Every writer checks the mesh first and refuses to write a broken one.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

import trimesh

from geomtools.atomic import atomic_write_bytes
from geomtools.errors import InvalidDesign
from geomtools.files import FileRefused, read_regular_file
from geomtools.meshcheck import MeshReport, check_mesh

#: Scale from the internal unit (metre) to each file unit.
UNIT_SCALE = {"m": 1.0, "mm": 1000.0}

#: The longest STL file :func:`read_stl` reads, bytes: two million triangles
#: of a binary STL, some 400,000 of an ASCII one; twenty times the finest
#: body aerotail writes (a gear body of about 101,000 triangles), and what
#: the mesh checks judge in bounded time.
MAX_STL_BYTES = 100_000_000


def write_stl(mesh_m: trimesh.Trimesh, path, unit: str = "mm", single_body: bool = True,
              checked: CheckedMesh | None = None) -> MeshReport:
    """Check a mesh given in metres and write it as binary STL in ``unit``.

    Parameters
    ----------
    mesh_m : trimesh.Trimesh
        Vertices in metres.
    path : path-like
    unit : {"mm", "m"}
        Millimetres for printing, metres for OpenFOAM.
    single_body : bool
        Require one body (:func:`~geomtools.meshcheck.check_mesh`).
    checked : CheckedMesh, optional
        The same check made before (:func:`checked_mesh`): taken instead of
        checking again when it was made under this file name, unit and
        ``single_body`` on a mesh of the same content.

    Returns
    -------
    MeshReport
        Of the mesh as a reader of the file sees it (volume in m^3).
    """
    if unit not in UNIT_SCALE:
        raise ValueError(f"unit must be one of {sorted(UNIT_SCALE)}, got {unit!r}")
    if checked is not None and checked.holds(mesh_m, Path(path).name, UNIT_SCALE[unit], single_body):
        report = checked.report
    else:
        report = check_mesh(mesh_m, Path(path).name, single_body=single_body, file_scale=UNIT_SCALE[unit])
    scaled = mesh_m.copy()
    scaled.apply_scale(UNIT_SCALE[unit])
    atomic_write_bytes(Path(path), trimesh.exchange.stl.export_stl(scaled))
    return report


@dataclass(frozen=True)
class CheckedMesh:
    """What :func:`~geomtools.meshcheck.check_mesh` found on a mesh, and on
    what: the file name, scale and ``single_body`` it was checked for, and
    the mesh's content hash (``hash(mesh)``, trimesh's, of its arrays)."""

    report: MeshReport
    name: str
    file_scale: float
    single_body: bool
    content: int

    def holds(self, mesh: trimesh.Trimesh, name: str, file_scale: float, single_body: bool) -> bool:
        """The check is the one ``check_mesh(mesh, name, single_body, file_scale)`` would make now."""
        return ((self.name, self.file_scale, self.single_body) == (name, file_scale, single_body)
                and self.content == hash(mesh))


def checked_mesh(mesh_m: trimesh.Trimesh, name: str, unit: str = "mm", single_body: bool = True) -> CheckedMesh:
    """:func:`~geomtools.meshcheck.check_mesh` of a mesh as its STL in ``unit``
    will store it, kept for :func:`write_stl`."""
    scale = UNIT_SCALE[unit]
    report = check_mesh(mesh_m, name, single_body=single_body, file_scale=scale)
    return CheckedMesh(report, name, scale, single_body, hash(mesh_m))


class StlFileError(InvalidDesign):
    """A file that cannot be read as an STL triangle mesh.

    Parameters
    ----------
    path : path-like
        The file.
    reason : str
        What is wrong with it, quoting the numbers at fault ("the file is
        empty (0 bytes)").
    field : str
        The design-record field the file was given for (``"stl"``), so that
        a command line can name its option.

    Notes
    -----
    The message is ``"<path>: <reason>"``; ``path`` and ``reason`` are kept
    apart as attributes for a caller that quotes the file itself.
    """

    def __init__(self, path, reason: str, field: str = "stl"):
        self.path = Path(path)
        self.reason = reason
        super().__init__(field, f"{path}: {reason}")


#: A binary STL: an 80-byte header, a little-endian uint32 triangle count,
#: then 50 bytes per triangle (normal and three vertices as float32, a
#: uint16 attribute).
_STL_HEADER_BYTES = 84
_STL_TRIANGLE_BYTES = 50
_STL_RECORD = np.dtype([("normal", "<f4", (3,)), ("vertices", "<f4", (3, 3)), ("attribute", "<u2")])

#: First bytes of formats that are sometimes given for an STL by mistake.
_MAGIC = ((b"\x1f\x8b", "a gzip-compressed file, not an STL; decompress it (gunzip) first"),
          (b"PK\x03\x04", "a ZIP archive, not an STL; extract the STL from it first"),
          (b"\x28\xb5\x2f\xfd", "a zstd-compressed file, not an STL; decompress it first"),
          (b"BZh", "a bzip2-compressed file, not an STL; decompress it first"),
          (b"\xfd7zXZ\x00", "an xz-compressed file, not an STL; decompress it first"))


def _text_kind(text: str) -> str:
    """What a text file that is no ASCII STL seems to be, as a clause."""
    lines = [line.strip() for line in text.splitlines() if line.strip()]
    first = lines[0] if lines else ""
    heads = {line.split()[0] for line in lines[:1000]}
    if first.lower() == "ply":
        return "a PLY file, not an STL; convert it to STL"
    if first.upper() in ("OFF", "COFF", "NOFF", "STOFF"):
        return "an OFF file, not an STL; convert it to STL"
    if first.startswith(("{", "[")):
        return "a JSON file, not an STL"
    if {"v", "f"} <= heads:
        return "a Wavefront OBJ file (v and f lines), not an STL; convert it to STL"
    return "a text file but not an ASCII STL (which starts with 'solid' and lists 'facet' blocks)"


def _parse_ascii_stl(path: Path, text: str) -> np.ndarray:
    """Triangles ``(n, 3, 3)`` of an ASCII STL, or :class:`StlFileError` naming the line at fault."""
    triangles: list[list[list[float]]] = []
    loop: list[list[float]] | None = None
    in_solid = False
    facet_line = 0
    for lineno, raw in enumerate(text.splitlines(), start=1):
        words = raw.split()
        if not words:
            continue
        key = words[0].lower()
        if key == "solid":
            if in_solid:
                raise StlFileError(path, f"line {lineno}: 'solid' inside a solid (a missing 'endsolid')")
            in_solid = True
        elif key == "endsolid":
            if loop is not None:
                raise StlFileError(path, f"line {lineno}: 'endsolid' inside the facet of line {facet_line}")
            in_solid = False
        elif not in_solid:
            raise StlFileError(path, f"line {lineno}: {raw.strip()[:40]!r} outside any 'solid' ... "
                                     "'endsolid' block")
        elif key == "facet":
            if loop is not None:
                raise StlFileError(path, f"line {lineno}: a facet begins before the facet of line "
                                         f"{facet_line} ends")
            loop, facet_line = [], lineno
        elif key in ("outer", "endloop"):
            if loop is None:
                raise StlFileError(path, f"line {lineno}: {key!r} outside a facet")
        elif key == "vertex":
            if loop is None:
                raise StlFileError(path, f"line {lineno}: 'vertex' outside a facet")
            if len(words) != 4:
                raise StlFileError(path, f"line {lineno}: a vertex needs three coordinates, got "
                                         f"{len(words) - 1}")
            try:
                loop.append([float(word) for word in words[1:]])
            except ValueError:
                bad = next(word for word in words[1:] if not _is_number(word))
                raise StlFileError(path, f"line {lineno}: vertex coordinate {bad!r} is not a number") from None
        elif key == "endfacet":
            if loop is None:
                raise StlFileError(path, f"line {lineno}: 'endfacet' without a facet")
            if len(loop) != 3:
                raise StlFileError(path, f"line {facet_line}: a facet with {len(loop)} vertices; STL "
                                         "facets are triangles (three vertices)")
            triangles.append(loop)
            loop = None
        else:
            raise StlFileError(path, f"line {lineno}: unknown keyword {words[0][:40]!r} (an ASCII STL "
                                     "holds solid, facet, outer loop, vertex, endloop, endfacet, endsolid)")
    if loop is not None:
        raise StlFileError(path, f"the facet of line {facet_line} never ends (a truncated file?)")
    return np.asarray(triangles, dtype=float).reshape(-1, 3, 3)


def _is_number(word: str) -> bool:
    try:
        float(word)
    except ValueError:
        return False
    return True


def _stl_triangles(path: Path) -> np.ndarray:
    """The triangles ``(n, 3, 3)`` of an STL file in its own unit, binary or ASCII.

    Raises
    ------
    StlFileError
        For a file that cannot be read, is no regular file (a device, a
        pipe) or longer than :data:`MAX_STL_BYTES`, is empty, is of another format, whose
        binary header's triangle count does not fit its size, or that holds
        no triangles or coordinates that are not finite numbers.
    """
    try:
        data = read_regular_file(path, MAX_STL_BYTES, "an STL file")
    except FileRefused as exc:
        raise StlFileError(path, exc.reason) from None
    size = len(data)
    if size == 0:
        raise StlFileError(path, "the file is empty (0 bytes)")
    for magic, what in _MAGIC:
        if data.startswith(magic):
            raise StlFileError(path, f"is {what}")
    if size >= _STL_HEADER_BYTES:
        count = int(np.frombuffer(data, "<u4", 1, 80)[0])
        if size == _STL_HEADER_BYTES + _STL_TRIANGLE_BYTES * count:
            records = np.frombuffer(data, _STL_RECORD, count, _STL_HEADER_BYTES)
            triangles = records["vertices"].astype(float)
            return _checked_triangles(path, triangles)
    text = None
    if b"\x00" not in data:
        try:
            text = data.decode("utf-8")
        except UnicodeDecodeError:
            text = None
    if text is not None:
        words = text.split(None, 1)
        if not words or words[0].lower() != "solid":
            raise StlFileError(path, f"is {_text_kind(text)}")
        return _checked_triangles(path, _parse_ascii_stl(path, text))
    if size < _STL_HEADER_BYTES:
        raise StlFileError(path, f"is {size} bytes long, shorter than the {_STL_HEADER_BYTES}-byte header "
                                 "of a binary STL, and not an ASCII STL either")
    expected = _STL_HEADER_BYTES + _STL_TRIANGLE_BYTES * count
    body = size - _STL_HEADER_BYTES
    fits = (f"; its {body} bytes after the header would hold {body // _STL_TRIANGLE_BYTES} triangles"
            if body % _STL_TRIANGLE_BYTES == 0 else
            f"; its {body} bytes after the header are no whole number of {_STL_TRIANGLE_BYTES}-byte triangles")
    raise StlFileError(path, f"its binary STL header gives {count:,} triangles, which take "
                             f"{_STL_HEADER_BYTES} + {_STL_TRIANGLE_BYTES} x {count:,} = {expected:,} bytes, "
                             f"but the file has {size:,} bytes (truncated or damaged){fits}")


def _checked_triangles(path: Path, triangles: np.ndarray) -> np.ndarray:
    """``triangles`` if there are some and every coordinate is finite."""
    if len(triangles) == 0:
        raise StlFileError(path, "holds no triangles")
    finite = np.isfinite(triangles).all(axis=(1, 2))
    if not finite.all():
        bad = np.flatnonzero(~finite)
        raise StlFileError(path, f"{len(bad):,} of its {len(triangles):,} triangles have coordinates that "
                                 f"are not finite numbers (NaN or infinity), the first is triangle {bad[0] + 1}")
    return triangles


def read_stl(path, unit: str, field: str = "stl") -> trimesh.Trimesh:
    """Read an STL whose file unit is ``unit`` and return it in metres.

    Binary and ASCII STL are read here rather than by a general loader, so
    that a broken file is refused with what is wrong with it instead of
    becoming an empty or partial mesh.  Vertices that are identical in the
    file are merged, which recovers the connectivity the checks of
    :mod:`geomtools.meshcheck` judge; whether the mesh is closed, oriented
    and one body is theirs to say, not this reader's.

    Parameters
    ----------
    path : path-like
        The STL file.
    unit : {"mm", "m"}
        The unit of its coordinates.
    field : str
        Field named by a refusal (see :class:`StlFileError`).

    Returns
    -------
    trimesh.Trimesh
        Vertices in metres.

    Raises
    ------
    ValueError
        For a unit other than ``"mm"`` and ``"m"``.
    StlFileError
        For a file that is missing, not a regular file (a folder, a device,
        a pipe), longer than :data:`MAX_STL_BYTES`, empty, not an STL (a gzip, OBJ or other
        text file), a binary STL whose header's triangle count does not fit
        the file's size, a malformed ASCII STL, no triangles, or a coordinate
        that is not a finite number.
    """
    if unit not in UNIT_SCALE:
        raise ValueError(f"unit must be one of {sorted(UNIT_SCALE)}, got {unit!r}")
    path = Path(path)
    try:
        triangles = _stl_triangles(path)
    except StlFileError as exc:
        raise StlFileError(exc.path, exc.reason, field) from None
    faces = np.arange(3 * len(triangles)).reshape(-1, 3)
    mesh = trimesh.Trimesh(vertices=triangles.reshape(-1, 3), faces=faces, process=True)
    mesh.apply_scale(1.0 / UNIT_SCALE[unit])
    return mesh
