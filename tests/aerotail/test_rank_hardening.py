"""Hostile input to ``aerotail rank``, its output folder, and its scale.

Every refusal must be exit status 2 with exactly one stderr line that names
the option, argument or file at fault and quotes the value, and must leave
``--out`` unwritten.  The CFD folders are real cases written by the case
writer and left unrun; their records are then broken by hand (no solver
output is made up).  One test runs 10,000 designs through the real command
in a fresh process; the timings are in benchmarks/bench_rank.py, not here.
"""

import json
import math
import os
import random
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from cli_helpers import run_error

from aerotail.cli import main
from drag_inducers.optimise import optimise_frames
from drag_inducers.ranking.agreement import LISTED_MAX
from drag_inducers.ranking.output import CSV_COLUMNS, PLOT_MAX_DESIGNS
from drag_inducers.rig import PUBLISHED_LIMITS, rig_designs


ROOT = Path(__file__).resolve().parents[2]
OK_CSV = "design,cd\na.1,1.4\na.2,1.5\nc.2,1.38\n"
POINT = ["--omega", "150rad/s"]


def write(path: Path, text: str | bytes) -> Path:
    if isinstance(text, bytes):
        path.write_bytes(text)
    else:
        path.write_text(text)
    return path


def refused(capsys, tmp_path, args, *fragments) -> str:
    """``aerotail rank ARGS --out tmp/out`` must refuse in one line holding every fragment."""
    out = tmp_path / "out"
    line = run_error(capsys, ["rank", *map(str, args), "--out", str(out)])
    assert "Traceback" not in line
    for fragment in fragments:
        assert fragment in line, line
    assert not out.exists(), "nothing is written for bad input"
    return line


def ranked(capsys, args) -> dict:
    """``aerotail rank ARGS --json``: status 0, one JSON object."""
    status = main(["rank", *map(str, args), "--json"])
    captured = capsys.readouterr()
    assert status == 0, captured.err
    assert captured.err == ""
    return json.loads(captured.out)


def design_rows(count: int, seed: int = 1) -> list[str]:
    """CSV rows of ``count`` designs of 2 to 5 ribs, off the axis at L = 8 cm."""
    rng = random.Random(seed)
    rows = []
    for i in range(count):
        ribs = rng.choice([2, 3, 4, 5])
        rim = rng.uniform(0.002, 0.034) if ribs == 2 else rng.uniform(0.002, 0.005)
        rows.append(f"d{i:05d},{rng.uniform(1.0, 2.0)!r},{ribs},{rim!r},0.12,{rng.choice([1, 2])}")
    return rows


def write_designs(path: Path, count: int, seed: int = 1) -> Path:
    return write(path, "design,cd,ribs,rim_m,frame_length_m,style\n" + "\n".join(design_rows(count, seed)) + "\n")


# --------------------------------------------------------------------------- CFD results folders


@pytest.fixture(scope="module")
def written_case(tmp_path_factory):
    """One real, unrun case of d.2 (status pending)."""
    from cfd_cases.spec import CfdCaseSpec, preset
    from cfd_cases.writer import write_case
    from drag_inducers.build import build_di_set

    designs = {item.name: item.design for item in rig_designs(optimise_frames(PUBLISHED_LIMITS))}
    built = build_di_set(designs["d.2"])
    spec = CfdCaseSpec("d.2", built.record["frontal_area_m2"], built.record["reference_length_m"],
                       mesh=preset("ci"), design=built.record)
    return write_case(spec, built.parts["di"], tmp_path_factory.mktemp("case") / "d.2")


def edit_record(key_path, value):
    """A change to case.json: set (or, for ``...``, delete) the value at ``key_path``."""
    def change(case: Path):
        record = json.loads((case / "case.json").read_text())
        *parents, last = key_path
        target = record
        for key in parents:
            target = target[key]
        if value is ...:
            del target[last]
        else:
            target[last] = value
        (case / "case.json").write_text(json.dumps(record))
    return change


def put(name, content):
    """A change to a case: write ``content`` (text, bytes or a folder) as ``name``."""
    def change(case: Path):
        path = case / name
        if content is None:
            path.unlink(missing_ok=True)
            path.mkdir()
        elif isinstance(content, bytes):
            path.write_bytes(content)
        else:
            path.write_text(content)
    return change


BINARY = bytes(range(128, 256)) * 4

CORRUPT_CASES = {
    "status empty": (put("status.json", ""), ["status.json", "empty"]),
    "status truncated": (put("status.json", '{"state": "conv'), ["status.json:1", "not valid JSON"]),
    "status a list": (put("status.json", "[1, 2]"), ["status.json", "a list, not a JSON object"]),
    "status without state": (put("status.json", "{}"), ["status.json", "no state"]),
    "status state a number": (put("status.json", '{"state": 3}'), ["status.json", "state is 3"]),
    "status unknown state": (put("status.json", '{"state": "done"}'), ["status.json", 'state is "done"']),
    "status log a number": (put("status.json", '{"state": "failed", "log": 5}'), ["status.json", "log is 5"]),
    "status iterations text": (put("status.json", '{"state": "running", "iterations": "many"}'),
                               ["status.json", 'iterations is "many"']),
    "status a folder": (put("status.json", None), ["status.json", "not a regular file"]),
    "status binary": (put("status.json", BINARY), ["status.json", "not text"]),
    "converged without force files": (put("status.json", '{"state": "converged"}'),
                                      ["d.2: its results cannot be read", "postProcessing"]),
    "case empty": (put("case.json", ""), ["case.json", "empty"]),
    "case truncated": (put("case.json", '{"kind": "aerotail-cfd-case", "inputs": {"name": '),
                       ["case.json:1", "not valid JSON"]),
    "case a list": (put("case.json", "[]"), ["case.json", "a list, not a JSON object"]),
    "case an object without keys": (put("case.json", "{}"), ["case.json", "no inputs"]),
    "case nested too deep": (put("case.json", "[" * 100_000), ["case.json", "nested too deeply"]),
    "case binary": (put("case.json", BINARY), ["case.json", "not text"]),
    "name a number": (edit_record(("inputs", "name"), 5), ["case.json", "inputs.name is 5"]),
    "area missing": (edit_record(("inputs", "frontal_area_m2"), ...), ["case.json", "no inputs.frontal_area_m2"]),
    "area text": (edit_record(("inputs", "frontal_area_m2"), "big"), ["case.json", 'frontal_area_m2 is "big"']),
    "area not the frame's": (edit_record(("inputs", "frontal_area_m2"), 1e-3), ["d.2", "10 cm^2", "14.88 cm^2"]),
    "window zero": (edit_record(("inputs", "mesh", "cd_window"), 0), ["case.json", "cd_window is 0"]),
    "flow direction short": (edit_record(("flow_direction",), [0, 0]), ["case.json", "flow_direction is [0, 0]"]),
    "ribs text": (edit_record(("design", "inputs", "frame", "n_ribs"), "four"), ["case d.2", "'four'"]),
    "frame missing": (edit_record(("design", "inputs", "frame"), ...), ["case d.2", "lacks 'frame'"]),
    "style a list": (edit_record(("design", "inputs", "style"), [1]), ["case d.2", "got [1]"]),
    "design record a string": (edit_record(("design",), "x"), ["case d.2 has no design record"]),
}


@pytest.mark.parametrize("name", list(CORRUPT_CASES))
def test_a_corrupt_case_record_is_one_line_naming_the_file(written_case, tmp_path, capsys, name):
    change, fragments = CORRUPT_CASES[name]
    folder = tmp_path / "results"
    shutil.copytree(written_case, folder / "d.2")
    change(folder / "d.2")
    line = refused(capsys, tmp_path, [folder, *POINT], "RESULTS:", str(folder / "d.2"), *fragments)
    assert len(line) < 600, line


def test_a_sound_case_and_a_failed_one_are_read(written_case, tmp_path, capsys):
    folder = tmp_path / "results"
    shutil.copytree(written_case, folder / "d.2")
    record = ranked(capsys, [folder, *POINT, "--out", tmp_path / "a", "--no-plot"])
    assert record["ranking"]["not_ranked"] == ["d.2"]
    write(folder / "d.2" / "status.json", '{"state": "failed", "reason": "diverged", "log": "log.simpleFoam"}')
    record = ranked(capsys, [folder, *POINT, "--out", tmp_path / "b", "--no-plot"])
    row = record["ranking"]["rows"][0]
    assert row["status"] == "failed" and row["reason"] == "diverged" and row["rank"] is None


def test_folders_without_cases_or_with_a_name_twice_are_refused(written_case, tmp_path, capsys):
    (tmp_path / "none" / "sub").mkdir(parents=True)
    refused(capsys, tmp_path, [tmp_path / "none", *POINT], "RESULTS:", "no CFD case here")
    twice = tmp_path / "twice"
    shutil.copytree(written_case, twice / "d.2")
    shutil.copytree(written_case, twice / "other")
    refused(capsys, tmp_path, [twice, *POINT], "RESULTS:", "case name d.2 is also the name of")


# --------------------------------------------------------------------------- results CSV files


BROKEN_CSVS = {
    "empty": ("", ["empty: expected a header with the columns design, cd"]),
    "blank lines": ("\n\n\n", ["empty"]),
    "only a comment": ("# nothing\n", ["empty"]),
    "no header": ("a.1,1.4\na.2,1.5\n", [":1:", "lacks the required column(s) design, cd"]),
    "no design column": ("cd\n1.4\n", [":1:", "lacks the required column(s) design"]),
    "no cd column": ("design\na.1\n", [":1:", "lacks the required column(s) cd"]),
    "header only": ("design,cd\n", ["no design rows"]),
    "non-numeric cd": ("design,cd\na.1,fast\n", [":2:", "cd 'fast'"]),
    "cd of another kind": ("design,cd\na.1,1.4mNm\n", [":2:", "'1.4mNm' is a torque"]),
    "duplicate design": ("design,cd\na.1,1.4\na.1,1.5\n", [":3:", "a.1 appears twice (first at line 2)"]),
    "empty design name": ("design,cd\n,1.4\n", [":2:", "empty design name"]),
    "short row": ("design,cd\na.1\n", [":2:", "1 cells", "2 columns"]),
    "binary": (bytes(range(128, 256)) * 20, ["not a text file", "not UTF-8"]),
    "NUL byte": ("design,cd\na.1,1.4\0\n", ["not a text file", "NUL"]),
    "UTF-16": ("design,cd\na.1,1.4\n".encode("utf-16"), ["not a text file"]),
    "huge cell": ("design,cd\na.1," + "1" * 200_000 + "\n", [":2:", "not readable as CSV"]),
    "unknown frame column": ("design,cd,rim_cm\na.1,1.4,3\n", [":1:", "unknown column(s) 'rim_cm'"]),
    "ribs not whole": ("design,cd,ribs,rim_m,frame_length_m,style\nzz,1.2,2.5,0.03,0.12,2\n", [":2:", "'2.5'"]),
    "unknown style": ("design,cd,ribs,rim_m,frame_length_m,style\nzz,1.2,2,0.035,0.12,9\n", [":2:", "'9'"]),
}


@pytest.mark.parametrize("name", list(BROKEN_CSVS))
def test_a_broken_results_csv_is_one_line_naming_the_file(tmp_path, capsys, name):
    text, fragments = BROKEN_CSVS[name]
    path = write(tmp_path / "results.csv", text)
    refused(capsys, tmp_path, [path, *POINT], f"RESULTS: {path}", *fragments)


@pytest.mark.parametrize("value", ["", " ", "missing.csv", "/dev/null", "a-folder"])
def test_results_that_are_no_file_or_folder_of_cases(tmp_path, capsys, monkeypatch, value):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "a-folder").mkdir()
    line = refused(capsys, tmp_path, [value, *POINT], "RESULTS")
    assert f"'{value}'" in line or f"{value}:" in line, line


# --------------------------------------------------------------------------- drag coefficients


@pytest.mark.parametrize("cd, reason", [
    ("1e300", "is above 10, beyond any drag coefficient"),
    ("10.0001", "is above 10"),
    ("0", "must be positive"),
    ("-1.4", "must be positive"),
    ("1e-400", "must be positive"),
    ("nan", "not a finite number"),
    ("inf", "not a finite number"),
    ("-inf", "not a finite number"),
])
def test_a_cd_outside_any_physical_sense_is_refused_naming_design_and_value(tmp_path, capsys, cd, reason):
    path = write(tmp_path / "results.csv", f"design,cd\na.2,1.5\na.1,{cd}\n")
    refused(capsys, tmp_path, [path, *POINT], f"{path}:3", f"'{cd}'", reason)


def test_a_cd_of_ten_is_the_largest_ranked(tmp_path, capsys):
    path = write(tmp_path / "results.csv", "design,cd\na.1,10\na.2,1.5\n")
    record = ranked(capsys, [path, *POINT, "--out", tmp_path / "o", "--no-plot"])
    assert [r["design"] for r in record["ranking"]["rows"]] == ["a.1", "a.2"]


# --------------------------------------------------------------------------- measured torques


def test_a_measurement_of_an_unknown_design_is_refused_naming_it(tmp_path, capsys):
    results = write(tmp_path / "results.csv", OK_CSV)
    measured = write(tmp_path / "m.csv", "design,torque_Nm\na.1,24.98mNm\na.3,20mNm\nzz,1mNm\n")
    refused(capsys, tmp_path, [results, *POINT, "--measured", measured],
            f"--measured: {measured}:3:", "design 'a.3' is not among the 3 designs being ranked",
            "'a.1', 'a.2', 'c.2'")


def test_a_measurement_of_an_unranked_design_is_kept(tmp_path, capsys):
    results = write(tmp_path / "results.csv", OK_CSV + "e.1,\n")
    measured = write(tmp_path / "m.csv", "design,torque_Nm\na.1,24.98mNm\na.2,29.82mNm\ne.1,11.72mNm\n")
    record = ranked(capsys, [results, *POINT, "--measured", measured, "--out", tmp_path / "o", "--no-plot"])
    rows = {r["design"]: r for r in record["ranking"]["rows"]}
    assert rows["e.1"]["rank"] is None and rows["e.1"]["measured_torque_Nm"] == pytest.approx(0.01172)
    assert record["ranking"]["agreement"]["designs"] == ["a.2", "a.1"]


BROKEN_MEASURED = {
    "empty": ("", ["empty: expected a header with the columns design, torque_Nm"]),
    "no torque column": ("design\na.1\n", [":1:", "lacks the required column(s) torque_Nm"]),
    "header only": ("design,torque_Nm\n", ["no design rows"]),
    "non-numeric": ("design,torque_Nm\na.1,abc\n", [":2:", "torque_Nm 'abc'"]),
    "nan": ("design,torque_Nm\na.1,nan\n", [":2:", "'nan' is not a finite number"]),
    "inf": ("design,torque_Nm\na.1,inf\n", [":2:", "'inf' is not a finite number"]),
    "zero": ("design,torque_Nm\na.1,0\n", [":2:", "torque_Nm '0' must be positive"]),
    "negative": ("design,torque_Nm\na.1,-1mNm\n", [":2:", "torque_Nm '-1mNm' must be positive"]),
    "underflow": ("design,torque_Nm\na.1,1e-400\n", [":2:", "must be positive"]),
    "empty cell": ("design,torque_Nm\na.1,\n", [":2:", "empty torque_Nm"]),
    "a mass": ("design,torque_Nm\na.1,5kg\n", [":2:", "'5kg' is a mass"]),
    "twice": ("design,torque_Nm\na.1,0.02\na.1,0.03\n", [":3:", "a.1 appears twice"]),
    "unknown column": ("design,torque_Nm,note\na.1,0.02,x\n", [":1:", "unknown column(s) 'note'"]),
    "binary": (bytes(range(128, 256)) * 4, ["not a text file"]),
}


@pytest.mark.parametrize("name", list(BROKEN_MEASURED))
def test_a_broken_measured_file_is_one_line_naming_it(tmp_path, capsys, name):
    text, fragments = BROKEN_MEASURED[name]
    results = write(tmp_path / "results.csv", OK_CSV)
    measured = write(tmp_path / "m.csv", text)
    refused(capsys, tmp_path, [results, *POINT, "--measured", measured], f"--measured: {measured}", *fragments)


@pytest.mark.parametrize("torque, fragment", [("1e300", "1e+300 N m"), ("24.98", "24.98 N m")])
def test_a_measured_torque_beyond_any_drag_is_refused(tmp_path, capsys, torque, fragment):
    results = write(tmp_path / "results.csv", OK_CSV)
    measured = write(tmp_path / "m.csv", f"design,torque_Nm\na.1,{torque}\n")
    refused(capsys, tmp_path, [results, *POINT, "--measured", measured], f"--measured '{measured}'",
            "design a.1", fragment, "effective C_d", "above 10", "mN m")


def test_rig_torques_at_another_operating_point_are_refused(tmp_path, capsys):
    results = write(tmp_path / "results.csv", OK_CSV)
    refused(capsys, tmp_path, [results, "--omega", "15rad/s", "--measured-rig"], "--measured-rig",
            "effective C_d", "the rig ran at omega = 150 rad/s, L = 5 cm")


@pytest.mark.parametrize("value, fragments", [
    ("", ["--measured ''", "empty"]),
    ("missing.csv", ["--measured 'missing.csv'", "no such file"]),
    ("a-folder", ["--measured", "a-folder", "is a directory"]),
    ("/dev/null", ["--measured: /dev/null", "not a regular file"]),
])
def test_a_measured_path_that_is_no_file(tmp_path, capsys, monkeypatch, value, fragments):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "a-folder").mkdir()
    results = write(tmp_path / "results.csv", OK_CSV)
    refused(capsys, tmp_path, [results, *POINT, "--measured", value], *fragments)


# --------------------------------------------------------------------------- hostile option values


@pytest.mark.parametrize("option, value", [
    ("--omega", "nan"), ("--omega", "inf"), ("--omega", "0"), ("--omega", "-150"), ("--omega", "1e300"),
    ("--omega", ""), ("--omega", "150m"),
    ("--tail-radius", "nan"), ("--tail-radius", "0"), ("--tail-radius", "-1cm"), ("--tail-radius", "1e300m"),
    ("--tail-radius", ""), ("--tail-radius", "1cm"),
    ("--count", "0"), ("--count", "17"), ("--count", "-1"), ("--count", "abc"), ("--count", ""),
    ("--rho", "0"), ("--rho", "nan"), ("--rho", "1e300"),
    ("--pendulum-moment", "0"), ("--pendulum-moment", "-1"), ("--pendulum-moment", "inf"),
    ("--metric", ""), ("--metric", "tau_best"), ("--metric", "TAU_AMV"),
    ("--plot-top", "0"), ("--plot-top", "201"), ("--plot-top", "x"),
])
def test_a_hostile_option_value_is_one_line_naming_the_option(tmp_path, capsys, option, value):
    results = write(tmp_path / "results.csv", OK_CSV)
    args = [results, *POINT] if option != "--omega" else [results]
    refused(capsys, tmp_path, [*args, option, value], option)


def test_huge_values_the_options_let_through_still_give_finite_records(tmp_path, capsys):
    results = write(tmp_path / "results.csv", OK_CSV)
    record = ranked(capsys, [results, "--omega", "1e4rad/s", "--tail-radius", "10m", "--rho", "1000kg/m3",
                             "--count", "16", "--pendulum-moment", "1e-9Nm", "--out", tmp_path / "o", "--no-plot"])
    for row in record["ranking"]["rows"]:
        assert math.isfinite(row["tau_amv_Nm"]) and row["max_balance_angle_deg"] == 90.0


# --------------------------------------------------------------------------- the output folder


def test_an_empty_out_is_refused_and_nothing_is_written_here(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    results = write(tmp_path / "results.csv", OK_CSV)
    for value in ("", "  "):
        line = run_error(capsys, ["rank", str(results), *POINT, "--out", value])
        assert "--out" in line and "empty" in line
    assert os.listdir(tmp_path) == ["results.csv"]


def test_an_out_that_is_a_file_or_under_one_is_refused_and_left_alone(tmp_path, capsys):
    results = write(tmp_path / "results.csv", OK_CSV)
    afile = write(tmp_path / "afile.txt", "mine\n")
    for out in (afile, afile / "sub"):
        line = run_error(capsys, ["rank", str(results), *POINT, "--out", str(out)])
        assert "--out" in line and "afile.txt" in line, line
    assert afile.read_text() == "mine\n"


def test_a_folder_of_user_files_is_refused_and_untouched(tmp_path, capsys):
    results = write(tmp_path / "results.csv", OK_CSV)
    user = tmp_path / "user"
    user.mkdir()
    write(user / "notes.txt", "mine\n")
    write(user / "ranking.png", b"my own picture")  # a name rank writes, but no ranking beside it
    line = run_error(capsys, ["rank", str(results), *POINT, "--out", str(user)])
    assert "--out" in line and "notes.txt" in line and "not a ranking folder's" in line, line
    assert sorted(os.listdir(user)) == ["notes.txt", "ranking.png"]
    assert (user / "ranking.png").read_bytes() == b"my own picture"


@pytest.mark.parametrize("out, fragment", [
    ("/proc/aerotail-x", "cannot use /proc/aerotail-x as the output folder"),
    ("x" * 256, "name too long"),
    ("deep/" + "y" * 300 + "/z", "name too long"),
])
def test_an_out_that_cannot_be_made_is_one_line(tmp_path, capsys, monkeypatch, out, fragment):
    monkeypatch.chdir(tmp_path)
    results = write(tmp_path / "results.csv", OK_CSV)
    line = run_error(capsys, ["rank", str(results), *POINT, "--out", out])
    assert "--out" in line and fragment in line.lower(), line


def test_a_ranking_folder_is_reused_and_no_plot_removes_the_old_chart(tmp_path, capsys):
    results = write(tmp_path / "results.csv", OK_CSV)
    out = tmp_path / "ranked"
    first = ranked(capsys, [results, *POINT, "--out", out])
    assert sorted(os.listdir(out)) == ["ranking.csv", "ranking.json", "ranking.png"]
    assert first["files"]["plot"] == str(out / "ranking.png")
    assert first["ranking"]["plot"] == {"file": "ranking.png", "designs_shown": 3, "designs_ranked": 3,
                                        "max_designs": PLOT_MAX_DESIGNS, "capped": False}
    write(out / "notes.txt", "a note beside a ranking stays\n")
    second = ranked(capsys, [results, *POINT, "--out", out, "--no-plot"])
    assert sorted(os.listdir(out)) == ["notes.txt", "ranking.csv", "ranking.json"]
    assert "plot" not in second["files"] and second["ranking"]["plot"] is None
    assert json.loads((out / "ranking.json").read_text()) == second["ranking"]


# --------------------------------------------------------------------------- scale


def test_the_chart_is_capped_and_says_so(tmp_path, capsys):
    results = write_designs(tmp_path / "results.csv", 60)
    record = ranked(capsys, [results, *POINT, "--tail-radius", "8cm", "--out", tmp_path / "o", "--plot-top", "7"])
    assert record["ranking"]["plot"] == {"file": "ranking.png", "designs_shown": 7, "designs_ranked": 60,
                                         "max_designs": 7, "capped": True}
    assert (tmp_path / "o" / "ranking.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_the_table_shows_the_first_rows_and_counts_the_rest(tmp_path, capsys):
    results = write(tmp_path / "results.csv", "design,cd,ribs,rim_m,frame_length_m,style\n"
                    + "\n".join(design_rows(100)) + "\n" + "\n".join(f"u{i:03d},,2,0.02,0.12,1" for i in range(15))
                    + "\n")
    status = main(["rank", str(results), *POINT, "--tail-radius", "8cm", "--out", str(tmp_path / "o"), "--no-plot"])
    out = capsys.readouterr().out
    assert status == 0
    assert "the first 40 of 115 designs (all in ranking.csv)" in " ".join(out.split())
    assert out.count("not ranked: u") == 10 and "... and 5 more designs not ranked" in out
    assert len((tmp_path / "o" / "ranking.csv").read_text().splitlines()) == 116


def test_ten_thousand_designs_through_the_real_command(tmp_path):
    # Every C_d with a 5 % uncertainty: the separation of 10,000 designs too.
    rows = [f"{row},{0.05 * float(row.split(',')[1])!r}" for row in design_rows(10_000)]
    results = write(tmp_path / "results.csv", "design,cd,ribs,rim_m,frame_length_m,style,cd_uncertainty\n"
                    + "\n".join(rows) + "\n")
    rng = random.Random(2)
    write(tmp_path / "m.csv", "design,torque_Nm\n" + "".join(f"d{i:05d},{rng.uniform(0.005, 0.03)!r}\n"
                                                            for i in range(10_000)))
    done = subprocess.run([sys.executable, "-m", "aerotail.cli", "rank", str(results), "--omega", "150rad/s",
                           "--tail-radius", "8cm", "--measured", str(tmp_path / "m.csv"), "--out",
                           str(tmp_path / "o")], cwd=ROOT, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert done.stderr == ""
    assert "the chart shows the top 20 of 10,000 ranked designs" in done.stdout
    lines = (tmp_path / "o" / "ranking.csv").read_text().splitlines()
    assert len(lines) == 10_001 and lines[1].split(",")[CSV_COLUMNS.index("rank")] == "1"
    record = json.loads((tmp_path / "o" / "ranking.json").read_text())
    separation = record["separation"]
    assert separation["designs_with_uncertainty"] == 10_000 and separation["pairs"] == 10_000 * 9_999 // 2
    counts = [row["not_separated_count"] for row in record["rows"]]
    assert sum(counts) == 2 * separation["not_separated_pairs"]
    assert all(len(row["not_separated_from"]) == min(row["not_separated_count"], LISTED_MAX)
               for row in record["rows"])
    assert record["plot"]["designs_shown"] == PLOT_MAX_DESIGNS and record["plot"]["designs_ranked"] == 10_000
    agreement = record["agreement"]
    assert agreement["n_pairs"] == 10_000 * 9_999 // 2
    assert len(agreement["discordant_pairs"]) == LISTED_MAX
    # Random measurements: about half the pairs are ordered the other way.
    assert 0.4 < agreement["n_discordant_pairs"] / agreement["n_pairs"] < 0.6
    assert abs(agreement["spearman_rho"]) < 0.1


