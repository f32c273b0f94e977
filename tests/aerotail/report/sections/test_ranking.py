"""The ranking section: the models' table, the rig's, and why a cell is empty."""


from aerotail.report import write_report
from report_cases import make_study


def _ranking(markdown: str) -> str:
    return markdown.split('<a id="ranking"></a>')[1].split('<a id="comparison"></a>')[0]


def test_a_ranking_without_uncertainties_keeps_its_columns_and_says_so(tmp_path):
    summary, _ = make_study(tmp_path)
    summary["ranking"]["agreement"]["not_separated_pairs"] = None
    for r in summary["ranking"]["rows"]:
        for key in ("cd_uncertainty", "torque_uncertainty_Nm", "not_separated_count", "not_separated_from"):
            r.pop(key, None)
    html = write_report(summary, tmp_path)["html"].read_text()
    table = html.split('id="ranking"')[1].split('id="comparison"')[0]
    assert "±" not in table and "not separated" not in table
    assert "no C_d has a stated uncertainty" in html.split('id="comparison"')[1].split('id="gears"')[0]


def test_the_models_and_the_rig_are_two_tables_and_every_dash_is_explained(tmp_path):
    summary, _ = make_study(tmp_path)
    for r in summary["ranking"]["rows"]:
        r["max_balance_angle_deg"] = None
    summary["ranking"]["rows"][0]["measured_torque_Nm"] = None
    markdown = write_report(summary, tmp_path)["markdown"].read_text()
    ranking = _ranking(markdown)
    assert "Ranked by τ AMV at ω = 150.0 rad/s" in ranking and "tau_amv" not in ranking
    assert ("| 1 | a.1 | ok | 17.50 | 1.384 ± 0.069 | cfd (ci preset, converged) | 24.98 | 27.31 | 26.02 ± 1.30 "
            "| none |") in ranking
    assert "| 2 | b.1 | ok | 17.50 | 1.384 | catalogue | 24.98 | 27.31 | 21.00 | – |" in ranking
    assert "– under “not separated from”: this design's C_d has no stated uncertainty" in ranking
    # No pendulum moment: no balance-angle column of dashes, but a note on how to get one.
    assert "max balance angle" not in ranking
    assert "the study sets no pendulum moment. Set `pendulum_moment = \"48mNm\"`" in ranking
    # The rig's table, a design without a measurement explained.
    assert "| design | measured τ_e (mN m) | C_dE | error point | error distributed | error AMV |" in ranking
    assert "| a.1 | 24.98 | 3.40 | -12.0 % | +9.3 % | +4.2 % |" in ranking
    assert "| b.1 | – | 3.10 |" in ranking
    assert "– under “measured τ_e (mN m)”: the study has no measured torque for this design" in ranking
    # The chart is in the summary, and not pointed to again.
    assert "chart" not in ranking


def test_a_balance_angle_is_a_column_when_the_study_sets_a_pendulum_moment(report):
    ranking = _ranking(report[3]["markdown"].read_text())
    assert "| max balance angle (°) |" in ranking and "| 41.2 |" in ranking
    assert "no pendulum moment" not in ranking
