"""STL export (geomtools.export): millimetres at the boundary, whole files or none."""

import stat
import struct

import numpy as np
import pytest

from geomtools.errors import MeshDefect
from geomtools.atomic import atomic_write_text
from geomtools.export import read_stl, write_stl
from mesh_cases import CUBE_M, cube


def raw_stl_vertices(path) -> np.ndarray:
    """Vertices of a binary STL exactly as stored (file unit, float32), (3f, 3).

    Binary STL: an 80-byte header, a uint32 triangle count, then per
    triangle a normal and three vertices (12 little-endian float32) and a
    uint16 attribute.
    """
    data = open(path, "rb").read()
    (count,) = struct.unpack_from("<I", data, 80)
    assert len(data) == 84 + 50 * count
    record = np.dtype([("normal", "<f4", 3), ("vertices", "<f4", (3, 3)), ("attr", "<u2")])
    triangles = np.frombuffer(data, dtype=record, count=count, offset=84)
    return triangles["vertices"].reshape(-1, 3).astype(float)


def test_stl_in_millimetres_reads_back_in_metres(tmp_path):
    path = tmp_path / "cube.stl"
    report = write_stl(cube(), path, unit="mm")
    assert report.volume == pytest.approx(CUBE_M ** 3, rel=1e-6)
    # the file itself holds millimetres ...
    raw = raw_stl_vertices(path)
    np.testing.assert_allclose(np.ptp(raw, axis=0), 10.0, rtol=1e-6)
    np.testing.assert_allclose(raw.min(axis=0), [15.0, -5.0, 0.0], atol=1e-5)
    # ... and reading it as millimetres gives metres back
    back = read_stl(path, unit="mm")
    assert back.is_watertight
    np.testing.assert_allclose(back.extents, CUBE_M, rtol=1e-6)
    np.testing.assert_allclose(back.bounds[0], [0.015, -0.005, 0.0], atol=1e-8)
    assert back.volume == pytest.approx(CUBE_M ** 3, rel=1e-5)


def test_stl_in_metres_holds_metres(tmp_path):
    path = tmp_path / "cube_m.stl"
    write_stl(cube(), path, unit="m")
    np.testing.assert_allclose(np.ptp(raw_stl_vertices(path), axis=0), 0.01, rtol=1e-6)
    np.testing.assert_allclose(read_stl(path, unit="m").extents, CUBE_M, rtol=1e-6)


def test_stl_units_are_only_mm_and_m(tmp_path):
    with pytest.raises(ValueError, match="unit"):
        write_stl(cube(), tmp_path / "cube.stl", unit="cm")
    with pytest.raises(ValueError, match="unit"):
        read_stl(tmp_path / "cube.stl", unit="inch")
    assert list(tmp_path.iterdir()) == []


def test_broken_mesh_is_refused_and_no_file_appears(tmp_path):
    box = cube()
    box.update_faces(np.arange(len(box.faces)) != 3)
    target = tmp_path / "parts" / "open.stl"
    with pytest.raises(MeshDefect, match=r"^open\.stl: "):
        write_stl(box, target)
    assert not target.exists()
    assert not (tmp_path / "parts").exists() or list((tmp_path / "parts").iterdir()) == []


def test_atomic_write_leaves_no_temporary_file(tmp_path):
    write_stl(cube(), tmp_path / "cube.stl")
    atomic_write_text(tmp_path / "record.json", "{}\n")
    write_stl(cube(), tmp_path / "cube.stl")  # replacing an existing file
    assert sorted(p.name for p in tmp_path.iterdir()) == ["cube.stl", "record.json"]
    assert (tmp_path / "record.json").read_text() == "{}\n"


def test_atomic_write_gives_the_permissions_of_a_plain_write(tmp_path):
    """Regression: a file written through a temporary file must end up with
    the mode a plain ``open(..., "w")`` gives under the current umask (as
    preview.png, written directly, does), not the private 0600 of a
    ``tempfile.mkstemp`` file, or a print server or a second user cannot
    read the parts."""
    plain = tmp_path / "plain.txt"
    plain.write_text("x")
    atomic_write_text(tmp_path / "record.json", "{}\n")
    write_stl(cube(), tmp_path / "cube.stl")
    expected = stat.S_IMODE(plain.stat().st_mode)
    assert stat.S_IMODE((tmp_path / "record.json").stat().st_mode) == expected
    assert stat.S_IMODE((tmp_path / "cube.stl").stat().st_mode) == expected
