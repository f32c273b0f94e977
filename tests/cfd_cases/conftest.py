"""Fixtures shared by the CFD case tests: tunnel cases of catalogue shapes on the ci preset."""

import os

import pytest

from cfd_cases.spec import CfdCaseSpec, preset
from cfd_cases.writer import write_case
from drag_inducers.build import ShapeDesign, build_shape_set

#: Cores of a case: two at most (the suite runs two tests at a time on two cores).
CORES = min(2, os.cpu_count() or 1)


def _shape_case(name, perimeter_m, out, **overrides):
    built = build_shape_set(ShapeDesign(name, perimeter_m=perimeter_m))
    record = built.record
    spec = CfdCaseSpec(name, record["frontal_area_m2"], record["reference_length_m"],
                       mesh=preset("ci", **overrides), n_procs=CORES, design=record)
    return write_case(spec, built.parts["di"], out), record


@pytest.fixture(scope="session")
def cores():
    """:data:`CORES`."""
    return CORES


@pytest.fixture(scope="session")
def shape_case():
    """Write the tunnel case of a catalogue shape: ``shape_case(name, perimeter_m, out, **preset
    overrides)`` returns the case folder and the shape's design record."""
    return _shape_case


@pytest.fixture(scope="module")
def hemisphere_case(tmp_path_factory):
    """The written (never run) case of the catalogue's hemisphere cup, and its design record."""
    case, record = _shape_case("hemisphere", 0.12, tmp_path_factory.mktemp("cfd") / "hemisphere")
    return case, record
