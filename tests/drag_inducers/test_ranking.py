"""Ranking designs by tail torque: the rig designs, rank rules, comparisons, files.

The rig check: at the effective C_d of each rig design (the point model
inverted on its measured torque, spec section 6) the point model gives back
the measured torque and hence the measured ranking; the other models scale
each design's torque by a factor of its geometry alone.
"""

import csv
import io
import math

import pytest
from scipy import stats

from cfd_cases.rank_cases import read_cfd_results, read_results
from drag_inducers.ranking.inputs import read_measured_csv, read_results_csv, rig_frames
from drag_inducers.rig import PUBLISHED_LIMITS, RIG_OMEGA_RAD_PER_S, RIG_TAIL_RADIUS_M, RIG_TORQUE_NM, rig_designs
from drag_inducers.frame import FrameDesign
from drag_inducers.layout import ConnectionStyle
from drag_inducers.optimise import optimise_frames
from drag_inducers.ranking.agreement import compare_rankings, spearman_rho
from drag_inducers.ranking.rows import AREA_REL_TOL, DEFAULT_METRIC, METRICS, OperatingPoint, RankRow
from drag_inducers.ranking.rank import rank_designs
from drag_inducers.ranking.output import CSV_COLUMNS, plot_ranking, ranking_csv, write_ranking_csv
from drag_inducers.ranking.torque import effective_cd, max_balance_angle_deg, tail_torques
from geomtools.errors import InvalidDesign

RIG = OperatingPoint(RIG_OMEGA_RAD_PER_S, RIG_TAIL_RADIUS_M)
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"

#: The rig's measured order, largest torque first (spec section 7).
MEASURED_ORDER = ["a.2", "a.1", "b.2", "b.1", "d.2", "d.1", "c.2", "c.1", "e.2", "e.1"]


@pytest.fixture(scope="module")
def rig():
    """Rig design name -> (frame, style, C_dE)."""
    out = {}
    for item in rig_designs(optimise_frames(PUBLISHED_LIMITS)):
        frame = item.design.frame
        cd_e = effective_cd(RIG_TORQUE_NM[item.name], frame.frontal_area_m2, RIG_OMEGA_RAD_PER_S,
                            RIG_TAIL_RADIUS_M)
        out[item.name] = (frame, item.design.style, cd_e)
    return out


@pytest.fixture(scope="module")
def rig_rows(rig):
    return [RankRow(name, frame, style, cd, "effective C_d of the rig") for name, (frame, style, cd) in rig.items()]


def rig_csv(rig, path):
    """A results CSV of the rig designs at their effective C_d (names only, no frame columns)."""
    lines = ["design,cd"] + [f"{name},{cd!r}" for name, (_, _, cd) in rig.items()]
    path.write_text("\n".join(lines) + "\n")
    return path


# --------------------------------------------------------------------------- the rig designs


def test_measured_order_is_the_spec_table():
    assert sorted(RIG_TORQUE_NM, key=RIG_TORQUE_NM.get, reverse=True) == MEASURED_ORDER


def test_effective_cd_from_a_csv_gives_back_the_measured_torques(rig, tmp_path):
    rows = read_results(rig_csv(rig, tmp_path / "rig.csv"))
    ranking = rank_designs(rows, RIG, metric="tau_point", measured_torques_Nm=RIG_TORQUE_NM)
    for item in ranking.designs:
        # What C_dE means: the point model at C_dE is the measurement.
        assert item.torque_Nm("tau_point") == pytest.approx(RIG_TORQUE_NM[item.design], rel=1e-12)
        assert item.cd_effective == pytest.approx(item.row.cd, rel=1e-12)
        assert item.rel_error["tau_point"] == pytest.approx(0.0, abs=1e-12)
        assert item.row.cd_source == "csv" and item.status == "ok"
    assert [d.design for d in ranking.designs] == MEASURED_ORDER
    assert [d.rank for d in ranking.designs] == list(range(1, 11))
    point = ranking.comparisons["tau_point"]
    assert point.spearman_rho == pytest.approx(1.0, abs=1e-12)
    assert point.agrees and point.same_place == tuple(MEASURED_ORDER) and point.n_pairs == 45


def test_rig_frames_are_the_published_optimum(rig):
    frames = rig_frames()
    assert sorted(frames) == sorted(RIG_TORQUE_NM)
    assert frames["a.1"][0].frontal_area_m2 == pytest.approx(17.50e-4, abs=0.005e-4)
    assert frames["e.2"][0].frontal_area_m2 == pytest.approx(12.24e-4, abs=0.005e-4)
    assert frames["c.1"][1] is ConnectionStyle.BETWEEN_RIBS and frames["c.2"][1] is ConnectionStyle.ALONG_RIB


@pytest.mark.parametrize("metric", ["tau_distributed", "tau_amv"])
def test_strip_models_swap_only_a1_and_b2(rig_rows, metric):
    ranking = rank_designs(rig_rows, RIG, metric=metric, measured_torques_Nm=RIG_TORQUE_NM)
    comparison = ranking.comparison
    # At C_dE each strip model multiplies a design's measured torque by a factor
    # of its geometry; style 2 of the I frame gains most (its long side is
    # radial), which lifts b.2 (23.02 mN m) past a.1 (24.98).
    assert comparison.discordant_pairs == (("a.1", "b.2"),)
    assert set(comparison.moved) == {"a.1", "b.2"}
    assert comparison.model_rank["b.2"] == 2 and comparison.measured_rank["b.2"] == 3
    # Hand computation: d = 1 for a.1 and b.2, 0 for the rest.
    assert comparison.spearman_rho == pytest.approx(1 - 6 * 2 / (10 * (10 ** 2 - 1)), rel=1e-12)
    text = comparison.summary()
    assert "Agrees on a.2 (1), b.1 (4)" in text and "disagrees on a.1 (model 3, measured 2)" in text


def test_strip_models_exceed_the_point_model_at_cd_e(rig_rows):
    ranking = rank_designs(rig_rows, RIG, measured_torques_Nm=RIG_TORQUE_NM)
    for item in ranking.designs:
        assert item.rel_error["tau_distributed"] > 0 and item.rel_error["tau_amv"] > 0
    errors = ranking.mean_abs_rel_error
    assert errors["tau_point"] == pytest.approx(0.0, abs=1e-12)
    assert 0.10 < errors["tau_distributed"] < errors["tau_amv"] < 0.25


# --------------------------------------------------------------------------- rank rules


def test_default_metric_is_the_mass_averaged_velocity(rig_rows):
    assert DEFAULT_METRIC == "tau_amv"
    assert rank_designs(rig_rows, RIG).metric == "tau_amv"


@pytest.mark.parametrize("metric", METRICS)
def test_rank_one_is_the_largest_torque_of_the_metric(rig_rows, metric):
    ranking = rank_designs(list(reversed(rig_rows)), RIG, metric=metric)
    torques = [d.torque_Nm(metric) for d in ranking.designs]
    assert torques == sorted(torques, reverse=True)
    assert [d.rank for d in ranking.designs] == list(range(1, len(rig_rows) + 1))
    for item in ranking.designs:
        assert item.rank_by_metric[metric] == item.rank
        # Each torque is tail_torques at the operating point.
        direct = tail_torques(item.row.frame, item.row.style, cd=item.row.cd, omega_rad_per_s=150.0,
                              tail_radius_m=0.05)
        assert item.torque_Nm(metric) == pytest.approx(getattr(direct, f"{metric}_Nm"), rel=1e-12)
        assert item.frontal_area_m2 == pytest.approx(item.row.frame.frontal_area_m2, rel=1e-12)


def test_equal_torques_share_a_rank(rig):
    frame, style, _ = rig["a.1"]
    rows = [RankRow("x", frame, style, 1.4, "csv"), RankRow("w", frame, style, 1.4, "csv"),
            RankRow("big", frame, style, 2.0, "csv"), RankRow("small", frame, style, 1.0, "csv")]
    ranking = rank_designs(rows, RIG)
    assert [(d.design, d.rank) for d in ranking.designs] == [("big", 1), ("w", 2), ("x", 2), ("small", 4)]


@pytest.mark.parametrize("family, n_ribs", [("a", 2), ("c", 3), ("d", 4), ("e", 5)])
def test_connection_style_ties_where_a_model_cannot_see_it(rig, family, n_ribs):
    # Both styles of one DI at one C_d, as a uniform-flow CFD C_d gives them.
    # tau_dist = q omega^2 int (L + x)^3 dA, with x the radial offset from the
    # DI centre: the point model keeps only the area; the amv model, whose
    # lever is M2 / M1 = L + int x^2 dA / (L A), adds the second moment; the
    # distributed model adds the second and third.  n-fold symmetry makes the
    # moments of order < n the same in every direction (odd ones zero), so
    # the style drops out of the amv model for n >= 3 and of the distributed
    # one for n >= 4; both torques then differ only by round-off.
    frame, _, _ = rig[f"{family}.1"]
    assert frame.n_ribs == n_ribs
    rows = [RankRow(f"{family}.{s}", frame, s, 1.4, "cfd (ci preset)") for s in (1, 2)]
    sees_style = {"tau_point": False, "tau_amv": n_ribs == 2, "tau_distributed": n_ribs <= 3}
    for metric, sees in sees_style.items():
        ranking = rank_designs(rows, RIG, metric=metric)
        one, two = (ranking.design(f"{family}.{s}").torque_Nm(metric) for s in (1, 2))
        if sees:
            # Style 2 gains for the I frame (its long side is radial); for
            # n = 3 the distributed model favours style 1, by 0.6 %.
            assert abs(two - one) > 1e-3 * one, metric
            assert sorted(d.rank for d in ranking.designs) == [1, 2]
        else:
            assert two == pytest.approx(one, rel=1e-12), metric
            assert [d.rank for d in ranking.designs] == [1, 1], metric
            assert [d.design for d in ranking.designs] == [f"{family}.1", f"{family}.2"]


def test_round_off_is_no_order_in_a_comparison():
    c = compare_rankings({"A": 1.0, "B": 1.0 + 1e-15, "C": 0.5}, {"A": 2.0, "B": 1.0, "C": 0.1}, "tau_amv")
    assert c.discordant_pairs == () and c.model_rank == {"A": 1, "B": 1, "C": 3}


def test_failed_and_cd_less_rows_keep_their_status_and_are_not_ranked(rig):
    rows = []
    for name, (frame, style, cd) in rig.items():
        if name == "a.2":
            rows.append(RankRow(name, frame, style, None, "cfd (ci preset)", status="failed",
                                reason="simpleFoam failed: the solver diverged"))
        elif name == "c.1":
            rows.append(RankRow(name, frame, style, None, "csv", status="no_cd"))
        else:
            rows.append(RankRow(name, frame, style, cd, "csv"))
    ranking = rank_designs(rows, OperatingPoint(150.0, 0.05, pendulum_moment_Nm=0.048),
                           measured_torques_Nm=RIG_TORQUE_NM)
    assert [d.design for d in ranking.unranked] == ["a.2", "c.1"]
    assert [d.design for d in ranking.designs[-2:]] == ["a.2", "c.1"]
    for item in ranking.unranked:
        assert item.rank is None and item.torques is None and item.rel_error is None
        assert item.max_balance_angle_deg is None
        assert item.rank_by_metric == {m: None for m in METRICS}
        # The measurement and its C_dE need no C_d of ours.
        assert item.measured_torque_Nm == RIG_TORQUE_NM[item.design] and item.cd_effective > 0
    assert ranking.design("a.2").status == "failed"
    assert ranking.design("a.2").to_record()["reason"] == "simpleFoam failed: the solver diverged"
    assert [d.rank for d in ranking.ranked] == list(range(1, 9))
    assert "a.2" not in ranking.comparison.designs and len(ranking.comparison.designs) == 8
    assert ranking.to_record()["not_ranked"] == ["a.2", "c.1"]


def test_not_converged_cfd_is_ranked_with_its_status(rig):
    frame, style, _ = rig["d.2"]
    ranking = rank_designs([RankRow("d.2", frame, style, 1.3, "cfd (ci preset)", status="not_converged")], RIG)
    assert ranking.designs[0].rank == 1 and ranking.designs[0].status == "not_converged"


def test_a_rankable_row_needs_a_positive_cd(rig):
    frame, style, _ = rig["a.1"]
    with pytest.raises(InvalidDesign) as err:
        RankRow("a.1", frame, style, None, "csv")
    assert err.value.field == "cd" and "a.1" in str(err.value)
    with pytest.raises(InvalidDesign, match="-1.2"):
        RankRow("a.1", frame, style, -1.2, "csv")
    with pytest.raises(InvalidDesign) as err:
        RankRow("a.1", frame, "sideways", 1.2, "csv")
    assert err.value.field == "style"


def test_reference_area_must_be_the_frames(rig):
    frame, style, _ = rig["a.1"]
    area = frame.frontal_area_m2
    RankRow("a.1", frame, style, 1.2, "csv", reference_area_m2=area * (1 + 0.5 * AREA_REL_TOL))
    with pytest.raises(InvalidDesign, match="12 cm\\^2.*17.5 cm\\^2") as err:
        RankRow("a.1", frame, style, 1.2, "csv", reference_area_m2=12e-4)
    assert err.value.field == "frontal_area_m2"


def test_names_must_be_unique_and_rows_given(rig_rows):
    with pytest.raises(InvalidDesign, match="a.1 appears twice"):
        rank_designs(rig_rows + rig_rows[:1], RIG)
    with pytest.raises(InvalidDesign, match="no designs"):
        rank_designs([], RIG)
    with pytest.raises(InvalidDesign) as err:
        rank_designs(rig_rows, RIG, metric="tau_max")
    assert err.value.field == "metric"


def test_a_di_across_the_axis_is_an_error_naming_the_design(rig_rows):
    with pytest.raises(InvalidDesign, match="design a.1: tail radius") as err:
        rank_designs(rig_rows, OperatingPoint(150.0, 0.01))
    assert err.value.field == "tail_radius_m"


@pytest.mark.parametrize("kwargs, field, quoted", [
    ({"omega_rad_per_s": -150.0}, "omega_rad_per_s", "-150"),
    ({"omega_rad_per_s": 150.0, "tail_radius_m": 0.0}, "tail_radius_m", "0"),
    ({"omega_rad_per_s": 150.0, "count": 0}, "count", "0"),
    ({"omega_rad_per_s": 150.0, "count": True}, "count", "True"),
    ({"omega_rad_per_s": 150.0, "rho_kg_per_m3": math.nan}, "rho_kg_per_m3", "nan"),
    ({"omega_rad_per_s": 150.0, "pendulum_moment_Nm": -0.048}, "pendulum_moment_Nm", "-0.048"),
])
def test_operating_point_is_validated_at_construction(kwargs, field, quoted):
    with pytest.raises(InvalidDesign) as err:
        OperatingPoint(**kwargs)
    assert err.value.field == field and quoted in str(err.value)


def test_operating_point_is_frozen():
    point = OperatingPoint(150, 0.05)
    assert isinstance(point.omega_rad_per_s, float)
    with pytest.raises(AttributeError):
        point.omega_rad_per_s = 10.0


@pytest.mark.parametrize("metric", METRICS)
def test_balance_angle_is_that_of_the_metric_torque(rig_rows, metric):
    moment = 0.020
    ranking = rank_designs(rig_rows, OperatingPoint(150.0, 0.05, pendulum_moment_Nm=moment), metric=metric)
    for item in ranking.designs:
        tau = item.torque_Nm(metric)
        assert item.max_balance_angle_deg == pytest.approx(max_balance_angle_deg(tau, moment), rel=1e-12)
        if tau >= moment:
            assert item.max_balance_angle_deg == 90.0
    assert rank_designs(rig_rows, RIG).designs[0].max_balance_angle_deg is None


def test_measured_errors_are_relative_to_the_measurement(rig):
    frame, style, _ = rig["c.2"]
    ranking = rank_designs([RankRow("c.2", frame, style, 1.4, "csv"), RankRow("mine", frame, style, 1.5, "csv")],
                           RIG, measured_torques_Nm={"c.2": 0.01546, "elsewhere": 0.5})
    item = ranking.design("c.2")
    for metric in METRICS:
        model = item.torque_Nm(metric)
        assert item.rel_error[metric] == pytest.approx((model - 0.01546) / 0.01546, rel=1e-12)
    assert item.cd_effective == pytest.approx(effective_cd(0.01546, frame.frontal_area_m2, 150.0, 0.05), rel=1e-12)
    mine = ranking.design("mine")
    assert mine.measured_torque_Nm is None and mine.rel_error is None and mine.cd_effective is None
    # One measured design is no ranking to compare with.
    assert ranking.comparisons == {} and ranking.comparison is None
    assert ranking.mean_abs_rel_error["tau_point"] == pytest.approx(abs(item.rel_error["tau_point"]), rel=1e-12)
    with pytest.raises(InvalidDesign, match="measured torque of c.2"):
        rank_designs([RankRow("c.2", frame, style, 1.4, "csv")], RIG, measured_torques_Nm={"c.2": -1.0})


# --------------------------------------------------------------------------- comparisons


def test_spearman_against_a_hand_computation():
    # Ranks of x: 1 2 3 4 5; of y: 1 3 2 5 4; d^2 = 0 1 1 1 1 -> 1 - 6 * 4 / (5 * 24) = 0.8.
    assert spearman_rho([5, 4, 3, 2, 1], [50, 30, 40, 10, 20]) == pytest.approx(0.8, rel=1e-12)
    assert spearman_rho([1, 2, 3], [30, 20, 10]) == pytest.approx(-1.0, rel=1e-12)
    assert spearman_rho([1, 1, 1], [1, 2, 3]) is None
    with pytest.raises(ValueError, match="shape"):
        spearman_rho([1, 2], [1, 2, 3])


def test_spearman_with_ties_is_that_of_scipy():
    x = [3.0, 1.0, 2.0, 2.0, 5.0, 4.0, 4.0]
    y = [2.5, 0.5, 3.0, 1.0, 6.0, 4.0, 5.0]
    assert spearman_rho(x, y) == pytest.approx(stats.spearmanr(x, y).statistic, rel=1e-12)


def test_discordant_pairs_of_a_small_case():
    measured = {"A": 4.0, "B": 3.0, "C": 2.0, "D": 1.0}
    model = {"A": 0.30, "B": 0.40, "C": 0.20, "D": 0.10}  # A and B swapped
    c = compare_rankings(model, measured, "tau_point")
    assert c.designs == ("A", "B", "C", "D") and c.n_pairs == 6
    assert c.discordant_pairs == (("A", "B"),)
    assert c.same_place == ("C", "D") and c.moved == ("A", "B") and not c.agrees
    assert c.spearman_rho == pytest.approx(0.8, rel=1e-12)
    text = c.summary()
    assert "1 of 6 pairs ordered differently (the model puts B above A)" in text
    assert "Agrees on C (3), D (4); disagrees on A (model 2, measured 1), B (model 1, measured 2)." in text
    record = c.to_record()
    assert record["discordant_pairs"] == [["A", "B"]] and record["text"] == text


def test_a_reversed_ranking_has_every_pair_discordant():
    c = compare_rankings({"A": 1.0, "B": 2.0, "C": 3.0}, {"A": 3.0, "B": 2.0, "C": 1.0}, "tau_amv")
    assert set(c.discordant_pairs) == {("A", "B"), ("A", "C"), ("B", "C")}
    assert c.spearman_rho == pytest.approx(-1.0) and c.same_place == ("B",)


def test_a_tie_is_not_a_discordant_pair_and_only_common_designs_count():
    c = compare_rankings({"A": 1.0, "B": 1.0, "C": 0.5, "extra": 9.0}, {"A": 2.0, "B": 1.0, "C": 0.1}, "tau_amv")
    assert c.designs == ("A", "B", "C") and c.discordant_pairs == () and c.agrees
    with pytest.raises(ValueError, match="two designs"):
        compare_rankings({"A": 1.0}, {"A": 1.0, "B": 2.0}, "tau_amv")


# --------------------------------------------------------------------------- files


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


def test_record_is_plain_data(rig_rows):
    import json

    record = rank_designs(rig_rows, OperatingPoint(150.0, 0.05, pendulum_moment_Nm=0.048),
                          measured_torques_Nm=RIG_TORQUE_NM).to_record()
    text = json.dumps(record, allow_nan=False)
    assert json.loads(text)["agreement"]["metric"] == "tau_amv"
    assert set(record["agreement_by_metric"]) == set(METRICS)
    row = record["rows"][0]
    for key in ("design", "status", "rank", "cd", "cd_source", "frontal_area_m2", "tau_point_Nm",
                "tau_distributed_Nm", "tau_amv_Nm", "max_balance_angle_deg", "measured_torque_Nm",
                "cd_effective", "rel_error_amv", "n_ribs", "rim_m", "frame_length_m", "style"):
        assert key in row, key


# --------------------------------------------------------------------------- reading RESULTS


def write(path, text):
    path.write_text(text)
    return path


def test_csv_rows_with_their_own_frames(tmp_path):
    path = write(tmp_path / "mine.csv",
                 "# my designs\n"
                 "design,cd,ribs,rim_m,frame_length_m,style,frontal_area_m2\n"
                 "wide,1.4,2,0.035,0.12,2,\n"
                 "\n"
                 "narrow,,2,2cm,12cm,between-ribs,\n"
                 "a.1,1.3,,,,,17.5e-4\n")
    wide, narrow, a1 = read_results_csv(path)
    assert wide.frame == FrameDesign(2, 0.035, 0.12) and wide.style is ConnectionStyle.ALONG_RIB
    assert wide.origin == f"{path}:3" and wide.cd_source == "csv" and wide.status == "ok"
    # A unit in the cell is read, so 2cm is 0.02 m.
    assert narrow.frame.rim_m == pytest.approx(0.02) and narrow.status == "no_cd" and narrow.cd is None
    assert narrow.origin.endswith(":5")
    assert a1.frame == rig_frames()["a.1"][0] and a1.reference_area_m2 == pytest.approx(17.5e-4)


@pytest.mark.parametrize("text, fragments", [
    ("name,cd\na.1,1.4\n", [":1:", "lacks the required column(s) design"]),
    ("design,cd,rim_cm\na.1,1.4,3\n", [":1:", "unknown column(s) 'rim_cm'"]),
    ("design,cd,cd\na.1,1.4,1.4\n", [":1:", "cd appear twice"]),
    ("design,cd\na.1,1.4\nzz,1.2\n", [":3:", "'zz' is not a rig design", "ribs, rim_m, frame_length_m, style"]),
    ("design,cd,ribs,rim_m\nzz,1.2,2,0.035\n", [":2:", "not frame_length_m, style"]),
    ("design,cd\na.1,fast\n", [":2:", "cd 'fast'"]),
    ("design,cd\na.1,1.4,9\n", [":2:", "3 cells", "2 columns"]),
    ("design,cd\na.1,1.4\na.1,1.5\n", [":3:", "a.1 appears twice (first at line 2)"]),
    ("design,cd\na.1,-1.4\n", [":2:", "must be positive"]),
    ("design,cd,ribs,rim_m,frame_length_m,style\nzz,1.2,2,0.07,0.12,2\n", [":2:", "design zz", "leaves no rib"]),
    ("design,cd,ribs,rim_m,frame_length_m,style\nzz,1.2,2.5,0.03,0.12,2\n", [":2:", "ribs '2.5'"]),
    ("design,cd\n", ["no design rows"]),
    ("", ["empty"]),
])
def test_results_csv_errors_quote_file_and_line(tmp_path, text, fragments):
    path = write(tmp_path / "bad.csv", text)
    with pytest.raises(InvalidDesign) as err:
        read_results(path)
    assert err.value.field == "results"
    message = str(err.value)
    assert message.startswith(str(path))
    for fragment in fragments:
        assert fragment in message, message


def test_missing_results_are_an_error(tmp_path):
    with pytest.raises(InvalidDesign, match="no such file or folder"):
        read_results(tmp_path / "nothing.csv")
    with pytest.raises(InvalidDesign, match="no CFD case here"):
        read_cfd_results(tmp_path)


def test_measured_csv(tmp_path):
    path = write(tmp_path / "m.csv", "design,torque_Nm\na.1,0.02498\nzz,29.82mNm\n")
    assert read_measured_csv(path) == {"a.1": 0.02498, "zz": pytest.approx(0.02982, rel=1e-12)}
    for text, fragment in [("design,torque\na.1,1\n", "lacks the required column(s) torque_Nm"),
                           ("design,torque_Nm\na.1,-1\n", ":2: design a.1: torque_Nm '-1' must be positive"),
                           ("design,torque_Nm\na.1,2kg\n", ":2: torque_Nm '2kg'"),
                           ("design,torque_Nm\na.1,1\na.1,2\n", ":3: design a.1 appears twice")]:
        with pytest.raises(InvalidDesign, match=None) as err:
            read_measured_csv(write(tmp_path / "m.csv", text))
        assert err.value.field == "measured" and fragment in str(err.value), str(err.value)


# --------------------------------------------------------------------------- reading CFD case folders
# Cases written by the real writer and left unrun (status pending): no solver
# output is made up.  The real runs are in test_cli_rank.py.


@pytest.fixture(scope="module")
def written_cases(tmp_path_factory):
    from cfd_cases.spec import CfdCaseSpec, preset
    from cfd_cases.writer import write_case
    from drag_inducers.build import ShapeDesign, build_di_set, build_shape_set

    root = tmp_path_factory.mktemp("cases")
    designs = {item.name: item.design for item in rig_designs(optimise_frames(PUBLISHED_LIMITS))}
    built = build_di_set(designs["d.2"])
    spec = CfdCaseSpec("d.2", built.record["frontal_area_m2"], built.record["reference_length_m"],
                       mesh=preset("ci"), design=built.record)
    write_case(spec, built.parts["di"], root / "set" / "d.2")
    stl = CfdCaseSpec("body", built.record["frontal_area_m2"], built.record["reference_length_m"])
    write_case(stl, built.parts["di"], root / "stl-only")
    plate = build_shape_set(ShapeDesign("plate", perimeter_m=0.08))
    write_case(CfdCaseSpec("plate", plate.record["frontal_area_m2"], plate.record["reference_length_m"],
                           design=plate.record), plate.parts["di"], root / "plate")
    return root


def test_an_unrun_case_keeps_its_status(written_cases):
    (row,) = read_results(written_cases / "set")
    assert row.design == "d.2" and row.status == "pending" and row.cd is None and not row.rankable
    assert row.frame == rig_frames()["d.2"][0] and row.style is ConnectionStyle.ALONG_RIB
    assert row.cd_source == "cfd (ci preset)"
    assert read_results(written_cases / "set" / "d.2") == [row]
    ranking = rank_designs([row], RIG)
    assert ranking.designs[0].rank is None and ranking.designs[0].status == "pending"


def test_a_case_without_a_design_record_is_an_error_naming_it(written_cases):
    with pytest.raises(InvalidDesign, match="case body has no design record") as err:
        read_results(written_cases / "stl-only")
    assert err.value.field == "results" and str(err.value).startswith(str(written_cases / "stl-only"))


def test_a_catalogue_shape_case_is_no_t_frame(written_cases):
    with pytest.raises(InvalidDesign, match="catalogue-shape \\(plate\\), not a T-frame DI"):
        read_results(written_cases / "plate")
