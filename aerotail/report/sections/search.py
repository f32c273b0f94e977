"""The design-search section: the best design beside a.2, whether its gain holds, the trials and pictures."""

from __future__ import annotations

from aerotail.report.blocks import Block, Flag, Gallery, Heading, Para, Table, row
from aerotail.report.formatting import StudyFiles, num, percent, section

__all__ = ["search_section"]

_PICTURES = (("best", "the best design beside a.2"), ("history", "torque of every trial"),
             ("importance", "which variables matter"), ("pareto", "torque against the pair's mass"))
#: Trials the table lists, best first.
SHOWN_TRIALS = 10


def _mN(value) -> str:
    return num(value * 1e3 if isinstance(value, (int, float)) else None, decimals=2)


def _torque(figures: dict) -> str:
    """``12.34 ± 0.56`` (mN m), or the torque alone where no band was measured (the model)."""
    band = figures.get("torque_uncertainty_Nm")
    return _mN(figures.get("torque_Nm")) + (f" ± {_mN(band)}" if isinstance(band, (int, float)) else "")


def _design(summary_row: dict) -> str:
    params = summary_row.get("params") or {}
    film = params.get("film", "?")
    text = film + (f" ({params['arch']}, depth {params.get('arch_depth_ratio', 1):.2f})" if film == "semi-cylinder"
                   else f" (depth {params['dome_depth_ratio']:.2f})" if film == "dome" and "dome_depth_ratio" in params
                   else "")
    rim = summary_row.get("rim_m")
    return (f"{text}, {summary_row.get('n_ribs')} ribs, rim {rim * 1e3:.1f} mm, style {params.get('style')}"
            if isinstance(rim, (int, float)) else text)


def _confirmation(confirmation: dict | None) -> list[Block]:
    if not confirmation:
        return [Para(("The best design was not confirmed (the search ran at the model level, with confirm = false, "
                      "or has not finished).",), "muted")]
    if confirmation.get("skipped"):
        return [Para((f"No gain to confirm: {confirmation['skipped']}.",), "muted")]
    rows = []
    for name, entry in (confirmation.get("set_ups") or {}).items():
        best, a2 = entry.get("best") or {}, entry.get("a.2") or {}
        mesh = entry.get("mesh")
        where = "the search's mesh and model" if name == "search" else (
            f"{name}: base {mesh.get('base_cells_per_length'):g} cells per D, {mesh.get('turbulence_model')}"
            if isinstance(mesh, dict) else name)
        rows.append(row(where, _torque(best), _torque(a2),
                        percent(entry.get("gain")), _mN(entry.get("bands_Nm")),
                        Flag("beyond the bands", "ok") if entry.get("beyond_bands") else Flag("within the bands", "warn")))
    claimed = confirmation.get("claimed")
    return [Table(("set-up", "best (mN m)", "a.2 (mN m)", "gain", "summed bands (mN m)", "verdict"), tuple(rows),
                  dashes=tuple((t, "not recorded for this set-up (its case did not finish)")
                               for t in ("best (mN m)", "a.2 (mN m)", "gain", "summed bands (mN m)"))),
            Para((Flag("gain claimed", "ok") if claimed else Flag("no gain claimed", "warn"),
                  ": the best exceeds a.2 by more than the summed bands in every set-up." if claimed else
                  ": in at least one set-up the difference is within the summed uncertainties."))]


def search_section(summary: dict, files: StudyFiles) -> list[Block]:
    """The study's design search (``[search]``), or that it has none."""
    search = section(summary, "search")
    status = search.get("status")
    if not search or status == "not in the study":
        return [Para(("No design search in this study (add a [search] table, or run aerotail di search).",),
                     "muted")]
    if status in ("failed", "not run"):
        return [Para((Flag(f"search {status}", "bad"), f": {search.get('reason')}"), "bad")]
    best = search.get("best") or {}
    a2 = search.get("reference_a2") or {}
    counts = ", ".join(f"{n} {state}" for state, n in sorted((search.get("trials") or {}).items()))
    blocks: list[Block] = [Para((f"{search.get('counted')} of {search.get('budget')} trials ({counts}) at "
                                 f"{best.get('fidelity') or 'the search fidelity'}; the trials are in "
                                 f"{search.get('folder')}/trials.csv.",))]
    if best:
        gain = search.get("gain_over_a2")
        blocks.append(Para((f"Best: trial {best.get('trial')}, {_design(best)}: {_torque(best)} mN m"
                            + (f", against a.2's {_torque(a2)} mN m ({percent(gain)})" if a2 else "") + ".",)))
    blocks += [Heading(3, "Confirmation"), *_confirmation(search.get("confirmation"))]
    importance = search.get("importance")
    if isinstance(importance, dict) and importance:
        blocks += [Heading(3, "Which variables matter"),
                   Table(("variable", "share of the variance"),
                         tuple(row(name, f"{share * 100:.0f} %") for name, share in importance.items()))]
    pictures = search.get("pictures") or {}
    folder = search.get("folder") or "search"
    shown = tuple(files.picture(f"{folder}/{pictures[key]}", caption) for key, caption in _PICTURES if key in pictures)
    if shown:
        blocks += [Heading(3, "Pictures"), Gallery(shown)]
    return blocks
