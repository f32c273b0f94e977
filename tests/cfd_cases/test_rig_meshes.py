"""Every rig design meshes: the ten designs a.1 .. e.2 on the ``ci`` preset.

Each design is built as the study builds it (the optimal frame of its rib
count, :func:`drag_inducers.rig.rig_designs`), written through its design
record and :func:`cfd_cases.writer.write_case`, and meshed with the real
OpenFOAM: blockMesh, surfaceFeatureExtract, snappyHexMesh and checkMesh
(:data:`cfd_cases.writer.TUNNEL_MESH_STEPS`), judged by the runner's own rule
for a failed step.  Nothing is solved.

The regression this guards: with snappyHexMesh's ``maxBoundarySkewness`` at
20, feature snapping left body faces above checkMesh's limit of 4 for every
face: in the whole tunnel one face of e.1 at skewness 7.7 and two of a.1 at
4.5 (the study ranked nine designs of ten), in the half tunnel of ``symmetry
auto`` one of e.2 at 4.4.
"""

import os
import re
import subprocess

import pytest

from cfd_cases.results import mesh_summary
from cfd_cases.runner import openfoam_available, openfoam_environment
from cfd_cases.step_failures import step_failure
from cfd_cases.spec import CfdCaseSpec, preset
from cfd_cases.writer import TUNNEL_MESH_STEPS, write_case
from drag_inducers.build import build_di_set, write_di_set
from drag_inducers.design_record import DesignRecord
from drag_inducers.optimise import optimise_frames
from drag_inducers.rig import PUBLISHED_LIMITS, rig_designs, rig_entries

_AVAILABLE, _NOTE = openfoam_available(1)
#: Without OpenFOAM the tests are skipped, except in CI (which installs it).
needs_openfoam = pytest.mark.skipif(not _AVAILABLE and not os.environ.get("CI"), reason=_NOTE)

#: checkMesh's (OpenFOAM v1912) limit on the skewness of any face.
CHECKMESH_MAX_SKEWNESS = 4.0
#: A step that takes longer than this has hung (each takes seconds here).
STEP_TIMEOUT_S = 600


@pytest.fixture(scope="module")
def rig_cases(tmp_path_factory):
    """Design name -> its written ``ci`` case folder, for all ten designs."""
    root = tmp_path_factory.mktemp("rig_meshes")
    cases = {}
    for item in rig_designs(optimise_frames(PUBLISHED_LIMITS)):
        folder = write_di_set(build_di_set(item.design), root / "designs" / item.name, preview=False)
        record = DesignRecord.from_record(folder)
        spec = CfdCaseSpec(item.name, record.reference_area_m2, record.reference_length_m, mesh=preset("ci"),
                           preset_name="ci", n_procs=1, design=record.record)
        cases[item.name] = write_case(spec, record.read_body(), root / "cases" / item.name)
    return cases


def test_the_fixture_writes_every_rig_design(rig_cases):
    assert sorted(rig_cases) == sorted(entry.name for entry in rig_entries())
    assert len(rig_cases) == 10


@needs_openfoam
@pytest.mark.parametrize("name", [entry.name for entry in rig_entries()])
def test_rig_design_meshes_and_passes_checkmesh(rig_cases, name):
    case = rig_cases[name]
    env = openfoam_environment(1)
    for step, cmd in TUNNEL_MESH_STEPS:
        log = case / f"log.{step}"
        with log.open("w") as out:
            done = subprocess.run(cmd, cwd=case, env=env, stdout=out, stderr=subprocess.STDOUT,
                                  timeout=STEP_TIMEOUT_S)
        reason = step_failure(step, cmd, log, done.returncode)
        assert reason is None, f"design {name}: {reason}"
    text = (case / "log.checkMesh").read_text()
    assert "Mesh OK." in text and not re.search(r"Failed [1-9]\d* mesh checks", text), text[-2000:]
    summary = mesh_summary(case)
    assert summary["mesh_ok"]
    # The ci preset gives these bodies 23 k to 29 k cells in the half tunnel
    # of their mirror plane, 45 k to 57 k in the whole one.
    assert 5_000 < summary["cells"] < 200_000, summary
    skewness = float(re.search(r"Max skewness = (\S+?),? ", text).group(1))
    assert skewness <= CHECKMESH_MAX_SKEWNESS
    body = re.search(r"^\s*body\s+(\d+)\s+(\d+)", text, re.M)
    assert body and int(body.group(1)) > 100, "the body patch has (almost) no faces: the body was not meshed"


def test_failed_checkmesh_is_reported_with_the_check_it_failed(tmp_path):
    # The end of e.1's log.checkMesh before the fix (OpenFOAM v1912).
    log = tmp_path / "log.checkMesh"
    log.write_text("    Face pyramids OK.\n"
                   " ***Max skewness = 7.6635013, 1 highly skew faces detected which may impair the quality "
                   "of the results\n"
                   "  <<Writing 1 skew faces to set skewFaces\n"
                   "    Coupled point location match (average 0) OK.\n\n"
                   "Failed 1 mesh checks.\n\nEnd\n")
    reason = step_failure("checkMesh", ["checkMesh"], log, 0)
    assert reason.startswith("checkMesh failed 1 mesh checks")
    assert "Max skewness = 7.6635013, 1 highly skew faces" in reason and "log.checkMesh" in reason
    log.write_text("    Max skewness = 3.4968652 OK.\n    Coupled point location match (average 0) OK.\n\n"
                   "Mesh OK.\n\nEnd\n")
    assert step_failure("checkMesh", ["checkMesh"], log, 0) is None
