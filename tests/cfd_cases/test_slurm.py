"""Batches of cases on a real single-node Slurm cluster: submit, status, collect,
cancel and submit again.

The cluster is started by tests/slurm_cluster.py (munged, slurmctld and
slurmd in a temporary folder, no systemd, no accounting) and runs the real
OpenFOAM cases; nothing of Slurm is mocked.  Without Slurm's daemons (CI
installs them with scripts/setup.sh) or OpenFOAM, those tests are skipped
with the install hint.  The cases are the cheapest real ones: the ci preset
with a coarse mesh and 20 iterations (about 5 s for the hemisphere, 13 s for
the plate on one core).
"""

import csv
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from slurm_cluster import INSTALL_HINT, SlurmCluster, missing_daemons

from cfd_cases.results import case_result
from cfd_cases.records import CaseStatus
from cfd_cases.runner import run_case
from cfd_cases.slurm import format_time_limit, parse_time_limit
from cfd_cases.spec import CfdCaseSpec, preset
from cfd_cases.writer import write_case
from drag_inducers.build import ShapeDesign, build_shape_set

#: A coarse mesh and a short run: the stopping rule cannot be met, the cap ends it.
#: The whole tunnel: a cut one finishes a case in about half the time, too
#: soon for the tests that cancel or kill a task while it runs.
QUICK = {"max_iterations": 20, "cd_rule_start": 5, "cd_window": 5, "cd_tolerance": 1e-12,
         "surface_level": 2, "wake_level": 2, "symmetry": "off"}
#: Same mesh, same iterations, one core: the batch's C_d must be the local runner's to this.
CD_REL_TOL = 1e-6
BATCH_TIMEOUT_S = 300

_missing = missing_daemons()
needs_cluster = pytest.mark.skipif(
    bool(_missing) or shutil.which("simpleFoam") is None,
    reason=(f"{INSTALL_HINT}; missing: {', '.join(_missing)}" if _missing
            else "OpenFOAM is not installed (scripts/setup.sh)"))


def aerotail(*args, env=None, timeout=120):
    return subprocess.run([sys.executable, "-m", "aerotail.cli", *map(str, args)], capture_output=True,
                          text=True, timeout=timeout, env=env)


def aerotail_json(*args, env=None):
    done = aerotail(*args, "--json", env=env)
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout)


def write_cases(root: Path, bodies: dict[str, tuple[str, float]]) -> list[Path]:
    """Cases named as the keys, of catalogue shapes (shape, perimeter in metres), serial."""
    cases = []
    for name, (shape, perimeter_m) in bodies.items():
        built = build_shape_set(ShapeDesign(shape, perimeter_m=perimeter_m))
        record = built.record
        spec = CfdCaseSpec(name, record["frontal_area_m2"], record["reference_length_m"],
                           mesh=preset("ci", **QUICK), preset_name="ci", n_procs=1, design=record)
        cases.append(write_case(spec, built.parts["di"], root / name))
    return cases


def wait_for(batch: Path, env: dict, until, timeout: float = BATCH_TIMEOUT_S) -> dict:
    """Poll ``aerotail cfd status`` until ``until(record)``; the last record."""
    deadline = time.monotonic() + timeout
    while True:
        record = aerotail_json("cfd", "status", batch, env=env)
        if until(record):
            return record
        if time.monotonic() > deadline:
            raise AssertionError(f"batch {batch} not there after {timeout} s: {json.dumps(record, indent=1)}")
        time.sleep(1.0)


def processes_in(folder: Path) -> list[int]:
    """Ids of the processes whose working folder is ``folder`` (OpenFOAM runs in the case)."""
    found = []
    for proc in Path("/proc").iterdir():
        if proc.name.isdigit():
            try:
                if Path(os.readlink(proc / "cwd")) == folder.resolve():
                    found.append(int(proc.name))
            except OSError:
                continue
    return found


def runner_processes(case: Path) -> list[int]:
    """Ids of the ``aerotail cfd run`` processes running ``case``."""
    found = []
    for proc in Path("/proc").iterdir():
        if proc.name.isdigit():
            try:
                words = (proc / "cmdline").read_bytes().decode(errors="replace").split("\0")
            except OSError:
                continue
            if "aerotail.cli" in words and str(case.resolve()) in words:
                found.append(int(proc.name))
    return found


def parent_of(pid: int) -> int:
    """The parent process id of ``pid``."""
    stat = Path(f"/proc/{pid}/stat").read_text()
    return int(stat.rsplit(")", 1)[1].split()[1])


def alive(pid: int) -> bool:
    """Whether ``pid`` is a process that has not ended (a zombie has)."""
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return False
    return stat.rsplit(")", 1)[1].split()[0] != "Z"


@pytest.fixture(scope="module")
def cluster():
    with SlurmCluster() as running:
        yield running


# --------------------------------------------------------------------------- without a cluster


@pytest.mark.parametrize("text, seconds", [
    ("30", 1800), ("01:30", 90), ("01:00:00", 3600), ("2-00", 172800), ("1-02:03", 93780),
    ("1-02:03:04", 93784),
])
def test_slurm_time_limits_read_as_sbatch_reads_them(text, seconds):
    assert parse_time_limit(text) == seconds
    assert parse_time_limit(format_time_limit(seconds)) == seconds


def test_dry_run_writes_one_array_task_per_case(tmp_path):
    cases = write_cases(tmp_path / "batch", {"h1": ("hemisphere", 0.12), "h2": ("hemisphere", 0.10)})
    record = aerotail_json("cfd", "submit", *cases, "--slurm", "--dry-run", "--max-parallel", "1",
                           "--ntasks-per-case", "2", "--time", "90min", "--partition", "debug")
    assert record["job_id"] is None and record["batch_dir"] == str((tmp_path / "batch").resolve())
    script = Path(record["script"]).read_text()
    for line in ("#SBATCH --array=0-1%1", "#SBATCH --ntasks=2", "#SBATCH --nodes=1", "#SBATCH --time=0-01:30:00",
                 "#SBATCH --partition=debug", "cfd run --np 2", "trap 'stopped TERM' TERM"):
        assert line in script, line
    assert script.index(str(cases[0].resolve())) < script.index(str(cases[1].resolve()))
    assert not (tmp_path / "batch" / "batch.json").exists(), "a dry run records no submission"


@pytest.mark.parametrize("args, option", [
    (["--time", "2x"], "--time"),
    (["--time", "1:2:3:4"], "--time"),
    (["--max-parallel", "0"], "--max-parallel"),
    (["--partition", "a b"], "--partition"),
    ([], "--slurm"),
])
def test_bad_submit_input_is_one_line(tmp_path, args, option):
    (case,) = write_cases(tmp_path, {"h": ("hemisphere", 0.12)})
    slurm = [] if option == "--slurm" else ["--slurm"]
    done = aerotail("cfd", "submit", case, *slurm, "--dry-run", *args)
    assert done.returncode == 2, done.stderr
    assert done.stderr.count("\n") == 1 and option in done.stderr and "Traceback" not in done.stderr


def test_status_and_collect_refuse_a_folder_that_is_no_batch(tmp_path):
    for command in ("status", "collect"):
        done = aerotail("cfd", command, tmp_path)
        assert done.returncode == 2 and "batch.json" in done.stderr and done.stderr.count("\n") == 1


# --------------------------------------------------------------------------- on the cluster


@needs_cluster
def test_a_batch_through_slurm_gives_the_local_runners_cd(cluster, tmp_path):
    # Named as rig designs so that aerotail rank's reader takes their frames from
    # the published optimisation; the bodies are a plate and a hemisphere cup.
    bodies = {"a.1": ("plate", 0.08), "b.1": ("hemisphere", 0.12), "c.1": ("plate", 0.08)}
    batch = tmp_path / "batch"
    cases = write_cases(batch, bodies)
    (cases[2] / "constant" / "triSurface" / "body.stl").write_bytes(b"")  # broken on purpose
    local = write_cases(tmp_path / "local", {k: v for k, v in bodies.items() if k != "c.1"})

    submitted = aerotail_json("cfd", "submit", *cases, "--slurm", "--max-parallel", "2", "--time", "10min",
                              env=cluster.env)
    assert submitted["job_id"].isdigit() and len(submitted["submitted"]) == 3
    assert "#SBATCH --array=0-2%2" in (batch / "submit.sbatch").read_text()
    recorded = json.loads((batch / "batch.json").read_text())
    assert recorded["cases"] == [str(c.resolve()) for c in cases]
    assert recorded["submissions"][0]["job_id"] == submitted["job_id"]

    # The local runner meanwhile, on the same cases written elsewhere.
    outcomes = [run_case(case, n_procs=1) for case in local]
    status = wait_for(batch, cluster.env, lambda r: r["complete"])
    states = {c["name"]: c for c in status["cases"]}
    assert status["scheduler"] == "slurm"
    assert states["a.1"]["state"] == "done" and states["b.1"]["state"] == "done"
    broken = states["c.1"]
    assert broken["state"] == "failed" and broken["slurm_state"] == "FAILED"
    assert "surfaceFeatureExtract" in broken["reason"] and broken["log_tail"]
    assert status["counts"] == {"pending": 0, "running": 0, "done": 2, "failed": 1}

    collected = aerotail_json("cfd", "collect", batch, env=cluster.env)
    with (batch / "results.csv").open() as handle:
        rows = {row["design"]: row for row in csv.DictReader(handle)}
    for column in ("design", "status", "cd", "cd_source", "frontal_area_m2", "iterations", "cells", "case"):
        assert column in rows["a.1"], column
    for outcome, case in zip(outcomes, local):
        assert outcome.status == "not_converged", outcome.reason
        expected = CaseStatus.from_record(case)
        reference = case_result(case)
        row = rows[case.name]
        # Measured: identical to the last digit (serial, same mesh, same 20 iterations).
        assert abs(float(row["cd"]) - reference["cd"]) <= CD_REL_TOL * abs(reference["cd"])
        assert int(row["iterations"]) == expected.iterations == 20
        assert int(row["cells"]) == reference["cells"] and row["status"] == "not_converged"
        assert row["cd_source"] == "cfd (ci preset)"
    assert rows["c.1"]["status"] == "failed" and rows["c.1"]["cd"] == ""
    assert [r["design"] for r in collected["rows"]] == ["a.1", "b.1", "c.1"]

    # The rank format is what aerotail rank reads: design, cd and its optional columns only.
    from drag_inducers.ranking.inputs import read_results_csv

    aerotail_json("cfd", "collect", batch, "--format", "rank", "--out", tmp_path / "rank.csv", env=cluster.env)
    ranked = {row.design: row for row in read_results_csv(tmp_path / "rank.csv")}
    assert ranked["a.1"].cd == pytest.approx(float(rows["a.1"]["cd"]), rel=1e-15)
    assert ranked["c.1"].status == "no_cd"

    # Where Slurm's commands are not on PATH, the status files alone decide.
    bare = {**cluster.env, "PATH": str(tmp_path / "no-slurm")}
    offline = aerotail_json("cfd", "status", batch, env=bare)
    assert offline["scheduler"] == "files"
    assert [c["state"] for c in offline["cases"]] == ["done", "done", "failed"]


@needs_cluster
def test_a_cancelled_task_fails_its_case_and_only_that_case_runs_again(cluster, tmp_path):
    batch = tmp_path / "batch"
    cases = write_cases(batch, {"p1": ("plate", 0.08), "p2": ("plate", 0.08), "p3": ("plate", 0.08)})
    job = aerotail_json("cfd", "submit", *cases, "--slurm", "--max-parallel", "2", env=cluster.env)["job_id"]
    target = cases[1]

    def meshing(record):
        entry = record["cases"][1]
        return entry["state"] == "running" and entry["step"] in ("snappyHexMesh", "checkMesh", "simpleFoam")

    wait_for(batch, cluster.env, meshing)
    cancelled = cluster.run("scancel", f"{job}_1")
    assert cancelled.returncode == 0, cancelled.stderr
    status = wait_for(batch, cluster.env, lambda r: r["complete"])
    entry = status["cases"][1]
    assert entry["state"] == "failed" and entry["slurm_state"] == "CANCELLED"
    assert "stopped by Slurm (SIGTERM" in entry["reason"]
    written = CaseStatus.from_record(target)
    assert written.state == "failed" and written.slurm["task"] == f"{job}_1"
    assert not (target / "plots").exists(), "a cancelled case has no results"
    assert not processes_in(target), "the cancelled task left processes working in its case"
    assert [c["state"] for c in status["cases"]] == ["done", "failed", "done"]

    finished = {c: (c / "status.json").stat().st_mtime_ns for c in (cases[0], cases[2])}
    again = aerotail_json("cfd", "submit", "--slurm", "--batch-dir", batch, env=cluster.env)
    assert again["submitted"] == [str(target.resolve())]
    assert sorted(again["finished"]) == sorted(str(c.resolve()) for c in finished)
    assert "#SBATCH --array=0-0" in (batch / "submit.sbatch").read_text()
    status = wait_for(batch, cluster.env, lambda r: r["complete"])
    assert [c["state"] for c in status["cases"]] == ["done", "done", "done"]
    assert status["cases"][1]["slurm_task"] == f"{again['job_id']}_0"
    for case, mtime in finished.items():
        assert (case / "status.json").stat().st_mtime_ns == mtime, f"{case.name} ran again"
    last = aerotail_json("cfd", "submit", "--slurm", "--batch-dir", batch, env=cluster.env)
    assert last["job_id"] is None and last["submitted"] == [] and len(last["finished"]) == 3


@needs_cluster
def test_a_task_killed_past_its_trap_is_reported_failed(cluster, tmp_path):
    batch = tmp_path / "batch"
    (case,) = write_cases(batch, {"p": ("plate", 0.08)})
    job = aerotail_json("cfd", "submit", case, "--slurm", env=cluster.env)["job_id"]
    wait_for(batch, cluster.env, lambda r: r["cases"][0]["step"] in ("snappyHexMesh", "checkMesh", "simpleFoam"))
    # SIGKILL to the task's shell: no trap runs, the status file still says running.
    # The runner the shell started would live on (the test cluster tracks no
    # process tree) and might finish the case before the check below; a lost
    # node takes it too.  It is frozen first (were it killed first, the shell
    # would see it end and mark the case failed), then killed after the
    # shell, with the OpenFOAM it left.
    runners = runner_processes(case)
    assert runners, "the task's runner was not found"
    shells = {parent_of(pid) for pid in runners}
    for pid in runners:
        os.kill(pid, signal.SIGSTOP)
    killed = cluster.run("scancel", "--batch", "--signal=KILL", f"{job}_0")
    assert killed.returncode == 0, killed.stderr
    deadline = time.monotonic() + 60
    while any(alive(pid) for pid in shells):
        assert time.monotonic() < deadline, "the task's shell outlived its SIGKILL by a minute"
        time.sleep(0.1)
    for pid in runners + processes_in(case):
        os.kill(pid, signal.SIGKILL)
    status = wait_for(batch, cluster.env, lambda r: r["complete"])
    entry = status["cases"][0]
    assert CaseStatus.from_record(case).state == "running"
    assert entry["state"] == "failed" and "no longer alive" in entry["reason"]
    plan = aerotail_json("cfd", "submit", "--slurm", "--batch-dir", batch, "--dry-run", env=cluster.env)
    assert plan["submitted"] == [str(case.resolve())], "a lost case is resubmittable"


SLURM_STUDY = """
name = "study on slurm"

[[design]]
name = "e2"
ribs = 5
film = "dome"
style = 2

[cfd]
executor = "slurm"
np = 1
max_parallel = 1
time = "10min"
set = { max_iterations = 20, cd_rule_start = 5, cd_window = 5, cd_tolerance = 1e-12, surface_level = 2, wake_level = 2 }

[prints]
run = false
"""


@needs_cluster
def test_a_study_with_the_slurm_executor_submits_and_reads_back(cluster, tmp_path, monkeypatch):
    from aerotail.study import run_study
    from aerotail.studyfile import load_study

    for key, value in cluster.env.items():
        monkeypatch.setenv(key, value)
    study = tmp_path / "study.toml"
    study.write_text(SLURM_STUDY)
    spec = load_study(study)
    out = tmp_path / "out"
    first = run_study(spec, out, preview=False)
    # The study returns at once: the case is on the cluster, listed, not ranked.
    case = first["cfd"]["cases"][0]
    assert first["cfd"]["slurm"]["job_id"].isdigit()
    assert case["status"] in ("submitted", "running")
    assert first["ranking"]["rows"][0]["rank"] is None
    assert any("on Slurm" in w for w in first["warnings"])
    wait_for(out / "cases", cluster.env, lambda r: r["complete"])
    second = run_study(spec, out, preview=False)
    case = second["cfd"]["cases"][0]
    assert case["status"] == "not_converged" and case["cd"] > 0     # 20 iterations, by design
    assert second["cfd"]["slurm"]["submitted"] == []                # finished: not run twice
    assert second["ranking"]["rows"][0]["rank"] == 1
    assert second["ranking"]["rows"][0]["cd_source"].startswith("cfd (ci preset")


SLURM_TAIL_STUDY = """
name = "tail study on slurm"

[[design]]
name = "a1"
ribs = 2
film = "semi-cylinder"
arch = "short"
style = 1

[cfd]
executor = "slurm"
mode = "tail"
np = 1
max_parallel = 1
time = "10min"
[cfd.set]
max_iterations = 30
cd_rule_start = 5
cd_window = 5
cd_tolerance = 1e-12
base_cells_per_length = 1.5
wake_level = 2

[prints]
run = false
"""


@needs_cluster
def test_a_tail_study_with_the_slurm_executor_submits_and_reads_back(cluster, tmp_path, monkeypatch):
    """Tail cases go to Slurm as the uniform ones do, in their own batch
    (``tail-cases/``), and a later run reads them back, ranks them and draws
    their pictures."""
    from aerotail.study import run_study
    from aerotail.studyfile import load_study

    for key, value in cluster.env.items():
        monkeypatch.setenv(key, value)
    study = tmp_path / "study.toml"
    study.write_text(SLURM_TAIL_STUDY)
    spec = load_study(study)
    out = tmp_path / "out"
    first = run_study(spec, out, preview=False)
    case = first["cfd"]["tail_cases"][0]
    assert first["cfd"]["tail_slurm"]["job_id"].isdigit() and first["cfd"]["tail_slurm"]["batch_dir"] == "tail-cases"
    assert case["status"] in ("submitted", "running") and case["torque_Nm"] is None
    assert (out / "tail-cases" / "batch.json").is_file() and "slurm" not in first["cfd"]
    assert first["ranking"]["rows"][0]["tau_cfd_Nm"] is None
    assert any("tail case a1" in w and "on Slurm" in w for w in first["warnings"])
    deadline = time.monotonic() + 300
    while CaseStatus.from_record(out / "tail-cases" / "a1").state not in ("converged", "not_converged", "failed"):
        assert time.monotonic() < deadline, "the tail case did not finish on Slurm in 5 minutes"
        time.sleep(1.0)
    second = run_study(spec, out, preview=False)
    case = second["cfd"]["tail_cases"][0]
    assert case["status"] == "not_converged" and case["torque_Nm"] > 0     # 30 iterations, by design
    assert second["cfd"]["tail_slurm"]["submitted"] == []                  # finished: not run twice
    assert len(case["pictures"]) == 2 and all((out / rel).is_file() for rel in case["pictures"])
    assert second["ranking"]["rows"][0]["tau_cfd_Nm"] == case["torque_Nm"]
