"""The report of a finished study written again from its study.json alone
(write_study_report, ``aerotail study report``)."""

import json

from aerotail.cli import main
from aerotail.study import STUDY_SCHEMA, write_study_report
from geomtools.records import write_record
from report_cases import make_study


def test_the_report_is_written_again_from_the_study_record(tmp_path, capsys):
    summary, pictures = make_study(tmp_path)
    write_record(tmp_path / "study.json", STUDY_SCHEMA, summary)
    paths = write_study_report(tmp_path)
    assert paths == {"html": tmp_path / "report.html", "markdown": tmp_path / "report.md"}
    html = paths["html"].read_text()
    assert "Recommendation" in html and html.count("<img") == len(pictures)
    paths["html"].unlink()
    assert main(["study", "report", str(tmp_path), "--json"]) == 0
    assert json.loads(capsys.readouterr().out) == {"html": str(paths["html"]), "markdown": str(paths["markdown"])}
    assert paths["html"].read_text() == html


def test_a_folder_without_a_study_record_is_refused_in_one_line(tmp_path, capsys):
    assert main(["study", "report", str(tmp_path / "nothing")]) == 2
    err = capsys.readouterr().err.strip()
    assert err == f"aerotail: error: {tmp_path / 'nothing' / 'study.json'}: no such file"
    assert not (tmp_path / "nothing").exists()
