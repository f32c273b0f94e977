"""report_blocks: every section under its heading, in order."""

import re

import pytest

from aerotail.report import SECTIONS
from report_cases import parse_page as _parse


@pytest.mark.parametrize("kind", ["html", "markdown"])
def test_every_section_heading_in_order(report, kind):
    text = report[3][kind].read_text()
    if kind == "html":
        headings = _parse(text).headings
    else:
        headings = [line.lstrip("# ") for line in text.splitlines() if re.match(r"#{1,2} ", line)]
    assert headings[0] == "aerotail study report: rig study"
    assert headings[1:] == [title for _, title in SECTIONS]
