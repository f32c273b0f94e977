"""``aerotail di build --balancer-mass M --fraction N``: the frame's mass against its budget.

The budget is ``frame budget``'s, ``m0 N``; the frame weighs its printed
mesh.  Over the budget, one warning line on stderr says by how much; the
design record (and so ``--json``) holds the comparison either way.
"""

import contextlib
import io
import json

import pytest

from aerotail.cli import main
from cli_helpers import run_error

BUILD = ["di", "build", "--ribs", "2", "--rim", "3cm", "--frame-length", "12cm", "--section-diameter", "2mm",
         "--material", "tough-2000", "--no-preview"]


def invoke(args):
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        status = main([str(a) for a in args])
    return status, out.getvalue(), err.getvalue()


def test_a_frame_over_its_budget_is_said_so_on_stderr_and_in_the_record(tmp_path):
    # frame budget --balancer-mass 5g --fraction 0.1 --section-diameter 2mm --density 1.11g/cm3
    # allows 0.5 g and a 14.34 cm centre line; the printed 12 cm frame weighs more than its centre line.
    status, out, err = invoke(BUILD + ["--balancer-mass", "5g", "--fraction", "0.1", "--out", tmp_path / "d",
                                       "--json"])
    assert status == 0, err
    budget = json.loads(out)["design"]["frame_mass_budget"]
    assert budget["frame_mass_budget_kg"] == pytest.approx(0.5e-3)
    assert budget["max_frame_length_m"] == pytest.approx(0.1434, abs=5e-5)
    assert budget["frame_mass_centreline_kg"] == pytest.approx(0.12 * 3.14159e-6 * 1110, rel=1e-4)
    mass = budget["frame_mass_kg"]
    assert mass > 0.5e-3 and budget["over"] is True
    assert budget["excess"] == pytest.approx(mass / 0.5e-3 - 1)
    assert err.splitlines() == [
        f"aerotail: warning: frame {mass * 1e3:.2f} g, {(mass / 0.5e-3 - 1) * 100:.0f} % over the 0.50 g budget "
        f"(5 g balancer x 10 %); the budget's centre-line model weighs 0.42 g for the 12 cm frame and allows "
        f"14.34 cm (aerotail frame budget)"]
    stored = json.loads((tmp_path / "d" / "design.json").read_text())
    assert stored["frame_mass_budget"] == budget
    # The table says it in words.
    status, out, err = invoke(BUILD + ["--balancer-mass", "5g", "--fraction", "0.1", "--out", tmp_path / "d"])
    assert status == 0 and "frame against the budget" in out and f"{budget['excess'] * 100:.0f} % over" in out


def test_a_frame_within_its_budget_builds_without_a_warning(tmp_path):
    status, out, err = invoke(BUILD + ["--balancer-mass", "50g", "--fraction", "0.1", "--out", tmp_path / "d",
                                       "--json"])
    assert status == 0 and err == ""
    budget = json.loads(out)["design"]["frame_mass_budget"]
    assert budget["over"] is False and budget["excess"] < 0


@pytest.mark.parametrize("given, words", [
    (["--balancer-mass", "5g"], "--fraction: the frame's mass budget needs both --balancer-mass and --fraction"),
    (["--fraction", "0.1"], "--balancer-mass: the frame's mass budget needs both"),
    (["--balancer-mass", "5g", "--fraction", "2"], "--fraction: mass fraction must be at most 1, got 2"),
])
def test_half_a_budget_is_refused_before_any_work(capsys, tmp_path, given, words):
    line = run_error(capsys, BUILD + given + ["--out", str(tmp_path / "d")])
    assert words in line
    assert not (tmp_path / "d").exists()
