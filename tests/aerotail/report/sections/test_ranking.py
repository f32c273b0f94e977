"""The ranking section."""


from aerotail.report import write_report
from report_cases import make_study


def test_a_ranking_without_uncertainties_keeps_its_columns_and_says_so(tmp_path):
    summary, _ = make_study(tmp_path)
    summary["ranking"]["agreement"]["not_separated_pairs"] = None
    html = write_report(summary, tmp_path)["html"].read_text()
    table = html.split('id="ranking"')[1].split('id="comparison"')[0]
    assert "± C_d" not in table and "not separated" not in table
    assert "no C_d has a stated uncertainty" in html.split('id="comparison"')[1].split('id="gears"')[0]
