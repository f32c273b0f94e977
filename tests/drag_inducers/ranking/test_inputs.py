"""Results and measured-torque CSV files, and the rig frames."""

import pytest

from cfd_cases.rank_cases import read_cfd_results, read_results
from drag_inducers.frame import FrameDesign
from drag_inducers.layout import ConnectionStyle
from drag_inducers.ranking.inputs import read_measured_csv, read_results_csv, rig_frames
from drag_inducers.ranking.rank import rank_designs
from drag_inducers.ranking.rows import OperatingPoint
from drag_inducers.rig import RIG_OMEGA_RAD_PER_S, RIG_TAIL_RADIUS_M, RIG_TORQUE_NM
from geomtools.errors import InvalidDesign


RIG = OperatingPoint(RIG_OMEGA_RAD_PER_S, RIG_TAIL_RADIUS_M)


#: The rig's measured order, largest torque first (spec section 7).
MEASURED_ORDER = ["a.2", "a.1", "b.2", "b.1", "d.2", "d.1", "c.2", "c.1", "e.2", "e.1"]


def rig_csv(rig, path):
    """A results CSV of the rig designs at their effective C_d (names only, no frame columns)."""
    lines = ["design,cd"] + [f"{name},{cd!r}" for name, (_, _, cd) in rig.items()]
    path.write_text("\n".join(lines) + "\n")
    return path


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

