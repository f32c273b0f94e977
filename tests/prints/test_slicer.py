"""The slicer (prints.slicer): durations, a missing, failing or hung PrusaSlicer."""

from __future__ import annotations

import time
from pathlib import Path

import pytest

from geomtools.errors import MissingComponent
from geomtools.processes import TERM_GRACE_S, StallBound
from print_cases import MK3S, PLA, box, needs_slicer
from prints.manifest import MANIFEST, write_prints
from prints.orient import orient_flat
from prints.partset import PrintPart
from prints.slicer import SliceFailed, find_slicer, parse_duration_s, slice_stl


@pytest.mark.parametrize("text, seconds", [("6m 26s", 386), ("1d 2h 3m 4s", 93784), ("45s", 45),
                                           ("2h 0m 0s", 7200)])
def test_duration_parsing(text, seconds):
    assert parse_duration_s(text) == seconds


def test_duration_parsing_refuses_other_text():
    with pytest.raises(ValueError, match="not a PrusaSlicer duration"):
        parse_duration_s("about an hour")


def test_missing_slicer_says_what_to_install(tmp_path):
    with pytest.raises(MissingComponent, match="apt-get install prusa-slicer"):
        find_slicer(tmp_path / "no-such" / "prusa-slicer")
    part = PrintPart("cube", "test", orient_flat(box((10, 10, 10)), MK3S.bed_size_m).mesh, PLA)
    with pytest.raises(MissingComponent, match="apt-get install prusa-slicer"):
        write_prints([part], tmp_path / "out", slicer=tmp_path / "no-such" / "prusa-slicer")
    assert not (tmp_path / "out" / MANIFEST).exists()


@needs_slicer
def test_slicer_failure_carries_its_stderr(tmp_path):
    junk = tmp_path / "junk.stl"
    junk.write_text("solid nothing\nendsolid nothing\n")
    config = tmp_path / "fff.ini"
    config.write_text(MK3S.slicer_config(PLA))
    with pytest.raises(SliceFailed, match="output ends") as info:
        slice_stl(junk, config, tmp_path / "junk.gcode", "fff", PLA.density_g_per_cm3)
    assert info.value.returncode != 0
    assert "junk.stl" in info.value.stderr_tail
    assert not (tmp_path / "junk.gcode").exists()


def test_a_slicer_that_hangs_is_ended_with_what_it_started(tmp_path):
    """A slicer that starts a child and then never writes: ended within its
    bound, reported as hung, and neither process is left."""
    fake = tmp_path / "prusa-slicer"
    pids = tmp_path / "pids"
    fake.write_text(f"#!/bin/sh\nsleep 600 &\necho $$ $! > {pids}\nwait\n")
    fake.chmod(0o755)
    stl = tmp_path / "cube.stl"
    stl.write_text("solid nothing\nendsolid nothing\n")
    t0 = time.monotonic()
    with pytest.raises(SliceFailed, match=r"PrusaSlicer hung slicing cube.stl: no progress for \d"):
        slice_stl(stl, tmp_path / "fff.ini", tmp_path / "cube.gcode", "fff", 1.24, slicer=fake,
                  stall=StallBound(floor_s=1.0, pace_factor=2.0))
    assert time.monotonic() - t0 < 1.0 + 2.0 + TERM_GRACE_S
    for pid in pids.read_text().split():
        assert not Path(f"/proc/{pid}").exists() or "Z" in Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1][:3]
