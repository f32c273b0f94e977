"""Every ``aerotail cfd`` command against bad input: one line, exit status 2, nothing lost.

The commands that write folders, read STL files or must keep stderr free of
library warnings run on the real entry point in a subprocess (``python -m
aerotail.cli``), so their exit statuses and stderr are the ones a shell
sees; grids of refused values are checked in process through
:func:`aerotail.cli.main`, as in ``test_cli_frame``.  No test here runs
OpenFOAM: every refusal comes before a solver would start.
"""

import gzip
import json
import os
import shutil
import struct
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from aerotail.cli import main
from cfd_cases.records import CASE_SCHEMA, CaseRecord
from cfd_cases.slurm import parse_time_limit
from cfd_cases.spec import CfdCaseSpec
from cfd_cases.writer import CASE_FOLDER, write_case
from cli_helpers import run_error
from geomtools.errors import InvalidDesign
from geomtools.export import StlFileError, read_stl
from geomtools.records import RecordFileError
from stl_bodies import box_triangles

ROOT = Path(__file__).resolve().parents[2]

#: A 20 x 20 x 1 mm plate: the frontal area and reference length of its body.
PLATE_AREA = ["--frontal-area", "4cm2", "--ref-length", "20mm"]


def run(*args, cwd=None) -> subprocess.CompletedProcess:
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT), env.get("PYTHONPATH", "")]).rstrip(os.pathsep)
    return subprocess.run([sys.executable, "-m", "aerotail.cli", *map(str, args)], cwd=cwd or ROOT, env=env,
                          capture_output=True, text=True, timeout=300)


def refused(done: subprocess.CompletedProcess, *words: str) -> str:
    """The one error line of a refused command, which must hold each of ``words``."""
    assert done.returncode == 2, (done.returncode, done.stderr)
    assert done.stdout == ""
    lines = done.stderr.splitlines()
    assert len(lines) == 1, done.stderr
    assert lines[0].startswith("aerotail: error: ")
    for word in words:
        assert word in lines[0], (word, lines[0])
    return lines[0]


def refused_here(capsys, args, *words: str) -> str:
    """As :func:`refused`, in process."""
    line = run_error(capsys, [str(a) for a in args])
    for word in words:
        assert word in line, (word, line)
    return line


# --------------------------------------------------------------------------- bodies and cases


def binary_stl(triangles: np.ndarray, count: int | None = None) -> bytes:
    """A binary STL of ``triangles``; ``count`` is the triangle count its header claims."""
    count = len(triangles) if count is None else count
    data = bytearray(b"test body".ljust(80, b" ") + struct.pack("<I", count))
    for tri in triangles:
        data += struct.pack("<3f", 0.0, 0.0, 0.0) + struct.pack("<9f", *np.ravel(tri)) + b"\0\0"
    return bytes(data)


def ascii_stl(triangles: np.ndarray) -> str:
    lines = ["solid body"]
    for tri in triangles:
        lines += ["  facet normal 0 0 0", "    outer loop",
                  *[f"      vertex {x:.6f} {y:.6f} {z:.6f}" for x, y, z in tri], "    endloop", "  endfacet"]
    return "\n".join(lines + ["endsolid body", ""])


@pytest.fixture(scope="module")
def plate(tmp_path_factory) -> Path:
    """The catalogue plate's part set (design.json and di.stl)."""
    out = tmp_path_factory.mktemp("plate") / "plate"
    done = run("di", "shape", "plate", "--perimeter", "8cm", "--out", out, "--no-preview")
    assert done.returncode == 0, done.stderr
    return out


@pytest.fixture(scope="module")
def written_case(plate, tmp_path_factory) -> Path:
    """A case of the plate as ``cfd case`` writes it (never run)."""
    case = tmp_path_factory.mktemp("written") / "plate-case"
    done = run("cfd", "case", "--design", plate / "design.json", "--out", case)
    assert done.returncode == 0, done.stderr
    return case


@pytest.fixture
def case(written_case, tmp_path) -> Path:
    """A private copy of the written case, free to be broken."""
    copy = tmp_path / "cases" / "plate-case"
    shutil.copytree(written_case, copy)
    return copy


def plate_body():
    from drag_inducers.build import ShapeDesign, build_shape_set

    built = build_shape_set(ShapeDesign("plate", perimeter_m=0.08))
    spec = CfdCaseSpec("plate", built.record["frontal_area_m2"], built.record["reference_length_m"])
    return spec, built.parts["di"]


# --------------------------------------------------------------------------- 1. no data loss


def test_overwrite_never_empties_a_folder_that_holds_no_case(plate, tmp_path):
    folder = tmp_path / "mine"
    folder.mkdir()
    (folder / "keep.txt").write_text("the user's\n")
    for extra in ([], ["--overwrite"]):
        done = run("cfd", "case", "--design", plate / "design.json", "--out", folder, *extra)
        refused(done, "--out", "keep.txt")
        assert (folder / "keep.txt").read_text() == "the user's\n"
        assert sorted(p.name for p in folder.iterdir()) == ["keep.txt"]


def test_out_dot_never_empties_the_current_directory(plate, tmp_path):
    here = tmp_path / "work"
    (here / "sub").mkdir(parents=True)
    (here / "mine.txt").write_text("x")
    for extra in ([], ["--overwrite"]):
        done = run("cfd", "case", "--design", plate / "design.json", "--out", ".", *extra, cwd=here)
        refused(done, "--out", "mine.txt")
        assert sorted(p.name for p in here.iterdir()) == ["mine.txt", "sub"]
    # Even when the current directory is a case: never emptied.
    case = tmp_path / "case-here"
    case.mkdir()
    assert run("cfd", "case", "--design", plate / "design.json", "--out", ".", cwd=case).returncode == 0
    done = run("cfd", "case", "--design", plate / "design.json", "--out", ".", "--overwrite", cwd=case)
    refused(done, "--out", "current directory")
    assert (case / "case.json").is_file() and (case / "system" / "controlDict").is_file()


def test_overwrite_replaces_an_earlier_case(plate, tmp_path):
    case = tmp_path / "c"
    first = run("cfd", "case", "--design", plate / "design.json", "--set", "max_iterations=300", "--out", case)
    assert first.returncode == 0, first.stderr
    (case / "log.simpleFoam").write_text("an earlier run\n")
    (case / "status.json").write_text('{"state": "failed"}\n')
    again = run("cfd", "case", "--design", plate / "design.json", "--set", "max_iterations=400", "--out", case)
    refused(again, "--out", "--overwrite")
    assert json.loads((case / "case.json").read_text())["inputs"]["mesh"]["max_iterations"] == 300
    replaced = run("cfd", "case", "--design", plate / "design.json", "--set", "max_iterations=400", "--out",
                   case, "--overwrite", "--json")
    assert replaced.returncode == 0, replaced.stderr
    assert json.loads(replaced.stdout)["mesh"]["max_iterations"] == 400
    assert json.loads((case / "case.json").read_text())["inputs"]["mesh"]["max_iterations"] == 400
    assert not (case / "log.simpleFoam").exists() and not (case / "status.json").exists()


def test_write_case_follows_the_output_folder_rule(tmp_path, monkeypatch):
    """The library cannot empty a foreign folder or the current directory either,
    and an interrupted case (no case.json yet) is written over and cleaned."""
    spec, body = plate_body()
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "keep.txt").write_text("x")
    with pytest.raises(InvalidDesign) as err:
        write_case(spec, body, mine, overwrite=True)
    assert err.value.field == "out" and "keep.txt" in str(err.value)
    assert [p.name for p in mine.iterdir()] == ["keep.txt"]

    done = write_case(spec, body, tmp_path / "case")
    monkeypatch.chdir(done)
    with pytest.raises(InvalidDesign, match="current directory"):
        write_case(spec, body, Path("."), overwrite=True)
    with pytest.raises(InvalidDesign, match="holds a CFD case already"):
        write_case(spec, body, Path("."))
    assert (done / "case.json").is_file()

    half = tmp_path / "half"
    (half / "system").mkdir(parents=True)
    for name in ("log.simpleFoam", "status.json", ".case.json.k2x9a7_q"):
        (half / name).write_text("left by an interrupted run\n")
    write_case(spec, body, half)
    assert (half / "case.json").is_file()
    assert not any((half / name).exists() for name in ("log.simpleFoam", "status.json", ".case.json.k2x9a7_q"))
    assert CASE_FOLDER.is_own("processor3") and CASE_FOLDER.is_own("log.checkMesh")
    assert not CASE_FOLDER.is_own("600") and not CASE_FOLDER.is_own("notes.txt")


# --------------------------------------------------------------------------- 2. --design files


def _design_with(plate: Path, folder: Path, change) -> Path:
    folder.mkdir()
    record = json.loads((plate / "design.json").read_text())
    change(record)
    shutil.copy(plate / "di.stl", folder / "di.stl")
    (folder / "design.json").write_text(json.dumps(record))
    return folder / "design.json"


@pytest.mark.parametrize("name, content, words", [
    ("empty.json", "", ["is empty"]),
    ("object.json", "{}", ["files.di"]),
    ("list.json", "[1, 2]", ["holds a list"]),
    ("string.json", '"design"', ["holds a string"]),
    ("cut.json", '{"files": {"di": {"fi', ["not valid JSON", "line 1"]),
    ("null.json", "null", ["holds null"]),
    ("binary.json", b"\xff\xfe\x00\x01garbage", ["not a text file"]),
])
def test_a_broken_design_file_is_one_line(capsys, tmp_path, name, content, words):
    path = tmp_path / name
    if isinstance(content, bytes):
        path.write_bytes(content)
    else:
        path.write_text(content)
    refused_here(capsys, ["cfd", "case", "--design", path, "--out", tmp_path / "c"], "--design", str(path), *words)
    assert not (tmp_path / "c").exists()


def test_an_stl_given_as_design_says_use_stl(capsys, plate, tmp_path):
    refused_here(capsys, ["cfd", "case", "--design", plate / "di.stl", "--out", tmp_path / "c"],
                 "--design", "is an STL file", "--stl")


@pytest.mark.parametrize("what, change, words", [
    ("no body file", lambda r: r["files"]["di"].__setitem__("file", "gone.stl"), ["gone.stl", "does not exist"]),
    ("no files", lambda r: r.pop("files"), ["files.di"]),
    ("no area", lambda r: r.pop("reference_area_m2"), ["reference_area_m2", "missing", "--frontal-area"]),
    ("area text", lambda r: r.__setitem__("reference_area_m2", "big"), ["reference_area_m2", "--frontal-area"]),
    ("negative length", lambda r: r.__setitem__("reference_length_m", -1), ["reference_length_m"]),
    ("unit", lambda r: r["files"]["di"].__setitem__("unit", "inch"), ["files.di.unit", "inch"]),
    ("file type", lambda r: r["files"]["di"].__setitem__("file", 3), ["files.di.file"]),
    ("di type", lambda r: r["files"].__setitem__("di", []), ["files.di"]),
])
def test_a_design_record_missing_what_a_case_needs_is_one_line(capsys, plate, tmp_path, what, change, words):
    path = _design_with(plate, tmp_path / "d", change)
    refused_here(capsys, ["cfd", "case", "--design", path, "--out", tmp_path / "c"], "--design", str(path), *words)
    assert not (tmp_path / "c").exists()


def test_a_design_whose_body_is_missing_or_broken(capsys, plate, tmp_path):
    missing = _design_with(plate, tmp_path / "d1", lambda r: None)
    (missing.parent / "di.stl").unlink()
    refused_here(capsys, ["cfd", "case", "--design", missing, "--out", tmp_path / "c"], "--design", "di.stl",
                 "does not exist")
    broken = _design_with(plate, tmp_path / "d2", lambda r: None)
    (broken.parent / "di.stl").write_bytes(b"")
    refused_here(capsys, ["cfd", "case", "--design", broken, "--out", tmp_path / "c"], "--design", "di.stl",
                 "empty")
    nan = (tmp_path / "nan.json")
    nan.write_text((plate / "design.json").read_text().replace('"reference_area_m2": 0.0004',
                                                               '"reference_area_m2": NaN'))
    refused_here(capsys, ["cfd", "case", "--design", nan, "--out", tmp_path / "c"], "--design", "NaN")
    refused_here(capsys, ["cfd", "case", "--design", plate, "--out", tmp_path / "c"], "--design", "is a folder",
                 str(plate / "design.json"))
    refused_here(capsys, ["cfd", "case", "--design", "", "--out", tmp_path / "c"], "--design", "empty")


# --------------------------------------------------------------------------- 3. broken --stl


def _broken_stls(folder: Path) -> dict[str, Path]:
    box = box_triangles()
    files = {}

    def put(name, data):
        files[name] = folder / name
        (files[name].write_bytes if isinstance(data, bytes) else files[name].write_text)(data)

    put("empty.stl", b"")
    put("text.stl", "a shopping list\nmilk\n")
    put("open.stl", binary_stl(box[:-2]))
    put("lying.stl", binary_stl(box, count=1000))
    nan = box.copy()
    nan[3, 1, 2] = np.nan
    put("nan.stl", binary_stl(nan))
    folded = box.copy()
    # Pull one top corner down through the bottom: closed, oriented, yet self-crossing.
    corner = np.all(folded == [10.0, 10.0, 1.0], axis=2)
    folded[corner] = [10.0, 10.0, -0.5]
    put("folded.stl", binary_stl(folded))
    put("body.obj", "o box\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    put("body.stl.gz", gzip.compress(binary_stl(box)))
    two = np.concatenate([box, box_triangles((0.0, 0.0, 0.5), (15.0, 15.0, 2.0))])
    put("two.stl", binary_stl(two))
    put("quad.stl", ascii_stl(box).replace("    endloop", "      vertex 0 0 0\n    endloop", 1))
    put("none.stl", binary_stl(box[:0]))
    return files


@pytest.mark.parametrize("name, words", [
    ("empty.stl", ["empty", "0 bytes"]),
    ("text.stl", ["not an ASCII STL"]),
    ("open.stl", ["not watertight"]),
    ("lying.stl", ["1,000 triangles", "50,084 bytes", "684 bytes"]),
    ("nan.stl", ["not finite", "triangle 4"]),
    ("folded.stl", ["intersects itself"]),
    ("body.obj", ["OBJ"]),
    ("body.stl.gz", ["gzip"]),
    ("two.stl", ["2 separate bodies"]),
    ("quad.stl", ["4 vertices", "triangles"]),
    ("none.stl", ["no triangles"]),
])
def test_a_broken_stl_is_one_line_saying_what_is_broken(tmp_path, name, words):
    files = _broken_stls(tmp_path)
    done = run("cfd", "case", "--stl", files[name], *PLATE_AREA, "--out", tmp_path / "c")
    refused(done, "--stl", name, *words)
    assert not (tmp_path / "c").exists()


def test_ascii_and_binary_stls_of_a_closed_body_are_read_alike(tmp_path):
    box = box_triangles()
    (tmp_path / "a.stl").write_text(ascii_stl(box))
    (tmp_path / "b.stl").write_bytes(binary_stl(box))
    a, b = read_stl(tmp_path / "a.stl", "mm"), read_stl(tmp_path / "b.stl", "mm")
    assert a.is_watertight and b.is_watertight and len(a.vertices) == 8
    assert a.volume == pytest.approx(b.volume) == pytest.approx(4e-7)
    done = run("cfd", "case", "--stl", tmp_path / "a.stl", *PLATE_AREA, "--out", tmp_path / "c")
    assert done.returncode == 0 and done.stderr == "", done.stderr
    with pytest.raises(StlFileError) as err:
        read_stl(tmp_path / "missing.stl", "mm")
    assert err.value.field == "stl" and err.value.reason == "no such file"


# --------------------------------------------------------------------------- 4. broken records


STATUS_FAULTS = [
    ("", ["status.json", "is empty"]),
    ('{"state": "conv', ["status.json", "not valid JSON"]),
    ("[1, 2]", ["status.json", "a list"]),
    ("{}", ["status.json", "'state'"]),
    ('{"state": "done?"}', ["status.json", "'state'", "done?"]),
    ('{"state": "converged", "iterations": "many"}', ["status.json", "'iterations'", "many"]),
    ('{"state": "failed", "log": "/etc/passwd"}', ["status.json", "'log'"]),
    ('{"state": "converged", "wall_time_s": -5}', ["status.json", "'wall_time_s'"]),
]

CASE_FAULTS = [
    ("", ["case.json", "is empty"]),
    ('{"kind": "aerotail-cfd-ca', ["case.json", "not valid JSON"]),
    ("[]", ["case.json", "a list"]),
    ("{}", ["case.json", "not an aerotail case record"]),
    ('{"kind": "aerotail-cfd-case"}', ["case.json", "'inputs'"]),
]


def _case_record_with(case: Path, change) -> None:
    record = json.loads((case / "case.json").read_text())
    change(record)
    (case / "case.json").write_text(json.dumps(record))


CASE_CHANGES = [
    (lambda r: r["inputs"].__setitem__("n_procs", "2"), ["'inputs.n_procs'"]),
    (lambda r: r["inputs"].pop("name"), ["'inputs.name'"]),
    (lambda r: r["inputs"]["mesh"].__setitem__("cd_window", -1), ["cd_window"]),
    (lambda r: r["inputs"]["mesh"].__setitem__("colour", "red"), ["colour"]),
    (lambda r: r["inputs"].__setitem__("frontal_area_m2", None), ["frontal_area_m2"]),
    (lambda r: r.__setitem__("flow_direction", [0, 0]), ["flow_direction"]),
]


@pytest.mark.parametrize("command", [["cfd", "forces"], ["cfd", "run"], ["cfd", "mesh-study"]])
@pytest.mark.parametrize("content, words", STATUS_FAULTS)
def test_a_broken_status_file_is_one_line(capsys, case, command, content, words):
    (case / "status.json").write_text(content)
    refused_here(capsys, [*command, case], "CASE", str(case), *words)


@pytest.mark.parametrize("command", [["cfd", "forces"], ["cfd", "run"], ["cfd", "mesh-study"]])
@pytest.mark.parametrize("content, words", CASE_FAULTS)
def test_a_broken_case_record_is_one_line(capsys, case, command, content, words):
    (case / "case.json").write_text(content)
    refused_here(capsys, [*command, case], "CASE", str(case), *words)


@pytest.mark.parametrize("change, words", CASE_CHANGES)
def test_a_case_record_with_a_wrong_field_is_one_line(capsys, case, change, words):
    _case_record_with(case, change)
    for command in (["cfd", "forces"], ["cfd", "run"]):
        refused_here(capsys, [*command, case], "CASE", "case.json", *words)


def test_a_finished_case_without_force_files_is_one_line(capsys, case):
    (case / "status.json").write_text('{"state": "converged", "iterations": 300}')
    refused_here(capsys, ["cfd", "forces", case], "CASE", "postProcessing", "converged")
    (case / "status.json").unlink()
    (case / "constant" / "triSurface" / "body.stl").unlink()
    refused_here(capsys, ["cfd", "run", case], "CASES", "body.stl")


def test_case_folders_that_are_not_are_refused(capsys, tmp_path, case):
    refused_here(capsys, ["cfd", "forces", tmp_path / "nothing"], "CASE", "no such folder")
    refused_here(capsys, ["cfd", "forces", case / "case.json"], "CASE", "is a file")
    refused_here(capsys, ["cfd", "forces", tmp_path], "CASE", "no case.json")
    refused_here(capsys, ["cfd", "forces", ""], "CASE", "empty")
    refused_here(capsys, ["cfd", "run", case, case.parent / ".." / "cases" / case.name], "CASES", "twice")


def _batch(folder: Path, cases: list[Path], submissions=None) -> Path:
    folder.mkdir(exist_ok=True)
    record = {"kind": "aerotail-cfd-batch", "scheduler": "slurm", "cases": [str(c.resolve()) for c in cases],
              "submissions": submissions or []}
    (folder / "batch.json").write_text(json.dumps(record))
    return folder


BATCH_FAULTS = [
    ("", ["batch.json", "is empty"]),
    ("{", ["batch.json", "not valid JSON"]),
    ("[]", ["batch.json", "a list"]),
    ('{"kind": "aerotail-cfd-batch"}', ["batch.json", "'cases'"]),
    ('{"kind": "aerotail-cfd-batch", "cases": "x", "submissions": []}', ["'cases'"]),
    ('{"kind": "aerotail-cfd-batch", "cases": [], "submissions": [{"job_id": "x", "cases": [], '
     '"log_pattern": "a"}]}', ["job_id"]),
    ('{"kind": "aerotail-cfd-batch", "cases": [], "submissions": [{"job_id": 3, "cases": [], '
     '"log_pattern": "../../etc/passwd"}]}', ["log_pattern"]),
]


@pytest.mark.parametrize("content, words", BATCH_FAULTS)
def test_a_broken_batch_record_is_one_line(capsys, tmp_path, content, words):
    batch = tmp_path / "batch"
    batch.mkdir()
    (batch / "batch.json").write_text(content)
    for command in (["cfd", "status"], ["cfd", "collect"]):
        refused_here(capsys, [*command, batch], "BATCH_DIR", *words)
    refused_here(capsys, ["cfd", "submit", "--slurm", "--dry-run", "--batch-dir", batch], "--batch-dir", *words)


def test_status_and_collect_name_a_broken_case_of_the_batch(capsys, case, tmp_path):
    batch = _batch(case.parent, [case])
    (case / "status.json").write_text('{"state": ')
    for command in (["cfd", "status"], ["cfd", "collect"]):
        refused_here(capsys, [*command, batch], "BATCH_DIR", "status.json", "not valid JSON")
    (case / "status.json").unlink()
    (case / "case.json").write_text("[]")
    for command in (["cfd", "status"], ["cfd", "collect"]):
        refused_here(capsys, [*command, batch], "BATCH_DIR", "case.json", "a list")


def test_a_case_gone_from_a_batch_is_reported_not_a_crash(case, tmp_path):
    gone = case.parent / "gone"
    gone.mkdir()
    batch = _batch(case.parent, [case, gone])
    status = run("cfd", "status", batch, "--json")
    assert status.returncode == 0, status.stderr
    states = {c["name"]: (c["state"], c["reason"]) for c in json.loads(status.stdout)["cases"]}
    assert states["plate-case"][0] == "pending"
    assert states["gone"][0] == "failed" and "no case.json" in states["gone"][1]
    collected = run("cfd", "collect", batch, "--json")
    assert collected.returncode == 0, collected.stderr
    rows = {r["design"]: r for r in json.loads(collected.stdout)["rows"]}
    assert rows["gone"]["status"] == "failed" and rows["plate-case"]["status"] == "pending"


# --------------------------------------------------------------------------- 5. Slurm time limits


@pytest.mark.parametrize("text, words", [
    ("99:99:99", ["minutes (99)", "below 60", "HH:MM:SS"]),
    ("1:60:00", ["minutes (60)"]),
    ("1:00:60", ["seconds (60)"]),
    ("10:75", ["seconds (75)", "MM:SS"]),
    ("1-24", ["hours (24)", "below 24", "D-HH"]),
    ("1-23:60:00", ["minutes (60)", "D-HH:MM:SS"]),
    ("-1", ["Slurm's forms"]),
    ("-1h", ["positive"]),
    ("0", ["positive"]),
    ("00:00:00", ["positive"]),
    ("0:30", ["a minute"]),
    ("366-00", ["365 days"]),
    ("1e9h", ["365 days"]),
    ("soon", ["Slurm's forms"]),
    ("", ["empty"]),
    ("1:2:3:4", ["Slurm's forms"]),
])
def test_malformed_slurm_times_are_refused(capsys, case, text, words):
    refused_here(capsys, ["cfd", "submit", case, "--slurm", "--dry-run", "--time", text], "--time", *words)
    assert not (case.parent / "submit.sbatch").exists()


@pytest.mark.parametrize("text, written", [
    ("90", "0-01:30:00"), ("01:30", "0-00:01:30"), ("36:00:00", "1-12:00:00"), ("2-00", "2-00:00:00"),
    ("1-02:03", "1-02:03:00"), ("1-02:03:04", "1-02:03:04"), ("2h", "0-02:00:00"), ("365-00", "365-00:00:00"),
])
def test_slurm_time_forms_are_accepted(capsys, case, text, written):
    assert main(["cfd", "submit", str(case), "--slurm", "--dry-run", "--time", text, "--json"]) == 0
    captured = capsys.readouterr()
    assert captured.err == ""
    script = Path(json.loads(captured.out)["script"]).read_text()
    assert f"#SBATCH --time={written}\n" in script


def help_text(capsys, *command: str) -> str:
    assert main([*command, "--help"]) == 0
    return " ".join(capsys.readouterr().out.split())


def test_slurm_time_limits_in_the_library_and_the_help(capsys):
    with pytest.raises(InvalidDesign, match="minutes"):
        parse_time_limit("99:99:99")
    assert parse_time_limit("36:00:00") == 129600
    text = help_text(capsys, "cfd", "submit")
    for form in ("MM:SS", "HH:MM:SS", "D-HH:MM:SS", "365 days", "below 60"):
        assert form in text, form


# --------------------------------------------------------------------------- 6. unwritable --out


def test_an_unwritable_or_overlong_out_folder_is_one_line(plate, tmp_path):
    afile = tmp_path / "a-file"
    afile.write_text("x")
    for out, words in [(tmp_path / ("x" * 300), ["--out", "too long"]),
                       ("/proc/aerotail-x", ["--out", "/proc/aerotail-x"]),
                       (afile / "sub", ["--out", "a-file/sub"]),
                       (afile, ["--out", "a-file"])]:
        done = run("cfd", "case", "--design", plate / "design.json", "--out", out)
        refused(done, *words)
        assert "Traceback" not in done.stderr


def test_unwritable_batch_and_csv_files_are_one_line(capsys, case, tmp_path):
    afile = tmp_path / "a-file"
    afile.write_text("x")
    batch = _batch(case.parent, [case])
    for out in (tmp_path / ("y" * 300 + ".csv"), Path("/proc/aerotail-x.csv"), afile / "r.csv", tmp_path):
        refused_here(capsys, ["cfd", "collect", batch, "--out", out], "--out", str(out)[:40])
    refused_here(capsys, ["cfd", "collect", batch, "--out", ""], "--out", "empty")
    for folder in (tmp_path / ("z" * 300), Path("/proc/aerotail-x"), afile / "b", afile):
        refused_here(capsys, ["cfd", "submit", case, "--slurm", "--dry-run", "--batch-dir", folder],
                     "--batch-dir", str(folder)[:40])
    refused_here(capsys, ["cfd", "submit", case, "--slurm", "--dry-run", "--batch-dir", ""], "--batch-dir",
                 "empty")


# --------------------------------------------------------------------------- 7. bounds


@pytest.mark.parametrize("args, words", [
    (["cfd", "case", "--np", "0"], ["--np '0'", "1 to 256"]),
    (["cfd", "case", "--np", "257"], ["--np '257'", "1 to 256"]),
    (["cfd", "case", "--np", "2.5"], ["--np '2.5'", "whole number"]),
    (["cfd", "case", "--np", "lots"], ["--np 'lots'"]),
    (["cfd", "case", "--np", "99999999999999999999"], ["--np", "1 to 256"]),
    (["cfd", "case", "--speed", "0.01"], ["--speed", "0.1 to 100"]),
    (["cfd", "case", "--speed", "400"], ["--speed", "0.1 to 100"]),
    (["cfd", "case", "--speed", "nan"], ["--speed", "finite"]),
    (["cfd", "case", "--set", "max_iterations=99999999"], ["--set max_iterations", "100000"]),
    (["cfd", "case", "--set", "max_iterations=many"], ["--set max_iterations", "'many'"]),
    (["cfd", "case", "--set", "max_iterations=300.5"], ["--set max_iterations", "whole number"]),
    (["cfd", "case", "--set", "max_iterations=1e400"], ["--set max_iterations"]),
    (["cfd", "case", "--set", "max_iterations=100"], ["max_iterations 100", "must exceed"]),
    (["cfd", "case", "--set", "cd_window=2"], ["--set cd_window", "3 to 10000"]),
    (["cfd", "case", "--set", "cd_tolerance=nan"], ["--set cd_tolerance", "finite"]),
    (["cfd", "case", "--set", "cd_tolerance=0"], ["--set cd_tolerance", "positive"]),
    (["cfd", "case", "--set", "relaxation_u=2"], ["--set relaxation_u", "below 2"]),
    (["cfd", "case", "--set", "surface_level=8"], ["--set surface_level", "0 to 7"]),
    (["cfd", "case", "--set", "wake_level=yes"], ["--set wake_level", "whole number"]),
    (["cfd", "case", "--set", "cells_between_levels=0"], ["--set cells_between_levels", "1 to 10"]),
    (["cfd", "case", "--set", "side_clearance_m=1e6"], ["--set side_clearance_m", "0 to 10"]),
    (["cfd", "case", "--set", "base_cells_per_length=64"], ["--set base_cells_per_length", "base cells"]),
    (["cfd", "case", "--set", "turbulence_model=kOmega"], ["--set turbulence_model", "kOmega"]),
    (["cfd", "case", "--set", "=3"], ["--set '=3'", "NAME=VALUE"]),
    (["cfd", "case", "--name", "a b"], ["--name", "a b"]),
])
def test_out_of_range_case_options_are_one_line(capsys, plate, tmp_path, args, words):
    refused_here(capsys, [*args, "--design", plate / "design.json", "--out", tmp_path / "c"], *words)
    assert not (tmp_path / "c").exists()


@pytest.mark.parametrize("args, words", [
    (["cfd", "run", "--np", "0"], ["--np '0'", "1 to 256"]),
    (["cfd", "run", "--np", "300"], ["--np '300'"]),
    (["cfd", "run", "--jobs", "0"], ["--jobs '0'", "1 to 256"]),
    (["cfd", "run", "--jobs", "-2"], ["--jobs '-2'"]),
    (["cfd", "run", "--jobs", "256"], ["--jobs", "cores"]),
    (["cfd", "mesh-study", "--levels", "2"], ["--levels '2'", "3 to 6"]),
    (["cfd", "mesh-study", "--levels", "7"], ["--levels '7'", "3 to 6"]),
    (["cfd", "mesh-study", "--ratio", "1.05"], ["--ratio", "1.1"]),
    (["cfd", "mesh-study", "--ratio", "nan"], ["--ratio 'nan'"]),
    (["cfd", "mesh-study", "--ratio", "inf"], ["--ratio 'inf'"]),
    (["cfd", "mesh-study", "--ratio", "3"], ["--ratio", "at most 2"]),
    (["cfd", "mesh-study", "--levels", "6", "--ratio", "2"], ["--levels", "base cells"]),
    (["cfd", "mesh-study", "--np", "0"], ["--np '0'"]),
    (["cfd", "submit", "--slurm", "--dry-run", "--ntasks-per-case", "0"], ["--ntasks-per-case '0'", "1 to 256"]),
    (["cfd", "submit", "--slurm", "--dry-run", "--ntasks-per-case", "257"], ["--ntasks-per-case '257'"]),
    (["cfd", "submit", "--slurm", "--dry-run", "--max-parallel", "0"], ["--max-parallel '0'", "1 to 100000"]),
    (["cfd", "submit", "--slurm", "--dry-run", "--max-parallel", "100001"], ["--max-parallel '100001'"]),
    (["cfd", "submit", "--slurm", "--dry-run", "--partition", "a b"], ["--partition", "a b"]),
    (["cfd", "submit", "--slurm", "--dry-run", "--partition", ""], ["--partition"]),
])
def test_out_of_range_counts_are_one_line(capsys, case, args, words):
    refused_here(capsys, [*args, case], *words)
    assert not (case / "status.json").exists()


def test_count_ranges_are_documented(capsys):
    for command, options in ((["cfd", "case"], ["1 to 256", "0.1 to 100 m/s", "100000"]),
                             (["cfd", "run"], ["1 to 256"]),
                             (["cfd", "mesh-study"], ["3 to 6", "1.1", "at most 2"]),
                             (["cfd", "submit"], ["1 to 256", "1 to 100000"])):
        text = help_text(capsys, *command)
        for words in options:
            assert words in text, (command, words)


def test_the_command_and_the_library_agree_on_the_ranges():
    from aerotail.cli.cfd_options import COUNT_RANGES
    from cfd_cases.mesh_study import LEVELS_RANGE
    from cfd_cases.slurm import COUNT_RANGES as SLURM_RANGES

    assert COUNT_RANGES["--levels"] == LEVELS_RANGE
    assert COUNT_RANGES["--ntasks-per-case"] == SLURM_RANGES["ntasks_per_case"] == COUNT_RANGES["--np"]
    assert COUNT_RANGES["--max-parallel"] == SLURM_RANGES["max_parallel"]
    with pytest.raises(InvalidDesign) as err:
        CfdCaseSpec("x", 4e-4, 0.02, n_procs=COUNT_RANGES["--np"][1] + 1)
    assert err.value.field == "n_procs"


# --------------------------------------------------------------------------- hostile values found by hand


@pytest.mark.parametrize("args, words", [
    (["cfd", "case", "--out", "c"], ["--design", "exactly one"]),
    (["cfd", "case", "--stl", "", "--out", "c"], ["--stl", "empty"]),
    (["cfd", "case", "--design", "x.json", "--out", ""], ["--out", "empty"]),
    (["cfd", "status", ""], ["BATCH_DIR", "empty"]),
    (["cfd", "status", "/nonexistent-batch"], ["BATCH_DIR", "no such folder"]),
    (["cfd", "collect", "/nonexistent-batch"], ["BATCH_DIR", "no such folder"]),
    (["cfd", "mesh-study", ""], ["CASE", "empty"]),
    (["cfd", "submit", "--slurm"], ["CASES", "--batch-dir"]),
    (["cfd", "submit", "--dry-run", "x"], ["--slurm"]),
])
def test_empty_and_missing_paths_are_one_line(capsys, tmp_path, monkeypatch, args, words):
    monkeypatch.chdir(tmp_path)
    refused_here(capsys, args, *words)
    assert list(tmp_path.iterdir()) == []


def test_stl_options_against_hostile_values(capsys, plate, tmp_path):
    stl = plate / "di.stl"
    refused_here(capsys, ["cfd", "case", "--stl", stl, "--out", tmp_path / "c"], "--frontal-area", "required")
    refused_here(capsys, ["cfd", "case", "--stl", plate, *PLATE_AREA, "--out", tmp_path / "c"], "--stl",
                 "is a folder")
    refused_here(capsys, ["cfd", "case", "--stl", stl, "--frontal-area", "0", "--ref-length", "20mm",
                          "--out", tmp_path / "c"], "--frontal-area", "positive")
    refused_here(capsys, ["cfd", "case", "--stl", stl, "--frontal-area", "inf", "--ref-length", "20mm",
                          "--out", tmp_path / "c"], "--frontal-area", "finite")
    refused_here(capsys, ["cfd", "case", "--stl", stl, "--frontal-area", "4cm2", "--ref-length", "2m",
                          "--out", tmp_path / "c"], "--ref-length", "wrong units")
    refused_here(capsys, ["cfd", "case", "--stl", stl, *PLATE_AREA, "--out", tmp_path / "a b"], "--out",
                 "--name")
    assert not any(tmp_path.iterdir())


# --------------------------------------------------------------------------- 9. records round trip


def test_a_case_record_reads_back_as_written(tmp_path):
    spec, body = plate_body()
    case = write_case(spec, body, tmp_path / "case")
    written = json.loads((case / "case.json").read_text())
    assert list(written)[:2] == ["schema", "kind"] and written["schema"] == CASE_SCHEMA.tag
    record = CaseRecord.from_record(case)
    assert record.spec() == spec
    assert record.inputs == spec.to_record() and record.tunnel == written["tunnel"]
    assert record.flow_direction == (0.0, 0.0, 1.0) and record.folder == case


@pytest.mark.parametrize("change, words", [
    (lambda r: r.__setitem__("schema", "aerotail-cfd-case/9"), ["aerotail-cfd-case/9", "not"]),
    (lambda r: r.__setitem__("schema", "aerotail-ranking/1"), ["aerotail-ranking/1"]),
    (lambda r: r.pop("flow_direction"), ["'flow_direction'"]),
    (lambda r: r["inputs"].__setitem__("ref_length_m", float("nan")), ["NaN"]),
    (lambda r: r.__setitem__("tunnel", [1]), ["'tunnel'"]),
])
def test_a_case_record_of_another_schema_or_with_a_bad_field_is_refused(tmp_path, change, words):
    spec, body = plate_body()
    case = write_case(spec, body, tmp_path / "case")
    _case_record_with(case, change)
    with pytest.raises(RecordFileError) as err:
        CaseRecord.from_record(case)
    assert "case.json" in str(err.value) and err.value.field == "case"
    for word in words:
        assert word in str(err.value), (word, str(err.value))
