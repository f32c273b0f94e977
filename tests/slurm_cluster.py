"""A real single-node Slurm cluster for the tests and the batch benchmark.

:class:`SlurmCluster` starts, in a private temporary folder and without
systemd, a ``munged`` with its own key and socket, a ``slurmctld`` and a
``slurmd`` for this machine (one node, every core, partition ``debug``), on
free loopback ports, so that several clusters (pytest-xdist workers) can run
side by side.  No accounting storage: ``sacct`` answers that accounting is
disabled.  :attr:`SlurmCluster.env` is the environment for Slurm's commands
(``SLURM_CONF`` points at the cluster's ``slurm.conf``, whose
``AuthInfo=socket=...`` names the munge socket).  :meth:`SlurmCluster.stop`
cancels what still runs, ends the three daemons by the process ids it
started, and removes the folder.

The daemons come from Debian's ``slurm-wlm`` and ``munge`` (scripts/setup.sh
installs them); :func:`missing_daemons` says which are absent.
"""

from __future__ import annotations

import os
import shutil
import signal
import socket
import subprocess
import tempfile
import time
from pathlib import Path
from typing import Self

DAEMONS = ("munged", "slurmctld", "slurmd")
CLIENTS = ("sbatch", "squeue", "scancel", "sinfo")
INSTALL_HINT = "Slurm and munge are not installed: apt-get install slurm-wlm munge (scripts/setup.sh does)"
START_TIMEOUT_S = 60.0


def missing_daemons() -> list[str]:
    """The daemons and client commands of a cluster that are not installed."""
    found = []
    for name in (*DAEMONS, *CLIENTS):
        if shutil.which(name) is None and not Path("/usr/sbin", name).is_file():
            found.append(name)
    return found


def _program(name: str) -> str:
    return shutil.which(name) or str(Path("/usr/sbin", name))


def _free_ports(count: int) -> list[int]:
    sockets = []
    try:
        for _ in range(count):
            s = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
            s.bind(("127.0.0.1", 0))
            sockets.append(s)
        return [s.getsockname()[1] for s in sockets]
    finally:
        for s in sockets:
            s.close()


class ClusterFailed(RuntimeError):
    """The cluster did not come up; the message carries the daemons' log tails."""


class SlurmCluster:
    """One controller and one compute node on this machine.

    Parameters
    ----------
    cpus : int, optional
        Cores of the node; all of this machine's by default.
    """

    def __init__(self, cpus: int | None = None):
        self.cpus = cpus or os.cpu_count() or 1
        self.node = socket.gethostname().split(".")[0]
        self.root: Path | None = None
        self.processes: dict[str, subprocess.Popen] = {}
        self.env: dict = {}

    # -- paths

    def path(self, *parts: str) -> Path:
        return self.root.joinpath(*parts)

    @property
    def conf(self) -> Path:
        return self.path("etc", "slurm.conf")

    @property
    def munge_socket(self) -> Path:
        return self.path("run", "munge.socket")

    # -- life cycle

    def start(self) -> Self:
        # A short folder name: the munge socket's path must fit a Unix socket (108 bytes).
        self.root = Path(tempfile.mkdtemp(prefix="aerotail-slurm-"))
        # munged wants every folder above its socket searchable by all.
        self.root.chmod(0o755)
        for sub in ("etc", "munge", "run", "log", "state", "spool"):
            self.path(sub).mkdir(mode=0o700 if sub == "munge" else 0o755)
        try:
            self._start_munge()
            self._write_conf()
            self.env = {**os.environ, "SLURM_CONF": str(self.conf)}
            self._spawn("slurmctld", [_program("slurmctld"), "-D", "-c", "-f", str(self.conf)])
            self._wait(lambda: self._command_ok(["scontrol", "ping"]), "slurmctld answering scontrol ping")
            self._spawn("slurmd", [_program("slurmd"), "-D", "-N", self.node, "-f", str(self.conf)])
            self._wait(self._node_idle, f"node {self.node} idle in sinfo")
        except BaseException:
            self.stop()
            raise
        return self

    def stop(self) -> None:
        """Cancel every job, end the daemons this object started, remove the folder."""
        if self.root is None:
            return
        if "slurmctld" in self.processes and self.processes["slurmctld"].poll() is None:
            subprocess.run(["scancel", "--user", str(os.getuid())], env=self.env,
                           capture_output=True, timeout=30)
            deadline = time.monotonic() + 30
            while time.monotonic() < deadline and self._command_output(["squeue", "--noheader", "--states=active"]):
                time.sleep(0.5)
        for name in ("slurmd", "slurmctld", "munged"):
            process = self.processes.pop(name, None)
            if process is None or process.poll() is not None:
                continue
            process.send_signal(signal.SIGTERM)
            try:
                process.wait(timeout=20)
            except subprocess.TimeoutExpired:
                process.kill()
                process.wait()
        for handle in getattr(self, "_logs", []):
            handle.close()
        self._logs = []
        shutil.rmtree(self.root, ignore_errors=True)
        self.root = None

    def __enter__(self) -> Self:
        return self.start()

    def __exit__(self, *exc) -> None:
        self.stop()

    # -- commands

    def run(self, *cmd: str, timeout: float = 60) -> subprocess.CompletedProcess:
        """A Slurm command (``squeue``, ``scancel``...) against this cluster."""
        return subprocess.run(list(cmd), env=self.env, capture_output=True, text=True, timeout=timeout)

    def logs(self) -> str:
        """The tails of the daemons' logs, for a failure message."""
        parts = []
        for name in ("munged.log", "slurmctld.log", "slurmd.log", "munged.out", "slurmctld.out", "slurmd.out"):
            log = self.path("log", name)
            if log.is_file():
                lines = log.read_text(errors="replace").splitlines()[-15:]
                parts.append(f"--- {name}\n" + "\n".join(lines))
        return "\n".join(parts)

    # -- internals

    def _spawn(self, name: str, cmd: list[str]) -> None:
        out = self.path("log", f"{name}.out").open("w")
        self._logs = [*getattr(self, "_logs", []), out]
        self.processes[name] = subprocess.Popen(cmd, stdout=out, stderr=subprocess.STDOUT, env=self.env or None,
                                                stdin=subprocess.DEVNULL)

    def _start_munge(self) -> None:
        key = self.path("munge", "munge.key")
        with key.open("wb") as handle:
            handle.write(os.urandom(1024))
        key.chmod(0o400)
        self._spawn("munged", [_program("munged"), "--foreground", f"--key-file={key}",
                               f"--socket={self.munge_socket}", f"--pid-file={self.path('run', 'munged.pid')}",
                               f"--log-file={self.path('log', 'munged.log')}",
                               f"--seed-file={self.path('munge', 'munged.seed')}"])
        self._wait(self.munge_socket.exists, "the munge socket")

    def _write_conf(self) -> None:
        ctld_port, slurmd_port = _free_ports(2)
        p = self.path
        lines = [
            f"ClusterName=aerotail{ctld_port}",
            f"SlurmctldHost={self.node}(127.0.0.1)",
            "SlurmUser=root",
            "SlurmdUser=root",
            f"SlurmctldPort={ctld_port}",
            f"SlurmdPort={slurmd_port}",
            "AuthType=auth/munge",
            "CredType=cred/munge",
            f"AuthInfo=socket={self.munge_socket}",
            f"StateSaveLocation={p('state')}",
            f"SlurmdSpoolDir={p('spool')}",
            f"SlurmctldPidFile={p('run', 'slurmctld.pid')}",
            f"SlurmdPidFile={p('run', 'slurmd.pid')}",
            f"SlurmctldLogFile={p('log', 'slurmctld.log')}",
            f"SlurmdLogFile={p('log', 'slurmd.log')}",
            f"PlugStackConfig={p('etc', 'plugstack.conf')}",
            "SlurmctldDebug=info",
            "SlurmdDebug=info",
            "MailProg=/bin/true",
            "ProctrackType=proctrack/linuxproc",
            "TaskPlugin=task/none",
            "SelectType=select/cons_tres",
            "SelectTypeParameters=CR_Core",
            "MpiDefault=none",
            "ReturnToService=2",
            "SchedulerType=sched/backfill",
            "SchedulerParameters=sched_interval=2",
            "JobAcctGatherType=jobacct_gather/none",
            "AccountingStorageType=accounting_storage/none",
            "JobCompType=jobcomp/none",
            # Seconds between the TERM of a cancelled task and its KILL: time for the trap.
            "KillWait=15",
            "InactiveLimit=0",
            # Finished tasks stay visible to squeue this long (the status needs them).
            "MinJobAge=3600",
            f"NodeName={self.node} NodeAddr=127.0.0.1 CPUs={self.cpus} RealMemory=1000 State=UNKNOWN",
            f"PartitionName=debug Nodes={self.node} Default=YES MaxTime=INFINITE State=UP",
        ]
        self.path("etc", "plugstack.conf").write_text("")
        self.conf.write_text("\n".join(lines) + "\n")

    def _command_output(self, cmd: list[str]) -> str:
        try:
            done = self.run(*cmd, timeout=20)
        except subprocess.TimeoutExpired:
            return ""
        return done.stdout.strip() if done.returncode == 0 else ""

    def _command_ok(self, cmd: list[str]) -> bool:
        try:
            return self.run(*cmd, timeout=20).returncode == 0
        except subprocess.TimeoutExpired:
            return False

    def _node_idle(self) -> bool:
        return self._command_output(["sinfo", "--noheader", "--nodes", self.node, "--format=%t"]) == "idle"

    def _wait(self, ready, what: str) -> None:
        deadline = time.monotonic() + START_TIMEOUT_S
        while time.monotonic() < deadline:
            for name, process in self.processes.items():
                if process.poll() is not None:
                    raise ClusterFailed(f"{name} exited with status {process.returncode} while waiting for "
                                        f"{what}\n{self.logs()}")
            if ready():
                return
            time.sleep(0.3)
        raise ClusterFailed(f"no {what} after {START_TIMEOUT_S:.0f} s\n{self.logs()}")
