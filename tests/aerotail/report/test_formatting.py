"""The report's shared formatting: the record's files as links, numbers in their units."""

import re
from pathlib import Path
from urllib.parse import unquote

from aerotail.report import SECTIONS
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
    assert "<td>0.4 mm</td>" in html  # nozzle_mm
    assert "<td>120 mm</td>" in html and "<td>no limit</td>" in html  # frame_length_m, max_reach_m = None
    assert "17.50" in html.split('id="frames"')[1]  # area in cm^2
    prints = html.split('id="prints"')[1]
    for text in ("<td>1.23</td>", "<td>1.53</td>", "120.0 × 50.0 × 2.0", "<td>1:02</td>", "1.6", "not watertight"):
        assert text in prints, text
    assert "1 h 07 min" in html.split('id="timing"')[1]  # 4012.9 s in all
