"""The study inputs section: the study's name, its source file and its
inputs, each under the table of the study file that sets it, worded, in the
unit a reader expects."""

from __future__ import annotations

from aerotail.report.blocks import Block, Code, Para, Table
from aerotail.report.formatting import section
from aerotail.report.wording import input_rows

__all__ = ["inputs_section"]


def inputs_section(summary: dict) -> list[Block]:
    """The inputs as the record lists them, each value in a reader's unit."""
    study = section(summary, "study")
    source = study.get("source")
    blocks: list[Block] = [Para(("Study: ", Code(str(study.get("name", "unnamed study"))))),
                           Para(("Source: ", Code(str(source)) if source else "not recorded"))]
    inputs = study.get("inputs")
    if isinstance(inputs, dict) and inputs:
        blocks.append(Table(("in the study file", "setting", "value"), input_rows(inputs, skip=("name", "source")),
                            notes=(("\"not set\": the study leaves the setting at its default or off; the study "
                                    "file's table named in the first column sets it.",),)))
    else:
        blocks.append(Para(("The record lists no inputs for this study.",), "muted"))
    return blocks
