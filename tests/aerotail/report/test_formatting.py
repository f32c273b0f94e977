"""The report's shared formatting: the record's files as links, numbers in their units."""

import math
import re
from pathlib import Path
from urllib.parse import unquote

from aerotail.report import SECTIONS
from aerotail.report.blocks import Code, Flag, Link
from aerotail.report.formatting import (SKIPPED, StudyFiles, case_cell, count, degrees_range, duration,
                                        hours_minutes, items, num, percent, plural, quantity, reason_and_log,
                                        row_tone, scalar, section, status_flag, yes_no)
from report_cases import parse_page as _parse


def test_every_relative_link_resolves_and_missing_files_are_not_linked(report):
    out, _, _, paths = report
    html = paths["html"].read_text()
    hrefs = _parse(html).hrefs
    anchors = {f"#{anchor}" for anchor, _ in SECTIONS}
    files = [unquote(h) for h in hrefs if not h.startswith("#")]
    assert {h for h in hrefs if h.startswith("#")} <= anchors
    for href in files:
        assert not Path(href).is_absolute()
        assert (out / href).is_file(), href
    for expected in ("designs/c.1/build.log", "cfd/b.1/log.simpleFoam", "ranking.csv", "prints/frame.stl",
                     "prints/manifest.json", "designs/a.1/design.json", "cfd/a.1/case.json"):
        assert expected in files
    # The film's STL is named in the record but absent: listed, never linked.
    assert "prints/film.stl" not in files
    assert re.search(r"absent: <code>prints/film\.stl</code>", html)


def test_numbers_carry_their_units(report):
    html = report[3]["html"].read_text()
    ranking = html.split('id="ranking"')[1].split('id="comparison"')[0]
    # Rank 1 first; torques in mN m, balance angle in degrees, errors in percent.
    assert ranking.index("<td>a.1</td>") < ranking.index("<td>b.1</td>")
    for text in ("τ AMV (mN m)", "<td>24.98</td>", "<td>21.00</td>", "<td>41.2</td>", "-12.0 %", "+5.0 %",
                 "ω = 150.0 rad/s", "L = 5.0 cm", "C_dE"):
        assert text in ranking, text
    assert "0.0° to 150.0° (span 150.0°)" in html
    assert "0.500 mm" in html  # module
    # A key that names its unit is shown in it, unconverted; an SI key is converted.
    assert "<td>20°</td>" in html  # pressure_angle_deg = 20, not 20 rad
    assert "<td>120 mm</td>" in html and "<td>no limit</td>" in html  # frame_length_m, max_reach_m = None
    assert "17.50" in html.split('id="frames"')[1]  # area in cm^2
    prints = html.split('id="prints"')[1]
    for text in ("<td>1.23</td>", "<td>1.53</td>", "120.0 × 50.0 × 2.0", "<td>1:02</td>", "1.6", "not watertight"):
        assert text in prints, text
    assert "1 h 07 min" in html.split('id="timing"')[1]  # 4012.9 s in all


def test_numbers_words_and_durations():
    assert num(None) == "–" and num("n/a") == "n/a" and num(float("nan")) == "nan"
    assert num(-0.0004, "mm", 0) == "0"  # no "-0"
    assert num(1234.5678) == "1,234.57" and num(0.0123, "mNm") == "12.30"
    assert quantity(0.002, "mm", 1) == "2.0 mm" and quantity(0.5236, "deg", 0) == "30°"
    assert quantity(None, "mm") == "–"
    assert percent(-0.12) == "-12.0 %" and percent(0.05) == "+5.0 %" and percent(None) == "–"
    assert count(123456) == "123,456" and count(True) == "True" and count(None) == "–"
    assert duration(59.94) == "59.9 s" and duration(95.2) == "1 min 35 s" and duration(4012.9) == "1 h 07 min"
    assert hours_minutes(3720) == "1:02" and hours_minutes(None) == "–"
    assert degrees_range([0.0, math.pi / 2]) == "0.0° to 90.0° (span 90.0°)"
    assert degrees_range(None) == "–" and degrees_range([1]) == "[1]"
    assert scalar(True) == "true" and scalar(None) == "none" and scalar([0.1, "a"]) == "[0.1, a]"
    assert yes_no(None) == "–" and yes_no(False, "warn") == Flag("no", "warn") and yes_no(1) == Flag("yes", "ok")


def test_a_count_and_its_noun_agree():
    assert plural(1, "warning") == "1 warning" and plural(2, "warning") == "2 warnings"
    assert plural(0, "pair") == "0 pairs" and plural(1234, "cell") == "1,234 cells"


def test_status_words_and_row_tones():
    assert status_flag(None) == "–"
    assert status_flag("failed") == Flag("FAILED", "bad")
    assert status_flag("not_converged") == Flag("not converged", "warn")
    assert status_flag("built") == Flag("built", "ok") and status_flag(SKIPPED) == Flag("skipped", "muted")
    assert status_flag("something new") == Flag("something new", "warn")
    assert [row_tone(s) for s in ("failed", "not_converged", SKIPPED, "converged")] == ["bad", "warn", "muted", None]


def test_the_record_files_are_linked_or_marked_missing(tmp_path):
    (tmp_path / "cfd/a.1").mkdir(parents=True)
    (tmp_path / "cfd/a.1/case.json").write_text("{}\n")
    (tmp_path / "cfd/a.1/log").write_text("")
    files = StudyFiles(tmp_path)
    assert files.link("cfd/a.1/log") == (Link("cfd/a.1/log", "cfd/a.1/log"),)
    assert files.link("gone.txt", "gone") == (Code("gone"), " ", Flag("missing", "bad"))
    assert files.link(None) == ("–",) and files.missing == ["gone.txt"]
    assert case_cell(files, "cfd/a.1") == (Link("cfd/a.1", "cfd/a.1/case.json"),)
    assert case_cell(files, "cfd/b.1") == (Code("cfd/b.1"),) and case_cell(files, None) == ("–",)
    assert reason_and_log(files, "diverged", "cfd/a.1/log") == ("diverged", " — log: ",
                                                                 Link("cfd/a.1/log", "cfd/a.1/log"))
    assert reason_and_log(files, None, "cfd/a.1/log") == ("log: ", Link("cfd/a.1/log", "cfd/a.1/log"))
    assert reason_and_log(files, None, None) == ("none",)
    assert files.picture("cfd/a.1/log", "log").why == "not a PNG or GIF file"
    assert files.picture(None, "none").why == "no picture in the record"
    assert section({"cfd": [1]}, "cfd") == {} and items([{"a": 1}, 2, None]) == [{"a": 1}]
