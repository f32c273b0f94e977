"""Staged runs (``geomtools.outdir.staged_folder``): built beside the folder, swapped in whole.

The signals here are real but raised in this process; the tests that signal
a real ``aerotail`` process mid-run are in
``tests/aerotail/test_cli_interrupted_rebuilds.py``.
"""

import os
import signal
import stat
import subprocess
import sys

import pytest

from geomtools import processes
from geomtools.errors import InvalidDesign
from geomtools.outdir import OutputKind, claim_folder, staged_folder

KIND = OutputKind("test folder", ("record.json",), ("record.json", "part.stl", "picture.png", "sub"),
                  staged=True)


def earlier_run(folder, *names, notes=True):
    folder.mkdir(parents=True)
    for name in ("record.json", "part.stl", *names):
        (folder / name).write_text(f"old {name}")
    if notes:
        (folder / "notes.txt").write_text("mine")  # not the kind's: a user's, beside the record


def contents(folder) -> dict:
    return {p.name: p.read_text() for p in sorted(folder.iterdir())}


def dead_pid() -> int:
    """The number of a process that has ended (and been reaped)."""
    done = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True,
                          text=True, check=True)
    return int(done.stdout)


def test_a_run_replaces_the_folder_whole_and_keeps_a_users_files(tmp_path):
    out = tmp_path / "F"
    earlier_run(out, "picture.png")
    out.chmod(0o750)
    with staged_folder(out, KIND) as build:
        assert build.parent == tmp_path and build.name.startswith(".F.aerotail-")
        assert contents(out)["record.json"] == "old record.json"  # untouched while the run writes
        (build / "part.stl").write_text("new part.stl")
        (build / "record.json").write_text("new record.json")
    # The earlier picture is not this run's, the user's notes are carried over.
    assert contents(out) == {"notes.txt": "mine", "part.stl": "new part.stl", "record.json": "new record.json"}
    assert stat.S_IMODE(out.stat().st_mode) == 0o750
    assert sorted(os.listdir(tmp_path)) == ["F"]


def test_a_first_run_makes_the_folder_and_replaces_an_empty_one(tmp_path):
    with staged_folder(tmp_path / "a" / "new", KIND) as build:
        (build / "record.json").write_text("1")
    assert contents(tmp_path / "a" / "new") == {"record.json": "1"}
    (tmp_path / "empty").mkdir()
    with staged_folder(tmp_path / "empty", KIND) as build:
        (build / "record.json").write_text("2")
    assert contents(tmp_path / "empty") == {"record.json": "2"}


def test_a_run_that_fails_or_is_interrupted_leaves_the_earlier_one_and_nothing_beside(tmp_path):
    out = tmp_path / "F"
    earlier_run(out)
    before = contents(out)
    for error in (InvalidDesign("x", "refused"), KeyboardInterrupt()):
        with pytest.raises(type(error)):
            with staged_folder(out, KIND) as build:
                (build / "part.stl").write_text("new part.stl")
                raise error
        assert contents(out) == before
        assert sorted(os.listdir(tmp_path)) == ["F"]


def test_an_interrupt_a_library_swallowed_still_stops_the_swap(tmp_path):
    """trimesh imports its optional parts under ``except BaseException``: an
    interrupt raised there is lost as an exception but not as an interrupt."""
    out = tmp_path / "F"
    earlier_run(out)
    before = contents(out)
    processes.install_interrupt_handlers()
    try:
        with pytest.raises(processes.Interrupted) as caught:
            with staged_folder(out, KIND) as build:
                (build / "record.json").write_text("new")
                try:
                    signal.raise_signal(signal.SIGINT)
                except BaseException:  # what the library does
                    pass
        assert caught.value.exit_status == 130
        with pytest.raises(processes.Interrupted):
            claim_folder(out, KIND)  # nor does a next step start
    finally:
        processes.restore_interrupt_handlers()
        processes.install_interrupt_handlers()  # forget the interrupt: the handlers start afresh
        processes.restore_interrupt_handlers()
    assert contents(out) == before
    assert sorted(os.listdir(tmp_path)) == ["F"]


def test_what_a_killed_run_left_is_cleared_by_the_next_claim(tmp_path):
    out = tmp_path / "F"
    earlier_run(out)
    pid = dead_pid()
    unfinished = tmp_path / f".F.aerotail-{pid}-0123abcd.new"
    unfinished.mkdir()
    (unfinished / "part.stl").write_text("half")
    other = tmp_path / ".G.aerotail-1-0123abcd.new"  # another folder's: left alone
    other.mkdir()
    running = tmp_path / f".F.aerotail-{os.getppid()}-89abcdef.new"  # a live process's: left alone
    running.mkdir()
    assert claim_folder(out, KIND) == out
    assert sorted(os.listdir(tmp_path)) == sorted(["F", other.name, running.name])
    assert contents(out)["part.stl"] == "old part.stl"


def test_a_swap_cut_short_between_its_renames_is_completed(tmp_path):
    """Killed after the earlier folder went aside and before the new one came in."""
    out = tmp_path / "F"
    pid = dead_pid()
    aside = tmp_path / f".F.aerotail-{pid}-0123abcd.old"
    earlier_run(aside)
    whole = tmp_path / f".F.aerotail-{pid}-0123abcd.new"
    whole.mkdir()
    (whole / "record.json").write_text("new record.json")
    claim_folder(out, KIND)
    assert contents(out) == {"notes.txt": "mine", "record.json": "new record.json"}
    assert sorted(os.listdir(tmp_path)) == ["F"]
    # Only the earlier run aside, the new one lost: the earlier one is put back.
    earlier_run(tmp_path / f".H.aerotail-{pid}-0123abcd.old", notes=False)
    claim_folder(tmp_path / "H", KIND)
    assert contents(tmp_path / "H") == {"part.stl": "old part.stl", "record.json": "old record.json"}


def test_a_hidden_folder_of_a_staged_sub_folder_is_the_kinds_own(tmp_path):
    outer = OutputKind("outer folder", ("outer.json",), ("outer.json", "best"))
    assert outer.is_own(".best.aerotail-12-0123abcd.new")
    assert not outer.is_own(".other.aerotail-12-0123abcd.new")
    assert not outer.is_own(".bestx.aerotail-12-0123abcd.new")


def test_the_current_directory_and_its_parents_are_never_replaced(tmp_path, monkeypatch):
    out = tmp_path / "F"
    earlier_run(out)
    monkeypatch.chdir(out)
    for path in (".", ".."):
        with pytest.raises(InvalidDesign, match="will not replace"):
            claim_folder(path, KIND)
        with pytest.raises(InvalidDesign, match="will not replace"):
            with staged_folder(path, KIND):
                pass
    assert "notes.txt" in os.listdir(out)


def test_a_long_folder_name_gets_a_short_hidden_one(tmp_path):
    name = "x" * 250
    with staged_folder(tmp_path / name, KIND) as build:
        assert len(build.name) < 255
        (build / "record.json").write_text("1")
    assert contents(tmp_path / name) == {"record.json": "1"}
    assert os.listdir(tmp_path) == [name]
