"""The frame optimisation section: the limits, every candidate frame with its
active constraints or why it is infeasible, and the best frame."""

from __future__ import annotations

from aerotail.report.blocks import Block, Flag, Heading, Para, Table, row
from aerotail.report.formatting import count, items, num, quantity, section
from aerotail.report.wording import field_label, worded_table

__all__ = ["frames_section"]


def frames_section(summary: dict) -> list[Block]:
    """The frame optimisation's limits and candidates, or that the study has none."""
    frames = section(summary, "frame_optimisation")
    candidates = items(frames.get("candidates"))
    if not frames or not (candidates or frames.get("limits")):
        return [Para(("No frame optimisation in this study.",), "muted")]
    blocks: list[Block] = []
    if isinstance(frames.get("limits"), dict) and frames["limits"]:
        blocks += [Heading(3, "Limits"), worded_table(frames["limits"], ("limit", "value"), "no limit")]
    best = frames.get("best") if isinstance(frames.get("best"), dict) else None
    rows = []
    for c in candidates:
        n = c.get("n_ribs")
        if not c.get("feasible"):
            rows.append(row(count(n), Flag("infeasible", "warn"), "–", "–", "–", "–", "–",
                            str(c.get("reason") or "no reason recorded"), tone="muted"))
            continue
        is_best = best is not None and best.get("n_ribs") == n
        rows.append(row(count(n), Flag("best", "ok") if is_best else "feasible",
                        num(c.get("rim_m"), "mm"), num(c.get("rib_m"), "mm"),
                        num(c.get("area_m2"), "cm2"), num(c.get("width_m"), "mm"),
                        num(c.get("reach_m"), "mm"), ", ".join(field_label(str(v)) for v in c.get("active_constraints") or []) or "none",
                        tone="ok" if is_best else None))
    blocks.append(Heading(3, "Candidates"))
    if rows:
        infeasible = "an infeasible frame has no dimensions; the last column says why"
        blocks.append(Table(("n ribs", "state", "rim b (mm)", "rib a (mm)", "area A (cm²)", "width (mm)",
                             "reach (mm)", "active constraints / reason"), tuple(rows),
                            dashes=tuple((t, infeasible) for t in ("rim b (mm)", "rib a (mm)", "area A (cm²)",
                                                                   "width (mm)", "reach (mm)"))))
    else:
        blocks.append(Para(("No candidate frames recorded.",), "muted"))
    if best:
        text = (f"Best frame: n = {best.get('n_ribs')} ribs, area {quantity(best.get('area_m2'), 'cm2')}, "
                f"rim {quantity(best.get('rim_m'), 'mm')}, rib {quantity(best.get('rib_m'), 'mm')}.")
        blocks.append(Para((text,)))
    else:
        blocks.append(Para((Flag("no feasible frame", "bad"), ": the limits admit no frame."), "bad"))
    return blocks
