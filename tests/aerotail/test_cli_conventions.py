"""Conventions every ``aerotail`` subcommand keeps: units, --json, one-line errors.

The exit statuses are checked on the real entry point in a subprocess
(``python -m aerotail.cli``); the helpers of ``aerotail.cli._common`` are
checked in process.
"""

import io
import json
import os
import re
import subprocess
import sys
from pathlib import Path

import click
import numpy as np
import pytest
from click.testing import CliRunner
from rich.console import Console

from aerotail import __version__
from aerotail.cli import cli, main
from aerotail.cli._common import (
    UsageFailure,
    design_errors,
    emit,
    fail,
    json_option,
    option_given,
    option_group,
    os_reason,
    progress,
    quantity_option,
    stderr_console,
)
from geomtools.errors import AerotailError, InfeasibleDesign, InvalidDesign

ROOT = Path(__file__).resolve().parents[2]

BUDGET = ["frame", "budget", "--balancer-mass", "5g", "--fraction", "0.1",
          "--section-diameter", "2mm", "--density", "1.11g/cm3"]


def run(*args: str) -> subprocess.CompletedProcess:
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT), env.get("PYTHONPATH", "")]).rstrip(os.pathsep)
    return subprocess.run([sys.executable, "-m", "aerotail.cli", *args], cwd=ROOT, env=env,
                          capture_output=True, text=True, timeout=120)


def assert_one_error_line(proc: subprocess.CompletedProcess, *fragments: str) -> str:
    assert proc.returncode == 2, proc.stderr
    assert proc.stdout == ""
    lines = proc.stderr.splitlines()
    assert len(lines) == 1, proc.stderr
    line = lines[0]
    assert line.startswith("aerotail: error: ")
    assert "Traceback" not in line and "Usage:" not in line
    for fragment in fragments:
        assert fragment in line, line
    return line


# ---------------------------------------------------------------------------
# the real entry point


def test_negative_length_is_one_line_naming_option_and_value():
    proc = run("frame", "optimise", "--frame-length", "-12cm")
    line = assert_one_error_line(proc)
    assert line == "aerotail: error: --frame-length '-12cm': must be positive"


def test_wrong_kind_unit_is_refused():
    args = [a if a != "2mm" else "5g" for a in BUDGET]
    assert_one_error_line(run(*args), "--section-diameter", "'5g'", "mass", "length")


def test_unknown_unit_is_refused():
    args = [a if a != "2mm" else "2mmm" for a in BUDGET]
    assert_one_error_line(run(*args), "--section-diameter", "'2mmm'", "unknown unit")


def test_unknown_option_is_one_line():
    assert_one_error_line(run(*BUDGET, "--colour", "red"), "--colour", "no such option")


def test_missing_required_option_is_one_line():
    args = BUDGET[:2] + BUDGET[4:]  # without --balancer-mass 5g
    assert_one_error_line(run(*args), "--balancer-mass", "required")


def test_bad_choice_and_bad_integer_are_one_line():
    assert_one_error_line(
        run("frame", "optimise", "--frame-length", "12cm", "--extents", "hull"),
        "--extents", "'hull'")
    assert_one_error_line(
        run("frame", "optimise", "--frame-length", "12cm", "--max-ribs", "many"),
        "--max-ribs", "'many'")


def test_option_without_value_and_unknown_command():
    assert_one_error_line(run("frame", "optimise", "--frame-length"), "--frame-length")
    assert_one_error_line(run("frames"), "'frames'", "no such command")


def test_json_is_exactly_one_object_and_stderr_is_quiet():
    proc = run(*BUDGET, "--json")
    assert proc.returncode == 0, proc.stderr
    assert proc.stderr == ""
    assert len(proc.stdout.strip().splitlines()) == 1
    record = json.loads(proc.stdout)
    assert isinstance(record, dict)
    assert all(isinstance(v, (int, float, str, bool, type(None))) for v in record.values())


def test_help_states_each_bare_number_unit():
    proc = run("frame", "budget", "--help")
    assert proc.returncode == 0
    assert proc.stderr == ""
    text = " ".join(proc.stdout.split())  # undo the help's line wrapping
    for fragment in ("[mass > 0; bare number in g;", "[length > 0; bare number in mm;",
                     "[density > 0; bare number in g/cm3;", "bare number as is", "--json"):
        assert fragment in text


def test_version():
    proc = run("--version")
    assert proc.returncode == 0
    assert __version__ in proc.stdout


# ---------------------------------------------------------------------------
# main() in process


def test_main_returns_status_and_prints_one_line(capsys):
    assert main(["frame", "optimise", "--frame-length", "0cm"]) == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    assert captured.err == "aerotail: error: --frame-length '0cm': must be positive\n"


def test_main_help_is_status_zero(capsys):
    assert main(["--help"]) == 0
    assert "frame" in capsys.readouterr().out


def test_unhandled_aerotail_error_is_status_one(monkeypatch, capsys):
    @click.command("boom")
    def boom():
        raise AerotailError("the mesh is not watertight\n(3 open edges)")

    monkeypatch.setitem(cli.commands, "boom", boom)
    assert main(["boom"]) == 1
    assert capsys.readouterr().err == (
        "aerotail: error: the mesh is not watertight (3 open edges)\n")


def test_usage_failure_from_a_command_is_status_two(monkeypatch, capsys):
    @click.command("strict")
    def strict():
        fail("--rim", "1mm", "must be at least the section diameter 2 mm")

    monkeypatch.setitem(cli.commands, "strict", strict)
    assert main(["strict"]) == 2
    assert capsys.readouterr().err == (
        "aerotail: error: --rim '1mm': must be at least the section diameter 2 mm\n")


# ---------------------------------------------------------------------------
# quantity_option


@click.command()
@quantity_option("--length", kind="length", unit="cm", positive=True, default="2mm")
@quantity_option("--gap", kind="length", unit="mm", nonnegative=True, default=0.003)
@quantity_option("--share", kind="dimensionless", unit="1", default=None)
@quantity_option("--slope", kind="per_angle", unit="1/deg", default=None, help="Lift slope.")
def probe(length, gap, share, slope):
    click.echo(json.dumps({"length": length, "gap": gap, "share": share, "slope": slope}))


def invoke(*args):
    result = CliRunner().invoke(probe, list(args))
    return result


@pytest.mark.parametrize("args, key, expected", [
    ((), "length", 0.002),                         # string default, parsed
    ((), "gap", 0.003),                            # float default, taken as SI
    (("--length", "5"), "length", 0.05),            # bare number in cm
    (("--length", "5mm"), "length", 0.005),
    (("--length", "0.05m"), "length", 0.05),
    (("--gap", "0"), "gap", 0.0),
    (("--share", "25%"), "share", 0.25),
    (("--slope", "0.306/rad"), "slope", 0.306),
    (("--slope", "1"), "slope", 180 / np.pi),       # bare number per degree
])
def test_quantity_option_delivers_si(args, key, expected):
    result = invoke(*args)
    assert result.exit_code == 0, result.output
    assert json.loads(result.output)[key] == pytest.approx(expected, rel=1e-12)


@pytest.mark.parametrize("args, line", [
    (("--length", "-1cm"), "aerotail: error: --length '-1cm': must be positive"),
    (("--length", "0"), "aerotail: error: --length '0': must be positive"),
    (("--gap", "-1mm"), "aerotail: error: --gap '-1mm': must not be negative"),
    (("--length", "3s"),
     "aerotail: error: --length: '3s' is a time, expected a length (m, cm, mm)"),
    (("--share", "3cm"),
     "aerotail: error: --share: '3cm' is a length, expected a dimensionless number (1, %)"),
])
def test_quantity_option_refusals(args, line):
    result = invoke(*args)
    assert result.exit_code == 2
    assert result.output.strip() == line


def test_quantity_option_help_bracket():
    result = invoke("--help")
    text = " ".join(result.output.split())
    assert "[length > 0; bare number in cm; e.g. 0.2cm, 0.002m, 2mm]" in text
    assert "[length >= 0; bare number in mm; e.g. 3mm, 0.003m, 0.3cm]" in text
    assert "Lift slope. [per angle; bare number in 1/deg;" in text
    assert "[dimensionless; bare number as is; e.g. 0.5, 50%]" in text


def test_quantity_option_example_and_unknown_kind():
    @click.command()
    @quantity_option("--frame-length", kind="length", unit="cm", example="12cm")
    def cmd(frame_length):
        pass

    text = " ".join(CliRunner().invoke(cmd, ["--help"]).output.split())
    assert "[length; bare number in cm; e.g. 12cm, 0.12m, 120mm]" in text
    with pytest.raises(ValueError):
        quantity_option("--x", kind="lenght", unit="cm")
    with pytest.raises(ValueError):
        quantity_option("--x", kind="length", unit="g")


def test_json_option_is_a_flag_named_json_out():
    @click.command()
    @json_option
    def cmd(json_out):
        click.echo(repr(json_out))

    assert CliRunner().invoke(cmd, []).output.strip() == "False"
    assert CliRunner().invoke(cmd, ["--json"]).output.strip() == "True"


def test_an_option_group_lists_its_options_in_order_and_tells_given_from_default():
    shared = option_group(click.option("--first", default="a"), click.option("--second", default="b"))

    @click.command()
    @shared
    def cmd(first, second):
        click.echo(f"{first} {second} {option_given('first')} {option_given('second')}")

    assert CliRunner().invoke(cmd, []).output.strip() == "a b False False"
    assert CliRunner().invoke(cmd, ["--second", "b"]).output.strip() == "a b False True"
    help_text = CliRunner().invoke(cmd, ["--help"]).output
    assert help_text.index("--first") < help_text.index("--second")


def test_an_os_error_reads_as_a_clause():
    assert os_reason(PermissionError(13, "Permission denied")) == "permission denied"
    assert os_reason(OSError("Name Too Long")) == "name too long"


# ---------------------------------------------------------------------------
# emit, fail, design_errors, progress


def test_emit_json_converts_numpy_and_writes_one_object(capsys):
    emit({"area_m2": np.float64(1.5e-3), "n_ribs": np.int64(3), "polygon_m": np.eye(2),
          "feasible": np.bool_(True), "gap_m": float("nan"), "names": ("a", "b"),
          "nested": {"x_m": np.float32(0.5)}}, json_out=True)
    out = capsys.readouterr().out
    assert out.count("\n") == 1
    assert json.loads(out) == {"area_m2": 1.5e-3, "n_ribs": 3, "polygon_m": [[1.0, 0.0], [0.0, 1.0]],
                               "feasible": True, "gap_m": None, "names": ["a", "b"],
                               "nested": {"x_m": 0.5}}


def test_emit_table_words_keys_and_nested_values(capsys):
    emit({"area_m2": 0.00175, "candidates": [1, 2, 3], "limits": {"a": 1}, "gap_m": np.float64(0.002),
          "many": list(range(9)), "n_ribs": np.int64(3)}, json_out=False, title="Frames")
    out = capsys.readouterr().out
    rows = [[cell.strip() for cell in line.split("│")[1:-1]] for line in out.splitlines() if "│" in line]
    assert "Frames" in out
    assert rows == [["area", "17.5", "cm^2"], ["candidates", "1, 2, 3", ""], ["limits: a", "1", ""],
                    ["gap", "2", "mm"], ["many", "9 items", ""], ["ribs", "3", ""]]


def test_emit_uses_the_renderer(capsys):
    emit({"x": 1}, json_out=False, render=lambda console, record: console.print(f"x is {record['x']}"))
    assert capsys.readouterr().out == "x is 1\n"


def test_fail_raises_usage_failure():
    with pytest.raises(UsageFailure) as info:
        fail("--frame-length", "-12cm", "must be positive")
    assert info.value.exit_code == 2
    assert info.value.message == "--frame-length '-12cm': must be positive"
    with pytest.raises(UsageFailure, match="^no candidate$"):
        fail(None, None, "no candidate")


def test_design_errors_maps_fields_to_options():
    with pytest.raises(UsageFailure) as info:
        with design_errors({"rim_m": "--rim"}):
            raise InvalidDesign("rim_m", "rim b = 1 mm must be at least the section diameter 2 mm")
    assert info.value.message == "--rim: rim b = 1 mm must be at least the section diameter 2 mm"
    with pytest.raises(UsageFailure) as info:
        with design_errors({}):
            raise InvalidDesign("n_ribs", "rib count must be at least 2, got 1")
    assert info.value.message == "rib count must be at least 2, got 1"
    with pytest.raises(UsageFailure, match="^width <= 10 mm conflicts with rim >= 2 mm$"):
        with design_errors({}):
            raise InfeasibleDesign("width <= 10 mm conflicts with rim >= 2 mm")
    with pytest.raises(KeyError):  # anything else passes through
        with design_errors({}):
            raise KeyError("x")


def test_progress_is_silent_for_json_and_off_a_terminal(capsys, monkeypatch):
    for json_out in (True, False):  # capsys' stderr is no terminal
        with progress(json_out) as bar:
            bar.add_task("working", total=None)
        assert capsys.readouterr() == ("", "")
    assert stderr_console().stderr

    import aerotail.cli._common as common

    terminal = io.StringIO()
    monkeypatch.setattr(common, "stderr_console",
                        lambda: Console(file=terminal, force_terminal=True))
    assert not progress(False).disable
    assert progress(True).disable
    with progress(False) as bar:
        bar.add_task("working", total=None)
    assert "working" in terminal.getvalue()
    assert capsys.readouterr().out == ""


def test_the_item_log_writes_one_plain_line_per_item_off_a_terminal_only():
    from aerotail.cli._common import ItemLog

    class Terminal(io.StringIO):
        def isatty(self):
            return True

    log_file = io.StringIO()
    log = ItemLog(False, stream=log_file)
    assert log.enabled
    log("case a.1 converged:\n C_d 1.521,   245 iterations")
    log("report written: out/report.html")
    lines = log_file.getvalue().splitlines()
    assert len(lines) == 2
    assert re.fullmatch(r"aerotail: \[ +\d+\.\d s\] case a\.1 converged: C_d 1\.521, 245 iterations", lines[0])
    assert lines[1].endswith("] report written: out/report.html")
    for stream, json_out in ((io.StringIO(), True), (Terminal(), False), (Terminal(), True)):
        quiet = ItemLog(json_out, stream=stream)
        quiet("anything")
        assert not quiet.enabled and stream.getvalue() == ""
