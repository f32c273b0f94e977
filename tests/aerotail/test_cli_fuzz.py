"""Hypothesis-generated invocations of every command, as a hostile user types them.

Each command's options are read from the command itself, so a new option is
fuzzed without a change here.  Every value is drawn from a pool of good and
bad values of the option's type (quantities with and without units, wrong
units, nan, inf, zero, negative, huge, empty; counts; names; corrupt record
files; a device that never ends, ``/dev/zero``, where a file is read; hostile
output paths).  Each invocation runs through ``main`` in a
fresh copy of a sandbox folder, and must:

- end with status 0, 2 or 3 (3 only for ``gears build``), never a traceback;
- on failure print exactly one stderr line ``aerotail: error: ...``, and on
  success print on stderr nothing but ``aerotail:`` lines (progress);
- write and remove nothing in the sandbox outside the paths it was given to
  write (``--out``, ``--plot``, ``--batch-dir``, a study's default folder).

The records the commands read back (design.json, case.json, status.json,
mesh_check.json, pitch_curves.csv, ranking.json) are fuzzed on their own at
the end of this file: corrupted copies of good ones, each command reading
them within a time budget.

Commands whose good inputs start minutes of work (OpenFOAM runs, a whole
study, a non-circular gear pair) always get one input that must be refused,
so the fuzz covers their checks without starting that work.  Every test
counts the invocations it made; the counts add up to more than a thousand.
"""

from __future__ import annotations

import contextlib
import faulthandler
import io
import json
import math
import os
import shutil
import sys
import time
from pathlib import Path

import click
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from aerotail.cli import cli, main
from aerotail.cli._common import QuantityType, _OutFolder
from geomtools.units import KINDS

# --------------------------------------------------------------------------- pools

HOSTILE_PATHS = ["", ".", "..", "user", "user/keep.txt", "afile.txt", "afile.txt/sub", "missing",
                 "x" * 300, "/proc/aerotail-fuzz", "bin.dat", "empty.json", "list.json", "/dev/zero"]
OUT_PATHS = ["out", "out/deeper", "", ".", "..", "user", "afile.txt", "afile.txt/sub", "x" * 300,
             "/proc/aerotail-fuzz", "old-out"]
RECORD_FILES = ["empty.json", "list.json", "string.json", "object.json", "truncated.json", "bin.dat",
                "text.stl", "empty.stl", "afile.txt", "user", "missing.json", "/dev/zero"]
CASE_FOLDERS = ["case-corrupt", "case-list", "case-empty-status", "case-nothing", "user", "afile.txt",
                "missing", ""]
BAD_STUDIES = ["bad.toml", "unknown-key.toml", "empty.json", "bin.dat", "missing.toml", "user",
               "afile.txt", "wrong-types.toml", "/dev/zero"]
COUNTS = ["-1", "0", "1", "2", "3", "5", "8", "24", "100000", "1e3", "x", "", "2.5"]
FLOATS = ["1.5", "1.3", "1.0", "0", "-2", "nan", "inf", "1e9", "x", ""]
WORDS = ["", "x", "bogus", "x" * 300, "ü", "1", "-"]

#: Known good values of string options, beside the hostile words.
CHOICES = {
    "--film": ["dome", "flat", "semi-cylinder"],
    # Cheap formats and refused ones: a STEP build takes seconds a part.
    "--formats": ["stl", "STL", "dxf", "3mf", "stl,iges", ",", "stl,,dxf"],
    "--arch": ["short", "long"],
    "--style": ["1", "2", "3"],
    "--material": ["pla", "petg", "tough-2000", "abs"],
    "--preset": ["ci", "standard"],
    "--actuator": ["ideal", "linear-motor"],
    "--method": ["event", "rk4"],
    "--bore": ["hex:5.5mm", "round:5mm", "none", "hex:-1mm", "square:3mm"],
    "--expression": ["1.96 - 0.306*theta", "theta**", "0*theta", "__import__('os')"],
    "--set": ["max_iterations=40", "wake_levl=3", "=", "depth=2cm", "max_iterations=-1"],
    "--name": ["case-a", ""],
    "--partition": ["debug", "a b"],
    "--time": ["01:00:00", "99:99:99", "90min", "-1", "x", "0"],
    "--metric": ["tau_amv", "tau_point", "bogus"],
    "--extents": ["exact", "spec", "bogus"],
    "--stl-unit": ["m", "mm", "inch"],
    "--format": ["full", "rank", "bogus"],
    "name": ["hemisphere", "plate", "list", "bogus"],
}

#: Arguments of commands whose good values would start long work: only these.
ARGUMENT_POOLS = {
    ("study", "run"): {"study_file": BAD_STUDIES},
    # Folders of no finished study: a study's folder would get its report written again.
    ("study", "report"): {"out_dir": HOSTILE_PATHS + CASE_FOLDERS + ["old-out"]},
    ("cfd", "run"): {"cases": CASE_FOLDERS},
    ("cfd", "forces"): {"case": CASE_FOLDERS},
    ("cfd", "mesh-study"): {"case": CASE_FOLDERS},
    ("cfd", "submit"): {"cases": CASE_FOLDERS},
    ("cfd", "status"): {"batch_dir": CASE_FOLDERS + ["batch-corrupt"]},
    ("cfd", "collect"): {"batch_dir": CASE_FOLDERS + ["batch-corrupt"]},
    ("rank",): {"results": ["cds.csv", "cds-bad.csv", "cds-huge-cd.csv", "case-corrupt", "user",
                            "empty.json", "bin.dat", "missing.csv", "/dev/zero"]},
    # A catalogue shape and folders of no design: a DI or a pair would be built and sliced.
    ("prints",): {"folder": HOSTILE_PATHS + ["plate", "case-nothing", "old-out"]},
}

#: One input each invocation of these commands gets, that must be refused.
POISON = {
    ("gears", "build"): [("--teeth", ["0", "-3", "x", "2.5"]),
                         ("--centre-distance", ["0", "-3cm", "nan", "inf", "12kg"])],
    ("gears", "choose"): [("--teeth", ["0,14", "x", "14,,16", "2.5"]),
                          ("--centre-distance", ["0", "-3cm", "nan", "inf", "12kg"])],
    ("cfd", "run"): [("--jobs", ["0", "-1", "x"])],
    ("cfd", "mesh-study"): [("--levels", ["0", "2", "x"])],
    # Every search invocation refused (an accepted one would start real tail
    # cases), by a --set that a later drawn --set cannot undo.
    ("di", "search"): [("--set", ["n_ribs=5:3", "film=cone", "dome_depth_ratio=9:10", "style=3"])],
    # The same for the gear search (an accepted one would build pairs for minutes):
    # a --resolution item that a later drawn one cannot undo.
    ("gears", "search"): [("--resolution", ["samples=100000", "samples=x", "bogus=3", "=",
                                            "placements_per_pitch=0"])],
}

#: Paths a command may write into, by option; the study's default folder.
OUTPUT_OPTIONS = {"--out", "--plot", "--batch-dir"}
DEFAULT_OUTPUTS = {("study", "run"): ["study-out"]}

#: Examples per command: enough to cover its options, bounded in time.
EXAMPLES = {
    ("frame", "budget"): 100, ("frame", "optimise"): 70, ("di", "torque"): 100, ("di", "speed"): 100,
    ("di", "build"): 45, ("di", "shape"): 45, ("study", "run"): 50, ("study", "report"): 20, ("cfd", "case"): 50,
    ("cfd", "run"): 40, ("cfd", "forces"): 40, ("cfd", "mesh-study"): 40, ("cfd", "submit"): 40,
    ("cfd", "status"): 30, ("cfd", "collect"): 30, ("cfd", "tail-case"): 30, ("cfd", "rotor-case"): 30, ("gears", "design"): 100,
    ("gears", "simulate"): 50, ("gears", "spur"): 30, ("gears", "build"): 50, ("gears", "strength"): 30,
    ("gears", "choose"): 20, ("gears", "search"): 30, ("rank",): 50, ("di", "search"): 30, ("prints",): 40,
}


def quantity_pool(qtype: QuantityType) -> list[str]:
    examples = KINDS[qtype.kind].examples
    wrong = "12kg" if qtype.kind != "mass" else "12cm"
    return ["1", "0.5", "3", "20", f"2{examples[0]}", f"15{examples[-1]}", "0", "-1", "nan", "inf",
            "-inf", "", " ", "1e300", "1e-300", wrong, "abc", "1..2"]


def pool_for(path: tuple[str, ...], param: click.Parameter) -> list[str]:
    label = param.opts[0] if param.opts else param.name
    if isinstance(param, click.Argument) and param.name in ARGUMENT_POOLS.get(path, {}):
        return ARGUMENT_POOLS[path][param.name]
    if label in OUTPUT_OPTIONS or isinstance(param.type, _OutFolder):
        return OUT_PATHS
    if isinstance(param.type, QuantityType):
        return quantity_pool(param.type)
    if label in ("--design",):
        return RECORD_FILES + ["plate/design.json"]
    if label in ("--stl",):
        return RECORD_FILES + ["plate/di.stl"]
    if label in ("--measured", "--ratio-table"):
        return RECORD_FILES + ["measured.csv", "ratio.csv"]
    if isinstance(param.type, click.Path):
        return HOSTILE_PATHS
    if isinstance(param.type, click.types.IntParamType):
        return COUNTS
    if isinstance(param.type, click.types.FloatParamType):
        return FLOATS
    if isinstance(param.type, click.Choice):
        return list(param.type.choices) + WORDS[:3]
    return CHOICES.get(label, []) + WORDS


def leaf_commands():
    out = []

    def walk(command, path, ctx):
        if isinstance(command, click.Group):
            for name in sorted(command.list_commands(ctx)):
                walk(command.get_command(ctx, name), path + (name,), ctx)
        else:
            out.append((path, command))

    walk(cli, (), click.Context(cli))
    return out


COMMANDS = leaf_commands()


# --------------------------------------------------------------------------- the sandbox


@pytest.fixture(scope="module")
def sandbox(tmp_path_factory):
    """The folder every invocation starts from a copy of."""
    root = tmp_path_factory.mktemp("fuzz-sandbox")
    (root / "user").mkdir()
    (root / "user" / "keep.txt").write_text("a user's file\n")
    (root / "old-out").mkdir()
    (root / "afile.txt").write_text("just a file\n")
    texts = {"empty.json": "", "list.json": "[1, 2]", "string.json": '"a string"', "object.json": "{}",
             "truncated.json": '{"inputs": {"name": ', "text.stl": "this is not an STL\n", "empty.stl": "",
             "bad.toml": "name = [unclosed\n", "unknown-key.toml": 'name = "x"\nflavour = "mint"\n',
             "wrong-types.toml": 'name = 3\n[limits]\nframe_length = "12kg"\n',
             "cds.csv": "design,cd\nd1,1.4\nd2,1.2\nd3,1.5\n", "cds-bad.csv": "design,cd\nd1,abc\n",
             "cds-huge-cd.csv": "design,cd\nd1,1e300\nd2,1.2\n",
             "measured.csv": "design,torque_Nm\nd1,0.02\nd9,0.01\n",
             "ratio.csv": "theta_rad,ratio\n0,1.96\n1,1.6\n2,1.3\n3,1.0\n"}
    for name, text in texts.items():
        (root / name).write_text(text)
    (root / "bin.dat").write_bytes(bytes(range(256)) * 8)
    for folder, files in {"case-corrupt": {"case.json": "{", "status.json": "{"},
                          "case-list": {"case.json": "[1]", "status.json": "[]"},
                          "case-empty-status": {"case.json": "{}", "status.json": ""},
                          "case-nothing": {},
                          "batch-corrupt": {"batch.json": "{not json"}}.items():
        (root / folder).mkdir()
        for name, text in files.items():
            (root / folder / name).write_text(text)
    # A real design, for cfd case: the smallest catalogue shape.
    status = main(["di", "shape", "plate", "--perimeter", "8cm", "--no-preview", "--out", str(root / "plate"),
                   "--json"])
    assert status == 0
    return root


def snapshot(root: Path) -> dict[str, tuple[int, int]]:
    state = {}
    for folder, dirs, files in os.walk(root):
        for name in dirs + files:
            path = Path(folder) / name
            rel = path.relative_to(root).as_posix()
            info = path.lstat()
            state[rel] = (info.st_size if path.is_file() else -1, info.st_mtime_ns if path.is_file() else 0)
    return state


def allowed(rel: str, roots: list[str], parents: bool = False) -> bool:
    """``rel`` lies in an output root, or, with ``parents`` (a run that
    wrote its output), is a folder made on the way to one (``out`` for
    ``--out out/deeper``)."""
    for root in roots:
        if not root or root.startswith("/"):
            continue
        root = os.path.normpath(root)
        if root in (".", "..") or root.startswith(".."):
            continue
        if rel == root or rel.startswith(root + "/") or (parents and root.startswith(rel + "/")):
            return True
    return False


@contextlib.contextmanager
def inside(folder: Path):
    before = os.getcwd()
    os.chdir(folder)
    try:
        yield
    finally:
        os.chdir(before)


def invoke(args: list[str], where: Path) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with inside(where), contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        status = main(args)
    return status, out.getvalue(), err.getvalue()


# --------------------------------------------------------------------------- the fuzz


def draw_invocation(data, path, command) -> tuple[list[str], list[str]]:
    """The argument list, and the paths it may write."""
    args: list[str] = list(path)
    roots = list(DEFAULT_OUTPUTS.get(path, []))
    poisoned = POISON.get(path)
    if poisoned:
        option, values = data.draw(st.sampled_from(poisoned))
        args += [option, data.draw(st.sampled_from(values))]
    for param in command.params:
        if isinstance(param, click.Option) and param.opts[0] in ("--help", "-h"):
            continue
        # An argument with a pool of its own is always given: left out, it
        # would start the long work (the built-in study, for one).
        forced = isinstance(param, click.Argument) and param.name in ARGUMENT_POOLS.get(path, {})
        chance = 0.85 if param.required else 0.3
        if not forced:
            if not data.draw(st.booleans() if chance == 0.3 else st.sampled_from([True] * 6 + [False])):
                continue
            if chance == 0.3 and data.draw(st.booleans()):
                continue
        if isinstance(param, click.Option) and param.is_flag:
            args.append(param.opts[0])
            continue
        pool = pool_for(path, param)
        if isinstance(param, click.Argument):
            count = 1 if param.nargs == 1 else data.draw(st.integers(1, 2))
            values = [data.draw(st.sampled_from(pool)) for _ in range(count)]
            args += values
            continue
        repeats = data.draw(st.integers(1, 2)) if param.multiple else 1
        for _ in range(repeats):
            value = data.draw(st.sampled_from(pool))
            args += [param.opts[0], value]
            if param.opts[0] in OUTPUT_OPTIONS:
                roots.append(value)
    return args, roots


def check(args, roots, status, out, err, before, after, path):
    shown = " ".join(repr(a) if not a or " " in a else a for a in args)
    assert status in ({0, 2, 3} if path in (("gears", "build"), ("gears", "choose")) else {0, 2}), (shown, status, err)
    assert "Traceback" not in err, (shown, err)
    lines = err.splitlines()
    if status != 0:
        assert len(lines) == 1 and lines[0].startswith("aerotail: error: "), (shown, err)
    else:
        assert all(line.startswith("aerotail: ") for line in lines), (shown, err)
    changed = {rel for rel in before.keys() | after.keys() if before.get(rel) != after.get(rel)}
    outside = sorted(rel for rel in changed if not allowed(rel, roots, parents=status == 0))
    assert outside == [], (shown, outside)
    if status != 0:
        # A refused invocation leaves no new folder behind either (beyond its --out).
        assert all(rel in before or allowed(rel, roots) for rel in after), shown


@pytest.mark.parametrize("path, command", COMMANDS, ids=[" ".join(p) for p, _ in COMMANDS])
def test_fuzzed_invocations_fail_cleanly_and_write_only_their_output(sandbox, tmp_path, path, command):
    budget = EXAMPLES.get(path)
    assert budget, f"no fuzz budget for the new command {' '.join(path)}"
    count = {"n": 0}
    work = tmp_path / "w"

    @settings(max_examples=budget, deadline=None, database=None, derandomize=True,
              suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow,
                                     HealthCheck.data_too_large])
    @given(data=st.data())
    def fuzz(data):
        if work.exists():
            shutil.rmtree(work)
        shutil.copytree(sandbox, work, symlinks=True)
        args, roots = draw_invocation(data, path, command)
        before = snapshot(work)
        status, out, err = invoke(args, work)
        after = snapshot(work)
        count["n"] += 1
        check(args, roots, status, out, err, before, after, path)

    fuzz()
    sys.stdout.write(f"\n{' '.join(path)}: {count['n']} invocations\n")
    # A command with few distinct inputs (cfd forces: a case folder and a
    # flag) ends early, once hypothesis has tried every one of them.
    assert count["n"] >= min(budget * 0.9, 20)


def test_the_budgets_add_up_to_over_a_thousand_invocations():
    assert {p for p, _ in COMMANDS} == set(EXAMPLES)
    assert sum(EXAMPLES.values()) >= 1000


# --------------------------------------------------------------------------- records read back
#
# Every record a command reads back is input: a design.json, a case's case.json
# and status.json, a pair's mesh_check.json and pitch_curves.csv, a ranking's
# ranking.json.  Each is corrupted here as a hostile user (or a crash, or a
# stray editor) leaves it: cut short, emptied, binary, a key gone, a value of
# the wrong type, NaN, infinities, huge numbers, huge resolutions.  The command
# that reads it back must refuse in one line with status 2, or do its job
# (status 0) when the corruption touched nothing it relies on; never a
# traceback, never status 1, and never past a time budget (a record holding a
# huge sampling resolution once ran without end).  The good folders are made
# once; each invocation runs on a fresh copy of the one it corrupts.

#: Seconds one invocation may take: the slowest good one (gears strength's
#: rebuild of a small pair) takes about 2 s on the 2-core CI machine.
RECORD_BUDGET_S = 30.0

#: Replacement values of a key: wrong types, non-finite and huge numbers.
HOSTILE_VALUES = [None, "x", "", [], {}, True, math.nan, math.inf, -math.inf, 1e308, -1e308, 10 ** 9,
                  -1, 0, 1e-300, "1e9", [[[[1]]]]]
#: Whole-file corruptions.
HOSTILE_FILES = ["truncate", "empty", "binary", "list", "deep", "bom"]


def _key_paths(value, prefix=(), depth=6):
    """Every key path of a JSON value: each key of an object, the first and last item of a list."""
    if prefix:
        yield prefix
    if len(prefix) >= depth:
        return
    if isinstance(value, dict):
        for key, item in value.items():
            yield from _key_paths(item, (*prefix, key), depth)
    elif isinstance(value, list) and value:
        for index in sorted({0, len(value) - 1}):
            yield from _key_paths(value[index], (*prefix, index), depth)


def _set_path(record, path, value):
    *head, last = path
    for key in head:
        record = record[key]
    if value is _DELETE:
        del record[last]
    else:
        record[last] = value


_DELETE = object()


def _corrupt_file(path: Path, how: str, fraction: float) -> None:
    data = path.read_bytes()
    if how == "truncate":
        path.write_bytes(data[:int(len(data) * fraction)])
    elif how == "empty":
        path.write_bytes(b"")
    elif how == "binary":
        path.write_bytes(bytes(range(256)) * 4)
    elif how == "list":
        path.write_text("[1, 2, 3]")
    elif how == "deep":
        path.write_text("[" * 100_000 + "]" * 100_000)
    elif how == "bom":
        path.write_bytes(b"\xef\xbb\xbf" + data)


def _corrupt_csv(path: Path, data) -> str:
    """Corrupt a CSV table (pitch_curves.csv): a cell, a row, the header or the file."""
    lines = path.read_text().splitlines()
    how = data.draw(st.sampled_from(["cell", "row", "header", "file"]))
    if how == "file":
        kind = data.draw(st.sampled_from(HOSTILE_FILES))
        _corrupt_file(path, kind, data.draw(st.floats(0.0, 1.0)))
        return f"file:{kind}"
    if how == "header":
        lines[0] = data.draw(st.sampled_from(["", "theta_rad,r1_m,r2_m", "x,y,z,w", "theta_rad,r1_m,r2_m,phi_rad,extra"]))
    else:
        row = data.draw(st.integers(1, len(lines) - 1))
        if how == "row":
            lines[row] = data.draw(st.sampled_from(["", "1,2,3", "a,b,c,d", "1,2,3,4,5"]))
        else:
            cells = lines[row].split(",")
            cells[data.draw(st.integers(0, 3))] = data.draw(st.sampled_from(["nan", "inf", "-1", "0", "1e308", "x", ""]))
            lines[row] = ",".join(cells)
    path.write_text("\n".join(lines) + "\n")
    return f"{how}"


def _corrupt_json(path: Path, data) -> str:
    """Corrupt a JSON record: the whole file, or one key (deleted or given a hostile value)."""
    record = json.loads(path.read_text())
    paths = list(_key_paths(record))
    if not paths or data.draw(st.integers(0, 5)) == 0:
        how = data.draw(st.sampled_from(HOSTILE_FILES))
        _corrupt_file(path, how, data.draw(st.floats(0.0, 1.0)))
        return f"file:{how}"
    key = data.draw(st.sampled_from(paths))
    value = data.draw(st.sampled_from([_DELETE] + HOSTILE_VALUES))
    _set_path(record, key, value)
    path.write_text(json.dumps(record, allow_nan=True))
    return f"{'.'.join(map(str, key))} = {'(deleted)' if value is _DELETE else repr(value)}"


@pytest.fixture(scope="module")
def record_sandbox(tmp_path_factory):
    """Good folders whose records are corrupted: a T-frame design and a catalogue shape,
    a tunnel case, a finished tail case, a meshing gear pair, a ranking folder."""
    from cfd_cases.records import CaseState, CaseStatus
    from drag_inducers.design_record import DesignRecord
    from gears.body import BodySpec, Bore, BoreKind
    from gears.pair import GearPairDesign, build_pair, write_pair
    from tail_cases import write_tail_case

    root = tmp_path_factory.mktemp("records")
    for args in (["di", "build", "--ribs", "2", "--rim", "3.5cm", "--no-preview", "--out", str(root / "t2")],
                 ["di", "shape", "plate", "--perimeter", "8cm", "--no-preview", "--out", str(root / "plate")],
                 ["cfd", "case", "--design", str(root / "plate" / "design.json"), "--out", str(root / "tunnel")]):
        assert main([*args, "--json"]) == 0
    # A tunnel case the runner has finished, as far as its status says (no solver output).
    CaseStatus(CaseState.CONVERGED, iterations=40).write(root / "tunnel")
    write_tail_case(root / "tails" / "t2", DesignRecord.from_record(root / "t2").record, 13e-3)
    pair = build_pair(GearPairDesign(centre_distance_m=0.03, body=BodySpec(6e-3, Bore(BoreKind.HEX, 5.5e-3)),
                                     g0=1.5, slope_per_rad=0.0, turn_rad=math.pi, teeth=8,
                                     pressure_angle_rad=math.radians(20.0), mesh_samples_per_pitch=8))
    write_pair(pair, root / "built", pictures=False)
    (root / "pair").mkdir()
    for name in ("mesh_check.json", "pitch_curves.csv"):
        shutil.copy(root / "built" / name, root / "pair" / name)
    (root / "cds.csv").write_text("design,cd\na.1,1.4\na.2,1.45\n")
    assert main(["rank", str(root / "cds.csv"), "--omega", "150rad/s", "--out", str(root / "ranked"),
                 "--no-plot", "--json"]) == 0
    return root


JUMP_ARGS = ["--body-mass", "100g", "--jump-height", "1m", "--stroke", "0.2m"]

#: The record files corrupted, each with the commands that read it back
#: (paths relative to the copy of the sandbox an invocation runs in).
RECORD_TARGETS = {
    "design.json (T frame)": ("t2/design.json", [["cfd", "tail-case", "--design", "t2/design.json", "--out", "out"],
                                                 ["prints", "t2", "--no-slice", "--out", "out"]]),
    "design.json (shape)": ("plate/design.json", [["cfd", "case", "--design", "plate/design.json", "--out", "out"]]),
    "case.json (tunnel)": ("tunnel/case.json", [["cfd", "forces", "tunnel", "--json"]]),
    "status.json (tunnel)": ("tunnel/status.json", [["cfd", "forces", "tunnel", "--json"]]),
    "case.json (tail)": ("tails/t2/case.json", [["cfd", "forces", "tails/t2", "--json"],
                                                ["rank", "tails", "--omega", "150rad/s", "--metric", "tau_cfd",
                                                 "--out", "out", "--no-plot"]]),
    "status.json (tail)": ("tails/t2/status.json", [["rank", "tails", "--omega", "150rad/s", "--metric",
                                                     "tau_cfd", "--out", "out", "--no-plot"]]),
    "mesh_check.json": ("pair/mesh_check.json", [["gears", "strength", "pair", "--torque", "0.3N*m", "--json"],
                                                 ["gears", "simulate", *JUMP_ARGS, "--pair", "pair", "--json"]]),
    "pitch_curves.csv": ("pair/pitch_curves.csv", [["gears", "strength", "pair", "--torque", "0.3N*m", "--json"],
                                                   ["gears", "simulate", *JUMP_ARGS, "--pair", "pair", "--json"]]),
    "ranking.json": ("ranked/ranking.json", [["rank", "cds.csv", "--omega", "150rad/s", "--out", "ranked",
                                              "--no-plot"]]),
}
#: Corrupted copies tried per record file (each runs every command that reads it).
RECORD_EXAMPLES = {"mesh_check.json": 14, "pitch_curves.csv": 8}


def _run_within_budget(args, where):
    # A watchdog that ends the run with every thread's traceback, should a
    # command hang: the test then fails with where it hung.
    faulthandler.dump_traceback_later(3 * RECORD_BUDGET_S, exit=True)
    started = time.monotonic()
    try:
        status, out, err = invoke(args, where)
    finally:
        faulthandler.cancel_dump_traceback_later()
    return status, out, err, time.monotonic() - started


@pytest.mark.parametrize("target", list(RECORD_TARGETS))
def test_corrupt_records_read_back_are_refused_in_one_line(record_sandbox, tmp_path, target):
    relative, commands = RECORD_TARGETS[target]
    count = {"n": 0}
    work = tmp_path / "w"

    @settings(max_examples=RECORD_EXAMPLES.get(target, 10), deadline=None, database=None, derandomize=True,
              suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow,
                                     HealthCheck.data_too_large])
    @given(data=st.data())
    def fuzz(data):
        if work.exists():
            shutil.rmtree(work)
        shutil.copytree(record_sandbox, work, symlinks=True, ignore=shutil.ignore_patterns("built"))
        path = work / relative
        what = _corrupt_csv(path, data) if path.suffix == ".csv" else _corrupt_json(path, data)
        for args in commands:
            shutil.rmtree(work / "out", ignore_errors=True)
            status, out, err, seconds = _run_within_budget(args, work)
            count["n"] += 1
            shown = f"{' '.join(args)} with {relative}: {what}"
            assert status in (0, 2), (shown, status, err)
            assert "Traceback" not in err, (shown, err)
            if status == 2:
                lines = err.splitlines()
                assert len(lines) == 1 and lines[0].startswith("aerotail: error: "), (shown, err)
            assert seconds < RECORD_BUDGET_S, (shown, seconds)

    fuzz()
    sys.stdout.write(f"\n{target}: {count['n']} invocations on corrupted records\n")
    assert count["n"] >= RECORD_EXAMPLES.get(target, 10) * len(commands) * 0.9


@pytest.mark.parametrize("key, value, words", [
    ("samples", 10 ** 6, "'design.samples' must be a whole number from 8 to 2000"),
    ("placements_per_pitch", 10 ** 6, "'design.placements_per_pitch' must be a whole number from 8 to 32"),
    ("mesh_samples_per_pitch", 10 ** 6, "'design.mesh_samples_per_pitch' must be a whole number from 8 to 16"),
    ("samples", 2001, "'design.samples' must be a whole number from 8 to 2000, got 2001"),
    ("teeth", 10 ** 6, "'design.teeth' must be a whole number from 6 to 100"),
    ("centre_distance_m", 1e308, "centre distance 1e+308 m is outside the range 1 mm to 1 m"),
])
def test_a_huge_resolution_or_size_in_a_pair_record_is_refused_within_the_budget(record_sandbox, tmp_path, key,
                                                                                   value, words):
    work = tmp_path / "w"
    shutil.copytree(record_sandbox / "pair", work / "pair")
    path = work / "pair" / "mesh_check.json"
    record = json.loads(path.read_text())
    record["design"][key] = value
    path.write_text(json.dumps(record))
    for args in (["gears", "strength", "pair", "--torque", "0.3N*m"], ["gears", "simulate", *JUMP_ARGS, "--pair", "pair"]):
        status, out, err, seconds = _run_within_budget(args, work)
        assert status == 2 and len(err.splitlines()) == 1, (args, err)
        assert words in err, err
        assert seconds < 5.0, (args, seconds)


@pytest.mark.parametrize("relative, key, value, args, words", [
    ("tunnel/case.json", ("flow_direction", 2), 1e-300, ["cfd", "forces", "tunnel"],
     "'flow_direction' must be a unit vector of three numbers"),
    ("tails/t2/case.json", ("rotor", "di_centres_m", 0), None,
     ["rank", "tails", "--omega", "150rad/s", "--out", "out", "--no-plot"],
     "rotor.di_centres_m is [null, [-0.05, 0.0, -0.0]], expected a list of points"),
])
def test_regressions_the_record_fuzz_found(record_sandbox, tmp_path, relative, key, value, args, words):
    # Each of these once ended in a traceback and exit status 1.
    work = tmp_path / "w"
    shutil.copytree(record_sandbox, work, symlinks=True, ignore=shutil.ignore_patterns("built"))
    path = work / relative
    record = json.loads(path.read_text())
    _set_path(record, key, value)
    path.write_text(json.dumps(record))
    status, out, err, seconds = _run_within_budget(args, work)
    assert status == 2 and len(err.splitlines()) == 1 and words in err, err
