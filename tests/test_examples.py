"""The scripts of ``examples/`` run as a user would run them, and do what they say."""

import subprocess
import sys
from pathlib import Path

import pytest

from drag_inducers.design_record import DesignRecord
from gears.pair_record import MeshingRecord
from geomtools.export import read_stl

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def run_example(name: str, *args: str, cwd: Path) -> str:
    """Run ``examples/NAME`` in ``cwd`` and return its standard output."""
    proc = subprocess.run([sys.executable, str(EXAMPLES / name), *args], cwd=cwd, capture_output=True,
                          text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr
    return proc.stdout


def test_every_example_is_tested():
    assert sorted(p.name for p in EXAMPLES.glob("*.py")) == ["cfd_case_of_shape.py", "di_design.py",
                                                             "gear_pair_from_table.py"]


def test_di_design_writes_its_parts_and_prints_three_torques(tmp_path):
    out = run_example("di_design.py", "c2", cwd=tmp_path)
    record = DesignRecord.from_record(tmp_path / "c2")
    assert {p.name for p in (tmp_path / "c2").glob("*.stl")} == {"di.stl", "film.stl", "frame.stl",
                                                                 "mould.stl", "rotor.stl", "tail.stl"}
    body = read_stl(record.body_path, record.body_unit)
    assert body.is_watertight
    torques = [float(line.split(":")[1].split()[0]) for line in out.splitlines() if "mN m" in line]
    assert len(torques) == 3 and all(t > 0 for t in torques)


@pytest.mark.slow
def test_gear_pair_from_table_meshes_and_writes_both_gears(tmp_path):
    out = run_example("gear_pair_from_table.py", "pair", cwd=tmp_path)
    check = MeshingRecord.from_record(tmp_path / "pair" / "mesh_check.json")
    assert check.meshes and "verdict: meshes" in out
    for part in ("driving.stl", "driven.stl"):
        assert read_stl(tmp_path / "pair" / part, "mm").is_watertight


def test_cfd_case_of_shape_writes_a_case_of_the_cup(tmp_path):
    out = run_example("cfd_case_of_shape.py", "hemi", cwd=tmp_path)
    case = tmp_path / "hemi" / "case"
    assert (case / "constant" / "triSurface").is_dir() and (case / "system" / "controlDict").is_file()
    design = DesignRecord.from_record(tmp_path / "hemi" / "shape")
    assert design.reference_area_m2 == pytest.approx(0.12 ** 2 / (4 * 3.141592653589793), rel=0.01)
    assert f"aerotail cfd run {Path('hemi') / 'case'}" in out
