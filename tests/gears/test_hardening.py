"""Every ``aerotail gears`` command against bad input: one line, exit 2, bounded work.

Refused input is run in process through :func:`aerotail.cli.main` (as in
``test_cli_gears_build``); nearly all of it is refused before any geometry
or simulation, so each case takes milliseconds.  The few commands that must
do real work (a pair that does not mesh, a small spur gear, a coarse
stroke) run once each, the exit-3 build in a subprocess so that its status
is the one a shell sees.
"""

import errno
import json
import math
import os
import subprocess
import sys
from pathlib import Path

import pytest

import geomtools.export
from aerotail.cli import main
from cli_helpers import run_error
from gears import limits

ROOT = Path(__file__).resolve().parents[2]

PUBLISHED = ["gears", "build", "--g0", "1.96", "--slope", "0.306/rad", "--centre-distance", "3cm",
             "--teeth", "20", "--pressure-angle", "14.5deg"]
REQUIREMENTS = ["--body-mass", "100g", "--jump-height", "1m", "--stroke", "0.2m"]
SIMULATE = ["gears", "simulate", *REQUIREMENTS, "--actuator-mass", "10g", "--slope", "9.9/m"]
#: A small spur gear that cuts in a fraction of a second.
SMALL_SPUR = ["gears", "spur", "--teeth", "12", "--module", "2mm", "--bore", "round:3mm"]


def run(*args: str) -> subprocess.CompletedProcess:
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT), env.get("PYTHONPATH", "")]).rstrip(os.pathsep)
    return subprocess.run([sys.executable, "-m", "aerotail.cli", *args], cwd=ROOT, env=env,
                          capture_output=True, text=True, timeout=300)


def refused(capsys, args, option=None, *words):
    """``aerotail ARGS`` refuses with one line naming ``option`` and holding ``words``."""
    line = run_error(capsys, [str(arg) for arg in args])
    if option is not None:
        assert line.startswith(f"aerotail: error: {option}"), line
    for word in words:
        assert word in line, line
    return line


def succeeds(capsys, args) -> dict:
    status = main([str(arg) for arg in args] + ["--json"])
    captured = capsys.readouterr()
    assert status == 0, captured.err
    assert captured.err == ""
    return json.loads(captured.out)


# --------------------------------------------------------------------------- 1. output folders


@pytest.fixture(scope="module")
def failed_over_earlier_run(tmp_path_factory):
    """The six-pitch published pair (it does not mesh) built into the folder of
    an earlier run that left STLs and pictures."""
    out = tmp_path_factory.mktemp("stale") / "pair"
    out.mkdir()
    (out / "mesh_check.json").write_text("{}\n")  # the earlier run's record
    for name in ("driving.stl", "driven.stl", "pair.png", "ratio.png", "torque.png",
                 "animation.gif"):
        (out / name).write_bytes(b"from an earlier run")
    args = list(PUBLISHED)
    args[args.index("--teeth") + 1] = "6"
    proc = run(*args, "--no-pictures", "--out", str(out), "--json")
    return out, proc


def test_build_that_does_not_mesh_leaves_no_stale_parts_or_pictures(failed_over_earlier_run):
    out, proc = failed_over_earlier_run
    assert proc.returncode == 3, proc.stderr
    assert len(proc.stderr.splitlines()) == 1 and "no STLs written" in proc.stderr
    assert {path.name for path in out.iterdir()} == {
        "pitch_curves.csv", "driving_profile.csv", "driven_profile.csv", "mesh_check.json"}
    record = json.loads((out / "mesh_check.json").read_text())
    assert record["meshes"] is False
    assert set(record["files"]) == {"pitch_curves", "driving_profile", "driven_profile",
                                    "mesh_check"}


@pytest.mark.parametrize("command", [PUBLISHED, SMALL_SPUR], ids=["build", "spur"])
def test_folder_with_a_users_file_is_refused(capsys, tmp_path, command):
    out = tmp_path / "mine"
    out.mkdir()
    (out / "notes.txt").write_text("mine\n")
    refused(capsys, [*command, "--out", out], "--out", "notes.txt", "choose a new or empty folder")
    assert [path.name for path in out.iterdir()] == ["notes.txt"]


def test_spur_reuses_its_own_folder_and_drops_the_old_rack(capsys, tmp_path):
    out = tmp_path / "spur"
    first = succeeds(capsys, [*SMALL_SPUR, "--rack-teeth", "3", "--out", out])
    assert {Path(path).name for path in first["files"].values()} == {
        "profile.csv", "gear.stl", "rack_profile.csv", "rack.stl"}
    second = succeeds(capsys, [*SMALL_SPUR, "--out", out])
    assert {Path(path).name for path in second["files"].values()} == {"profile.csv", "gear.stl"}
    assert {path.name for path in out.iterdir()} == {"profile.csv", "gear.stl", "gear.json"}
    assert json.loads((out / "gear.json").read_text())["files"] == second["files"]


@pytest.mark.parametrize("command", [PUBLISHED, SMALL_SPUR], ids=["build", "spur"])
@pytest.mark.parametrize("out, words", [
    ("", "the output folder is empty"),
    ("/proc/aerotail-x", "cannot use /proc/aerotail-x as the output folder"),
    ("a" * 300, "name too long"),
], ids=["empty", "proc", "300-chars"])
def test_unusable_out_folders_are_refused_on_one_line(capsys, tmp_path, monkeypatch, command, out,
                                                      words):
    monkeypatch.chdir(tmp_path)
    refused(capsys, [*command, "--out", out], "--out", words)
    assert list(tmp_path.iterdir()) == []


def test_out_naming_a_file_is_refused(capsys, tmp_path):
    target = tmp_path / "file"
    target.write_text("x")
    refused(capsys, [*SMALL_SPUR, "--out", target], "--out")
    assert target.read_text() == "x"


def test_refused_design_leaves_no_folder_behind(capsys, tmp_path):
    # The claim comes before the build; a pair refused by the build (no
    # tooth fits above the huge hub) must not leave the folder it made.
    out = tmp_path / "deep" / "pair"
    refused(capsys, [*PUBLISHED, "--bore", "hex:25mm", "--out", out], None,
            "no driving angle can carry teeth")
    assert list(tmp_path.iterdir()) == []


# --------------------------------------------------------------------------- 2. counts


@pytest.mark.parametrize("args, option, words", [
    (["gears", "spur", "--teeth", "100000", "--module", "2mm"], "--teeth",
     ("100000 teeth are too many", f"at most {limits.MAX_SPUR_TEETH}")),
    (["gears", "spur", "--teeth", "20", "--module", "2mm", "--rack-teeth", "1000000"],
     "--rack-teeth", ("1000000 rack teeth are too many", f"at most {limits.MAX_RACK_TEETH}")),
    (["gears", "spur", "--teeth", "20", "--module", "2mm", "--rack-teeth", "200"], "--rack-teeth",
     ("1.257 m long, more than 1 m", "at most 159 teeth")),
    (["gears", "spur", "--teeth", "20", "--module", "2mm", "--rack-teeth", "-1"], "--rack-teeth",
     ("must not be negative",)),
    ([*PUBLISHED[:-4], "--teeth", "100000"], "--teeth",
     ("100000 teeth are too many", f"at most {limits.MAX_TEETH}")),
    (["gears", "build", "--g0", "0.5", "--slope", "0", "--centre-distance", "3cm", "--teeth", "60"],
     "--teeth", ("closes after 2 driving turns", "2 x 60 = 120 teeth", "at most 50 teeth")),
], ids=["spur-teeth", "rack-teeth", "rack-length", "rack-negative", "pair-teeth",
        "closed-driven-teeth"])
def test_unbounded_counts_are_refused(capsys, tmp_path, args, option, words):
    out = tmp_path / "out"
    refused(capsys, [*args, "--out", out], option, *words)
    assert not out.exists()


@pytest.mark.parametrize("command, option, text", [
    ("spur", "--teeth", f"{limits.MIN_SPUR_TEETH} to {limits.MAX_SPUR_TEETH}"),
    ("spur", "--rack-teeth", f"1 to {limits.MAX_RACK_TEETH}, the rack at most 1 m long"),
    ("spur", "--module", "0.1 mm to 50 mm"),
    ("build", "--teeth", f"{limits.MIN_TEETH} to {limits.MAX_TEETH} on either gear"),
    ("build", "--centre-distance", "1 mm to 1 m"),
    ("build", "--thickness", "0.1 mm to 1 m"),
    ("build", "--ratio-table", "ratios 0.01 to 100"),
    ("simulate", "--step", f"{limits.MAX_STROKE_STEPS:,} steps"),
    ("design", "--turn", "at most one revolution"),
])
def test_help_states_the_ranges(capsys, command, option, text):
    assert main(["gears", command, "--help"]) == 0
    help_text = " ".join(capsys.readouterr().out.split())
    start = help_text.index(option + " ")
    assert text in help_text[start:start + 600], help_text[start:start + 600]


# --------------------------------------------------------------------------- 3. sizes


BUILD = ["gears", "build", "--g0", "1", "--slope", "0", "--centre-distance", "3cm", "--teeth", "20"]
SPUR = ["gears", "spur", "--teeth", "20", "--module", "2mm"]


@pytest.mark.parametrize("command, extra, option, words", [
    (BUILD, ["--centre-distance", "2m"], "--centre-distance", ("2 m", "1 mm to 1 m")),
    (BUILD, ["--centre-distance", "0.5mm"], "--centre-distance", ("0.5 mm",)),
    (SPUR, ["--module", "10m"], "--module", ("module 10 m is outside the range 0.1 to 50 mm",)),
    (SPUR, ["--module", "0.01mm"], "--module", ("0.01 mm",)),
    (SPUR, ["--module", "40mm", "--teeth", "30"], "--module", ("1.28 m across its tips",)),
    (SPUR, ["--thickness", "2m"], "--thickness", ("gear thickness 2 m", "0.1 mm to 1 m")),
    (SPUR, ["--thickness", "1um", "--chamfer", "0"], "--thickness", ("0.001 mm",)),
    (BUILD, ["--bore", "hex:1m"], "--bore", ("bore size 1 m", "0.1 mm to 100 mm")),
    (SPUR, ["--bore", "round:0.01mm"], "--bore", ("0.01 mm",)),
    (SPUR, ["--hub-wall", "1um"], "--hub-wall", ("0.001 mm", "0.2 mm to 1 m")),
    (BUILD, ["--hub-length", "2m"], "--hub-length", ("hub length 2 m", "0 mm to 1 m")),
    (BUILD, ["--bore-clearance", "5mm"], "--bore-clearance", ("5 mm", "0 mm to 1 mm")),
    (BUILD, ["--backlash", "50mm"], "--backlash", ("for module 1.5 mm",)),
    (BUILD, ["--chamfer", "1m"], "--chamfer", ("under a third of the thickness",)),
], ids=["A-2m", "A-0.5mm", "module-10m", "module-0.01mm", "tips-1.28m",
        "thickness-2m", "thickness-1um", "bore-1m", "bore-10um", "hub-wall-1um", "hub-length-2m",
        "bore-clearance-5mm", "backlash-50mm", "chamfer-1m"])
def test_sizes_outside_the_physical_range_are_refused(capsys, tmp_path, command, extra, option,
                                                       words):
    out = tmp_path / "out"
    refused(capsys, [*command, *extra, "--out", out], option, *words)
    assert not out.exists()


def test_spur_at_the_ends_of_the_module_range(capsys, tmp_path):
    # 0.1 mm module: a 0.8 mm gear, solid and unchamfered; 50 mm: 6 teeth, 0.4 m across.
    fine = succeeds(capsys, ["gears", "spur", "--teeth", "6", "--module", "0.1mm", "--bore", "none",
                             "--chamfer", "0", "--thickness", "1mm", "--out", tmp_path / "fine"])
    coarse = succeeds(capsys, ["gears", "spur", "--teeth", "6", "--module", "50mm",
                               "--out", tmp_path / "coarse"])
    assert fine["watertight"] and coarse["watertight"]
    assert fine["tip_radius_m"] == pytest.approx(0.4e-3, rel=1e-9)
    assert coarse["tip_radius_m"] == pytest.approx(0.2, rel=1e-9)


# --------------------------------------------------------------------------- 4. simulate


@pytest.mark.parametrize("extra, option, words", [
    (["--step", "1ns"], "--step", ("1e-09 s is too small", "0.0903 s", "1.81e+08 steps",
                                   "20000 simulated", "at least 9.03e-06 s")),
    (["--method", "rk4", "--step", "1ns"], "--step", ("1.81e+08 steps",)),
    (["--step", "1s"], "--step", ("1 s is too large", "at most 0.00903 s")),
    (["--actuator", "linear", "--motor-damping", "1e9"], "--motor-damping",
     ("no-load speed F0 / k_m is 9.81e-09 m/s", "1.853e+07 s", "2 s simulated")),
    (["--actuator", "linear", "--motor-damping", "1e3"], "--motor-damping", ("18.53 s",)),
    (["--actuator", "linear", "--motor-damping", "10", "--actuator-mass", "10mg"], "--motor-damping",
     ("m2 / k_m", "1e-06 s", "4.63e+04 steps")),
    (["--actuator-mass", "2kg"], "--actuator-mass", ("weighs 19.62 N", "F0 = 9.81 N")),
    (["--actuator-mass", "200kg"], "--actuator-mass", ("actuator mass 200 kg is outside the range",)),
    (["--actuator-mass", "1ug"], "--actuator-mass", ("actuator mass 1e-09 kg is outside the range",)),
    (["--g0", "1e4"], "--g0", ("outside the range 0.01 to 100",)),
    (["--slope", "-1e6/m"], "--slope", ("Gr = 632.5",)),
    (["--slope", "9.99999/m"], "--slope", ("Gr = 0.002", "outside the range 0.01 to 100")),
    (["--step", "0"], "--step", ("must be positive",)),
    (["--step", "inf"], "--step", ("not a finite number",)),
    (["--method", ""], "--method", ("expected events or rk4",)),
    (["--actuator", ""], "--actuator", ("expected one of ideal, linear",)),
    (["--motor-damping", "2"], "--motor-damping", ("applies to --actuator linear only",)),
], ids=["step-1ns", "rk4-step-1ns", "step-1s", "damping-1e9", "damping-1e3", "damping-time",
        "actuator-too-heavy", "actuator-200kg", "actuator-1ug", "g0-1e4", "slope-huge",
        "end-ratio-tiny", "step-0", "step-inf", "method-empty", "actuator-empty",
        "damping-ideal"])
def test_simulate_refuses_unbounded_or_meaningless_strokes(capsys, extra, option, words):
    args = list(SIMULATE)
    for key, value in zip(extra[::2], extra[1::2]):
        if key in args:
            args[args.index(key) + 1] = value
        else:
            args += [key, value]
    refused(capsys, args, option, *words)


def test_unstable_rk4_step_is_refused_with_the_reason(capsys):
    # k_m = 50 N s/m damps the 10 g actuator in m2 / k_m = 0.2 ms: RK4 at 1 ms diverges.
    refused(capsys, [*SIMULATE, "--actuator", "linear", "--motor-damping", "50", "--method", "rk4",
                     "--step", "1ms"], None, "RK4 step of 0.001 s is unstable")


def test_solver_work_is_bounded(capsys, monkeypatch):
    # A budget of one model evaluation per hundred steps: the solver stops at once.
    import dataclasses

    import gears.simulate

    monkeypatch.setattr(gears.simulate, "SIM_TOL",
                        dataclasses.replace(gears.simulate.SIM_TOL, evaluations_per_step=0.01))
    refused(capsys, [*SIMULATE, "--step", "1ms"], None,
            "the solver spent its 200 model evaluations", "too stiff to integrate")


def test_simulated_time_is_bounded_by_the_steps(capsys, monkeypatch):
    # 200 steps of 0.5 ms: 0.1 s simulated, less than the CVT's stroke (0.117 s) needs.
    import dataclasses

    import gears.simulate

    monkeypatch.setattr(gears.simulate, "SIM_TOL", dataclasses.replace(
        gears.simulate.SIM_TOL, max_steps=200, stroke_allowance=1.0))
    refused(capsys, [*SIMULATE, "--step", "0.5ms"], None,
            "not within 0.1 s, the 200 steps of 0.0005 s simulated")


# --------------------------------------------------------------------------- 5. ratio tables


def table(tmp_path, text, name="ratio.csv"):
    path = tmp_path / name
    if isinstance(text, bytes):
        path.write_bytes(text)
    else:
        path.write_text(text)
    return path


TABLES = [
    ("theta_rad,ratio\n0,1e-9\n1,1e-9\n2,1e-9\n", ("Gr = 1e-09", "outside the range 0.01 to 100")),
    ("theta_rad,ratio\n0,1\n1,500\n", ("Gr = 500",)),
    ("", ("is empty",)),
    ("hello, world\n", ("header must be theta_rad,ratio",)),
    ("theta_rad,ratio\n0,1\nx,2\n", (":3: expected two numbers",)),
    ("theta_rad,ratio\n0,1\n1,nan\n", (":3: values must be finite",)),
    ("theta_rad,ratio\n0,1\n", ("holds 1 data rows",)),
    ("theta_rad,ratio\n0,1\n2,1\n1,1\n", ("strictly increasing",)),
    ("theta_rad,ratio\n0,1\n7,1\n", ("more than one turn",)),
    ("theta_rad,ratio\n0,1\n1,0\n", ("finite and positive",)),
    (b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR", ("is not text",)),
    (b"theta_rad,ratio\n0,1\n1,\xff\xfe\n", ("is not UTF-8 text",)),
]


@pytest.mark.parametrize("text, words", TABLES,
                         ids=["ratio-1e-9", "ratio-500", "empty", "not-csv", "non-numeric", "nan",
                              "one-row", "unsorted", "over-a-turn", "zero", "binary", "not-utf8"])
def test_broken_ratio_tables_are_refused_naming_the_file(capsys, tmp_path, text, words):
    path = table(tmp_path, text)
    refused(capsys, ["gears", "build", "--ratio-table", path, "--centre-distance", "4cm",
                     "--teeth", "24", "--out", tmp_path / "out"], "--ratio-table", str(path), *words)
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("kind", ["folder", "device", "missing", "empty-name"])
def test_ratio_tables_that_are_not_files_are_refused(capsys, tmp_path, kind):
    path = {"folder": tmp_path, "device": Path("/dev/zero"), "missing": tmp_path / "missing.csv",
            "empty-name": ""}[kind]
    words = {"folder": "is a folder", "device": "not a regular file",
             "missing": "no such file or directory", "empty-name": "names no file"}[kind]
    refused(capsys, ["gears", "build", "--ratio-table", path, "--centre-distance", "4cm",
                     "--teeth", "24", "--out", tmp_path / "out"], "--ratio-table", str(path), words)


def test_ratio_table_with_a_byte_order_mark_is_read(tmp_path):
    from gears.tables import read_ratio_table

    path = table(tmp_path, "\ufefftheta_rad,ratio\n0,1\n1,1.5\n".encode())
    theta, ratio = read_ratio_table(path)
    assert list(theta) == [0.0, 1.0] and list(ratio) == [1.0, 1.5]


@pytest.mark.parametrize("extra, option, words", [
    (["--g0", "1e-9", "--slope", "0"], "--g0", ("g0 = 1e-09 is outside the range 0.01 to 100",)),
    (["--g0", "1.96", "--slope", "0.3115/rad"], "--slope", ("at the end of the turn",)),
    (["--ellipse", "0.99"], "--ellipse", ("(1 + e) / (1 - e) = 199", "at most 0.9802")),
    (["--expression", "0.001 + 0*theta"], "--expression", ("Gr = 0.001",)),
], ids=["g0", "slope", "ellipse", "expression"])
def test_meaningless_ratios_are_refused(capsys, tmp_path, extra, option, words):
    refused(capsys, ["gears", "build", *extra, "--centre-distance", "3cm", "--teeth", "20",
                     "--out", tmp_path / "out"], option, *words)


# --------------------------------------------------------------------------- 6. design --turn


@pytest.mark.parametrize("turn, words", [
    ("1000000deg", ()),  # refused as beyond any sensible angle by every command
    ("361deg", ("must be in (0, 2 pi]", "(361 deg)")),
    ("7rad", ("must be in (0, 2 pi]",)),
])
def test_design_refuses_turns_over_one_revolution_as_build_does(capsys, tmp_path, turn, words):
    design = refused(capsys, ["gears", "design", *REQUIREMENTS, "--turn", turn], "--turn", *words)
    build = refused(capsys, [*PUBLISHED, "--turn", turn, "--out", tmp_path / "out"], "--turn",
                    *words)
    assert design == build


def test_design_accepts_one_revolution(capsys):
    record = succeeds(capsys, ["gears", "design", *REQUIREMENTS, "--turn", "1rev"])
    assert record["rotational"]["turn_rad"] == pytest.approx(2 * math.pi)


@pytest.mark.parametrize("margin, turn, words", [
    ("100rad", "360deg", ("margin_rad = 100 rad is more than the turn itself (6.283 rad)", "no CVT left",
                          "start at 0.059 of the constant value")),
    ("6.3rad", "360deg", ("more than the turn itself",)),
    ("0.2rad", "10deg", ("margin_rad = 0.2 rad is more than the turn itself (0.1745 rad)",)),
    ("0.03rad", "360deg", ("rho R = 0.00946, below the 0.01 a gear pair may reach", "at least 0.03173 rad")),
])
def test_design_refuses_a_margin_that_degenerates_the_profile(capsys, margin, turn, words):
    refused(capsys, ["gears", "design", *REQUIREMENTS, "--margin", margin, "--turn", turn], "--margin", *words)


@pytest.mark.parametrize("margin", ["0.0318rad", "0.13rad", "6.28rad"])
def test_design_accepts_a_margin_within_its_range(capsys, margin):
    rot = succeeds(capsys, ["gears", "design", *REQUIREMENTS, "--margin", margin])["rotational"]
    # The profile ends within the pair's ratio range and falls by at least half.
    end = rot["g0"] - rot["slope_per_rad"] * rot["turn_rad"]
    assert 0.01 <= end <= rot["g0"] / 2 + 1e-3


@pytest.mark.parametrize("extra, option", [
    (["--body-mass", "1e300kg"], "--body-mass"),
    (["--jump-height", "1e300m"], "--jump-height"),
    (["--stroke", "1e-300m"], "--stroke"),
    (["--stroke", ""], "--stroke"),
    (["--margin", "nan"], "--margin"),
    (["--margin", "-1"], "--margin"),
], ids=["mass", "height", "stroke", "stroke-empty", "margin-nan", "margin-negative"])
def test_design_refuses_hostile_requirements(capsys, extra, option):
    args = ["gears", "design", *REQUIREMENTS]
    for key, value in zip(extra[::2], extra[1::2]):
        if key in args:
            args[args.index(key) + 1] = value
        else:
            args += [key, value]
    refused(capsys, args, option)


# --------------------------------------------------------------------------- 7. --plot


@pytest.mark.parametrize("name, words", [
    ("p", "use one of .png, .pdf, .svg"),
    ("p.gif", "use one of"),
    ("", "names no file"),
    ("missing/p.png", "the folder missing does not exist"),
], ids=["no-suffix", "gif", "empty", "missing-folder"])
def test_plot_path_is_refused_before_simulating(capsys, tmp_path, monkeypatch, name, words):
    monkeypatch.chdir(tmp_path)
    refused(capsys, [*SIMULATE, "--plot", name], "--plot", words)
    assert list(tmp_path.iterdir()) == []


def test_plot_refuses_a_folder_and_a_device(capsys, tmp_path):
    (tmp_path / "folder.png").mkdir()
    refused(capsys, [*SIMULATE, "--plot", tmp_path / "folder.png"], "--plot", "is a folder")
    os.mkfifo(tmp_path / "pipe.png")
    refused(capsys, [*SIMULATE, "--plot", tmp_path / "pipe.png"], "--plot",
            "exists and is not a regular file")
    refused(capsys, [*SIMULATE, "--plot", "/dev/full"], "--plot", "use one of")


def test_plot_folder_that_cannot_be_written_is_refused_before_simulating(capsys, tmp_path,
                                                                       monkeypatch):
    import tempfile

    def denied(*args, **kwargs):
        raise PermissionError(errno.EACCES, "Permission denied")

    monkeypatch.setattr(tempfile, "mkstemp", denied)
    refused(capsys, [*SIMULATE, "--plot", tmp_path / "p.png"], "--plot",
            "cannot be written: permission denied")


@pytest.fixture(scope="module")
def coarse_stroke_args():
    """The published stroke at a 1 ms step: a quick simulation."""
    return [*SIMULATE, "--step", "1ms"]


def test_plot_written_exactly_where_named(capsys, tmp_path, coarse_stroke_args):
    target = tmp_path / "stroke.svg"
    record = succeeds(capsys, [*coarse_stroke_args, "--plot", target])
    assert record["plot"] == str(target)
    assert [path.name for path in tmp_path.iterdir()] == ["stroke.svg"]
    assert b"<svg" in target.read_bytes()[:500]


def test_plot_write_error_is_one_line(capsys, tmp_path, monkeypatch, coarse_stroke_args):
    def full(path, data):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(geomtools.export, "atomic_write_bytes", full)
    refused(capsys, [*coarse_stroke_args, "--plot", tmp_path / "p.png"], "--plot",
            "cannot be written: no space left on device")


# --------------------------------------------------------------------------- 8. options of other variants


@pytest.mark.parametrize("ratio", [["--ellipse", "0.3"], ["--ratio-table", "TABLE"]],
                         ids=["ellipse", "ratio-table"])
def test_turn_is_refused_where_the_ratio_sets_its_own(capsys, tmp_path, ratio):
    path = table(tmp_path, "theta_rad,ratio\n0,1\n1,1.2\n")
    ratio = [str(path) if part == "TABLE" else part for part in ratio]
    refused(capsys, ["gears", "build", *ratio, "--turn", "90deg", "--centre-distance", "3cm",
                     "--teeth", "20", "--out", tmp_path / "out"], "--turn",
            "applies to --g0/--slope and --expression only")


@pytest.mark.parametrize("option, value", [("--hub-wall", "3mm"), ("--hub-length", "1mm"),
                                           ("--bore-clearance", "0.2mm")])
def test_hub_options_are_refused_without_a_bore(capsys, tmp_path, option, value):
    refused(capsys, [*SPUR, "--bore", "none", option, value, "--out", tmp_path / "out"], option,
            "applies to a bore")


@pytest.mark.parametrize("extra, option", [
    (["--slope", "0.3/rad", "--ellipse", "0.3"], None),
    (["--g0", "1", "--expression", "1"], None),
], ids=["slope-and-ellipse", "g0-and-expression"])
def test_two_ratios_are_refused(capsys, tmp_path, extra, option):
    refused(capsys, ["gears", "build", *extra, "--centre-distance", "3cm", "--teeth", "20",
                     "--out", tmp_path / "out"], option, "give exactly one ratio")


# --------------------------------------------------------------------------- hostile values


@pytest.mark.parametrize("extra, option", [
    (["--thickness", "nan"], "--thickness"),
    (["--backlash", "inf"], "--backlash"),
    (["--centre-distance", ""], "--centre-distance"),
    (["--teeth", ""], "--teeth"),
    (["--teeth", "-1"], "--teeth"),
    (["--teeth", "1e3"], "--teeth"),
    (["--bore", "hex:nan"], "--bore"),
    (["--bore", "round:0"], "--bore"),
    (["--bore", ""], "--bore"),
    (["--pressure-angle", "90deg"], "--pressure-angle"),
    (["--addendum", "1e300"], "--addendum"),
    (["--tip-radius", "inf"], "--tip-radius"),
    (["--chamfer", "-1mm"], "--chamfer"),
], ids=["thickness-nan", "backlash-inf", "A-empty", "teeth-empty", "teeth-negative", "teeth-float",
        "bore-nan", "bore-0", "bore-empty", "alpha-90", "addendum-huge", "tip-inf", "chamfer-neg"])
def test_build_refuses_hostile_values(capsys, tmp_path, extra, option):
    args = list(BUILD)
    for key, value in zip(extra[::2], extra[1::2]):
        if key in args:
            args[args.index(key) + 1] = value
        else:
            args += [key, value]
    refused(capsys, [*args, "--out", tmp_path / "out"], option)
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("expression, words", [
    ("", "does not parse"),
    ("9**9**9", "it is inf"),
    ("theta**1e9", "finite and positive"),
    ("x" * 3000, "more than 2000"),
])
def test_build_refuses_hostile_expressions(capsys, tmp_path, expression, words):
    refused(capsys, ["gears", "build", "--expression", expression, "--centre-distance", "3cm",
                     "--teeth", "20", "--out", tmp_path / "out"], "--expression", words)
