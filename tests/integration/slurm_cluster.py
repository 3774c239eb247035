"""A throw-away single-node SLURM cluster on loopback, for tests (Debian, run as root).

``unavailable()`` says why no cluster can run here (the Debian packages are installed by ``.ci/run``,
never by the tests); ``SlurmCluster.start()``
writes a munge key and a ``slurm.conf`` under a new temporary folder, starts ``munged``, ``slurmctld`` and
``slurmd`` bound to 127.0.0.1 on free ports, and waits until the node is idle; ``stop()`` cancels every job,
stops the daemons by their recorded process ids and removes the folder. Every wait has a timeout. Client
commands (``sbatch``, ``squeue``, ...) find the cluster through ``SLURM_CONF`` (see ``env``).
"""

from __future__ import annotations

import os
import shutil
import signal
import socket
import subprocess
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

PACKAGES = ("slurmctld", "slurmd", "slurm-client", "munge")
COMMANDS = ("munged", "mungekey", "slurmctld", "slurmd", "sbatch", "squeue", "scancel", "sinfo")
PARTITION = "deorbit"
START_TIMEOUT_S = 60.0
STOP_TIMEOUT_S = 30.0
COMMAND_TIMEOUT_S = 20.0
NODE_MEMORY_CAP_MB = 4096  # slurmd drains a node that claims more memory than it has
DEFAULT_MEM_PER_CPU_MB = 256  # without it a job with no --mem takes the whole node


def missing_commands() -> list[str]:
    return [c for c in COMMANDS if shutil.which(c) is None and not Path("/usr/sbin", c).exists()]


def unavailable() -> str | None:
    """Why no throw-away cluster can run here (None if it can). Nothing is installed: `.ci/run` installs
    the Debian packages, as it installs Java for the Yamcs test."""
    if missing_commands():
        return (
            f"the SLURM commands {missing_commands()} are not installed (`.ci/run` installs them: "
            f"apt-get install {' '.join(PACKAGES)})"
        )
    if os.geteuid() != 0:
        return "the throw-away SLURM cluster runs its daemons as root, and this is not root"
    return None


def _free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _node_memory_mb() -> int:
    with open("/proc/meminfo", encoding="ascii") as f:
        total_kb = next(int(line.split()[1]) for line in f if line.startswith("MemTotal:"))
    return min(NODE_MEMORY_CAP_MB, total_kb // 1024 // 2)


@dataclass
class SlurmCluster:
    """One controller and one compute node on 127.0.0.1, configured and logged under ``root``."""

    root: Path
    host: str = field(default_factory=lambda: socket.gethostname().split(".")[0])
    cpus: int = field(default_factory=lambda: os.cpu_count() or 1)
    partition: str = PARTITION
    pids: dict[str, int] = field(default_factory=dict)
    _procs: dict[str, subprocess.Popen] = field(default_factory=dict, repr=False)

    @property
    def conf(self) -> Path:
        return self.root / "slurm.conf"

    @property
    def env(self) -> dict[str, str]:
        """The environment for client commands (and dask-jobqueue) to reach this cluster."""
        return dict(os.environ, SLURM_CONF=str(self.conf))

    @classmethod
    def start(cls, timeout_s: float = START_TIMEOUT_S) -> SlurmCluster:
        # munged wants every directory above its socket to be searchable by all
        root = Path(tempfile.mkdtemp(prefix="deorbit-slurm-"))
        root.chmod(0o755)
        cluster = cls(root)
        try:
            cluster._write_config()
            cluster._start_daemons(timeout_s)
        except BaseException:
            cluster.stop()
            raise
        return cluster

    def _write_config(self) -> None:
        for sub in ("munge", "state", "spool", "log"):
            (self.root / sub).mkdir(mode=0o755)
        subprocess.run(
            ["mungekey", "--create", "--keyfile", str(self.root / "munge" / "munge.key")],
            check=True,
            capture_output=True,
            timeout=COMMAND_TIMEOUT_S,
        )
        r = self.root
        node = f"NodeName={self.host} NodeAddr=127.0.0.1 CPUs={self.cpus} RealMemory={_node_memory_mb()}"
        lines = [
            "ClusterName=deorbit-test",
            f"SlurmctldHost={self.host}(127.0.0.1)",
            f"SlurmctldPort={_free_port()}",
            f"SlurmdPort={_free_port()}",
            "SlurmUser=root",
            "SlurmdUser=root",
            "AuthType=auth/munge",
            "CredType=cred/munge",
            f"AuthInfo=socket={r / 'munge' / 'munge.socket'}",
            f"StateSaveLocation={r / 'state'}",
            f"SlurmdSpoolDir={r / 'spool'}",
            f"SlurmctldPidFile={r / 'slurmctld.pid'}",
            f"SlurmdPidFile={r / 'slurmd.pid'}",
            f"SlurmctldLogFile={r / 'log' / 'slurmctld.log'}",
            f"SlurmdLogFile={r / 'log' / 'slurmd.log'}",
            "ProctrackType=proctrack/linuxproc",
            "TaskPlugin=task/none",
            "MpiDefault=none",
            "SwitchType=switch/none",
            "SelectType=select/cons_tres",
            "SelectTypeParameters=CR_Core_Memory",
            f"DefMemPerCPU={DEFAULT_MEM_PER_CPU_MB}",
            "AccountingStorageType=accounting_storage/none",
            "JobAcctGatherType=jobacct_gather/none",
            "JobCompType=jobcomp/none",
            "MailProg=/bin/true",
            "ReturnToService=2",
            "SchedulerType=sched/backfill",
            "SlurmctldTimeout=30",
            "SlurmdTimeout=30",
            "InactiveLimit=0",
            "KillWait=5",
            f"{node} State=UNKNOWN",
            f"PartitionName={self.partition} Nodes={self.host} Default=YES MaxTime=INFINITE State=UP",
        ]
        self.conf.write_text("\n".join(lines) + "\n", encoding="ascii")

    def _spawn(self, name: str, command: list[str]) -> None:
        log = open(self.root / "log" / f"{name}.out", "wb")  # noqa: SIM115 (the daemon keeps it)
        try:
            proc = subprocess.Popen(
                command, stdout=log, stderr=subprocess.STDOUT, env=self.env, start_new_session=True
            )
        finally:
            log.close()
        self._procs[name] = proc
        self.pids[name] = proc.pid

    def _start_daemons(self, timeout_s: float) -> None:
        m = self.root / "munge"
        self._spawn(
            "munged",
            [
                "munged",
                "--foreground",
                f"--key-file={m / 'munge.key'}",
                f"--socket={m / 'munge.socket'}",
                f"--pid-file={m / 'munged.pid'}",
                f"--log-file={m / 'munged.log'}",
                f"--seed-file={m / 'munged.seed'}",
            ],
        )
        self._wait("munged to open its socket", lambda: (m / "munge.socket").exists(), timeout_s)
        self._spawn("slurmctld", ["slurmctld", "-D", "-f", str(self.conf)])
        self._spawn("slurmd", ["slurmd", "-D", "-f", str(self.conf)])
        self._wait("the node to become idle", lambda: self.node_state() == "idle", timeout_s)

    def _wait(self, what: str, ready, timeout_s: float) -> None:
        deadline = time.monotonic() + timeout_s
        while not ready():
            for name, proc in self._procs.items():
                if proc.poll() is not None:
                    raise RuntimeError(
                        f"{name} exited ({proc.returncode}) while waiting for {what}:\n" + self.logs()
                    )
            if time.monotonic() > deadline:
                raise RuntimeError(f"timed out after {timeout_s:.0f} s waiting for {what}:\n" + self.logs())
            time.sleep(0.2)

    def run(self, *command: str, check: bool = True) -> subprocess.CompletedProcess:
        """Runs a SLURM client command against this cluster (text output, bounded)."""
        return subprocess.run(
            list(command),
            env=self.env,
            capture_output=True,
            text=True,
            timeout=COMMAND_TIMEOUT_S,
            check=check,
        )

    def node_state(self) -> str:
        done = self.run("sinfo", "-h", "-o", "%T", check=False)
        return done.stdout.strip() if done.returncode == 0 else ""

    def jobs(self) -> list[str]:
        """The ids of the jobs in the queue."""
        return self.run("squeue", "-h", "-o", "%i").stdout.split()

    def logs(self, lines: int = 15) -> str:
        parts = []
        for path in sorted((self.root / "log").glob("*")):
            tail = path.read_text(errors="replace").splitlines()[-lines:]
            parts.append(f"--- {path.name}\n" + "\n".join(tail))
        return "\n".join(parts)

    def stop(self) -> None:
        """Cancels every job, stops the daemons by their recorded ids, removes the folder."""
        try:
            if self._procs.get("slurmctld") and self._procs["slurmctld"].poll() is None:
                self.run("scancel", "--partition", self.partition, check=False)
                deadline = time.monotonic() + STOP_TIMEOUT_S
                while time.monotonic() < deadline:
                    done = self.run("squeue", "-h", "-o", "%i", check=False)
                    if done.returncode != 0 or not done.stdout.strip():
                        break
                    time.sleep(0.2)
        finally:
            for name in ("slurmd", "slurmctld", "munged"):
                proc = self._procs.get(name)
                if proc is None or proc.poll() is not None:
                    continue
                proc.send_signal(signal.SIGTERM)
                try:
                    proc.wait(timeout=STOP_TIMEOUT_S)
                except subprocess.TimeoutExpired:
                    proc.kill()
                    proc.wait(timeout=STOP_TIMEOUT_S)
            shutil.rmtree(self.root, ignore_errors=True)

    def running(self) -> list[str]:
        """The daemons still alive."""
        return [name for name, proc in self._procs.items() if proc.poll() is None]
