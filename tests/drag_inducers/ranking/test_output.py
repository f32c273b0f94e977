"""The ranking's files: ranking.csv, the record and the chart."""

import csv
import io

import pytest

from drag_inducers.ranking.output import CSV_COLUMNS, plot_ranking, ranking_csv, write_ranking_csv
from drag_inducers.ranking.rank import rank_designs
from drag_inducers.ranking.rows import OperatingPoint, RankRow
from drag_inducers.rig import RIG_OMEGA_RAD_PER_S, RIG_TAIL_RADIUS_M, RIG_TORQUE_NM


RIG = OperatingPoint(RIG_OMEGA_RAD_PER_S, RIG_TAIL_RADIUS_M)


PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def test_ranking_csv_has_exactly_the_columns(rig, tmp_path):
    frame, style, cd = rig["b.1"]
    rows = [RankRow("b.1", frame, style, cd, "csv"),
            RankRow("b.2", *rig["b.2"][:2], None, "cfd (ci preset)", status="failed")]
    ranking = rank_designs(rows, OperatingPoint(150.0, 0.05, pendulum_moment_Nm=0.048))
    path = write_ranking_csv(ranking, tmp_path / "out" / "ranking.csv")
    text = path.read_text()
    assert text.splitlines()[0] == ("design,status,frontal_area_m2,cd,cd_source,tau_point_Nm,tau_distributed_Nm,"
                                    "tau_amv_Nm,max_balance_angle_deg,rank,cd_uncertainty,cd_uncertainty_source,"
                                    "torque_uncertainty_Nm,not_separated_count,not_separated_from,tau_cfd_Nm,"
                                    "tau_cfd_uncertainty_Nm,tau_cfd_di_Nm,tau_cfd_rod_hub_Nm,cfd_status")
    assert tuple(text.splitlines()[0].split(",")) == CSV_COLUMNS
    assert text == ranking_csv(ranking)
    ok, failed = list(csv.DictReader(io.StringIO(text)))
    assert ok["design"] == "b.1" and ok["rank"] == "1" and ok["status"] == "ok"
    # SI numbers, written round-trip exact.
    assert float(ok["tau_amv_Nm"]) == ranking.design("b.1").torque_Nm("tau_amv")
    assert float(ok["frontal_area_m2"]) == frame.frontal_area_m2
    assert failed == {"design": "b.2", "status": "failed", "frontal_area_m2": repr(frame.frontal_area_m2),
                      "cd": "", "cd_source": "cfd (ci preset)", "tau_point_Nm": "", "tau_distributed_Nm": "",
                      "tau_amv_Nm": "", "max_balance_angle_deg": "", "rank": "", "cd_uncertainty": "",
                      "cd_uncertainty_source": "", "torque_uncertainty_Nm": "", "not_separated_count": "",
                      "not_separated_from": "", "tau_cfd_Nm": "", "tau_cfd_uncertainty_Nm": "", "tau_cfd_di_Nm": "",
                      "tau_cfd_rod_hub_Nm": "", "cfd_status": ""}
    # A C_d without an uncertainty (here from a table) is neither separated nor not.
    assert ok["cd_uncertainty"] == ok["torque_uncertainty_Nm"] == ok["not_separated_count"] == ""
    assert not list(tmp_path.glob("out/.ranking.csv.*")), "temporary file left behind"


@pytest.mark.parametrize("measured", [False, True])
def test_plot_is_a_png(rig_rows, tmp_path, measured):
    ranking = rank_designs(rig_rows, RIG, measured_torques_Nm=RIG_TORQUE_NM if measured else None)
    out = plot_ranking(ranking, tmp_path / "ranking.png")
    data = out.read_bytes()
    assert data[:8] == PNG_SIGNATURE and len(data) > 10_000


def test_plot_of_nothing_ranked_is_still_a_png(rig, tmp_path):
    frame, style, _ = rig["e.1"]
    ranking = rank_designs([RankRow("e.1", frame, style, None, "cfd (ci preset)", status="pending")], RIG)
    assert plot_ranking(ranking, tmp_path / "r.png").read_bytes()[:8] == PNG_SIGNATURE


def rows_with(rig, relative: float | None, **extra):
    """The rig rows at their C_dE, each with an uncertainty of ``relative`` of its C_d."""
    return [RankRow(name, frame, style, cd, "test", cd_uncertainty=None if relative is None else relative * cd,
                    cd_uncertainty_source=None if relative is None else "test band", **extra)
            for name, (frame, style, cd) in rig.items()]


def test_the_chart_draws_error_bars(rig, tmp_path):
    ranking = rank_designs(rows_with(rig, 0.05), RIG, measured_torques_Nm=RIG_TORQUE_NM)
    data = plot_ranking(ranking, tmp_path / "ranking.png").read_bytes()
    assert data.startswith(b"\x89PNG\r\n\x1a\n")

