"""Where chunks of runs execute: in process, in local processes, or on a Dask cluster.

A backend is a context manager with ``execute(fn, tasks)``, which yields ``fn(task)`` for each task in
completion order. Results do not depend on the backend: every run's inputs derive from its seed alone.
"""

from __future__ import annotations

import multiprocessing
import os
import shutil
import signal
import subprocess
import tempfile
import threading
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from typing import Any

from .errors import CampaignError

BACKENDS = ("serial", "local", "dask")
CLUSTERS = ("slurm", "pbs")
_SUBMIT_COMMANDS = {"slurm": "sbatch", "pbs": "qsub"}
_SCHEDULER_KEYS = ("host", "dashboard_address")
_SUBMIT_CHECK_TIMEOUT_S = 60.0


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


class LocalBackend:
    """A pool of local worker processes (spawned, so no state leaks from the parent)."""

    name = "local"

    def __init__(self, workers: int | None = None) -> None:
        if workers is not None and workers < 1:
            raise CampaignError(f"workers must be >= 1, got {workers}")
        self.workers = workers or os.cpu_count() or 1
        self._pool: ProcessPoolExecutor | None = None

    def __enter__(self) -> LocalBackend:  # noqa: PYI034 (Self needs Python 3.11)
        context = multiprocessing.get_context("spawn")
        self._pool = ProcessPoolExecutor(max_workers=self.workers, mp_context=context)
        return self

    def __exit__(self, *exc: object) -> None:
        if self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=True)
            self._pool = None

    def execute(self, fn: Callable[[Any], Any], tasks: Iterable[Any]) -> Iterator[Any]:
        assert self._pool is not None, "use the backend as a context manager"
        pending = {self._pool.submit(fn, task) for task in tasks}
        try:
            while pending:
                done, pending = wait(pending, return_when=FIRST_COMPLETED)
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
        self.scheduler = scheduler
        self.cluster_type = cluster
        self.cluster_options = dict(cluster_options or {})
        self.workers = workers
        self._client: Any = None
        self._cluster: Any = None

    def __enter__(self) -> DaskBackend:  # noqa: PYI034 (Self needs Python 3.11)
        distributed = _import("distributed", "dask[distributed]")
        try:
            if self.scheduler:
                self._client = distributed.Client(self.scheduler)
            elif self.cluster_type:
                self._start_job_queue(distributed)
            else:
                self._cluster = distributed.LocalCluster(
                    n_workers=self.workers or os.cpu_count() or 1,
                    threads_per_worker=1,
                    processes=True,
                    dashboard_address=None,
                )
                self._client = distributed.Client(self._cluster)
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
        futures = [self._client.submit(fn, task, pure=False) for task in tasks]
        try:
            for _, result in distributed.as_completed(futures, with_results=True):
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


__all__ = ["BACKENDS", "DaskBackend", "LocalBackend", "SerialBackend", "make_backend"]
