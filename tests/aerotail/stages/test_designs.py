"""The design stage's rows: their record and back, and the warnings of failed ones."""

from aerotail.stages.designs import DesignRow, DesignsResult, DesignStatus


def test_a_built_row_and_a_failed_row_come_back_the_same():
    built = {"name": "a.1", "folder": "designs/a.1", "status": "built", "preview": "designs/a.1/preview.png",
             "n_ribs": 3, "rim_m": 0.02, "film": "dome"}
    failed = {"name": "x", "folder": "designs/x", "status": "failed", "preview": None,
              "error": "no feasible optimal frame", "log": "designs/x/error.txt"}
    result = DesignsResult.from_record([built, failed])
    assert result.to_record() == [built, failed]
    assert [row.name for row in result.built] == ["a.1"]
    assert result.rows[0].status == DesignStatus.BUILT and result.rows[0].figures["film"] == "dome"


def test_a_failed_design_is_a_warning_with_its_reason():
    rows = DesignsResult((DesignRow("ok", DesignStatus.CURRENT), DesignRow("x", DesignStatus.FAILED, error="why")))
    assert rows.warnings() == ["design x failed and is not ranked: why"]
    assert rows.rows[1].to_record()["log"] == "designs/x/error.txt"
