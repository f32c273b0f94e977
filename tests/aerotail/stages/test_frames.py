"""The frame stage writes the optimisation first and hands it on."""

from aerotail.stages.common import StageInputs
from aerotail.stages.frames import FRAME_OPTIMISATION_SCHEMA, FrameStageResult, frame_stage
from aerotail.studyfile import default_study
from geomtools.records import read_record


def test_the_frame_stage_writes_its_record_and_keeps_the_optimisation(tmp_path):
    result = frame_stage(StageInputs(default_study(), tmp_path, preview=False))
    written = read_record(tmp_path / "frame_optimisation.json", FRAME_OPTIMISATION_SCHEMA)
    assert {k: v for k, v in written.items() if k != "schema"} == result.to_record()
    assert result.optimisation is not None and result.best["n_ribs"] == result.optimisation.best.n_ribs
    assert FrameStageResult.from_record(result.to_record()) == result
    assert result.warnings() == []
