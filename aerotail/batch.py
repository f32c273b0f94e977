"""Many T-frame designs to their part sets and uniform-flow CFD cases, on every core.

:func:`write_designs` builds each design (:func:`drag_inducers.build.build_di_set`),
writes its part set to ``designs/NAME/`` (STLs and ``design.json``, no
preview) and its case to ``cases/NAME/`` (:func:`cfd_cases.writer.write_case`
with the CFD body held in memory), on worker processes
(:func:`geomtools.pool.map_ordered`).  The folders are the same, byte for
byte, as those of the three calls made one design after another.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator
from dataclasses import dataclass
from pathlib import Path

from cfd_cases.spec import CfdCaseSpec, preset
from cfd_cases.writer import write_case
from drag_inducers.build import DESIGN_OUTPUT, DIDesign, build_di_set, write_di_set
from geomtools.cores import machine_cores
from geomtools.errors import AerotailError
from geomtools.outdir import claim_folder
from geomtools.pool import map_ordered

__all__ = ["BatchRow", "default_jobs", "write_designs"]


@dataclass(frozen=True)
class BatchRow:
    """What became of one design: its folders, or the error that stopped it."""

    name: str
    design_folder: Path | None = None
    case_folder: Path | None = None
    error: str | None = None

    @property
    def written(self) -> bool:
        return self.error is None


@dataclass(frozen=True)
class _Job:
    name: str
    design: DIDesign
    out: Path
    preset_name: str
    n_procs: int


def default_jobs() -> int:
    """Worker processes by default: the cores this process may use."""
    return machine_cores()


def _write_one(job: _Job) -> BatchRow:
    """Build, write and case one design; an aerotail error or an OS error becomes the row's."""
    try:
        folder = claim_folder(job.out / "designs" / job.name, DESIGN_OUTPUT)  # as di build, before any work
        built = build_di_set(job.design)
        folder = write_di_set(built, folder, preview=False)
        record = built.record
        spec = CfdCaseSpec(job.name, record["reference_area_m2"], record["reference_length_m"],
                           mesh=preset(job.preset_name), preset_name=job.preset_name, n_procs=job.n_procs,
                           design=record)
        case = write_case(spec, built.parts["di"], job.out / "cases" / job.name, overwrite=True)
    except (AerotailError, OSError) as exc:
        return BatchRow(job.name, error=f"{type(exc).__name__}: {exc}")
    return BatchRow(job.name, design_folder=folder, case_folder=case)


def write_designs(designs: Iterable[tuple[str, DIDesign]], out, preset_name: str = "ci", n_procs: int = 1,
                  jobs: int | None = None) -> Iterator[BatchRow]:
    """Each ``(name, design)``'s part set and case under ``out``, in order.

    Parameters
    ----------
    designs : iterable of (str, DIDesign)
        The names are folder names (:func:`cfd_cases.spec.is_case_name`).
    out : path-like
        Gets ``designs/NAME/`` and ``cases/NAME/``, each under the
        output-folder rule (:mod:`geomtools.outdir`); an earlier design or
        case of the same name there is replaced.
    preset_name : str
        The cases' mesh preset (:func:`cfd_cases.spec.preset`).
    n_procs : int
        MPI ranks each case is written for.
    jobs : int, optional
        Worker processes (:func:`default_jobs` when not given); 1 writes
        here, one design after another.

    Yields
    ------
    BatchRow
        One per design, in the designs' order, as soon as it and every
        earlier one are done; a design that cannot be built or written has
        its error and the others go on.
    """
    out = Path(out)
    jobs = default_jobs() if jobs is None else jobs
    work = [_Job(name, design, out, preset_name, n_procs) for name, design in designs]
    yield from map_ordered(_write_one, work, jobs)
