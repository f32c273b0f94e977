"""``aerotail rank`` on tail cases: the CFD torque of the spinning tail (``tau_cfd``)
beside the models, ranked by it, and set against the rig.

The tail cases are read-back fixtures (tests/tail_cases.py): written by the
real writer for the ten rig designs, with made-up moment files whose window
means are the torques below and whose window spread is ``SPREAD``.  The
numbers are chosen, not computed: c.2 below c.1 (one discordant pair and one
frame where style 2 loses), b and d close enough for their intervals to
overlap.  Running real tail cases is tests/cfd_cases/test_rotor.py's job.
"""

import json

import numpy as np
import pytest
from cli_helpers import run_error
from tail_cases import write_tail_case

from aerotail.cli import main
from cfd_cases.records import CaseState
from cfd_cases.rotor_results import rotor_result
from drag_inducers.build import build_di_set
from drag_inducers.optimise import optimise_frames
from drag_inducers.rig import PUBLISHED_LIMITS, RIG_TORQUE_NM, rig_designs
from drag_inducers.ranking.torque import effective_cd

#: Made-up CFD torques of the whole tail, mN m, and their window spread.
TORQUES_mNm = {"a.1": 13.0, "a.2": 14.5, "b.1": 11.0, "b.2": 11.2, "c.1": 8.0, "c.2": 7.5, "d.1": 9.0, "d.2": 9.3,
               "e.1": 6.0, "e.2": 6.5}
SPREAD = 0.2e-3


@pytest.fixture(scope="module")
def records():
    return {item.name: build_di_set(item.design).record for item in rig_designs(optimise_frames(PUBLISHED_LIMITS))}


@pytest.fixture(scope="module")
def tails(records, tmp_path_factory):
    root = tmp_path_factory.mktemp("tails")
    for name, torque in TORQUES_mNm.items():
        write_tail_case(root / name, records[name], torque * 1e-3, spread_Nm=SPREAD)
    return root


@pytest.fixture(scope="module")
def rig_csv(records, tmp_path_factory):
    path = tmp_path_factory.mktemp("csv") / "rig.csv"
    lines = ["design,cd"] + [f"{name},{effective_cd(RIG_TORQUE_NM[name], r['frontal_area_m2'], 150.0, 0.05)!r}"
                             for name, r in records.items()]
    path.write_text("\n".join(lines) + "\n")
    return path


def run_json(capsys, args):
    status = main([*map(str, args), "--json"])
    captured = capsys.readouterr()
    assert status == 0, captured.err
    return json.loads(captured.out)["ranking"]


def overlap(a, b, torque, spread):
    return abs(torque[a] - torque[b]) <= spread[a] + spread[b]


def test_ranked_by_the_tail_cfd_against_the_rig(tails, tmp_path, capsys):
    out = tmp_path / "ranked"
    ranking = run_json(capsys, ["rank", tails, "--omega", "150rad/s", "--metric", "tau_cfd", "--measured-rig",
                                "--out", out])
    results = {name: rotor_result(tails / name) for name in TORQUES_mNm}
    torque = {name: r["torque_Nm"] for name, r in results.items()}
    spread = {name: r["torque_uncertainty_Nm"] for name, r in results.items()}
    rows = {row["design"]: row for row in ranking["rows"]}
    order = sorted(TORQUES_mNm, key=lambda n: -TORQUES_mNm[n])
    assert [row["design"] for row in ranking["rows"]] == order
    assert [rows[n]["rank"] for n in order] == list(range(1, 11))
    for name, row in rows.items():
        assert row["tau_cfd_Nm"] == pytest.approx(TORQUES_mNm[name] * 1e-3, rel=1e-9) == torque[name]
        assert row["tau_cfd_uncertainty_Nm"] == spread[name] == row["torque_uncertainty_Nm"]
        assert row["tau_cfd_di_Nm"] == pytest.approx(0.9 * torque[name], rel=1e-9)
        assert row["tau_cfd_rod_hub_Nm"] == pytest.approx(0.1 * torque[name], rel=1e-9)
        assert row["cfd_status"] == "converged" and row["cfd_case"] == str(tails / name)
        # No C_d was given: the models have nothing to say and the row says why.
        assert row["status"] == "no_cd" and row["tau_amv_Nm"] is None and row["cd"] is None
        assert row["rel_error_cfd"] == pytest.approx(torque[name] / RIG_TORQUE_NM[name] - 1, rel=1e-12)
    errors = [abs(torque[n] / RIG_TORQUE_NM[n] - 1) for n in TORQUES_mNm]
    assert ranking["mean_abs_rel_error"] == {"tau_cfd": pytest.approx(np.mean(errors), rel=1e-12)}
    agreement = ranking["agreement"]
    # c.1 and c.2 swap places (ranks 7 and 8): sum d^2 = 2.
    assert agreement["spearman_rho"] == pytest.approx(1 - 6 * 2 / (10 * 99), rel=1e-12)
    assert agreement["discordant_pairs"] == [["c.2", "c.1"]]
    names = list(TORQUES_mNm)
    unseparated = sorted((a, b) for i, a in enumerate(names) for b in names[i + 1:] if overlap(a, b, torque, spread))
    assert agreement["not_separated_pairs"] == len(unseparated)
    assert sorted(tuple(sorted(p)) for p in ranking["tail_cfd"]["not_separated"]) == unseparated
    if spread["b.1"] == SPREAD:  # the window spread alone: no preset band for the torque yet
        assert ranking["tail_cfd"]["not_separated"] == [["b.2", "b.1"], ["d.2", "d.1"]]
    styles = ranking["style_pairs"]
    assert [f["frame"] for f in styles["frames"]] == ["a", "b", "c", "d", "e"]
    beats = {f["frame"]: f["by_source"]["tau_cfd"]["style_2_beats"] for f in styles["frames"]}
    assert beats == {"a": True, "b": True, "c": False, "d": True, "e": True}
    assert styles["summary"]["tau_cfd"]["style_2_beats"] == 4
    assert styles["summary"]["tau_cfd"]["separated_and_beats"] == sum(
        1 for f in "abde" if not overlap(f"{f}.1", f"{f}.2", torque, spread))
    assert styles["summary"]["measured"] == {"frames": 5, "style_2_beats": 5, "separated_and_beats": 0}
    assert json.loads((out / "ranking.json").read_text())["style_pairs"] == styles
    header, *lines = (out / "ranking.csv").read_text().splitlines()
    first = dict(zip(header.split(","), lines[0].split(",")))
    assert first["design"] == "a.2" and float(first["tau_cfd_Nm"]) == torque["a.2"]
    assert first["cfd_status"] == "converged" and first["tau_amv_Nm"] == ""
    assert (out / "ranking.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_tunnel_c_d_and_tail_cases_together(tails, rig_csv, tmp_path, capsys):
    """A C_d from a CSV and the tail cases of the same designs: the models rank, the CFD stands beside."""
    ranking = run_json(capsys, ["rank", rig_csv, tails, "--omega", "150rad/s", "--metric", "tau_point",
                                "--measured-rig", "--out", tmp_path / "o", "--no-plot"])
    rows = {row["design"]: row for row in ranking["rows"]}
    assert ranking["results"] == [str(rig_csv), str(tails)]
    for name, row in rows.items():
        # At the effective C_d the point model is the measurement.
        assert row["tau_point_Nm"] == pytest.approx(RIG_TORQUE_NM[name], rel=1e-12)
        assert row["tau_cfd_Nm"] == pytest.approx(TORQUES_mNm[name] * 1e-3, rel=1e-9)
        assert row["rank"] == row["rank_by_metric"]["tau_point"]
    assert rows["c.1"]["rank_by_metric"]["tau_cfd"] == 7 and rows["c.1"]["rank"] == 8
    assert set(ranking["agreement_by_metric"]) == {"tau_point", "tau_distributed", "tau_amv", "tau_cfd"}
    assert ranking["agreement"]["metric"] == "tau_point"
    status = main(["rank", str(rig_csv), str(tails), "--omega", "150rad/s", "--measured-rig", "--out",
                   str(tmp_path / "h"), "--no-plot"])
    out = " ".join(capsys.readouterr().out.split())
    assert status == 0
    for fragment in ("cfd err %", "The CFD of the spinning tail against the measurement, 10 designs",
                     "style 2 against style 1 per frame (cfd / measured): a +11.5 % / +19.4 %",
                     "by the CFD: style 2 beats style 1 for 4 of 5 frames",
                     "measured: style 2 beats style 1 for 5 of 5 frames", "cfd: the whole tail"):
        assert fragment in out, fragment


def test_unfinished_tail_cases_are_listed_not_ranked(records, tails, tmp_path, capsys):
    folder = tmp_path / "mixed"
    write_tail_case(folder / "a.1", records["a.1"], 13e-3, spread_Nm=SPREAD)
    write_tail_case(folder / "a.2", records["a.2"], None, state=CaseState.FAILED,
                    reason="snappyHexMesh finished with mesh errors")
    write_tail_case(folder / "b.1", records["b.1"], None, state=CaseState.PENDING)
    ranking = run_json(capsys, ["rank", folder, "--omega", "150rad/s", "--metric", "tau_cfd", "--out",
                                tmp_path / "o", "--no-plot"])
    rows = {row["design"]: row for row in ranking["rows"]}
    assert rows["a.1"]["rank"] == 1 and ranking["not_ranked"] == ["a.2", "b.1"]
    assert rows["a.2"]["cfd_status"] == "failed" and "mesh errors" in rows["a.2"]["cfd_reason"]
    assert rows["b.1"]["cfd_status"] == "pending" and rows["b.1"]["tau_cfd_Nm"] is None
    status = main(["rank", str(folder), "--omega", "150rad/s", "--metric", "tau_cfd", "--out",
                   str(tmp_path / "h"), "--no-plot"])
    out = capsys.readouterr().out
    assert status == 0
    assert "not ranked: a.2 (tail case failed: snappyHexMesh finished with mesh errors)" in out
    assert "not ranked: b.1 (tail case pending)" in out


def test_bad_tail_inputs_are_one_line(records, tails, rig_csv, tmp_path, capsys):
    fast = tmp_path / "fast"
    write_tail_case(fast / "a.1", records["a.1"], 13e-3, omega_rad_per_s=100.0)
    line = run_error(capsys, ["rank", str(fast), "--omega", "150rad/s", "--metric", "tau_cfd", "--out",
                              str(tmp_path / "o")])
    assert "--omega" in line and "spun at 100 rad/s" in line and "omega = 150 rad/s" in line
    line = run_error(capsys, ["rank", str(tails), "--omega", "150rad/s", "--tail-radius", "4cm", "--out",
                              str(tmp_path / "o"), "--metric", "tau_cfd"])
    assert "--tail-radius" in line and "at 5 cm from the axis" in line
    line = run_error(capsys, ["rank", str(rig_csv), "--omega", "150rad/s", "--metric", "tau_cfd", "--out",
                              str(tmp_path / "o")])
    assert "--metric 'tau_cfd'" in line and "holds none" in line
    line = run_error(capsys, ["rank", str(tails), str(tails / "a.1"), "--omega", "150", "--out", str(tmp_path / "o")])
    assert "RESULTS:" in line and "tail case a.1 is also the name of the tail case" in line
    other = tmp_path / "other.csv"
    other.write_text("design,cd,ribs,rim_m,frame_length_m,style\na.1,1.4,3,1cm,12cm,1\n")
    line = run_error(capsys, ["rank", str(other), str(tails / "a.1"), "--omega", "150", "--out", str(tmp_path / "o")])
    assert "tail case a.1 is of another design than the C_d of a.1" in line
    negative = tmp_path / "negative"
    write_tail_case(negative / "a.1", records["a.1"], -1e-3)
    line = run_error(capsys, ["rank", str(negative), "--omega", "150", "--out", str(tmp_path / "o")])
    assert "RESULTS:" in line and str(negative / "a.1") in line and "does not oppose the spin" in line
    line = run_error(capsys, ["rank", str(rig_csv), str(tmp_path / "nowhere"), "--omega", "150", "--out",
                              str(tmp_path / "o")])
    assert "RESULTS" in line and "nowhere" in line and "no such file or folder" in line
    assert not (tmp_path / "o").exists()


def per_unit_cd(record):
    """The point model's torque per unit C_d of a rig design at 150 rad/s, 5 cm, two DIs, sea-level air."""
    return 2 * 0.5 * 1.225 * (150.0 * 0.05) ** 2 * record["frontal_area_m2"] * 0.05


@pytest.mark.parametrize("torque_Nm", [1e-300, 1e-6, 5.0])
def test_a_tail_torque_no_drag_of_the_tail_can_give_is_refused(records, tmp_path, capsys, torque_Nm):
    folder = tmp_path / "odd"
    case = write_tail_case(folder / "a.1", records["a.1"], torque_Nm)
    line = run_error(capsys, ["rank", str(folder), "--omega", "150rad/s", "--metric", "tau_cfd",
                              "--out", str(tmp_path / "o")])
    assert line.startswith("aerotail: error: RESULTS: "), line
    assert f"tail case {case}" in line and f"its torque of {torque_Nm:g} N m" in line, line
    implied = torque_Nm / per_unit_cd(records["a.1"])
    assert f"implies an effective C_d of {implied:.4g} " in line and "outside [0.01, 10]" in line, line
    assert not (tmp_path / "o").exists()


def test_tail_torques_at_the_ends_of_the_effective_cd_range_are_ranked(records, tmp_path, capsys):
    folder = tmp_path / "ends"
    write_tail_case(folder / "a.1", records["a.1"], 0.0101 * per_unit_cd(records["a.1"]))
    write_tail_case(folder / "a.2", records["a.2"], 9.9 * per_unit_cd(records["a.2"]))
    ranking = run_json(capsys, ["rank", folder, "--omega", "150rad/s", "--metric", "tau_cfd", "--out", tmp_path / "o"])
    assert [row["rank"] for row in ranking["rows"]] == [1, 2]


def test_a_tail_case_of_an_unknown_preset_is_refused_not_given_a_zero_band(records, tmp_path, capsys):
    folder = tmp_path / "custom"
    case = write_tail_case(folder / "a.1", records["a.1"], 13e-3)
    record = json.loads((case / "case.json").read_text())
    record["inputs"]["preset"] = "custom"
    (case / "case.json").write_text(json.dumps(record))
    line = run_error(capsys, ["rank", str(folder), "--omega", "150rad/s", "--metric", "tau_cfd",
                              "--out", str(tmp_path / "o")])
    assert line.startswith("aerotail: error: RESULTS: ") and str(case / "case.json") in line, line
    assert "'inputs.preset' is \"custom\", no preset aerotail writes (ci, standard, accurate)" in line, line


@pytest.mark.parametrize("metric", ["tau_cfd", "tau_amv"])
def test_a_ranking_in_other_air_than_the_tail_cases_is_refused_naming_both(tails, rig_csv, tmp_path, capsys,
                                                                          metric):
    line = run_error(capsys, ["rank", str(rig_csv), str(tails), "--omega", "150rad/s", "--rho", "2.45kg/m3",
                              "--metric", metric, "--out", str(tmp_path / "o")])
    assert line.startswith("aerotail: error: --rho: "), line
    assert "ran in air of 1.225 kg/m^3" in line and "the ranking is at rho = 2.45 kg/m^3" in line, line
    assert "not rescaled" in line
    # The same ranking in the cases' own air goes through, and the models alone take any air.
    assert run_json(capsys, ["rank", rig_csv, tails, "--omega", "150rad/s", "--rho", "1.225kg/m3", "--metric",
                             metric, "--out", tmp_path / "same", "--no-plot"])["rows"]
    assert run_json(capsys, ["rank", rig_csv, "--omega", "150rad/s", "--rho", "2.45kg/m3", "--out",
                             tmp_path / "models", "--no-plot"])["rows"]


def test_a_tail_case_record_without_its_air_is_refused(records, tmp_path, capsys):
    folder = tmp_path / "no-rho"
    case = write_tail_case(folder / "a.1", records["a.1"], 13e-3)
    record = json.loads((case / "case.json").read_text())
    del record["inputs"]["rho_kg_per_m3"]
    (case / "case.json").write_text(json.dumps(record))
    line = run_error(capsys, ["rank", str(folder), "--omega", "150rad/s", "--out", str(tmp_path / "o")])
    assert "RESULTS:" in line and "inputs.rho_kg_per_m3" in line, line


@pytest.mark.parametrize("centres", [[None, [-0.05, 0.0, 0.0]], [[0.05, "x", 0.0]], "here", [[0.05, 0.0]]])
def test_a_tail_case_with_broken_di_centres_is_refused_in_one_line(records, tmp_path, capsys, centres):
    # Found by the record fuzz: a null centre once reached numpy and ended in a traceback (exit 1).
    folder = tmp_path / "centres"
    case = write_tail_case(folder / "a.1", records["a.1"], 13e-3)
    record = json.loads((case / "case.json").read_text())
    record["rotor"]["di_centres_m"] = centres
    (case / "case.json").write_text(json.dumps(record))
    line = run_error(capsys, ["rank", str(folder), "--omega", "150rad/s", "--out", str(tmp_path / "o")])
    assert "RESULTS:" in line and "rotor.di_centres_m" in line and "list of points" in line, line
