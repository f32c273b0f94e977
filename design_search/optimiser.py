"""A design search kept in a storage that outlives the process: Optuna behind one small interface.

:class:`Search` opens (or resumes) one Optuna study in an output folder and
runs trials on it, a few at a time, until a budget of trials has finished.
What it adds to Optuna is what a search of CFD trials needs and Optuna
leaves to its user:

- **Storage.**  By default a journal file in the folder
  (:data:`JOURNAL_FILE`), locked with ``flock`` (the kernel drops the lock of
  a killed process, so a search killed while writing never leaves a lock for
  the next one to wait on), and cut back to its last whole record when a
  kill tore the last line.  A database URL (``sqlite:///...``,
  ``postgresql://...``) takes its place for a search shared by many machines.
- **Resume.**  Running the same search on the same folder carries on: a
  trial whose worker died (``SIGKILL``, a lost node) is found by its worker's
  process (same machine) or by its heartbeat (another machine), recorded as
  failed with ``interrupted`` set, and run again with the same variables as a
  new trial (``retry_of``).  The budget counts the trials that finished
  (complete, pruned, or failed for a reason of their own), so an interrupted
  trial is neither lost nor counted twice.
- **Identity.**  The study remembers the search it is (its *signature*: the
  variables, ranges, objectives and fidelity); a folder holding another
  search is refused, naming what differs.
- **Claims.**  Workers that share the folder (``--jobs``, Slurm array tasks)
  take trials under a lock on :data:`CLAIM_LOCK_FILE`, so together they
  start no more trials than the budget.

The domain (a drag inducer, a gear pair) supplies the signature and a
function from an Optuna trial to a :class:`TrialOutcome`.
"""

from __future__ import annotations

import fcntl
import importlib.util
import json
import math
import os
import socket
import threading
import time
import warnings
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field
from enum import StrEnum
from pathlib import Path

import optuna
from optuna.storages import BaseStorage, JournalStorage, RDBStorage
from optuna.storages.journal import JournalFileBackend
from optuna.trial import FrozenTrial, TrialState

from geomtools.cores import side_by_side
from geomtools.errors import AerotailError

__all__ = [
    "CLAIM_LOCK_FILE",
    "HEARTBEAT_S",
    "JOURNAL_FILE",
    "STALE_AFTER_S",
    "Direction",
    "Sampler",
    "Search",
    "SearchError",
    "TrialOutcome",
    "TrialRecord",
]

#: The journal of a search in its folder (the embedded default storage).
JOURNAL_FILE = "search.journal"
#: The lock workers take to claim a trial.
CLAIM_LOCK_FILE = "search.lock"
#: The name of the one study a search folder holds.
STUDY_NAME = "search"
#: Seconds between a running trial's heartbeats.
HEARTBEAT_S = 15.0
#: A running trial whose worker is on another machine is taken for dead
#: when its last heartbeat is this old (eight missed beats).
STALE_AFTER_S = 120.0
#: Seconds a worker waits for a lock before it says which one and gives up.
LOCK_WAIT_S = 120.0

optuna.logging.set_verbosity(optuna.logging.WARNING)


class SearchError(AerotailError):
    """A search that cannot be opened or run as asked; the message says why."""


class Sampler(StrEnum):
    """Optuna's samplers a search offers."""

    TPE = "tpe"
    GP = "gp"
    NSGA2 = "nsga2"
    RANDOM = "random"


class Direction(StrEnum):
    MAXIMISE = "maximize"
    MINIMISE = "minimize"


@dataclass(frozen=True)
class TrialOutcome:
    """What one trial gave.

    ``values`` (one per objective) for a complete trial; ``None`` with a
    ``reason`` for a failed one; ``pruned`` for a trial stopped at its
    screening level (``values`` then None).  ``attrs`` are kept with the trial
    (fidelity, uncertainty, the case folder, ...), JSON values only.
    """

    values: tuple[float, ...] | None
    reason: str | None = None
    pruned: bool = False
    attrs: dict = field(default_factory=dict)


@dataclass(frozen=True)
class TrialRecord:
    """One trial as the search's tables show it."""

    number: int
    status: str            # complete, failed, pruned, running, waiting
    params: dict
    values: tuple[float, ...] | None
    attrs: dict
    seconds: float | None
    counted: bool


# --------------------------------------------------------------------------- storage


class _Flock:
    """An exclusive ``flock`` on a file beside the journal, released by the kernel if its holder dies
    (the journal backend takes any lock with ``acquire`` and ``release``)."""

    def __init__(self, path: Path):
        self._path = path
        self._fd: int | None = None
        self._local = threading.Lock()

    def acquire(self) -> bool:
        self._local.acquire()
        try:
            self._fd = _flock(self._path, f"the journal lock {self._path}")
        except BaseException:
            self._local.release()
            raise
        return True

    def release(self) -> None:
        fd, self._fd = self._fd, None
        try:
            if fd is not None:
                fcntl.flock(fd, fcntl.LOCK_UN)
                os.close(fd)
        finally:
            self._local.release()


def _flock(path: Path, what: str) -> int:
    """An open descriptor of ``path`` holding its exclusive lock (waits at most :data:`LOCK_WAIT_S`)."""
    fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o644)
    deadline = time.monotonic() + LOCK_WAIT_S
    while True:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            return fd
        except BlockingIOError:
            if time.monotonic() > deadline:
                os.close(fd)
                raise SearchError(f"{what} stayed held by another process for {LOCK_WAIT_S:g} s") from None
            time.sleep(0.01)


def _mend_journal(path: Path) -> None:
    """Cut a journal back to its last whole line (a kill may tear the last write)."""
    if not path.is_file():
        return
    data = path.read_bytes()
    if not data or data.endswith(b"\n"):
        return
    path.write_bytes(data[:data.rfind(b"\n") + 1])


def _storage(folder: Path, url: str | None) -> BaseStorage:
    if url is None:
        journal = folder / JOURNAL_FILE
        lock = _Flock(folder / (JOURNAL_FILE + ".lock"))
        lock.acquire()
        try:
            _mend_journal(journal)
        finally:
            lock.release()
        return JournalStorage(JournalFileBackend(str(journal), lock_obj=lock))
    scheme = url.split(":", 1)[0].lower()
    if not any(scheme.startswith(known) for known in ("sqlite", "postgresql", "mysql")):
        raise SearchError(f"storage {url!r} is not a database URL this search opens "
                          "(sqlite:///FILE, postgresql://..., mysql://...)")
    try:
        return RDBStorage(url)
    except Exception as exc:  # SQLAlchemy's errors name the driver and the server's words
        raise SearchError(f"storage {url!r} does not open: {type(exc).__name__}: {exc}") from None


def _sampler(kind: Sampler, seed: int | None, objectives: int) -> optuna.samplers.BaseSampler:
    if kind is Sampler.TPE:
        # Grouped sampling of a define-by-run space is marked experimental; it is
        # what a space whose films ask different variables needs.
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", optuna.exceptions.ExperimentalWarning)
            return optuna.samplers.TPESampler(seed=seed, multivariate=True, group=True, constant_liar=True,
                                              n_startup_trials=8)
    if kind is Sampler.NSGA2:
        return optuna.samplers.NSGAIISampler(seed=seed, population_size=max(8, 4 * objectives))
    if kind is Sampler.RANDOM:
        return optuna.samplers.RandomSampler(seed=seed)
    if importlib.util.find_spec("torch") is None:  # the GP sampler's own dependency
        raise SearchError("the GP sampler needs PyTorch, which the toolkit's lock leaves out (PyPI's build "
                          "is several GB with CUDA); install a CPU build into .venv "
                          "('.venv/bin/pip install torch') or use --sampler tpe")
    return optuna.samplers.GPSampler(seed=seed)


# --------------------------------------------------------------------------- workers


def _boot_id() -> str:
    try:
        return Path("/proc/sys/kernel/random/boot_id").read_text().strip()
    except OSError:
        return ""


def _process_start(pid: int) -> int | None:
    """The start time of process ``pid`` in clock ticks since boot, or None if there is none."""
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return None
    return int(stat[stat.rfind(")") + 2:].split()[19])


def _this_worker() -> dict:
    return {"host": socket.gethostname(), "boot": _boot_id(), "pid": os.getpid(),
            "started": _process_start(os.getpid())}


def _worker_alive(trial: FrozenTrial, now: float) -> bool:
    """Whether the worker of a running trial still lives (see the module notes)."""
    worker = trial.user_attrs.get("worker")
    if isinstance(worker, dict) and worker.get("host") == socket.gethostname() and worker.get("boot") == _boot_id():
        return _process_start(int(worker.get("pid", -1))) == worker.get("started")
    beat = trial.user_attrs.get("heartbeat")
    if not isinstance(beat, (int, float)):
        start = trial.datetime_start.timestamp() if trial.datetime_start else now
        return now - start < STALE_AFTER_S
    return now - beat < STALE_AFTER_S


def _status(trial: FrozenTrial) -> str:
    return {TrialState.COMPLETE: "complete", TrialState.FAIL: "failed", TrialState.PRUNED: "pruned",
            TrialState.RUNNING: "running", TrialState.WAITING: "waiting"}[trial.state]


def _counted(trial: FrozenTrial) -> bool:
    """Whether a trial counts towards the budget: finished for a reason of its own."""
    if trial.state in (TrialState.COMPLETE, TrialState.PRUNED):
        return True
    return trial.state is TrialState.FAIL and "interrupted" not in trial.user_attrs


class Search:
    """One design search in ``folder``; see the module notes.

    Parameters
    ----------
    folder : path
        The search's output folder (made when missing).  It holds the
        journal, the claim lock and whatever the domain writes per trial.
    signature : dict
        JSON data naming the search (its variables, ranges, objectives,
        fidelity).  A folder whose study has another signature is refused.
    directions : sequence of Direction
        One per objective.
    sampler : Sampler
    seed : int or None
        The sampler's seed; a resumed search offsets it by the trials
        already made, so it does not repeat their random start.
    storage : str or None
        A database URL; ``None`` for the journal in ``folder``.
    pruner : optuna pruner or None
        Judges a trial's screening value (reported at step 0).

    Raises
    ------
    SearchError
        A storage that does not open, a folder of another search.
    """

    def __init__(self, folder, signature: dict, directions: Sequence[Direction], *, sampler: Sampler = Sampler.TPE,
                 seed: int | None = None, storage: str | None = None, pruner=None):
        self.folder = Path(folder)
        self.folder.mkdir(parents=True, exist_ok=True)
        self.storage_url = storage
        self.signature = json.loads(json.dumps(signature))
        self.directions = tuple(Direction(d) for d in directions)
        try:
            self._storage = _storage(self.folder, storage)
            study = optuna.create_study(storage=self._storage, study_name=STUDY_NAME, load_if_exists=True,
                                        directions=[str(d) for d in self.directions])
        except SearchError:
            raise
        except Exception as exc:  # a journal or database that does not replay
            raise SearchError(f"{self._where()} does not read back as a search: {type(exc).__name__}: {exc}") \
                from None
        held = tuple(Direction(d.name.lower()) for d in study.directions)
        if held != self.directions:
            raise SearchError(f"{self._where()} holds a search of other objectives "
                              f"({', '.join(held)} there, {', '.join(self.directions)} now)")
        known = study.user_attrs.get("signature")
        if known is None:
            study.set_user_attr("signature", self.signature)
        elif known != self.signature:
            raise SearchError(f"{self._where()} holds another search ({_differences(known, self.signature)}); "
                              "run it with the options it was started with, or choose another --out")
        made = len(study.get_trials(deepcopy=False))
        sampler_seed = None if seed is None else seed + made
        self.study = optuna.load_study(study_name=STUDY_NAME, storage=self._storage,
                                       sampler=_sampler(Sampler(sampler), sampler_seed, len(self.directions)),
                                       pruner=pruner)
        self._claim_lock = self.folder / CLAIM_LOCK_FILE

    def _where(self) -> str:
        return f"storage {self.storage_url}" if self.storage_url else f"{self.folder}"

    # --------------------------------------------------------------- the trials

    def trials(self) -> list[FrozenTrial]:
        return self.study.get_trials(deepcopy=False)

    def counted(self) -> int:
        """Trials that count towards a budget (see the module notes)."""
        return sum(1 for t in self.trials() if _counted(t))

    def recover(self) -> list[int]:
        """Record the running trials whose workers died as interrupted, and queue each to run again.

        Returns the numbers of the trials recovered.
        """
        now = time.time()
        trials = self.trials()
        retried = {t.user_attrs.get("retry_of") for t in trials}
        recovered = []
        for trial in trials:
            if trial.state is not TrialState.RUNNING or _worker_alive(trial, now):
                continue
            worker = trial.user_attrs.get("worker") or {}
            self._storage.set_trial_user_attr(
                trial._trial_id, "interrupted",
                f"its worker (process {worker.get('pid')} on {worker.get('host')}) stopped before the trial ended")
            if trial.number not in retried:
                self.study.enqueue_trial(trial.params, user_attrs={"retry_of": trial.number})
            self._storage.set_trial_state_values(trial._trial_id, TrialState.FAIL)
            recovered.append(trial.number)
        return recovered

    @contextmanager
    def _claiming(self) -> Iterator[None]:
        fd = _flock(self._claim_lock, f"the claim lock {self._claim_lock}")
        try:
            yield
        finally:
            fcntl.flock(fd, fcntl.LOCK_UN)
            os.close(fd)

    def _claim(self, budget: int) -> optuna.Trial | None:
        """A new trial, or None when the finished and running trials fill the budget."""
        with self._claiming():
            now = time.time()
            taken = sum(1 for t in self.trials()
                        if _counted(t) or (t.state is TrialState.RUNNING and _worker_alive(t, now)))
            if taken >= budget:
                return None
            trial = self.study.ask()
            trial.set_user_attr("worker", _this_worker())
            trial.set_user_attr("heartbeat", time.time())
            return trial

    def _heartbeat(self, trial: optuna.Trial, done: threading.Event) -> None:
        while not done.wait(HEARTBEAT_S):
            try:
                trial.set_user_attr("heartbeat", time.time())
            except Exception:  # the trial ended meanwhile; the beat is moot
                return

    def _finish(self, trial: optuna.Trial, outcome: TrialOutcome, seconds: float) -> FrozenTrial:
        for key, value in {**outcome.attrs, "seconds": seconds}.items():
            trial.set_user_attr(key, value)
        if outcome.pruned:
            return self.study.tell(trial, state=TrialState.PRUNED)
        if outcome.values is None:
            trial.set_user_attr("reason", outcome.reason or "no reason given")
            return self.study.tell(trial, state=TrialState.FAIL)
        values = [float(v) for v in outcome.values]
        if len(values) != len(self.directions) or not all(math.isfinite(v) for v in values):
            trial.set_user_attr("reason", f"the objective gave {values}, not {len(self.directions)} finite number(s)")
            return self.study.tell(trial, state=TrialState.FAIL)
        return self.study.tell(trial, values)

    def _one(self, trial: optuna.Trial, evaluate: Callable[[optuna.Trial], TrialOutcome]) -> FrozenTrial:
        done = threading.Event()
        beat = threading.Thread(target=self._heartbeat, args=(trial, done), daemon=True)
        beat.start()
        t0 = time.monotonic()
        try:
            try:
                outcome = evaluate(trial)
            except optuna.TrialPruned:
                outcome = TrialOutcome(None, pruned=True)
            except AerotailError as exc:
                outcome = TrialOutcome(None, reason=f"{type(exc).__name__}: {exc}")
            except BaseException:
                # An interrupt (or a fault of the code): the trial runs again on resume.
                trial.set_user_attr("interrupted", "stopped by an interrupt before the trial ended")
                self.study.enqueue_trial(trial.params, user_attrs={"retry_of": trial.number})
                self.study.tell(trial, state=TrialState.FAIL)
                raise
            return self._finish(trial, outcome, time.monotonic() - t0)
        finally:
            done.set()

    def run(self, budget: int, evaluate: Callable[[optuna.Trial], TrialOutcome], *, jobs: int = 1,
            on_done: Callable[[FrozenTrial], None] | None = None) -> None:
        """Run trials, ``jobs`` at a time in threads, until ``budget`` trials count.

        Interrupted trials of earlier runs are recovered first
        (:meth:`recover`).  ``on_done`` is called with each finished trial.
        """
        self.recover()

        def worker(_slot: int) -> None:
            while True:
                trial = self._claim(budget)
                if trial is None:
                    return
                frozen = self._one(trial, evaluate)
                if on_done is not None:
                    on_done(frozen)

        side_by_side(range(max(1, jobs)), worker, max(1, jobs))

    def records(self) -> list[TrialRecord]:
        """Every trial, in number order."""
        rows = []
        for trial in sorted(self.trials(), key=lambda t: t.number):
            seconds = trial.user_attrs.get("seconds")
            rows.append(TrialRecord(number=trial.number, status=_status(trial), params=dict(trial.params),
                                    values=tuple(trial.values) if trial.values is not None else None,
                                    attrs=dict(trial.user_attrs), seconds=seconds, counted=_counted(trial)))
        return rows


def _differences(known: dict, wanted: dict) -> str:
    keys = sorted(set(known) | set(wanted))
    changed = [k for k in keys if known.get(k) != wanted.get(k)]
    parts = [f"{k}: {json.dumps(known.get(k))} there, {json.dumps(wanted.get(k))} now" for k in changed[:3]]
    more = f" and {len(changed) - 3} more" if len(changed) > 3 else ""
    return "; ".join(parts) + more
