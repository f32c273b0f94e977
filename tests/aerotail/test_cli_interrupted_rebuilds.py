"""Real signals sent to a real ``aerotail`` process while it rebuilds an output folder.

Each try copies an earlier run's folder into place and starts the console
script ``aerotail`` over it in a session of its own, then signals it the
way a user or a batch system does: SIGINT to its process group (a
terminal's Ctrl-C), SIGTERM to the process itself (Slurm, systemd), SIGKILL
(the OOM killer, a node going down).  Afterwards the folder must hold one
run whole, the earlier one or the new one, byte for byte against a
reference build of each: a mix of two runs, or half of one, fails.  An
interrupt that is honoured exits 128 + the signal's number (130, 143) with
one line ``aerotail: error: interrupted ...`` and leaves nothing beside the
folder; a kill may leave one hidden folder beside it, which the next run
clears away.

The moments are taken two ways: right after the run has written its first
(or n-th) new file, found by polling the folder and any hidden folder
beside it, and at a sweep of delays across the whole run.
"""

import filecmp
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
AEROTAIL = Path(sys.executable).with_name("aerotail")

#: A DI rebuilt with one rib more: every file of the set differs between the two.
DI_OLD = ["di", "build", "--ribs", "3", "--rim", "1cm", "--film", "dome"]
DI_NEW = ["di", "build", "--ribs", "4", "--rim", "1cm", "--film", "dome"]
#: A small elliptical pair rebuilt with two teeth more.
GEARS_OLD = ["gears", "build", "--ellipse", "0.2", "--centre-distance", "3cm", "--teeth", "12",
             "--pressure-angle", "20deg", "--no-pictures"]
GEARS_NEW = [*GEARS_OLD[:-4], "14", *GEARS_OLD[-3:]]

#: Longest any one try may take, seconds.
TRY_TIMEOUT_S = 120.0

EXIT_STATUS = {signal.SIGINT: 130, signal.SIGTERM: 143, signal.SIGKILL: -signal.SIGKILL}


def _env() -> dict:
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT), env.get("PYTHONPATH", "")]).rstrip(os.pathsep)
    return env


def start(args, out: Path) -> subprocess.Popen:
    """``aerotail ARGS --out OUT`` in a session of its own (as a shell starts a job)."""
    assert AEROTAIL.is_file(), f"no console script {AEROTAIL}: install the package (pip install -e .)"
    return subprocess.Popen([str(AEROTAIL), *args, "--out", str(out)], cwd=ROOT, env=_env(),
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                            start_new_session=True)


def running(proc: subprocess.Popen) -> bool:
    """The process has not ended (a zombie not yet reaped counts as ended)."""
    return os.waitid(os.P_PID, proc.pid, os.WEXITED | os.WNOHANG | os.WNOWAIT) is None


def send(proc: subprocess.Popen, signum: int) -> None:
    """SIGINT and SIGKILL to the process group, as a terminal and a killer do; SIGTERM to the process."""
    if signum == signal.SIGTERM:
        os.kill(proc.pid, signum)
    else:
        os.killpg(proc.pid, signum)


def finish(proc: subprocess.Popen) -> tuple[int, str]:
    try:
        _, err = proc.communicate(timeout=TRY_TIMEOUT_S)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.communicate()
        pytest.fail(f"aerotail did not end within {TRY_TIMEOUT_S:g} s of the signal")
    return proc.returncode, err


def build_reference(args, out: Path) -> tuple[Path, float]:
    """A run from scratch into ``out``, and how long it took (seconds)."""
    began = time.monotonic()
    proc = start(args, out)
    status, err = finish(proc)
    assert status == 0, err
    return out, time.monotonic() - began


def lay_out_old(reference: Path, out: Path) -> None:
    """Put a copy of the earlier run at ``out`` (replacing whatever is there)."""
    if out.exists():
        shutil.rmtree(out)
    shutil.copytree(reference, out)


def finished_files(out: Path) -> set[tuple[str, int]]:
    """(path, mtime in ns) of every finished file in ``out`` and in the hidden folders beside it."""
    folders = [out] + [p for p in out.parent.iterdir() if p.name.startswith(".") and p.is_dir()]
    found = set()
    for folder in folders:
        try:
            entries = list(os.scandir(folder))
        except FileNotFoundError:  # renamed or removed while looked at
            continue
        for entry in entries:
            try:
                if not entry.name.startswith(".") and entry.is_file(follow_symlinks=False):
                    found.add((entry.path, entry.stat(follow_symlinks=False).st_mtime_ns))
            except FileNotFoundError:
                continue
    return found


def wait_for_new_files(proc: subprocess.Popen, out: Path, before: set, count: int) -> bool:
    """Poll until the run has written ``count`` files not in ``before``; False if it ended first."""
    deadline = time.monotonic() + TRY_TIMEOUT_S
    while running(proc) and time.monotonic() < deadline:
        if len(finished_files(out) - before) >= count:
            return True
        time.sleep(0.002)
    return False


def which_run(out: Path, references: dict[str, Path]) -> str:
    """The reference run that ``out`` holds whole, byte for byte; fails naming the mix otherwise."""
    names = sorted(os.listdir(out))
    for label, reference in references.items():
        if names == sorted(os.listdir(reference)) and all(
                filecmp.cmp(out / name, reference / name, shallow=False) for name in names):
            return label
    origin = {}
    for name in names:
        same = [label for label, ref in references.items()
                if (ref / name).is_file() and filecmp.cmp(out / name, ref / name, shallow=False)]
        origin[name] = "+".join(same) or "neither"
    missing = {label: sorted(set(os.listdir(ref)) - set(names)) for label, ref in references.items()}
    pytest.fail(f"{out} holds no one run whole: file -> the run it matches {origin}; "
                f"missing against each run {missing}")


def hidden_beside(out: Path) -> list[str]:
    return sorted(p.name for p in out.parent.iterdir() if p.name.startswith("."))


def interrupted_line(err: str) -> bool:
    """stderr ends with the one error line of an interrupt (progress lines may come before it)."""
    lines = [line for line in err.splitlines() if line.strip()]
    errors = [line for line in lines if line.startswith("aerotail: error:")]
    return ("Traceback" not in err and len(errors) == 1 and lines[-1] == errors[0]
            and errors[0].startswith("aerotail: error: interrupted"))


def assert_honoured(status: int, err: str, signum: int) -> None:
    """The exit status of the signal and, for an interrupt, its one error line."""
    assert status == EXIT_STATUS[signum], f"exit status {status} after {signum.name}: {err}"
    if signum != signal.SIGKILL:
        assert interrupted_line(err), err


class References(dict):
    """Label -> folder of each reference run, the earlier one first."""

    #: How long the new run took from scratch, seconds.
    new_seconds: float


@pytest.fixture(scope="module")
def di_runs(tmp_path_factory) -> References:
    root = tmp_path_factory.mktemp("di_references")
    old, _ = build_reference(DI_OLD, root / "old")
    new, seconds = build_reference(DI_NEW, root / "new")
    refs = References({"old (3 ribs)": old, "new (4 ribs)": new})
    refs.new_seconds = seconds
    assert sorted(os.listdir(old)) == sorted(os.listdir(new))
    same = [n for n in os.listdir(old) if filecmp.cmp(old / n, new / n, shallow=False)]
    assert same == [], f"files the two runs share, so a mix of them would go unseen: {same}"
    return refs


@pytest.fixture(scope="module")
def gear_runs(tmp_path_factory) -> dict[str, Path]:
    root = tmp_path_factory.mktemp("gear_references")
    refs = {"old (12 teeth)": build_reference(GEARS_OLD, root / "old")[0],
            "new (14 teeth)": build_reference(GEARS_NEW, root / "new")[0]}
    old, new = refs.values()
    assert sorted(os.listdir(old)) == sorted(os.listdir(new))
    for name in ("driving_profile.csv", "driven_profile.csv", "driving.stl", "driven.stl", "mesh_check.json"):
        assert not filecmp.cmp(old / name, new / name, shallow=False), name
    return refs


def interrupt_after_files(args, references, out, signum, count) -> tuple[str, int, str]:
    """Rebuild over the earlier run, signal right after ``count`` new files; the run the folder holds."""
    old = next(iter(references.values()))
    lay_out_old(old, out)
    before = finished_files(out)  # a killed try's hidden folder included
    proc = start(args, out)
    wrote = wait_for_new_files(proc, out, before, count)
    if not wrote:
        status, err = finish(proc)
        pytest.fail(f"the run ended (status {status}) before writing {count} new files: {err}")
    send(proc, signum)
    status, err = finish(proc)
    return which_run(out, references), status, err


def interrupted_rebuilds(args, references, out, tries) -> None:
    """Rebuild over the earlier run, signalling each try after its count of new files.

    Tries follow one another in the same folder, so that what a killed try
    leaves is what the next one finds; a last run goes uninterrupted.
    """
    old_label, new_label = references
    for signum, count in tries:
        held, status, err = interrupt_after_files(args, references, out, signum, count)
        assert_honoured(status, err, signum)
        # Interrupted, the run keeps nothing of its own; killed, it had no say.
        assert held == old_label, (signum.name, count)
        if signum == signal.SIGKILL:
            assert len(hidden_beside(out)) <= 1, hidden_beside(out)
        else:  # and what an earlier try left is gone too
            assert hidden_beside(out) == [], (signum.name, count)
    # The next whole run clears what a killed one left and replaces the folder whole.
    status, err = finish(start(args, out))
    assert status == 0, err
    assert which_run(out, references) == new_label
    assert hidden_beside(out) == []


def test_di_build_over_an_earlier_set_is_never_a_mix(di_runs, tmp_path):
    out = tmp_path / "runs" / "F"
    out.parent.mkdir()
    interrupted_rebuilds(DI_NEW, di_runs, out, [(signal.SIGKILL, 1), (signal.SIGINT, 1), (signal.SIGTERM, 3),
                                                (signal.SIGKILL, 5)])


def test_di_build_honours_ctrl_c_at_every_moment(di_runs, tmp_path):
    out = tmp_path / "runs" / "F"
    out.parent.mkdir()
    # From 0.2 s to 80 % of an uninterrupted build (some 3 s on an idle machine, the start-up
    # included): module imports, geometry, the STLs, VTK's loading and the preview, the swap.
    # The build is timed again here, beside the sweep: the module's first one runs cold (its
    # imports not yet in the page cache) and under whatever the other worker was doing then,
    # and once took 7.4 s where the sweep's builds ended within 5.3 s.
    lay_out_old(next(iter(di_runs.values())), out)
    _, seconds = build_reference(DI_NEW, out)
    span = 0.8 * seconds
    delays = [round(0.2 + (span - 0.2) * i / 9, 2) for i in range(10)]
    during, after = {}, {}
    for delay in delays:
        lay_out_old(next(iter(di_runs.values())), out)
        proc = start(DI_NEW, out)
        time.sleep(delay)
        if not running(proc):
            after[delay] = ("ended first", finish(proc)[0], which_run(out, di_runs))
            continue
        send(proc, signal.SIGINT)
        status, err = finish(proc)
        outcome = (status, interrupted_line(err), which_run(out, di_runs), hidden_beside(out),
                   err.strip().splitlines()[-1:])
        if status == -signal.SIGINT and not err.strip() and outcome[2] == "new (4 ribs)":
            # The new run in place and not a word: the command had finished, and the
            # interpreter, ending, had given SIGINT back its default (death).
            after[delay] = outcome
        else:
            during[delay] = outcome
    assert len(during) >= 7, (during, after)  # the sweep lies inside the run, or it tests nothing
    lost = {d: o for d, o in during.items() if o[0] != 130 or not o[1]}
    assert lost == {}, f"interrupts not honoured (delay s -> outcome): {lost}"
    # Whatever the moment, one run whole (which_run) and nothing left beside it.
    assert all(o[3] == [] for o in during.values()), during


def test_gears_build_over_an_earlier_pair_is_never_a_mix(gear_runs, tmp_path):
    out = tmp_path / "runs" / "F"
    out.parent.mkdir()
    # The first file, pitch_curves.csv, is the same for both runs (the teeth do not change the
    # ratio): signalled after the second (a tooth profile) and the fourth (driving.stl).
    interrupted_rebuilds(GEARS_NEW, gear_runs, out, [(signal.SIGKILL, 2), (signal.SIGINT, 2),
                                                     (signal.SIGTERM, 4)])
