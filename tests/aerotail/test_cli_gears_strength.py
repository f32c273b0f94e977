"""``aerotail gears strength``: a built pair's teeth rated along the turn.

A small open pair of constant ratio is built and written once for the
module; the command rebuilds it from its ``mesh_check.json`` once, and the
other runs stand the fixture's pair in for the rebuild.  The commands run
in process through :func:`aerotail.cli.main`.
"""

import json
import math
import shutil

import pytest

from aerotail.cli import main
from aerotail.cli.gears import gears_group  # noqa: F401  (the group holds the command)
import aerotail.cli.gears_strength as strength_cli  # noqa: E402,I001
from cli_helpers import run_error
from gears.body import BodySpec, Bore, BoreKind
from gears.pair import MESH_CHECK_SCHEMA, GearPairDesign, build_pair, write_pair
from gears.requirements import JumpRequirements
from gears.strength import pair_strength, spring_torque
from geomtools.errors import InvalidDesign
from geomtools.records import read_record
from gears.limits import PAIR_RESOLUTION_RANGES
from gears.pair_record import read_pair_record

BODY = BodySpec(6e-3, Bore(BoreKind.HEX, 5.5e-3))
SPRING = ["--spring-from-design", "--body-mass", "100g", "--jump-height", "1m", "--stroke", "0.2m"]
KEYS = {"min_safety_factor", "weakest_tooth", "weakest_theta_rad", "max_stress_Pa",
        "allowable_stress_Pa", "driving_teeth", "driven_teeth", "material", "layers", "torque"}


@pytest.fixture(scope="module")
def small(tmp_path_factory):
    """Ratio 1.5 over half a turn at A = 3 cm, 8 pitches, 20 deg: (folder, built pair)."""
    design = GearPairDesign(centre_distance_m=0.03, body=BODY, g0=1.5, slope_per_rad=0.0,
                            turn_rad=math.pi, teeth=8, pressure_angle_rad=math.radians(20.0))
    built = build_pair(design)
    folder = tmp_path_factory.mktemp("small") / "pair"
    write_pair(built, folder, pictures=False)
    return folder, built


@pytest.fixture
def no_rebuild(small, monkeypatch):
    """Stand the fixture's pair in for the rebuild (the rebuild itself is tested once)."""
    monkeypatch.setattr(strength_cli, "build_pair", lambda design: small[1])


def strength(*args):
    return ["gears", "strength", *args]


def test_spring_rating_from_the_folder_matches_the_library(small, capsys, tmp_path):
    folder, built = small
    plot = tmp_path / "stress.png"
    status = main(strength(str(folder), *SPRING, "--material", "pla", "--plot", str(plot), "--json"))
    captured = capsys.readouterr()
    assert status == 0, captured.err
    lines = captured.out.splitlines()
    assert len(lines) == 1
    record = json.loads(lines[0])
    assert KEYS <= set(record)
    # The spring unwinds over the design's half turn: T_full = 2 m g h / pi.
    assert record["torque"]["kind"] == "spring"
    assert record["torque"]["full_torque_N_m"] == pytest.approx(2 * 0.1 * 9.81 * 1.0 / math.pi)
    # The rebuilt pair is the one that was written: the same numbers.
    expected = pair_strength(built, spring_torque(JumpRequirements(0.1, 1.0, 0.2), math.pi), "pla")
    assert record["min_safety_factor"] == pytest.approx(expected.min_safety_factor, rel=1e-9)
    assert record["weakest_tooth"] == expected.weakest_tooth
    assert record["weakest_theta_rad"] == pytest.approx(expected.weakest_theta_rad)
    assert record["allowable_stress_Pa"] == 40.4e6 and record["layers"] == "flat"
    assert plot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert record["plot"] == str(plot)


def test_constant_torque_edge_print_in_a_table(small, no_rebuild, capsys):
    status = main(strength(str(small[0]), "--torque", "0.3N*m", "--layers", "edge"))
    out = capsys.readouterr().out
    assert status == 0
    assert "tooth strength: pla printed edge" in out and "minimum safety factor" in out
    report = pair_strength(small[1], 0.3, "pla", "edge")
    loaded = sum(t.safety_factor is not None for t in report.teeth)
    assert f"the 5 weakest of {loaded} teeth" in out
    assert f"{report.min_safety_factor:.3g}" in out


@pytest.mark.parametrize("args, words", [
    ([], "give exactly one torque: --torque or --spring-from-design (got none)"),
    (["--torque", "0.3", *SPRING], "give exactly one torque"),
    (["--torque", "0.3", "--stroke", "0.2m"], "--stroke: applies to --spring-from-design only"),
    (["--spring-from-design", "--body-mass", "100g", "--jump-height", "1m"],
     "--stroke: required with --spring-from-design"),
    (["--torque", "-1"], "--torque '-1': must be positive"),
    (["--torque", "0.3", "--layers", "sideways"], "--layers 'sideways': must be one of flat, edge"),
    (["--torque", "0.3", "--material", "petg"], "--material 'petg': has no bending strength"),
    (["--torque", "0.3", "--material", "nylon"], "--material"),
    (["--torque", "0.3", "--plot", "stress.txt"], "--plot 'stress.txt'"),
])
def test_bad_input_is_refused_in_one_line(small, capsys, args, words):
    assert words in run_error(capsys, strength(str(small[0]), *args))


def test_a_folder_that_is_no_pair_is_refused(capsys, tmp_path):
    line = run_error(capsys, strength(str(tmp_path), "--torque", "0.3"))
    assert "is not a pair folder of aerotail gears build" in line


def test_a_pair_that_does_not_mesh_is_refused(small, capsys, tmp_path):
    folder = tmp_path / "pair"
    shutil.copytree(small[0], folder)
    record = json.loads((folder / "mesh_check.json").read_text())
    record.update(verdict="does not mesh", meshes=False, reasons=["the teeth interfere"])
    (folder / "mesh_check.json").write_text(json.dumps(record))
    line = run_error(capsys, strength(str(folder), "--torque", "0.3"))
    assert "the pair does not mesh (the teeth interfere)" in line


def test_a_record_the_rebuild_does_not_reproduce_is_refused(small, no_rebuild, capsys, tmp_path):
    folder = tmp_path / "pair"
    shutil.copytree(small[0], folder)
    record = json.loads((folder / "mesh_check.json").read_text())
    record["teeth"]["driving"]["teeth"] += 1
    (folder / "mesh_check.json").write_text(json.dumps(record))
    line = run_error(capsys, strength(str(folder), "--torque", "0.3"))
    assert "differs from the record in driving teeth" in line


def test_design_is_read_back_from_the_record(small, tmp_path):
    folder, built = small
    assert read_pair_record(folder).design == built.design
    # A ratio-table pair records only the table's length: its table comes
    # from pitch_curves.csv, the ratio r1 / r2 at each sampled angle.
    copy = tmp_path / "pair"
    shutil.copytree(folder, copy)
    record = read_record(copy / "mesh_check.json", MESH_CHECK_SCHEMA)
    design = {k: v for k, v in record["design"].items() if k not in ("g0", "slope_per_rad", "turn_rad")}
    record["design"] = {**design, "kind": "table", "ratio_table_rows": 2}
    (copy / "mesh_check.json").write_text(json.dumps(record))
    table = read_pair_record(copy).design
    theta, ratio = table.ratio_table
    assert len(theta) == len(built.pitch.theta)
    assert ratio == pytest.approx((built.pitch.r1 / built.pitch.r2).tolist(), rel=1e-9)


def _tampered(folder, tmp_path, edit, name="pair"):
    copy = tmp_path / name
    shutil.copytree(folder, copy)
    path = copy / "mesh_check.json"
    record = json.loads(path.read_text())
    edit(record)
    path.write_text(json.dumps(record))
    return copy


@pytest.mark.parametrize("key, value, low, high", [
    ("samples", 1_000_000, 8, 2000), ("placements_per_pitch", 1_000_000, 8, 32),
    ("mesh_samples_per_pitch", 1_000_000, 8, 16), ("samples", 4, 8, 2000),
    ("placements_per_pitch", 2.5, 8, 32), ("mesh_samples_per_pitch", "16", 8, 16),
])
def test_a_resolution_read_back_is_held_to_what_gears_build_cuts(small, capsys, tmp_path, monkeypatch,
                                                                  key, value, low, high):
    # The refusal comes before any rebuild: a rebuild here would fail the test.
    monkeypatch.setattr(strength_cli, "build_pair", lambda design: pytest.fail("rebuilt from a bad record"))
    folder = _tampered(small[0], tmp_path, lambda record: record["design"].update({key: value}))
    line = run_error(capsys, strength(str(folder), "--torque", "0.3N*m"))
    assert f"'design.{key}' must be a whole number from {low} to {high}" in line, line
    assert json.dumps(value) in line


def test_the_resolution_ranges_end_at_what_gears_build_cuts():
    defaults = GearPairDesign.__dataclass_fields__
    for key, (low, high) in PAIR_RESOLUTION_RANGES.items():
        assert defaults[key].default == high and low == 8
    with pytest.raises(InvalidDesign, match="samples must be a whole number from 8 to 2000"):
        GearPairDesign(centre_distance_m=0.03, body=BODY, g0=1.5, slope_per_rad=0.0, turn_rad=math.pi,
                       teeth=8, pressure_angle_rad=math.radians(20.0), samples=2001)


@pytest.mark.parametrize("edit, words", [
    (lambda r: r["design"].update(g0=1.8), ["its design makes", "pitch_curves.csv holds", "different pairs"]),
    (lambda r: r["design"].update(centre_distance_m=0.031), ["its design makes r1_m", "different pairs"]),
    (lambda r: r.update(module_m=r["module_m"] * 1.01), ["'module_m' is", "the recorded design makes"]),
    (lambda r: r.update(circular_pitch_m=1.0), ["'circular_pitch_m' is 1 m"]),
    (lambda r: r["design"].update(teeth=300), ["'design.teeth' must be a whole number from 6 to 100"]),
    (lambda r: r["design"].update(bore="hex:nanmm"), ["'design.bore'", "not a number of millimetres"]),
    (lambda r: r["design"].update(pressure_angle_rad=1.5), ["'design' is no pair gears build makes"]),
    (lambda r: r["files"].pop("pitch_curves"), ["'files.pitch_curves' must be 'pitch_curves.csv'"]),
])
def test_a_record_that_does_not_match_its_files_is_refused(small, capsys, tmp_path, monkeypatch, edit, words):
    monkeypatch.setattr(strength_cli, "build_pair", lambda design: pytest.fail("rebuilt from a bad record"))
    folder = _tampered(small[0], tmp_path, edit)
    line = run_error(capsys, strength(str(folder), "--torque", "0.3N*m"))
    assert line.startswith(f"aerotail: error: '{folder}': is not a pair to rebuild: {folder}/mesh_check.json: ")
    for word in words:
        assert word in line, line
