"""cfd_cases.rank_cases: CFD case folders read as ranking rows.

Cases written by the real writer and left unrun (status pending): no solver
output is made up.  The real runs are in test_cli_rank.py.
"""

import pytest

from cfd_cases.rank_cases import read_results
from drag_inducers.layout import ConnectionStyle
from drag_inducers.optimise import optimise_frames
from drag_inducers.ranking.inputs import rig_frames
from drag_inducers.ranking.rank import rank_designs
from drag_inducers.ranking.rows import OperatingPoint
from drag_inducers.rig import PUBLISHED_LIMITS, RIG_OMEGA_RAD_PER_S, RIG_TAIL_RADIUS_M, rig_designs
from geomtools.errors import InvalidDesign


RIG = OperatingPoint(RIG_OMEGA_RAD_PER_S, RIG_TAIL_RADIUS_M)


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

