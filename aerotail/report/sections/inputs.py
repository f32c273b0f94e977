"""The study inputs section: the study's name, its source file and its inputs."""

from __future__ import annotations

from aerotail.report.blocks import Block, Code, Para
from aerotail.report.formatting import key_value_table, section

__all__ = ["inputs_section"]


def inputs_section(summary: dict) -> list[Block]:
    """The inputs as the record lists them, each value in its key's unit."""
    study = section(summary, "study")
    source = study.get("source")
    blocks: list[Block] = [Para(("Study: ", Code(str(study.get("name", "unnamed study"))))),
                           Para(("Source: ", Code(str(source)) if source else "not recorded"))]
    inputs = study.get("inputs")
    if isinstance(inputs, dict) and inputs:
        blocks.append(key_value_table(inputs))
    else:
        blocks.append(Para(("The record lists no inputs for this study.",), "muted"))
    return blocks
