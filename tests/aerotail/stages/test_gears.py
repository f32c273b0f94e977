"""The gear stage's result: its status enum, what it tells the print stage, its warnings."""

import pytest

from aerotail.stages.gears import GearStageResult, GearStageStatus


def test_a_pair_that_does_not_mesh_is_a_warning_with_its_reasons():
    result = GearStageResult.from_record({"enabled": True, "status": "does not mesh",
                                          "reasons": ["interference at 12 deg", "undercut"]})
    assert result.status == GearStageStatus.DOES_NOT_MESH and not result.meshes
    assert result.warnings() == ["gear pair: does not mesh: interference at 12 deg; undercut"]


def test_a_failed_pair_warns_with_its_reason_and_a_meshing_one_not_at_all():
    failed = GearStageResult.from_record({"enabled": True, "status": "failed", "reason": "bad bore"})
    assert failed.warnings() == ["gear pair: failed: bad bore"]
    meshing = GearStageResult.from_record({"enabled": True, "status": "meshes", "reasons": []})
    assert meshing.meshes and meshing.warnings() == []
    absent = GearStageResult.from_record({"enabled": False, "status": "not in the study"})
    assert not absent.meshes and absent.warnings() == []
    assert absent.to_record() == {"enabled": False, "status": "not in the study"}


def test_an_unknown_status_is_refused():
    with pytest.raises(ValueError):
        GearStageResult.from_record({"enabled": True, "status": "sort of meshes"}).status
