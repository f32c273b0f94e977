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


# --------------------------------------------------------------------------- words a reader sees

import html as html_text  # noqa: E402
import re  # noqa: E402
from html.parser import HTMLParser  # noqa: E402

from aerotail.report import report_blocks  # noqa: E402
from aerotail.report.blocks import DASH, Table  # noqa: E402

#: A name written the way a record spells its keys.
RAW_NAME = re.compile(r"\b[a-z][a-z0-9]*_[a-z0-9_]+\b")


def _record_keys(value, out=None) -> set:
    """Every key of the record that a reader could mistake for a word (it holds
    an underscore), and every value spelt like one (``tau_amv_Nm``, ``min_rim``)."""
    out = set() if out is None else out
    if isinstance(value, str) and RAW_NAME.fullmatch(value):
        out.add(value)
    if isinstance(value, dict):
        out.update(str(k) for k in value if "_" in str(k))
        for item in value.values():
            _record_keys(item, out)
    elif isinstance(value, list):
        for item in value:
            _record_keys(item, out)
    return out


class _Text(HTMLParser):
    """The text a reader sees: no style, no script, no attributes."""

    def __init__(self):
        super().__init__()
        self.parts, self.hidden = [], 0

    def handle_starttag(self, tag, attrs):
        self.hidden += tag in ("style", "script")

    def handle_endtag(self, tag):
        self.hidden -= tag in ("style", "script")

    def handle_data(self, data):
        if not self.hidden:
            self.parts.append(data)


def _reader_texts(paths) -> dict:
    page = _Text()
    page.feed(paths["html"].read_text())
    # The Markdown without its link targets (file paths) and anchors.
    markdown = re.sub(r"\]\([^)]*\)|<a id=\"[^\"]*\"></a>", "]", paths["markdown"].read_text())
    return {"html": html_text.unescape(" ".join(page.parts)), "markdown": markdown}


def test_no_record_key_and_no_none_reaches_the_reader(report):
    _, summary, _, paths = report
    keys = _record_keys(summary)
    assert {"speed_m_per_s", "frame_length_m", "nozzle_mm", "max_balance_angle_deg", "pressure_angle_deg",
            "tau_amv_Nm", "min_rim"} <= keys
    for kind, text in _reader_texts(paths).items():
        assert not set(RAW_NAME.findall(text)) & keys, kind
        assert not re.search(r"\bNone\b", text), kind
        assert "{}" not in text and "warning(s)" not in text, kind


def test_the_rank_correlation_is_said_once(report):
    for kind, text in _reader_texts(report[3]).items():
        assert text.count("Spearman") == 1, kind
        assert text.count("ρ = 0.900") == 1, kind


def test_every_dash_in_a_table_says_why(report):
    out, summary, _, _ = report
    tables = [b for b in report_blocks(summary, out) if isinstance(b, Table)]
    dashed = [t for t in tables if t.dash_columns()]
    assert len(dashed) >= 4  # the fixture's failed design, failed case, unsliced part, unmeasured rows
    for table in dashed:
        reasons = dict(table.dashes)
        for title in table.dash_columns():
            assert reasons.get(title), (table.header, title)
        notes = [line[0] for line in table.footnotes()]
        assert all(any(note.startswith(f"{DASH} under “{title}”") for note in notes) for title in table.dash_columns())
