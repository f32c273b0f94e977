"""A body turned about the flow axis keeps its C_d, within the stated uncertainty.

The uniform-flow case has no preferred direction across the flow, so a body
turned about the flow axis (z) must read the same C_d; only the mesh sees the
turn (the tunnel's hexahedra cut the body's edges at another angle).  The
``auto`` symmetry setting relies on it when it turns a body onto its mirror
planes (:mod:`cfd_cases.symmetry`).  The test turns the 2 x 2 cm plate of the
catalogue by 30 degrees, runs both orientations with the real OpenFOAM on
the ``ci`` preset, and fails when the two C_d differ by more than the band
the preset states for one C_d (:func:`cfd_cases.spec.preset_cd_uncertainty`).
Both run in the whole tunnel (``symmetry = "off"``): ``auto`` would turn the
plate back onto its mirror planes and mesh the same quarter twice.

Measured with OpenFOAM v1912, serial: C_d 1.1664 square to the tunnel (69 k
cells, at the 600-iteration cap, window std 0.0003) and 1.1530 turned (72 k
cells, settled at iteration 430), 1.2 % apart against the ci band of 2.7 %.
The hemisphere cup, tried first at half the cost, read 1.4004 and 1.3795
(1.5 % apart) but its whole-tunnel C_d still wanders: stopped at iteration
261 instead of 506 the same mesh read 1.4120, which put the pair 2.3 % apart.
"""

import functools
import math
import os

import numpy as np
import pytest
import trimesh

from cfd_cases.results import case_result
from cfd_cases.runner import openfoam_available, run_case
from cfd_cases.spec import CfdCaseSpec, preset, preset_cd_uncertainty
from cfd_cases.writer import write_case
from drag_inducers.build import ShapeDesign, build_shape_set
from geomtools.cores import side_by_side

#: The two runs side by side, each serial (1,030 iterations at about 0.38 s,
#: 6.5 min of CPU in all): not one after the other on two MPI ranks each,
#: whose waiting rank spins on a core the suite's other worker needs (a whole
#: run beside the search tests took 427 s so, against 147 s beside lighter
#: ones).
CORES = min(2, len(os.sched_getaffinity(0)))
_AVAILABLE, _NOTE = openfoam_available(1)
#: Without OpenFOAM the test is skipped, except in CI (which installs it).
needs_openfoam = pytest.mark.skipif(not _AVAILABLE and not os.environ.get("CI"), reason=_NOTE)

#: The turn about the flow axis, degrees: not a turn that maps the square
#: onto itself (a multiple of 90).
TURN_DEG = 30.0
PRESET = "ci"
#: Coordinates of an STL in metres round-trip to this (single precision of
#: centimetre coordinates).
STL_ATOL_M = 1e-8


@functools.lru_cache(maxsize=1)
def _plate():
    return build_shape_set(ShapeDesign("plate", perimeter_m=0.08))


def _turn(turn_deg: float) -> np.ndarray:
    return trimesh.transformations.rotation_matrix(math.radians(turn_deg), [0.0, 0.0, 1.0])


def _plate_case(out, turn_deg: float):
    built = _plate()
    record = built.record
    body = built.parts["di"].copy()
    body.apply_transform(_turn(turn_deg))
    spec = CfdCaseSpec(f"plate-{turn_deg:g}deg", record["frontal_area_m2"], record["reference_length_m"],
                       mesh=preset(PRESET, symmetry="off"), preset_name=PRESET, n_procs=1, design=record)
    return write_case(spec, body, out)


@pytest.fixture(scope="module")
def turned_plates(tmp_path_factory):
    """Turn (degrees) -> (run outcome, case result) of the plate."""
    root = tmp_path_factory.mktemp("orientation")
    turns = (0.0, TURN_DEG)
    cases = [_plate_case(root / f"plate-{turn:g}deg", turn) for turn in turns]
    outcomes = side_by_side(cases, run_case, CORES)
    return {turn: (outcome, case_result(case)) for turn, case, outcome in zip(turns, cases, outcomes)}


def test_the_case_body_is_the_plate_turned_about_the_flow_axis(tmp_path):
    straight, turned = (_plate_case(tmp_path / f"plate-{turn:g}", turn) for turn in (0.0, TURN_DEG))
    facets = [trimesh.load_mesh(case / "constant" / "triSurface" / "body.stl", process=False).triangles
              for case in (straight, turned)]
    # Every facet of the turned case is the straight one's turned about z.
    expected = facets[0] @ _turn(TURN_DEG)[:3, :3].T
    assert np.allclose(facets[1], expected, rtol=0, atol=STL_ATOL_M)
    assert not np.allclose(facets[1], facets[0], rtol=0, atol=1e-4)


@needs_openfoam
def test_turned_plate_reads_the_same_cd_within_the_preset_band(turned_plates):
    for turn, (outcome, result) in turned_plates.items():
        assert outcome.status in ("converged", "not_converged"), f"plate turned {turn:g} deg: {outcome.reason}"
        assert result["mesh_ok"], f"plate turned {turn:g} deg: checkMesh failed"
    cd = {turn: result["cd"] for turn, (_, result) in turned_plates.items()}
    band = preset_cd_uncertainty(PRESET)
    mean = 0.5 * (cd[0.0] + cd[TURN_DEG])
    difference = abs(cd[TURN_DEG] - cd[0.0])
    assert difference <= band * mean, (
        f"the plate reads C_d {cd[0.0]:.4f} square to the tunnel and {cd[TURN_DEG]:.4f} turned {TURN_DEG:g} deg "
        f"about the flow: {difference / mean:.2%} apart, more than the {PRESET} preset's band of {band:.1%}")
