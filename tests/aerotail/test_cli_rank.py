"""``aerotail rank`` end to end: CSV and CFD-folder input, the files it writes, bad input.

The CFD-folder test runs the real OpenFOAM on two rig designs with a coarse
mesh and 20 iterations (a few seconds each): the cases end ``not_converged``
and their C_d is no validation figure, but it is what the solver wrote, read
back by ``cfd_cases.results.case_result`` as the ranking does.
"""

import csv
import json
import shutil

import pytest
from cli_helpers import run_error

from aerotail.cli import main
from drag_inducers.rig import PUBLISHED_LIMITS, RIG_OMEGA_RAD_PER_S, RIG_TAIL_RADIUS_M, RIG_TORQUE_NM, rig_designs
from drag_inducers.optimise import optimise_frames
from drag_inducers.ranking.output import CSV_COLUMNS
from drag_inducers.ranking.torque import effective_cd

HEADER = ("design,status,frontal_area_m2,cd,cd_source,tau_point_Nm,tau_distributed_Nm,tau_amv_Nm,"
          "max_balance_angle_deg,rank,cd_uncertainty,cd_uncertainty_source,torque_uncertainty_Nm,"
          "not_separated_count,not_separated_from,tau_cfd_Nm,tau_cfd_uncertainty_Nm,tau_cfd_di_Nm,"
          "tau_cfd_rod_hub_Nm,cfd_status")


@pytest.fixture(scope="module")
def designs():
    return {item.name: item.design for item in rig_designs(optimise_frames(PUBLISHED_LIMITS))}


@pytest.fixture(scope="module")
def rig_csv(designs, tmp_path_factory):
    """The ten rig designs at their effective C_d, by name only."""
    path = tmp_path_factory.mktemp("rank") / "rig.csv"
    lines = ["design,cd"]
    for name, design in designs.items():
        cd = effective_cd(RIG_TORQUE_NM[name], design.frame.frontal_area_m2, RIG_OMEGA_RAD_PER_S, RIG_TAIL_RADIUS_M)
        lines.append(f"{name},{cd!r}")
    path.write_text("\n".join(lines) + "\n")
    return path


def run_json(capsys, args):
    status = main([*map(str, args), "--json"])
    captured = capsys.readouterr()
    assert status == 0, captured.err
    assert captured.err == ""
    assert len(captured.out.strip().splitlines()) == 1
    return json.loads(captured.out)


def test_csv_input_writes_the_three_files_and_one_json_object(rig_csv, tmp_path, capsys):
    out = tmp_path / "ranked"
    record = run_json(capsys, ["rank", rig_csv, "--omega", "150rad/s", "--tail-radius", "5cm", "--out", out,
                               "--pendulum-moment", "48mNm", "--measured-rig"])
    for name in ("ranking.csv", "ranking.json", "ranking.png"):
        assert (out / name).is_file(), name
    assert (out / "ranking.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    text = (out / "ranking.csv").read_text()
    assert text.splitlines()[0] == HEADER and tuple(HEADER.split(",")) == CSV_COLUMNS
    rows = list(csv.DictReader(text.splitlines()))
    assert [r["design"] for r in rows] == ["a.2", "b.2", "a.1", "b.1", "d.2", "d.1", "c.2", "c.1", "e.2", "e.1"]
    assert [r["rank"] for r in rows] == [str(k) for k in range(1, 11)]
    ranking = record["ranking"]
    assert json.loads((out / "ranking.json").read_text()) == ranking
    assert ranking["metric"] == "tau_amv" and ranking["measured_source"] == "rig (spec section 7)"
    assert ranking["operating_point"] == {"omega_rad_per_s": 150.0, "tail_radius_m": 0.05, "count": 2,
                                          "rho_kg_per_m3": 1.225, "pendulum_moment_Nm": pytest.approx(0.048)}
    for row in ranking["rows"]:
        assert row["tau_point_Nm"] == pytest.approx(RIG_TORQUE_NM[row["design"]], rel=1e-12)
        assert 0 < row["max_balance_angle_deg"] <= 90
    assert ranking["agreement_by_metric"]["tau_point"]["spearman_rho"] == pytest.approx(1.0)
    assert ranking["agreement"]["discordant_pairs"] == [["a.1", "b.2"]]


def test_metric_option_ranks_by_that_model(rig_csv, tmp_path, capsys):
    record = run_json(capsys, ["rank", rig_csv, "--omega", "150", "--out", tmp_path, "--metric", "tau_point"])
    rows = record["ranking"]["rows"]
    assert [r["design"] for r in rows[:3]] == ["a.2", "a.1", "b.2"]
    assert record["ranking"]["agreement"] is None and not record["ranking"]["measured"]


def test_human_table_and_measured_file(designs, tmp_path, capsys):
    results = tmp_path / "mine.csv"
    results.write_text("design,cd,ribs,rim_m,frame_length_m,style\n"
                       "a.1,1.40,,,,\n"
                       "c.2,1.38,,,,\n"
                       "own,1.30,4,5mm,12cm,along-rib\n"
                       "e.1,,,,,\n")
    measured = tmp_path / "torques.csv"
    measured.write_text("design,torque_Nm\na.1,24.98mNm\nc.2,15.46mNm\nown,0.0179\n")
    status = main(["rank", str(results), "--omega", "150rad/s", "--out", str(tmp_path / "o"),
                   "--measured", str(measured)])
    captured = capsys.readouterr()
    assert status == 0, captured.err
    for fragment in ("ranking by mass-avg torque", "a.1", "own", "not ranked: e.1 (no C_d", "Spearman rho",
                     "mean |error| against the measurement", "ranking.csv"):
        assert fragment in captured.out, fragment
    ranking = json.loads((tmp_path / "o" / "ranking.json").read_text())
    assert ranking["measured_source"] == str(measured)
    assert [r["design"] for r in ranking["rows"]][-1] == "e.1"


def test_a_csv_uncertainty_gives_the_torque_interval_and_the_table_columns(rig_csv, tmp_path, capsys):
    """cd_uncertainty in a results CSV: each torque carries the C_d's relative
    uncertainty, the overlaps are marked, and the table shows both; a row
    without one shows "-"."""
    lines = rig_csv.read_text().splitlines()
    body = [f"{line},{0.05 * float(line.split(',')[1])!r}" if not line.startswith("e.") else f"{line},"
            for line in lines[1:]]
    results = tmp_path / "u.csv"
    results.write_text("design,cd,cd_uncertainty\n" + "\n".join(body) + "\n")
    record = run_json(capsys, ["rank", results, "--omega", "150rad/s", "--metric", "tau_point", "--out",
                               tmp_path / "o", "--measured-rig", "--no-plot"])
    rows = {r["design"]: r for r in record["ranking"]["rows"]}
    # At C_dE the point torque is the measurement, so its uncertainty is 5 % of it.
    assert rows["a.2"]["torque_uncertainty_Nm"] == pytest.approx(0.05 * RIG_TORQUE_NM["a.2"], rel=1e-9)
    assert rows["a.2"]["cd_uncertainty_source"] == "csv"
    # 5 % about 24.98 and 23.02 mN m overlap (23.73 < 24.17); 17.93 and 17.25 too; not 17.25 and 15.46.
    assert rows["a.1"]["not_separated_from"] == ["b.2"] and rows["b.2"]["not_separated_from"] == ["a.1"]
    assert rows["d.2"]["not_separated_from"] == ["d.1"] and rows["a.2"]["not_separated_from"] == []
    assert rows["e.1"]["cd_uncertainty"] is None and rows["e.1"]["not_separated_count"] is None
    assert record["ranking"]["separation"]["designs_with_uncertainty"] == 8
    assert "not separated" in record["ranking"]["agreement"]["text"]
    status = main(["rank", str(results), "--omega", "150rad/s", "--metric", "tau_point", "--out",
                   str(tmp_path / "o"), "--no-plot"])
    out = capsys.readouterr().out
    assert status == 0
    assert "± C_d" in out and "not separated from" in out
    (a1,) = [cells for cells in (line.split("│") for line in out.splitlines())
             if len(cells) > 2 and cells[2].strip() == "a.1"]
    assert "b.2" in a1[12] and a1[11].strip() == "1.25"  # ± point: 5 % of 24.98 mN m
    assert "pairs of the 8 designs with one are not separated" in " ".join(out.split())


@pytest.mark.parametrize("make, args, fragments", [
    (None, ["missing.csv", "--omega", "150"], ["RESULTS 'missing.csv'", "no such file or folder"]),
    ("name,cd\na.1,1.4\n", ["{results}", "--omega", "150"], ["RESULTS:", ":1:", "required column(s) design"]),
    ("design,cd\nmine,1.4\n", ["{results}", "--omega", "150"],
     ["RESULTS:", ":2:", "'mine' is not a rig design", "ribs, rim_m, frame_length_m, style"]),
    ("design,cd\na.1,1.4\n", ["{results}", "--omega", "-150rad/s"], ["--omega '-150rad/s': must be positive"]),
    ("design,cd\na.1,1.4\n", ["{results}", "--omega", "150", "--tail-radius", "1cm"],
     ["--tail-radius", "design a.1", "across the rotation axis"]),
    ("design,cd\na.1,1.4\n", ["{results}", "--omega", "150", "--count", "0"], ["--count", "got 0"]),
    ("design,cd\na.1,1.4\n", ["{results}", "--omega", "150", "--metric", "tau_best"], ["--metric", "'tau_best'"]),
    ("design,cd\na.1,1.4\n", ["{results}", "--omega", "150", "--measured", "none.csv"],
     ["--measured 'none.csv': no such file"]),
    ("design,cd\na.1,1.4\n", ["{results}", "--omega", "150", "--measured", "{results}"],
     ["--measured:", "lacks the required column(s) torque_Nm"]),
    ("design,cd\na.1,1.4\n", ["{results}", "--omega", "150", "--measured", "{results}", "--measured-rig"],
     ["--measured-rig", "at most one"]),
    ("design,cd\na.1,1.4\n", ["{results}", "--pendulum-moment", "48mNm"], ["--omega", "required"]),
    ("design,cd,cd_uncertainty\na.1,1.4,-0.1\n", ["{results}", "--omega", "150"],
     ["RESULTS:", ":2:", "design a.1", "must not be negative, got -0.1"]),
    ("design,cd,cd_uncertainty\na.1,,0.1\n", ["{results}", "--omega", "150"],
     ["RESULTS:", ":2:", "design a.1", "no C_d"]),
    ("design,cd,cd_uncertainty\na.1,1.4,lots\n", ["{results}", "--omega", "150"],
     ["RESULTS:", ":2:", "cd_uncertainty 'lots'"]),
])
def test_bad_input_is_one_line_naming_the_option(tmp_path, capsys, make, args, fragments):
    results = tmp_path / "results.csv"
    if make is not None:
        results.write_text(make)
    args = [a.replace("{results}", str(results)) for a in args]
    line = run_error(capsys, ["rank", *args, "--out", str(tmp_path / "out")])
    for fragment in fragments:
        assert fragment in line, line
    assert not (tmp_path / "out").exists(), "nothing is written for bad input"


# --------------------------------------------------------------------------- a real CFD results folder

#: A coarse mesh and a short run: the stopping rule cannot be met, the cap ends it.
QUICK = {"max_iterations": 20, "cd_rule_start": 5, "cd_window": 5, "cd_tolerance": 1e-12,
         "surface_level": 2, "wake_level": 2}


@pytest.fixture(scope="module")
def cfd_folder(designs, tmp_path_factory):
    """Cases of a.2 and e.1, run with OpenFOAM, and c.1, written but not run."""
    from cfd_cases.runner import run_case
    from cfd_cases.spec import CfdCaseSpec, preset
    from cfd_cases.writer import write_case
    from drag_inducers.build import build_di_set

    root = tmp_path_factory.mktemp("cfd-results")
    outcomes = {}
    for name in ("a.2", "e.1", "c.1"):
        built = build_di_set(designs[name])
        spec = CfdCaseSpec(name, built.record["reference_area_m2"], built.record["reference_length_m"],
                           mesh=preset("ci", **QUICK), preset_name="ci", design=built.record)
        case = write_case(spec, built.parts["di"], root / name)
        if name != "c.1":
            outcomes[name] = run_case(case, n_procs=1)
    return root, outcomes


@pytest.mark.skipif(shutil.which("simpleFoam") is None, reason="OpenFOAM is not installed (scripts/setup.sh)")
def test_cfd_results_folder(cfd_folder, tmp_path, capsys):
    from cfd_cases.results import case_result

    root, outcomes = cfd_folder
    for name, outcome in outcomes.items():
        assert outcome.status == "not_converged", (name, outcome.reason)
    record = run_json(capsys, ["rank", root, "--omega", "150rad/s", "--out", tmp_path, "--measured-rig"])
    rows = {r["design"]: r for r in record["ranking"]["rows"]}
    assert list(rows) == ["a.2", "e.1", "c.1"]
    for name in ("a.2", "e.1"):
        row = rows[name]
        assert row["status"] == "not_converged" and row["cd_source"] == "cfd (ci preset)"
        result = case_result(root / name)
        assert row["cd"] == result["cd"]
        assert 0.5 < row["cd"] < 3.0
        # The case's uncertainty (the ci preset's band with its window scatter) carried to the torque.
        assert row["cd_uncertainty"] == result["cd_uncertainty"] > 0
        assert row["cd_uncertainty_source"] == result["cd_uncertainty_source"]
        assert row["cd_uncertainty_source"].startswith("preset ci")
        assert row["torque_uncertainty_Nm"] == pytest.approx(row["tau_amv_Nm"] * row["cd_uncertainty"] / row["cd"],
                                                             rel=1e-12)
        assert row["not_separated_count"] in (0, 1)
        assert row["reference_area_m2"] == pytest.approx(row["frontal_area_m2"], rel=1e-12)
    assert rows["a.2"]["rank"] == 1 and rows["e.1"]["rank"] == 2
    assert rows["c.1"]["status"] == "pending" and rows["c.1"]["rank"] is None and rows["c.1"]["tau_amv_Nm"] is None
    assert record["ranking"]["not_ranked"] == ["c.1"]
    assert record["ranking"]["agreement"]["designs"] == ["a.2", "e.1"]
    assert record["ranking"]["agreement"]["pairs_with_uncertainty"] == 1
    assert record["ranking"]["agreement"]["not_separated_pairs"] == rows["a.2"]["not_separated_count"]
    assert rows["c.1"]["cd_uncertainty"] is None and rows["c.1"]["not_separated_count"] is None
    lines = (tmp_path / "ranking.csv").read_text().splitlines()
    assert lines[0] == HEADER and lines[-1].startswith("c.1,pending,")
