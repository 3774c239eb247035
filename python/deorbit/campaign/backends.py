"""Where chunks of runs execute: in process, in local processes, or on a Dask cluster.

A backend is a context manager with ``execute(fn, tasks)``, which yields ``fn(task)`` for each task in
completion order; ``tasks`` may be a lazy iterator, of which a backend holds only a bounded window in flight.
Entering the backend connects to (or starts) what runs the tasks, so a campaign does it before it writes
anything. Results do not depend on the backend: every run's inputs derive from its seed alone.
"""

from __future__ import annotations

import contextlib
import itertools
import math
import multiprocessing
import os
import re
import shutil
import signal
import socket
import subprocess
import tempfile
import threading
import time
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import FIRST_COMPLETED, Future, InvalidStateError, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from typing import Any

from .errors import CampaignError

BACKENDS = ("serial", "local", "dask")
CLUSTERS = ("slurm", "pbs")
_SUBMIT_COMMANDS = {"slurm": "sbatch", "pbs": "qsub"}
_SCHEDULER_KEYS = ("host", "dashboard_address")
_SUBMIT_CHECK_TIMEOUT_S = 60.0
SCHEDULER_CONNECT_TIMEOUT_S = 10.0  # an unreachable --scheduler fails after this long
WORKERS_PER_CORE = 4  # local worker processes allowed per CPU core (each holds a whole simulation)
WORKER_STOP_TIMEOUT_S = 0.5  # after Ctrl-C, a worker still alive this long after SIGTERM is killed
DASK_IN_FLIGHT = 1024  # chunks submitted to a Dask scheduler ahead of their results
_SCHEDULER_SCHEMES = ("tcp", "tls", "ucx", "inproc", "ws", "wss")
_HOST_PORT = re.compile(r"^(?:tcp://)?(\[[0-9A-Fa-f:.]+\]|[^:/\[\]]+):(\d+)/?$")


def max_local_workers() -> int:
    """The most local worker processes allowed: WORKERS_PER_CORE per CPU core."""
    return WORKERS_PER_CORE * (os.cpu_count() or 1)


def check_workers(workers: object, name: str = "workers") -> int | None:
    """``workers`` if it is None or an allowed number of local workers; :class:`CampaignError` naming
    ``name`` and the allowed range otherwise."""
    if workers is None:
        return None
    limit = max_local_workers()
    if isinstance(workers, bool) or not isinstance(workers, int) or not 1 <= workers <= limit:
        raise CampaignError(
            f"{name} must be >= 1 and <= {limit} (an integer; at most {WORKERS_PER_CORE} per CPU core), "
            f"got {workers!r}"
        )
    return workers


def _windowed(submit: Callable[[Any], Any], tasks: Iterable[Any], size: int) -> tuple[Iterator[Any], set]:
    """The task iterator and the first ``size`` submissions."""
    iterator = iter(tasks)
    return iterator, {submit(task) for task in itertools.islice(iterator, size)}


class SerialBackend:
    """Runs every chunk in the calling process (debugging, tests)."""

    name = "serial"
    workers = 1

    def __enter__(self) -> SerialBackend:  # noqa: PYI034 (Self needs Python 3.11)
        return self

    def __exit__(self, *exc: object) -> None:
        return None

    def execute(self, fn: Callable[[Any], Any], tasks: Iterable[Any]) -> Iterator[Any]:
        for task in tasks:
            yield fn(task)

    def describe(self) -> dict[str, Any]:
        return {"name": self.name}


_previous_excepthook: Callable[[Any], Any] | None = None


def _abandoned_future_hook(args: Any) -> None:
    """``threading.excepthook`` that drops one known race of stopping a pool (CPython before 3.12,
    gh-107219): the pool's manager thread, finding the workers gone, sets an exception on every pending
    future, and one that was already cancelled raises ``InvalidStateError``, which killed the thread with a
    traceback on stderr. Those futures are abandoned on purpose (Ctrl-C); any other exception of any
    thread goes to the previous hook."""
    if (
        args.exc_type is not None
        and issubclass(args.exc_type, InvalidStateError)
        and type(args.thread).__name__ == "_ExecutorManagerThread"
    ):
        return
    (_previous_excepthook or threading.__excepthook__)(args)


def _quiet_abandoned_futures() -> None:
    global _previous_excepthook
    if threading.excepthook is not _abandoned_future_hook:
        _previous_excepthook = threading.excepthook
        threading.excepthook = _abandoned_future_hook


def stop_workers(pool: ProcessPoolExecutor, timeout_s: float = WORKER_STOP_TIMEOUT_S) -> None:
    """Terminates the worker processes of ``pool`` (killing any still alive after ``timeout_s``) and
    shuts the pool down without waiting for its tasks."""
    _quiet_abandoned_futures()
    processes = list((getattr(pool, "_processes", None) or {}).values())
    for proc in processes:
        with contextlib.suppress(OSError, ValueError, AttributeError):
            proc.terminate()
    pool.shutdown(wait=False, cancel_futures=True)
    deadline = time.monotonic() + timeout_s
    for proc in processes:
        with contextlib.suppress(OSError, ValueError, AttributeError, AssertionError):
            proc.join(max(0.0, deadline - time.monotonic()))
            if proc.is_alive():
                proc.kill()
                proc.join(timeout_s)


class LocalBackend:
    """A pool of local worker processes (spawned, so no state leaks from the parent)."""

    name = "local"

    def __init__(self, workers: int | None = None) -> None:
        self.workers = check_workers(workers) or os.cpu_count() or 1
        self._pool: ProcessPoolExecutor | None = None

    def __enter__(self) -> LocalBackend:  # noqa: PYI034 (Self needs Python 3.11)
        context = multiprocessing.get_context("spawn")
        self._pool = ProcessPoolExecutor(max_workers=self.workers, mp_context=context)
        return self

    def __exit__(self, exc_type: object, *exc: object) -> None:
        pool, self._pool = self._pool, None
        if pool is None:
            return
        if exc_type is None:
            pool.shutdown(wait=True, cancel_futures=True)
            return
        # Interrupted (Ctrl-C) or failed: the runs in flight are abandoned (their chunks are not saved, a
        # resume reruns them), so the workers are stopped now rather than waited for (a p2 run takes
        # tens of seconds), and nothing is left running after the command exits.
        stop_workers(pool)

    def execute(self, fn: Callable[[Any], Any], tasks: Iterable[Any]) -> Iterator[Any]:
        assert self._pool is not None, "use the backend as a context manager"
        pool = self._pool

        def submit(task: Any) -> Future:
            return pool.submit(fn, task)

        iterator, pending = _windowed(submit, tasks, 2 * self.workers)
        try:
            while pending:
                done, pending = wait(pending, return_when=FIRST_COMPLETED)
                pending |= {submit(task) for task in itertools.islice(iterator, len(done))}
                for future in done:
                    yield future.result()
        except BrokenProcessPool as exc:
            raise CampaignError(
                "a worker process died (crash or out of memory); finished chunks are saved, "
                "resume the campaign to run the rest"
            ) from exc
        finally:
            for future in pending:
                future.cancel()

    def describe(self) -> dict[str, Any]:
        return {"name": self.name, "workers": self.workers}


class DaskBackend:
    """A Dask cluster: an existing scheduler, a SLURM/PBS job-queue cluster, or a local one."""

    name = "dask"

    def __init__(
        self,
        scheduler: str | None = None,
        cluster: str | None = None,
        cluster_options: dict[str, Any] | None = None,
        workers: int | None = None,
    ) -> None:
        if scheduler and cluster:
            raise CampaignError("give either a scheduler address or a cluster type, not both")
        if cluster is not None and cluster not in CLUSTERS:
            raise CampaignError(f"unknown cluster type {cluster!r} (allowed: {', '.join(CLUSTERS)})")
        if cluster is None and cluster_options:
            raise CampaignError("cluster options need a cluster type (slurm or pbs)")
        if scheduler is not None:
            _check_scheduler_address(scheduler)
        self.scheduler = scheduler
        self.cluster_type = cluster
        self.cluster_options = dict(cluster_options or {})
        self.workers = check_workers(workers)
        self._client: Any = None
        self._cluster: Any = None

    def __enter__(self) -> DaskBackend:  # noqa: PYI034 (Self needs Python 3.11)
        distributed = _import("distributed", "dask[distributed]")
        try:
            if self.scheduler:
                self._client = _connect(distributed, self.scheduler)
            elif self.cluster_type:
                self._start_job_queue(distributed)
            else:
                try:
                    self._cluster = distributed.LocalCluster(
                        n_workers=self.workers or os.cpu_count() or 1,
                        threads_per_worker=1,
                        processes=True,
                        dashboard_address=None,
                    )
                    self._client = distributed.Client(self._cluster)
                except (OSError, RuntimeError, TimeoutError) as exc:
                    raise CampaignError(f"cannot start a local Dask cluster: {exc}") from exc
        except BaseException:
            self.__exit__(None, None, None)  # no queued jobs or scheduler left behind
            raise
        return self

    def _start_job_queue(self, distributed: Any) -> None:
        """Starts a dask-jobqueue cluster, submits its jobs, and optionally waits for the first worker."""
        jobqueue = _import_job_queue()
        options = dict(self.cluster_options)
        try:
            jobs = int(options.pop("jobs", 1))
            timeout = options.pop("startup_timeout_s", None)
            timeout_s = None if timeout is None else float(timeout)
        except ValueError as exc:
            raise CampaignError(f"bad {self.cluster_type} cluster options: {exc}") from exc
        if jobs < 1:
            raise CampaignError(f"jobs must be >= 1, got {jobs}")
        if timeout_s is not None and not (math.isfinite(timeout_s) and timeout_s > 0.0):
            raise CampaignError(f"startup_timeout_s must be a finite number of seconds > 0, got {timeout}")
        # dask-jobqueue takes the scheduler's host and dashboard only inside scheduler_options (a dict, which
        # the command line cannot give): accept them as plain options too
        scheduler_options = dict(options.pop("scheduler_options", None) or {})
        for key in _SCHEDULER_KEYS:
            if key in options:
                scheduler_options[key] = options.pop(key)
        if scheduler_options:
            options["scheduler_options"] = scheduler_options
        submit = _SUBMIT_COMMANDS[self.cluster_type]
        if shutil.which(submit) is None:
            raise CampaignError(
                f"a {self.cluster_type} cluster submits its workers with {submit!r}, which is not on PATH: "
                "run the campaign where jobs can be submitted (e.g. a login node)"
            )
        cls = jobqueue.SLURMCluster if self.cluster_type == "slurm" else jobqueue.PBSCluster
        try:
            self._cluster = cls(**options)
        except (TypeError, ValueError) as exc:
            raise CampaignError(f"bad {self.cluster_type} cluster options {options}: {exc}") from exc
        if self.cluster_type == "slurm":
            _check_slurm_job(self._cluster.job_script())
        self._cluster.scale(jobs=jobs)
        self._client = distributed.Client(self._cluster)
        if timeout_s is not None:
            try:
                self._client.wait_for_workers(1, timeout=timeout_s)
            except TimeoutError as exc:
                raise CampaignError(
                    f"no Dask worker connected within {timeout_s:g} s of submitting {jobs} "
                    f"{self.cluster_type} job(s): see the queue and the jobs' logs (log_directory option)"
                ) from exc

    def __exit__(self, *exc: object) -> None:
        try:
            if self._client is not None:
                self._client.close()
        finally:
            self._client = None
            if self._cluster is not None:
                cluster, self._cluster = self._cluster, None
                cluster.close()  # a job-queue cluster cancels its jobs here

    def execute(self, fn: Callable[[Any], Any], tasks: Iterable[Any]) -> Iterator[Any]:
        distributed = _import("distributed", "dask[distributed]")
        client = self._client

        def submit(task: Any) -> Any:
            return client.submit(fn, task, pure=False)

        iterator, first = _windowed(submit, tasks, DASK_IN_FLIGHT)
        futures = set(first)
        completed = distributed.as_completed(list(first), with_results=True)
        try:
            for future, result in completed:
                futures.discard(future)
                for task in itertools.islice(iterator, 1):
                    added = submit(task)
                    futures.add(added)
                    completed.add(added)
                yield result
        finally:
            for future in futures:
                future.cancel()

    def describe(self) -> dict[str, Any]:
        info: dict[str, Any] = {"name": self.name}
        if self.scheduler:
            info["scheduler"] = self.scheduler
        if self.cluster_type:
            info["cluster"] = self.cluster_type
            info["cluster_options"] = {k: str(v) for k, v in self.cluster_options.items()}
        if self.workers:
            info["workers"] = self.workers
        return info


def make_backend(
    backend: str,
    workers: int | None = None,
    scheduler: str | None = None,
    cluster: str | None = None,
    cluster_options: dict[str, Any] | None = None,
) -> SerialBackend | LocalBackend | DaskBackend:
    """The backend named ``backend`` (``serial``, ``local`` or ``dask``)."""
    if backend != "dask" and (scheduler or cluster or cluster_options):
        raise CampaignError(f"scheduler / cluster options need backend 'dask', not {backend!r}")
    if backend == "serial":
        return SerialBackend()
    if backend == "local":
        return LocalBackend(workers)
    if backend == "dask":
        return DaskBackend(scheduler, cluster, cluster_options, workers)
    raise CampaignError(f"unknown backend {backend!r} (allowed: {', '.join(BACKENDS)})")


def _check_scheduler_address(address: object) -> None:
    if not isinstance(address, str) or not address.strip():
        raise CampaignError(f"the scheduler address must be e.g. tcp://10.0.0.5:8786, got {address!r}")
    scheme = address.split("://", 1)[0] if "://" in address else "tcp"
    if scheme not in _SCHEDULER_SCHEMES:
        raise CampaignError(
            f"scheduler address {address!r}: unknown protocol {scheme!r} "
            f"(allowed: {', '.join(_SCHEDULER_SCHEMES)}; e.g. tcp://10.0.0.5:8786)"
        )
    if scheme == "tcp" and _HOST_PORT.match(address) is None:
        raise CampaignError(
            f"scheduler address {address!r} needs a host and a port, e.g. tcp://10.0.0.5:8786"
        )


def _connect(distributed: Any, address: str) -> Any:
    """A client of the scheduler at ``address``, within SCHEDULER_CONNECT_TIMEOUT_S: nothing listening fails at
    once, and a peer that is not a Dask scheduler (or does not answer) within the timeout."""
    timeout_s = SCHEDULER_CONNECT_TIMEOUT_S
    unreachable = (
        f"cannot reach the Dask scheduler at {address!r} within {timeout_s:g} s"
        "; is it running, and is the address (host and port) right? Nothing was written"
    )
    match = _HOST_PORT.match(address)
    if match is not None:
        host, port = match.group(1).strip("[]"), int(match.group(2))
        try:
            socket.create_connection((host, port), timeout=timeout_s).close()
        except OSError as exc:
            raise CampaignError(f"{unreachable} ({exc.strerror or exc})") from exc
    try:
        identity = _scheduler_identity(distributed, address, timeout_s)
        if not isinstance(identity, dict) or identity.get("type") != "Scheduler":
            raise ValueError(f"it answered {str(identity)[:80]!r}")
        return distributed.Client(address, timeout=timeout_s)
    except MemoryError as exc:  # a reply read as a frame of absurd length: something else listens there
        raise CampaignError(
            f"{address!r} answered, but not as a Dask scheduler (is the port right?); nothing was written"
        ) from exc
    except ValueError as exc:
        raise CampaignError(
            f"{address!r} is not a Dask scheduler ({exc}; is the port right?); nothing was written"
        ) from exc
    except Exception as exc:
        detail = "no answer" if isinstance(exc, TimeoutError) else f"{type(exc).__name__}: {_first_line(exc)}"
        raise CampaignError(f"{unreachable} ({detail})") from exc


def _scheduler_identity(distributed: Any, address: str, timeout_s: float) -> Any:
    """The ``identity`` reply of the server at ``address``, with a hard bound on the whole exchange
    (``distributed.Client`` waits forever on a peer that accepts the connection and never answers)."""
    import asyncio

    from distributed.core import send_recv

    async def ask() -> Any:
        comm = await distributed.comm.connect(address, timeout=timeout_s)
        try:
            return await send_recv(comm, op="identity")
        finally:
            comm.abort()

    outcome: dict[str, Any] = {}

    def run() -> None:  # in its own thread: the caller may itself be inside an event loop
        try:
            outcome["value"] = asyncio.run(asyncio.wait_for(ask(), timeout_s))
        except BaseException as exc:  # noqa: BLE001 (handed to the calling thread)
            outcome["error"] = exc

    thread = threading.Thread(target=run, name="deorbit-scheduler-probe", daemon=True)
    thread.start()
    thread.join(timeout_s + 1.0)
    if thread.is_alive():
        raise TimeoutError(f"no answer within {timeout_s:g} s")
    if "error" in outcome:
        raise outcome["error"]
    return outcome.get("value")


def _first_line(exc: BaseException) -> str:
    lines = str(exc).strip().splitlines()
    return lines[0] if lines else "no details"


def _check_slurm_job(script: str) -> None:
    """Asks SLURM to validate the worker job (``sbatch --test-only`` submits nothing): a refused job would
    otherwise only be logged by the Dask cluster, and the campaign would wait for workers forever."""
    with tempfile.NamedTemporaryFile("w", suffix=".sh", prefix="deorbit-worker-") as f:
        f.write(script)
        f.flush()
        try:
            done = subprocess.run(
                ["sbatch", "--test-only", f.name],
                capture_output=True,
                text=True,
                timeout=_SUBMIT_CHECK_TIMEOUT_S,
                check=False,
            )
        except subprocess.TimeoutExpired as exc:
            raise CampaignError(f"sbatch --test-only did not answer within {exc.timeout:g} s") from exc
    if done.returncode != 0:
        reason = " ".join((done.stderr + done.stdout).split())
        raise CampaignError(
            f"SLURM refuses the worker job ({reason}): check the queue, account, memory and walltime "
            f"cluster options; the job script was:\n{script}"
        )


def _import_job_queue() -> Any:
    """dask_jobqueue, imported without its side effect: on import it replaces the process's SIGINT handler
    with ``sys.exit()``, which turns Ctrl-C into a silent exit with status 0 (or an ignored exception when it
    lands in a callback). The handler in place before the import is put back."""
    before = signal.getsignal(signal.SIGINT)
    try:
        return _import("dask_jobqueue", "dask-jobqueue")
    finally:
        main_thread = threading.current_thread() is threading.main_thread()
        if before is not None and main_thread and signal.getsignal(signal.SIGINT) is not before:
            signal.signal(signal.SIGINT, before)


def _import(module: str, package: str) -> Any:
    try:
        return __import__(module)
    except ImportError as exc:
        raise CampaignError(f"the dask backend needs {package}: pip install 'deorbit[dask]' ({exc})") from exc


__all__ = [
    "BACKENDS",
    "SCHEDULER_CONNECT_TIMEOUT_S",
    "DaskBackend",
    "LocalBackend",
    "SerialBackend",
    "check_workers",
    "make_backend",
    "max_local_workers",
]
