"""The study inputs section."""

from aerotail.report.markdown import render_markdown
from aerotail.report.sections.inputs import inputs_section


def test_the_inputs_in_their_units_or_that_there_are_none():
    markdown = render_markdown(inputs_section({"study": {"name": "rig", "inputs": {"limits": {"min_rim_m": 0.002}}}}))
    assert markdown.startswith("Study: `rig`\n\nSource: not recorded\n\n")
    assert "| \\[limits\\] | smallest rim | 2 mm |" in markdown
    assert render_markdown(inputs_section({})) == (
        "Study: `unnamed study`\n\nSource: not recorded\n\nThe record lists no inputs for this study.\n")
