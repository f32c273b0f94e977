"""The gear pair section: the pair's checks, the tooth strength, the stroke and the design search."""

import pytest

from aerotail.report.blocks import Table
from aerotail.report.formatting import StudyFiles
from aerotail.report.markdown import render_markdown
from aerotail.report.sections.gears import gears_section

STRENGTH = {"status": "rated", "weakest_tooth": {"gear": "driving", "index": 3}, "min_safety_factor": 1.5,
            "torque": {"kind": "spring", "full_torque_N_m": 0.0123}, "weakest_theta_rad": 0.5,
            "max_stress_Pa": 12.3e6, "allowable_stress_Pa": 30e6, "material": "PLA", "layers": "flat",
            "face_width_m": 0.006, "file": "gears/strength.json", "picture": "gears/strength.png"}
STROKE = {"status": "simulated", "actuator_mass_kg": 0.003, "file": "gears/stroke.json",
          "ideal": {"takeoff_speed_m_per_s": 1.2, "jump_height_m": 0.07, "liftoff_time_s": 0.012, "liftoff": "at 90%"},
          "as_cut": {"takeoff_speed_m_per_s": 1.1},
          "difference": {"jump_height_rel": -0.02, "from_working_range": {"jump_height_rel": -0.01},
                         "from_as_cut_ratio": {"jump_height_rel": 0.0}}}


def _section(tmp_path, **gears):
    return gears_section({"gears": {"enabled": True, "status": "built", "verdict": "meshes", **gears}},
                         StudyFiles(tmp_path))


def test_a_rated_pair_shows_its_weakest_tooth_and_its_load(tmp_path):
    markdown = render_markdown(_section(tmp_path, strength=STRENGTH))
    for line in ("### Tooth strength", "| minimum safety factor | 1.50 |", "| weakest tooth | driving gear, tooth 3 |",
                 "| at driving angle | 28.6° |", "| largest root stress | 12.3 MPa |",
                 "| allowable stress | 30.0 MPa |", "| material, layers | PLA, printed flat |",
                 "| face width | 6.0 mm |",
                 "| load | the jump's spring unwinding over the turn, full torque 0.012 N m |",
                 "Dolan-Broghamer root stress concentration (`gears/strength.json` **MISSING**)."):
        assert line in markdown, line
    constant = dict(STRENGTH, torque={"kind": "constant", "torque_N_m": 0.01})
    assert "| load | 0.010 N m |" in render_markdown(_section(tmp_path, strength=constant))


@pytest.mark.parametrize("factor, tone", [(2.0, "ok"), (1.5, "warn"), (1.0, "warn"), (0.99, "bad"), (None, "bad")])
def test_the_safety_factor_row_is_toned_by_its_margin(tmp_path, factor, tone):
    blocks = _section(tmp_path, strength=dict(STRENGTH, min_safety_factor=factor))
    table = next(b for b in blocks if isinstance(b, Table) and b.header == ("quantity", "value"))
    assert table.rows[0].tone == tone


def test_a_simulated_stroke_sets_the_as_cut_jump_against_the_designed_one(tmp_path):
    markdown = render_markdown(_section(tmp_path, stroke=STROKE))
    assert "### The stroke" in markdown
    assert "| designed ratio, whole turn | 1.200 m/s | 0.070 m | 0.0120 s | at 90% |" in markdown
    assert "| designed ratio, working range | – | – | – | – |" in markdown
    assert "| as cut (mesh check) | 1.100 m/s | – | – | – |" in markdown
    assert ("As cut against designed: jump height -2.0 % (-1.0 % from the working range, +0.0 % from the cut "
            "ratio); ideal actuator, moving mass 3 g (`gears/stroke.json` **MISSING**).") in markdown


def test_a_check_that_did_not_run_says_why_and_an_absent_one_is_left_out(tmp_path):
    markdown = render_markdown(_section(tmp_path, strength={"status": "not_rated", "reason": "no material"},
                                        stroke={"status": "skipped"}))
    assert "### Tooth strength\n\n> Not rated: no material." in markdown
    assert "### The stroke\n\n> Not simulated: no reason recorded." in markdown
    bare = render_markdown(_section(tmp_path))
    assert "Tooth strength" not in bare and "The stroke" not in bare and "Gear search" not in bare


def test_the_design_search_pair_checks_and_pictures(tmp_path):
    pair = {"teeth": {"driving": 11, "driven": 12}, "centre_distance_m": 0.027, "turn_rad": 6.2169,
            "working_range_rad": [0.0524, 5.751], "jump_designed_m": 0.8003, "jump_as_cut_m": 0.8011,
            "min_safety_factor": 2.04}
    published = {**pair, "teeth": {"driving": 17, "driven": 17}, "jump_as_cut_m": 0.765, "min_safety_factor": 3.39}
    choice = {"kind": "search", "feasible": 1, "trials": 3, "min_safety": 2.0, "table": "gears/search/candidates.csv",
              "chosen": pair, "published": published, "picture": "gears/search/ratio.png"}
    markdown = render_markdown(_section(tmp_path, choice=choice, warnings=["tooth 7 near undercut"],
                                        reasons=["teeth collide"], module_m=0.0005, folder="gears",
                                        working_range_rad=[0.0, 1.0]))
    assert ("### Gear search: transmission and teeth together\n\n1 of 3 trials are feasible pairs (they mesh, and "
            "their teeth are at least 2.0 times as strong as the spring needs). Every trial: "
            "`gears/search/candidates.csv` **MISSING**.") in markdown
    assert ("| chosen by the search | 11 + 12 | 27.0 mm | 356.2° | 3.0° to 329.5° (span 326.5°) | 0.800 m | 0.801 m "
            "| 2.04 |") in markdown
    assert "| the study's settings | 17 + 17 |" in markdown and "0.765 m | 3.39 |" in markdown
    assert "**MISSING** ratio of both pairs" in markdown
    for line in ("| status | built |", "| verdict | meshes |", "| working range | 0.0° to 57.3° (span 57.3°) |",
                 "| pitch-curve working range | – |", "| module | 0.500 mm |", "| folder | `gears` |",
                 "- **warning**: tooth 7 near undercut", "- **REASON**: teeth collide",
                 "**MISSING** gear pair: no picture in the record", "**MISSING** animation: no picture in the record"):
        assert line in markdown, line


def test_a_study_without_a_gear_pair_says_so(tmp_path):
    files = StudyFiles(tmp_path)
    assert render_markdown(gears_section({}, files)) == "No gear pair in this study.\n"
    assert render_markdown(gears_section({"gears": {"enabled": False}}, files)) == (
        "Gear design is disabled in this study.\n")
