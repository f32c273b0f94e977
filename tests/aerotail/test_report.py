"""The study report: a self-contained HTML page and its Markdown twin.

The pictures are real PNG and GIF files drawn here; the browser tests run the
real headless Chromium when it is installed (CI installs it).
"""

import base64
import io
import re
import shutil
import subprocess
from html.parser import HTMLParser
from pathlib import Path
from urllib.parse import unquote

import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from PIL import Image

from aerotail.report import SECTIONS, write_report
from drag_inducers.rig import RIG_TORQUE_NM
from geomtools.processes import StallBound, Supervised

EVIL = "<script>alert('x')</script> & c.1"
CHROMIUM = shutil.which("chromium")
needs_chromium = pytest.mark.skipif(
    CHROMIUM is None, reason="headless browser check needs the 'chromium' binary (apt-get install chromium)")


# --------------------------------------------------------------------------- fixtures


def _png(path: Path, title: str) -> Path:
    figure = Figure(figsize=(2.0, 1.5), dpi=40)
    FigureCanvasAgg(figure)
    axes = figure.add_subplot()
    axes.plot([0, 1, 2], [0, 1, 0.5])
    axes.set_title(title)
    path.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(path, format="png")
    return path


def _gif(path: Path, frames: int = 3) -> Path:
    images = [Image.new("RGB", (40, 30), (60 * i, 120, 255 - 60 * i)) for i in range(frames)]
    path.parent.mkdir(parents=True, exist_ok=True)
    images[0].save(path, save_all=True, append_images=images[1:], duration=100, loop=0)
    return path


def _text(path: Path, text: str) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text)
    return path


def _design(name, folder, status="built", preview=True, **extra):
    row = {"name": name, "status": status, "folder": folder,
           "preview": f"{folder}/preview.png" if preview else None, "n_ribs": 2, "rim_m": 0.0021,
           "film": "semi-cylinder", "arch": "short", "style": 1, "frontal_area_m2": 17.5e-4,
           "frame_mass_kg": 0.8123e-3}
    row.update(extra)
    return row


def _rank_row(design, rank, cd_source="cfd", **extra):
    row = {"design": design, "status": "ok", "frontal_area_m2": 17.5e-4, "cd": 1.384, "cd_source": cd_source,
           "tau_point_Nm": 24.98e-3, "tau_distributed_Nm": 27.31e-3, "tau_amv_Nm": 26.02e-3,
           "max_balance_angle_deg": 41.25, "rank": rank}
    row.update(extra)
    return row


def make_study(out: Path) -> tuple[dict, list[Path]]:
    """A realistic study folder and its summary record; also the pictures it holds."""
    pictures = [
        _png(out / "designs/a.1/preview.png", "a.1"),
        _png(out / "designs/b.1/preview.png", "b.1"),
        _png(out / "cfd/a.1/convergence.png", "C_d"),
        _png(out / "ranking.png", "ranking"),
        _png(out / "gears/pair.png", "pair"),
        _png(out / "gears/ratio.png", "ratio"),
        _png(out / "gears/torque.png", "torque"),
        _gif(out / "gears/animation.gif"),
        _png(out / "prints/renders/frame.png", "frame"),
    ]
    for name in ("a.1", "b.1"):
        _text(out / f"designs/{name}/design.json", "{}\n")
    _text(out / "designs/c.1/build.log", "Traceback: boolean failed\n")
    _text(out / "cfd/a.1/case.json", "{}\n")
    _text(out / "cfd/b.1/log.simpleFoam", "FOAM FATAL ERROR\n")
    _text(out / "ranking.csv", "rank,design\n1,a.1\n")
    _text(out / "prints/manifest.json", "{}\n")
    _text(out / "prints/frame.stl", "solid frame\nendsolid frame\n")
    summary = {
        "study": {"name": "rig study", "source": "studies/rig.toml",
                  "inputs": {"limits": {"frame_length_m": 0.12, "max_width_m": 0.05, "min_rim_m": 0.002},
                             "designs": [{"name": "a.1", "film": "semi-cylinder"}, {"name": "b.1"}],
                             "cfd": {"enabled": True, "preset": "coarse"}, "tags": ["rig", "2024"]}},
        "frame_optimisation": {
            "limits": {"frame_length_m": 0.12, "max_width_m": 0.05, "max_reach_m": None, "max_ribs": 8},
            "candidates": [
                {"n_ribs": 2, "feasible": True, "rim_m": 0.0021, "rib_m": 0.0579, "area_m2": 17.50e-4,
                 "width_m": 0.05, "reach_m": 0.0456, "active_constraints": ["width", "min_rim"]},
                {"n_ribs": 3, "feasible": True, "rim_m": 0.002, "rib_m": 0.038, "area_m2": 15.1e-4,
                 "width_m": 0.05, "reach_m": 0.05, "active_constraints": ["reach"]},
                {"n_ribs": 8, "feasible": False, "reason": "rim tips collide"},
            ],
            "best": {"n_ribs": 2, "rim_m": 0.0021, "rib_m": 0.0579, "area_m2": 17.50e-4},
        },
        "designs": [
            _design("a.1", "designs/a.1"),
            _design("b.1", "designs/b.1", status="current"),
            _design(EVIL, "designs/c.1", status="failed", preview=False, error="film boolean failed",
                    log="designs/c.1/build.log"),
        ],
        "cfd": {"enabled": True, "available": True, "note": "", "preset": "coarse", "cases": [
            {"design": "a.1", "case": "cfd/a.1", "status": "converged", "cd": 1.384, "iterations": 812,
             "cells": 123456, "wall_time_s": 95.2, "convergence_plot": "cfd/a.1/convergence.png"},
            {"design": "b.1", "case": "cfd/b.1", "status": "failed", "cd": None, "iterations": 12,
             "cells": 120000, "wall_time_s": 3.1, "convergence_plot": None, "reason": "solver diverged",
             "log": "cfd/b.1/log.simpleFoam"},
        ]},
        "ranking": {
            "metric": "tau_amv_Nm", "omega_rad_per_s": 150.0, "tail_radius_m": 0.05, "speed_m_per_s": 7.5,
            "csv": "ranking.csv", "plot": "ranking.png",
            "rows": [_rank_row("b.1", 2, cd_source="catalogue", tau_amv_Nm=21.0e-3, measured_torque_Nm=20.56e-3,
                               cd_effective=3.1, error_point=0.05),
                     _rank_row("a.1", 1, measured_torque_Nm=24.98e-3, cd_effective=3.4, error_point=-0.12)],
            "agreement": {"spearman": 0.9, "agrees": ["a.1"], "disagrees": ["b.1"],
                          "text": "The CFD ranking matches the rig's except b.1."},
        },
        "gears": {"enabled": True, "status": "built", "folder": "gears", "verdict": "usable",
                  "working_range_rad": [0.0, 2.6179938779914944], "pitch_working_range_rad": [0.1, 2.5],
                  "module_m": 0.0005, "teeth": {"driving": 21, "driven": 19, "pressure_angle_deg": 20.0},
                  "warnings": ["tooth 7 near undercut"], "reasons": [],
                  "pictures": {"pair": "gears/pair.png", "ratio": "gears/ratio.png", "torque": "gears/torque.png",
                               "animation": "gears/animation.gif"}},
        "prints": {"manifest": "prints/manifest.json", "printer": {"name": "MK3S", "nozzle_mm": 0.4},
                   "parts": [
                       {"part": "frame", "file": "prints/frame.stl", "material": "PLA", "volume_m3": 1.234e-6,
                        "mass_kg": 1.53e-3, "bbox_mm": [120.0, 50.0, 2.0], "watertight": True, "sliced": True,
                        "print_time_s": 3720, "filament_g": 1.6, "problems": []},
                       {"part": "film", "file": "prints/film.stl", "material": "TPU", "volume_m3": 0.5e-6,
                        "mass_kg": 0.6e-3, "bbox_mm": [60.0, 40.0, 15.5], "watertight": False, "sliced": False,
                        "print_time_s": None, "filament_g": None, "problems": ["not watertight"]},
                   ],
                   "renders": {"frame": "prints/renders/frame.png"}},
        "warnings": ["design c.1 failed; the ranking leaves it out"],
        "timing": {"frames": 0.4, "designs": 12.5, "cfd": 4000.0},
    }
    return summary, pictures


class _Page(HTMLParser):
    """The tags, image sources, link targets and headings of a page."""

    def __init__(self):
        super().__init__()
        self.images, self.hrefs, self.tags, self.headings, self.body = [], [], [], [], {}
        self._heading = None

    def handle_starttag(self, tag, attrs):
        attrs = dict(attrs)
        self.tags.append(tag)
        if tag == "img":
            self.images.append(attrs.get("src", ""))
        if tag == "a":
            self.hrefs.append(attrs.get("href", ""))
        if tag == "body":
            self.body = attrs
        if tag in ("h1", "h2"):
            self._heading = ""

    def handle_data(self, data):
        if self._heading is not None:
            self._heading += data

    def handle_endtag(self, tag):
        if tag in ("h1", "h2") and self._heading is not None:
            self.headings.append(self._heading)
            self._heading = None


def _parse(text: str) -> _Page:
    page = _Page()
    page.feed(text)
    return page


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    out = tmp_path_factory.mktemp("study")
    summary, pictures = make_study(out)
    paths = write_report(summary, out)
    return out, summary, pictures, paths


# --------------------------------------------------------------------------- structure


def test_writes_both_files_and_no_temporaries(report):
    out, _, _, paths = report
    assert paths == {"html": out / "report.html", "markdown": out / "report.md"}
    assert paths["html"].is_file() and paths["markdown"].is_file()
    assert not list(out.glob(".report.*")), "a temporary file of the atomic write was left behind"


@pytest.mark.parametrize("kind", ["html", "markdown"])
def test_every_section_heading_in_order(report, kind):
    text = report[3][kind].read_text()
    if kind == "html":
        headings = _parse(text).headings
    else:
        headings = [line.lstrip("# ") for line in text.splitlines() if re.match(r"#{1,2} ", line)]
    assert headings[0] == "aerotail study report: rig study"
    assert headings[1:] == [title for _, title in SECTIONS]


def test_each_picture_is_embedded_once_as_a_data_uri(report):
    _, _, pictures, paths = report
    page = _parse(paths["html"].read_text())
    assert len(page.images) == len(pictures) == int(page.body["data-images-expected"])
    embedded = []
    for src in page.images:
        match = re.fullmatch(r"data:(image/(?:png|gif));base64,([A-Za-z0-9+/=]+)", src)
        assert match, src[:60]
        data = base64.b64decode(match.group(2))
        assert match.group(1) == ("image/gif" if data.startswith(b"GIF8") else "image/png")
        embedded.append(data)
    assert sorted(embedded) == sorted(p.read_bytes() for p in pictures)


def test_nothing_is_loaded_from_elsewhere(report):
    html = report[3]["html"].read_text()
    page = _parse(html)
    for attribute in ("src", "href"):
        assert not re.search(rf'{attribute}\s*=\s*["\']?\s*(https?:|//)', html, re.IGNORECASE)
    assert "link" not in page.tags and "iframe" not in page.tags
    assert "url(" not in html and "@import" not in html
    assert page.tags.count("script") == 1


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


def test_record_text_is_escaped(report):
    paths = report[3]
    html = paths["html"].read_text()
    assert "<script>alert" not in html
    assert "&lt;script&gt;alert(&#x27;x&#x27;)&lt;/script&gt; &amp; c.1" in html
    assert html.count("<script") == 1
    markdown = paths["markdown"].read_text()
    assert "<script>" not in markdown
    assert "&lt;script&gt;" in markdown


def test_failed_items_are_marked(report):
    html = report[3]["html"].read_text()
    failed_rows = re.findall(r'<tr class="bad">(.*?)</tr>', html)
    assert any("c.1" in row and ">FAILED<" in row and "film boolean failed" in row for row in failed_rows)
    assert any("b.1" in row and ">FAILED<" in row and "solver diverged" in row for row in failed_rows)
    warnings = html.split('id="warnings"')[1]
    assert 'href="designs/c.1/build.log"' in warnings and 'href="cfd/b.1/log.simpleFoam"' in warnings
    markdown = report[3]["markdown"].read_text()
    assert markdown.count("**FAILED**") >= 4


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


def test_markdown_twin_references_pictures_by_path(report):
    out, _, pictures, paths = report
    markdown = paths["markdown"].read_text()
    assert "data:" not in markdown
    targets = re.findall(r"!\[[^\]]*\]\(([^)]+)\)", markdown)
    assert sorted(targets) == sorted(p.relative_to(out).as_posix() for p in pictures)
    anchors = {f"#{anchor}" for anchor, _ in SECTIONS}
    for target in re.findall(r"(?<!!)\[[^\]]*\]\(([^)]+)\)", markdown):
        assert target in anchors or (out / unquote(target)).is_file(), target
    tables = [line for line in markdown.splitlines() if line.startswith("|---")]
    assert len(tables) >= 8
    assert "| rank | design | status |" in markdown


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


def test_an_empty_record_renders(tmp_path):
    paths = write_report({}, tmp_path / "new")
    text = paths["html"].read_text()
    assert "unnamed study" in text and "No gear pair in this study." in text
    assert "CFD is not part of this study: there is no ranking to feed" in text


# --------------------------------------------------------------------------- real browser


def _chromium(tmp_path: Path, *args: str) -> subprocess.CompletedProcess:
    """Run headless Chromium with its own profile, supervised (ended with all
    the processes it forks when silent for a minute); its stderr chatter
    (D-Bus...) is ignored."""
    command = [CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--no-first-run",
               f"--user-data-dir={tmp_path / 'chromium-profile'}", *args]
    out, err = tmp_path / "chromium.out", tmp_path / "chromium.err"
    proc = Supervised(command, out, error_log=err, bound=StallBound(floor_s=60.0))
    code = proc.wait(0.1)
    stderr = err.read_text(errors="replace")
    assert proc.hung_after_s is None, f"{' '.join(command)} hung:\n{stderr[-2000:]}"
    assert code == 0, f"{' '.join(command)} exited {code}:\n{stderr[-2000:]}"
    return subprocess.CompletedProcess(command, code, out.read_text(errors="replace"), stderr)


def _body_counts(dom: str) -> dict:
    body = re.search(r"<body([^>]*)>", dom)
    assert body, dom[:500]
    return dict(re.findall(r'data-images-(\w+)="(\d+)"', body.group(1)))


@needs_chromium
def test_chromium_screenshot_is_not_blank(report, tmp_path):
    shot = tmp_path / "shot.png"
    _chromium(tmp_path, f"--screenshot={shot}", "--window-size=1280,4000", report[3]["html"].as_uri())
    assert shot.is_file()
    with Image.open(shot) as image:
        assert image.size == (1280, 4000)
        extrema = image.convert("RGB").getextrema()
    assert any(low != high for low, high in extrema), "the screenshot is a single colour"


@needs_chromium
def test_chromium_decodes_every_picture(report, tmp_path):
    dom = _chromium(tmp_path, "--virtual-time-budget=5000", "--dump-dom", report[3]["html"].as_uri()).stdout
    counts = _body_counts(dom)
    assert counts == {"expected": str(len(report[2])), "total": str(len(report[2])), "ok": str(len(report[2]))}


@needs_chromium
def test_chromium_counts_a_picture_that_does_not_decode(tmp_path):
    # A file with a PNG signature and nothing after it is embedded but cannot
    # be decoded: the page's own count must say so.
    out = tmp_path / "study"
    _text(out / "designs/a.1/preview.png", "")
    (out / "designs/a.1/preview.png").write_bytes(b"\x89PNG\r\n\x1a\n" + b"\0" * 16)
    summary = {"study": {"name": "broken picture"}, "designs": [_design("a.1", "designs/a.1")]}
    paths = write_report(summary, out)
    dom = _chromium(tmp_path, "--virtual-time-budget=5000", "--dump-dom", paths["html"].as_uri()).stdout
    assert _body_counts(dom) == {"expected": "1", "total": "1", "ok": "0"}


def test_fixture_pictures_decode(report):
    # Guards the fixture itself: real, decodable pictures, the GIF with 3 frames.
    _, _, pictures, _ = report
    for path in pictures:
        with Image.open(io.BytesIO(path.read_bytes())) as image:
            image.load()
            if path.suffix == ".gif":
                assert image.n_frames == 3


def test_the_first_section_is_the_summary_and_the_inputs_come_last(report):
    _, summary, _, paths = report
    html = paths["html"].read_text()
    assert [anchor for anchor, _ in SECTIONS][0] == "summary"
    assert [anchor for anchor, _ in SECTIONS][-1] == "inputs"
    first = html.split('id="summary"')[1].split('id="frames"')[0]
    # The ranking chart is on the first screen, and only there.
    assert first.count("<img") == 1
    assert html.split('id="ranking"')[1].split('id="comparison"')[0].count("<img") == 0
    # The top designs in rank order, with the metric's torque and C_d; an
    # uncertainty only beside a C_d that has one.
    top = first.split("Top designs")[1].split("</table>")[0]
    assert top.index("<td>a.1</td>") < top.index("<td>b.1</td>")
    assert "<td>26.02</td>" in top and "<td>21.00</td>" in top
    assert "1.384</td>" in top and "±" not in top  # the record's rows state no C_d uncertainty
    # Failures by name, the warning count, the gear verdict and the prints.
    assert "design" in first and "film boolean failed" in first
    assert "CFD case b.1: solver diverged" in first
    assert "1 warning(s)" in first
    assert "usable" in first.lower() and "150.0°" in first
    assert "1 of 2 parts sliced" in first
    # The inputs table is after the timing.
    assert html.index('id="inputs"') > html.index('id="timing"')


def test_the_summary_and_the_ranking_give_the_uncertainty_of_a_cfd_c_d(tmp_path):
    """A CFD row's C_d and torque uncertainty (what the ranking record holds) beside
    its values, the designs it is not separated from, and the count of pairs the
    CFD cannot separate beside Spearman's rho; a catalogue row shows none."""
    summary, _ = make_study(tmp_path)
    cfd_row = summary["ranking"]["rows"][1]
    cfd_row.update(cd_source="cfd (ci preset, converged)", cd_uncertainty=0.0692, cd_uncertainty_source="preset ci",
                   torque_uncertainty_Nm=1.30e-3, not_separated_count=0, not_separated_from=[])
    summary["ranking"]["rows"][0].update(cd_uncertainty=None, torque_uncertainty_Nm=None, not_separated_count=None,
                                         not_separated_from=None)
    summary["ranking"]["separation"] = {"designs_with_uncertainty": 1, "pairs": 0, "not_separated_pairs": 0}
    summary["ranking"]["agreement"].update(designs=2, pairs=1, discordant=0, pairs_with_uncertainty=0,
                                           not_separated_pairs=0, discordant_not_separated_pairs=0)
    html = write_report(summary, tmp_path)["html"].read_text()
    first = html.split('id="summary"')[1].split('id="frames"')[0]
    top = first.split("</table>")[0]
    assert "1.384 ± 0.069" in top and "26.02 ± 1.30" in top
    assert "<td>1.384</td><td>catalogue</td>" in top          # no uncertainty: none shown
    assert "stopping window" in first and "grid convergence index" in first
    assert "ρ = 0.900 over 2 measured designs (1 pairs, 0 ordered differently)" in first
    assert "the CFD cannot separate 0 of the 0 pairs with a C_d uncertainty" in first
    table = html.split('id="ranking"')[1].split('id="comparison"')[0]
    assert "± C_d" in table and "± τ AMV (mN m)" in table and "not separated from" in table
    assert "<td>0.069</td><td>1.30</td><td>none</td>" in table
    assert "<td>–</td><td>–</td><td>–</td>" in table          # the catalogue row
    comparison = html.split('id="comparison"')[1].split('id="gears"')[0]
    assert "cannot separate 0 of the 0 pairs" in comparison


def test_a_ranking_without_uncertainties_keeps_its_columns_and_says_so(tmp_path):
    summary, _ = make_study(tmp_path)
    summary["ranking"]["agreement"]["not_separated_pairs"] = None
    html = write_report(summary, tmp_path)["html"].read_text()
    table = html.split('id="ranking"')[1].split('id="comparison"')[0]
    assert "± C_d" not in table and "not separated" not in table
    assert "no C_d has a stated uncertainty" in html.split('id="comparison"')[1].split('id="gears"')[0]


def test_a_summary_with_nothing_ranked_says_so(tmp_path):
    html = write_report({"study": {"name": "empty"}}, tmp_path)["html"].read_text()
    first = html.split('id="summary"')[1].split('id="frames"')[0]
    assert "No design was ranked." in first and "No gear pair in this study." in first


# --------------------------------------------------------------------------- the spinning tail


#: Made-up CFD torques of the rig designs' tails (mN m) for the report: c.2
#: below c.1, b and d within their uncertainty (0.2 mN m each).
TAIL_TORQUES_mNm = {"a.1": 13.0, "a.2": 14.5, "b.1": 11.0, "b.2": 11.2, "c.1": 8.0, "c.2": 7.5, "d.1": 9.0,
                    "d.2": 9.3, "e.1": 6.0, "e.2": 6.5}


def test_the_report_gains_the_tail_cases_and_the_rig_table(tmp_path):
    """The ranking stage run on the CFD stage's tail entries (as it writes them,
    their figures made up here) and the report of its record: the tail cases
    with their pictures, the CFD torque against the rig split by part, Spearman,
    the pairs the CFD cannot separate and style 2 against style 1 per frame."""
    from dataclasses import replace

    from aerotail.stages.cfd import CfdStageResult
    from aerotail.stages.common import StageInputs
    from aerotail.stages.designs import DesignRow, DesignsResult, DesignStatus
    from aerotail.stages.ranking import rank_stage
    from aerotail.studyfile import default_study
    from drag_inducers.optimise import optimise_frames
    from drag_inducers.rig import PUBLISHED_LIMITS, rig_designs

    spec = default_study()
    spec = replace(spec, operating=replace(spec.operating, metric="tau_cfd"), cfd=replace(spec.cfd, mode="tail"))
    designs = DesignsResult(tuple(
        DesignRow(item.name, DesignStatus.BUILT, figures={"film": item.design.film.kind.value}, design=item.design)
        for item in rig_designs(optimise_frames(PUBLISHED_LIMITS))))
    entries = []
    for name, torque in TAIL_TORQUES_mNm.items():
        folder = f"tail-cases/{name}"
        entry = {"design": name, "case": folder, "status": "converged", "preset": "ci", "omega_rad_per_s": 150.0,
                 "di_radius_m": 0.05, "di_count": 2, "torque_Nm": torque * 1e-3, "torque_uncertainty_Nm": 0.2e-3,
                 "torque_uncertainty_source": "window spread only", "power_W": 150.0 * torque * 1e-3,
                 "parts": {"di": 0.8 * torque * 1e-3, "rod_hub": 0.2 * torque * 1e-3}, "iterations": 412,
                 "cells": 59622, "wall_time_s": 96.9, "convergence_plot": None,
                 "pictures": [f"{folder}/plots/velocity_rotation_plane.png", f"{folder}/plots/velocity_across_di.png"]}
        if name != "e.2":
            for rel in entry["pictures"]:
                _png(tmp_path / rel, rel)
        entries.append(entry)
    entries[-1]["pictures"] = []
    entries[-1]["pictures_note"] = "the velocity slices cannot be drawn: no OpenGL"
    entries.append({"design": "x.1", "case": "tail-cases/x.1", "status": "failed", "torque_Nm": None,
                    "reason": "snappyHexMesh finished with mesh errors", "pictures": []})
    cfd = {"enabled": True, "available": True, "preset": "ci", "mode": "tail", "cases": [], "tail_cases": entries}
    ranking = rank_stage(StageInputs(spec, tmp_path), designs, CfdStageResult.from_record(cfd)).to_record()
    summary = {"study": {"name": "tail report"}, "cfd": cfd, "ranking": ranking}
    paths = write_report(summary, tmp_path)
    html = paths["html"].read_text()
    markdown = paths["markdown"].read_text()

    cfd_part = markdown.split('<a id="cfd"></a>')[1].split('<a id="ranking"></a>')[0]
    assert "No uniform-flow case in this study" in cfd_part and "10 of 11 tail cases ran" in cfd_part
    assert "| a.2 | `tail-cases/a.2` | converged | 14.50 ± 0.20 | 11.60 | 2.90 | 2.175 | 412 | 59,622 |" in cfd_part
    assert "snappyHexMesh finished with mesh errors" in cfd_part
    assert "e.2: the velocity slices cannot be drawn: no OpenGL" in cfd_part
    # 18 slices of nine cases embedded in the page, none of the tenth.
    page = _parse(html)
    slices = [src for src in page.images if src.startswith("data:image/png")]
    assert len(slices) >= 18
    assert "a.1: velocity in the plane of rotation" in html and "e.2: velocity across a DI" not in html

    rig = markdown.split('<a id="comparison"></a>')[1].split('<a id="gears"></a>')[0]
    assert "### The spinning tail against the measurement" in rig
    # Rows in measured order, each with the split by part and the error against the rig.
    assert rig.index("| a.2 |") < rig.index("| a.1 |") < rig.index("| c.2 |") < rig.index("| c.1 |")
    assert "| c.2 | converged | 7.50 ± 0.20 | 6.00 | 1.50 | 80.0 % | 15.46 | -51.5 % | 8 | 7 |" in rig
    assert "Spearman ρ = 0.988 (1 of 45 pairs ordered differently)" in rig
    assert "cannot separate 2 of 45 pairs of the designs with a tail torque: b.2/b.1, d.2/d.1" in rig
    mean = sum(abs(t * 1e-3 / RIG_TORQUE_NM[n] - 1) for n, t in TAIL_TORQUES_mNm.items()) / 10
    assert f"Mean \\|error\\| of the CFD torque against the measurement: {mean * 100:.1f} % over 10 designs" in rig
    assert "| c | c.1 / c.2 | 8.00 | 7.50 | -6.2 % | no | yes | +4.6 % | yes |" in rig
    assert "By the CFD, style 2 beats style 1 for 4 of 5 frames (2 beyond the uncertainty); measured, for 5 of 5" in rig
    summary_part = html.split('id="summary"')[1].split('id="frames"')[0]
    assert "τ CFD (spinning tail)" in summary_part and "14.50 ± 0.20" in summary_part
