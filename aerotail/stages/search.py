"""The search stage: the study's design search of the drag inducer (``[search]``), in ``search/``.

It runs :mod:`design_search` as ``aerotail di search`` does, on the
study's limits and operating point, its tail cases taking their cores from
the study's pool; a re-run resumes the search (its journal is in
``search/``).  Without OpenFOAM a CFD search is not run, and says so.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

from aerotail.stages.common import StageInputs, frozen, plain
from cfd_cases.runner import openfoam_available
from design_search.confirm import confirm_search
from design_search.di_search import Fidelity, best_trial, evaluate, open_search
from design_search.outputs import read_confirmation, write_confirmation, write_outputs
from design_search.optimiser import SearchError
from geomtools.errors import AerotailError

__all__ = ["SEARCH_DIR", "SearchStageResult", "search_stage"]

SEARCH_DIR = "search"


@dataclass(frozen=True)
class SearchStageResult:
    """The search's ``search.json`` record with the stage's ``status`` (and ``reason``)."""

    record: Mapping

    def to_record(self) -> dict:
        return plain(self.record)

    def warnings(self) -> list[str]:
        if self.record.get("status") in ("failed", "not run"):
            return [f"design search {self.record['status']}: {self.record.get('reason')}"]
        return []


def search_stage(inputs: StageInputs) -> SearchStageResult:
    """Run (or resume) the study's search and confirm its best; its section of ``study.json``."""
    settings = inputs.spec.search
    if settings is None:
        return SearchStageResult(frozen({"status": "not in the study"}))
    search = settings.search
    if search.fidelity is Fidelity.CFD:
        available, note = openfoam_available(1)
        if not available:
            return SearchStageResult(frozen({"status": "not run", "reason": note}))
    out = inputs.out / SEARCH_DIR
    bar = inputs.progress.stage("design search", settings.trials)
    try:
        found = open_search(search, out)

        def done(trial) -> None:
            write_outputs(search, found, settings.trials, out, pictures=False)
            value = f"{trial.values[0] * 1e3:.3f} mN m" if trial.values else trial.user_attrs.get("reason", "")
            bar.step(f"search trial {trial.number} {trial.state.name.lower()}: {value}")

        found.run(settings.trials, lambda trial: evaluate(search, out, trial, pool=inputs.cores),
                  jobs=inputs.cores.cores, on_done=done)
        record = write_outputs(search, found, settings.trials, out, pictures=True)
        if settings.confirm and search.fidelity is Fidelity.CFD and \
                read_confirmation(out, best_trial(found.records())) is None:
            confirmation = confirm_search(search, found, out, jobs=inputs.cores.cores,
                                          say=lambda text: bar.step(f"search: {text}"))
            if confirmation is not None:
                write_confirmation(out, confirmation)
                record = write_outputs(search, found, settings.trials, out, pictures=True)
    except (SearchError, AerotailError, OSError) as exc:
        return SearchStageResult(frozen({"status": "failed", "reason": f"{type(exc).__name__}: {exc}",
                                         "folder": SEARCH_DIR}))
    return SearchStageResult(frozen({"status": "done", "folder": SEARCH_DIR, **record}))

