"""Stages run after what they need, those alongside in threads beside the main chain."""

import threading
from dataclasses import dataclass

import pytest

from aerotail.stages.common import Stage, StageInputs
from aerotail.stages.graph import run_stages
from aerotail.studyfile import default_study


@dataclass(frozen=True)
class Done:
    value: object

    def to_record(self):
        return self.value

    def warnings(self):
        return []


@pytest.fixture
def inputs(tmp_path):
    return StageInputs(default_study(), tmp_path, preview=False)


def test_an_alongside_stage_runs_while_the_main_chain_waits_for_it_to_start(inputs):
    beside_started = threading.Event()

    def main(_inputs):
        # Were the stages run one after the other, this would wait in vain.
        assert beside_started.wait(10), "the alongside stage did not start beside the main chain"
        return Done("main")

    def beside(_inputs):
        beside_started.set()
        return Done("beside")

    stages = (Stage("main", "main", main), Stage("beside", "beside", beside, alongside=True))
    results, times = run_stages(stages, inputs)
    assert [r.value for r in results.values()] == ["main", "beside"]
    assert list(results) == ["main", "beside"]
    assert times["beside"].alongside and not times["main"].alongside
    assert times["main"].use.wall_s >= 0 and times["beside"].to_record()["alongside"] is True


def test_a_stage_gets_the_results_it_needs_in_order(inputs):
    seen = []

    def first(_inputs):
        return Done(1)

    def second(_inputs, a):
        return Done(a.value + 1)

    def last(_inputs, b, a):
        seen.append((b.value, a.value))
        return Done(b.value * 10 + a.value)

    stages = (Stage("a", "a", first), Stage("b", "b", second, needs=("a",), alongside=True),
              Stage("c", "c", last, needs=("b", "a")))
    results, _ = run_stages(stages, inputs)
    assert seen == [(2, 1)] and results["c"].value == 21


def test_a_failing_stage_fails_the_run_and_those_waiting_for_it(inputs):
    ran = []

    def broken(_inputs):
        raise RuntimeError("frames refused")

    def later(_inputs, _broken):
        ran.append("later")
        return Done(None)

    stages = (Stage("a", "a", broken), Stage("b", "b", later, needs=("a",), alongside=True))
    with pytest.raises(RuntimeError, match="frames refused"):
        run_stages(stages, inputs)
    assert ran == []


def test_a_stage_needing_a_later_one_is_refused(inputs):
    stages = (Stage("a", "a", lambda i, b: Done(None), needs=("b",)), Stage("b", "b", lambda i: Done(None)))
    with pytest.raises(ValueError, match="stage 'a' needs b, which must come before it"):
        run_stages(stages, inputs)


def test_a_stage_after_another_waits_for_it_without_its_result(inputs):
    order = []

    def first(_inputs):
        order.append("first")
        return Done(1)

    def later(_inputs):
        order.append("later")
        return Done(2)

    stages = (Stage("a", "a", first), Stage("b", "b", later, alongside=True, after=("a",)))
    results, _ = run_stages(stages, inputs)
    assert order == ["first", "later"] and results["b"].value == 2
