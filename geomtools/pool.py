"""One function over many items, on worker processes, results in order.

:func:`map_ordered` runs ``function(item)`` for every item on ``jobs``
worker processes (forked, so that they start with the caller's modules
loaded) and yields the results in the items' order, each as soon as it and
every earlier one are done.  The workers are the caller's children in the
sense of :mod:`geomtools.processes`:

- a terminal's Ctrl-C reaches the caller alone (the workers ignore SIGINT);
  the caller's :class:`~geomtools.processes.Interrupted` (or any exception
  leaving the loop) ends every worker before it propagates: SIGTERM first,
  on which a worker raises ``Interrupted`` in its item, so that a staged
  output folder is removed as in a single run (:mod:`geomtools.outdir`),
  and exits; SIGKILL for a worker still there after
  :data:`~geomtools.processes.TERM_GRACE_S`;
- each worker ends with its parent thread (``PR_SET_PDEATHSIG``), so that
  even a SIGKILL of the caller leaves none behind.

An exception of ``function`` is re-raised in the caller at that item's
turn, like a serial loop's; a function that reports errors per item
returns them instead.
"""

from __future__ import annotations

import multiprocessing
import os
import signal
import threading
import time
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import ProcessPoolExecutor
from typing import TypeVar

from geomtools.processes import (TERM_GRACE_S, Interrupted, end_with_parent, install_interrupt_handlers,
                                 restore_interrupt_handlers)

__all__ = ["map_ordered"]

Item = TypeVar("Item")
Result = TypeVar("Result")

#: True in a worker while it runs an item (an idle worker ends at once on SIGTERM).
_busy = False


def _end_worker(signum, frame) -> None:
    """A worker's SIGTERM: ``Interrupted`` in a running item, else exit at once."""
    if not _busy:
        os._exit(128 + signum)
    raise Interrupted(signum)


def _start_worker() -> None:
    """Signals of a worker: SIGINT ignored (the caller decides), SIGTERM as :func:`_end_worker`."""
    end_with_parent()
    restore_interrupt_handlers()  # the caller's, inherited by the fork
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, _end_worker)


def _run(function: Callable, item):
    """One item in a worker; an interrupted worker exits when its item has unwound."""
    global _busy
    _busy = True
    try:
        return function(item)
    except Interrupted as exc:
        os._exit(exc.exit_status)
    finally:
        _busy = False


def _end_workers(workers: list) -> None:
    """SIGTERM to each worker, SIGKILL to those alive after the grace; reaped."""
    for process in workers:
        if process.is_alive():
            os.kill(process.pid, signal.SIGTERM)
    deadline = time.monotonic() + TERM_GRACE_S
    for process in workers:
        process.join(max(0.0, deadline - time.monotonic()))
        if process.is_alive():
            process.kill()
            process.join()


def map_ordered(function: Callable[[Item], Result], items: Iterable[Item], jobs: int) -> Iterator[Result]:
    """``function(item)`` for each item, on ``jobs`` worker processes, in order.

    ``function`` and the items must pickle (a module-level function, plain
    data); with ``jobs`` 1, or a single item, they run here, one after
    another, with no worker.

    Raises
    ------
    ValueError
        For ``jobs`` below 1.
    """
    if jobs < 1:
        raise ValueError(f"jobs must be at least 1, got {jobs!r}")
    items = list(items)
    if jobs == 1 or len(items) <= 1:
        for item in items:
            yield function(item)
        return
    # Interrupted here too when the caller installed no handlers (signals are the main thread's).
    installed = threading.current_thread() is threading.main_thread() and install_interrupt_handlers()
    before = set(multiprocessing.active_children())
    # Forked, every worker starts at the first submit (concurrent.futures forks them all then).
    pool = ProcessPoolExecutor(max_workers=min(jobs, len(items)), mp_context=multiprocessing.get_context("fork"),
                               initializer=_start_worker)
    workers: list = []
    done = False
    try:
        futures = [pool.submit(_run, function, items[0])]
        workers = [p for p in multiprocessing.active_children() if p not in before]
        futures += [pool.submit(_run, function, item) for item in items[1:]]
        for future in futures:
            yield future.result()
        done = True
    finally:
        if not done:
            pool.shutdown(wait=False, cancel_futures=True)
            _end_workers(workers)
        pool.shutdown(wait=True)
        if installed:
            restore_interrupt_handlers()
