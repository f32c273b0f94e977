"""Worker processes over items: results in order, errors at their turn, and an
interrupt or a killed caller leaves no worker behind."""

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from geomtools.pool import WorkerEnded, WorkerTraceback, map_ordered
from geomtools.processes import session_processes
from process_table import alive

ROOT = Path(__file__).resolve().parents[2]


def square_after(item):
    """``item`` squared, the later items first (a short sleep for the early ones)."""
    time.sleep(0.05 * (item % 3 == 0))
    return item * item, os.getpid()


def fail_on_three(item):
    if item == 3:
        raise ValueError("three")
    return item


def test_results_come_in_order_from_more_than_one_process():
    results = list(map_ordered(square_after, range(12), jobs=2))
    assert [value for value, _ in results] == [i * i for i in range(12)]
    pids = {pid for _, pid in results}
    assert os.getpid() not in pids and len(pids) == 2


def test_one_job_runs_here():
    results = list(map_ordered(square_after, range(4), jobs=1))
    assert [value for value, _ in results] == [0, 1, 4, 9]
    assert {pid for _, pid in results} == {os.getpid()}


def test_an_error_is_raised_at_its_turn_after_the_earlier_results():
    got = []
    with pytest.raises(ValueError, match="three"):
        for value in map_ordered(fail_on_three, range(8), jobs=2):
            got.append(value)
    assert got == [0, 1, 2]


def test_the_error_carries_the_workers_traceback_and_no_later_item_starts(tmp_path):
    with pytest.raises(ValueError, match="three") as raised:
        list(map_ordered(MarkThenFailOnThree(tmp_path), range(40), jobs=2))
    cause = raised.value.__cause__
    assert isinstance(cause, WorkerTraceback) and "fail_on_three" in cause.text and "ValueError" in cause.text
    started = sorted(int(path.stem) for path in tmp_path.glob("*.started"))
    # Items 0-3 run; at most the one item each other worker held when 3 failed may have started.
    assert started[:4] == [0, 1, 2, 3] and len(started) <= 5, started


class MarkThenFailOnThree:
    """Marks each item started in ``folder``, then as :func:`fail_on_three` (after a pause past 3)."""

    def __init__(self, folder: Path):
        self.folder = folder

    def __call__(self, item):
        (self.folder / f"{item}.started").touch()
        time.sleep(0.2 * (item > 3))
        return fail_on_three(item)


def unpicklable_result(item):
    return lambda: item


def test_a_result_that_cannot_come_back_is_an_error_naming_its_item():
    with pytest.raises(TypeError, match="item 0: its result cannot be sent back"):
        list(map_ordered(unpicklable_result, range(3), jobs=2))


def killed_on_two(item):
    if item == 2:
        os.kill(os.getpid(), signal.SIGKILL)
    return item


def test_a_worker_killed_from_outside_is_an_error_naming_it_and_its_item():
    got = []
    with pytest.raises(WorkerEnded, match=r"worker process \d+ was killed by SIGKILL while running item 2"):
        for value in map_ordered(killed_on_two, range(6), jobs=2):
            got.append(value)
    assert got == [0, 1]


def test_the_function_and_items_need_not_pickle():
    offsets = [lambda: 1, lambda: 2, lambda: 3]
    assert list(map_ordered(lambda thunk: thunk() * 10, offsets, jobs=2)) == [10, 20, 30]


def test_jobs_below_one_are_refused():
    with pytest.raises(ValueError, match="jobs must be at least 1"):
        list(map_ordered(square_after, range(3), jobs=0))


#: A caller whose items each write their worker's pid, then sleep long.
SLEEPERS = """
import os, sys, time
sys.path.insert(0, {root!r})
from geomtools.pool import map_ordered

def sleeper(item):
    with open(os.path.join({folder!r}, f"{{item}}.pid"), "w") as handle:
        handle.write(str(os.getpid()))
    time.sleep(600)

try:
    list(map_ordered(sleeper, range(6), jobs=2))
except KeyboardInterrupt as exc:
    print(type(exc).__name__, flush=True)
    raise SystemExit(130)
"""


def _started(folder: Path, count: int, within_s: float = 60.0) -> list[int]:
    deadline = time.monotonic() + within_s
    while time.monotonic() < deadline:
        files = sorted(folder.glob("*.pid"))
        if len(files) >= count and all(f.read_text() for f in files):
            return [int(f.read_text()) for f in files]
        time.sleep(0.05)
    raise AssertionError(f"{count} items did not start within {within_s} s")


def _gone(pids: list[int], within_s: float) -> bool:
    deadline = time.monotonic() + within_s
    while any(alive(pid) for pid in pids) and time.monotonic() < deadline:
        time.sleep(0.05)
    return not any(alive(pid) for pid in pids)


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM])
def test_an_interrupt_of_the_caller_ends_every_worker_promptly(tmp_path, signum):
    caller = subprocess.Popen([sys.executable, "-c", SLEEPERS.format(root=str(ROOT), folder=str(tmp_path))],
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        workers = _started(tmp_path, 2)
        t0 = time.monotonic()
        caller.send_signal(signum)
        out, err = caller.communicate(timeout=30)
        took = time.monotonic() - t0
    finally:
        if caller.poll() is None:
            caller.kill()
    assert caller.returncode == 130, err
    assert "Interrupted" in out
    assert _gone(workers, 5.0), "a worker outlived the interrupted caller"
    assert took < 5.0, f"the interrupt took {took:.1f} s to end the workers"
    assert "Traceback" not in err, err
    assert len(list(tmp_path.glob("*.pid"))) == 2, "no item started after the interrupt"


def test_no_worker_outlives_a_killed_caller(tmp_path):
    caller = subprocess.Popen([sys.executable, "-c", SLEEPERS.format(root=str(ROOT), folder=str(tmp_path))],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        workers = _started(tmp_path, 2)
        caller.send_signal(signal.SIGKILL)
        caller.wait(timeout=30)
    finally:
        if caller.poll() is None:
            caller.kill()
    assert _gone(workers, 5.0), "a worker outlived the killed caller"


#: A caller that makes pool after pool of two quick items, so that a signal
#: lands at every moment of a pool's life, its forks included.
POOLS = """
import os, signal, sys
# Python's own Ctrl-C between two pools too: a suite started in the background
# (CI, nohup, &) passes SIGINT on ignored, and Python then leaves it so.
signal.signal(signal.SIGINT, signal.default_int_handler)
sys.path.insert(0, {root!r})
from geomtools.pool import map_ordered

def quick(item):
    return item

print("ready", flush=True)
try:
    while True:
        assert list(map_ordered(quick, range(2), jobs=2)) == [0, 1]
except KeyboardInterrupt:
    print("Interrupted", os.getpid(), flush=True)
    raise SystemExit(130)
"""


@pytest.mark.parametrize("delay_s", [0.05 + 0.07 * k for k in range(12)])
def test_ctrl_c_to_the_whole_group_at_any_moment_interrupts_the_caller_once(delay_s):
    """Ctrl-C reaches the workers too, a just-forked one included: only the caller acts on it."""
    caller = subprocess.Popen([sys.executable, "-c", POOLS.format(root=str(ROOT))], stdout=subprocess.PIPE,
                              stderr=subprocess.PIPE, text=True, start_new_session=True)
    try:
        assert caller.stdout.readline() == "ready\n", caller.stderr.read()
        time.sleep(delay_s)
        os.killpg(caller.pid, signal.SIGINT)
        out, err = caller.communicate(timeout=30)
    finally:
        if caller.poll() is None:
            os.killpg(caller.pid, signal.SIGKILL)
    assert caller.returncode == 130, err
    assert out.split() == ["Interrupted", str(caller.pid)], (out, err)
    deadline = time.monotonic() + 5.0
    while session_processes(caller.pid) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert not session_processes(caller.pid), "a worker outlived the interrupted caller"
    assert "Traceback" not in err, err
