"""External programs the toolkit starts: watched, bounded, never left behind.

Every program aerotail waits on (the OpenFOAM steps, ``mpirun`` and its
ranks, the slicer) runs as a :class:`Supervised` process:

- in a session of its own, so that a terminal's Ctrl-C reaches aerotail
  alone and aerotail decides what happens to its children;
- with its output in a log file, whose growth is its sign of life: when the
  log (or another marker the caller names) stops growing for longer than the
  :class:`StallBound` derived from the program's own pace so far, the
  program is judged hung and ended;
- ended as a whole: :func:`end_tree` ends every process of its session and
  every descendant that left it (``mpirun``'s ranks included), asking first
  (SIGTERM, then SIGCONT so that a stopped process hears it) and killing
  what is still there after :data:`TERM_GRACE_S`;
- registered while it runs, so that an interrupt (SIGINT, SIGTERM, see
  :func:`install_interrupt_handlers`) or the interpreter's exit ends it too;
- told by the kernel (``PR_SET_PDEATHSIG``) to end when the thread that
  started it dies, so that even a SIGKILL of aerotail does not leave it
  running (``mpirun`` then ends its ranks).

An interrupt is an :class:`Interrupted` exception (a ``KeyboardInterrupt``)
carrying the signal's number: raised in the main thread by the handler, and
in any thread that polls a supervised process after it arrived.
"""

from __future__ import annotations

import atexit
import ctypes
import math
import os
import signal
import subprocess
import threading
import time
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path

__all__ = ["Interrupted", "STALL_FLOOR_S", "STALL_PACE_FACTOR", "StallBound", "Supervised", "TERM_GRACE_S",
           "check_interrupt", "end_all", "end_tree", "end_with_parent", "install_interrupt_handlers",
           "interrupt_signal", "live_processes", "restore_interrupt_handlers", "session_processes"]

#: No program is judged hung before it has been silent this long, seconds.
STALL_FLOOR_S = 120.0
#: A program is hung when silent for this many times its longest silence so far.
STALL_PACE_FACTOR = 10.0
#: Seconds between SIGTERM and SIGKILL when a process tree is ended.
TERM_GRACE_S = 5.0


@dataclass(frozen=True)
class StallBound:
    """How long a program may go without progress: ``max(floor_s,
    pace_factor x the longest silence between two signs of progress so far)``.

    The silence before the first sign of progress (start-up) counts as one
    of the program's silences once it ends.

    Attributes
    ----------
    floor_s : float
        Seconds; never less than this.
    pace_factor : float
        Multiple of the program's own longest silence so far, at least 1.
    """

    floor_s: float = STALL_FLOOR_S
    pace_factor: float = STALL_PACE_FACTOR

    def __post_init__(self):
        if not (math.isfinite(self.floor_s) and self.floor_s > 0):
            raise ValueError(f"floor_s must be a positive number of seconds, got {self.floor_s!r}")
        if not (math.isfinite(self.pace_factor) and self.pace_factor >= 1):
            raise ValueError(f"pace_factor must be a number of at least 1, got {self.pace_factor!r}")

    def seconds(self, longest_silence_s: float) -> float:
        """The bound, given the longest silence seen so far (seconds)."""
        return max(self.floor_s, self.pace_factor * longest_silence_s)

    def describe(self) -> str:
        """The rule in words, for messages and records."""
        return f"max({self.floor_s:g} s, {self.pace_factor:g} x the longest silence so far)"


class Interrupted(KeyboardInterrupt):
    """The command was interrupted by a signal (``signum``); its exit status
    is ``128 + signum`` (130 for SIGINT, 143 for SIGTERM)."""

    def __init__(self, signum: int):
        self.signum = int(signum)
        super().__init__(f"interrupted by {signal.Signals(self.signum).name}")

    @property
    def exit_status(self) -> int:
        return 128 + self.signum


_cancel = threading.Event()
_received: list[int] = []
_live: dict[int, "Supervised"] = {}
_lock = threading.Lock()
_previous_handlers: dict[int, object] = {}
#: prctl(2)'s option: the signal a process gets when its parent thread dies.
_PR_SET_PDEATHSIG = 1
try:
    _libc = ctypes.CDLL(None, use_errno=True)
    _prctl = _libc.prctl
except (OSError, AttributeError):  # pragma: no cover - not Linux
    _prctl = None


def end_with_parent() -> None:
    """In a child (before it runs its program, or a worker as it starts):
    SIGTERM when the thread that started it dies."""
    if _prctl is not None:
        _prctl(_PR_SET_PDEATHSIG, int(signal.SIGTERM), 0, 0, 0)


def interrupt_signal() -> int | None:
    """The first interrupting signal received since the handlers were
    installed, or None."""
    return _received[0] if _received else None


def check_interrupt() -> None:
    """Raise :class:`Interrupted` when an interrupt has arrived (any thread)."""
    if _cancel.is_set():
        raise Interrupted(_received[0] if _received else signal.SIGINT)


def _on_signal(signum, frame) -> None:
    first = not _cancel.is_set()
    _received.append(signum)
    _cancel.set()
    if first:  # a second Ctrl-C must not break the clean-up the first one started
        raise Interrupted(signum)


def install_interrupt_handlers(signals: Iterable[int] = (signal.SIGINT, signal.SIGTERM)) -> bool:
    """Turn SIGINT and SIGTERM into :class:`Interrupted` (main thread only),
    forgetting any earlier interrupt; :func:`restore_interrupt_handlers` undoes it.

    Returns
    -------
    bool
        False when they were installed already (by an outer caller, such as
        the console script before its imports): nothing is changed then, an
        interrupt already received is kept, and the outer caller restores.
    """
    if _previous_handlers:
        return False
    _cancel.clear()
    _received.clear()
    for signum in signals:
        _previous_handlers[signum] = signal.signal(signum, _on_signal)
    return True


def restore_interrupt_handlers() -> None:
    """Put back the handlers :func:`install_interrupt_handlers` replaced."""
    while _previous_handlers:
        signum, handler = _previous_handlers.popitem()
        signal.signal(signum, handler)


# ---------------------------------------------------------------------------
# The process table


def _table() -> dict[int, tuple[str, int, int]]:
    """pid -> (state, parent pid, session id) of every process, from /proc."""
    table = {}
    for entry in os.scandir("/proc"):
        if not entry.name.isdigit():
            continue
        try:
            with open(f"/proc/{entry.name}/stat", "rb") as handle:
                stat = handle.read().decode(errors="replace")
        except OSError:
            continue  # it ended while the table was read
        # "pid (comm) state ppid pgrp session ...": comm may hold spaces and brackets.
        fields = stat[stat.rfind(")") + 2:].split()
        table[int(entry.name)] = (fields[0], int(fields[1]), int(fields[3]))
    return table


def session_processes(root_pid: int, table: dict | None = None) -> list[int]:
    """Live processes of the tree started as ``root_pid`` in a session of its
    own: its session's members and every descendant of any of them (a child
    that made a session of its own included); zombies are dead and left out."""
    table = _table() if table is None else table
    found = {pid for pid, (_, _, sid) in table.items() if sid == root_pid}
    if root_pid in table:
        found.add(root_pid)
    children: dict[int, list[int]] = {}
    for pid, (_, ppid, _) in table.items():
        children.setdefault(ppid, []).append(pid)
    queue = list(found)
    while queue:
        for child in children.get(queue.pop(), []):
            if child not in found:
                found.add(child)
                queue.append(child)
    return sorted(pid for pid in found if table.get(pid, ("Z",))[0] not in ("Z", "X"))


def _signal_all(pids: Sequence[int], signum: int) -> None:
    for pid in pids:
        try:
            os.kill(pid, signum)
        except (ProcessLookupError, PermissionError):
            pass


def end_tree(root_pid: int, grace_s: float = TERM_GRACE_S) -> list[int]:
    """End the process tree of ``root_pid`` (see :func:`session_processes`):
    SIGTERM and SIGCONT to every member, SIGKILL to those still there after
    ``grace_s`` seconds; the processes found, by pid."""
    members = session_processes(root_pid)
    ended = set(members)
    _signal_all(members, signal.SIGTERM)
    _signal_all(members, signal.SIGCONT)
    deadline = time.monotonic() + grace_s
    while members and time.monotonic() < deadline:
        time.sleep(0.05)
        members = session_processes(root_pid)
        ended.update(members)
    for _ in range(3):  # a process forked during the grace is found on the next scan
        if not members:
            break
        _signal_all(members, signal.SIGKILL)
        time.sleep(0.05)
        members = session_processes(root_pid)
        ended.update(members)
    return sorted(ended)


def live_processes() -> list["Supervised"]:
    """The supervised processes running now."""
    with _lock:
        return list(_live.values())


def end_all() -> None:
    """End every supervised process still running (on an interrupt, an error
    or the interpreter's exit)."""
    for proc in live_processes():
        proc.end()


atexit.register(end_all)


# ---------------------------------------------------------------------------
# One supervised program


class Supervised:
    """One external program, run in a session of its own with its output in
    ``log``, watched for progress.

    Parameters
    ----------
    command : sequence of str
    log : path-like
        Its standard output and error (made anew).
    cwd, env : optional
        As for :class:`subprocess.Popen`.
    bound : StallBound
        How long it may go without progress.
    progress : callable() -> object, optional
        A sign of progress: any change of its value counts (the size of the
        log, and of ``error_log``, when not given).
    error_log : path-like, optional
        Its standard error, apart (with the log when not given).
    """

    def __init__(self, command: Sequence[str], log, cwd=None, env: dict | None = None,
                 bound: StallBound = StallBound(), progress: Callable[[], object] | None = None,
                 error_log=None):
        check_interrupt()
        self.command = list(command)
        self.log = Path(log)
        self.error_log = Path(error_log) if error_log is not None else None
        self.bound = bound
        self._progress = progress or self._log_size
        self.hung_after_s: float | None = None
        self.longest_silence_s = 0.0
        with self.log.open("wb") as out, (self.error_log.open("wb") if self.error_log else open(os.devnull)) as err:
            self.process = subprocess.Popen(self.command, cwd=cwd, env=env, stdout=out,
                                            stderr=err if self.error_log else subprocess.STDOUT,
                                            stdin=subprocess.DEVNULL, start_new_session=True,
                                            preexec_fn=end_with_parent)
        with _lock:
            _live[self.process.pid] = self
        self._marker = self._progress()
        self._changed = time.monotonic()

    @property
    def pid(self) -> int:
        return self.process.pid

    def _log_size(self) -> tuple[int, ...]:
        sizes = []
        for path in (self.log, self.error_log):
            try:
                sizes.append(path.stat().st_size if path is not None else 0)
            except OSError:
                sizes.append(-1)
        return tuple(sizes)

    def silence_s(self) -> float:
        """Seconds since the last sign of progress."""
        return time.monotonic() - self._changed

    def poll(self) -> int | None:
        """Its exit status when it ended (negative: ended by a signal), else None.

        A program silent beyond its bound is ended here (``hung_after_s``
        then says for how long it was silent).

        Raises
        ------
        Interrupted
            When an interrupt arrived: the program is ended first.
        """
        if _cancel.is_set():
            self.end()
            check_interrupt()
        code = self.process.poll()
        if code is not None:
            self.end()
            return code
        now = time.monotonic()
        marker = self._progress()
        if marker != self._marker:
            self.longest_silence_s = max(self.longest_silence_s, now - self._changed)
            self._marker, self._changed = marker, now
        silent = now - self._changed
        if silent > self.bound.seconds(self.longest_silence_s):
            self.hung_after_s = silent
            self.end()
            return self.process.returncode
        return None

    def wait(self, poll_s: float = 0.5, on_poll: Callable[[], None] | None = None) -> int:
        """Poll until it ends (or is ended as hung); its exit status.  The
        looks come quickly at first (a short program is not kept waiting)
        and every ``poll_s`` seconds after."""
        pause = min(0.02, poll_s)
        while True:
            code = self.poll()
            if code is not None:
                return code
            if on_poll is not None:
                on_poll()
            time.sleep(pause)
            pause = min(poll_s, pause * 1.5)

    def end(self) -> None:
        """End it and everything it started (idempotent)."""
        end_tree(self.process.pid)
        try:
            self.process.wait(timeout=TERM_GRACE_S)
        except subprocess.TimeoutExpired:  # pragma: no cover - SIGKILL was sent by end_tree
            self.process.kill()
            self.process.wait()
        with _lock:
            _live.pop(self.process.pid, None)
