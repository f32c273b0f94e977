"""The timing section: each stage's wall time, when it started and how busy
the cores were, and the study's own wall time (stages run alongside overlap,
so it is less than their sum)."""

from __future__ import annotations

from aerotail.report.blocks import DASH, Block, Para, Table, row
from aerotail.report.formatting import duration, is_number

__all__ = ["timing_section"]


def _share(value) -> str:
    return f"{100 * value:.0f} %" if is_number(value) else DASH


def timing_section(summary: dict) -> list[Block]:
    """A row per stage and the total, or that no timings were recorded."""
    timing = summary.get("timing")
    stages = [(str(k), v) for k, v in timing.items()] if isinstance(timing, dict) else []
    if not stages:
        return [Para(("No timings recorded.",), "muted")]
    cores = summary.get("cores") if isinstance(summary.get("cores"), dict) else None
    used = cores.get("stages") if cores and isinstance(cores.get("stages"), dict) else None
    if not used:
        total = sum(v for _, v in stages if is_number(v))
        rows = [row(stage, duration(seconds)) for stage, seconds in stages] + [row("total", duration(total))]
        return [Table(("stage", "time"), tuple(rows), dashes=(("time", "no wall time recorded for this stage"),))]
    rows = []
    for stage, seconds in stages:
        use = used.get(stage) if isinstance(used.get(stage), dict) else {}
        start = use.get("started_s")
        rows.append(row(stage + (" (alongside)" if use.get("alongside") else ""),
                        duration(start) if is_number(start) else DASH, duration(seconds),
                        _share(use.get("utilisation"))))
    rows.append(row("study", "0.0 s", duration(cores.get("wall_s")) if is_number(cores.get("wall_s")) else DASH,
                    _share(cores.get("utilisation"))))
    note = (f"Stages marked alongside ran beside the others, so the study's wall time is less than the "
            f"stages' sum. Cores busy: CPU time of the study and every program it waited for over wall "
            f"time x {cores.get('cores', '?')} cores, while the stage ran.")
    return [Table(("stage", "started", "time", "cores busy"), tuple(rows),
                  dashes=(("started", "no start time recorded for this stage"),
                          ("time", "no wall time recorded for this stage"),
                          ("cores busy", "no CPU time recorded for this stage"))), Para((note,), "muted")]
