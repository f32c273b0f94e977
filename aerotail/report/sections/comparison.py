"""The comparison section: the study's ranking against the published one
(Spearman's rho, the designs that agree and disagree), then the spinning
tail's CFD torque against the measured torque."""

from __future__ import annotations

from aerotail.report.blocks import Block, Bullets, Flag, Para
from aerotail.report.formatting import count, is_number, num, plural, section
from aerotail.report.sections.tail import rig_blocks

__all__ = ["agreement_line", "comparison_section"]


def _pairs(agreement: dict) -> str:
    """``b.2 above a.1, ...``: each discordant pair, the design the models put higher first."""
    pairs = [p for p in agreement.get("discordant_pairs") or [] if isinstance(p, (list, tuple)) and len(p) == 2]
    return ", ".join(f"{model_first} above {measured_first}" for measured_first, model_first in pairs)


def agreement_line(agreement: dict) -> str:
    """Spearman's rho against the measurement with the pairs ordered differently
    and those of them the uncertainty cannot separate: the report's one
    sentence on the rank correlation."""
    rho = agreement.get("spearman")
    text = "Spearman rank correlation ρ = " + (num(rho, decimals=3) if rho is not None else "not computed")
    if is_number(agreement.get("designs")):
        pairs = agreement.get("pairs")
        text += (f" over {count(agreement['designs'])} measured designs ("
                 + (plural(pairs, "pair") if isinstance(pairs, int) else f"{count(pairs)} pairs"))
        if is_number(agreement.get("discordant")):
            text += f", {count(agreement['discordant'])} ordered differently"
            listed = _pairs(agreement)
            if listed and agreement["discordant"]:
                text += f": the models put {listed}"
        text += ")"
    # Which of the pairs ordered differently the uncertainty cannot separate
    # (the summary says how many pairs in all cannot be told apart).
    discordant = agreement.get("discordant_not_separated_pairs")
    if is_number(agreement.get("not_separated_pairs")):
        if is_number(discordant) and is_number(agreement.get("discordant")) and agreement["discordant"]:
            text += (f"; {count(discordant)} of the {count(agreement['discordant'])} pairs ordered differently "
                     "are within the uncertainty (their torque intervals overlap)")
    elif "not_separated_pairs" in agreement:
        text += "; no C_d has a stated uncertainty, so no pair is marked separated or not"
    return text + "."


def comparison_section(summary: dict) -> list[Block]:
    """The agreement with the published ranking, then the rig table of the spinning tail."""
    agreement = section(summary, "ranking").get("agreement")
    if not isinstance(agreement, dict) or not agreement:
        return [Para(("No published ranking to compare against.",), "muted")] + rig_blocks(summary)
    blocks: list[Block] = [Para((agreement_line(agreement),))]
    agrees = [str(v) for v in agreement.get("agrees") or []]
    disagrees = [str(v) for v in agreement.get("disagrees") or []]
    blocks.append(Bullets(((Flag("same place", "ok"), " in both rankings: " + (", ".join(agrees) or "none")),
                           (Flag("moved", "warn" if disagrees else "ok"),
                            " (the models place them elsewhere than the rig): " + (", ".join(disagrees) or "none")))))
    return blocks + rig_blocks(summary)
