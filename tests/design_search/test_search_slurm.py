"""``aerotail di search --executor slurm`` on the real single-node Slurm cluster of the suite.

The workers are a job array sharing the search's journal; they run real
(tiny) tail cases.  Then the same command without the executor reads back
what they did: a budget they filled is not run again, and the trial of a
worker Slurm stopped is run again, once.
"""

import json
import shutil
import subprocess
import sys
import time

import pytest
from slurm_cluster import INSTALL_HINT, SlurmCluster, missing_daemons

from design_search.di_search import DISearch, open_search
from search_cases import TINY, tiny_settings

_missing = missing_daemons()
needs_cluster = pytest.mark.skipif(
    bool(_missing) or shutil.which("simpleFoam") is None,
    reason=(f"{INSTALL_HINT}; missing: {', '.join(_missing)}" if _missing
            else "OpenFOAM is not installed (scripts/setup.sh)"))
TIMEOUT_S = 300


@pytest.fixture(scope="module")
def cluster():
    with SlurmCluster() as running:
        yield running


def _aerotail(args, env, timeout=TIMEOUT_S):
    return subprocess.run([sys.executable, "-m", "aerotail.cli", *args], capture_output=True, text=True,
                          timeout=timeout, env=env)


def _search(out, trials, *extra):
    return ["di", "search", "--out", str(out), "--trials", str(trials), "--seed", "11", *TINY, *extra]


def _wait_until_gone(cluster, job: str) -> None:
    deadline = time.monotonic() + TIMEOUT_S
    while True:
        queue = cluster.run("squeue", "-h", "-j", job, "-o", "%i %T")
        if queue.returncode == 0 and not queue.stdout.strip():
            return
        assert time.monotonic() < deadline, f"job {job} still queued after {TIMEOUT_S} s: {queue.stdout}"
        time.sleep(0.5)


def _records(out):
    return open_search(DISearch(settings=tiny_settings(), seed=11), out).records()


@needs_cluster
def test_slurm_workers_fill_the_budget_and_the_read_back_runs_nothing_more(cluster, tmp_path):
    out = tmp_path / "search"
    submitted = _aerotail([*_search(out, 3, "--executor", "slurm", "--workers", "2"), "--json"], cluster.env)
    assert submitted.returncode == 0, submitted.stderr
    job = json.loads(submitted.stdout)["job_id"]
    assert "#SBATCH --array=0-1" in (out / "search-workers.sbatch").read_text()
    _wait_until_gone(cluster, job)
    before = _records(out)
    assert sum(r.counted for r in before) == 3, [(r.number, r.status, r.attrs.get("reason")) for r in before]
    workers = {r.attrs["worker"]["pid"] for r in before}
    assert all(r.attrs["worker"]["host"] for r in before) and len(workers) >= 1
    logs = sorted((out / "slurm-logs").glob(f"{job}_*.out"))
    assert len(logs) == 2 and all("search worker" in log.read_text() for log in logs)

    again = _aerotail([*_search(out, 3, "--no-confirm"), "--json"], cluster.env)
    assert again.returncode == 0, again.stderr
    after = _records(out)
    assert [r.number for r in after] == [r.number for r in before], "the read-back ran trials of its own"
    assert (out / "trials.csv").is_file() and (out / "best" / "design.json").is_file()


@needs_cluster
def test_a_worker_slurm_stops_leaves_its_trial_to_run_again(cluster, tmp_path):
    out = tmp_path / "search"
    submitted = _aerotail([*_search(out, 3, "--executor", "slurm", "--workers", "1"), "--json"], cluster.env)
    assert submitted.returncode == 0, submitted.stderr
    job = json.loads(submitted.stdout)["job_id"]
    solver_log = out / "trials" / "0001" / "tail-case" / "log.simpleFoam"
    deadline = time.monotonic() + TIMEOUT_S
    while not (solver_log.is_file() and "Time = 3" in solver_log.read_text(errors="replace")):
        assert time.monotonic() < deadline, "the worker never reached trial 1's solver"
        time.sleep(0.1)
    cancelled = cluster.run("scancel", job)
    assert cancelled.returncode == 0, cancelled.stderr
    _wait_until_gone(cluster, job)
    stopped = {r.number: r for r in _records(out)}
    assert stopped[1].status == "failed" and not stopped[1].counted
    assert "interrupt" in stopped[1].attrs["interrupted"]
    assert [r for r in stopped.values() if r.attrs.get("retry_of") == 1][0].status == "waiting"

    again = _aerotail([*_search(out, 3, "--no-confirm", "--jobs", "1"), "--json"], cluster.env)
    assert again.returncode == 0, again.stderr
    done = _records(out)
    retries = [r for r in done if r.attrs.get("retry_of") == 1]
    assert len(retries) == 1 and retries[0].status in ("complete", "failed") and retries[0].counted
    assert retries[0].params == stopped[1].params
    assert sum(r.counted for r in done) == 3
