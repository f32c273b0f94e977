"""The gear pair section: the pair's checks and teeth, its warnings and
reasons, the tooth strength, the stroke, the design search and the pictures."""

from __future__ import annotations

from aerotail.report.blocks import Block, Bullets, Code, Flag, Gallery, Heading, Para, Table, row
from aerotail.report.formatting import (StudyFiles, count, degrees_range, is_number, num,
                                        percent, quantity, section, status_flag)
from aerotail.report.wording import worded_table
from aerotail.stages.gears import StrengthStatus, StrokeStatus

__all__ = ["gears_section"]

#: The kind of a strength record's load that is the leg's spring.
_SPRING_LOAD = "spring"

#: The gear pictures the section shows, by their key in the record, and their captions.
_GEAR_PICTURES = (("pair", "gear pair"), ("ratio", "gear ratio"), ("torque", "output torque"),
                  ("animation", "animation"))


def gears_section(summary: dict, files: StudyFiles) -> list[Block]:
    """The gear pair of the study, or why it has none."""
    gears = section(summary, "gears")
    if not gears:
        return [Para(("No gear pair in this study.",), "muted")]
    if not gears.get("enabled"):
        return [Para(("Gear design is disabled in this study.",), "muted")]
    status = gears.get("status")
    rows = [row("status", status_flag(status)),
            row("verdict", str(gears.get("verdict") or "–")),
            row("working range", degrees_range(gears.get("working_range_rad"))),
            row("pitch-curve working range", degrees_range(gears.get("pitch_working_range_rad"))),
            row("module", quantity(gears.get("module_m"), "mm", 3)),
            row("folder", Code(str(gears.get("folder"))) if gears.get("folder") else "–")]
    blocks: list[Block] = [Table(("check", "value"), tuple(rows),
                                 dashes=(("value", "the gear stage recorded no value for this check"),))]
    if isinstance(gears.get("teeth"), dict) and gears["teeth"]:
        blocks += [Heading(3, "Teeth"), worded_table(gears["teeth"], ("quantity", "value"))]
    for key, title, tone in (("warnings", "Warnings", "warn"), ("reasons", "Reasons", "bad")):
        texts = [str(v) for v in gears.get(key) or []]
        if texts:
            blocks += [Heading(3, title), Bullets(tuple((Flag(key[:-1], tone), ": " + text) for text in texts))]
    blocks += _gear_strength_blocks(gears, files) + _gear_stroke_blocks(gears, files)
    blocks += _gear_choice_blocks(gears, files)
    pictures = gears.get("pictures") if isinstance(gears.get("pictures"), dict) else {}
    blocks += [Heading(3, "Pictures"),
               Gallery(tuple(files.picture(pictures.get(key), caption) for key, caption in _GEAR_PICTURES))]
    return blocks


def _gear_check(gears: dict, key: str, done: str, title: str, not_done: str) -> tuple[dict | None, list[Block]]:
    """``gears[key]``, the record of one check of the pair, when its status is
    ``done``; else ``None`` with the blocks that say why it did not run (none
    when the record is absent)."""
    record = gears.get(key)
    if not isinstance(record, dict):
        return None, []
    if record.get("status") != done:
        return None, [Heading(3, title), Para((f"{not_done}: {record.get('reason') or 'no reason recorded'}.",),
                                              "warn")]
    return record, []


def _gear_strength_blocks(gears: dict, files: StudyFiles) -> list[Block]:
    """The teeth's root stress under the leg's spring (``gears strength``)."""
    strength, why_not = _gear_check(gears, "strength", StrengthStatus.RATED, "Tooth strength", "Not rated")
    if strength is None:
        return why_not
    weakest = strength.get("weakest_tooth") if isinstance(strength.get("weakest_tooth"), dict) else {}
    factor = strength.get("min_safety_factor")
    torque = strength.get("torque") if isinstance(strength.get("torque"), dict) else {}
    tone = "ok" if is_number(factor) and factor >= 2.0 else ("warn" if is_number(factor) and factor >= 1.0 else "bad")
    rows = [row("minimum safety factor", num(factor), tone=tone),
            row("weakest tooth", f"{weakest.get('gear', '?')} gear, tooth {weakest.get('index', '?')}"),
            row("at driving angle", quantity(strength.get("weakest_theta_rad"), "deg", 1)),
            row("largest root stress", quantity(strength.get("max_stress_Pa"), "MPa", 1)),
            row("allowable stress", quantity(strength.get("allowable_stress_Pa"), "MPa", 1)),
            row("material, layers", f"{strength.get('material', '–')}, printed {strength.get('layers', '–')}"),
            row("face width", quantity(strength.get("face_width_m"), "mm", 1)),
            row("load", "the jump's spring unwinding over the turn, full torque "
                         f"{num(torque.get('full_torque_N_m'), decimals=3)} N m"
                if torque.get("kind") == _SPRING_LOAD else f"{num(torque.get('torque_N_m'), decimals=3)} N m")]
    return [Heading(3, "Tooth strength"),
            Para(("Lewis' form factor measured on every cut tooth, the whole load on one tooth of each "
                  "gear at its tip, Dolan-Broghamer root stress concentration (",
                  *files.link(strength.get("file")), ")."),),
            Table(("quantity", "value"), tuple(rows), dashes=(("value", "not in the strength record"),)),
            Gallery((files.picture(strength.get("picture"), "root stress along the turn"),))]


def _gear_stroke_blocks(gears: dict, files: StudyFiles) -> list[Block]:
    """The jump with the pair's designed and as-cut transmission (``gears simulate --pair``)."""
    stroke, why_not = _gear_check(gears, "stroke", StrokeStatus.SIMULATED, "The stroke", "Not simulated")
    if stroke is None:
        return why_not
    rows = []
    for key, label in (("ideal", "designed ratio, whole turn"), ("ideal_over_working_range",
                       "designed ratio, working range"), ("as_cut", "as cut (mesh check)")):
        run = stroke.get(key) if isinstance(stroke.get(key), dict) else {}
        rows.append(row(label, quantity(run.get("takeoff_speed_m_per_s"), "m/s", 3),
                        quantity(run.get("jump_height_m"), "m", 3),
                        quantity(run.get("liftoff_time_s"), "s", 4), str(run.get("liftoff", "–"))))
    diff = stroke.get("difference") if isinstance(stroke.get("difference"), dict) else {}
    parts = {k: diff.get(k) if isinstance(diff.get(k), dict) else {}
             for k in ("from_working_range", "from_as_cut_ratio")}
    return [Heading(3, "The stroke"),
            Table(("transmission", "take-off speed", "jump height", "lift-off", "the leg leaves"), tuple(rows),
                  dashes=tuple((t, "this run of the stroke was not simulated") for t in
                               ("take-off speed", "jump height", "lift-off", "the leg leaves"))),
            Para((f"As cut against designed: jump height {percent(diff.get('jump_height_rel'))} "
                  f"({percent(parts['from_working_range'].get('jump_height_rel'))} from the working range, "
                  f"{percent(parts['from_as_cut_ratio'].get('jump_height_rel'))} from the cut ratio); "
                  f"ideal actuator, moving mass {quantity(stroke.get('actuator_mass_kg'), 'g', 0)} (",
                  *files.link(stroke.get("file")), ")."),)]


def _gear_choice_blocks(gears: dict, files: StudyFiles) -> list[Block]:
    """The search of ``[gears] choose``: its best pair beside the published one."""
    choice = gears.get("choice")
    if not isinstance(choice, dict):
        return []
    why = f" {choice['why']}." if choice.get("why") else ""
    blocks: list[Block] = [Heading(3, "Gear search: transmission and teeth together"),
                           Para((f"{count(choice.get('feasible'))} of {count(choice.get('trials'))} trials are "
                                 f"feasible pairs (they mesh, and their teeth are at least "
                                 f"{choice.get('min_safety')} times as strong as the spring needs).{why} Every "
                                 f"trial: ", *files.link(choice.get("table")), "."))]
    pairs = [(name, choice.get(key)) for name, key in (("chosen by the search", "chosen"),
                                                       ("the study's settings", "published"))]
    rows = []
    for name, pair in pairs:
        if not isinstance(pair, dict):
            continue
        teeth = pair.get("teeth") if isinstance(pair.get("teeth"), dict) else {}
        span = degrees_range(pair.get("working_range_rad"))
        rows.append(row(name, f"{teeth.get('driving', '–')} + {teeth.get('driven', '–')}",
                        quantity(pair.get("centre_distance_m"), "mm", 1),
                        quantity(pair.get("turn_rad"), "deg", 1), span,
                        quantity(pair.get("jump_designed_m"), "m", 3), quantity(pair.get("jump_as_cut_m"), "m", 3),
                        num(pair.get("min_safety_factor"), decimals=2)))
    if rows:
        blocks.append(Table(("pair", "teeth", "centre distance", "turn", "working range", "jump designed",
                             "jump as cut", "min safety"), tuple(rows),
                            dashes=tuple((t, "not recorded for this pair") for t in
                                         ("teeth", "centre distance", "turn", "working range", "jump designed",
                                          "jump as cut", "min safety"))))
    if choice.get("picture"):
        blocks.append(Gallery((files.picture(choice["picture"], "ratio of both pairs"),)))
    return blocks
