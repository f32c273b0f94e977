"""Writing meshes: metres inside, millimetres at the print boundary.

Every writer checks the mesh first and refuses to write a broken one.
"""

from __future__ import annotations

import math
import os
import tempfile
from pathlib import Path

import numpy as np

import trimesh

from geomtools.meshcheck import MeshReport, check_mesh

#: Scale from the internal unit (metre) to each file unit.
UNIT_SCALE = {"m": 1.0, "mm": 1000.0}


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
    atomic_write_bytes(path, text.encode("utf-8"))


def write_stl(mesh_m: trimesh.Trimesh, path, unit: str = "mm", single_body: bool = True) -> MeshReport:
    """Check a mesh given in metres and write it as binary STL in ``unit``.

    Parameters
    ----------
    mesh_m : trimesh.Trimesh
        Vertices in metres.
    path : path-like
    unit : {"mm", "m"}
        Millimetres for printing, metres for OpenFOAM.

    Returns
    -------
    MeshReport
        Of the mesh as a reader of the file sees it (volume in m^3).
    """
    if unit not in UNIT_SCALE:
        raise ValueError(f"unit must be one of {sorted(UNIT_SCALE)}, got {unit!r}")
    report = check_mesh(mesh_m, Path(path).name, single_body=single_body, file_scale=UNIT_SCALE[unit])
    scaled = mesh_m.copy()
    scaled.apply_scale(UNIT_SCALE[unit])
    atomic_write_bytes(Path(path), trimesh.exchange.stl.export_stl(scaled))
    return report


def read_stl(path, unit: str) -> trimesh.Trimesh:
    """Read an STL whose file unit is ``unit`` and return it in metres."""
    if unit not in UNIT_SCALE:
        raise ValueError(f"unit must be one of {sorted(UNIT_SCALE)}, got {unit!r}")
    mesh = trimesh.load_mesh(Path(path), file_type="stl")
    mesh.apply_scale(1.0 / UNIT_SCALE[unit])
    return mesh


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
