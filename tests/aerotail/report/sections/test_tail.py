"""The spinning tail's blocks: its cases and the rig table."""


from aerotail.report import write_report
from drag_inducers.rig import RIG_TORQUE_NM
from report_cases import parse_page as _parse, png as _png


#: Made-up CFD torques of the rig designs' tails (mN m) for the report: c.2
#: below c.1, b and d within their uncertainty (0.2 mN m each).
TAIL_TORQUES_mNm = {"a.1": 13.0, "a.2": 14.5, "b.1": 11.0, "b.2": 11.2, "c.1": 8.0, "c.2": 7.5, "d.1": 9.0,
                    "d.2": 9.3, "e.1": 6.0, "e.2": 6.5}


def test_the_report_gains_the_tail_cases_and_the_rig_table(tmp_path):
    """The ranking stage run on the CFD stage's tail entries (as it writes them,
    their figures made up here) and the report of its record: the tail cases
    with their pictures, the CFD torque against the rig split by part, Spearman,
    the pairs the CFD cannot separate and style 2 against style 1 per frame."""
    from dataclasses import replace

    from aerotail.stages.cfd import CfdStageResult
    from aerotail.stages.common import StageInputs
    from aerotail.stages.designs import DesignRow, DesignsResult, DesignStatus
    from aerotail.stages.ranking import rank_stage
    from aerotail.studyfile import default_study
    from drag_inducers.optimise import optimise_frames
    from drag_inducers.rig import PUBLISHED_LIMITS, rig_designs

    spec = default_study()
    spec = replace(spec, operating=replace(spec.operating, metric="tau_cfd"), cfd=replace(spec.cfd, mode="tail"))
    designs = DesignsResult(tuple(
        DesignRow(item.name, DesignStatus.BUILT, figures={"film": item.design.film.kind.value}, design=item.design)
        for item in rig_designs(optimise_frames(PUBLISHED_LIMITS))))
    entries = []
    for name, torque in TAIL_TORQUES_mNm.items():
        folder = f"tail-cases/{name}"
        entry = {"design": name, "case": folder, "status": "converged", "preset": "ci", "omega_rad_per_s": 150.0,
                 "di_radius_m": 0.05, "di_count": 2, "torque_Nm": torque * 1e-3, "torque_uncertainty_Nm": 0.2e-3,
                 "torque_uncertainty_source": "window spread only", "power_W": 150.0 * torque * 1e-3,
                 "parts": {"di": 0.8 * torque * 1e-3, "rod_hub": 0.2 * torque * 1e-3}, "iterations": 412,
                 "cells": 59622, "wall_time_s": 96.9, "convergence_plot": None,
                 "pictures": [f"{folder}/plots/velocity_rotation_plane.png", f"{folder}/plots/velocity_across_di.png"]}
        if name != "e.2":
            for rel in entry["pictures"]:
                _png(tmp_path / rel, rel)
        entries.append(entry)
    entries[-1]["pictures"] = []
    entries[-1]["pictures_note"] = "the velocity slices cannot be drawn: no OpenGL"
    entries.append({"design": "x.1", "case": "tail-cases/x.1", "status": "failed", "torque_Nm": None,
                    "reason": "snappyHexMesh finished with mesh errors", "pictures": []})
    cfd = {"enabled": True, "available": True, "preset": "ci", "mode": "tail", "cases": [], "tail_cases": entries}
    ranking = rank_stage(StageInputs(spec, tmp_path), designs, CfdStageResult.from_record(cfd)).to_record()
    summary = {"study": {"name": "tail report"}, "cfd": cfd, "ranking": ranking}
    paths = write_report(summary, tmp_path)
    html = paths["html"].read_text()
    markdown = paths["markdown"].read_text()

    cfd_part = markdown.split('<a id="cfd"></a>')[1].split('<a id="ranking"></a>')[0]
    assert "No uniform-flow case in this study" in cfd_part and "10 of 11 tail cases ran" in cfd_part
    assert "| a.2 | `tail-cases/a.2` | converged | 14.50 ± 0.20 | 11.60 | 2.90 | 2.175 | 412 | 59,622 |" in cfd_part
    assert "snappyHexMesh finished with mesh errors" in cfd_part
    assert "e.2: the velocity slices cannot be drawn: no OpenGL" in cfd_part
    # 18 slices of nine cases embedded in the page, none of the tenth.
    page = _parse(html)
    slices = [src for src in page.images if src.startswith("data:image/png")]
    assert len(slices) >= 18
    assert "a.1: velocity in the plane of rotation" in html and "e.2: velocity across a DI" not in html

    rig = markdown.split('<a id="comparison"></a>')[1].split('<a id="gears"></a>')[0]
    assert "### The spinning tail against the measurement" in rig
    # Rows in measured order, each with the split by part and the error against the rig.
    assert rig.index("| a.2 |") < rig.index("| a.1 |") < rig.index("| c.2 |") < rig.index("| c.1 |")
    assert "| c.2 | converged | 7.50 ± 0.20 | 6.00 | 1.50 | 80.0 % | 15.46 | -51.5 % | 8 | 7 |" in rig
    # Ranked by the CFD torque, the rank correlation is said once, by the comparison.
    assert "Spearman rank correlation ρ = 0.988 over 10 measured designs (45 pairs, 1 ordered differently" in rig
    assert markdown.count("Spearman") == 1
    # Ranked by the CFD torque, the pairs it cannot separate are the summary's to name, once.
    assert "2 of the 45 pairs cannot: b.2/b.1, d.2/d.1; every other pair is separated." in markdown
    assert markdown.count("b.2/b.1") == 1
    mean = sum(abs(t * 1e-3 / RIG_TORQUE_NM[n] - 1) for n, t in TAIL_TORQUES_mNm.items()) / 10
    assert f"Mean \\|error\\| of the CFD torque against the measurement: {mean * 100:.1f} % over 10 designs" in rig
    assert "| c | c.1 / c.2 | 8.00 | 7.50 | -6.2 % | no | yes | +4.6 % | yes |" in rig
    assert "By the CFD, style 2 beats style 1 for 4 of 5 frames (2 beyond the uncertainty); measured, for 5 of 5" in rig
    summary_part = html.split('id="summary"')[1].split('id="frames"')[0]
    assert "τ CFD (spinning tail)" in summary_part and "14.50 ± 0.20" in summary_part
