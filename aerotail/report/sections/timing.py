"""The timing section: the wall time of each stage of the study and their total."""

from __future__ import annotations

from aerotail.report.blocks import Block, Para, Table, row
from aerotail.report.formatting import duration, is_number

__all__ = ["timing_section"]


def timing_section(summary: dict) -> list[Block]:
    """A row per stage and the total, or that no timings were recorded."""
    timing = summary.get("timing")
    stages = [(str(k), v) for k, v in timing.items()] if isinstance(timing, dict) else []
    if not stages:
        return [Para(("No timings recorded.",), "muted")]
    total = sum(v for _, v in stages if is_number(v))
    rows = [row(stage, duration(seconds)) for stage, seconds in stages] + [row("total", duration(total))]
    return [Table(("stage", "time"), tuple(rows))]
