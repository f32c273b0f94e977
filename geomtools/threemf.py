"""3MF files: named triangle meshes in millimetres, as slicers open them.

A 3MF file is a zip package (the 3D Manufacturing Format core
specification): ``[Content_Types].xml``, ``_rels/.rels`` and the model
``3D/3dmodel.model``, whose ``unit`` attribute says millimetres and whose
objects carry names, so a slicer shows the part by name at its true size
(an STL has neither).  The writer takes meshes in metres that the caller has
laid flat where they should print; it writes them where they are (every
build item untransformed).  The archive's entries carry a fixed time, so one
set of meshes always writes the same bytes.
"""

from __future__ import annotations

import io
import re
import zipfile
from collections.abc import Sequence
from pathlib import Path
from xml.etree import ElementTree

import numpy as np
import trimesh

from geomtools.atomic import atomic_write_bytes
from geomtools.errors import GeometryError, InvalidDesign
from geomtools.files import read_regular_file
from geomtools.meshcheck import MeshReport, check_mesh

__all__ = ["CORE_NAMESPACE", "MAX_3MF_BYTES", "MODEL_PATH", "read_3mf", "write_3mf"]

#: The 3MF core specification's namespace (2015/02, the one every slicer reads).
CORE_NAMESPACE = "http://schemas.microsoft.com/3dmanufacturing/core/2015/02"
#: Where the model lies inside the package.
MODEL_PATH = "3D/3dmodel.model"
#: The time stamped on every entry of the archive.
_ZIP_TIME = (2000, 1, 1, 0, 0, 0)
#: Digits after the point of a vertex coordinate, millimetres (1 nm).
_DECIMALS = 6
#: The largest 3MF file :func:`read_3mf` opens, bytes.
MAX_3MF_BYTES = 200_000_000
#: An object name: it is shown by the slicer and quoted in messages.
OBJECT_NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9._ -]{0,95}$")

_CONTENT_TYPES = (
    '<?xml version="1.0" encoding="UTF-8"?>\n'
    '<Types xmlns="http://schemas.openxmlformats.org/package/2006/content-types">'
    '<Default Extension="rels" ContentType="application/vnd.openxmlformats-package.relationships+xml"/>'
    '<Default Extension="model" ContentType="application/vnd.ms-package.3dmanufacturing-3dmodel+xml"/>'
    '</Types>\n')
_RELS = (
    '<?xml version="1.0" encoding="UTF-8"?>\n'
    '<Relationships xmlns="http://schemas.openxmlformats.org/package/2006/relationships">'
    f'<Relationship Target="/{MODEL_PATH}" Id="rel0" '
    'Type="http://schemas.microsoft.com/3dmanufacturing/2013/01/3dmodel"/>'
    '</Relationships>\n')


def _xml_text(value: str) -> str:
    return value.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;").replace('"', "&quot;")


def _mesh_xml(mesh_mm: trimesh.Trimesh) -> str:
    coords = np.char.mod(f"%.{_DECIMALS}f", np.asarray(mesh_mm.vertices, float))
    vertices = "".join(f'<vertex x="{x}" y="{y}" z="{z}"/>' for x, y, z in coords)
    triangles = "".join(f'<triangle v1="{a}" v2="{b}" v3="{c}"/>' for a, b, c in np.asarray(mesh_mm.faces, int))
    return f"<mesh><vertices>{vertices}</vertices><triangles>{triangles}</triangles></mesh>"


def write_3mf(objects: Sequence[tuple[str, trimesh.Trimesh]], path, title: str = "") -> list[MeshReport]:
    """Check each mesh (metres) and write them all as one 3MF file in millimetres.

    Parameters
    ----------
    objects : sequence of (str, trimesh.Trimesh)
        Each part's name and mesh, metres, placed where it prints.
    path : path-like
    title : str
        The model's ``Title`` metadata.

    Returns
    -------
    list of MeshReport
        Each mesh's check (:func:`geomtools.meshcheck.check_mesh`), volume in m^3.

    Raises
    ------
    InvalidDesign
        For an empty list, or a name that is empty, repeated or not plain text.
    MeshDefect
        For a mesh that is not one closed, oriented body (nothing is written).
    """
    if not objects:
        raise InvalidDesign("parts", "a 3MF file needs at least one part")
    names = [name for name, _ in objects]
    for name in names:
        if not isinstance(name, str) or not OBJECT_NAME.match(name):
            raise InvalidDesign("part", f"3MF object name {name!r} must be 1-96 letters, digits, ' ', '.', "
                                        f"'_' or '-'")
    if len(set(names)) != len(names):
        raise InvalidDesign("part", f"3MF object names repeat: {sorted({n for n in names if names.count(n) > 1})}")
    reports, bodies = [], []
    for index, (name, mesh_m) in enumerate(objects, start=1):
        reports.append(check_mesh(mesh_m, f"{name} (3MF)", single_body=True, file_scale=1000.0))
        scaled = mesh_m.copy()
        scaled.apply_scale(1000.0)
        bodies.append(f'<object id="{index}" name="{_xml_text(name)}" type="model">{_mesh_xml(scaled)}</object>')
    items = "".join(f'<item objectid="{index}"/>' for index in range(1, len(objects) + 1))
    model = ('<?xml version="1.0" encoding="UTF-8"?>\n'
             f'<model unit="millimeter" xml:lang="en-US" xmlns="{CORE_NAMESPACE}">'
             f'<metadata name="Title">{_xml_text(title)}</metadata>'
             '<metadata name="Application">aerotail</metadata>'
             f'<resources>{"".join(bodies)}</resources><build>{items}</build></model>\n')
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w", compression=zipfile.ZIP_DEFLATED) as package:
        for entry, text in (("[Content_Types].xml", _CONTENT_TYPES), ("_rels/.rels", _RELS), (MODEL_PATH, model)):
            info = zipfile.ZipInfo(entry, date_time=_ZIP_TIME)
            info.compress_type = zipfile.ZIP_DEFLATED
            package.writestr(info, text)
    atomic_write_bytes(Path(path), buffer.getvalue())
    return reports


def read_3mf(path) -> tuple[str, list[tuple[str, trimesh.Trimesh]]]:
    """The unit and the named meshes (metres) of a 3MF file.

    Raises
    ------
    GeometryError
        When the file is not a 3MF package, or its model uses a unit other
        than millimetres, or an object has no mesh.
    """
    data = read_regular_file(Path(path), MAX_3MF_BYTES, "3MF file")
    try:
        with zipfile.ZipFile(io.BytesIO(data)) as package:
            model = ElementTree.fromstring(package.read(MODEL_PATH))
    except (zipfile.BadZipFile, KeyError, ElementTree.ParseError) as exc:
        raise GeometryError(f"{path} is not a 3MF file this reads: {exc}") from None
    ns = {"m": CORE_NAMESPACE}
    unit = model.get("unit", "millimeter")
    if unit != "millimeter":
        raise GeometryError(f"{path}: the model's unit is {unit!r}, not millimetres")
    parts = []
    for obj in model.findall("m:resources/m:object", ns):
        mesh = obj.find("m:mesh", ns)
        if mesh is None:
            raise GeometryError(f"{path}: object {obj.get('name')!r} has no mesh")
        vertices = np.array([[float(v.get(k)) for k in "xyz"] for v in mesh.findall("m:vertices/m:vertex", ns)])
        faces = np.array([[int(t.get(k)) for k in ("v1", "v2", "v3")] for t in mesh.findall("m:triangles/m:triangle", ns)])
        parts.append((obj.get("name", ""), trimesh.Trimesh(vertices / 1000.0, faces, process=False)))
    return unit, parts
