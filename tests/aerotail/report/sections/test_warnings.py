"""The warnings section and the marks of failed items."""

import re


def test_failed_items_are_marked(report):
    html = report[3]["html"].read_text()
    failed_rows = re.findall(r'<tr class="bad">(.*?)</tr>', html)
    assert any("c.1" in row and ">FAILED<" in row and "film boolean failed" in row for row in failed_rows)
    assert any("b.1" in row and ">FAILED<" in row and "solver diverged" in row for row in failed_rows)
    warnings = html.split('id="warnings"')[1]
    assert 'href="designs/c.1/build.log"' in warnings and 'href="cfd/b.1/log.simpleFoam"' in warnings
    markdown = report[3]["markdown"].read_text()
    assert markdown.count("**FAILED**") >= 4
