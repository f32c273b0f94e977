"""The summary section: the first screen of the report."""


from aerotail.report import SECTIONS, write_report
from report_cases import make_study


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


def test_a_summary_with_nothing_ranked_says_so(tmp_path):
    html = write_report({"study": {"name": "empty"}}, tmp_path)["html"].read_text()
    first = html.split('id="summary"')[1].split('id="frames"')[0]
    assert "No design was ranked." in first and "No gear pair in this study." in first
