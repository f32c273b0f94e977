"""The CFD stage's result: its section of study.json and back, and its warnings."""

from aerotail.stages.cfd import CaseEntry, CaseEntryStatus, CfdStageResult

SECTION = {
    "enabled": True, "preset": "ci", "mode": "both", "executor": "local", "available": True, "note": None,
    "cases": [
        {"design": "a.1", "case": "cases/a.1", "status": "converged", "cd": 1.2, "convergence_plot": None},
        {"design": "a.2", "case": "cases/a.2", "status": "failed", "cd": None, "reason": "blockMesh failed"},
        {"design": "b.1", "case": "cases/b.1", "status": "not_converged", "cd": 1.1},
    ],
    "tail_cases": [
        {"design": "a.1", "case": "tail-cases/a.1", "status": "submitted", "torque_Nm": None,
         "pictures_note": "the velocity slices cannot be drawn: no OpenGL"},
    ],
}


def test_the_section_comes_back_the_same_from_its_record():
    result = CfdStageResult.from_record(SECTION)
    assert result.to_record() == SECTION
    assert [c.status for c in result.cases] == [CaseEntryStatus.CONVERGED, CaseEntryStatus.FAILED,
                                                 CaseEntryStatus.NOT_CONVERGED]
    assert result.tail_cases[0].status.on_slurm and not result.tail_cases[0].status.finished


def test_a_section_without_tail_cases_or_executor_keeps_them_out():
    record = {"enabled": False, "preset": "ci", "mode": "uniform", "cases": [], "available": None,
              "note": "CFD switched off in the study ([cfd] run = false)"}
    result = CfdStageResult.from_record(record)
    assert result.tail_cases is None and result.executor is None
    assert result.to_record() == record
    assert result.warnings() == []


def test_every_case_that_is_not_ranked_is_a_warning_naming_it():
    warnings = CfdStageResult.from_record(SECTION).warnings()
    assert warnings == [
        "CFD case a.2 failed and is not ranked: blockMesh failed",
        "CFD case b.1 stopped at the iteration cap without meeting the C_d rule; its C_d is used, labelled as such",
        "tail case a.1 is submitted on Slurm and gives no CFD torque yet: run the study again when the batch "
        "has finished",
        "tail case a.1: the velocity slices cannot be drawn: no OpenGL",
    ]


def test_cfd_that_could_not_run_says_what_the_ranking_uses():
    record = {**SECTION, "available": False, "note": "OpenFOAM is not installed", "cases": [], "tail_cases": []}
    assert CfdStageResult.from_record(record).warnings() == [
        "OpenFOAM is not installed: the ranking uses supplied or catalogue C_d values, labelled as such"]


def test_a_running_case_on_slurm_is_not_ranked_yet():
    entry = CaseEntry.from_record({"design": "c.1", "case": "cases/c.1", "status": "running"})
    assert entry.warning(tail=False) == ("CFD case c.1 is running on Slurm and not ranked yet: run the study "
                                         "again when the batch has finished")
    assert CaseEntry.from_record({"design": "c.1", "case": "cases/c.1", "status": "converged"}).warning(False) is None
