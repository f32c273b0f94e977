"""``aerotail cfd tail-case`` and ``rotor-case``: written cases, bad input in one line, and a
short real run read back through ``cfd run`` and ``cfd forces``."""

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import trimesh

from aerotail.cli import main
from cli_helpers import run_error
from geomtools.export import MAX_STL_BYTES

# A short run whose stopping rule cannot be met: the iteration cap ends it.
QUICK = ["--set", "max_iterations=30", "--set", "cd_rule_start=5", "--set", "cd_window=10",
         "--set", "cd_tolerance=1e-12", "--set", "base_cells_per_length=1.0", "--set", "surface_level=2",
         "--set", "wake_level=2"]


def aerotail(*args, timeout=600):
    return subprocess.run([sys.executable, "-m", "aerotail.cli", *map(str, args)], capture_output=True,
                          text=True, timeout=timeout)


@pytest.fixture(scope="module")
def designs(tmp_path_factory):
    root = tmp_path_factory.mktemp("designs")
    built = aerotail("di", "build", "--ribs", "2", "--rim", "3.5cm", "--style", "2", "--out", root / "t2",
                     "--no-preview")
    assert built.returncode == 0, built.stderr
    shape = aerotail("di", "shape", "plate", "--perimeter", "8cm", "--out", root / "plate", "--no-preview")
    assert shape.returncode == 0, shape.stderr
    return root


@pytest.fixture()
def bar_stl(tmp_path):
    bar = trimesh.creation.box(extents=(60.0, 4.0, 10.0))  # mm, centred on y
    path = tmp_path / "bar.stl"
    bar.export(path)
    return path


def test_tail_case_of_a_design(designs, tmp_path):
    case = tmp_path / "tail"
    made = aerotail("cfd", "tail-case", "--design", designs / "t2" / "design.json", "--omega", "150rad/s",
                    "--out", case, "--json")
    assert made.returncode == 0, made.stderr
    record = json.loads(made.stdout)
    assert record["omega_rad_per_s"] == 150.0 and record["axis"] == "y"
    assert set(record["rotor"]["parts"]) == {"di", "rod_hub"}
    assert record["rotor"]["di_centres_m"] == [[0.05, 0.0, 0.0], [-0.05, 0.0, 0.0]]
    tip = record["rotor"]["tip_radius_m"]
    assert record["rotor"]["zone"]["radius_m"] == pytest.approx(1.3 * tip)
    assert (case / "constant" / "MRFProperties").is_file()
    assert json.loads((case / "case.json").read_text())["design"]["kind"] == "t-frame-di"
    rpm = aerotail("cfd", "tail-case", "--design", designs / "t2" / "design.json", "--omega", "-1432.4rpm",
                   "--out", tmp_path / "rpm", "--json")
    assert rpm.returncode == 0, rpm.stderr
    assert json.loads(rpm.stdout)["omega_rad_per_s"] == pytest.approx(-150.0, rel=1e-4)


def test_rotor_case_run_and_forces(bar_stl, tmp_path):
    default = aerotail("cfd", "rotor-case", "--stl", bar_stl, "--out", tmp_path / "default", "--json")
    assert default.returncode == 0, default.stderr
    assert json.loads(default.stdout)["ref_length_m"] == pytest.approx(0.004)  # its extent along the axis
    case = tmp_path / "bar"
    made = aerotail("cfd", "rotor-case", "--stl", bar_stl, "--stl-unit", "mm", "--axis", "y", "--omega", "100",
                    "--ref-length", "10mm", *QUICK, "--out", case, "--json")
    assert made.returncode == 0, made.stderr
    record = json.loads(made.stdout)
    assert record["ref_length_m"] == pytest.approx(0.01)
    assert record["rotor"]["tip_radius_m"] == pytest.approx((0.03 ** 2 + 0.005 ** 2) ** 0.5)
    assert record["rotor"]["parts"] == {"rotor": {"patch": "rotor", "forces": "forces_rotor", "faces": 12}}
    ran = aerotail("cfd", "run", case, "--np", "1", "--json")
    assert ran.returncode == 0, ran.stderr
    (result,) = json.loads(ran.stdout)["cases"]
    assert result["kind"] == "rotor" and result["status"] == "not_converged" and result["iterations"] == 30
    forces = aerotail("cfd", "forces", case, "--json")
    assert forces.returncode == 0, forces.stderr
    read = json.loads(forces.stdout)
    assert read["torque_Nm"] == pytest.approx(result["torque_Nm"])
    assert read["power_W"] == pytest.approx(100 * read["torque_Nm"])
    assert read["torque_uncertainty_Nm"] >= read["torque_window_std_Nm"] >= 0
    assert read["cells"] > 1000
    shown = aerotail("cfd", "forces", case)
    assert shown.returncode == 0 and "torque" in shown.stdout


def test_tail_case_of_a_shape_is_refused(designs, tmp_path, capsys):
    line = run_error(capsys, ["cfd", "tail-case", "--design", str(designs / "plate" / "design.json"),
                              "--out", str(tmp_path / "x")])
    assert "--design" in line and "no spinning tail" in line
    assert not (tmp_path / "x").exists()


@pytest.mark.parametrize("extra, option, words", [
    (["--omega", "0"], "--omega", "omega"),
    (["--omega", "1e6rad/s"], "--omega", "5000"),
    (["--zone-radius", "0.9"], "--zone-radius", "1.05"),
    (["--box", "1.5"], "--box", "zone"),
    (["--set", "wake_level=9"], "--set wake_level", "wake_level"),
])
def test_bad_rotor_input_is_one_line(bar_stl, tmp_path, capsys, extra, option, words):
    line = run_error(capsys, ["cfd", "rotor-case", "--stl", str(bar_stl), *extra, "--out", str(tmp_path / "x")])
    assert option in line and words in line, line
    assert not (tmp_path / "x").exists()


def test_rotor_off_its_axis_is_one_line(tmp_path, capsys):
    bar = trimesh.creation.box(extents=(60.0, 4.0, 10.0))
    bar.apply_translation((20.0, 0.0, 0.0))
    bar.export(tmp_path / "off.stl")
    line = run_error(capsys, ["cfd", "rotor-case", "--stl", str(tmp_path / "off.stl"), "--out", str(tmp_path / "x")])
    assert "--axis" in line and "not centred on its axis" in line


# --------------------------------------------------------------------------- hostile STL files


def special_file(tmp_path, kind):
    """A path that is no STL to read whole: a device that never ends, a pipe with no
    writer, a file larger than the readers' bound (sparse: it takes no disk)."""
    if kind == "zero":
        return Path("/dev/zero")
    if kind == "fifo":
        path = tmp_path / "pipe.stl"
        os.mkfifo(path)
        return path
    path = tmp_path / "huge.stl"
    with open(path, "wb") as handle:
        handle.truncate(MAX_STL_BYTES + 1)
    return path


SPECIAL = [("zero", "is a character device, not a regular file"), ("fifo", "is a pipe, not a regular file"),
           ("huge", f"is {MAX_STL_BYTES + 1:,} bytes long, more than the {MAX_STL_BYTES:,} bytes")]


@pytest.mark.parametrize("kind, words", SPECIAL)
def test_rotor_case_refuses_an_stl_that_is_no_bounded_regular_file(tmp_path, kind, words):
    path = special_file(tmp_path, kind)
    # A subprocess with a timeout: the old reader never returned on /dev/zero or a pipe.
    done = aerotail("cfd", "rotor-case", "--ref-length", "40mm", "--stl", path, "--out", tmp_path / "x", timeout=60)
    assert done.returncode == 2, done.stderr
    lines = done.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"aerotail: error: --stl '{path}': "), done.stderr
    assert words in lines[0], lines[0]
    assert not (tmp_path / "x").exists()


@pytest.mark.parametrize("kind, words", SPECIAL)
def test_cfd_case_refuses_an_stl_that_is_no_bounded_regular_file(tmp_path, kind, words):
    path = special_file(tmp_path, kind)
    done = aerotail("cfd", "case", "--stl", path, "--frontal-area", "4cm2", "--ref-length", "2cm",
                    "--out", tmp_path / "x", timeout=60)
    assert done.returncode == 2, done.stderr
    lines = done.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"aerotail: error: --stl '{path}': "), done.stderr
    assert words in lines[0], lines[0]


@pytest.mark.parametrize("kind, words", SPECIAL)
def test_tail_case_refuses_a_rotor_stl_that_is_no_bounded_regular_file(designs, tmp_path, kind, words):
    folder = tmp_path / "design"
    shutil.copytree(designs / "t2", folder)
    (folder / "rotor.stl").unlink()
    target = special_file(tmp_path, kind)
    (folder / "rotor.stl").symlink_to(target)
    done = aerotail("cfd", "tail-case", "--design", folder / "design.json", "--out", tmp_path / "x", timeout=60)
    assert done.returncode == 2, done.stderr
    lines = done.stderr.splitlines()
    assert len(lines) == 1 and "--design" in lines[0] and "rotor.stl" in lines[0], done.stderr
    assert words in lines[0], lines[0]


@pytest.mark.parametrize("kind", ["zero", "fifo"])
def test_tail_case_refuses_a_design_record_that_is_no_regular_file(tmp_path, kind):
    path = special_file(tmp_path, kind)
    done = aerotail("cfd", "tail-case", "--design", path, "--out", tmp_path / "x", timeout=60)
    assert done.returncode == 2, done.stderr
    assert done.stderr.startswith(f"aerotail: error: --design '{path}': ") and "not a regular file" in done.stderr


# --------------------------------------------------------------------------- the design record of a tail case


def edited_design(designs, tmp_path, edit):
    folder = tmp_path / "design"
    shutil.copytree(designs / "t2", folder)
    path = folder / "design.json"
    record = json.loads(path.read_text())
    edit(record)
    path.write_text(json.dumps(record))
    return path


def _set(record, keys, value):
    *head, last = keys
    for key in head:
        record = record[key]
    record[last] = value


@pytest.mark.parametrize("keys, value, words", [
    (("files", "rotor", "unit"), "m", ["'files.rotor.unit' is \"m\"", "'stl_unit' is \"mm\""]),
    (("kind",), "catalogue-shape", ["'kind' is 'catalogue-shape'", "t-frame-di"]),
    (("rotor", "origin_m"), [0.01, 0.0, 0.0], ["'rotor.origin_m' must be [0, 0, 0]", "[0.01, 0.0, 0.0]"]),
    (("inputs", "frame", "n_ribs"), 1, ["no design aerotail di build makes", "rib count must be at least 2, got 1"]),
    (("inputs", "frame", "n_ribs"), "two", ["'inputs.frame.n_ribs' must be a whole number", "\"two\""]),
    (("inputs", "tail", "tail_radius_m"), 0.01, ["no design aerotail di build makes", "tail radius L = 10 mm",
                                                 "inside the hub"]),
    (("rotor", "di_centres_m"), [[0.08, 0.0, 0.0], [-0.05, 0.0, 0.0]],
     ["'rotor.di_centres_m[0]'", "tail radius 0.05 m"]),
    (("rotor", "di_centres_m"), [["a", 0, 0], [-0.05, 0, 0]], ["'rotor.di_centres_m[0][0]' must be a finite number"]),
    (("rotor", "di_centres_m"), [[0.05, 0.0, 0.0]], ["'rotor.di_centres_m' must be the two DI centres"]),
    (("rotor", "split_radius_m"), 0.2, ["'rotor.split_radius_m' (0.2 m)"]),
])
def test_tail_case_refuses_a_design_record_di_build_would_not_write(designs, tmp_path, capsys, keys, value, words):
    path = edited_design(designs, tmp_path, lambda record: _set(record, keys, value))
    line = run_error(capsys, ["cfd", "tail-case", "--design", str(path), "--out", str(tmp_path / "x")])
    assert line.startswith(f"aerotail: error: --design '{path}': "), line
    for word in words:
        assert word in line, line
    assert not (tmp_path / "x").exists()


def test_tail_case_refuses_a_rotor_in_metres_labelled_millimetres(designs, tmp_path, capsys):
    def both_in_metres(record):
        record["stl_unit"] = "m"
        record["files"]["rotor"]["unit"] = "m"

    path = edited_design(designs, tmp_path, both_in_metres)
    line = run_error(capsys, ["cfd", "tail-case", "--design", str(path), "--out", str(tmp_path / "x")])
    assert "reaches 77.01 m from the axis" in line and "outline ends at 0.075 m" in line, line
    assert "factor 1.5" in line and "files.rotor.unit" in line


@pytest.mark.parametrize("gap, accepted", [("1e-9", False), ("0.12", False), ("0.125", True), ("0.5", True)])
def test_the_zone_gap_holds_two_cells_of_the_wake_level(designs, tmp_path, capsys, gap, accepted):
    args = ["cfd", "tail-case", "--design", str(designs / "t2" / "design.json"), "--zone-gap", gap,
            "--out", str(tmp_path / "x"), "--json"]
    if accepted:
        assert main(args) == 0
        assert json.loads(capsys.readouterr().out)["zone_gap_factor"] == float(gap)
        return
    line = run_error(capsys, args)
    assert line.startswith("aerotail: error: --zone-gap: "), line
    assert "2 x 3.125 mm = 0.125 D at wake_level 3" in line and f"got {float(gap):g} D" in line, line
