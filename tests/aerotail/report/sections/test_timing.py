"""The timing section."""

from aerotail.report.markdown import render_markdown
from aerotail.report.sections.timing import timing_section


def test_each_stage_and_the_total_of_those_timed():
    markdown = render_markdown(timing_section({"timing": {"frames": 0.4, "cfd": 4000.0, "prints": "n/a"}}))
    assert "| frames | 0.4 s |\n| cfd | 1 h 07 min |\n| prints | n/a |\n| total | 1 h 07 min |" in markdown
    assert render_markdown(timing_section({"timing": {}})) == "No timings recorded.\n"
