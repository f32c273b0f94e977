"""The print stage's result: its warnings."""

from aerotail.stages.prints import PrintStageResult


def test_part_problems_notes_and_failures_are_warnings():
    record = {"enabled": True, "status": "done", "note": "prusa-slicer is not installed: not sliced",
              "parts": [{"part": "frame-a.1", "problems": ["wall 0.3 mm under 0.4 mm"]}, {"part": "mould"}]}
    assert PrintStageResult.from_record(record).warnings() == [
        "print part frame-a.1: wall 0.3 mm under 0.4 mm", "prusa-slicer is not installed: not sliced"]
    failed = {"enabled": True, "status": "failed", "reason": "no gear pair", "parts": []}
    assert PrintStageResult.from_record(failed).warnings() == ["print parts failed: no gear pair"]
    off = {"enabled": False, "parts": [], "note": "print parts switched off in the study ([prints] run = false)"}
    assert PrintStageResult.from_record(off).warnings() == []
    assert PrintStageResult.from_record(off).to_record() == off
