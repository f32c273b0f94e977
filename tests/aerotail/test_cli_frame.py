"""``aerotail frame budget`` and ``aerotail frame optimise`` against the published cases."""

import json
import math

import pytest

from aerotail.cli import main
from cli_helpers import run_error

BUDGET = {
    "--balancer-mass": "5g",
    "--fraction": "0.1",
    "--section-diameter": "2mm",
    "--density": "1.11g/cm3",
}

# Published limits and table: l = 12 cm, w, reach <= 5 cm, b >= 2 mm.
OPTIMISE = ["frame", "optimise", "--frame-length", "12cm", "--max-width", "5cm",
            "--max-reach", "5cm", "--min-rim", "2mm", "--max-ribs", "8"]


def budget_args(**overrides: str) -> list[str]:
    options = dict(BUDGET)
    options.update({f"--{key.replace('_', '-')}": value for key, value in overrides.items()})
    return ["frame", "budget", *[part for item in options.items() for part in item]]


def run_json(capsys, args: list[str]) -> dict:
    status = main([*args, "--json"])
    captured = capsys.readouterr()
    assert status == 0, captured.err
    assert captured.err == ""
    return json.loads(captured.out)


# ---------------------------------------------------------------------------
# budget


def test_budget_published_value(capsys):
    record = run_json(capsys, budget_args())
    assert record["max_frame_length_m"] == pytest.approx(0.143, abs=0.001)
    # l = m0 N / (a0 rho) with a0 = pi d^2 / 4, computed by hand
    a0 = math.pi * 0.002**2 / 4
    assert record["section_area_m2"] == pytest.approx(a0, rel=1e-12)
    assert record["max_frame_length_m"] == pytest.approx(0.005 * 0.1 / (a0 * 1110.0), rel=1e-12)
    assert record["frame_mass_budget_kg"] == pytest.approx(0.0005, rel=1e-12)
    assert record["balancer_mass_kg"] == 0.005
    assert record["fraction"] == 0.1
    assert record["section_diameter_m"] == 0.002
    assert record["density_kg_per_m3"] == 1110.0


@pytest.mark.parametrize("overrides", [
    {"balancer_mass": "0.005kg"},
    {"balancer_mass": "5"},                 # bare number in g
    {"balancer_mass": "5000 mg"},
    {"section_diameter": "0.2cm"},
    {"section_diameter": "2"},              # bare number in mm
    {"section_diameter": "0.002 m"},
    {"density": "1110kg/m3"},
    {"density": "1.11"},                    # bare number in g/cm3
    {"fraction": "10%"},
])
def test_budget_unit_variants_agree(capsys, overrides):
    reference = run_json(capsys, budget_args())
    record = run_json(capsys, budget_args(**overrides))
    for key, value in reference.items():
        assert record[key] == pytest.approx(value, rel=1e-12), key


def test_budget_human_table(capsys):
    assert main(budget_args()) == 0
    out = capsys.readouterr().out
    assert "14.34 cm" in out and "0.143383 m" in out and "1.11 g/cm3" in out


@pytest.mark.parametrize("fraction, fragments", [
    ("1.5", ("--fraction", "at most 1", "1.5")),
    ("150%", ("--fraction", "at most 1", "1.5")),
    ("0", ("--fraction '0'", "must be positive")),
    ("-10%", ("--fraction '-10%'", "must be positive")),
    ("5cm", ("--fraction", "'5cm'", "a length", "expected a dimensionless number")),
    ("ten", ("--fraction", "'ten'", "does not start with a number")),
])
def test_budget_bad_fraction(capsys, fraction, fragments):
    line = run_error(capsys, budget_args(fraction=fraction))
    for fragment in fragments:
        assert fragment in line


@pytest.mark.parametrize("option, value", [
    ("balancer_mass", "-5g"), ("section_diameter", "0mm"), ("density", "-1g/cm3"),
])
def test_budget_non_positive_inputs(capsys, option, value):
    line = run_error(capsys, budget_args(**{option: value}))
    assert line == f"aerotail: error: --{option.replace('_', '-')} '{value}': must be positive"


# ---------------------------------------------------------------------------
# optimise

# n: (b in cm, A in cm^2, tolerance on b in cm)
PUBLISHED = {
    2: (3.50, 17.50, 0.005),
    3: (1.565, 15.48, 0.002),   # published 1.55 is rounded; the optimum lies on the width bound
    4: (0.50, 14.88, 0.005),
    5: (0.20, 12.24, 0.005),
}


@pytest.fixture(scope="module")
def published_record():
    import io
    from contextlib import redirect_stdout

    buffer = io.StringIO()
    with redirect_stdout(buffer):
        status = main([*OPTIMISE, "--json"])
    assert status == 0
    return json.loads(buffer.getvalue())


@pytest.mark.parametrize("n", sorted(PUBLISHED))
def test_optimise_published_table(published_record, n):
    rim_cm, area_cm2, tol_cm = PUBLISHED[n]
    cand = next(c for c in published_record["candidates"] if c["n_ribs"] == n)
    assert cand["feasible"]
    assert cand["rim_m"] * 100 == pytest.approx(rim_cm, abs=tol_cm)
    assert cand["area_m2"] * 1e4 == pytest.approx(area_cm2, abs=0.01)
    # the centre line is spent: l = n (a + b)
    assert n * (cand["rib_m"] + cand["rim_m"]) == pytest.approx(0.12, rel=1e-9)
    assert cand["width_m"] <= 0.05 + 1e-9 and cand["reach_m"] <= 0.05 + 1e-9
    assert cand["rim_m"] >= 0.002 - 1e-9


def test_optimise_best_is_the_i_frame(published_record):
    assert published_record["best"]["n_ribs"] == 2
    assert published_record["best"]["area_m2"] * 1e4 == pytest.approx(17.50, abs=0.01)
    assert [c["n_ribs"] for c in published_record["candidates"]] == list(range(2, 9))
    assert published_record["limits"]["frame_length_m"] == pytest.approx(0.12)
    n3 = published_record["candidates"][1]
    assert "max_width" in n3["active_constraints"]


def test_optimise_human_table_marks_the_best(capsys):
    assert main(OPTIMISE) == 0
    out = capsys.readouterr().out
    assert "*2" in out and "17.5" in out and "15.48" in out and "w <= max" in out


def test_optimise_spec_extents_runs(capsys):
    record = run_json(capsys, [*OPTIMISE, "--extents", "spec"])
    assert record["limits"]["extents"] == "spec"
    assert record["best"]["feasible"]


@pytest.mark.parametrize("json_flag", [[], ["--json"]])
def test_optimise_infeasible_limits_exit_2(capsys, json_flag):
    args = list(OPTIMISE)
    args[args.index("--max-width") + 1] = "1cm"
    line = run_error(capsys, [*args, *json_flag])
    # the InfeasibleDesign message: which limits conflict, per run of rib counts
    assert "no rib count in 2..8" in line
    assert "width <= 10 mm" in line and "reach <= 50 mm" in line


@pytest.mark.parametrize("extra, fragment", [
    (["--min-ribs", "1"], "--min-ribs: "),
    (["--min-ribs", "5", "--max-ribs", "4"], "--max-ribs: "),
    (["--max-rim", "1mm"], "--max-rim: "),
    (["--max-ribs", "1000"], "--max-ribs: "),
    (["--min-rim", "0mm"], "--min-rim '0mm': must be positive"),
    (["--min-tip-gap", "-1mm"], "--min-tip-gap '-1mm': must not be negative"),
    (["--max-width", "5kg"], "--max-width: '5kg' is a mass"),
])
def test_optimise_bad_limits_name_their_option(capsys, extra, fragment):
    line = run_error(capsys, ["frame", "optimise", "--frame-length", "12cm", *extra])
    assert fragment in line
