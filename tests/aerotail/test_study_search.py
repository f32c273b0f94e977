"""A study's ``[search]`` table: read and checked, run as the study's last stage, resumed, reported."""

import json
import re

import pytest

from aerotail.study import run_study
from aerotail.studyfile import StudyFileError, parse_study

BASE = {"name": "search study", "design": [{"name": "a2like", "ribs": 2, "film": "semi-cylinder", "arch": "short",
                                            "style": 2}], "cfd": {"run": False}, "prints": {"run": False}}


def _study(**search):
    return parse_study({**BASE, "search": {"fidelity": "model", "seed": 3, **search}})


def test_a_model_search_runs_as_the_studys_stage_resumes_and_is_reported(tmp_path):
    spec = _study(trials=5, vary={"film": ["dome", "semi-cylinder"], "n_ribs": "2:3"})
    summary = run_study(spec, tmp_path / "study", preview=False)
    section = summary["search"]
    assert section["status"] == "done" and section["counted"] == 5 and section["folder"] == "search"
    rows = (tmp_path / "study" / "search" / "trials.csv").read_text().splitlines()
    assert len(rows) == 6 and rows[1].split(",")[1] == "semi-cylinder"  # a.2 first
    report = (tmp_path / "study" / "report.md").read_text()
    assert "## Design search" in report and "5 of 5 trials" in report
    assert "Best: trial " in report and "search/pictures/history.png" in report
    again = run_study(spec, tmp_path / "study", preview=False)
    assert again["search"]["counted"] == 5 and again["search"]["trials"] == section["trials"]
    assert json.loads((tmp_path / "study" / "study.json").read_text())["study"]["inputs"]["search"]["trials"] == 5


def test_a_study_without_a_search_says_so_in_its_report(tmp_path):
    summary = run_study(parse_study(BASE), tmp_path / "study", preview=False)
    assert summary["search"] == {"status": "not in the study"}
    assert "No design search in this study" in (tmp_path / "study" / "report.md").read_text()


@pytest.mark.parametrize("search, words", [
    ({"vary": {"n_ribs": "5:3"}}, "[search.vary] n_ribs range is inverted: 5:3"),
    ({"vary": {"cone_angle": "1:2"}}, "'cone_angle' is no variable of the search"),
    ({"vary": {"film": []}}, "film needs at least one of"),
    ({"trials": 0}, "[search.trials] must be between 1 and 10000"),
    ({"fidelity": "exact"}, "[search.fidelity] must be one of model, cfd"),
    ({"seed": "one"}, "[search.seed] expected a whole number"),
    ({"sampler": "anneal"}, "[search.sampler] must be one of"),
    ({"set": {"max_iterations": 1}}, "[search.set] max_iterations"),
    ({"surprise": 1}, "surprise"),
])
def test_a_bad_search_table_is_refused_naming_its_key(search, words):
    with pytest.raises(StudyFileError, match=re.escape(words)) as caught:
        _study(**search)
    assert "\n" not in str(caught.value)
