"""The search's storage, resume and workers, on a toy objective (no CFD).

A worker process runs a search whose trials sleep, is killed with SIGKILL
in the middle of one, and the search is resumed here: the trial it was
running is recorded as interrupted and run again with the same variables,
and the budget ends with exactly the trials asked for.
"""

import json
import os
import signal
import subprocess
import sys
import textwrap
import time

import pytest
from optuna.trial import TrialState

from design_search.optimiser import JOURNAL_FILE, Direction, Sampler, Search, SearchError, TrialOutcome

SIGNATURE = {"kind": "toy", "x": [0, 1]}


def _toy(trial):
    x = trial.suggest_float("x", 0.0, 1.0)
    kind = trial.suggest_categorical("kind", ["a", "b"])
    return TrialOutcome(((x - 0.3) ** 2 + (0.0 if kind == "a" else 0.5),), attrs={"fidelity": "toy"})


def _search(folder, **kwargs):
    return Search(folder, SIGNATURE, [Direction.MINIMISE], sampler=Sampler.TPE, seed=1, **kwargs)


def test_a_budget_ends_with_exactly_its_trials_and_a_second_run_resumes_to_a_larger_one(tmp_path):
    search = _search(tmp_path)
    search.run(6, _toy, jobs=2)
    assert search.counted() == 6 and len(search.records()) == 6
    again = _search(tmp_path)
    again.run(6, _toy, jobs=2)
    assert again.counted() == 6  # nothing more to do
    again.run(9, _toy, jobs=2)
    records = again.records()
    assert [r.number for r in records] == list(range(9))
    assert all(r.status == "complete" and r.counted and r.attrs["fidelity"] == "toy" for r in records)
    assert all(r.seconds is not None and r.seconds >= 0 for r in records)


def test_failed_and_pruned_trials_count_and_keep_their_reasons(tmp_path):
    outcomes = iter([TrialOutcome(None, reason="the body does not mesh"), TrialOutcome(None, pruned=True),
                     TrialOutcome((float("nan"),)), TrialOutcome((1.0,))])

    def objective(trial):
        trial.suggest_float("x", 0.0, 1.0)
        return next(outcomes)

    search = _search(tmp_path)
    search.run(4, objective)
    records = search.records()
    assert [r.status for r in records] == ["failed", "pruned", "failed", "complete"]
    assert records[0].attrs["reason"] == "the body does not mesh"
    assert "not 1 finite number" in records[2].attrs["reason"]
    assert all(r.counted for r in records)


WORKER = textwrap.dedent("""
    import sys, time
    sys.path.insert(0, {root!r})
    from design_search.optimiser import Direction, Sampler, Search, TrialOutcome

    def slow(trial):
        x = trial.suggest_float("x", 0.0, 1.0)
        kind = trial.suggest_categorical("kind", ["a", "b"])
        if trial.number == 2:
            print("sleeping", trial.number, flush=True)
            time.sleep(600)
        return TrialOutcome(((x - 0.3) ** 2,), attrs={{"fidelity": "toy"}})

    Search({folder!r}, {signature!r}, [Direction.MINIMISE], sampler=Sampler.TPE, seed=1).run(5, slow)
""")


def test_a_search_killed_mid_trial_resumes_without_losing_or_double_counting_a_trial(tmp_path):
    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    script = WORKER.format(root=root, folder=str(tmp_path), signature=SIGNATURE)
    worker = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, text=True)
    try:
        line = worker.stdout.readline()
        assert line.startswith("sleeping 2"), line
    finally:
        worker.send_signal(signal.SIGKILL)
        worker.wait(30)
    killed = _search(tmp_path)
    running = [r for r in killed.records() if r.status == "running"]
    assert [r.number for r in running] == [2]
    params = running[0].params
    killed.run(5, _toy)
    records = killed.records()
    # Trials 0 and 1 finished before the kill; 2 was interrupted and ran again
    # (as trial 3, the same variables); 4 and 5 made the budget of five.
    assert records[2].status == "failed" and not records[2].counted
    assert "stopped before the trial ended" in records[2].attrs["interrupted"]
    retry = [r for r in records if r.attrs.get("retry_of") == 2]
    assert len(retry) == 1 and retry[0].params == params and retry[0].status == "complete"
    assert sum(r.counted for r in records) == 5 and len(records) == 6
    assert [r.status for r in records].count("complete") == 5


def test_a_torn_last_line_of_the_journal_is_cut_back_to_the_last_whole_record(tmp_path):
    search = _search(tmp_path)
    search.run(3, _toy)
    journal = tmp_path / JOURNAL_FILE
    whole = journal.read_bytes()
    journal.write_bytes(whole + b'{"op_code": 5, "worker_id": "x", "trial_id": 0, "sta')
    resumed = _search(tmp_path)
    mended = journal.read_bytes()
    assert mended.startswith(whole) and b'"sta' not in mended[len(whole):]
    assert all(json.loads(line) for line in mended.splitlines())
    resumed.run(4, _toy)
    assert resumed.counted() == 4


def test_a_folder_of_another_search_is_refused_naming_what_differs(tmp_path):
    _search(tmp_path).run(1, _toy)
    with pytest.raises(SearchError, match=r"holds another search \(x: \[0, 1\] there, \[0, 2\] now\)"):
        Search(tmp_path, {"kind": "toy", "x": [0, 2]}, [Direction.MINIMISE])
    with pytest.raises(SearchError, match="other objectives"):
        Search(tmp_path, SIGNATURE, [Direction.MINIMISE, Direction.MAXIMISE])


def test_a_corrupt_journal_and_an_unknown_storage_are_refused(tmp_path):
    (tmp_path / JOURNAL_FILE).write_text('{"op_code": 0, "worker_id": "w"\nnot json at all\n')
    with pytest.raises(SearchError, match="does not read back as a search"):
        _search(tmp_path)
    with pytest.raises(SearchError, match="is not a database URL"):
        _search(tmp_path / "other", storage="ftp://example.org/db")


def test_an_sqlite_database_holds_a_search_as_the_journal_does(tmp_path):
    url = f"sqlite:///{tmp_path / 'search.db'}"
    search = _search(tmp_path / "out", storage=url)
    search.run(3, _toy)
    assert not (tmp_path / "out" / JOURNAL_FILE).exists()
    assert _search(tmp_path / "out", storage=url).counted() == 3


def test_a_trial_interrupted_in_this_process_runs_again_on_resume(tmp_path):
    def interrupted(trial):
        trial.suggest_float("x", 0.0, 1.0)
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        _search(tmp_path).run(2, interrupted)
    search = _search(tmp_path)
    records = search.records()
    assert records[0].status == "failed" and not records[0].counted
    assert records[1].status == "waiting" and records[1].attrs["retry_of"] == 0
    search.run(2, _toy)
    done = search.records()
    assert done[1].status == "complete" and done[1].params["x"] == records[0].params["x"]
    assert search.counted() == 2


def test_a_remote_worker_is_judged_by_its_heartbeat(tmp_path):
    search = _search(tmp_path)
    trial = search.study.ask()
    trial.suggest_float("x", 0.0, 1.0)
    trial.set_user_attr("worker", {"host": "another-node", "boot": "b", "pid": 1, "started": 1})
    trial.set_user_attr("heartbeat", time.time())
    assert search.recover() == []  # beating: alive
    trial.set_user_attr("heartbeat", time.time() - 3600)
    assert search.recover() == [0]
    frozen = search.records()[0]
    assert frozen.status == "failed" and "another-node" in frozen.attrs["interrupted"]
    assert json.dumps(frozen.attrs)  # every attribute is plain data
    assert search.study.trials[1].state is TrialState.WAITING
