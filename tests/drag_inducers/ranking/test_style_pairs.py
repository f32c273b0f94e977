"""style_pairs: style 1 against style 2 of one frame, by each torque source."""

import pytest

from drag_inducers.ranking.style_pairs import style_comparison, style_pairs


def test_style_pairs():
    assert style_pairs(["a.1", "a.2", "b.1", "c.2", "x.1", "x.2", "y"]) == [("a", "a.1", "a.2"), ("x", "x.1", "x.2")]
    torques = {"tau_amv": {"c.1": 8.0e-3, "c.2": 8.0e-3, "a.1": 10e-3, "a.2": 11e-3},
               "tau_cfd": {"c.1": 8.0e-3, "c.2": 7.5e-3, "a.1": 13e-3, "a.2": 13.3e-3},
               "measured": {"c.1": 14.78e-3, "c.2": 15.46e-3}}
    spread = {"tau_cfd": {"c.1": 0.2e-3, "c.2": 0.2e-3, "a.1": 0.2e-3, "a.2": 0.2e-3}}
    record = style_comparison(torques, spread)
    a, c = record["frames"]
    assert (a["frame"], c["frame"]) == ("a", "c")
    # A tie (the mass-averaged model cannot see the style for n >= 3) is no win.
    assert c["by_source"]["tau_amv"]["style_2_beats"] is False and c["by_source"]["tau_amv"]["gain"] == 0.0
    assert c["by_source"]["tau_cfd"]["style_2_beats"] is False and c["by_source"]["tau_cfd"]["separated"] is True
    assert c["by_source"]["measured"]["gain"] == pytest.approx(15.46 / 14.78 - 1)
    assert c["by_source"]["measured"]["separated"] is None
    # 13.3 against 13.0 with 0.2 each: style 2 above, not beyond the uncertainty.
    assert a["by_source"]["tau_cfd"]["style_2_beats"] is True and a["by_source"]["tau_cfd"]["separated"] is False
    assert "measured" not in a["by_source"]
    assert record["summary"] == {"tau_amv": {"frames": 2, "style_2_beats": 1, "separated_and_beats": 0},
                                 "tau_cfd": {"frames": 2, "style_2_beats": 1, "separated_and_beats": 0},
                                 "measured": {"frames": 1, "style_2_beats": 1, "separated_and_beats": 0}}
    assert style_comparison({"tau_amv": {"a.1": 1.0}}) is None

