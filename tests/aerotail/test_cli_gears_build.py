"""``aerotail gears build`` and ``aerotail gears spur`` end to end.

The builds run on the real entry point in a subprocess (``python -m
aerotail.cli``), so their exit statuses are the ones a shell sees; each is
made once by a module-scoped fixture.  Refused input is checked in process
through :func:`aerotail.cli.main`, as in ``test_cli_frame``.
"""

import json
import math
import subprocess
from pathlib import Path

import numpy as np
import pytest
import trimesh

from aerotail.cli import main
from cli_helpers import run, run_error

#: The issue's command: the published pair.
PUBLISHED = ["gears", "build", "--g0", "1.96", "--slope", "0.306/rad", "--centre-distance", "3cm",
             "--teeth", "20", "--pressure-angle", "14.5deg", "--thickness", "6mm",
             "--bore", "hex:5.5mm"]
PAIR_FILES = {"driving.stl", "driven.stl", "pitch_curves.csv", "driving_profile.csv",
              "driven_profile.csv", "mesh_check.json", "pair.png", "ratio.png", "torque.png",
              "animation.gif"}
NO_PARTS = PAIR_FILES - {"driving.stl", "driven.stl"}
NO_PICTURES = PAIR_FILES - {"pair.png", "ratio.png", "torque.png", "animation.gif"}


def one_json(proc: subprocess.CompletedProcess) -> dict:
    assert "Traceback" not in proc.stderr
    lines = proc.stdout.splitlines()
    assert len(lines) == 1, proc.stdout  # exactly one JSON object, nothing else
    record = json.loads(lines[0])
    assert isinstance(record, dict)
    return record


def build(tmp_path_factory, name, *args):
    out = tmp_path_factory.mktemp(name) / "pair"
    proc = run(*args, "--out", str(out), "--json")
    return out, proc


@pytest.fixture(scope="module")
def published(tmp_path_factory):
    out, proc = build(tmp_path_factory, "published", *PUBLISHED)
    assert proc.returncode == 0, proc.stderr
    assert proc.stderr == ""
    return out, one_json(proc)


@pytest.fixture(scope="module")
def ellipse(tmp_path_factory):
    out, proc = build(tmp_path_factory, "ellipse", "gears", "build", "--ellipse", "0.3",
                      "--centre-distance", "5cm", "--teeth", "21", "--pressure-angle", "20deg",
                      "--no-pictures")
    assert proc.returncode == 0, proc.stderr
    return out, one_json(proc)


@pytest.fixture(scope="module")
def table(tmp_path_factory):
    """A closed table: Gr = 1 + 0.25 sin(theta), 41 rows over a full turn."""
    folder = tmp_path_factory.mktemp("table")
    theta = np.linspace(0.0, 2 * math.pi, 41)
    path = folder / "ratio.csv"
    path.write_text("theta_rad,ratio\n" + "".join(f"{t:.17g},{1 + 0.25 * math.sin(t):.17g}\n"
                                                   for t in theta))
    out, proc = build(tmp_path_factory, "table_out", "gears", "build", "--ratio-table", str(path),
                      "--centre-distance", "4cm", "--teeth", "24", "--pressure-angle", "20deg",
                      "--no-pictures")
    assert proc.returncode == 0, proc.stderr
    return out, one_json(proc)


@pytest.fixture(scope="module")
def six_teeth(tmp_path_factory):
    """The published pair with 6 pitches: it builds (3 teeth a gear, module
    4.8 mm, deeply undercut) but hands over badly between teeth."""
    args = list(PUBLISHED)
    args[args.index("--teeth") + 1] = "6"
    return build(tmp_path_factory, "six_teeth", *args)


@pytest.fixture(scope="module")
def spur(tmp_path_factory):
    out = tmp_path_factory.mktemp("spur") / "gear"
    proc = run("gears", "spur", "--teeth", "20", "--module", "2mm", "--pressure-angle", "20deg",
               "--out", str(out), "--json")
    assert proc.returncode == 0, proc.stderr
    return out, one_json(proc)


# --------------------------------------------------------------------------- gears build


def test_published_pair_builds_and_meshes(published):
    out, record = published
    assert record["verdict"] == "meshes" and record["meshes"] is True
    start, end = record["working_range_rad"]
    # Measured: 0 to 5.0 rad, ending before the driven curve turns concave (5.08 rad).
    assert start == pytest.approx(0.0, abs=1e-9)
    assert 4.8 <= end <= 5.08
    lo, hi = record["pitch_working_range_rad"]
    assert lo <= start < end <= hi
    assert record["module_m"] == pytest.approx(record["pitch_curve_length_m"] / (math.pi * 20),
                                               rel=1e-12)
    assert record["teeth"]["driving"]["teeth"] == record["teeth"]["driven"]["teeth"] == 17
    # Backlash j = 0.1 mm by default; the play searches resolve 0.14 um.
    assert record["mesh"]["backlash_min_m"] == pytest.approx(0.1e-3, abs=2e-6)
    design = record["design"]
    assert design["thickness_m"] == pytest.approx(6e-3, rel=1e-12)
    assert design["centre_distance_m"] == pytest.approx(0.03, rel=1e-12)
    assert design["pressure_angle_rad"] == pytest.approx(math.radians(14.5), rel=1e-12)
    assert design["bore"] == "hex:5.5mm"


def test_published_pair_writes_every_file(published):
    out, record = published
    assert {p.name for p in out.iterdir()} == PAIR_FILES
    listed = {Path(path) for path in record["files"].values()}
    assert listed == {out / name for name in PAIR_FILES}
    on_disk = json.loads((out / "mesh_check.json").read_text())
    assert on_disk["verdict"] == record["verdict"]
    assert on_disk["working_range_rad"] == record["working_range_rad"]
    for name in ("driving.stl", "driven.stl"):
        mesh = trimesh.load_mesh(out / name)
        assert mesh.is_watertight and mesh.is_volume, name
        # millimetres: 6 mm slab + 2 mm boss, tens of mm across
        assert mesh.extents[2] == pytest.approx(8.0, abs=1e-4), name
        assert 20.0 < mesh.extents[0] < 60.0, name
    for name in ("pair.png", "ratio.png", "torque.png"):
        assert (out / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", name
    assert (out / "animation.gif").read_bytes()[:6] in (b"GIF87a", b"GIF89a")


def test_elliptical_pair_meshes_all_round(ellipse):
    out, record = ellipse
    assert record["verdict"] == "meshes" and record["closed"] is True
    assert record["working_range_rad"] == [pytest.approx(0.0, abs=1e-12),
                                           pytest.approx(2 * math.pi, abs=1e-12)]
    assert record["teeth"]["driving"]["teeth"] == record["teeth"]["driven"]["teeth"] == 21
    assert record["design"]["eccentricity"] == 0.3
    assert {p.name for p in out.iterdir()} == NO_PICTURES


def test_ratio_table_pair_meshes_all_round(table):
    out, record = table
    assert record["verdict"] == "meshes" and record["closed"] is True
    assert record["design"]["kind"] == "table" and record["design"]["ratio_table_rows"] == 41
    assert record["working_range_rad"] == [pytest.approx(0.0, abs=1e-12),
                                           pytest.approx(2 * math.pi, abs=1e-12)]
    # The mean ratio is 1: the driven gear also turns once and carries 24 teeth.
    assert record["teeth"]["driving"]["teeth"] == record["teeth"]["driven"]["teeth"] == 24
    pitch = np.loadtxt(out / "pitch_curves.csv", delimiter=",", skiprows=1)
    np.testing.assert_allclose(pitch[:, 1] + pitch[:, 2], 0.04, rtol=1e-12)
    assert {p.name for p in out.iterdir()} == NO_PICTURES


def test_pair_that_does_not_mesh_exits_3_without_parts(six_teeth):
    out, proc = six_teeth
    assert proc.returncode == 3, proc.stderr
    record = one_json(proc)
    assert record["verdict"] == "does not mesh" and record["meshes"] is False
    assert any("contact is lost" in reason for reason in record["reasons"])
    assert record["parts"] == {}
    lines = proc.stderr.splitlines()
    assert len(lines) == 1, proc.stderr
    assert lines[0].startswith("aerotail: error: the pair does not mesh: ")
    assert str(out / "mesh_check.json") in lines[0]
    # The check and the pictures are written, the STLs are not.
    assert {p.name for p in out.iterdir()} == NO_PARTS
    on_disk = json.loads((out / "mesh_check.json").read_text())
    assert on_disk["meshes"] is False


BAD_BUILDS = [
    (["--g0", "1.96", "--slope", "0.33/rad"], "--slope", "reaches zero"),
    (["--g0", "3", "--slope", "0.1/rad"], "--slope", "more than 360 deg"),
    (["--g0", "1.96", "--slope", "0.306/rad", "--teeth", "3"], "--teeth", "too few"),
    (["--g0", "1.96", "--slope", "0.306/rad", "--centre-distance", "0cm"], "--centre-distance",
     "must be positive"),
    (["--g0", "1.96", "--slope", "0.306/rad", "--centre-distance", "-3cm"], "--centre-distance",
     "must be positive"),
    (["--g0", "1.96", "--slope", "0.306/rad", "--ellipse", "0.3"], "--ellipse",
     "give exactly one ratio"),
    ([], "--g0", "(got none)"),
    (["--g0", "1.96"], "--slope", "needs both"),
    (["--g0", "1.96", "--slope", "0.306/rad", "--bore", "square:3mm"], "--bore",
     "must be hex:SIZE or round:SIZE"),
    (["--g0", "1.96", "--slope", "0.306/rad", "--bore", "none"], "--bore", "needs a bore"),
    (["--g0", "1.96", "--slope", "0.306/rad", "--bore", "hex:25mm"], None,
     "no driving angle can carry teeth"),
]


@pytest.mark.parametrize("extra, option, words", BAD_BUILDS,
                         ids=["zero-in-turn", "over-360", "3-teeth", "A-0", "A-negative",
                              "two-ratios", "no-ratio", "g0-alone", "square-bore", "no-bore",
                              "huge-bore"])
def test_bad_build_input_exits_2_on_one_line(capsys, tmp_path, extra, option, words):
    options = {"--centre-distance": "3cm", "--teeth": "20"}
    rest = list(extra)
    for key in list(options):
        if key in rest:
            i = rest.index(key)
            options[key] = rest[i + 1]
            del rest[i:i + 2]
    out = tmp_path / "pair"
    args = ["gears", "build", *rest, *[part for item in options.items() for part in item],
            "--out", str(out), "--no-pictures"]
    line = run_error(capsys, args)
    if option is not None:
        assert option in line
    assert words in line
    assert not out.exists()  # nothing written for refused input


def test_missing_ratio_table_exits_2(capsys, tmp_path):
    missing = tmp_path / "missing.csv"
    line = run_error(capsys, ["gears", "build", "--ratio-table", str(missing),
                              "--centre-distance", "4cm", "--teeth", "24",
                              "--out", str(tmp_path / "pair")])
    assert line.startswith("aerotail: error: --ratio-table: cannot read ratio table")
    assert str(missing) in line


# --------------------------------------------------------------------------- gears spur


def test_spur_gear_profile_and_body(spur):
    out, record = spur
    assert {p.name for p in out.iterdir()} == {"profile.csv", "gear.stl", "gear.json"}
    assert record["module_m"] == pytest.approx(2e-3, rel=1e-12)
    assert record["undercut"] is False  # 20 teeth > 17.1 at 20 deg
    path = out / "profile.csv"
    assert path.read_text().splitlines()[0] == "x_mm,y_mm"
    points = np.loadtxt(path, delimiter=",", skiprows=1)
    radius = np.hypot(*points.T)
    # Pitch radius z m / 2 = 20 mm: tips at r + m = 22 mm, roots at
    # r - 1.25 m = 17.5 mm; vertices lie on both circles to well under 1 um.
    assert radius.max() == pytest.approx(22.0, abs=1e-3)
    assert radius.min() == pytest.approx(17.5, abs=1e-3)
    # Centred on the axis: the outline's area centroid is at the origin (20
    # identical teeth; 1 um for the facets).
    x, y = points.T
    cross = x * np.roll(y, -1) - np.roll(x, -1) * y
    area = cross.sum() / 2
    centroid = np.array([((x + np.roll(x, -1)) * cross).sum(),
                         ((y + np.roll(y, -1)) * cross).sum()]) / (6 * area)
    assert area > 0
    np.testing.assert_allclose(centroid, 0.0, atol=1e-3)
    mesh = trimesh.load_mesh(out / "gear.stl")
    assert mesh.is_watertight and mesh.is_volume
    assert mesh.extents[2] == pytest.approx(8.0, abs=1e-4)  # 6 mm face + 2 mm boss, in mm
    assert mesh.extents[0] == pytest.approx(44.0, abs=1e-2)
    assert mesh.volume == pytest.approx(record["volume_m3"] * 1e9, rel=1e-4)


def test_spur_with_rack_writes_the_rack(capsys, tmp_path):
    out = tmp_path / "gear"
    status = main(["gears", "spur", "--teeth", "20", "--module", "2mm", "--pressure-angle", "20deg",
                   "--rack-teeth", "5", "--out", str(out), "--json"])
    captured = capsys.readouterr()
    assert status == 0, captured.err
    record = json.loads(captured.out)
    assert {Path(p).name for p in record["files"].values()} == {
        "profile.csv", "gear.stl", "rack_profile.csv", "rack.stl"}
    path = out / "rack_profile.csv"
    assert path.read_text().splitlines()[0] == "x_mm,y_mm"
    rack = np.loadtxt(path, delimiter=",", skiprows=1)
    # Five pitches of pi m = 6.283 mm along u; from the base 2 m under the
    # roots (-(1.25 + 2) m = -6.5 mm) to the tips (ha m = 2 mm), in mm.
    assert rack[:, 0].max() - rack[:, 0].min() == pytest.approx(5 * math.pi * 2.0, abs=1e-6)
    assert rack[:, 1].min() == pytest.approx(-6.5, abs=1e-6)
    assert rack[:, 1].max() == pytest.approx(2.0, abs=1e-6)
    assert np.count_nonzero(np.isclose(rack[:, 1], 2.0, atol=1e-6)) == 2 * 5  # a tip land per tooth
    mesh = trimesh.load_mesh(out / "rack.stl")
    assert mesh.is_watertight and mesh.is_volume
    assert mesh.extents[2] == pytest.approx(6.0, abs=1e-4)


def test_spur_with_too_few_teeth_exits_2(capsys, tmp_path):
    out = tmp_path / "gear"
    line = run_error(capsys, ["gears", "spur", "--teeth", "3", "--module", "2mm", "--out", str(out)])
    assert line.startswith("aerotail: error: --teeth: ")
    assert "too few" in line
    assert not out.exists()
