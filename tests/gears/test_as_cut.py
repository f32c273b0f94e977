"""The stroke with a gear pair's transmission, as designed and as cut (gears.as_cut).

Two small pairs are built once for the module (8 mesh samples a pitch): a
closed elliptical pair, whose teeth drive over the whole turn, and an open
involute pair of constant ratio 1.5 over half a turn.
"""

import json
import math
import shutil

import numpy as np
import pytest

from gears.as_cut import (
    LIFTOFF_FULL,
    LIFTOFF_RANGE,
    LegMapping,
    as_cut_transmission,
    read_cut_pair,
    simulate_pair,
)
from gears.body import BodySpec, Bore, BoreKind
from gears.pair import GearPairDesign, build_pair, write_pair
from gears.requirements import JumpRequirements
from geomtools.records import RecordFileError

REQ = JumpRequirements(0.1, 1.0, 0.2)
BODY = BodySpec(6e-3, Bore(BoreKind.HEX, 5.5e-3))
KEYS = {"takeoff_speed_m_per_s", "liftoff_time_s", "jump_height_m", "peak_output_force_N",
        "peak_actuator_speed_m_per_s"}


def built(tmp_path_factory, name, **kwargs):
    design = GearPairDesign(centre_distance_m=0.03, pressure_angle_rad=math.radians(20.0), body=BODY,
                            mesh_samples_per_pitch=8, **kwargs)
    pair = build_pair(design)
    assert pair.mesh.meshes, pair.mesh.reasons
    folder = tmp_path_factory.mktemp(name) / "pair"
    write_pair(pair, folder, pictures=False)
    return folder


@pytest.fixture(scope="module")
def ellipse_dir(tmp_path_factory):
    return built(tmp_path_factory, "ellipse", eccentricity=0.3, teeth=12)


@pytest.fixture(scope="module")
def constant_dir(tmp_path_factory):
    return built(tmp_path_factory, "constant", g0=1.5, slope_per_rad=0.0, turn_rad=math.pi, teeth=8)


@pytest.fixture(scope="module")
def ellipse_stroke(ellipse_dir):
    return simulate_pair(read_cut_pair(ellipse_dir), REQ, 0.01)


def test_leg_mapping_of_the_published_profile_is_close_to_the_linear_model():
    turn = 2 * math.pi
    mapping = LegMapping(0.2, turn, 1.96 * turn - 0.306 * turn**2 / 2)
    assert mapping.drum_radius_m == pytest.approx(0.2 / turn)
    # d x_out / d x_in = (r_out / r_in) (G0 - R theta), theta = x_in / r_in.
    assert mapping.ratio_scale * 1.96 == pytest.approx(1.9626, abs=1e-4)
    assert mapping.ratio_scale * 0.306 / mapping.drum_radius_m == pytest.approx(9.626, abs=1e-3)


# -- pairs that are built -------------------------------------------------------------------

def test_as_cut_jump_within_two_percent_of_ideal_for_a_pair_that_meshes(ellipse_stroke):
    record = ellipse_stroke.to_record()
    ideal, cut = record["ideal"], record["as_cut"]
    assert KEYS <= set(ideal) and KEYS <= set(cut)
    assert cut["jump_height_m"] == pytest.approx(ideal["jump_height_m"], rel=0.02)
    # It drives all round: both strokes run the whole turn to the full stroke.
    assert cut["liftoff"] == ideal["liftoff"] == LIFTOFF_FULL
    assert cut["theta_range_rad"] == pytest.approx([0.0, 2 * math.pi])
    assert cut["output_travel_m"] == pytest.approx(REQ.stroke_m, rel=1e-3)
    # The ellipse starts at its largest ratio, (1 + e) / (1 - e).
    assert ideal["ratio_start"] == pytest.approx(1.3 / 0.7, rel=1e-6)
    assert 0.3 < ideal["jump_height_m"] < 1.0  # below the energy bound m g h = k x^2 / 2
    diff = record["difference"]
    assert diff["jump_height_m"] == pytest.approx(cut["jump_height_m"] - ideal["jump_height_m"])
    json.dumps(record, allow_nan=False)


def test_as_cut_ratio_of_the_ellipse_follows_its_design(ellipse_dir):
    cut = as_cut_transmission(read_cut_pair(ellipse_dir))
    assert np.max(np.abs(cut.ratio / cut.design_ratio - 1.0)) < 5e-3
    assert cut.phi_rad[-1] == pytest.approx(2 * math.pi, abs=1e-4)


def test_as_cut_ratio_of_an_involute_constant_ratio_pair_is_the_design_ratio(constant_dir):
    pair = read_cut_pair(constant_dir)
    cut = as_cut_transmission(pair)
    lo, hi = pair.working_range_rad
    assert cut.theta_rad[0] == lo and cut.theta_rad[-1] == hi
    pitch_angle = pair.circular_pitch_m / float(np.min(pair.sample_r1_m))
    away = (cut.theta_rad > lo + pitch_angle) & (cut.theta_rad < hi - pitch_angle)
    assert away.sum() > 20
    assert np.max(np.abs(cut.ratio[away] - 1.5)) < 1e-4 * 1.5
    # At the range's ends contact comes and goes; the whole turn still agrees.
    assert np.max(np.abs(cut.ratio - 1.5)) < 0.02 * 1.5
    assert cut.phi_rad[-1] == pytest.approx(1.5 * (hi - lo), rel=5e-3)


def test_an_open_pair_leaves_at_the_end_of_its_working_range(constant_dir):
    stroke = simulate_pair(read_cut_pair(constant_dir), REQ, 0.01)
    record = stroke.to_record()
    assert record["ideal"]["liftoff"] == LIFTOFF_FULL
    assert record["as_cut"]["liftoff"] == LIFTOFF_RANGE
    assert record["as_cut"]["output_travel_m"] < 0.99 * REQ.stroke_m
    # The leg leaves sooner; the two causes of the difference add up to the whole.
    assert record["as_cut"]["liftoff_time_s"] < record["ideal"]["liftoff_time_s"]
    diff = record["difference"]
    assert (diff["from_working_range"]["jump_height_m"] + diff["from_as_cut_ratio"]["jump_height_m"]
            == pytest.approx(diff["jump_height_m"], rel=1e-9))
    # A constant ratio maps to Gr = 1 on the leg (drum and pinion scale it away).
    assert record["mapping"]["ratio_scale"] * 1.5 == pytest.approx(1.0)
    assert record["ideal"]["ratio_start"] == pytest.approx(1.0)


# -- refused folders ------------------------------------------------------------------------

def tamper_record(edit):
    def apply(folder):
        path = folder / "mesh_check.json"
        record = json.loads(path.read_text())
        edit(record)
        path.write_text(json.dumps(record))
    return apply


def _no_mesh(record):
    record.update(verdict="does not mesh", meshes=False, reasons=["the teeth interfere"])


def _phi_back(record):
    phi = record["mesh"]["samples"]["phi_rad"]
    phi[5] = phi[3]


def _phi_text(record):
    record["mesh"]["samples"]["phi_rad"][2] = "x"


def _short_list(record):
    record["mesh"]["samples"]["r2_m"].pop()


def _pitch_of_another_pair(folder):
    path = folder / "pitch_curves.csv"
    lines = path.read_text().splitlines()
    rows = [line.split(",") for line in lines[1:]]
    for row in rows:
        row[3] = repr(1.01 * float(row[3]))
    path.write_text("\n".join([lines[0]] + [",".join(row) for row in rows]) + "\n")


@pytest.mark.parametrize("tamper, message", [
    (lambda folder: (folder / "mesh_check.json").unlink(), "mesh_check.json: no such file"),
    (lambda folder: (folder / "pitch_curves.csv").unlink(), "pitch_curves.csv: no such file"),
    (tamper_record(lambda r: r["mesh"].pop("samples")), "has no 'mesh.samples'"),
    (tamper_record(lambda r: r["mesh"]["samples"].pop("drive_play_rad")),
     "has no 'mesh.samples.drive_play_rad'"),
    (tamper_record(_no_mesh), "does not mesh"),
    (tamper_record(_phi_back), "'mesh.samples.phi_rad' must rise strictly"),
    (tamper_record(_phi_text), r"'mesh.samples.phi_rad\[2\]' must be a finite number"),
    (tamper_record(_short_list), "'mesh.samples.r2_m' holds"),
    (_pitch_of_another_pair, "different pairs"),
])
def test_a_folder_that_is_not_a_good_pair_is_refused_naming_the_file(ellipse_dir, tmp_path,
                                                                     tamper, message):
    folder = tmp_path / "pair"
    shutil.copytree(ellipse_dir, folder)
    tamper(folder)
    with pytest.raises(RecordFileError, match=message) as info:
        read_cut_pair(folder)
    assert info.value.field == "pair"
    assert str(folder) in str(info.value)


def test_a_missing_folder_is_refused(tmp_path):
    with pytest.raises(RecordFileError, match="no such folder"):
        read_cut_pair(tmp_path / "nothing")
