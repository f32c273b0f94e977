"""Supervised processes: a silent child is ended within its bound, with
everything it started, and an interrupt ends every live one."""

import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from geomtools import processes
from geomtools.processes import Interrupted, StallBound, Supervised, end_tree, session_processes
from process_table import alive

#: A child that writes one line, then a grandchild that leaves the session
#: (setsid) and never writes, then sleeps itself.
ESCAPING = """
import os, sys, time
print("started", flush=True)
if os.fork() == 0:
    os.setsid()
    time.sleep(600)
    os._exit(0)
time.sleep(600)
"""


def test_stall_bound_is_the_larger_of_its_floor_and_its_pace():
    bound = StallBound(floor_s=30.0, pace_factor=10.0)
    assert bound.seconds(0.5) == 30.0
    assert bound.seconds(12.0) == 120.0
    assert "30 s" in bound.describe() and "10 x" in bound.describe()


@pytest.mark.parametrize("floor, factor", [(0.0, 10.0), (-1.0, 10.0), (float("nan"), 10.0), (5.0, 0.5),
                                           (5.0, float("inf"))])
def test_stall_bound_refuses_nonsense(floor, factor):
    with pytest.raises(ValueError, match="floor_s|pace_factor"):
        StallBound(floor_s=floor, pace_factor=factor)


def test_a_silent_child_is_ended_within_its_bound_with_what_it_started(tmp_path):
    proc = Supervised([sys.executable, "-c", ESCAPING], tmp_path / "log", bound=StallBound(1.0, 2.0))
    deadline = time.monotonic() + 10
    while len(session_processes(proc.pid)) < 2 and time.monotonic() < deadline:
        time.sleep(0.05)
    tree = session_processes(proc.pid)
    assert len(tree) == 2, tree  # the child and its grandchild, which left the session
    t0 = time.monotonic()
    code = proc.wait(poll_s=0.1)
    waited = time.monotonic() - t0
    assert proc.hung_after_s is not None and proc.hung_after_s >= 1.0
    assert code < 0  # ended by a signal
    assert waited < 1.0 + 2.0 + processes.TERM_GRACE_S  # the bound, a look and the grace at most
    assert not [pid for pid in tree if alive(pid)]
    assert proc not in processes.live_processes()
    assert (tmp_path / "log").read_text().startswith("started")


def test_a_child_that_keeps_writing_is_not_hung(tmp_path):
    script = "import time\nfor i in range(30):\n    print(i, flush=True)\n    time.sleep(0.1)\n"
    proc = Supervised([sys.executable, "-c", script], tmp_path / "log", bound=StallBound(1.0, 2.0))
    assert proc.wait(poll_s=0.05) == 0
    assert proc.hung_after_s is None
    assert proc.longest_silence_s < 1.0


def test_a_child_that_ignores_sigterm_is_killed(tmp_path):
    script = "import signal, time\nsignal.signal(signal.SIGTERM, signal.SIG_IGN)\nprint('x', flush=True)\ntime.sleep(600)\n"
    proc = Supervised([sys.executable, "-c", script], tmp_path / "log")
    deadline = time.monotonic() + 10
    while not (tmp_path / "log").read_text() and time.monotonic() < deadline:
        time.sleep(0.05)
    t0 = time.monotonic()
    found = end_tree(proc.pid, grace_s=0.5)
    assert proc.pid in found
    assert time.monotonic() - t0 < 3.0
    assert proc.process.wait(timeout=5) == -signal.SIGKILL


def test_a_stopped_child_is_ended_too(tmp_path):
    proc = Supervised([sys.executable, "-c", "import time; time.sleep(600)"], tmp_path / "log")
    os.kill(proc.pid, signal.SIGSTOP)
    proc.end()
    assert proc.process.returncode == -signal.SIGTERM  # SIGCONT let it hear the request


def test_an_interrupt_ends_the_child_of_a_polling_thread(tmp_path):
    """The main thread's handler raises; a worker polling its child sees the
    interrupt, ends the child and raises too."""
    proc = Supervised([sys.executable, "-c", "import time; time.sleep(600)"], tmp_path / "log")
    raised = []

    def worker():
        try:
            proc.wait(poll_s=0.05)
        except Interrupted as exc:
            raised.append(exc)

    processes.install_interrupt_handlers()
    try:
        thread = threading.Thread(target=worker)
        thread.start()
        with pytest.raises(Interrupted) as main_exc:
            os.kill(os.getpid(), signal.SIGTERM)
            time.sleep(5)  # the handler raises here
        thread.join(timeout=10)
    finally:
        processes.restore_interrupt_handlers()
    assert main_exc.value.signum == signal.SIGTERM and main_exc.value.exit_status == 143
    assert raised and raised[0].signum == signal.SIGTERM
    assert not alive(proc.pid)
    processes.install_interrupt_handlers()  # forget the interrupt for the tests after this one
    processes.restore_interrupt_handlers()


def test_a_child_does_not_outlive_a_killed_parent(tmp_path):
    """SIGKILL leaves the parent no chance to clean up: the kernel ends the child."""
    pid_file = tmp_path / "pid"
    parent = (f"import os, signal, sys, time\nsys.path.insert(0, {str(Path(processes.__file__).parents[1])!r})\n"
              "from geomtools.processes import Supervised\n"
              f"proc = Supervised([sys.executable, '-c', 'import time; time.sleep(600)'], {str(tmp_path / 'log')!r})\n"
              f"open({str(pid_file)!r}, 'w').write(str(proc.pid))\n"
              "os.kill(os.getpid(), signal.SIGKILL)\n")
    done = subprocess.run([sys.executable, "-c", parent], timeout=60)
    assert done.returncode == -signal.SIGKILL
    child = int(pid_file.read_text())
    deadline = time.monotonic() + 5
    while alive(child) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert not alive(child)
