"""The study pipeline: one file to ranked designs, gears, sliced prints and a report.

The stages run for real: cvxpy, manifold3d, PrusaSlicer and (for the CFD
tests) OpenFOAM.  The studies are small so that the module stays within a
couple of minutes on two cores.
"""

import csv
import json
import math
import os
import re
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from aerotail.study import StudyProgress, run_study
from drag_inducers.rig import CATALOGUE_CD
from aerotail.studyfile import load_study

ROOT = Path(__file__).resolve().parents[2]

MINI = """
name = "mini study"

[[design]]
name = "c2"
ribs = 3
film = "dome"
style = 2

[[design]]
name = "a1"
ribs = 2
film = "semi-cylinder"
arch = "short"
style = 1

[[design]]
name = "bad"
ribs = 3
film = "semi-cylinder"

[cfd]
run = false
cd = { "a1" = 1.38 }

[measured]
torques = { "c2" = "15.46mNm", "a1" = "24.98mNm" }

[gears]
g0 = 1.96
slope = "0.306/rad"
centre_distance = "3cm"
teeth = 20
pressure_angle = "14.5deg"
thickness = "6mm"
bore = "hex:5.5mm"

[prints]
material = "pla"
slice = true
pinion = { teeth = 12, module = "1.5mm", rack_teeth = 10 }
"""

RANKING_COLUMNS = ["design", "status", "frontal_area_m2", "cd", "cd_source", "tau_point_Nm",
                   "tau_distributed_Nm", "tau_amv_Nm", "max_balance_angle_deg", "rank", "cd_uncertainty",
                   "cd_uncertainty_source", "torque_uncertainty_Nm", "not_separated_count", "not_separated_from",
                   "tau_cfd_Nm", "tau_cfd_uncertainty_Nm", "tau_cfd_di_Nm", "tau_cfd_rod_hub_Nm", "cfd_status"]
MANIFEST_KEYS = {"part", "file", "material", "volume_m3", "mass_kg", "bbox_mm", "watertight",
                 "sliced", "print_time_s", "filament_g"}
needs_slicer = pytest.mark.skipif(shutil.which("prusa-slicer") is None,
                                  reason="needs PrusaSlicer (apt-get install prusa-slicer)")


class Recorder(StudyProgress):
    def __init__(self):
        self.steps = []

    def step(self, description):
        self.steps.append(description)


def write_study(folder: Path, text: str) -> Path:
    path = folder / "study.toml"
    path.write_text(text)
    return path


@pytest.fixture(scope="module")
def mini(tmp_path_factory):
    folder = tmp_path_factory.mktemp("mini")
    spec = load_study(write_study(folder, MINI))
    out = folder / "out"
    first = Recorder()
    summary = run_study(spec, out, preview=False, progress=first)
    return spec, out, summary, first


def read_ranking(out: Path) -> list[dict]:
    with open(out / "ranking.csv", newline="") as handle:
        return list(csv.DictReader(handle))


@needs_slicer
def test_the_study_folder_has_the_promised_layout(mini):
    _, out, summary, _ = mini
    for name in ("report.html", "report.md", "ranking.csv", "ranking.json", "ranking.png",
                 "study.json", "frame_optimisation.json", "prints/manifest.json",
                 "gears/mesh_check.json", "gears/driving.stl", "gears/driven.stl"):
        assert (out / name).is_file(), name
    for design in ("c2", "a1"):
        assert (out / "designs" / design / "design.json").is_file()
    assert (out / "designs" / "bad" / "error.txt").is_file()
    on_disk = json.loads((out / "study.json").read_text())
    assert on_disk["ranking"]["rows"] == json.loads(json.dumps(summary["ranking"]["rows"]))


@needs_slicer
def test_ranking_csv_has_every_design_and_the_failed_one_unranked(mini):
    _, out, summary, _ = mini
    with open(out / "ranking.csv", newline="") as handle:
        header = next(csv.reader(handle))
    assert header == RANKING_COLUMNS
    rows = {r["design"]: r for r in read_ranking(out)}
    assert set(rows) == {"c2", "a1", "bad"}
    assert rows["bad"]["status"] == "failed" and rows["bad"]["rank"] == ""
    assert rows["bad"]["tau_point_Nm"] == ""
    # No CFD here: the supplied C_d for a1, the catalogue's dome value for c2,
    # each labelled with its source.
    assert float(rows["a1"]["cd"]) == pytest.approx(1.38)
    assert "supplied" in rows["a1"]["cd_source"]
    assert float(rows["c2"]["cd"]) == pytest.approx(CATALOGUE_CD["dome"])
    assert "catalogue" in rows["c2"]["cd_source"]
    # Catalogue and supplied C_d have no stated uncertainty: neither separated nor not.
    for name in ("a1", "c2"):
        assert rows[name]["cd_uncertainty"] == rows[name]["torque_uncertainty_Nm"] == ""
        assert rows[name]["not_separated_count"] == rows[name]["not_separated_from"] == ""
    ranks = sorted(int(r["rank"]) for r in rows.values() if r["rank"])
    assert ranks == [1, 2]
    assert any("bad" in w and "not ranked" in w for w in summary["warnings"])


@needs_slicer
def test_measured_torques_give_effective_cd_and_the_comparison(mini):
    _, _, summary, _ = mini
    rows = {r["design"]: r for r in summary["ranking"]["rows"]}
    # C_dE inverts the point model: the point torque at C_dE is the measurement.
    c2 = rows["c2"]
    assert c2["measured_torque_Nm"] == pytest.approx(15.46e-3)
    assert c2["tau_point_Nm"] * c2["cd_effective"] / c2["cd"] == pytest.approx(15.46e-3, rel=1e-9)
    agreement = summary["ranking"]["agreement"]
    assert agreement is not None and "measured" in agreement["text"]


@needs_slicer
def test_every_print_part_is_in_the_manifest_and_sliced(mini):
    _, out, summary, _ = mini
    manifest = json.loads((out / "prints" / "manifest.json").read_text())
    names = [p["part"] for p in manifest["parts"]]
    # c2 and a1: frame, mould, tail each; the gear pair's two bodies; the
    # leg's pinion and rack.
    assert len(names) == 10, names
    assert {"gear-driving", "gear-driven", "leg-pinion", "leg-rack"} <= set(names)
    for part in manifest["parts"]:
        assert MANIFEST_KEYS <= set(part), part["part"]
        assert part["watertight"] is True
        assert part["sliced"] is True, (part["part"], part.get("problems"))
        assert part["print_time_s"] > 0 and part["filament_g"] > 0
        assert (out / "prints" / part["file"]).is_file()
        # Millimetres at the print boundary: every part is a few mm to ~20 cm.
        assert 0.5 < max(part["bbox_mm"]) < 250, part["bbox_mm"]
    assert summary["prints"]["parts"][0]["file"].startswith("prints/")


@needs_slicer
def test_the_gear_pair_of_the_study_meshes(mini):
    _, out, summary, _ = mini
    gears = summary["gears"]
    assert gears["status"] == "meshes"
    assert gears["working_range_rad"][0] == pytest.approx(0.0, abs=1e-9)
    assert 4.8 < gears["working_range_rad"][1] < 5.08
    for picture in gears["pictures"].values():
        assert (out / picture).is_file()
    # The print material's fit clearance (PLA 0.2 mm) opens the bore.
    check = json.loads((out / "gears" / "mesh_check.json").read_text())
    assert check["design"]["bore_clearance_m"] == pytest.approx(0.2e-3)
    # The teeth rated under the leg's spring (100 g, 1 m, 0.2 m: 0.312 N m
    # at full charge) in PLA, and the stroke with the designed and as-cut ratio.
    strength = gears["strength"]
    assert strength["status"] == "rated" and strength["material"] == "pla"
    assert strength["torque"]["full_torque_N_m"] == pytest.approx(0.9810 * 2 / (2 * math.pi), rel=1e-3)
    assert 1.0 < strength["min_safety_factor"] < 20.0
    assert strength["max_stress_Pa"] * strength["min_safety_factor"] == pytest.approx(
        strength["allowable_stress_Pa"], rel=1e-9)
    assert (out / strength["picture"]).is_file()
    on_file = json.loads((out / strength["file"]).read_text())
    assert on_file["min_safety_factor"] == pytest.approx(strength["min_safety_factor"])
    stroke = gears["stroke"]
    assert stroke["status"] == "simulated"
    assert stroke["as_cut"]["liftoff"] == "at the end of the working range"
    # The teeth stop at 285 deg of the 360 deg turn: the as-cut jump is lower,
    # and that is the working range's doing, not the cut ratio's.
    assert stroke["as_cut"]["jump_height_m"] < stroke["ideal"]["jump_height_m"]
    assert abs(stroke["difference"]["from_as_cut_ratio"]["jump_height_rel"]) < 0.005
    assert gears.get("choice") is None and not (out / "gears" / "choose").exists()
    report = (out / "report.md").read_text()
    assert "### Tooth strength" in report and "### The stroke" in report


@needs_slicer
def test_a_rerun_does_only_stale_work(mini):
    spec, out, summary, first = mini
    assert any("c2 built" in s for s in first.steps)
    again = Recorder()
    before = (out / "prints" / "manifest.json").stat().st_mtime_ns
    started = time.perf_counter()
    second = run_study(spec, out, preview=False, progress=again)
    elapsed = time.perf_counter() - started
    assert any("c2 current" in s for s in again.steps) and not any("built" in s for s in again.steps)
    assert (out / "prints" / "manifest.json").stat().st_mtime_ns == before
    assert second["ranking"]["rows"] == summary["ranking"]["rows"]
    # Nothing is rebuilt, so no print part is handed to the slicer again.
    assert any(s.startswith("part c2-") for s in first.steps)
    assert not any(s.startswith("part ") for s in again.steps)
    assert elapsed < summary["timing"]["prints"] + summary["timing"]["designs"]


def _strip(summary: dict) -> dict:
    """The results of a summary, without timings and paths that differ between runs."""
    keep = json.loads(json.dumps(summary))
    for key in ("timing", "report", "out_dir"):
        keep.pop(key, None)
    keep["study"].pop("source", None)
    keep["study"]["inputs"].pop("source", None)
    return keep


@needs_slicer
def test_a_study_killed_at_any_moment_resumes_to_the_same_results(mini, tmp_path):
    spec, out, summary, _ = mini
    study = write_study(tmp_path, MINI)
    killed = tmp_path / "killed"
    command = [sys.executable, "-m", "aerotail.cli", "study", "run", str(study), "--out",
               str(killed), "--no-preview", "--json"]
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    # Kill (SIGKILL, no clean-up) at three moments: while designs are built,
    # while the gears are cut, while parts are sliced.
    for delay in (4.0, 10.0, 17.0):
        process = subprocess.Popen(command, cwd=ROOT, env=env, stdout=subprocess.DEVNULL,
                                   stderr=subprocess.DEVNULL)
        time.sleep(delay)
        if process.poll() is None:
            process.send_signal(signal.SIGKILL)
        process.wait(timeout=60)
    finished = subprocess.run(command, cwd=ROOT, env=env, capture_output=True, text=True,
                              timeout=600)
    assert finished.returncode == 0, finished.stderr
    resumed = json.loads((killed / "study.json").read_text())
    assert _strip(resumed)["ranking"] == _strip(summary)["ranking"]
    assert _strip(resumed)["gears"] == _strip(summary)["gears"]
    assert (read_ranking(killed) == read_ranking(out))
    mine = json.loads((killed / "prints" / "manifest.json").read_text())["parts"]
    theirs = json.loads((out / "prints" / "manifest.json").read_text())["parts"]
    fields = ("part", "volume_m3", "mass_kg", "bbox_mm", "sliced")
    assert [{k: p[k] for k in fields} for p in mine] == [{k: p[k] for k in fields} for p in theirs]
    # PrusaSlicer slices on several threads and its estimates of one and the
    # same STL differ by a second now and then (seen: 293 s against 294 s), so
    # those two are compared to a second and a hundredth of a gram per 5 g.
    for a, b in zip(mine, theirs):
        assert abs(a["print_time_s"] - b["print_time_s"]) <= max(2.0, 0.005 * b["print_time_s"]), a["part"]
        assert abs(a["filament_g"] - b["filament_g"]) <= max(0.02, 0.005 * b["filament_g"]), a["part"]


@needs_slicer
def test_a_study_run_into_a_log_writes_a_line_per_finished_item(mini, tmp_path):
    """stderr to a file is no terminal: plain lines instead of bars; --json keeps it quiet."""
    _, out, _, _ = mini
    copy = tmp_path / "out"
    shutil.copytree(out, copy)
    study = write_study(tmp_path, MINI)
    command = [sys.executable, "-m", "aerotail.cli", "study", "run", str(study), "--out", str(copy),
               "--no-preview"]
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    with open(tmp_path / "study.log", "w") as log:
        finished = subprocess.run(command, cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=log,
                                  text=True, timeout=600)
    lines = (tmp_path / "study.log").read_text().splitlines()
    assert finished.returncode == 0, lines
    assert all(re.match(r"aerotail: \[ *\d+\.\d s\] \S", line) for line in lines), lines
    text = [line.split("] ", 1)[1] for line in lines]
    assert text[0].startswith("frame optimisation done: best n = ")
    assert "design c2 current" in text and "design a1 current" in text
    assert any(t.startswith("design bad failed: ") for t in text)
    assert any(t.startswith("gear pair meshes, working range ") for t in text)
    assert text[-1].startswith("report written: ")
    assert "report:" in finished.stdout  # the human summary still goes to stdout
    quiet = subprocess.run(command + ["--json"], cwd=ROOT, env=env, capture_output=True, text=True,
                           timeout=600)
    assert quiet.returncode == 0 and quiet.stderr == ""
    assert json.loads(quiet.stdout)["ranking"]["rows"]


def test_a_study_without_designs_that_build_still_reports(tmp_path):
    text = ("name = 'hopeless'\n[[design]]\nname = 'x'\nribs = 4\nfilm = 'semi-cylinder'\n"
            "[cfd]\nrun = false\n[prints]\nslice = false\n")
    spec = load_study(write_study(tmp_path, text))
    summary = run_study(spec, tmp_path / "out", preview=False)
    assert summary["designs"][0]["status"] == "failed"
    assert summary["ranking"]["rows"][0]["status"] == "failed"
    assert summary["ranking"]["plot"] is None
    assert (tmp_path / "out" / "report.html").is_file()


needs_openfoam = pytest.mark.skipif(shutil.which("simpleFoam") is None,
                                    reason="needs OpenFOAM (apt-get install openfoam)")

CFD_STUDY = """
name = "cfd study"

[[design]]
name = "e1"
ribs = 5
film = "dome"
style = 1

[[design]]
name = "d2"
ribs = 4
film = "dome"
style = 2

[cfd]
run = true
np = 1
set = { max_iterations = 20, cd_rule_start = 5, cd_window = 5, cd_tolerance = 1e-12, surface_level = 2, wake_level = 2 }

[prints]
run = false
"""


@needs_openfoam
def test_cfd_cases_run_and_a_broken_case_is_reported_failed(tmp_path):
    spec = load_study(write_study(tmp_path, CFD_STUDY))
    out = tmp_path / "out"
    summary = run_study(spec, out, preview=False)
    cases = {c["design"]: c for c in summary["cfd"]["cases"]}
    assert summary["cfd"]["available"] is True
    for name in ("e1", "d2"):
        assert cases[name]["status"] == "not_converged"   # 20 iterations, by design
        assert 0.3 < cases[name]["cd"] < 5.0
        assert (out / cases[name]["case"] / "case.json").is_file()
    rows = {r["design"]: r for r in read_ranking(out)}
    assert rows["e1"]["cd_source"].startswith("cfd (ci preset")
    assert float(rows["e1"]["cd"]) == pytest.approx(cases["e1"]["cd"])
    # Each CFD C_d carries its uncertainty into the ranking, and the pair is marked.
    assert float(rows["e1"]["cd_uncertainty"]) == pytest.approx(cases["e1"]["cd_uncertainty"])
    assert rows["e1"]["cd_uncertainty_source"] == cases["e1"]["cd_uncertainty_source"]
    assert rows["e1"]["cd_uncertainty_source"].startswith("preset ci")
    assert rows["e1"]["not_separated_count"] in ("0", "1")
    assert summary["ranking"]["separation"]["designs_with_uncertainty"] == 2

    # Break d2's case on purpose: its body file no longer holds a surface.
    body = next((out / "cases" / "d2" / "constant" / "triSurface").glob("*.stl"))
    body.write_text("solid broken\nendsolid broken\n")
    again = run_study(spec, out, preview=False)
    cases = {c["design"]: c for c in again["cfd"]["cases"]}
    assert cases["d2"]["status"] == "failed"
    assert cases["d2"]["reason"]
    assert cases["e1"]["status"] == "not_converged"    # untouched, not rerun
    rows = {r["design"]: r for r in read_ranking(out)}
    assert rows["d2"]["status"] == "failed" and rows["d2"]["rank"] == ""
    assert rows["e1"]["rank"] == "1"
    assert any("d2" in w and "failed" in w for w in again["warnings"])
    report = (out / "report.html").read_text()
    assert "d2" in report and "FAILED" in report.upper()


def test_the_study_command_refuses_a_bad_file_in_one_line(tmp_path):
    study = write_study(tmp_path, "rig_designs = true\n[limits]\nframe_lenght = '12cm'\n")
    result = subprocess.run([sys.executable, "-m", "aerotail.cli", "study", "run", str(study),
                             "--out", str(tmp_path / "out")], cwd=ROOT, capture_output=True,
                            text=True, env={**os.environ, "PYTHONPATH": str(ROOT)}, timeout=120)
    assert result.returncode == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("aerotail: error: ")
    assert "frame_lenght" in lines[0]
    assert not (tmp_path / "out").exists()


def test_rig_designs_under_impossible_limits_fail_with_their_reason(tmp_path):
    text = ("rig_designs = true\n[limits]\nmin_rim = '9cm'\n[cfd]\nrun = false\n"
            "[prints]\nrun = false\n")
    spec = load_study(write_study(tmp_path, text))
    summary = run_study(spec, tmp_path / "out", preview=False)
    assert [d["status"] for d in summary["designs"]] == ["failed"] * 10
    assert all("no feasible optimal frame" in d["error"] for d in summary["designs"])
    assert all(r["rank"] is None for r in summary["ranking"]["rows"])
    assert len(summary["warnings"]) >= 10


# --------------------------------------------------------------------------- a study of tail cases

from cfd_cases.runner import openfoam_available  # noqa: E402

_TAIL_AVAILABLE, _TAIL_NOTE = openfoam_available(1)
needs_openfoam_tail = pytest.mark.skipif(not _TAIL_AVAILABLE and not os.environ.get("CI"), reason=_TAIL_NOTE)

#: One design's tail spinning in still air on a coarse mesh (base cells of
#: D/1.5, the zone at D/6, the walls at D/12) for 30 iterations: the torque
#: rule cannot be met, the cap ends it; about 10 s on one core.
TAIL_STUDY = """
name = "tail study"

[[design]]
name = "a1"
ribs = 2
film = "semi-cylinder"
arch = "short"
style = 1

[operating]
metric = "tau_cfd"

[cfd]
mode = "tail"
np = 1
[cfd.set]
max_iterations = 30
cd_rule_start = 5
cd_window = 5
cd_tolerance = 1e-12
base_cells_per_length = 1.5
wake_level = 2

[measured]
torques = { "a1" = "24.98mNm" }

[prints]
run = false
"""


@needs_openfoam_tail
def test_a_tail_study_runs_its_tail_case_ranks_by_it_and_reports_it(tmp_path):
    from cfd_cases.rotor_results import rotor_result

    spec = load_study(write_study(tmp_path, TAIL_STUDY))
    out = tmp_path / "out"
    summary = run_study(spec, out, preview=False)
    cfd = summary["cfd"]
    assert cfd["mode"] == "tail" and cfd["cases"] == [] and not (out / "cases").exists()
    (entry,) = cfd["tail_cases"]
    case = out / "tail-cases" / "a1"
    assert entry["case"] == "tail-cases/a1" and json.loads((case / "case.json").read_text())["kind"] == (
        "aerotail-cfd-rotor-case")
    assert entry["status"] == "not_converged"       # 30 iterations, by design
    result = rotor_result(case)
    assert entry["torque_Nm"] == result["torque_Nm"] > 0
    assert entry["parts"]["di"] + entry["parts"]["rod_hub"] == pytest.approx(entry["torque_Nm"], rel=1e-6)
    assert entry["omega_rad_per_s"] == 150.0 and entry["di_radius_m"] == pytest.approx(0.05) and entry["di_count"] == 2
    assert entry["pictures"] == ["tail-cases/a1/plots/velocity_rotation_plane.png",
                                 "tail-cases/a1/plots/velocity_across_di.png"]
    for rel in entry["pictures"]:
        assert (out / rel).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    # Ranked by the tail's CFD torque, the models on the catalogue C_d beside it.
    (row,) = read_ranking(out)
    assert row["rank"] == "1" and float(row["tau_cfd_Nm"]) == entry["torque_Nm"]
    assert row["cfd_status"] == "not_converged" and "catalogue" in row["cd_source"] and row["tau_amv_Nm"]
    ranked = summary["ranking"]["rows"][0]
    assert ranked["error_cfd"] == pytest.approx(entry["torque_Nm"] / 24.98e-3 - 1, rel=1e-12)
    assert any("tail case a1 stopped at the iteration cap" in w for w in summary["warnings"])
    report = (out / "report.html").read_text()
    for fragment in ("Spinning tail", "a1: velocity in the plane of rotation", "a1: velocity across a DI",
                     "The spinning tail against the measurement", "rod and hub (mN m)", "τ CFD (spinning tail)"):
        assert fragment in report, fragment
    markdown = (out / "report.md").read_text()
    assert "tail-cases/a1/plots/velocity_across_di.png" in markdown
    # A second run keeps the finished case and its pictures.
    status = (case / "status.json").read_bytes()
    drawn = (case / "plots" / "velocity_across_di.png").stat().st_mtime_ns
    again = run_study(spec, out, preview=False)
    assert (case / "status.json").read_bytes() == status
    assert (case / "plots" / "velocity_across_di.png").stat().st_mtime_ns == drawn
    assert again["cfd"]["tail_cases"][0]["torque_Nm"] == entry["torque_Nm"]


def test_a_study_writes_step_and_3mf_beside_its_stls_when_asked(tmp_path):
    text = ("name = 'cad'\n[[design]]\nname = 'c2'\nribs = 3\nfilm = 'dome'\nstyle = 2\n"
            "[cfd]\nrun = false\n[prints]\nslice = false\nformats = ['step', '3mf']\n")
    summary = run_study(load_study(write_study(tmp_path, text)), tmp_path / "out", preview=False)
    prints = summary["prints"]
    assert prints["formats"] == ["stl", "step", "3mf"]
    for part in prints["parts"]:
        formats = [f["format"] for f in part["files"]]
        assert formats == ["stl", "step", "3mf"], part["part"]
        for f in part["files"]:
            assert f["file"] == f"prints/{part['part']}.{f['format']}"
            assert (tmp_path / "out" / f["file"]).stat().st_size > 0


def test_gears_choose_runs_the_gear_search_and_reports_its_pair_beside_the_published(tmp_path):
    text = ("name = 'gear search'\n[[design]]\nname = 'c2'\nribs = 3\nfilm = 'dome'\nstyle = 2\n"
            "[cfd]\nrun = false\n[prints]\nrun = false\n"
            "[gears]\ng0 = 1.96\nslope = '0.306/rad'\ncentre_distance = '3cm'\nteeth = 20\n"
            "pressure_angle = '14.5deg'\nthickness = '6mm'\nbore = 'hex:5.5mm'\nchoose = true\ntrials = 3\n")
    out = tmp_path / "out"
    summary = run_study(load_study(write_study(tmp_path, text)), out, preview=False)
    gears = summary["gears"]
    choice = gears["choice"]
    assert choice["kind"] == "search" and choice["trials"] == 3
    rows = list(csv.DictReader((out / choice["table"]).open()))
    assert len(rows) == 3 and sum(r["verdict"] == "feasible" for r in rows) == choice["feasible"]
    published = choice["published"]
    # The published pair as the study's settings give it: 0.765 m as cut of 0.799 m designed.
    assert published["jump_as_cut_m"] == pytest.approx(0.765, abs=0.002)
    assert published["jump_designed_m"] == pytest.approx(0.799, abs=0.002)
    if choice["feasible"]:
        chosen = choice["chosen"]
        assert chosen["min_safety_factor"] >= 2.0 * (1 - 1e-3)
        assert chosen["centre_distance_m"] <= 0.03 + 1e-12 and chosen["face_width_m"] <= 0.006 + 1e-12
        # The study's pair is the search's best, and its own stroke says the same jump.
        assert gears["stroke"]["as_cut"]["jump_height_m"] == pytest.approx(chosen["jump_as_cut_m"], rel=1e-9)
        assert chosen["jump_as_cut_m"] == pytest.approx(choice["best"]["jump_as_cut_m"], rel=1e-9)
        assert (out / choice["picture"]).is_file()
        report = (out / "report.md").read_text()
        assert "| chosen by the search |" in report and "| the study's settings |" in report
    else:
        assert gears["status"] == "failed" and "found no pair" in gears["reason"]
