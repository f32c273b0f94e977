"""A search's workers as a Slurm job array that shares its storage.

Each array task runs the same search command with one trial at a time
(``--jobs 1``) and no confirmation; the workers claim trials from the
storage under the search folder's claim lock (:mod:`design_search.optimiser`),
so together they run the budget and no more.  A task Slurm stops (scancel,
the time limit) records its trial as interrupted and queues it again; a task
killed outright is found dead by the next worker or run (its process, on
the same node, or its heartbeat).  Running the command again without
``--executor slurm`` reads back what the workers did, tops up the budget
locally if they left some undone, and confirms the best.
"""

from __future__ import annotations

import shlex
import sys
from collections.abc import Sequence
from pathlib import Path

from cfd_cases.slurm import LOG_DIR, BatchOptions, format_time_limit, require_slurm, sbatch
from geomtools.atomic import atomic_write_text
from geomtools.validate import require_count

__all__ = ["MAX_WORKERS", "WORKER_SCRIPT", "submit_workers", "worker_script"]

#: The job array's script in the search folder.
WORKER_SCRIPT = "search-workers.sbatch"
#: Most array tasks one submission may ask for.
MAX_WORKERS = 256


def worker_script(out: Path, command: Sequence[str], workers: int, options: BatchOptions) -> Path:
    """Write :data:`WORKER_SCRIPT`: ``workers`` array tasks, each running ``command`` (argv after Python)."""
    require_count("workers", workers, "workers", 1, MAX_WORKERS)
    out = Path(out).resolve()
    throttle = f"%{options.max_parallel}" if options.max_parallel else ""
    lines = [
        "#!/usr/bin/env bash",
        f"# Written by aerotail: {workers} worker(s) of the design search in {out}.",
        "# Each runs the search one trial at a time, sharing the search's storage.",
        f"#SBATCH --job-name={options.job_name}",
        f"#SBATCH --array=0-{workers - 1}{throttle}",
        "#SBATCH --nodes=1",
        "#SBATCH --ntasks=1",
        f"#SBATCH --time={format_time_limit(options.time_limit_s)}",
        f"#SBATCH --chdir={out}",
        f"#SBATCH --output={out / LOG_DIR}/%A_%a.out",
    ]
    if options.partition:
        lines.append(f"#SBATCH --partition={options.partition}")
    lines += [
        'echo "search worker ${SLURM_ARRAY_JOB_ID}_${SLURM_ARRAY_TASK_ID} on $(hostname) at $(date -Is)"',
        # exec: Slurm's TERM reaches the search itself, which records its trial as interrupted.
        "exec " + " ".join(shlex.quote(part) for part in (sys.executable, *command)),
    ]
    script = out / WORKER_SCRIPT
    atomic_write_text(script, "\n".join(lines) + "\n")
    script.chmod(0o755)
    return script


def submit_workers(out: Path, command: Sequence[str], workers: int, options: BatchOptions) -> dict:
    """Write the workers' script and submit it; ``job_id``, ``script``, ``workers``.

    Raises
    ------
    MissingComponent
        Slurm's commands are not installed.
    SlurmError
        ``sbatch`` refused.
    """
    require_slurm()
    script = worker_script(out, command, workers, options)
    (Path(out) / LOG_DIR).mkdir(exist_ok=True)
    return {"job_id": sbatch(script), "script": str(script), "workers": workers}
