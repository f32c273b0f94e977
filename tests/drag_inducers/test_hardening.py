"""Hostile input to the di and study commands, the output-folder rule and the
one error path of the ``aerotail`` command."""

from __future__ import annotations

import os
import re
from pathlib import Path

import click
import pytest

from aerotail.cli import cli, main
from geomtools.errors import InvalidDesign
from geomtools.outdir import OutputKind, claim_folder, remove_stale

A2 = ["di", "build", "--ribs", "2", "--rim", "3.5cm", "--frame-length", "12cm", "--film", "semi-cylinder",
      "--style", "2"]
C2_DOME = ["di", "build", "--ribs", "3", "--rim", "1.55cm", "--frame-length", "12cm", "--film", "dome"]
TORQUE = ["di", "torque", "--ribs", "3", "--rim", "1.55cm", "--frame-length", "12cm", "--omega", "150"]


def run(capsys, *args) -> tuple[int, str, str]:
    """The command as a user runs it (through main), with its exit status and output."""
    status = main([str(a) for a in args])
    out, err = capsys.readouterr()
    return status, out, err


def one_error(capsys, *args, status: int = 2) -> str:
    code, out, err = run(capsys, *args)
    assert code == status, err
    lines = err.splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("aerotail: error: ") and "Traceback" not in err
    return lines[0]


# --------------------------------------------------------------------------- the folder rule


KIND = OutputKind("test folder", ("record.json",), ("record.json", "part.stl", "picture.png", "sub"))


def test_an_absent_folder_is_made_and_an_empty_or_own_one_is_taken(tmp_path):
    assert claim_folder(tmp_path / "a" / "b", KIND).is_dir()
    (tmp_path / "own").mkdir()
    (tmp_path / "own" / "record.json").write_text("{}")
    (tmp_path / "own" / "notes.txt").write_text("mine")  # beside a record: still its folder
    assert claim_folder(tmp_path / "own", KIND) == tmp_path / "own"
    (tmp_path / "killed").mkdir()
    (tmp_path / "killed" / "part.stl").write_text("solid")
    (tmp_path / "killed" / ".picture.png.k3x9_q").write_text("")  # an atomic write cut short
    assert claim_folder(tmp_path / "killed", KIND) == tmp_path / "killed"


def test_a_folder_of_other_files_a_file_and_an_empty_name_are_refused(tmp_path):
    user = tmp_path / "user"
    user.mkdir()
    for name in ("keep.txt", "a.txt", "b.txt", "c.txt"):
        (user / name).write_text("mine")
    with pytest.raises(InvalidDesign, match=r"holds files that are not a test folder's \(a\.txt, b\.txt, "
                                            r"c\.txt and 1 more\)"):
        claim_folder(user, KIND, overwrite=True)
    assert sorted(os.listdir(user)) == ["a.txt", "b.txt", "c.txt", "keep.txt"]
    with pytest.raises(InvalidDesign, match="exists and is not a folder"):
        claim_folder(user / "keep.txt", KIND)
    for empty in ("", "  "):
        with pytest.raises(InvalidDesign, match="empty"):
            claim_folder(empty, KIND)


def test_overwrite_empties_only_an_own_folder_and_never_the_current_one(tmp_path, monkeypatch):
    own = tmp_path / "own"
    own.mkdir()
    (own / "record.json").write_text("{}")
    (own / "part.stl").write_text("solid")
    assert claim_folder(own, KIND, overwrite=True) == own and os.listdir(own) == []
    (own / "record.json").write_text("{}")
    monkeypatch.chdir(own)
    with pytest.raises(InvalidDesign, match="current directory"):
        claim_folder(".", KIND, overwrite=True)
    inner = own / "inner"
    inner.mkdir()
    monkeypatch.chdir(inner)
    with pytest.raises(InvalidDesign, match="parent of the current directory"):
        claim_folder("..", KIND, overwrite=True)
    assert (own / "record.json").is_file()


def test_unusable_places_are_refused_as_such(tmp_path):
    (tmp_path / "file").write_text("x")
    with pytest.raises(InvalidDesign, match="cannot use .*file/sub"):
        claim_folder(tmp_path / "file" / "sub", KIND)
    with pytest.raises(InvalidDesign, match="cannot use"):
        claim_folder("/proc/aerotail-not-here", KIND)
    with pytest.raises(InvalidDesign, match="cannot use .*name too long"):
        claim_folder(tmp_path / ("x" * 300), KIND)


def test_stale_names_of_the_kind_go_and_nothing_else(tmp_path):
    for name in ("record.json", "part.stl", "picture.png", "mine.txt"):
        (tmp_path / name).write_text("x")
    (tmp_path / "sub").mkdir()
    (tmp_path / "sub" / "deep.txt").write_text("x")
    assert remove_stale(tmp_path, KIND, {"record.json", "part.stl"}) == ["picture.png", "sub"]
    assert sorted(os.listdir(tmp_path)) == ["mine.txt", "part.stl", "record.json"]


# --------------------------------------------------------------------------- di build and di shape


def test_di_build_never_writes_among_a_users_files(capsys, tmp_path):
    user = tmp_path / "user"
    user.mkdir()
    (user / "keep.txt").write_text("mine")
    line = one_error(capsys, *A2, "--out", user)
    assert line == (f"aerotail: error: --out: {user} holds files that are not a T-frame DI part set's (keep.txt); "
                    f"choose a new or empty folder")
    assert os.listdir(user) == ["keep.txt"]
    assert one_error(capsys, *A2, "--out", "") == "aerotail: error: --out: the output folder is empty; name a folder"
    assert "keep.txt' is a file" in one_error(capsys, *A2, "--out", user / "keep.txt")


def test_a_rebuild_without_preview_removes_the_old_preview(capsys, tmp_path):
    out = tmp_path / "a2"
    code, _, err = run(capsys, *A2, "--out", out, "--json")
    assert code == 0, err
    assert (out / "preview.png").is_file()
    (out / "notes.txt").write_text("the user's own note")
    code, _, err = run(capsys, *A2, "--out", out, "--no-preview", "--json")
    assert code == 0 and err == "", err
    assert not (out / "preview.png").exists()
    assert (out / "notes.txt").read_text() == "the user's own note"
    assert {"design.json", "frame.stl", "film.stl", "mould.stl", "di.stl", "tail.stl"} <= set(os.listdir(out))


@pytest.mark.parametrize("args, expected", [
    (C2_DOME + ["--dome-depth", "50cm"], "--dome-depth: dome depth 500 mm is deeper than the frame is long (120 mm)"),
    (C2_DOME + ["--dome-depth", "1km"], "--dome-depth '1km': is beyond any sensible length (at most 10000cm in size)"),
    (C2_DOME[:-1] + ["flat", "--dome-depth", "1cm"], "--dome-depth: a dome depth applies to a dome film only"),
    (C2_DOME + ["--arch", "long"], "--arch 'long': applies to a semi-cylinder film only, not to --film dome"),
    (A2 + ["--segments", "100000"], "--segments '100000': must be from 8 to 128"),
    (A2 + ["--segments", "7"], "--segments '7': must be from 8 to 128"),
])
def test_di_build_refuses_options_that_do_not_apply_or_explode(capsys, tmp_path, args, expected):
    line = one_error(capsys, *args, "--out", tmp_path / "d")
    assert expected in line
    assert not (tmp_path / "d").exists()


def test_di_shape_refuses_huge_facet_counts(capsys, tmp_path):
    line = one_error(capsys, "di", "shape", "hemisphere", "--segments", "100000", "--out", tmp_path / "h")
    assert "--segments" in line and "from 16 to 512" in line
    assert not (tmp_path / "h").exists()


@pytest.mark.parametrize("args, expected", [
    (TORQUE + ["--cd", "1e300"], "--cd '1e300': must be at most 10"),
    (TORQUE + ["--cd", "1.4", "--count", "17"], "--count: DI count must be an integer from 1 to 16, got 17"),
    (["di", "speed", "--torque", "11mNm", "--cd", "11", "--area", "5cm2", "--lever-arm", "10cm"],
     "--cd '11': must be at most 10"),
])
def test_torque_and_speed_refuse_a_cd_or_count_beyond_sense(capsys, args, expected):
    assert expected in one_error(capsys, *args)


# --------------------------------------------------------------------------- study run


def test_study_run_refuses_a_folder_of_other_files_and_an_empty_name(capsys, tmp_path):
    user = tmp_path / "mine"
    user.mkdir()
    (user / "thesis.tex").write_text("mine")
    line = one_error(capsys, "study", "run", "--out", user, "--no-cfd", "--no-preview")
    assert "--out" in line and "not a study folder's (thesis.tex)" in line
    assert os.listdir(user) == ["thesis.tex"]
    assert "empty" in one_error(capsys, "study", "run", "--out", "", "--no-cfd")


# --------------------------------------------------------------------------- the error path


@pytest.mark.parametrize("out", ["/proc/aerotail-no", "FILE/sub", "x" * 300])
def test_unwritable_output_is_one_line_exit_2(capsys, tmp_path, out):
    (tmp_path / "FILE").write_text("x")
    target = tmp_path / out if not out.startswith("/") else Path(out)
    line = one_error(capsys, *A2, "--out", target)
    assert line.startswith("aerotail: error: --out: cannot use ")


def test_a_bug_is_one_line_exit_1_with_its_traceback_in_a_log(capsys, tmp_path, monkeypatch):
    monkeypatch.setenv("AEROTAIL_LOG_DIR", str(tmp_path / "logs"))

    @click.command("explode")
    def explode():
        raise ZeroDivisionError("division by zero in a helper")

    cli.add_command(explode)
    try:
        line = one_error(capsys, "explode", status=1)
    finally:
        cli.commands.pop("explode")
    match = re.fullmatch(r"aerotail: error: internal error \(ZeroDivisionError: division by zero in a helper\); "
                         r"the traceback is in (\S+\.log); please report it", line)
    assert match, line
    log = Path(match.group(1))
    assert log.parent == tmp_path / "logs"
    text = log.read_text()
    assert "Traceback (most recent call last)" in text and "raise ZeroDivisionError" in text


def test_an_os_error_on_a_users_file_is_exit_2(capsys, monkeypatch):
    @click.command("deny")
    def deny():
        raise PermissionError(13, "Permission denied", "/srv/data/results.csv")

    cli.add_command(deny)
    try:
        line = one_error(capsys, "deny")
    finally:
        cli.commands.pop("deny")
    assert line == "aerotail: error: /srv/data/results.csv: permission denied"


@pytest.mark.parametrize("args, expected", [
    (["gears", "design", "--body-mass", "1", "--jump-height", "1", "--stroke", "1e300"],
     "--stroke '1e300': is beyond any sensible length (at most 100m in size)"),
    (["gears", "design", "--body-mass", "1e-300", "--jump-height", "1", "--stroke", "1"],
     "--body-mass '1e-300': is too small to mean anything (below 1e-12 kg)"),
    (["frame", "budget", "--balancer-mass", "5g", "--fraction", "1e7", "--section-diameter", "2mm",
      "--density", "1.11g/cm3"], "--fraction '1e7': is beyond any sensible number (at most 1e+06 in size)"),
    (TORQUE + ["--cd", "1.4", "--tail-radius", "1km"], "--tail-radius '1km': is beyond any sensible length"),
])
def test_quantities_beyond_any_sense_are_refused(capsys, args, expected):
    assert expected in one_error(capsys, *args)
