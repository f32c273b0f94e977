"""``aerotail gears search``: refused input, and a small search end to end, resumed, and its best pair simulated.

The small search holds every variable but the margin fixed (the published
envelope otherwise), so each of its trials is one real pair: built,
mesh-checked, rated and simulated.
"""

import contextlib
import csv
import io
import json

import pytest

from aerotail.cli import main
from cli_helpers import run_error
from design_search.gear_outputs import RESULT_COLUMNS
from design_search.gear_space import VARIABLES

PUBLISHED = ["gears", "search", "--body-mass", "100g", "--jump-height", "1m", "--stroke", "0.2m",
             "--actuator", "ideal", "--actuator-mass", "10g", "--material", "pla", "--max-centre-distance", "3cm",
             "--thickness-max", "8mm", "--min-safety", "2"]
SMALL = PUBLISHED + ["--margins", "1.2:1.6", "--turns", "360", "--centre-distances", "30", "--teeth", "16",
                     "--pressure-angles", "20", "--addenda", "1", "--hub-walls", "2", "--jobs", "1", "--seed", "1"]


@pytest.mark.parametrize("extra, fragments", [
    (["--margins", "1.5:0.5"], ["--margins '1.5:0.5'", "inverted"]),
    (["--teeth", "40:12"], ["--teeth", "inverted"]),
    (["--teeth", "12:x"], ["--teeth", "'x' is not a whole number"]),
    (["--teeth", "4:12"], ["--teeth", "must lie within 6:100"]),
    (["--turns", "90:400"], ["--turns", "must lie within"]),
    (["--margins", "0.001:1"], ["--margins", "must lie within"]),
    (["--centre-distances", "10:50"], ["--centre-distances", "must lie within"]),
    (["--max-centre-distance", "8mm"], ["--max-centre-distance", "no pair fits"]),
    (["--thickness-max", "0.5mm"], ["--thickness-max", "under a third"]),
    (["--pressure-angles", "14.5,60"], ["--pressure-angles", "outside"]),
    (["--motor-damping", "2N*s/m"], ["--motor-damping", "linear only"]),
    (["--actuator", "linear"], ["--motor-damping", "required"]),
    (["--resolution", "samples=x"], ["--resolution", "NAME=WHOLE_NUMBER"]),
    (["--resolution", "samples=100000"], ["--resolution", "samples must be a whole number from 8 to 2000"]),
    (["--material", "unobtainium"], ["--material"]),
])
def test_bad_input_is_refused_in_one_line(capsys, tmp_path, extra, fragments):
    out = tmp_path / "out"
    line = run_error(capsys, PUBLISHED + extra + ["--out", str(out)])
    for fragment in fragments:
        assert fragment in line, line
    assert not out.exists() or not any(out.iterdir())


def _run(args):
    stdout, stderr = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(stdout), contextlib.redirect_stderr(stderr):
        status = main(args)
    return status, stdout.getvalue(), stderr.getvalue()


@pytest.fixture(scope="module")
def small(tmp_path_factory):
    out = tmp_path_factory.mktemp("gsearch") / "search"
    first = _run(SMALL + ["--trials", "2", "--out", str(out), "--json"])
    # Resumed with two worker processes sharing the folder: one trial more, not two.
    resumed = _run(SMALL + ["--trials", "3", "--jobs", "2", "--out", str(out), "--json"])
    return out, first, resumed


def test_a_small_search_end_to_end(small):
    out, (status, stdout, stderr), _ = small
    assert status == 0, stderr
    assert stderr == ""
    printed = json.loads(stdout)
    assert printed["counted"] == 2 and printed["best_folder"] == "best"
    assert {"candidates.csv", "search.json", "search.journal", "best"} <= {p.name for p in out.iterdir()}
    assert {"driving.stl", "driven.stl", "mesh_check.json", "pitch_curves.csv"} <= \
        {p.name for p in (out / "best").iterdir()}


def test_the_resumed_search_adds_one_trial_and_keeps_every_row(small):
    out, _, (status, stdout, stderr) = small
    assert status == 0, stderr
    printed = json.loads(stdout)
    assert printed["counted"] == 3
    rows = list(csv.DictReader((out / "candidates.csv").open()))
    assert [r["trial"] for r in rows] == ["0", "1", "2"]
    assert list(rows[0]) == ["trial", *VARIABLES, *RESULT_COLUMNS]
    for row in rows:
        # Every variable is in the row, the fixed ones too.
        assert float(row["turn_rad"]) == pytest.approx(2 * 3.141592653589793)
        assert float(row["centre_distance_m"]) == pytest.approx(0.03)
        assert row["teeth"] == "16" and float(row["pressure_angle_deg"]) == 20.0
        assert 1.2 <= float(row["margin_rad"]) <= 1.6
        assert row["verdict"] in ("feasible", "weak teeth", "does not mesh", "cannot be built"), row
        assert float(row["seconds"]) > 0
        if row["verdict"] in ("feasible", "weak teeth"):
            assert 0.0 < float(row["jump_as_cut_m"]) <= float(row["jump_designed_m"]) * 1.01
            assert row["range_end_cause"] and float(row["range_end_deg"]) >= float(row["working_to_deg"])
            assert float(row["face_width_m"]) <= 8e-3 + 1e-12
            if row["verdict"] == "feasible":
                assert float(row["min_safety_factor"]) >= 2.0 - 1e-9


def test_the_best_pair_is_the_one_gears_simulate_and_strength_read(small, capsys):
    out, _, (_, stdout, _) = small
    printed = json.loads(stdout)
    capsys.readouterr()
    status = main(["gears", "simulate", "--pair", str(out / "best"), "--body-mass", "100g", "--jump-height", "1m",
                   "--stroke", "0.2m", "--actuator-mass", "10g", "--json"])
    assert status == 0
    simulated = json.loads(capsys.readouterr().out)
    assert simulated["as_cut"]["jump_height_m"] == pytest.approx(printed["jump_as_cut_m"], rel=1e-9)
    assert simulated["ideal"]["jump_height_m"] == pytest.approx(printed["jump_designed_m"], rel=1e-9)
    status = main(["gears", "strength", str(out / "best"), "--spring-from-design", "--body-mass", "100g",
                   "--jump-height", "1m", "--stroke", "0.2m", "--material", "pla", "--json"])
    assert status == 0
    rated = json.loads(capsys.readouterr().out)
    assert rated["min_safety_factor"] == pytest.approx(printed["min_safety_factor"], rel=1e-6)
    check = json.loads((out / "best" / "mesh_check.json").read_text())
    assert check["design"]["thickness_m"] == pytest.approx(printed["face_width_m"])
    assert check["design"]["g0"] == pytest.approx(printed["g0"])


def test_another_search_in_the_folder_is_refused(small, capsys):
    out, _, _ = small
    line = run_error(capsys, SMALL + ["--teeth", "18", "--trials", "1", "--out", str(out)])
    assert "--out" in line and "holds another search" in line


def test_no_feasible_pair_exits_3_with_the_table_written(capsys, tmp_path):
    out = tmp_path / "search"
    args = list(SMALL)
    args[args.index("--min-safety") + 1] = "100"  # no tooth of an 8 mm face reaches it
    with pytest.raises(SystemExit) as info:
        main(args + ["--margins", "1.4", "--trials", "1", "--out", str(out), "--json"])
    captured = capsys.readouterr()
    assert info.value.code == 3
    printed = json.loads(captured.out)
    assert printed["best_trial"] is None and printed["best_folder"] is None
    lines = captured.err.splitlines()
    assert len(lines) == 1 and lines[0].startswith("aerotail: error: no trial gave a feasible pair")
    rows = list(csv.DictReader((out / "candidates.csv").open()))
    assert len(rows) == 1 and rows[0]["verdict"] == "weak teeth"
    assert float(rows[0]["face_width_m"]) == pytest.approx(8e-3)  # the largest, still too weak
    assert float(rows[0]["min_safety_factor"]) < 100
    assert not (out / "best").exists()


def test_a_search_interrupted_mid_trial_resumes_without_losing_or_doubling_a_trial(tmp_path):
    import os
    import signal
    import subprocess
    import sys
    import time

    from cli_helpers import ROOT

    out = tmp_path / "search"
    args = [sys.executable, "-m", "aerotail.cli", *SMALL, "--jobs", "2", "--out", str(out), "--json"]
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    child = subprocess.Popen([*args, "--trials", "20"], cwd=ROOT, env=env, stdout=subprocess.DEVNULL,
                             stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 120
        # Wait for the first finished trial, then interrupt the command while its workers build pairs.
        while time.monotonic() < deadline:
            table = out / "candidates.csv"
            if table.is_file() and len(table.read_text().splitlines()) >= 2:
                break
            time.sleep(0.2)
        else:
            pytest.fail("no trial finished within 120 s")
        child.send_signal(signal.SIGINT)
        _, err = child.communicate(timeout=60)
    finally:
        if child.poll() is None:
            child.kill()
            child.wait(10)
    assert child.returncode != 0
    assert err.strip().splitlines()[-1].startswith("aerotail: error: interrupted"), err
    first = list(csv.DictReader((out / "candidates.csv").open()))
    done = sum(1 for r in first if r["counted"] == "True")
    resumed = subprocess.run([*args, "--trials", str(done + 1)], cwd=ROOT, env=env, capture_output=True,
                             text=True, timeout=300)
    assert resumed.returncode == 0, resumed.stderr
    rows = list(csv.DictReader((out / "candidates.csv").open()))
    assert sum(1 for r in rows if r["counted"] == "True") == done + 1
    interrupted = [r for r in rows if "stopped before the trial ended" in r["reason"]]
    retried = {r["retry_of"] for r in rows if r["retry_of"]}
    assert {r["trial"] for r in interrupted} <= retried or not interrupted
