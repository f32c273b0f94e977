"""The report's Markdown twin."""

import re
from urllib.parse import unquote

from aerotail.report import SECTIONS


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
