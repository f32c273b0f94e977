"""Run many cases side by side on the machine's cores.

Each case waits for a core, meshes on it, and runs its solver serial unless
its cells pay for more ranks and more cores are free
(:mod:`cfd_cases.ranks`); as a case ends its cores go to the next.  The
cores can be shared with other work of the same command (a study's slicer
runs) through one :class:`~geomtools.cores.CorePool`.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from pathlib import Path

from cfd_cases.runner import RunOutcome, run_case
from geomtools.cores import CorePool, side_by_side
from geomtools.processes import StallBound

__all__ = ["run_cases"]


def run_cases(cases: Sequence[Path], pool: CorePool | None = None, n_procs: int | None = None,
              force: bool = False, stall: StallBound = StallBound(),
              on_progress: Callable[[Path, str, int | None, int], None] | None = None,
              on_done: Callable[[Path, RunOutcome], None] | None = None) -> list[RunOutcome]:
    """Run ``cases`` (:func:`cfd_cases.runner.run_case` each) side by side.

    Parameters
    ----------
    cases : sequence of path
        Case folders, started in this order (put the longest first).
    pool : CorePool, optional
        The cores to share; all of this machine's by default.
    n_procs : int, optional
        Cores of every solver, exactly; by default each case's own count at
        most, as its cells pay for.
    on_progress : callable(case, step, iteration, cap), optional
    on_done : callable(case, outcome), optional
        Told as each case ends, in the thread that ran it.

    Returns
    -------
    list of RunOutcome
        In the order of ``cases``.

    Raises
    ------
    Interrupted
        On SIGINT or SIGTERM, once every running case has ended its programs
        and recorded the interrupt.
    RecordFileError
        For a broken ``case.json`` or ``status.json`` of a case.
    """
    pool = pool or CorePool()

    def one(case: Path) -> RunOutcome:
        def told(step, iteration, cap):
            on_progress(case, step, iteration, cap)
        return run_case(case, n_procs=n_procs, force=force, on_progress=None if on_progress is None else told,
                        stall=stall, pool=pool)

    return side_by_side([Path(c) for c in cases], one, workers=pool.cores, on_done=on_done)
