"""The machine's cores, shared by the work one command does side by side.

A :class:`CorePool` hands out cores: a CFD case takes one to mesh and one
or more to solve, a slicer run takes one.  Whoever holds cores gives them
back when done, and whoever waits is woken.  :func:`side_by_side` runs a
list of items in threads (the heavy work is in the external programs the
items start, so threads are enough), each claiming its cores from the
pool, and returns their results in the items' order.

:class:`CpuMeter` measures what a piece of work really kept busy: the CPU
time of this process and of the programs it started and waited for
(:func:`os.times`), over the wall time and the cores.
"""

from __future__ import annotations

import os
import threading
import time
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import FIRST_EXCEPTION, Future, ThreadPoolExecutor, wait
from contextlib import contextmanager
from dataclasses import dataclass
from typing import TypeVar

from geomtools.processes import check_interrupt

__all__ = ["CorePool", "CpuMeter", "CpuUse", "machine_cores", "side_by_side"]

T = TypeVar("T")
R = TypeVar("R")

#: Seconds between looks for an interrupt while waiting for cores or items.
LOOK_S = 0.2


def machine_cores() -> int:
    """The cores this process may run on (its CPU affinity), at least 1."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except (AttributeError, OSError):  # pragma: no cover - not Linux
        return max(1, os.cpu_count() or 1)


class CorePool:
    """``cores`` cores, taken and given back by the threads of one command.

    Parameters
    ----------
    cores : int, optional
        The machine's cores (:func:`machine_cores`) by default.

    Notes
    -----
    Waiting is interruptible: a thread waiting for cores looks for an
    interrupt (:func:`geomtools.processes.check_interrupt`) every
    :data:`LOOK_S` seconds.
    """

    def __init__(self, cores: int | None = None):
        total = machine_cores() if cores is None else int(cores)
        if total < 1:
            raise ValueError(f"a core pool needs at least one core, got {cores!r}")
        self.cores = total
        self._free = total
        self._waiting = 0
        self._cond = threading.Condition()

    @property
    def free(self) -> int:
        with self._cond:
            return self._free

    def take(self, n: int = 1) -> int:
        """Wait until ``n`` cores are free and take them; returns ``n``.

        Raises
        ------
        ValueError
            For ``n`` outside 1 to the pool's cores.
        Interrupted
            When an interrupt arrives while waiting.
        """
        if not 1 <= n <= self.cores:
            raise ValueError(f"cannot take {n} of a pool of {self.cores} cores")
        with self._cond:
            self._waiting += 1
            try:
                while self._free < n:
                    self._cond.wait(LOOK_S)
                    check_interrupt()
                self._free -= n
            finally:
                self._waiting -= 1
        return n

    def take_more(self, wanted: int) -> int:
        """Take up to ``wanted`` more cores without waiting, only when no one
        waits for a core: the number taken (0 when none)."""
        with self._cond:
            if self._waiting or wanted < 1:
                return 0
            got = min(wanted, self._free)
            self._free -= got
            return got

    def give(self, n: int) -> None:
        """Give back ``n`` cores taken before."""
        with self._cond:
            self._free = min(self.cores, self._free + n)
            self._cond.notify_all()

    @contextmanager
    def held(self, n: int = 1) -> Iterator[int]:
        """Hold ``n`` cores for the body of a ``with`` block."""
        self.take(n)
        try:
            yield n
        finally:
            self.give(n)


def side_by_side(items: Sequence[T], work: Callable[[T], R], workers: int,
                 on_done: Callable[[T, R], None] | None = None) -> list[R]:
    """``work(item)`` for every item, ``workers`` at a time, in threads.

    ``on_done(item, result)`` is called as each finishes (in the thread that
    ran it).  The first exception stops the start of further items; the items
    already running finish (they end their programs on an interrupt), and
    the exception is raised.

    Returns
    -------
    list
        The results, in the items' order.
    """
    items = list(items)
    if not items:
        return []
    if workers < 1:
        raise ValueError(f"side_by_side needs at least one worker, got {workers!r}")
    failed = threading.Event()

    def one(item):
        if failed.is_set():
            return None
        try:
            result = work(item)
        except BaseException:
            failed.set()
            raise
        if on_done is not None:
            on_done(item, result)
        return result

    with ThreadPoolExecutor(max_workers=min(workers, len(items))) as pool:
        futures: list[Future] = [pool.submit(one, item) for item in items]
        pending = set(futures)
        try:
            while pending:
                done, pending = wait(pending, timeout=LOOK_S, return_when=FIRST_EXCEPTION)
                check_interrupt()
                if any(f.exception() is not None for f in done):
                    failed.set()
                    break
        except BaseException:
            failed.set()
            for future in futures:
                future.cancel()
            raise
        for future in futures:
            future.cancel()
        wait(futures)
    for future in futures:
        if not future.cancelled() and future.exception() is not None:
            raise future.exception()
    return [future.result() for future in futures]


@dataclass(frozen=True)
class CpuUse:
    """What a piece of work kept busy.

    Attributes
    ----------
    wall_s : float
    cpu_s : float
        CPU time (user + system) of this process and of the programs it
        started and waited for.
    cores : int
    """

    wall_s: float
    cpu_s: float
    cores: int

    @property
    def utilisation(self) -> float | None:
        """``cpu_s / (wall_s x cores)``: 1.0 is every core busy throughout."""
        if self.wall_s <= 0:
            return None
        return self.cpu_s / (self.wall_s * self.cores)

    def to_record(self) -> dict:
        return {"wall_s": self.wall_s, "cpu_s": self.cpu_s, "cores": self.cores,
                "utilisation": self.utilisation}


class CpuMeter:
    """Measures :class:`CpuUse` from its start to :meth:`stop`.

    Programs still running at :meth:`stop` are not counted (the kernel adds
    a child's time to its parent's when the parent waits for it).
    """

    def __init__(self, cores: int | None = None):
        self.cores = machine_cores() if cores is None else cores
        self._wall = time.perf_counter()
        self._cpu = self._cpu_now()

    @staticmethod
    def _cpu_now() -> float:
        t = os.times()
        return t.user + t.system + t.children_user + t.children_system

    def stop(self) -> CpuUse:
        return CpuUse(time.perf_counter() - self._wall, self._cpu_now() - self._cpu, self.cores)
