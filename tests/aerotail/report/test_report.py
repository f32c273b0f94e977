"""write_report: both files of a study's report, written atomically."""


from aerotail.report import write_report


def test_writes_both_files_and_no_temporaries(report):
    out, _, _, paths = report
    assert paths == {"html": out / "report.html", "markdown": out / "report.md"}
    assert paths["html"].is_file() and paths["markdown"].is_file()
    assert not list(out.glob(".report.*")), "a temporary file of the atomic write was left behind"


def test_an_empty_record_renders(tmp_path):
    paths = write_report({}, tmp_path / "new")
    text = paths["html"].read_text()
    assert "unnamed study" in text and "No gear pair in this study." in text
    assert "CFD is not part of this study: there is no ranking to feed" in text
