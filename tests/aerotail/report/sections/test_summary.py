"""The summary section: the first screen of the report, which says which
design to build and how sure that is."""

import html as html_text
import re

from aerotail.report import SECTIONS, write_report
from report_cases import make_study, rank_row


def _first(html: str) -> str:
    return html.split('id="summary"')[1].split('id="frames"')[0]


def _text(html: str) -> str:
    return re.sub(r"\s+", " ", html_text.unescape(re.sub(r"<[^>]+>", "", html)))


def test_the_first_section_is_the_summary_and_the_inputs_come_last(report):
    _, summary, _, paths = report
    html = paths["html"].read_text()
    assert [anchor for anchor, _ in SECTIONS][0] == "summary"
    assert [anchor for anchor, _ in SECTIONS][-1] == "inputs"
    first = _first(html)
    # The ranking chart is on the first screen, and only there.
    assert first.count("<img") == 1
    assert html.split('id="ranking"')[1].split('id="comparison"')[0].count("<img") == 0
    # The top designs in rank order, with the metric's torque and C_d; an
    # uncertainty only beside a C_d that has one.
    top = first.split("Top designs")[1].split("</table>")[0]
    assert top.index("<td>a.1</td>") < top.index("<td>b.1</td>")
    assert "<td>26.02 ± 1.30</td>" in top and "<td>21.00</td>" in top
    assert "<td>1.384 ± 0.069</td>" in top and "<td>1.384</td><td>catalogue</td>" in top
    assert "stopping window" in first and "grid convergence index" in first
    # Failures by name, the warning count, the gear verdict and the prints.
    assert "film boolean failed" in first and "CFD case b.1 failed and is not ranked: solver diverged" in first
    assert "usable" in first.lower() and "150.0°" in first
    assert "1 of 2 parts sliced" in first
    # The inputs table is after the timing.
    assert html.index('id="inputs"') > html.index('id="timing"')


def test_the_summary_counts_the_warnings_the_warnings_section_lists(report):
    _, summary, _, paths = report
    html = paths["html"].read_text()
    warnings = html.split('id="warnings"')[1].split('id="timing"')[0]
    entries = re.findall(r"<li>(.*?)</li>", warnings)
    failures = [e for e in entries if '<span class="flag bad">FAILED</span>' in e]
    others = len(entries) - len(failures)
    # The gear pair's warning, the print problem and the file named but absent;
    # the study's two warnings are those of the two failures, each listed once.
    assert others == len(summary["gears"]["warnings"]) + 1 + 1 == 3
    assert len(failures) == 2 == len(summary["warnings"])
    first = _text(_first(html))
    assert f"{others} warnings besides the failures; see Warnings." in first
    assert "warning(s)" not in html
    # A study warning about a failed design is listed once, with its log.
    assert sum("c.1" in e for e in entries) == 1 and sum("b.1" in e for e in entries) == 1
    assert "film boolean failed — log: " in html_text.unescape(warnings)


def test_one_warning_is_singular(tmp_path):
    summary, _ = make_study(tmp_path)
    summary.update(designs=summary["designs"][:2], warnings=["the ranking leaves nothing out"])
    summary["cfd"]["cases"] = summary["cfd"]["cases"][:1]
    summary["gears"]["warnings"] = []
    summary["prints"]["parts"] = summary["prints"]["parts"][:1]
    html = write_report(summary, tmp_path)["html"].read_text()
    assert "1 warning; see Warnings." in _text(_first(html))


def test_the_recommendation_separability_and_the_gap_come_from_the_ranking(report):
    _, summary, _, paths = report
    first = _text(_first(paths["html"].read_text()))
    # a.1 is separated from every design with an uncertainty, and the rig measured it highest.
    assert ("Recommendation: build a.1. The models put its τ AMV (26.02 ± 1.30 mN m) above every other design's "
            "beyond the uncertainty, and the rig measured it highest too (24.98 mN m).") in first
    assert ("Two designs cannot be told apart when their intervals overlap, each interval τ AMV ± the uncertainty "
            "it inherits from its CFD C_d (uncertainty from: preset ci); only a.1 states one, so no pair can be "
            "compared. b.1 has no stated uncertainty (catalogue or supplied C_d) and cannot be placed.") in first
    # The gap, from the rows' own errors: the metric first, then the other models.
    rows = summary["ranking"]["rows"]
    amv = sorted(r["error_amv"] * 100 for r in rows)
    point = sorted(r["error_point"] * 100 for r in rows)
    assert (f"Against the rig: τ AMV sits {amv[0]:.1f} % to {amv[1]:.1f} % above the measured torque (τ point "
            f"from {-point[0]:.1f} % below to {point[1]:.1f} % above, ") in first
    assert first.count("Spearman") == 0


def _tied(summary, measured: bool):
    """a.1 and a new c.2 whose τ AMV intervals overlap."""
    ranking = summary["ranking"]
    a1 = next(r for r in ranking["rows"] if r["design"] == "a.1")
    a1.update(not_separated_count=1, not_separated_from=["c.2"])
    c2 = rank_row("c.2", 2, cd_source="cfd (ci preset, converged)", cd_uncertainty=0.07, tau_amv_Nm=25.5e-3,
                  torque_uncertainty_Nm=1.2e-3, not_separated_count=1, not_separated_from=["a.1"], metric="tau_amv")
    if measured:
        c2.update(measured_torque_Nm=27.0e-3, error_amv=25.5 / 27.0 - 1)
    else:
        for r in ranking["rows"]:
            for key in [k for k in r if k.startswith("error_") or k in ("measured_torque_Nm", "cd_effective")]:
                r[key] = None
    next(r for r in ranking["rows"] if r["design"] == "b.1")["rank"] = 3
    ranking["rows"].append(c2)
    ranking["separation"] = {"designs_with_uncertainty": 2, "pairs": 1, "not_separated_pairs": 1}


def test_without_a_measurement_overlapping_leaders_are_not_decided(tmp_path):
    summary, _ = make_study(tmp_path)
    _tied(summary, measured=False)
    first = _text(_first(write_report(summary, tmp_path)["html"].read_text()))
    assert ("No recommendation: the evidence cannot decide between a.1 and c.2: their τ AMV intervals overlap "
            "(26.02 ± 1.30 and 25.50 ± 1.20 mN m), and the study has no measurement of them.") in first
    assert "What would decide: a finer CFD of a.1 and c.2" in first and "a rig measurement of each" in first
    assert "1 of the 1 pairs cannot: a.1/c.2; every other pair is separated." in first
    assert "Against the rig" not in first and "below the rig" not in first


def test_the_rig_breaks_a_tie_the_models_cannot(tmp_path):
    summary, _ = make_study(tmp_path)
    _tied(summary, measured=True)
    first = _text(_first(write_report(summary, tmp_path)["html"].read_text()))
    lead = 27.0 / 24.98 - 1
    assert (f"Recommendation: build c.2. The models cannot tell a.1 and c.2 apart (τ AMV 26.02 ± 1.30 and "
            f"25.50 ± 1.20 mN m), but the rig measured c.2 at 27.00 mN m, {lead * 100:.1f} % above a.1's 24.98 mN m, "
            "and highest of all.") in first
    assert "carry no stated spread" in first


def test_models_below_the_rig_are_said_to_be(tmp_path):
    summary, _ = make_study(tmp_path)
    for r in summary["ranking"]["rows"]:
        r.update(error_point=-0.70, error_distributed=-0.60, error_amv=-0.55 if r["design"] == "a.1" else -0.41)
    first = _text(_first(write_report(summary, tmp_path)["html"].read_text()))
    assert ("Every model torque sits below the rig's: τ AMV by 41.0 % to 55.0 % (τ point 70.0 % to 70.0 %, "
            "τ distributed 60.0 % to 60.0 %), over the 2 measured designs.") in first


def test_a_summary_with_nothing_ranked_says_so(tmp_path):
    html = write_report({"study": {"name": "empty"}}, tmp_path)["html"].read_text()
    first = _first(html)
    assert "No design was ranked." in first and "No gear pair in this study." in first
