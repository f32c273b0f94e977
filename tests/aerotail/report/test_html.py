"""The report as one self-contained HTML page: pictures embedded, nothing loaded from
elsewhere, the record's text escaped; the browser tests run the real headless
Chromium when it is installed (CI installs it)."""

import base64
import io
import re
import shutil
import subprocess
from pathlib import Path

import pytest
from PIL import Image

from aerotail.report import render_html, write_report
from aerotail.report.blocks import Heading, Table, row
from geomtools.processes import StallBound, Supervised
from report_cases import design_row as _design, parse_page as _parse, text_file as _text


CHROMIUM = shutil.which("chromium")


needs_chromium = pytest.mark.skipif(
    CHROMIUM is None, reason="headless browser check needs the 'chromium' binary (apt-get install chromium)")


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


def test_record_text_is_escaped(report):
    paths = report[3]
    html = paths["html"].read_text()
    assert "<script>alert" not in html
    assert "&lt;script&gt;alert(&#x27;x&#x27;)&lt;/script&gt; &amp; c.1" in html
    assert html.count("<script") == 1
    markdown = paths["markdown"].read_text()
    assert "<script>" not in markdown
    assert "&lt;script&gt;" in markdown


def test_fixture_pictures_decode(report):
    # Guards the fixture itself: real, decodable pictures, the GIF with 3 frames.
    _, _, pictures, _ = report
    for path in pictures:
        with Image.open(io.BytesIO(path.read_bytes())) as image:
            image.load()
            if path.suffix == ".gif":
                assert image.n_frames == 3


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
    _chromium(tmp_path, f"--screenshot={shot}", "--window-size=1300,4000", report[3]["html"].as_uri())
    assert shot.is_file()
    with Image.open(shot) as image:
        assert image.size == (1300, 4000)
        extrema = image.convert("RGB").getextrema()
    assert any(low != high for low, high in extrema), "the screenshot is a single colour"


def _body_data(dom: str) -> dict:
    body = re.search(r"<body([^>]*)>", dom)
    assert body, dom[:500]
    return dict(re.findall(r'data-([\w-]+)="([^"]*)"', body.group(1)))


@needs_chromium
def test_chromium_decodes_every_picture_and_cuts_off_no_table_at_1300_px(report, tmp_path):
    """Laid out in a 1300 px window, the page's own script measures every
    table against its box and the window, and every picture's width."""
    html = report[3]["html"]
    dom = _chromium(tmp_path, "--window-size=1300,2000", "--virtual-time-budget=5000", "--dump-dom",
                    html.as_uri()).stdout
    counts = _body_counts(dom)
    assert counts == {"expected": str(len(report[2])), "total": str(len(report[2])), "ok": str(len(report[2]))}
    data = _body_data(dom)
    assert int(data["tables-total"]) == html.read_text().count("<table>") > 10
    assert data["tables-cut"] == "0" and data["page-overflow-px"] == "0"
    # Every picture at a readable size, whatever its own (the fixture's are 80 px wide).
    assert int(data["figure-min-width-px"]) >= 700


@needs_chromium
def test_chromium_finds_a_wide_table_cut_off_without_its_scroll_box(tmp_path):
    # Two tables far wider than the window: the one in its box scrolls, the
    # one taken out of its box is cut off, and the page says so.
    wide = Table(tuple(f"column number {i}" for i in range(40)), (row(*(f"value {i}" for i in range(40))),))
    page = render_html([Heading(1, "wide"), wide, wide])
    first = page.index('<div class="table-box">')
    page = page[:first] + "<div>" + page[first + len('<div class="table-box">'):]
    path = tmp_path / "wide.html"
    path.write_text(page)
    data = _body_data(_chromium(tmp_path, "--window-size=1300,900", "--dump-dom", path.as_uri()).stdout)
    assert data["tables-total"] == "2" and data["tables-cut"] == "1" and int(data["page-overflow-px"]) > 0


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
