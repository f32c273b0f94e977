"""Reading an input file whole, in bounded time and memory (geomtools.files)."""

import os

import pytest

from geomtools.errors import AerotailError
from geomtools.files import FileRefused, read_regular_file


def test_a_regular_file_within_its_bound_is_read_whole(tmp_path):
    path = tmp_path / "part.stl"
    path.write_bytes(b"x" * 10)
    assert read_regular_file(path, 10, "an STL file") == b"x" * 10


def test_a_file_past_its_bound_is_refused_quoting_both_sizes(tmp_path):
    path = tmp_path / "part.stl"
    path.write_bytes(b"x" * 11)
    with pytest.raises(FileRefused) as info:
        read_regular_file(path, 10, "an STL file")
    assert info.value.path == path
    assert info.value.reason == "is 11 bytes long, more than the 10 bytes an STL file may hold"
    assert str(info.value) == f"{path}: {info.value.reason}"
    assert isinstance(info.value, AerotailError)


@pytest.mark.parametrize("make, reason", [
    (lambda path: None, "no such file"),
    (lambda path: path.mkdir(), "is a folder, not a record file"),
    (lambda path: os.mkfifo(path), "is a pipe, not a regular file; a record file must be one"),
])
def test_what_is_not_a_regular_file_is_refused_without_blocking(tmp_path, make, reason):
    path = tmp_path / "record.json"
    make(path)
    with pytest.raises(FileRefused) as info:
        read_regular_file(path, 1000, "a record file")
    assert info.value.reason == reason


def test_a_device_is_refused_before_any_byte_is_read():
    with pytest.raises(FileRefused, match="is a character device, not a regular file"):
        read_regular_file("/dev/zero", 1000, "an STL file")
