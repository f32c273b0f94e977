"""One function over many items, on worker processes, results in order.

:func:`map_ordered` runs ``function(item)`` for every item on ``jobs``
worker processes and yields the results in the items' order, each as soon
as it and every earlier one are done.

The workers are forked once the items are known, so they start with the
caller's modules, the function and the items already in memory: only an
item's index goes to a worker, and only its result (or its error) comes
back, over a pipe of that worker's own.  No queue or lock is shared
between workers, so a worker that ends at any moment (killed, or told to
stop mid-item) can leave nothing half-written that another process waits
on: the caller reads an ended worker's pipe to its end and is told so.

The workers are the caller's children in the sense of
:mod:`geomtools.processes`:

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
turn, like a serial loop's, with the worker's traceback as its cause; no
later item is started once it is known.  A function that reports errors per
item returns them instead.
"""

from __future__ import annotations

import multiprocessing
import os
import pickle
import signal
import threading
import time
import traceback
from collections.abc import Callable, Iterable, Iterator, Sequence
from multiprocessing.connection import Connection, wait
from typing import TypeVar

from geomtools.processes import (TERM_GRACE_S, Interrupted, end_with_parent, install_interrupt_handlers,
                                 restore_interrupt_handlers)
from geomtools.signals import held_signals

__all__ = ["WorkerEnded", "WorkerTraceback", "map_ordered"]

Item = TypeVar("Item")
Result = TypeVar("Result")

#: The signals a worker is forked with blocked (:meth:`_Worker.start`).
_WORKER_SIGNALS = {signal.SIGINT, signal.SIGTERM}
#: True in a worker while it runs an item (an idle worker ends at once on SIGTERM).
_busy = False


class WorkerTraceback(Exception):
    """The traceback of an error raised in a worker (set as its ``__cause__``)."""

    def __init__(self, text: str):
        super().__init__(text)
        self.text = text

    def __str__(self) -> str:
        return f"\n\"\"\"\n{self.text}\"\"\""


class WorkerEnded(RuntimeError):
    """A worker process ended without returning its item's result."""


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


def _outcome(function: Callable, item) -> tuple:
    """``(True, result)`` or ``(False, error, its traceback)`` of one item; an interrupt exits."""
    global _busy
    _busy = True
    try:
        return True, function(item)
    except Interrupted as exc:
        os._exit(exc.exit_status)
    except BaseException as exc:  # SystemExit included: the caller decides
        return False, exc, "".join(traceback.format_exception(exc))
    finally:
        _busy = False


def _send(conn: Connection, index: int, outcome: tuple) -> None:
    """Send ``(index, *outcome)``; one that does not pickle is sent as an error that says so."""
    try:
        payload = pickle.dumps((index, *outcome))
    except Exception as exc:  # pickling raises whatever the object's reducers raise
        what = "result" if outcome[0] else f"error ({type(outcome[1]).__name__}: {outcome[1]})"
        error = TypeError(f"item {index}: its {what} cannot be sent back from the worker: {exc}")
        text = outcome[2] if not outcome[0] else ""
        payload = pickle.dumps((index, False, error, text))
    conn.send_bytes(payload)


def _serve(conn: Connection, inherited: Sequence[Connection], function: Callable, items: list) -> None:
    """A worker's life: run the items whose indices arrive until told to stop (None) or orphaned."""
    _start_worker()
    signal.pthread_sigmask(signal.SIG_UNBLOCK, _WORKER_SIGNALS)  # blocked by _Worker.start
    for other in inherited:  # the caller's ends of the workers forked before this one
        other.close()
    while True:
        try:
            index = conn.recv()
        except (EOFError, OSError):
            os._exit(0)
        if index is None:
            os._exit(0)
        _send(conn, index, _outcome(function, items[index]))


class _Worker:
    """One forked worker and the caller's end of its pipe."""

    def __init__(self, context, function: Callable, items: list, siblings: Sequence["_Worker"]):
        self.conn, self._child = context.Pipe(duplex=True)
        self.process = context.Process(target=_serve, args=(self._child, [w.conn for w in siblings], function, items),
                                       daemon=True)
        self.index: int | None = None  # the item it runs
        self.ended = False  # died before returning its item's result

    def start(self) -> None:
        """Fork the worker with SIGINT and SIGTERM blocked until its own handlers are set.

        Forked, the child starts with the caller's handlers, and an interrupt
        landing before ``multiprocessing`` has it inside its own ``try``
        would unwind the child into the caller's code, a second copy of the
        caller running on.  Blocked, the signal waits for :func:`_serve`'s
        handlers (in the child) or for the fork's end (here).
        """
        held = signal.pthread_sigmask(signal.SIG_BLOCK, _WORKER_SIGNALS)
        try:
            self.process.start()
        finally:
            signal.pthread_sigmask(signal.SIG_SETMASK, held)
            self._child.close()

    def close(self) -> None:
        """Close both ends of its pipe here (the child's is closed already once forked)."""
        self.conn.close()
        self._child.close()

    def run(self, index: int) -> None:
        self.conn.send(index)
        self.index = index

    def receive(self) -> tuple:
        """The running item's ``(index, ok, value, traceback)``; a :class:`WorkerEnded` error
        as its outcome if the worker died (it is ``ended`` then, and takes no more items)."""
        index, self.index = self.index, None
        try:
            return pickle.loads(self.conn.recv_bytes())
        except (EOFError, OSError):
            self.ended = True
            self.process.join(TERM_GRACE_S)
            status = self.process.exitcode
            how = (f"was killed by {signal.Signals(-status).name}" if status is not None and status < 0
                   else f"exited with status {status}")
            return index, False, WorkerEnded(f"worker process {self.process.pid} {how} while running item {index}"), ""


def _end_workers(workers: Sequence[_Worker], ask_first: bool) -> None:
    """End the workers and reap them; their pipes closed.

    ``ask_first`` (every item done, the workers idle): each is told to exit
    and given :data:`~geomtools.processes.TERM_GRACE_S` to.  Then SIGTERM to
    any still running, and SIGKILL to those alive after the grace.  The
    caller alone reaps its workers, so a pid signalled here is still a
    worker's.
    """
    if ask_first:
        for worker in workers:
            try:
                worker.conn.send(None)
            except OSError:  # it has ended already
                pass
        deadline = time.monotonic() + TERM_GRACE_S
        for worker in workers:
            worker.process.join(max(0.0, deadline - time.monotonic()))
    forked = [worker for worker in workers if worker.process.pid is not None]
    for worker in forked:
        if worker.process.exitcode is None:
            try:
                os.kill(worker.process.pid, signal.SIGTERM)
            except ProcessLookupError:
                pass
    deadline = time.monotonic() + TERM_GRACE_S
    for worker in forked:
        worker.process.join(max(0.0, deadline - time.monotonic()))
        if worker.process.exitcode is None:
            worker.process.kill()
            worker.process.join()
    for worker in workers:
        worker.close()


def _ordered(workers: list[_Worker], count: int) -> Iterator:
    """Hand the item indices out one per idle worker; yield the results in order."""
    outcomes: dict[int, tuple] = {}
    next_item = 0
    failed_at = count  # the first item known to have failed: nothing after it starts
    idle = list(workers)
    for turn in range(count):
        while turn not in outcomes:
            while idle and next_item < min(count, failed_at + 1):
                idle.pop().run(next_item)
                next_item += 1
            busy = {worker.conn: worker for worker in workers if worker.index is not None}
            for conn in wait(list(busy)):
                index, ok, value, *text = busy[conn].receive()
                outcomes[index] = (ok, value, *text)
                if not busy[conn].ended:
                    idle.append(busy[conn])
                if not ok:
                    failed_at = min(failed_at, index)
        # Every item before a failed one was handed out before it, to a worker
        # still alive or done with it, so the wait above always has one to wait on.
        ok, value, *text = outcomes.pop(turn)
        if not ok:
            if text and text[0]:
                raise value from WorkerTraceback(text[0])
            raise value
        yield value


def map_ordered(function: Callable[[Item], Result], items: Iterable[Item], jobs: int) -> Iterator[Result]:
    """``function(item)`` for each item, on ``jobs`` worker processes, in order.

    The results (and errors) must pickle; the function and items need not,
    since the workers are forked with them.  An item may run programs
    (``subprocess``) but not start ``multiprocessing`` processes: the workers
    are daemonic, so that one an interrupt left behind (a signal landing in
    the instant between the last result and the teardown) is ended at the
    caller's exit rather than waited for.  With ``jobs`` 1, or a single
    item, they run here, one after another, with no worker.

    Raises
    ------
    ValueError
        For ``jobs`` below 1.
    WorkerEnded
        When a worker process dies (killed from outside) before returning
        its item's result.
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
    context = multiprocessing.get_context("fork")
    workers: list[_Worker] = []
    done = False
    try:
        for _ in range(min(jobs, len(items))):
            workers.append(_Worker(context, function, items, workers))
            workers[-1].start()  # listed first, so that an interrupt in the fork still ends it
        yield from _ordered(workers, len(items))
        done = True
    finally:
        with held_signals():  # a teardown cut short would leave workers running
            _end_workers(workers, ask_first=done)
        if installed:
            restore_interrupt_handlers()
