"""``aerotail di search``: the model optimum against a brute-force grid, bad inputs, and a real CFD search
killed mid-trial and resumed.
"""

import csv
import json
import os
import signal
import subprocess
import sys
import time
from itertools import product

import numpy as np
import pytest
from optuna.trial import FixedTrial

from cfd_cases.rotor_results import rotor_result
from cfd_cases.runner import openfoam_available
from cli_helpers import ROOT, run, run_error
from design_search.confirm import confirm
from design_search.di_search import DISearch, evaluate, open_search
from design_search.di_space import DISpace
from geomtools.errors import InvalidDesign
from process_table import processes_in
from search_cases import TINY, tiny_settings

_available, _note = openfoam_available(1)
needs_openfoam = pytest.mark.skipif(not _available and not os.environ.get("CI"), reason=_note)

#: The grid's space: two films, three rib counts, both styles; the rim in
#: 21 steps.  The model's torque does not see the dome's depth, held at 1.
GRID_SPACE = dict(choices={"film": ("dome", "flat"), "arch": ("short", "long"), "style": (1, 2)},
                  ranges={"n_ribs": (2, 4), "rim_m": None, "dome_depth_ratio": (1.0, 1.0),
                          "arch_depth_ratio": (0.5, 1.5)})
RIM_STEPS = 21


def _model(search, params):
    try:
        return evaluate(search, None, FixedTrial(params)).values[0]
    except InvalidDesign:
        return None


def test_the_model_optimum_of_the_search_is_the_grids_within_its_resolution(tmp_path):
    search = DISearch(space=DISpace(**GRID_SPACE), fidelity="model", seed=7, start_from_a2=False)
    grid = {}
    for film, n_ribs, style, k in product(("dome", "flat"), (2, 3, 4), (1, 2), range(RIM_STEPS)):
        params = {"film": film, "n_ribs": n_ribs, "style": style, "rim_fraction": k / (RIM_STEPS - 1)}
        if film == "dome":
            params["dome_depth_ratio"] = 1.0
        value = _model(search, params)
        if value is not None:
            grid[(film, n_ribs, style, k)] = value
    best_key = max(grid, key=grid.get)
    film, n_ribs, style, k = best_key
    # The grid's resolution at its optimum: the most the torque moves over one rim step there.
    neighbours = [grid[(film, n_ribs, style, j)] for j in (k - 1, k + 1) if (film, n_ribs, style, j) in grid]
    resolution = max(abs(grid[best_key] - v) for v in neighbours)

    found = open_search(search, tmp_path)
    found.run(80, lambda trial: evaluate(search, tmp_path, trial))
    complete = [r for r in found.records() if r.status == "complete"]
    best = max(complete, key=lambda r: r.values[0])
    assert best.values[0] >= grid[best_key] - resolution, (best.params, best.values, best_key, grid[best_key])
    assert (best.params["film"], best.attrs["n_ribs"], best.params["style"]) == (film, n_ribs, style)
    assert abs(best.params["rim_fraction"] - k / (RIM_STEPS - 1)) <= 1.0 / (RIM_STEPS - 1)
    # No draw of the grid beats the search by more than the resolution, either.
    assert max(grid.values()) <= best.values[0] + resolution


@pytest.mark.parametrize("args, words", [
    (["--set", "n_ribs=5:3"], "--set n_ribs: n_ribs range is inverted: 5:3 (give low:high)"),
    (["--set", "film=cone"], "--set film: film may be semi-cylinder, dome, flat; got 'cone'"),
    (["--set", "film="], "--set film: film needs at least one of semi-cylinder, dome, flat"),
    (["--set", "dome_depth_ratio=0.1:1"], "dome_depth_ratio range 0.1:1 must lie within 0.25:3"),
    (["--set", "rim_m=2cm:zz"], "--set rim_m: rim_m takes numbers LOW:HIGH, got '2cm:zz'"),
    (["--max-width", "5mm"], "no design meets n_ribs 2:8"),
    (["--set", "n_ribs=3:4", "--set", "film=semi-cylinder"], "no design meets n_ribs 3:4, films semi-cylinder"),
    (["--set", "no_such=1"], "--set no_such"),
    (["--sampler", "gp", "--fidelity", "model"], "the GP sampler needs PyTorch"),
    (["--storage", "ftp://host/db"], "is not a database URL"),
])
def test_bad_search_inputs_are_refused_in_one_line(capsys, tmp_path, args, words):
    if "gp" in args and _torch():
        pytest.skip("PyTorch is installed here: the GP sampler runs")
    line = run_error(capsys, ["di", "search", "--out", str(tmp_path / "s"), *args])
    assert words in line, line


def _torch() -> bool:
    import importlib.util
    return importlib.util.find_spec("torch") is not None


def test_a_corrupt_storage_and_another_searchs_folder_are_refused(capsys, tmp_path):
    out = tmp_path / "s"
    out.mkdir()
    (out / "search.journal").write_text("{not a journal\n")
    assert "does not read back as a search" in run_error(capsys, ["di", "search", "--out", str(out),
                                                                   "--fidelity", "model"])
    other = tmp_path / "t"
    done = run("di", "search", "--out", str(other), "--fidelity", "model", "--trials", "2", "--seed", "1")
    assert done.returncode == 0, done.stderr
    line = run_error(capsys, ["di", "search", "--out", str(other), "--fidelity", "model", "--seed", "2"])
    assert "holds another search (seed: 1 there, 2 now)" in line


def test_a_model_search_writes_its_tables_and_starts_from_a2(tmp_path):
    out = tmp_path / "s"
    done = run("di", "search", "--out", str(out), "--fidelity", "model", "--trials", "6", "--seed", "3", "--json")
    assert done.returncode == 0, done.stderr
    summary = json.loads(done.stdout)
    assert summary["counted"] == 6 and sum(summary["trials"].values()) == 6
    rows = list(csv.DictReader((out / "trials.csv").open()))
    # A draw the design's checks refuse is a failed trial with the check's words.
    for row in rows:
        assert row["status"] == "complete" or row["reason"].startswith("InvalidDesign: "), row
    assert [int(r["trial"]) for r in rows] == list(range(6))
    assert rows[0]["reference"] == "a.2" and rows[0]["film"] == "semi-cylinder" and rows[0]["style"] == "2"
    assert float(rows[0]["rim_m"]) == pytest.approx(0.035)
    record = json.loads((out / "search.json").read_text())
    assert record["schema"] == "aerotail-search/1"
    assert record["best_torque_Nm"] == pytest.approx(max(float(r["torque_Nm"]) for r in rows
                                                         if r["status"] == "complete"), rel=1e-5)
    assert summary["a2_torque_Nm"] == pytest.approx(float(rows[0]["torque_Nm"]))
    assert (out / record["pictures"]["history"]).is_file()


def _search_command(out):
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT), env.get("PYTHONPATH", "")]).rstrip(os.pathsep)
    return [sys.executable, "-m", "aerotail.cli", "di", "search", "--out", str(out), "--trials", "3", "--jobs", "1",
            "--seed", "5", *TINY], env


@needs_openfoam
def test_a_cfd_search_killed_mid_trial_resumes_to_the_budget(tmp_path):
    out = tmp_path / "search"
    command, env = _search_command(out)
    log = (tmp_path / "first.log").open("w")
    first = subprocess.Popen(command, env=env, cwd=ROOT, stdout=log, stderr=subprocess.STDOUT)
    solver_log = out / "trials" / "0001" / "tail-case" / "log.simpleFoam"
    deadline = time.monotonic() + 240
    while not (solver_log.is_file() and "Time = 3" in solver_log.read_text(errors="replace")):
        assert first.poll() is None, (tmp_path / "first.log").read_text()
        assert time.monotonic() < deadline, "trial 1 never reached its solver"
        time.sleep(0.05)
    first.send_signal(signal.SIGKILL)
    first.wait(30)
    case = solver_log.parent
    deadline = time.monotonic() + 30
    while processes_in(case):  # the kernel ends the solver with its parent (PR_SET_PDEATHSIG)
        assert time.monotonic() < deadline, "the killed search left its solver running"
        time.sleep(0.1)

    again = subprocess.run([*command, "--json"], env=env, cwd=ROOT, capture_output=True, text=True, timeout=400)
    assert again.returncode == 0, again.stderr
    rows = list(csv.DictReader((out / "trials.csv").open()))
    by_trial = {int(r["trial"]): r for r in rows}
    assert by_trial[1]["status"] == "failed" and by_trial[1]["counted"] == "False"
    assert "stopped before the trial ended" in by_trial[1]["reason"]
    retried = [r for r in rows if r["retry_of"] == "1"]
    assert len(retried) == 1 and retried[0]["status"] == "complete"
    for key in ("film", "n_ribs", "rim_m", "style", "dome_depth_ratio", "arch_depth_ratio"):
        assert retried[0][key] == by_trial[1][key], key
    counted = [r for r in rows if r["counted"] == "True"]
    assert len(counted) == 3
    # A counted trial either ran its tail case or failed a design check, with its words.
    assert all(r["status"] == "complete" or r["reason"].startswith("InvalidDesign: ") for r in counted), counted
    torques = [float(r["torque_Nm"]) for r in counted if r["status"] == "complete"]
    assert all(np.isfinite(torques)) and min(torques) > 0
    summary = json.loads(again.stdout)
    assert summary["best_torque_Nm"] == pytest.approx(max(torques))
    best = out / "best"
    assert (best / "design.json").is_file() and (best / "rotor.stl").is_file()
    assert (best / "tail-case" / "case.json").is_file()
    assert not processes_in(out)

    # The confirmation of one complete trial against a.2 (trial 0), as the
    # command runs it for a best that is not a.2 itself.
    search = DISearch(settings=tiny_settings(), seed=5)
    found = open_search(search, out)
    records = {r.number: r for r in found.records()}
    other = next(r for r in records.values() if r.status == "complete" and r.number != 0)
    record = confirm(search, out, other, records[0], jobs=2)
    assert set(record["set_ups"]) == {"search", "finer", "other model"}
    finer, model = record["set_ups"]["finer"], record["set_ups"]["other model"]
    assert finer["mesh"]["base_cells_per_length"] == pytest.approx(1.8)
    assert model["mesh"]["turbulence_model"] == "realizableKE"
    for entry in (finer, model):
        for label in ("best", "a.2"):
            assert entry[label]["status"] in ("converged", "not_converged"), entry[label]
            assert entry[label]["torque_Nm"] > 0
        assert entry["gain_Nm"] == pytest.approx(entry["best"]["torque_Nm"] - entry["a.2"]["torque_Nm"])
        assert entry["beyond_bands"] == (entry["gain_Nm"] > entry["bands_Nm"])
    assert finer["best"]["cells"] > 1.5 * rotor_result(out / other.attrs["folder"] / "tail-case")["cells"]
    assert record["claimed"] == all(e["beyond_bands"] for e in record["set_ups"].values())


@pytest.mark.parametrize("preset_name", ["ci", "standard", "accurate"])
def test_the_coarse_screens_mesh_is_a_valid_coarser_mesh_of_every_preset(preset_name):
    from cfd_cases.spec import preset
    from design_search.di_search import coarse_mesh
    mesh = preset(preset_name)
    coarse = coarse_mesh(mesh)
    assert coarse.base_cells_per_length < mesh.base_cells_per_length
    assert coarse.surface_level == max(2, mesh.surface_level - 1) and coarse.max_iterations <= 150
    assert coarse.turbulence_model == mesh.turbulence_model and coarse.symmetry == mesh.symmetry


@needs_openfoam
def test_a_coarse_screen_runs_its_own_smaller_tail_case_before_the_trials(tmp_path):
    search = DISearch(settings=tiny_settings(), screen="coarse", seed=2)
    found = open_search(search, tmp_path)
    found.run(1, lambda trial: evaluate(search, tmp_path, trial))
    (row,) = found.records()
    assert row.status == "complete" and row.attrs["screen_torque_Nm"] > 0, row.attrs
    screen, full = (rotor_result(tmp_path / "trials" / "0000" / name) for name in ("screen-case", "tail-case"))
    assert screen["cells"] < full["cells"] and screen["torque_Nm"] == row.attrs["screen_torque_Nm"]
