"""The CFD section, and a study without CFD, gears or prints."""


import pytest

from aerotail.report import write_report
from report_cases import design_row as _design, rank_row as _rank_row


def _empty_summary(cfd):
    summary = {"study": {"name": "quick", "source": "built-in", "inputs": {}},
               "designs": [_design("a.1", "designs/a.1", preview=False)],
               "ranking": {"metric": "tau_amv_Nm", "csv": "ranking.csv", "plot": None, "agreement": None,
                           "rows": [_rank_row("a.1", 1, cd_source="catalogue"),
                                    _rank_row("b.1", 2, cd_source="supplied")]},
               "gears": {"enabled": False}, "prints": {"parts": []}, "warnings": []}
    if cfd is not None:
        summary["cfd"] = cfd
    return summary


@pytest.mark.parametrize("cfd, reason", [
    ({"enabled": True, "available": False, "note": "install openfoam2406", "preset": None, "cases": []},
     "OpenFOAM not installed"),
    ({"enabled": False, "available": True, "note": "", "cases": []}, "CFD is disabled in this study"),
    (None, "CFD is not part of this study"),
])
def test_a_study_without_cfd_gears_or_prints_says_so(tmp_path, cfd, reason):
    paths = write_report(_empty_summary(cfd), tmp_path)
    for kind in ("html", "markdown"):
        text = paths[kind].read_text()
        assert f"{reason}: the ranking uses catalogue / supplied C_d values instead" in text
        for statement in ("Gear design is disabled in this study.", "No print-ready parts in this study.",
                          "No published ranking to compare against.", "No ranking chart was drawn.",
                          "No preview for: a.1.", "No frame optimisation in this study."):
            assert statement in text, statement
    html = paths["html"].read_text()
    assert "<img" not in html and 'data-images-expected="0"' in html
    # ranking.csv is named but was never written: no link to it.
    assert 'href="ranking.csv"' not in html and "ranking.csv</code>" in html
    if cfd and cfd["note"]:
        assert "install openfoam2406" in html
