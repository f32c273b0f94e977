"""The core pool, the side-by-side runner and the CPU meter."""

import subprocess
import sys
import threading
import time

import pytest

from geomtools.cores import CorePool, CpuMeter, machine_cores, side_by_side


def test_a_pool_hands_out_its_cores_and_takes_them_back():
    pool = CorePool(3)
    assert pool.take(2) == 2 and pool.free == 1
    pool.give(2)
    assert pool.free == 3
    with pool.held(3):
        assert pool.free == 0
    assert pool.free == 3


@pytest.mark.parametrize("n", [0, 4])
def test_a_pool_refuses_to_hand_out_what_it_cannot(n):
    with pytest.raises(ValueError, match=f"cannot take {n} of a pool of 3 cores"):
        CorePool(3).take(n)


def test_a_pool_of_no_cores_is_refused():
    with pytest.raises(ValueError, match="at least one core"):
        CorePool(0)


def test_the_default_pool_is_the_machine():
    assert CorePool().cores == machine_cores() >= 1


def test_a_waiting_taker_is_woken_when_cores_come_back():
    pool = CorePool(1)
    pool.take(1)
    got = []
    waiter = threading.Thread(target=lambda: got.append(pool.take(1)))
    waiter.start()
    time.sleep(0.3)
    assert got == []  # still waiting: the one core is held
    pool.give(1)
    waiter.join(5)
    assert got == [1] and pool.free == 0


def test_more_cores_go_only_to_no_one_else_waiting():
    pool = CorePool(4)
    pool.take(1)
    assert pool.take_more(2) == 2 and pool.free == 1
    assert pool.take_more(5) == 1 and pool.free == 0
    pool.give(4)
    pool.take(4)
    waiter = threading.Thread(target=pool.take, args=(1,))
    waiter.start()
    time.sleep(0.3)
    pool.give(1)  # the waiter takes it, and take_more must not get in first while it waits
    waiter.join(5)
    assert pool.free == 0
    pool.give(2)
    assert pool.take_more(1) == 1


def test_side_by_side_keeps_the_order_and_runs_at_most_workers_at_once():
    running, most = [0], [0]
    lock = threading.Lock()

    def work(item):
        with lock:
            running[0] += 1
            most[0] = max(most[0], running[0])
        time.sleep(0.05 * (5 - item))
        with lock:
            running[0] -= 1
        return item * 10

    finished = []
    out = side_by_side(range(5), work, workers=2, on_done=lambda item, result: finished.append(item))
    assert out == [0, 10, 20, 30, 40]
    assert most[0] == 2
    assert sorted(finished) == [0, 1, 2, 3, 4]


def test_side_by_side_raises_the_first_failure_and_starts_nothing_after_it():
    started = []

    def work(item):
        started.append(item)
        if item == 1:
            raise RuntimeError("item 1 failed")
        time.sleep(0.2)
        return item

    with pytest.raises(RuntimeError, match="item 1 failed"):
        side_by_side(range(20), work, workers=2)
    assert len(started) < 20


def test_side_by_side_of_nothing_is_nothing():
    assert side_by_side([], lambda item: item, workers=2) == []


def test_the_meter_counts_the_cpu_of_a_program_waited_for():
    meter = CpuMeter(cores=2)
    subprocess.run([sys.executable, "-c", "import time\nt = time.process_time()\n"
                    "while time.process_time() - t < 0.5: pass"], check=True)
    use = meter.stop()
    assert use.cpu_s >= 0.45
    assert use.wall_s >= 0.45
    # One program on one core of two: never above half, whatever the machine's load.
    assert use.utilisation == use.cpu_s / (use.wall_s * 2)
    assert use.utilisation <= 0.5 + 0.05
    assert use.to_record()["cores"] == 2
