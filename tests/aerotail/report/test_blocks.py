"""The report's blocks: spans, rows and how spans are written out."""

from aerotail.report.blocks import Code, Flag, Link, Row, row, spans, write_spans


def test_spans_flatten_and_rows_hold_a_tuple_per_cell():
    assert spans("a", ("b", Code("c")), Flag("x", "bad")) == ("a", "b", Code("c"), Flag("x", "bad"))
    assert spans() == ()
    assert row("a", ("b", "c"), tone="warn") == Row((("a",), ("b", "c")), "warn")


def test_write_spans_keeps_anchors_and_percent_encodes_file_paths():
    out = write_spans((Link("top", "#summary"), " ", Link("log", "cfd/a b/log#1"), Flag("FAILED", "bad"), Code("k")),
                      link=lambda label, href: f"<{label}|{href}>", flag=lambda f: f"!{f.text}:{f.tone}",
                      code=lambda text: f"`{text}`", text=str.upper)
    assert out == "<top|#summary> <log|cfd/a%20b/log%231>!FAILED:bad`k`"
