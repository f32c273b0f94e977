"""What a drag-inducer search leaves in its folder: ``trials.csv``, ``search.json``, ``best/`` and pictures.

Written after every finished trial, so a search stopped at any moment
leaves tables of what it has done (the journal is the truth; these are
rewritten from it, each file atomically).
"""

from __future__ import annotations

import csv
import io
import json
import math
from pathlib import Path

import optuna

from design_search.di_search import (RESULT_COLUMNS, SEARCH_SCHEMA, DISearch, best_trial, copy_best, reference_trial,
                                     trial_table)
from design_search.di_space import VARIABLES
from design_search.optimiser import Search, TrialRecord
from geomtools.atomic import atomic_write_text
from geomtools.records import write_record

__all__ = ["CONFIRMATION_FILE", "PICTURES", "read_confirmation", "search_record", "write_confirmation",
           "write_outputs", "write_pictures"]

#: Complete trials before the variables' importance is estimated: fewer
#: give fANOVA's forest too little to split on.
IMPORTANCE_FROM = 10
#: The confirmation of the best design (:mod:`design_search.confirm`).
CONFIRMATION_FILE = "confirm/confirmation.json"

#: The pictures of a search, in ``pictures/``.
PICTURES = {"history": "history.png", "importance": "importance.png", "pareto": "pareto.png",
            "best": "best_and_a2.png"}


def _csv(rows: list[dict]) -> str:
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=["trial", *VARIABLES, *RESULT_COLUMNS], lineterminator="\n")
    writer.writeheader()
    for row in rows:
        writer.writerow({k: ("" if v is None else (f"{v:.10g}" if isinstance(v, float) else v)) for k, v in row.items()})
    return buffer.getvalue()


def _summary(row: TrialRecord | None) -> dict | None:
    if row is None:
        return None
    return {"trial": row.number, "params": row.params, "torque_Nm": row.attrs.get("torque_Nm", row.values[0]
                                                                                  if row.values else None),
            "torque_uncertainty_Nm": row.attrs.get("torque_uncertainty_Nm"), "mass_kg": row.attrs.get("mass_kg"),
            "fidelity": row.attrs.get("fidelity"), "n_ribs": row.attrs.get("n_ribs"), "rim_m": row.attrs.get("rim_m"),
            "folder": row.attrs.get("folder")}


def _importance(found: Search) -> dict | None:
    complete = [t for t in found.trials() if t.state is optuna.trial.TrialState.COMPLETE]
    if len(complete) < IMPORTANCE_FROM:
        return None
    try:
        return {k: float(v) for k, v in optuna.importance.get_param_importances(found.study, target=(
            (lambda t: t.values[0]) if len(found.directions) > 1 else None)).items()}
    except (ValueError, RuntimeError):  # too few distinct values to split
        return None


def read_confirmation(out: Path, best: TrialRecord | None) -> dict | None:
    """The confirmation of the current best (``confirm/confirmation.json``), or None.

    A confirmation of another trial (the best has changed since) is not the
    best's: None.
    """
    path = out / CONFIRMATION_FILE
    if best is None or not path.is_file():
        return None
    record = json.loads(path.read_text())
    return record if record.get("best_trial") == best.number else None


def write_confirmation(out: Path, record: dict) -> None:
    (out / CONFIRMATION_FILE).parent.mkdir(parents=True, exist_ok=True)
    atomic_write_text(out / CONFIRMATION_FILE, json.dumps(record, indent=1, allow_nan=False))


def search_record(search: DISearch, found: Search, budget: int, records: list[TrialRecord],
                  pictures: dict, out: Path, importance: dict | None) -> dict:
    """The contents of ``search.json``."""
    counts: dict[str, int] = {}
    for r in records:
        counts[r.status] = counts.get(r.status, 0) + 1
    best = best_trial(records)
    reference = reference_trial(records)
    gain = None
    if best is not None and reference is not None and reference.values and reference.values[0] > 0:
        gain = best.values[0] / reference.values[0] - 1.0
    front = []
    if len(found.directions) > 1:
        front = sorted(t.number for t in found.study.best_trials)
    confirmation = read_confirmation(out, best)
    return {"schema": SEARCH_SCHEMA.tag, "signature": found.signature, "budget": budget,
            "counted": sum(1 for r in records if r.counted), "trials": counts,
            "storage": found.storage_url or "search.journal", "objectives": list(search.objectives),
            "best": _summary(best), "best_torque_Nm": best.values[0] if best else None,
            "best_fidelity": best.attrs.get("fidelity") if best else None,
            "reference_a2": _summary(reference), "gain_over_a2": gain, "pareto_trials": front,
            "importance": importance, "pictures": pictures,
            "best_folder": "best" if best is not None and best.attrs.get("folder") else None,
            "confirmation": confirmation}


def write_outputs(search: DISearch, found: Search, budget: int, out: Path, pictures: bool = True) -> dict:
    """Rewrite ``trials.csv``, ``search.json`` (and ``best/`` and the pictures); the record."""
    records = found.records()
    atomic_write_text(out / "trials.csv", _csv(trial_table(records)))
    importance = _importance(found)
    drawn = write_pictures(search, found, records, out, importance) if pictures else {}
    copy_best(out, best_trial(records))
    record = search_record(search, found, budget, records, drawn, out, importance)
    write_record(out / "search.json", SEARCH_SCHEMA, record)
    return record


# --------------------------------------------------------------------------- pictures


def write_pictures(search: DISearch, found: Search, records: list[TrialRecord], out: Path,
                   importance: dict | None) -> dict:
    """The history, the variables' importance, the Pareto front (two objectives) and the best beside a.2."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    folder = out / "pictures"
    folder.mkdir(exist_ok=True)
    drawn = {}
    complete = [r for r in records if r.status == "complete" and r.values]
    if complete:
        fig, ax = plt.subplots(figsize=(7, 4), dpi=110)
        numbers = [r.number for r in complete]
        torque = [r.values[0] * 1e3 for r in complete]
        bands = [(r.attrs.get("torque_uncertainty_Nm") or 0.0) * 1e3 for r in complete]
        ax.errorbar(numbers, torque, yerr=bands, fmt="o", ms=4, capsize=2, label="complete trial")
        best = [max(torque[:i + 1]) for i in range(len(torque))]
        ax.step(numbers, best, where="post", color="C3", label="best so far")
        pruned = [r for r in records if r.status == "pruned"]
        failed = [r for r in records if r.status == "failed" and r.counted]
        for rows, marker, label in ((pruned, "v", "pruned at the screen"), (failed, "x", "failed")):
            if rows:
                ax.plot([r.number for r in rows], [min(torque)] * len(rows), marker, color="0.5", ls="", label=label)
        ax.set_xlabel("trial")
        ax.set_ylabel("tail torque at %g rad/s (mN m)" % search.omega_rad_per_s)
        ax.set_title("Search history (%s)" % (complete[0].attrs.get("fidelity") or ""))
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
        fig.tight_layout()
        fig.savefig(folder / PICTURES["history"])
        plt.close(fig)
        drawn["history"] = f"pictures/{PICTURES['history']}"
    if importance:
        fig, ax = plt.subplots(figsize=(6, 3.2), dpi=110)
        names = list(importance)[::-1]
        ax.barh(names, [importance[n] for n in names], color="C0")
        ax.set_xlabel("share of the torque's variance (fANOVA)")
        ax.set_title("Which variables matter")
        fig.tight_layout()
        fig.savefig(folder / PICTURES["importance"])
        plt.close(fig)
        drawn["importance"] = f"pictures/{PICTURES['importance']}"
    if len(found.directions) > 1 and complete:
        front = {t.number for t in found.study.best_trials}
        fig, ax = plt.subplots(figsize=(6, 4), dpi=110)
        for on, style in ((False, dict(color="0.6", label="trial")), (True, dict(color="C3", label="Pareto front"))):
            rows = [r for r in complete if (r.number in front) == on]
            ax.plot([r.values[1] * 1e3 for r in rows], [r.values[0] * 1e3 for r in rows], "o", **style)
        ax.set_xlabel("DI pair mass (g)")
        ax.set_ylabel("tail torque (mN m)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
        fig.tight_layout()
        fig.savefig(folder / PICTURES["pareto"])
        plt.close(fig)
        drawn["pareto"] = f"pictures/{PICTURES['pareto']}"
    best = best_trial(records)
    reference = reference_trial(records)
    if best is not None and best.attrs.get("folder"):
        drawn.update(_best_beside_a2(out, search, best, reference, plt))
    return drawn


def _best_beside_a2(out: Path, search: DISearch, best: TrialRecord, reference: TrialRecord | None, plt) -> dict:
    """The best design's preview beside a.2's, each drawn once into its trial's folder."""
    from drag_inducers.build import build_di_set, preview_parts
    from geomtools.render import render_parts

    shown = []
    for label, row in (("best: trial %d" % best.number, best), ("a.2 (trial %d)" % reference.number
                                                                if reference else "", reference)):
        if row is None or not row.attrs.get("folder"):
            continue
        picture = out / row.attrs["folder"] / "preview.png"
        if not picture.is_file():
            built = build_di_set(search.space.suggest(optuna.trial.FixedTrial(row.params)))
            render_parts(preview_parts(built), picture, title=label)
        torque = row.values[0] * 1e3 if row.values else math.nan
        shown.append((f"{label}: {torque:.2f} mN m", picture))
    if not shown:
        return {}
    fig, axes = plt.subplots(1, len(shown), figsize=(6 * len(shown), 4.5), dpi=100)
    for ax, (title, picture) in zip([axes] if len(shown) == 1 else axes, shown):
        ax.imshow(plt.imread(picture))
        ax.set_title(title)
        ax.axis("off")
    fig.tight_layout()
    fig.savefig(out / "pictures" / PICTURES["best"])
    plt.close(fig)
    return {"best": f"pictures/{PICTURES['best']}"}

