"""The comparison with the published ranking."""

from aerotail.report.markdown import render_markdown
from aerotail.report.sections.comparison import agreement_line, comparison_section


def test_the_agreement_line_names_what_the_record_states():
    assert agreement_line({}) == "Spearman rank correlation ρ = not computed."
    assert agreement_line({"spearman": 0.9, "designs": 10, "pairs": 45, "discordant": 3, "not_separated_pairs": 7,
                           "pairs_with_uncertainty": 40, "discordant_not_separated_pairs": 2}) == (
        "Spearman rank correlation ρ = 0.900 over 10 measured designs (45 pairs, 3 ordered differently); 2 of the 3 "
        "pairs ordered differently are within the uncertainty (their torque intervals overlap).")
    assert agreement_line({"spearman": 0.5, "designs": 2, "pairs": 1, "discordant": 1,
                           "discordant_pairs": [["a.1", "b.1"]]}) == (
        "Spearman rank correlation ρ = 0.500 over 2 measured designs (1 pair, 1 ordered differently: the models "
        "put b.1 above a.1).")
    assert agreement_line({"spearman": 0.5, "not_separated_pairs": None}) == (
        "Spearman rank correlation ρ = 0.500; no C_d has a stated uncertainty, so no pair is marked separated or not.")


def test_agreeing_and_disagreeing_designs_are_listed():
    markdown = render_markdown(comparison_section({"ranking": {"agreement": {"spearman": 1.0, "agrees": ["a.1", "b.1"],
                                                                            "disagrees": []}}}))
    assert ("- same place in both rankings: a.1, b.1\n"
            "- moved (the models place them elsewhere than the rig): none") in markdown
    assert render_markdown(comparison_section({})) == "No published ranking to compare against.\n"
