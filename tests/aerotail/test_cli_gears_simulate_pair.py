"""``aerotail gears simulate --pair``: the stroke of a built pair, as designed and as cut.

The published pair is built once for the module (no pictures); a small
open pair of constant ratio serves the human-readable output and the
refusals.  The commands run in process through :func:`aerotail.cli.main`.
"""

import json
import math
import shutil

import pytest

from aerotail.cli import main
from cli_helpers import run_error
from gears.body import BodySpec, Bore, BoreKind
from gears.pair import GearPairDesign, build_pair, write_pair
from gears.requirements import STANDARD_GRAVITY_M_PER_S2, JumpRequirements
from gears.simulate import simulate_stroke
from gears.stroke import StrokeModel

JUMP = ["gears", "simulate", "--body-mass", "100g", "--jump-height", "1m", "--stroke", "0.2m"]
KEYS = {"takeoff_speed_m_per_s", "liftoff_time_s", "jump_height_m", "peak_output_force_N",
        "peak_actuator_speed_m_per_s"}
BODY = BodySpec(6e-3, Bore(BoreKind.HEX, 5.5e-3))


def write(tmp_path_factory, name, **fields):
    pair = build_pair(GearPairDesign(centre_distance_m=0.03, body=BODY, **fields))
    folder = tmp_path_factory.mktemp(name) / "pair"
    write_pair(pair, folder, pictures=False)
    return folder


@pytest.fixture(scope="module")
def published(published, tmp_path_factory):
    """The published pair of ``conftest`` (Gr = 1.96 - 0.306 theta, 3 cm, 20 teeth, 14.5 deg), written."""
    folder = tmp_path_factory.mktemp("published") / "pair"
    write_pair(published, folder, pictures=False)
    return folder


@pytest.fixture(scope="module")
def small(tmp_path_factory):
    return write(tmp_path_factory, "small", g0=1.5, slope_per_rad=0.0, turn_rad=math.pi, teeth=8,
                 pressure_angle_rad=math.radians(20.0), mesh_samples_per_pitch=8)


def run_json(capsys, args):
    status = main(args)
    captured = capsys.readouterr()
    assert status == 0, captured.err
    assert "Traceback" not in captured.err
    return json.loads(captured.out)


def test_published_pair_reports_both_jumps_and_their_difference(published, capsys, tmp_path):
    plot = tmp_path / "pair.png"
    record = run_json(capsys, [*JUMP, "--pair", str(published), "--plot", str(plot), "--json"])
    assert {"ideal", "as_cut", "difference", "mapping", "working_range_rad"} <= set(record)
    ideal, cut = record["ideal"], record["as_cut"]
    assert KEYS <= set(ideal) and KEYS <= set(cut)
    # Physical: below the energy bound (1 m), the lift-off near the published 0.117 s.
    for run in (ideal, cut):
        assert 0.5 < run["jump_height_m"] < 1.0
        assert run["takeoff_speed_m_per_s"] == pytest.approx(
            math.sqrt(2 * STANDARD_GRAVITY_M_PER_S2 * run["jump_height_m"]), rel=1e-9)
        assert 0.1 < run["liftoff_time_s"] < 0.13
    # The designed pair is the linear model G0' - R' x_in of its drum and pinion.
    scale = record["mapping"]["ratio_scale"]
    linear = simulate_stroke(StrokeModel.from_requirements(
        JumpRequirements(0.1, 1.0, 0.2), 0.01, 0.306 * scale / record["mapping"]["drum_radius_m"],
        g0=1.96 * scale))
    assert ideal["jump_height_m"] == pytest.approx(linear.jump_height_m, rel=1e-5)
    assert ideal["liftoff"] == "at full stroke"
    # The teeth drive over less than the turn: the leg leaves early, and lower.
    lo, hi = record["working_range_rad"]
    assert hi < 2 * math.pi
    assert cut["liftoff"] == "at the end of the working range"
    assert cut["theta_range_rad"] == [lo, hi]
    assert cut["output_travel_m"] < 0.2
    diff = record["difference"]
    assert diff["jump_height_m"] == pytest.approx(cut["jump_height_m"] - ideal["jump_height_m"])
    assert diff["jump_height_rel"] == pytest.approx(diff["jump_height_m"] / ideal["jump_height_m"])
    assert diff["takeoff_speed_m_per_s"] == pytest.approx(
        cut["takeoff_speed_m_per_s"] - ideal["takeoff_speed_m_per_s"])
    assert diff["jump_height_m"] < 0.0
    # Within the working range the cut teeth transmit the designed ratio.
    assert abs(diff["from_as_cut_ratio"]["jump_height_rel"]) < 1e-3
    assert abs(record["as_cut_ratio"]["ratio_rel_to_design_max"]) < 2e-3
    assert plot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert record["plot"] == str(plot)


def test_human_output_shows_both_strokes(small, capsys):
    status = main([*JUMP, "--pair", str(small)])
    out = capsys.readouterr().out
    assert status == 0
    assert "as cut" in out and "ideal" in out
    assert "at the end of the working range" in out


@pytest.mark.parametrize("extra, start", [
    (["--slope", "9.9/m"], "aerotail: error: --pair replaces --slope and --g0"),
    (["--g0", "2"], "aerotail: error: --pair replaces --slope and --g0"),
])
def test_pair_with_a_linear_profile_is_refused(small, capsys, extra, start):
    assert run_error(capsys, [*JUMP, "--pair", str(small), *extra]).startswith(start)


def test_neither_slope_nor_pair_is_refused(capsys):
    assert run_error(capsys, JUMP).startswith("aerotail: error: --slope: required")


def test_a_folder_without_a_mesh_check_is_refused(capsys, tmp_path):
    line = run_error(capsys, [*JUMP, "--pair", str(tmp_path)])
    assert line.startswith("aerotail: error: --pair: ")
    assert "mesh_check.json: no such file" in line


def test_a_pair_that_does_not_mesh_is_refused(small, capsys, tmp_path):
    folder = tmp_path / "pair"
    shutil.copytree(small, folder)
    path = folder / "mesh_check.json"
    record = json.loads(path.read_text())
    record.update(verdict="does not mesh", meshes=False, reasons=["the teeth interfere"])
    path.write_text(json.dumps(record))
    line = run_error(capsys, [*JUMP, "--pair", str(folder), "--json"])
    assert line.startswith("aerotail: error: --pair: ")
    assert "does not mesh (the teeth interfere)" in line


def tampered(folder, tmp_path, edit):
    copy = tmp_path / "pair"
    shutil.copytree(folder, copy)
    path = copy / "mesh_check.json"
    record = json.loads(path.read_text())
    edit(record)
    path.write_text(json.dumps(record))
    return copy


def _drop(record, *keys):
    *head, last = keys
    for key in head:
        record = record[key]
    record.pop(last)


@pytest.mark.parametrize("edit, words", [
    # Fields the stroke itself never used: each once let an edited folder print the intact pair's numbers.
    (lambda r: _drop(r, "design", "kind"), ["has no 'design.kind'"]),
    (lambda r: r["design"].update(g0=1.8), ["its design makes", "pitch_curves.csv holds", "different pairs"]),
    (lambda r: r["design"].update(teeth="x"), ["'design.teeth' must be a whole number from 6 to 100, got \"x\""]),
    (lambda r: r.update(module_m=1.0), ["'module_m' is 1 m, but the recorded design makes 0.00225 m"]),
    (lambda r: r.update(circular_pitch_m=0.0070686), ["'circular_pitch_m' is 0.0070686 m"]),
    (lambda r: r.update(files={}), ["'files.mesh_check' must be 'mesh_check.json'"]),
    (lambda r: r["design"].update(samples=10 ** 6), ["'design.samples' must be a whole number from 8 to 2000"]),
    (lambda r: r["mesh"]["samples"]["r2_m"].__setitem__(3, r["mesh"]["samples"]["r2_m"][3] * 1.01),
     ["the driven pitch radius at theta", "different pairs"]),
    (lambda r: r.update(meshes="yes"), ["'meshes' must be true or false"]),
])
def test_a_corrupted_pair_folder_is_refused_not_simulated(small, capsys, tmp_path, edit, words):
    folder = tampered(small, tmp_path, edit)
    line = run_error(capsys, [*JUMP, "--pair", str(folder), "--json"])
    assert line.startswith(f"aerotail: error: --pair: {folder}/mesh_check.json: "), line
    for word in words:
        assert word in line, line


@pytest.mark.parametrize("text, words", [
    ("", ["is empty"]), ('{"schema": "aerotail-gear-mesh-check/1", "verdict": ', ["is not valid JSON"]),
    ("[1, 2]", ["holds a list where an object is expected"]),
])
def test_a_mesh_check_that_is_no_record_is_refused(small, capsys, tmp_path, text, words):
    folder = tmp_path / "pair"
    shutil.copytree(small, folder)
    (folder / "mesh_check.json").write_text(text)
    line = run_error(capsys, [*JUMP, "--pair", str(folder)])
    assert line.startswith("aerotail: error: --pair: ") and all(word in line for word in words), line


def test_pitch_curves_of_another_pair_are_refused(small, published, capsys, tmp_path):
    folder = tmp_path / "pair"
    shutil.copytree(small, folder)
    shutil.copy(published / "pitch_curves.csv", folder / "pitch_curves.csv")
    line = run_error(capsys, [*JUMP, "--pair", str(folder)])
    assert "mesh_check.json: its design makes" in line and "different pairs" in line, line
