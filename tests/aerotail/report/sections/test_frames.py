"""The frame optimisation section: the limits, the candidates and the best frame."""

from aerotail.report.blocks import Table
from aerotail.report.markdown import render_markdown
from aerotail.report.sections.frames import frames_section

CANDIDATES = [{"n_ribs": 2, "feasible": True, "rim_m": 0.0021, "rib_m": 0.0579, "area_m2": 17.50e-4, "width_m": 0.05,
               "reach_m": 0.0456, "active_constraints": ["width", "min_rim"]},
              {"n_ribs": 3, "feasible": True, "rim_m": 0.002, "rib_m": 0.038, "area_m2": 15.1e-4, "width_m": 0.05,
               "reach_m": 0.05},
              {"n_ribs": 8, "feasible": False}]


def test_the_best_candidate_is_flagged_and_an_infeasible_one_gives_its_reason():
    blocks = frames_section({"frame_optimisation": {"limits": {"max_reach_m": None}, "candidates": CANDIDATES,
                                                    "best": CANDIDATES[0]}})
    markdown = render_markdown(blocks)
    assert "| largest reach | no limit |" in markdown
    assert "| 2 | best | 2.10 | 57.90 | 17.50 | 50.00 | 45.60 | width, smallest rim |" in markdown
    assert "| 3 | feasible | 2.00 | 38.00 | 15.10 | 50.00 | 50.00 | none |" in markdown
    assert "| 8 | **infeasible** | – | – | – | – | – | no reason recorded |" in markdown
    assert "– under “reach (mm)”: an infeasible frame has no dimensions; the last column says why." in markdown
    assert "Best frame: n = 2 ribs, area 17.50 cm², rim 2.10 mm, rib 57.90 mm." in markdown
    table = next(b for b in blocks if isinstance(b, Table) and b.header[0] == "n ribs")
    assert [r.tone for r in table.rows] == ["ok", None, "muted"]


def test_limits_that_admit_no_frame_say_so():
    markdown = render_markdown(frames_section({"frame_optimisation": {"limits": {"a_m": 1}, "candidates": []}}))
    assert "No candidate frames recorded." in markdown
    assert "> **NO FEASIBLE FRAME**: the limits admit no frame." in markdown
    assert render_markdown(frames_section({})) == "No frame optimisation in this study.\n"
