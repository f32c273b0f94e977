"""The cfd commands end to end: case from a design or an STL, run, forces; bad input."""

import json
import math
import subprocess
import sys

import pytest
from foamlib import FoamFile

from cfd_cases.results import largest_residual
from cfd_cases.spec import PRESET_CD_UNCERTAINTY, PRESETS, CfdCaseSpec, model_cd_error, preset
from cfd_cases.symmetry import symmetry_of
from cfd_cases.writer import write_case
from drag_inducers.build import ShapeDesign, build_shape_set

# A short run whose stopping rule cannot be met: the iteration cap ends it.
QUICK = ["--set", "max_iterations=40", "--set", "cd_rule_start=5", "--set", "cd_window=10",
         "--set", "cd_tolerance=1e-12"]


def aerotail(*args, timeout=600):
    return subprocess.run([sys.executable, "-m", "aerotail.cli", *map(str, args)], capture_output=True,
                          text=True, timeout=timeout)


@pytest.fixture(scope="module")
def plate_design(tmp_path_factory):
    out = tmp_path_factory.mktemp("plate")
    done = aerotail("di", "shape", "plate", "--perimeter", "8cm", "--out", out, "--no-preview")
    assert done.returncode == 0, done.stderr
    return out


def test_case_run_and_forces_from_a_design(plate_design, tmp_path):
    case = tmp_path / "plate-case"
    made = aerotail("cfd", "case", "--design", plate_design / "design.json", "--speed", "16m/s",
                    "--preset", "ci", *QUICK, "--out", case, "--json")
    assert made.returncode == 0, made.stderr
    record = json.loads(made.stdout)
    assert record["frontal_area_m2"] == pytest.approx(4e-4)
    assert record["mesh"]["max_iterations"] == 40
    ran = aerotail("cfd", "run", case, "--np", "1", "--json")
    assert ran.returncode == 0, ran.stderr
    (result,) = json.loads(ran.stdout)["cases"]
    assert result["status"] == "not_converged"
    assert result["iterations"] == 40 and result["cells"] > 1000 and result["mesh_ok"]
    # The latest initial residual of every solved field, and the ceiling they were held to.
    assert set(result["residuals"]) == {"Ux", "Uy", "Uz", "p", "k", "omega"}  # the presets' k-omega SST
    assert all(0 < level < 1 for level in result["residuals"].values())
    assert result["residual_ceiling"] == PRESETS["ci"].residual_ceiling
    forces = json.loads(aerotail("cfd", "forces", case, "--json").stdout)
    assert forces["cd"] == pytest.approx(result["cd"])
    # The ci preset's band, the model's error and the window scatter, in quadrature; the case
    # overrides the stopping rule, and the source says so.
    band, model = PRESET_CD_UNCERTAINTY["ci"], model_cd_error(preset("ci"))
    assert forces["cd_uncertainty"] == pytest.approx(math.hypot(band * forces["cd"], model * forces["cd"],
                                                                forces["cd_window_std"]))
    assert forces["cd_uncertainty_source"].startswith("preset ci (the case overrides max_iterations")
    assert result["cd_uncertainty"] == forces["cd_uncertainty"]
    human = aerotail("cfd", "forces", case)
    assert human.returncode == 0, human.stderr
    assert f"C_d {forces['cd']:.4g} ± {forces['cd_uncertainty']:.2g} (preset ci" in human.stdout
    assert (case / "plots" / "convergence.png").is_file()
    again = json.loads(aerotail("cfd", "run", case, "--json").stdout)["cases"][0]
    assert again["skipped"]
    # Into a log (stderr no terminal): one line for the case, how it ended.
    logged = aerotail("cfd", "run", case)
    assert logged.returncode == 0, logged.stderr
    (line,) = logged.stderr.splitlines()
    assert line.startswith("aerotail: [")
    # With its largest residual and why it did not converge.
    assert result["reason"].startswith("stopped at the iteration cap of 40: C_d not settled (0 of 2 windows in a "
                                       "row within the tolerance ")
    assert line.endswith(f"] case plate-case not converged: C_d {result['cd']:.4g}, 40 iterations, "
                         f"{result['cells']:,} cells, {result['wall_time_s']:.0f} s, "
                         f"largest residual {largest_residual(result)}; {result['reason']} "
                         f"(finished before with the same inputs, not rerun)")


def test_help_states_the_presets_symmetry_default():
    shown = aerotail("cfd", "case", "--help")
    assert shown.returncode == 0, shown.stderr
    text = " ".join(shown.stdout.split())
    (default,) = {mesh.symmetry for mesh in PRESETS.values()}
    assert f"(default: the preset's, {default})." in text and default == "auto"


@pytest.mark.parametrize("shape, perimeter", [("hemisphere", "12cm"), ("plate", "8cm")])
def test_the_cli_builds_the_case_the_body_in_memory_gives(tmp_path, shape, perimeter):
    """di shape, then cfd case --design (the body read back from its STL): the same
    mirror planes, cut, Aref and factor as the case written from the body in memory."""
    made = aerotail("di", "shape", shape, "--perimeter", perimeter, "--out", tmp_path / "d", "--no-preview")
    assert made.returncode == 0, made.stderr
    case = aerotail("cfd", "case", "--design", tmp_path / "d" / "design.json", "--out", tmp_path / "c")
    assert case.returncode == 0, case.stderr
    built = build_shape_set(ShapeDesign(shape, perimeter_m=float(perimeter.removesuffix("cm")) / 100))
    record = built.record
    memory = write_case(CfdCaseSpec(shape, record["frontal_area_m2"], record["reference_length_m"], mesh=preset("ci"),
                                    design=record), built.parts["di"], tmp_path / "m")
    symmetry = symmetry_of(built.parts["di"], "auto")
    assert symmetry.planes == ("x", "y") and symmetry.factor == 4
    cli, mem = (json.loads((folder / "case.json").read_text()) for folder in (tmp_path / "c", memory))
    cut = {name: {k: v for k, v in case["symmetry"].items() if k != "centre_m"} for name, case in
           (("cli", cli), ("mem", mem))}
    assert cut["cli"] == cut["mem"] == {"planes": ["x", "y"], "factor": 4, "body_turned_deg": 0.0}
    # The centroids differ by the STL's rounding only (float32 in mm).
    assert cli["symmetry"]["centre_m"] == pytest.approx(mem["symmetry"]["centre_m"], abs=1e-9)
    assert cli["tunnel"]["cells"] == mem["tunnel"]["cells"]
    arefs = [FoamFile(folder / "system" / "controlDict")["functions"]["forceCoeffs"]["Aref"]
             for folder in (tmp_path / "c", memory)]
    assert arefs == pytest.approx([record["frontal_area_m2"] / 4] * 2, rel=1e-9)


def test_case_from_an_stl_checks_units(plate_design, tmp_path):
    stl = plate_design / "di.stl"
    ok = aerotail("cfd", "case", "--stl", stl, "--stl-unit", "mm", "--frontal-area", "4cm2",
                  "--ref-length", "20mm", "--out", tmp_path / "ok")
    assert ok.returncode == 0, ok.stderr
    wrong = aerotail("cfd", "case", "--stl", stl, "--stl-unit", "m", "--frontal-area", "4cm2",
                     "--ref-length", "20mm", "--out", tmp_path / "wrong")
    assert wrong.returncode == 2
    assert wrong.stderr.count("\n") == 1 and "--frontal-area" in wrong.stderr and "units" in wrong.stderr
    assert not (tmp_path / "wrong").exists()


@pytest.mark.parametrize("args, option", [
    (["--stl", "missing.stl", "--frontal-area", "4cm2", "--ref-length", "20mm"], "--stl"),
    (["--preset", "huge"], "--preset"),
    (["--set", "wake_levl=3"], "--set wake_levl"),
    (["--speed", "16kg"], "--speed"),
])
def test_bad_case_input_is_one_line(plate_design, tmp_path, args, option):
    base = [] if "--stl" in args else ["--design", plate_design / "design.json"]
    done = aerotail("cfd", "case", *base, *args, "--out", tmp_path / "c")
    assert done.returncode == 2
    assert done.stderr.count("\n") == 1 and option in done.stderr and "Traceback" not in done.stderr


def test_mesh_study_logs_each_level_and_reports_the_grid_convergence(plate_design, tmp_path):
    """Three meshes of a short plate run (real OpenFOAM): a line per finished
    level in the log, and the levels and grid-convergence record in --json."""
    case = tmp_path / "plate"
    made = aerotail("cfd", "case", "--design", plate_design / "design.json", "--preset", "ci", *QUICK,
                    "--out", case)
    assert made.returncode == 0, made.stderr
    done = aerotail("cfd", "mesh-study", case, "--levels", "3", "--ratio", "1.5", "--np", "1")
    assert done.returncode == 0, done.stderr
    lines = done.stderr.splitlines()
    assert [line.split("] ", 1)[1].split(" ", 2)[:2] for line in lines] == [
        ["level", "1"], ["level", "2"], ["level", "3"]], lines
    study = json.loads((case / "mesh_study.json").read_text())
    cells = [level["cells"] for level in study["levels"]]
    assert cells[0] > cells[1] > cells[2] > 0
    for line, level in zip(lines, study["levels"]):
        assert f"{level['cells']:,} cells" in line and level["status"].replace("_", " ") in line
    assert study["grid_convergence"] is not None
    # The finest level's uncertainty is the study's GCI if the study converged
    # monotonically, else the preset's band with the reason; a coarser level's
    # is the band (its cells differ from the preset's).
    finest = json.loads(aerotail("cfd", "forces", case, "--json").stdout)
    if study["grid_convergence"]["valid"]:
        assert finest["cd_uncertainty_source"].startswith(f"gci {case / 'mesh_study.json'}; model kOmegaSST")
        assert finest["cd_uncertainty"] == pytest.approx(
            math.hypot(study["grid_convergence"]["gci_fine"] * finest["cd"],
                       model_cd_error(preset("ci")) * finest["cd"], finest["cd_window_std"]))
    else:
        assert f"mesh study {case / 'mesh_study.json'} not used: {study['grid_convergence']['convergence']}" in \
            finest["cd_uncertainty_source"]
    coarse = json.loads(aerotail("cfd", "forces", study["levels"][1]["case"], "--json").stdout)
    assert coarse["cd_uncertainty_source"].startswith("preset ci (the case overrides base_cells_per_length")
    again = aerotail("cfd", "mesh-study", case, "--levels", "3", "--ratio", "1.5", "--json")
    assert again.returncode == 0 and again.stderr == ""
    assert [lv["cd"] for lv in json.loads(again.stdout)["levels"]] == [lv["cd"] for lv in study["levels"]]


@pytest.fixture(scope="module")
def quick_case(plate_design, tmp_path_factory):
    case = tmp_path_factory.mktemp("quick") / "c"
    written = aerotail("cfd", "case", "--design", plate_design / "design.json", *QUICK, "--out", case)
    assert written.returncode == 0, written.stderr
    return case


@pytest.mark.parametrize("floor, rule", [("0.5s", "at least 1 s"), ("25h", "at most 86400s"), ("-3s", "must be positive"),
                                         ("3kg", "")])
def test_a_stall_floor_out_of_range_is_refused_before_anything_runs(quick_case, floor, rule):
    case = quick_case
    done = aerotail("cfd", "run", case, "--stall-floor", floor)
    assert done.returncode == 2, done.stderr
    assert done.stderr.count("\n") == 1 and "--stall-floor" in done.stderr and rule in done.stderr
    assert not (case / "log.blockMesh").exists() and not (case / "status.json").exists()
