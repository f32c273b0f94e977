"""One output-folder rule for every command that writes a folder.

A folder holding another command's output (its record) is refused in one
line naming what it holds and ``--overwrite``, and replaced with
``--overwrite``; a refused or failed run leaves no folder it made behind.
Everything runs in process through :func:`aerotail.cli.main`.
"""

import json

import pytest

from aerotail.cli import main
from aerotail.cli._common import claimed
from aerotail.cli.outputs import FOLDER_KINDS
from cli_helpers import run_error

#: Each folder-writing command with inputs that pass its checks up to its
#: folder (quick ones: the folder is refused before the long work).
COMMANDS = {
    "di build": ["di", "build", "--ribs", "2", "--rim", "3cm", "--no-preview"],
    "di shape": ["di", "shape", "plate", "--perimeter", "8cm", "--no-preview"],
    "di search": ["di", "search", "--trials", "1"],
    "gears spur": ["gears", "spur", "--teeth", "12", "--module", "1mm"],
    "gears build": ["gears", "build", "--g0", "1.96", "--slope", "0.306/rad", "--centre-distance", "3cm",
                    "--teeth", "20", "--pressure-angle", "14.5deg", "--no-pictures"],
    "gears choose": ["gears", "choose", "--g0", "1.2", "--slope", "0.2/rad", "--turn", "180deg",
                     "--centre-distance", "3cm", "--material", "pla", "--thickness-max", "6mm",
                     "--face-widths", "3mm,6mm", "--teeth", "8", "--pressure-angles", "20", "--addenda", "1",
                     "--torque", "0.05N*m", "--bore", "round:3mm"],
    "gears search": ["gears", "search", "--body-mass", "100g", "--jump-height", "1m", "--stroke", "0.2m",
                     "--actuator", "ideal", "--actuator-mass", "10g", "--material", "pla",
                     "--max-centre-distance", "3cm", "--thickness-max", "8mm", "--trials", "1"],
    "rank": ["rank", "{root}/cds.csv", "--omega", "150rad/s"],
    "study run": ["study", "run", "--no-cfd"],
    "cfd case": ["cfd", "case", "--design", "{root}/plate/design.json"],
    "cfd rotor-case": ["cfd", "rotor-case", "--stl", "{root}/plate/di.stl", "--omega", "100rad/s"],
    "prints": ["prints", "{root}/di", "--no-slice"],
}

#: A failing run of each, refused after its folder was claimed where the
#: command allows one (the rest before), into a folder two levels deep.
FAILING = {
    "di build": ["di", "build", "--ribs", "2", "--rim", "3cm", "--frame-length", "1cm"],
    "di shape": ["di", "shape", "hat", "--set", "top_scale=2", "--no-preview"],
    "di search": ["di", "search", "--trials", "1", "--storage", "sqlite:////nonexistent-aerotail/x.db"],
    "gears spur": ["gears", "spur", "--teeth", "8", "--module", "0.5mm", "--bore", "round:20mm"],
    "gears build": ["gears", "build", "--g0", "1.96", "--slope", "0.306/rad", "--centre-distance", "3cm",
                    "--teeth", "2"],
    "gears choose": COMMANDS["gears choose"] + ["--face-widths", "0.5mm"],
    "gears search": COMMANDS["gears search"] + ["--storage", "sqlite:////nonexistent-aerotail/x.db"],
    "rank": ["rank", "{root}/cds-bad.csv", "--omega", "150rad/s"],
    "study run": ["study", "run", "{root}/bad.toml"],
    "cfd case": ["cfd", "case", "--stl", "{root}/plate/di.stl", "--frontal-area", "40cm2", "--ref-length", "2cm"],
    "cfd rotor-case": ["cfd", "rotor-case", "--stl", "{root}/plate/di.stl", "--omega", "100rad/s",
                       "--box-factor", "1.01"],
    "prints": ["prints", "{root}/plate"],
}


@pytest.fixture(scope="module")
def root(tmp_path_factory):
    """Inputs the commands read: a catalogue shape's and a T-frame DI's part sets and two CSVs."""
    folder = tmp_path_factory.mktemp("inputs")
    assert main(["di", "shape", "plate", "--perimeter", "8cm", "--no-preview", "--out", str(folder / "plate"),
                 "--json"]) == 0
    assert main(["di", "build", "--ribs", "3", "--rim", "1cm", "--film", "dome", "--no-preview", "--out",
                 str(folder / "di"), "--json"]) == 0
    (folder / "cds.csv").write_text("design,cd\na.1,1.4\na.2,1.2\n")
    (folder / "cds-bad.csv").write_text("design,cd\nd1,abc\n")
    (folder / "bad.toml").write_text("name = [unclosed\n")
    return folder


def _args(words, root, out):
    return [word.format(root=root) for word in words] + ["--out", str(out)]


def test_every_folder_writing_command_is_listed():
    assert set(COMMANDS) == set(FAILING)
    assert set(COMMANDS) - {"cfd rotor-case"} == set(FOLDER_KINDS)


@pytest.mark.parametrize("command", sorted(COMMANDS))
def test_another_commands_folder_is_refused_naming_it(capsys, tmp_path, root, command):
    # A study's record in every folder but the study's, which gets a ranking's.
    other = "rank" if command == "study run" else "study run"
    out = tmp_path / "held"
    out.mkdir()
    record, schema = ("ranking.json", "aerotail-rank/1") if other == "rank" else ("study.json", "aerotail-study/1")
    (out / record).write_text(json.dumps({"schema": schema}))
    line = run_error(capsys, _args(COMMANDS[command], root, out))
    what = FOLDER_KINDS[other].what
    assert f"--out: {out} holds a {what} ({record}), not a " in line, line
    assert "choose another folder or overwrite it (--overwrite)" in line, line
    assert sorted(p.name for p in out.iterdir()) == [record]


def test_di_build_refuses_a_di_shape_part_set_and_replaces_it_with_overwrite(capsys, tmp_path):
    out = tmp_path / "F"
    assert main(["di", "shape", "plate", "--perimeter", "8cm", "--no-preview", "--out", str(out), "--json"]) == 0
    capsys.readouterr()
    build = ["di", "build", "--ribs", "2", "--rim", "3cm", "--no-preview", "--out", str(out)]
    line = run_error(capsys, build)
    assert line == (f"aerotail: error: --out: {out} holds a catalogue shape part set of 'aerotail di shape' "
                    f"(design.json), not a T-frame DI part set; choose another folder or overwrite it "
                    f"(--overwrite)")
    assert json.loads((out / "design.json").read_text())["kind"] == "catalogue-shape"
    assert main(build + ["--overwrite", "--json"]) == 0
    record = json.loads((out / "design.json").read_text())
    assert record["kind"] == "t-frame-di"
    assert "tail.stl" in {p.name for p in out.iterdir()}
    # The same command again needs no --overwrite: its own earlier output is replaced.
    capsys.readouterr()
    assert main(build + ["--json"]) == 0


def test_a_design_record_without_its_kind_is_still_a_part_set_of_either(tmp_path):
    # Records are judged by their marks only where they hold the key.
    out = tmp_path / "old"
    out.mkdir()
    (out / "design.json").write_text(json.dumps({"schema": "aerotail-design/1"}))
    from drag_inducers.build import DI_SET_OUTPUT, SHAPE_SET_OUTPUT

    assert DI_SET_OUTPUT.held_by(out) is True and SHAPE_SET_OUTPUT.held_by(out) is True
    with claimed(out, DI_SET_OUTPUT):
        pass


@pytest.mark.parametrize("command", sorted(FAILING))
def test_a_failed_run_leaves_no_folder_behind(capsys, tmp_path, root, command):
    out = tmp_path / "new" / "deeper"
    status = main(_args(FAILING[command], root, out))
    err = capsys.readouterr().err
    assert status == 2, err
    assert len(err.splitlines()) == 1 and err.startswith("aerotail: error: "), err
    assert list(tmp_path.iterdir()) == []


def test_the_named_kinds_are_the_writers_own():
    from aerotail.cli.rank import RANK_OUTPUT
    from aerotail.study import STUDY_OUTPUT
    from cfd_cases.writer import CASE_FOLDER
    from design_search.di_search import SEARCH_OUTPUT
    from design_search.gear_search import GEAR_SEARCH_OUTPUT
    from drag_inducers.build import DI_SET_OUTPUT, SHAPE_SET_OUTPUT
    from gears.choose import CHOICE_OUTPUT
    from gears.pair import PAIR_OUTPUT
    from gears.spur import SPUR_OUTPUT
    from prints.folder import print_set_output

    writers = {"di build": DI_SET_OUTPUT, "di shape": SHAPE_SET_OUTPUT, "di search": SEARCH_OUTPUT,
               "gears build": PAIR_OUTPUT, "gears spur": SPUR_OUTPUT, "gears choose": CHOICE_OUTPUT,
               "gears search": GEAR_SEARCH_OUTPUT, "rank": RANK_OUTPUT, "study run": STUDY_OUTPUT,
               "cfd case": CASE_FOLDER, "prints": print_set_output()}
    assert set(writers) == set(FOLDER_KINDS)
    for command, kind in writers.items():
        named = FOLDER_KINDS[command]
        assert set(named.records) <= set(kind.records), command
        assert set(named.marks) == set(kind.marks), command
        # A record file two kinds share is told apart by a mark in both.
        for other, other_kind in writers.items():
            shared = set(kind.records) & set(other_kind.records)
            if other != command and shared:
                assert {m[0] for m in kind.marks} & shared and {m[0] for m in other_kind.marks} & shared, \
                    (command, other)
