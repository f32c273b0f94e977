"""``aerotail di build``, ``di shape`` and ``di speed`` end to end.

Every command runs on the real entry point in a subprocess
(``python -m aerotail.cli``), writing into its own ``tmp_path`` folder.  Each
call costs about a second of imports, so one build feeds several tests
through a module-scoped fixture.
"""

import json
import math
import subprocess
import sys
from pathlib import Path

import matplotlib.image
import numpy as np
import pytest
import trimesh

from cli_helpers import run

#: Design a.2 of the rig: I frame, b = 3.5 cm, semi-cylinder on the short edges, style 2.
BUILD_A2 = ["di", "build", "--ribs", "2", "--rim", "3.5cm", "--frame-length", "12cm",
            "--film", "semi-cylinder", "--arch", "short", "--style", "2"]
PART_FILES = ["di.stl", "film.stl", "frame.stl", "mould.stl", "rotor.stl", "tail.stl"]
TOUGH_2000_KG_PER_M3 = 1110.0

# Design a: a = l/2 - b = 2.5 cm, r = 1 mm section, R = 2.5 mm socket
# (1.5 mm rod + 0.2 mm clearance + 0.8 mm wall), film t = 1 mm, L = 5 cm.
A_MM, B_MM, R_MM, SOCKET_MM, T_MM, L_MM = 25.0, 35.0, 1.0, 2.5, 1.0, 50.0
#: Joint balls are 1.1 r; facetted with 24 segments, their faces lie at
#: least 0.977 of the radius from the centre (BALL_IN of it, rounded down).
BALL_MM = 1.1 * R_MM
BALL_IN = 0.97


def run_json(*args: str) -> tuple[dict, subprocess.CompletedProcess]:
    proc = run(*args, "--json")
    assert proc.returncode == 0, proc.stderr
    assert "Traceback" not in proc.stderr
    lines = proc.stdout.splitlines()
    assert len(lines) == 1, proc.stdout  # exactly one JSON object, nothing else
    record = json.loads(lines[0])
    assert isinstance(record, dict)
    return record, proc


def assert_same_record(a, b, path="record"):
    """Two records equal: same keys and types, numbers to 1e-12."""
    if isinstance(a, dict):
        assert isinstance(b, dict) and sorted(a) == sorted(b), path
        for key in a:
            assert_same_record(a[key], b[key], f"{path}.{key}")
    elif isinstance(a, list):
        assert isinstance(b, list) and len(a) == len(b), path
        for i, (x, y) in enumerate(zip(a, b, strict=True)):
            assert_same_record(x, y, f"{path}[{i}]")
    elif isinstance(a, float) and not isinstance(a, bool):
        assert b == pytest.approx(a, rel=1e-12, abs=1e-15), path
    else:
        assert a == b, path


@pytest.fixture(scope="module")
def set_a2(tmp_path_factory):
    """Design a.2 built once with its preview: (folder, stdout record)."""
    out = tmp_path_factory.mktemp("di_a2") / "a2"
    record, _ = run_json(*BUILD_A2, "--out", str(out))
    return out, record


@pytest.fixture(scope="module")
def set_a2_mm(tmp_path_factory):
    """The same design with the rim in millimetres and no preview."""
    out = tmp_path_factory.mktemp("di_a2_mm") / "a2"
    args = list(BUILD_A2)
    args[args.index("--rim") + 1] = "35mm"
    record, proc = run_json(*args, "--no-preview", "--out", str(out))
    assert proc.stderr == ""
    return out, record


def design_json(folder: Path) -> dict:
    return json.loads((folder / "design.json").read_text())


# --------------------------------------------------------------------------- di build


def test_build_writes_the_whole_part_set(set_a2):
    out, record = set_a2
    assert sorted(p.name for p in out.iterdir()) == sorted(PART_FILES + ["design.json", "preview.png"])
    assert record["out_dir"] == str(out)


@pytest.mark.parametrize("name", PART_FILES)
def test_every_stl_is_a_watertight_millimetre_mesh(set_a2, name):
    out, _ = set_a2
    mesh = trimesh.load_mesh(out / name)  # as a slicer reads it: numbers in mm
    assert mesh.is_watertight and mesh.is_winding_consistent and mesh.is_volume
    assert mesh.body_count == 1
    info = design_json(out)["files"][name[:-4]]
    assert info["file"] == name and info["unit"] == "mm"
    # mm^3 in the file, m^3 in the record (float32 coordinates)
    assert mesh.volume == pytest.approx(info["volume_m3"] * 1e9, rel=1e-4)
    assert 10.0 < float(np.max(mesh.extents)) < 200.0  # millimetres, not metres


def test_film_stl_spans_the_opening_in_millimetres(set_a2):
    out, _ = set_a2
    film = trimesh.load_mesh(out / "film.stl")
    # 2a x b opening, arch of radius b/2 standing on it
    np.testing.assert_allclose(film.bounds, [[-A_MM, -B_MM / 2, 0.0], [A_MM, B_MM / 2, B_MM / 2]], atol=1e-4)


def test_frame_stl_is_the_rectangle_with_its_socket(set_a2):
    out, _ = set_a2
    frame = trimesh.load_mesh(out / "frame.stl")
    low, high = frame.bounds
    # rim 1 at x = -a, padded by its joint balls; the style-2 socket runs
    # along rib 0 to a + R.
    assert A_MM + BALL_IN * BALL_MM <= -low[0] <= A_MM + BALL_MM + 1e-4
    assert high[0] == pytest.approx(A_MM + SOCKET_MM, abs=1e-4)
    for side in (-low[1], high[1]):
        assert B_MM / 2 + BALL_IN * BALL_MM <= side <= B_MM / 2 + BALL_MM + 1e-4
    for side in (-low[2], high[2]):
        assert BALL_IN * 1.1 * SOCKET_MM <= side <= 1.1 * SOCKET_MM + 1e-4


def test_tail_stl_reaches_both_outer_rims(set_a2):
    out, _ = set_a2
    tail = trimesh.load_mesh(out / "tail.stl")
    reach = L_MM + A_MM  # style 2: 2a radial, centred at L
    for side in (-tail.bounds[0, 0], tail.bounds[1, 0]):
        assert reach + BALL_IN * BALL_MM <= side <= reach + BALL_MM + 1e-4


def test_design_json_records_the_design_in_si(set_a2):
    out, _ = set_a2
    record = design_json(out)
    assert record["frontal_area_m2"] == pytest.approx(17.5e-4, rel=1e-12)
    assert record["frame_length_m"] == pytest.approx(0.12, rel=1e-12)
    assert record["rib_m"] == pytest.approx(0.025, rel=1e-12)
    assert record["rim_m"] == pytest.approx(0.035, rel=1e-12)
    assert record["frame_volume_m3"] == pytest.approx(record["files"]["frame"]["volume_m3"], rel=1e-12)
    assert record["frame_mass_kg"] == pytest.approx(record["frame_volume_m3"] * TOUGH_2000_KG_PER_M3, rel=1e-12)
    # a 2 mm section over 12 cm is 0.377 cm^3; joints and socket add to it
    assert 0.3e-6 < record["frame_volume_m3"] < 1.5e-6
    assert record["radial_extent_m"] == pytest.approx([0.025, 0.075], abs=1e-12)
    profile = record["width_profile"]
    assert profile["radius_m"] == pytest.approx([0.025, 0.075], abs=1e-12)
    assert profile["width_m"] == pytest.approx([0.035, 0.035], abs=1e-12)
    assert record["flow_direction"] == [0.0, 0.0, 1.0]
    assert record["reference_length_m"] == pytest.approx(0.05, rel=1e-12)
    assert record["stl_unit"] == "mm"
    assert record["preview"] == "preview.png"
    assert record["inputs"]["style"] == 2
    assert record["inputs"]["film"]["kind"] == "semi-cylinder"
    assert record["inputs"]["film"]["arch"] == "short"


def test_json_stdout_is_the_written_record(set_a2):
    out, stdout = set_a2
    written = design_json(out)
    written.pop("preview")
    assert_same_record(stdout["design"], written)


def test_preview_is_a_picture(set_a2):
    out, _ = set_a2
    image = matplotlib.image.imread(out / "preview.png")
    assert image.ndim == 3 and image.shape[0] > 100 and image.shape[1] > 100
    pixels = image.reshape(-1, image.shape[-1])[:, :3]
    assert len(np.unique(pixels, axis=0)) > 10


def test_no_preview_and_a_rim_in_millimetres_give_the_same_set(set_a2, set_a2_mm):
    out_cm, record_cm = set_a2
    out_mm, record_mm = set_a2_mm
    assert sorted(p.name for p in out_mm.iterdir()) == sorted(PART_FILES + ["design.json"])
    assert_same_record(record_cm["design"], record_mm["design"])
    written = design_json(out_cm)
    written.pop("preview")
    assert_same_record(design_json(out_mm), written)


# --------------------------------------------------------------------------- di shape


def test_shape_hemisphere(tmp_path):
    out = tmp_path / "hemisphere"
    record, _ = run_json("di", "shape", "hemisphere", "--perimeter", "12cm", "--out", str(out))
    design = record["design"]
    assert design["frontal_area_m2"] * 1e4 == pytest.approx(11.46, rel=0.005)
    assert design["reference_length_m"] * 1e3 == pytest.approx(38.2, abs=0.1)
    assert design["stl_unit"] == "mm"
    assert sorted(p.name for p in out.iterdir()) == sorted(
        ["design.json", "di.stl", "film.stl", "frame.stl", "mould.stl", "preview.png"])
    film = trimesh.load_mesh(out / "film.stl")
    assert film.is_watertight
    # a circle of 12 cm circumference: 38.2 mm across, 19.1 mm deep, in mm
    assert film.extents[:2] == pytest.approx([38.2, 38.2], abs=0.1)
    assert film.extents[2] == pytest.approx(120 / (2 * math.pi), abs=1e-3)


def test_shape_plate(tmp_path):
    out = tmp_path / "plate"
    record, _ = run_json("di", "shape", "plate", "--perimeter", "8cm", "--no-preview", "--out", str(out))
    design = record["design"]
    assert round(design["frontal_area_m2"] * 1e4, 2) == 4.00
    assert design["di_volume_m3"] == pytest.approx(4e-4 * 1e-3, rel=1e-5)
    plate = trimesh.load_mesh(out / "di.stl")
    np.testing.assert_allclose(plate.extents, [20.0, 20.0, 1.0], atol=1e-4)


def test_shape_list():
    record, _ = run_json("di", "shape", "list")
    names = [shape["name"] for shape in record["shapes"]]
    assert "hemisphere" in names and "plate" in names
    assert len(names) == len(set(names))
    hemisphere = record["shapes"][names.index("hemisphere")]
    assert hemisphere["published_area_cm2"] == pytest.approx(11.46)


# --------------------------------------------------------------------------- di speed


def test_speed_of_the_published_case():
    record, _ = run_json("di", "speed", "--torque", "0.0111Nm", "--cd", "1.43", "--area", "5cm2",
                         "--lever-arm", "10cm")
    assert record["speed_m_per_s"] == pytest.approx(15.9, abs=0.1)
    # v = sqrt(2 tau / (rho Cd A l0)), spec section 2
    assert record["speed_m_per_s"] == pytest.approx(
        math.sqrt(2 * 0.0111 / (1.225 * 1.43 * 5e-4 * 0.1)), rel=1e-12)
    assert record["area_m2"] == pytest.approx(5e-4, rel=1e-12)
    assert record["lever_arm_m"] == pytest.approx(0.1, rel=1e-12)


# --------------------------------------------------------------------------- bad input

BAD_BUILDS = {
    "one rib": (["--ribs", "1", "--rim", "3.5cm"], "--ribs"),
    "rim below the section": (["--ribs", "2", "--rim", "1mm"], "--rim"),
    "unknown film": (["--ribs", "2", "--rim", "3.5cm", "--film", "banana"], "--film"),
    "semi-cylinder on three ribs": (["--ribs", "3", "--rim", "1.5cm", "--film", "semi-cylinder"], "--film"),
    "rim of the wrong kind": (["--ribs", "2", "--rim", "3.5kg"], "--rim"),
    "negative frame length": (["--ribs", "2", "--rim", "3.5cm", "--frame-length", "-12cm"], "--frame-length"),
    "unknown arch": (["--ribs", "2", "--rim", "3.5cm", "--arch", "sideways"], "--arch"),
    "DI inside the hub": (["--ribs", "2", "--rim", "3.5cm", "--tail-radius", "2.7cm"], "--tail-radius"),
}


def assert_one_error_line(proc: subprocess.CompletedProcess, *fragments: str) -> str:
    assert proc.returncode == 2, proc.stderr
    assert proc.stdout == ""
    assert "Traceback" not in proc.stderr
    lines = proc.stderr.splitlines()
    assert len(lines) == 1, proc.stderr
    assert lines[0].startswith("aerotail: error: ")
    for fragment in fragments:
        assert fragment in lines[0], lines[0]
    return lines[0]


@pytest.mark.parametrize("case", list(BAD_BUILDS))
def test_bad_build_input_is_one_line_naming_the_option(case, tmp_path):
    args, option = BAD_BUILDS[case]
    out = tmp_path / "set"
    line = assert_one_error_line(run("di", "build", *args, "--out", str(out)), option)
    assert line.startswith(f"aerotail: error: {option}"), line
    assert not out.exists()


def test_unknown_shape_is_one_line_naming_it(tmp_path):
    out = tmp_path / "set"
    assert_one_error_line(run("di", "shape", "banana", "--out", str(out)), "banana", "unknown shape")
    assert not out.exists()


def test_di_build_writes_step_and_3mf_beside_its_stls(tmp_path):
    from cad_readers import read_step_gmsh
    from geomtools.threemf import read_3mf

    out = tmp_path / "a2"
    record, _ = run_json("di", "build", "--ribs", "2", "--rim", "3.5cm", "--frame-length", "12cm",
                         "--film", "semi-cylinder", "--style", "2", "--formats", "step,3mf", "--no-preview",
                         "--out", str(out))
    design = record["design"]
    assert design["formats"] == ["stl", "step", "3mf"]
    files = {(f["format"], f["part"]): f for f in design["part_files"]}
    for part in ("frame", "film", "mould", "di", "tail", "rotor"):
        step = files[("step", part)]
        seen = read_step_gmsh(out / step["file"])
        assert seen.solids == 1 and seen.volume_m3 == pytest.approx(step["volume_m3"], rel=1e-6)
        assert abs(step["volume_gap"]) <= 0.005
    for part in ("frame", "mould", "tail"):
        unit, objects = read_3mf(out / files[("3mf", part)]["file"])
        assert unit == "millimeter" and objects[0][0] == part and objects[0][1].bounds[0][2] == pytest.approx(0.0)
    assert not (out / "film.3mf").exists() and not (out / "frame.dxf").exists()


def test_a_format_a_command_cannot_write_is_refused_with_what_it_writes(tmp_path):
    proc = run("di", "shape", "hemisphere", "--formats", "stl,iges", "--out", str(tmp_path / "h"))
    assert proc.returncode == 2 and not (tmp_path / "h").exists()
    assert proc.stderr.strip() == ("aerotail: error: --formats 'stl,iges': 'iges' is not a file format (known: "
                                   "stl,step,dxf,3mf); this writes stl,step,dxf,3mf")


def test_the_commands_start_without_the_cad_libraries():
    """Only a format that needs them loads build123d (OCCT) and ezdxf."""
    code = ("import sys\nfrom aerotail.cli import main\n"
            "for args in (['di', 'build', '--help'], ['gears', 'build', '--help'], ['study', 'run', '--help']):\n"
            "    assert main(args) == 0\n"
            "print(sorted(m for m in ('build123d', 'OCP', 'ezdxf', 'gmsh') if m in sys.modules))")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip().splitlines()[-1] == "[]"
