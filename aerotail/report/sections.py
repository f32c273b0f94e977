"""From the summary record to the report's blocks, section by section."""

from __future__ import annotations

import math
import os
from collections.abc import Iterator
from pathlib import Path

from aerotail.report.blocks import (
    _NAMED_SUFFIXES,
    _PICTURE_TYPES,
    _SI_SUFFIXES,
    _UNIT_TEXT,
    SECTIONS,
    Block,
    Bullets,
    Code,
    Flag,
    Gallery,
    Heading,
    Link,
    MissingPicture,
    Para,
    Picture,
    Span,
    Spans,
    Table,
    Tone,
    _row,
    _spans,
)
from aerotail.stages.common import Outcome
from geomtools.units import to_unit
from cfd_cases.records import CaseState
from drag_inducers.ranking.torque import TorqueModel

# --------------------------------------------------------------------------- files


class _Files:
    """Resolves the record's relative paths; remembers the ones that are absent."""

    def __init__(self, root: Path):
        self.root = root
        self.missing: list[str] = []

    def _found(self, rel) -> Path | None:
        if not isinstance(rel, str) or not rel:
            return None
        path = self.root / rel
        if path.is_file():
            return path
        if rel not in self.missing:
            self.missing.append(rel)
        return None

    def _href(self, path: Path) -> str:
        return Path(os.path.relpath(path, self.root)).as_posix()

    def link(self, rel, label: str | None = None) -> Spans:
        """A link to ``rel``, or its name marked missing, or a dash if none is given."""
        if not isinstance(rel, str) or not rel:
            return ("–",)
        path = self._found(rel)
        if path is None:
            return (Code(label or rel), " ", Flag("missing", "bad"))
        return (Link(label or rel, self._href(path)),)

    def link_if_present(self, rel, label: str, fallback: str) -> Spans:
        """A link to ``rel`` when it exists, else ``fallback`` as code: for
        files the record does not name itself (a folder's ``design.json``)."""
        path = self.root / rel
        return (Link(label, self._href(path)),) if path.is_file() else (Code(fallback),)

    def picture(self, rel, caption: str) -> Picture | MissingPicture:
        if not isinstance(rel, str) or not rel:
            return MissingPicture(caption, "", "no picture in the record")
        path = self._found(rel)
        if path is None:
            return MissingPicture(caption, rel, "file missing")
        data = path.read_bytes()
        for signature, mime in _PICTURE_TYPES:
            if data.startswith(signature):
                return Picture(caption, self._href(path), mime, data)
        return MissingPicture(caption, rel, "not a PNG or GIF file")


# --------------------------------------------------------------------------- numbers


def _is_number(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _num(value, unit: str | None = None, decimals: int = 2) -> str:
    """An SI value in ``unit`` with fixed ``decimals``; ``–`` when absent."""
    if value is None:
        return "–"
    if not _is_number(value):
        return str(value)
    if not math.isfinite(value):
        return str(value)
    shown = to_unit(value, unit) if unit else float(value)
    text = f"{shown:,.{decimals}f}"
    return text[1:] if text.startswith("-") and float(text.replace(",", "")) == 0 else text


def _unit_suffix(unit: str) -> str:
    """The unit after a number as a reader writes it: ``" mN m"``, ``"°"``."""
    text = _UNIT_TEXT.get(unit, unit)
    return text if text == "°" else " " + text


def _quantity(value, unit: str, decimals: int = 2) -> str:
    """``_num`` followed by the unit."""
    if not _is_number(value) or not math.isfinite(value):
        return _num(value)
    return _num(value, unit, decimals) + _unit_suffix(unit)


def _percent(fraction) -> str:
    if not _is_number(fraction) or not math.isfinite(fraction):
        return _num(fraction)
    return f"{fraction * 100:+.1f} %"


def _count(value) -> str:
    return f"{value:,d}" if isinstance(value, int) and not isinstance(value, bool) else _num(value, decimals=0)


def _hours_minutes(seconds) -> str:
    """``h:mm`` of a duration in seconds, to the nearest minute."""
    if not _is_number(seconds) or not math.isfinite(seconds):
        return _num(seconds)
    minutes = round(seconds / 60.0)
    return f"{minutes // 60}:{minutes % 60:02d}"


def _duration(seconds) -> str:
    if not _is_number(seconds) or not math.isfinite(seconds):
        return _num(seconds)
    if seconds < 60:
        return f"{seconds:.1f} s"
    if seconds < 3600:
        minutes, rest = divmod(round(seconds), 60)
        return f"{minutes} min {rest:02d} s"
    minutes = round(seconds / 60.0)
    return f"{minutes // 60} h {minutes % 60:02d} min"


def _degrees_range(pair) -> str:
    """``a° to b° (span c°)`` of an angle pair in radians."""
    if not isinstance(pair, (list, tuple)) or len(pair) != 2 or not all(_is_number(v) for v in pair):
        return "–" if pair is None else str(pair)
    a, b = (math.degrees(v) for v in pair)
    return f"{a:.1f}° to {b:.1f}° (span {b - a:.1f}°)"


def _yes_no(value, bad_when_false: Tone = "bad") -> Span:
    if value is None:
        return "–"
    return Flag("yes", "ok") if value else Flag("no", bad_when_false)


def _scalar(value) -> str:
    """A plain value as the study file would spell it."""
    if isinstance(value, str):
        return value
    if isinstance(value, bool):
        return "true" if value else "false"
    if value is None:
        return "none"
    if isinstance(value, float):
        return format(value, ".10g")
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_scalar(v) for v in value) + "]"
    return str(value)


def _field_value(key: str, value, none: str = "none") -> str:
    """A record field shown in the unit its key's suffix names.

    ``min_rim_m = 0.002`` reads ``2 mm``; ``pressure_angle_deg = 20`` reads ``20°``.
    """
    if value is None:
        return none
    if _is_number(value) and math.isfinite(value):
        for suffix, unit in _NAMED_SUFFIXES:
            if key.endswith(suffix):
                return f"{value:.4g}" + _unit_suffix(unit)
        for suffix, unit in _SI_SUFFIXES:
            if key.endswith(suffix):
                return f"{to_unit(value, unit):.4g}" + _unit_suffix(unit)
    if isinstance(value, (list, tuple)) and key.endswith("_rad") and len(value) == 2:
        return _degrees_range(value)
    return _scalar(value)


def _flatten(value, prefix: str = "") -> Iterator[tuple[str, object]]:
    """``(dotted key, leaf)`` of nested plain data; lists of scalars stay whole."""
    if isinstance(value, dict):
        if not value:
            yield prefix, {}
        for key, item in value.items():
            yield from _flatten(item, f"{prefix}.{key}" if prefix else str(key))
    elif isinstance(value, (list, tuple)) and any(isinstance(v, (dict, list, tuple)) for v in value):
        for index, item in enumerate(value):
            yield from _flatten(item, f"{prefix}[{index}]")
    else:
        yield prefix, value


def _key_value_table(data: dict, header: tuple[str, str] = ("parameter", "value"), none: str = "none") -> Table:
    rows = []
    for key, value in _flatten(data):
        leaf = key.rsplit(".", 1)[-1].split("[", 1)[0]
        rows.append(_row(Code(key), "{}" if value == {} else _field_value(leaf, value, none)))
    return Table(header, tuple(rows))


def _section(summary: dict, key: str):
    """``summary[key]`` if it is a dict, else ``{}``: an absent section reads as empty."""
    value = summary.get(key)
    return value if isinstance(value, dict) else {}


def _items(value) -> list:
    return [v for v in value if isinstance(v, dict)] if isinstance(value, list) else []


# --------------------------------------------------------------------------- sections


def _status_flag(status) -> Span:
    tones = {Outcome.BUILT: "ok", Outcome.CURRENT: "ok", CaseState.CONVERGED: "ok", Outcome.OK: "ok",
             CaseState.NOT_CONVERGED: "warn", "skipped": "muted", Outcome.FAILED: "bad"}
    if status is None:
        return "–"
    text = str(status).replace("_", " ")
    tone = tones.get(str(status), "warn")
    return Flag("FAILED" if status == Outcome.FAILED else text, tone)


def _row_tone(status) -> Tone | None:
    return {Outcome.FAILED: "bad", CaseState.NOT_CONVERGED: "warn", "skipped": "muted"}.get(status)


def _inputs_section(summary: dict) -> list[Block]:
    study = _section(summary, "study")
    source = study.get("source")
    blocks: list[Block] = [Para(("Study: ", Code(str(study.get("name", "unnamed study"))))),
                           Para(("Source: ", Code(str(source)) if source else "not recorded"))]
    inputs = study.get("inputs")
    if isinstance(inputs, dict) and inputs:
        blocks.append(_key_value_table(inputs))
    else:
        blocks.append(Para(("The record lists no inputs for this study.",), "muted"))
    return blocks


def _frames_section(summary: dict) -> list[Block]:
    frames = _section(summary, "frame_optimisation")
    candidates = _items(frames.get("candidates"))
    if not frames or not (candidates or frames.get("limits")):
        return [Para(("No frame optimisation in this study.",), "muted")]
    blocks: list[Block] = []
    if isinstance(frames.get("limits"), dict) and frames["limits"]:
        blocks += [Heading(3, "Limits"), _key_value_table(frames["limits"], ("limit", "value"), "no limit")]
    best = frames.get("best") if isinstance(frames.get("best"), dict) else None
    rows = []
    for c in candidates:
        n = c.get("n_ribs")
        if not c.get("feasible"):
            rows.append(_row(_count(n), Flag("infeasible", "warn"), "–", "–", "–", "–", "–",
                             str(c.get("reason") or "no reason recorded"), tone="muted"))
            continue
        is_best = best is not None and best.get("n_ribs") == n
        rows.append(_row(_count(n), Flag("best", "ok") if is_best else "feasible",
                         _num(c.get("rim_m"), "mm"), _num(c.get("rib_m"), "mm"),
                         _num(c.get("area_m2"), "cm2"), _num(c.get("width_m"), "mm"),
                         _num(c.get("reach_m"), "mm"), ", ".join(map(str, c.get("active_constraints") or [])) or "none",
                         tone="ok" if is_best else None))
    blocks.append(Heading(3, "Candidates"))
    if rows:
        blocks.append(Table(("n ribs", "state", "rim b (mm)", "rib a (mm)", "area A (cm²)", "width (mm)",
                             "reach (mm)", "active constraints / reason"), tuple(rows)))
    else:
        blocks.append(Para(("No candidate frames recorded.",), "muted"))
    if best:
        text = (f"Best frame: n = {best.get('n_ribs')} ribs, area {_quantity(best.get('area_m2'), 'cm2')}, "
                f"rim {_quantity(best.get('rim_m'), 'mm')}, rib {_quantity(best.get('rib_m'), 'mm')}.")
        blocks.append(Para((text,)))
    else:
        blocks.append(Para((Flag("no feasible frame", "bad"), ": the limits admit no frame."), "bad"))
    return blocks


def _preview_path(design: dict):
    """The preview's path; ``preview: true`` (older records) means the folder's preview.png."""
    preview = design.get("preview")
    if preview is True and design.get("folder"):
        return f"{design['folder']}/preview.png"
    return preview


def _designs_section(summary: dict, files: _Files) -> list[Block]:
    designs = _items(summary.get("designs"))
    if not designs:
        return [Para(("The study has no designs.",), "muted")]
    rows = []
    for d in designs:
        folder = d.get("folder")
        record = files.link_if_present(f"{folder}/design.json", "design.json", str(folder)) if folder else ("–",)
        note: Spans = ()
        if d.get("status") == Outcome.FAILED:
            note = _spans(str(d.get("error") or "no reason recorded"), " — log: ", files.link(d.get("log")))
        film = d.get("film")
        rows.append(_row(str(d.get("name", "?")), _status_flag(d.get("status")), _count(d.get("n_ribs")),
                         _num(d.get("rim_m"), "mm"), str(film) if film else "–", str(d.get("arch") or "–"),
                         _scalar(d.get("style")) if d.get("style") is not None else "–",
                         _num(d.get("frontal_area_m2"), "cm2"), _num(d.get("frame_mass_kg"), "g", 3),
                         record, note or "–", tone=_row_tone(d.get("status"))))
    blocks: list[Block] = [Table(("design", "status", "n ribs", "rim b (mm)", "film", "arch", "style",
                                  "frontal area (cm²)", "frame mass (g)", "record", "error"), tuple(rows)),
                           Heading(3, "Design previews")]
    with_preview = [d for d in designs if d.get("preview")]
    if with_preview:
        blocks.append(Gallery(tuple(files.picture(_preview_path(d), f"design {d.get('name', '?')}")
                                    for d in with_preview)))
    without = [str(d.get("name", "?")) for d in designs if not d.get("preview")]
    if without:
        blocks.append(Para((f"No preview for: {', '.join(without)}.",), "muted"))
    return blocks


def _cd_sources(summary: dict) -> list[str]:
    rows = _items(_section(summary, "ranking").get("rows"))
    sources: list[str] = []
    for row in rows:
        source = str(row.get("cd_source") or "unknown")
        if source not in sources:
            sources.append(source)
    return sources


def _cfd_section(summary: dict, files: _Files) -> list[Block]:
    from aerotail.report.tail import tail_case_blocks  # it builds on this module's helpers

    cfd = _section(summary, "cfd")
    cases = _items(cfd.get("cases"))
    tails = _items(cfd.get("tail_cases"))
    sources = _cd_sources(summary)
    uses = (f"the ranking uses {' / '.join(sources)} C_d values instead" if sources
            else "there is no ranking to feed")
    note = str(cfd.get("note") or "")
    if not cfd:
        reason = "CFD is not part of this study"
    elif not cfd.get("enabled"):
        reason = "CFD is disabled in this study"
    elif not cfd.get("available"):
        reason = "OpenFOAM not installed"
    elif not cases and not tails:
        reason = "no CFD cases were set up"
    else:
        reason = ""
    blocks: list[Block] = []
    if reason:
        blocks.append(Para((Flag("CFD did not run", "warn"), f" — {reason}: {uses}."), "warn"))
        if note:
            blocks.append(Para((note,)))
    elif cases:
        ran = [c for c in cases if c.get("status") in (CaseState.CONVERGED, CaseState.NOT_CONVERGED)]
        preset = f", preset {cfd['preset']}" if cfd.get("preset") else ""
        text = (f"{len(ran)} of {len(cases)} cases ran{preset}. "
                f"C_d sources used by the ranking: {', '.join(sources) or 'none'}.")
        blocks.append(Para((text,)))
        if note:
            blocks.append(Para((note,)))
    else:
        preset = f" (preset {cfd['preset']})" if cfd.get("preset") else ""
        blocks.append(Para((f"No uniform-flow case in this study ([cfd] mode = {cfd.get('mode', 'tail')}); the "
                            f"ranking's C_d values are {' / '.join(sources) or 'none'}. The tail cases{preset} "
                            "are below.",)))
        if note:
            blocks.append(Para((note,)))
    if not cases:
        return blocks + (tail_case_blocks(summary, files) if cfd.get("enabled") and cfd.get("available") is not False
                         else [])
    rows = []
    for c in cases:
        status = c.get("status")
        detail: list[Span | Spans] = []
        if status in (Outcome.FAILED, "skipped", CaseState.NOT_CONVERGED) or c.get("reason"):
            detail.append(str(c.get("reason") or "no reason recorded"))
        if c.get("log"):
            detail += [" — log: " if detail else "log: ", files.link(c.get("log"))]
        case = c.get("case")
        case_cell = files.link_if_present(f"{case}/case.json", str(case), str(case)) if case else ("–",)
        rows.append(_row(str(c.get("design", "?")), case_cell, _status_flag(status), _num(c.get("cd"), decimals=3),
                         _num(c.get("cd_uncertainty"), decimals=3), str(c.get("cd_uncertainty_source") or "–"),
                         _count(c.get("iterations")), _count(c.get("cells")), _duration(c.get("wall_time_s")),
                         _spans(*detail) or ("–",), tone=_row_tone(status)))
    blocks.append(Table(("design", "case", "status", "C_d", "± C_d", "uncertainty from", "iterations", "cells",
                         "wall time", "reason / log"), tuple(rows)))
    plots = [c for c in cases if c.get("convergence_plot")]
    if plots:
        blocks += [Heading(3, "Convergence"),
                   Gallery(tuple(files.picture(c["convergence_plot"], f"convergence of {c.get('design', '?')}")
                                 for c in plots))]
    return blocks + tail_case_blocks(summary, files)


#: How a table names each torque model.
_MODEL_LABEL = {TorqueModel.POINT: "point", TorqueModel.DISTRIBUTED: "distributed", TorqueModel.AMV: "AMV"}

#: Names a "not separated from" cell spells out before "N more".
_SEPARATION_NAMES = 4


def _separation_cell(row: dict) -> str:
    """The designs a ranking row is not separated from: ``none``, names, or ``–``
    when its C_d has no uncertainty (or it is not ranked)."""
    count = row.get("not_separated_count")
    if not _is_number(count):
        return "–"
    if not count:
        return "none"
    names = [str(n) for n in (row.get("not_separated_from") or [])][:_SEPARATION_NAMES]
    more = int(count) - len(names)
    return ", ".join(names) + (f" and {more:,} more" if more > 0 else "")


def _separation_text(separation) -> str:
    """One sentence on the pairs the uncertainty leaves unseparated, or nothing."""
    if not isinstance(separation, dict) or not separation.get("designs_with_uncertainty"):
        return ""
    return (f"Within the torque uncertainty, {_count(separation.get('not_separated_pairs'))} of "
            f"{_count(separation.get('pairs'))} pairs of the {_count(separation.get('designs_with_uncertainty'))} "
            "designs with one are not separated (their intervals overlap).")

_RANK_OPTIONAL = (
    ("tau_cfd_Nm", "τ CFD (mN m)", lambda v: _num(v, "mNm")),
    ("tau_cfd_uncertainty_Nm", "± τ CFD (mN m)", lambda v: _num(v, "mNm")),
    ("measured_torque_Nm", "measured (mN m)", lambda v: _num(v, "mNm")),
    ("cd_effective", "C_dE", lambda v: _num(v, decimals=2)),
    *((f"error_{model}", f"error {label}", _percent) for model, label in _MODEL_LABEL.items()),
    ("error_cfd", "error CFD", _percent),
)


def _ranking_section(summary: dict, files: _Files) -> list[Block]:
    ranking = _section(summary, "ranking")
    rows = _items(ranking.get("rows"))
    if not rows:
        return [Para(("No ranking in this study.",), "muted")]
    point = []
    if ranking.get("omega_rad_per_s") is not None:
        point.append(f"ω = {_quantity(ranking['omega_rad_per_s'], 'rad/s', 1)}")
    if ranking.get("tail_radius_m") is not None:
        point.append(f"tail radius L = {_quantity(ranking['tail_radius_m'], 'cm', 1)}")
    if ranking.get("speed_m_per_s") is not None:
        point.append(f"tip speed {_quantity(ranking['speed_m_per_s'], 'm/s', 2)}")
    blocks: list[Block] = [Para((f"Ranked by {ranking.get('metric', 'an unrecorded metric')}"
                                 + (f" at {', '.join(point)}" if point else "") + ".",)),
                           Para(("Table as CSV: ",) + files.link(ranking.get("csv")))]
    optional = [spec for spec in _RANK_OPTIONAL if any(r.get(spec[0]) is not None for r in rows)]
    # The uncertainty columns when some C_d has one; "–" where a C_d has none.
    # Ranked by the CFD, the torque's uncertainty is among the CFD's columns
    # (optional ones) and the separation is the tail torques'.
    by_cfd = ranking.get("metric") == "tau_cfd"
    spread = any(_is_number(r.get("cd_uncertainty")) for r in rows)
    metric_text = _METRIC_TEXT.get(str(ranking.get("metric") or "").removesuffix("_Nm"), "τ")

    def order(row):
        rank = row.get("rank")
        return (0, rank) if _is_number(rank) else (1, 0)

    table_rows = []
    for r in sorted(rows, key=order):
        status = r.get("status")
        uncertain = ((_num(r.get("cd_uncertainty"), decimals=3),) if spread else ())
        if spread and not by_cfd:
            uncertain += (_num(r.get("torque_uncertainty_Nm"), "mNm"),)
        if spread or by_cfd:
            uncertain += (_separation_cell(r),)
        table_rows.append(_row(_count(r.get("rank")), str(r.get("design", "?")),
                               _status_flag(status) if status else "–", _num(r.get("frontal_area_m2"), "cm2"),
                               _num(r.get("cd"), decimals=3), str(r.get("cd_source") or "–"),
                               _num(r.get("tau_point_Nm"), "mNm"), _num(r.get("tau_distributed_Nm"), "mNm"),
                               _num(r.get("tau_amv_Nm"), "mNm"), *uncertain,
                               _num(r.get("max_balance_angle_deg"), decimals=1),
                               *(fmt(r.get(key)) for key, _, fmt in optional), tone=_row_tone(status)))
    uncertain_titles = ((("± C_d",) if spread else ())
                        + ((f"± {metric_text} (mN m)",) if spread and not by_cfd else ())
                        + (("not separated from",) if spread or by_cfd else ()))
    blocks.append(Table(("rank", "design", "status", "frontal area (cm²)", "C_d", "C_d source", "τ point (mN m)",
                         "τ distributed (mN m)", "τ AMV (mN m)", *uncertain_titles, "max balance angle (°)",
                         *(title for _, title, _ in optional)), tuple(table_rows)))
    if by_cfd:
        blocks.append(Para((_separation_text(ranking.get("separation"))
                            + " Ranked by the CFD torque of each design's tail spinning in still air (its tail "
                              "case); ± τ CFD is that case's numerical uncertainty.",), "muted"))
    elif spread:
        blocks.append(Para((_separation_text(ranking.get("separation"))
                            + " ± is the numerical uncertainty of a CFD C_d (its mesh study's grid convergence "
                              "index, or its preset's band, with the solver's window scatter in quadrature) and "
                              "of the torques, which are linear in C_d; – where a C_d has none stated "
                              "(catalogue or supplied values).",), "muted"))
    if ranking.get("plot"):
        blocks.append(Para(("The ranking chart is in the ", Link("summary", "#summary"), " above.",)))
    else:
        blocks.append(Para(("No ranking chart was drawn.",), "muted"))
    return blocks


#: Ranking metric key -> how the summary names its torque.
_METRIC_TEXT = {**{model.metric: f"τ {label}" for model, label in _MODEL_LABEL.items()},
                "tau_cfd": "τ CFD (spinning tail)"}


def _summary_section(summary: dict, files: _Files) -> list[Block]:
    """The first screen: ranking chart, the top three, failures, warnings, gears, prints."""
    blocks: list[Block] = []
    ranking = _section(summary, "ranking")
    rows = _items(ranking.get("rows"))
    ranked = sorted((r for r in rows if _is_number(r.get("rank"))), key=lambda r: r["rank"])
    metric = str(ranking.get("metric") or "")
    metric_key = metric if metric.endswith("_Nm") else f"{metric}_Nm"
    metric_text = _METRIC_TEXT.get(metric_key[:-3], metric or "the study's metric")
    designs = _items(summary.get("designs"))
    if ranked:
        blocks.append(Para((f"{len(ranked)} of {len(rows)} designs ranked by {metric_text}"
                            + (f" ({len(designs)} in the study)." if designs else "."),)))
        top = []
        for r in ranked[:3]:
            spread = r.get("cd_uncertainty")
            cd = _num(r.get("cd"), decimals=3)
            torque = _num(r.get(metric_key), "mNm")
            if _is_number(r.get("cd")) and _is_number(spread):
                cd += f" ± {_num(spread, decimals=3)}"
                if _is_number(r.get("torque_uncertainty_Nm")) and metric != "tau_cfd":
                    torque += f" ± {_num(r['torque_uncertainty_Nm'], 'mNm')}"
            if metric == "tau_cfd" and _is_number(r.get("torque_uncertainty_Nm")):
                torque += f" ± {_num(r['torque_uncertainty_Nm'], 'mNm')}"
            top.append(_row(_count(r.get("rank")), str(r.get("design", "?")), torque, cd,
                            str(r.get("cd_source") or "–")))
        blocks += [Heading(3, "Top designs"),
                   Table(("rank", "design", f"{metric_text} (mN m)", "C_d", "C_d source"), tuple(top))]
        if any("±" in row.cells[3][0] for row in top if row.cells[3]):
            blocks.append(Para(("± is the numerical uncertainty of the CFD C_d: its mesh study's grid convergence "
                                "index or its preset's band, with the scatter over the solver's stopping window "
                                "added in quadrature; the torque's follows, the models being linear in C_d. "
                                + _separation_text(ranking.get("separation")),), "muted"))
        agreement = ranking.get("agreement")
        if isinstance(agreement, dict) and agreement:
            blocks.append(Para((_agreement_line(agreement),)))
    else:
        blocks.append(Para(("No design was ranked.",), "warn"))
    if ranking.get("plot"):
        blocks.append(Gallery((files.picture(ranking["plot"], "ranking"),)))

    failed = [f"design {d.get('name', '?')}: {d.get('error') or 'no reason recorded'}"
              for d in designs if d.get("status") == Outcome.FAILED]
    failed += [f"CFD case {c.get('design', '?')}: {c.get('reason') or 'no reason recorded'}"
               for c in _items(_section(summary, "cfd").get("cases")) if c.get("status") == Outcome.FAILED]
    warnings = [str(w) for w in summary.get("warnings") or []]
    blocks.append(Heading(3, "Failures and warnings"))
    if failed:
        blocks.append(Bullets(tuple((Flag("FAILED", "bad"), " " + text) for text in failed)))
    blocks.append(Para((f"{len(warnings)} warning(s); see ", Link("Warnings", "#warnings"), ".")
                       if warnings else ("No failures and no warnings.",) if not failed
                       else ("No other warnings.",), "warn" if warnings or failed else "ok"))

    gears = _section(summary, "gears")
    blocks.append(Heading(3, "Gear pair"))
    if gears.get("enabled"):
        status = gears.get("status")
        verdict = gears.get("verdict")
        if status == Outcome.FAILED or not verdict:
            text: list[Span] = [_status_flag(status)]
        else:
            text = [Flag(str(verdict), "ok" if verdict == "meshes" else "warn")]
        if gears.get("working_range_rad"):
            text.append(f" over {_degrees_range(gears['working_range_rad'])}")
        if isinstance(gears.get("teeth"), dict) and gears["teeth"]:
            counts = [str(v) for k, v in gears["teeth"].items() if k in ("driving", "driven")]
            if counts:
                text.append(f"; teeth {' + '.join(counts)}")
        if gears.get("reasons") or gears.get("reason"):
            text.append("; " + "; ".join(str(v) for v in gears.get("reasons") or [gears.get("reason")]))
        text += [" (", Link("details", "#gears"), ")"]
        blocks.append(Para(tuple(text)))
    else:
        blocks.append(Para(("No gear pair in this study.",), "muted"))

    parts = _items(_section(summary, "prints").get("parts"))
    if parts:
        sliced = sum(1 for p in parts if p.get("sliced"))
        problems = sum(1 for p in parts if p.get("problems"))
        blocks += [Heading(3, "Prints"),
                   Para((f"{sliced} of {len(parts)} parts sliced, {problems} with problems (",
                         Link("slicer figures", "#prints"), ")."), "ok" if not problems else "warn")]
    return blocks


def _agreement_line(agreement: dict) -> str:
    """Spearman's rho against the measurement with the pairs the uncertainty cannot separate."""
    rho = agreement.get("spearman")
    text = "Spearman rank correlation ρ = " + (_num(rho, decimals=3) if rho is not None else "not computed")
    if _is_number(agreement.get("designs")):
        text += f" over {_count(agreement['designs'])} measured designs ({_count(agreement.get('pairs'))} pairs"
        if _is_number(agreement.get("discordant")):
            text += f", {_count(agreement['discordant'])} ordered differently"
        text += ")"
    pairs = agreement.get("not_separated_pairs")
    if _is_number(pairs):
        text += (f"; the CFD cannot separate {_count(pairs)} of the {_count(agreement.get('pairs_with_uncertainty'))} "
                 "pairs with a C_d uncertainty (their torque intervals overlap)")
        discordant = agreement.get("discordant_not_separated_pairs")
        if _is_number(discordant) and _is_number(agreement.get("discordant")) and agreement["discordant"]:
            text += f", {_count(discordant)} of the {_count(agreement['discordant'])} discordant ones among them"
    elif "not_separated_pairs" in agreement:
        text += "; no C_d has a stated uncertainty, so no pair is marked separated or not"
    return text + "."


def _comparison_section(summary: dict) -> list[Block]:
    from aerotail.report.tail import rig_blocks  # it builds on this module's helpers

    agreement = _section(summary, "ranking").get("agreement")
    if not isinstance(agreement, dict) or not agreement:
        return [Para(("No published ranking to compare against.",), "muted")] + rig_blocks(summary)
    blocks: list[Block] = []
    if agreement.get("text"):
        blocks.append(Para((str(agreement["text"]),)))
    blocks.append(Para((_agreement_line(agreement),)))
    agrees = [str(v) for v in agreement.get("agrees") or []]
    disagrees = [str(v) for v in agreement.get("disagrees") or []]
    blocks.append(Bullets(((Flag("agrees", "ok"), ": " + (", ".join(agrees) or "none")),
                           (Flag("disagrees", "warn" if disagrees else "ok"), ": " + (", ".join(disagrees) or "none")))))
    return blocks + rig_blocks(summary)


_GEAR_PICTURES = (("pair", "gear pair"), ("ratio", "gear ratio"), ("torque", "output torque"),
                  ("animation", "animation"))


def _gears_section(summary: dict, files: _Files) -> list[Block]:
    gears = _section(summary, "gears")
    if not gears:
        return [Para(("No gear pair in this study.",), "muted")]
    if not gears.get("enabled"):
        return [Para(("Gear design is disabled in this study.",), "muted")]
    status = gears.get("status")
    rows = [_row("status", _status_flag(status)),
            _row("verdict", str(gears.get("verdict") or "–")),
            _row("working range", _degrees_range(gears.get("working_range_rad"))),
            _row("pitch-curve working range", _degrees_range(gears.get("pitch_working_range_rad"))),
            _row("module", _quantity(gears.get("module_m"), "mm", 3)),
            _row("folder", Code(str(gears.get("folder"))) if gears.get("folder") else "–")]
    blocks: list[Block] = [Table(("check", "value"), tuple(rows))]
    if isinstance(gears.get("teeth"), dict) and gears["teeth"]:
        blocks += [Heading(3, "Teeth"), _key_value_table(gears["teeth"])]
    for key, title, tone in (("warnings", "Warnings", "warn"), ("reasons", "Reasons", "bad")):
        items = [str(v) for v in gears.get(key) or []]
        if items:
            blocks += [Heading(3, title), Bullets(tuple((Flag(key[:-1], tone), ": " + text) for text in items))]
    blocks += _gear_strength_blocks(gears, files) + _gear_stroke_blocks(gears, files)
    blocks += _gear_choice_blocks(gears, files)
    pictures = gears.get("pictures") if isinstance(gears.get("pictures"), dict) else {}
    blocks += [Heading(3, "Pictures"),
               Gallery(tuple(files.picture(pictures.get(key), caption) for key, caption in _GEAR_PICTURES))]
    return blocks


def _gear_strength_blocks(gears: dict, files: _Files) -> list[Block]:
    """The teeth's root stress under the leg's spring (``gears strength``)."""
    strength = gears.get("strength")
    if not isinstance(strength, dict):
        return []
    if strength.get("status") != "rated":
        return [Heading(3, "Tooth strength"),
                Para((f"Not rated: {strength.get('reason') or 'no reason recorded'}.",), "warn")]
    weakest = strength.get("weakest_tooth") if isinstance(strength.get("weakest_tooth"), dict) else {}
    factor = strength.get("min_safety_factor")
    torque = strength.get("torque") if isinstance(strength.get("torque"), dict) else {}
    tone = "ok" if _is_number(factor) and factor >= 2.0 else ("warn" if _is_number(factor) and factor >= 1.0 else "bad")
    rows = [_row("minimum safety factor", _num(factor), tone=tone),
            _row("weakest tooth", f"{weakest.get('gear', '?')} gear, tooth {weakest.get('index', '?')}"),
            _row("at driving angle", _quantity(strength.get("weakest_theta_rad"), "deg", 1)),
            _row("largest root stress", _quantity(strength.get("max_stress_Pa"), "MPa", 1)),
            _row("allowable stress", _quantity(strength.get("allowable_stress_Pa"), "MPa", 1)),
            _row("material, layers", f"{strength.get('material', '–')}, printed {strength.get('layers', '–')}"),
            _row("face width", _quantity(strength.get("face_width_m"), "mm", 1)),
            _row("load", "the jump's spring unwinding over the turn, full torque "
                         f"{_num(torque.get('full_torque_N_m'), decimals=3)} N m"
                 if torque.get("kind") == "spring" else f"{_num(torque.get('torque_N_m'), decimals=3)} N m")]
    return [Heading(3, "Tooth strength"),
            Para(("Lewis' form factor measured on every cut tooth, the whole load on one tooth of each "
                  "gear at its tip, Dolan-Broghamer root stress concentration (",
                  *files.link(strength.get("file")), ")."),),
            Table(("quantity", "value"), tuple(rows)),
            Gallery((files.picture(strength.get("picture"), "root stress along the turn"),))]


def _gear_stroke_blocks(gears: dict, files: _Files) -> list[Block]:
    """The jump with the pair's designed and as-cut transmission (``gears simulate --pair``)."""
    stroke = gears.get("stroke")
    if not isinstance(stroke, dict):
        return []
    if stroke.get("status") != "simulated":
        return [Heading(3, "The stroke"),
                Para((f"Not simulated: {stroke.get('reason') or 'no reason recorded'}.",), "warn")]
    rows = []
    for key, label in (("ideal", "designed ratio, whole turn"), ("ideal_over_working_range",
                       "designed ratio, working range"), ("as_cut", "as cut (mesh check)")):
        run = stroke.get(key) if isinstance(stroke.get(key), dict) else {}
        rows.append(_row(label, _quantity(run.get("takeoff_speed_m_per_s"), "m/s", 3),
                         _quantity(run.get("jump_height_m"), "m", 3),
                         _quantity(run.get("liftoff_time_s"), "s", 4), str(run.get("liftoff", "–"))))
    diff = stroke.get("difference") if isinstance(stroke.get("difference"), dict) else {}
    parts = {k: diff.get(k) if isinstance(diff.get(k), dict) else {} for k in ("from_working_range", "from_as_cut_ratio")}
    return [Heading(3, "The stroke"),
            Table(("transmission", "take-off speed", "jump height", "lift-off", "the leg leaves"), tuple(rows)),
            Para((f"As cut against designed: jump height {_percent(diff.get('jump_height_rel'))} "
                  f"({_percent(parts['from_working_range'].get('jump_height_rel'))} from the working range, "
                  f"{_percent(parts['from_as_cut_ratio'].get('jump_height_rel'))} from the cut ratio); "
                  f"ideal actuator, moving mass {_quantity(stroke.get('actuator_mass_kg'), 'g', 0)} (",
                  *files.link(stroke.get("file")), ")."),)]


def _gear_choice_blocks(gears: dict, files: _Files) -> list[Block]:
    """The design search of ``[gears] choose``."""
    choice = gears.get("choice")
    if not isinstance(choice, dict):
        return []
    return [Heading(3, "Design search"),
            Para((f"{_count(choice.get('meshing'))} of {_count(choice.get('candidates'))} candidates mesh. "
                  f"{choice.get('why') or ''} (", *files.link(choice.get("table")), ")."),)]


def _prints_section(summary: dict, files: _Files) -> list[Block]:
    prints = _section(summary, "prints")
    parts = _items(prints.get("parts"))
    if not parts:
        return [Para(("No print-ready parts in this study.",), "muted")]
    blocks: list[Block] = [Para(("Manifest: ",) + files.link(prints.get("manifest")))]
    if isinstance(prints.get("printer"), dict) and prints["printer"]:
        blocks += [Heading(3, "Printer"), _key_value_table(prints["printer"], ("setting", "value"))]
    rows = []
    totals: dict[str, float | None] = {"mass_kg": None, "print_time_s": None, "filament_g": None}
    for p in parts:
        for key, total in totals.items():
            if _is_number(p.get(key)):
                totals[key] = (total or 0.0) + p[key]
        bbox = p.get("bbox_mm")
        bbox_text = (" × ".join(f"{v:.1f}" for v in bbox)
                     if isinstance(bbox, (list, tuple)) and all(_is_number(v) for v in bbox) else _num(bbox))
        problems = [str(v) for v in p.get("problems") or []]
        tone = "bad" if p.get("watertight") is False else ("warn" if problems or p.get("sliced") is False else None)
        rows.append(_row(str(p.get("part", "?")), files.link(p.get("file")), str(p.get("material") or "–"),
                         _num(p.get("volume_m3"), "cm3"), _num(p.get("mass_kg"), "g"), bbox_text,
                         _yes_no(p.get("watertight")), _yes_no(p.get("sliced"), "warn"),
                         _hours_minutes(p.get("print_time_s")), _num(p.get("filament_g"), decimals=1),
                         _spans(Flag("problems", "warn"), ": " + "; ".join(problems)) if problems else "none",
                         tone=tone))
    rows.append(_row("total", "", "", "", _num(totals["mass_kg"], "g"), "", "", "",
                     _hours_minutes(totals["print_time_s"]), _num(totals["filament_g"], decimals=1), ""))
    blocks += [Heading(3, "Parts"),
               Table(("part", "file", "material", "volume (cm³)", "mass (g)", "bounding box (mm)", "watertight",
                      "sliced", "print time (h:mm)", "filament (g)", "problems"), tuple(rows))]
    renders = prints.get("renders") if isinstance(prints.get("renders"), dict) else {}
    if renders:
        blocks += [Heading(3, "Renders"),
                   Gallery(tuple(files.picture(rel, f"part {part}") for part, rel in renders.items()))]
    return blocks


def _warnings_section(summary: dict, files: _Files) -> list[Block]:
    items: list[Spans] = [(Flag("warning", "warn"), ": " + str(w)) for w in summary.get("warnings") or []]
    for d in _items(summary.get("designs")):
        if d.get("status") == Outcome.FAILED:
            items.append(_spans(Flag("FAILED", "bad"), f" design {d.get('name', '?')}: "
                                f"{d.get('error') or 'no reason recorded'} — log: ", files.link(d.get("log"))))
    for c in _items(_section(summary, "cfd").get("cases")):
        if c.get("status") in (CaseState.FAILED, CaseState.NOT_CONVERGED):
            flag = Flag("FAILED", "bad") if c["status"] == CaseState.FAILED else Flag("not converged", "warn")
            items.append(_spans(flag, f" CFD case of {c.get('design', '?')}: "
                                f"{c.get('reason') or 'no reason recorded'} — log: ", files.link(c.get("log"))))
    for r in _items(_section(summary, "ranking").get("rows")):
        if r.get("status") == Outcome.FAILED:
            items.append((Flag("FAILED", "bad"), f" ranking of {r.get('design', '?')}"))
    gears = _section(summary, "gears")
    if gears.get("enabled") and gears.get("status") == Outcome.FAILED:
        reasons = "; ".join(str(v) for v in gears.get("reasons") or []) or "no reason recorded"
        items.append((Flag("FAILED", "bad"), f" gear pair: {reasons}"))
    for p in _items(_section(summary, "prints").get("parts")):
        if p.get("problems"):
            items.append((Flag("print", "warn"), f" {p.get('part', '?')}: " + "; ".join(map(str, p["problems"]))))
    # Last: every file looked up while building the other sections is known now.
    for rel in files.missing:
        items.append((Flag("missing", "bad"), " file named in the record is absent: ", Code(rel)))
    return [Bullets(tuple(items))] if items else [Para(("No warnings.",), "ok")]


def _timing_section(summary: dict) -> list[Block]:
    timing = summary.get("timing")
    stages = [(str(k), v) for k, v in timing.items()] if isinstance(timing, dict) else []
    if not stages:
        return [Para(("No timings recorded.",), "muted")]
    total = sum(v for _, v in stages if _is_number(v))
    rows = [_row(stage, _duration(seconds)) for stage, seconds in stages] + [_row("total", _duration(total))]
    return [Table(("stage", "time"), tuple(rows))]


def report_blocks(summary: dict, out_dir) -> list[Block]:
    """The report as blocks, every section in :data:`SECTIONS` order.

    Parameters
    ----------
    summary : dict
        The study's summary record.
    out_dir : path-like
        The study folder; the record's paths are relative to it.  Pictures are
        read from it here.
    """
    files = _Files(Path(out_dir))
    builders = {
        "summary": lambda: _summary_section(summary, files),
        "inputs": lambda: _inputs_section(summary),
        "frames": lambda: _frames_section(summary),
        "designs": lambda: _designs_section(summary, files),
        "cfd": lambda: _cfd_section(summary, files),
        "ranking": lambda: _ranking_section(summary, files),
        "comparison": lambda: _comparison_section(summary),
        "gears": lambda: _gears_section(summary, files),
        "prints": lambda: _prints_section(summary, files),
        "warnings": lambda: _warnings_section(summary, files),
        "timing": lambda: _timing_section(summary),
    }
    blocks: list[Block] = [Heading(1, f"aerotail study report: {_study_name(summary)}")]
    for anchor, title in SECTIONS:
        blocks.append(Heading(2, title, anchor))
        blocks.extend(builders[anchor]())
    return blocks


def _study_name(summary: dict) -> str:
    return str(_section(summary, "study").get("name") or "unnamed study")


