"""Running and resuming a campaign.

The main process validates the campaign (paths, physical sense at range corners and at every run's draw),
connects to its backend (a Dask scheduler, a cluster it starts, local processes), and only then writes the
manifest; it splits the missing runs into chunks and hands them to the backend lazily. Each chunk task carries
the base scenario, the dispersion plan, the campaign seed and its run indices; the worker derives every run's
seed and inputs from (campaign seed, run index) alone, calls the runner, and returns result rows, which the main
process writes as one Parquet file per chunk (atomically). A kill at any moment leaves a resumable directory.
"""

from __future__ import annotations

import datetime as _dt
import functools
import math
import os
import time
import warnings
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .backends import make_backend
from .dispersions import disperse
from .errors import CampaignError
from .physical import check_campaign
from .runners import resolve, runner_path
from .seeds import run_seed
from .spec import MAX_CHUNK_SIZE, CampaignSpec, PlannedDispersion, load_campaign
from .store import (
    FIXED_COLUMNS,
    FORMAT,
    MANIFEST,
    CampaignLock,
    ChunkIdentity,
    manifest_spec,
    move_aside,
    next_chunk_number,
    read_manifest,
    remove_temporaries,
    scan_chunks,
    spec_hash,
    write_chunk,
    write_json_atomic,
)


class CampaignWarning(UserWarning):
    """A campaign accepted with a caveat (e.g. non-physical corners of its ranges with extremes = "warn")."""


@dataclass(frozen=True)
class ChunkTask:
    """One unit of work: runs ``indices`` of a campaign, persisted as chunk file ``number``."""

    number: int
    runner: str
    base: dict[str, Any]
    plan: tuple[PlannedDispersion, ...]
    campaign_seed: int
    indices: tuple[int, ...]


@dataclass
class CampaignReport:
    """What one call of :func:`run_campaign` or :func:`resume_campaign` did."""

    out_dir: Path
    runs: int
    finished_before: int
    ran: int = 0
    ok: int = 0
    errors: int = 0
    warnings: list[str] = field(default_factory=list)
    moved_aside: list[str] = field(default_factory=list)  # unusable chunk files renamed *.damaged (repair)

    @property
    def complete(self) -> bool:
        return self.finished_before + self.ran == self.runs


@functools.lru_cache(maxsize=16)
def _runner(path: str) -> Any:
    return resolve(path)


def run_one(
    runner: Any, base: dict[str, Any], plan: tuple[PlannedDispersion, ...], campaign_seed: int, index: int
) -> dict[str, Any]:
    """The result row of run ``index``; a runner exception is recorded, not raised."""
    seed = run_seed(campaign_seed, index)
    scenario, inputs = disperse(base, plan, seed)
    row: dict[str, Any] = {"run_index": index, "seed": seed, "status": "ok", "error": None}
    start = time.perf_counter()
    try:
        metrics = _clean_metrics(runner(scenario, seed))
    except Exception as exc:  # noqa: BLE001 (a failed run is a result; the campaign goes on)
        row["status"], row["error"] = "error", f"{type(exc).__name__}: {exc}"
        metrics = {}
    row["wall_time_s"] = time.perf_counter() - start
    row.update(inputs)
    row.update(metrics)
    return row


def run_chunk(task: ChunkTask) -> tuple[int, list[dict[str, Any]]]:
    """Run every run of a chunk (executes in a worker)."""
    runner = _runner(task.runner)
    rows = [run_one(runner, task.base, task.plan, task.campaign_seed, i) for i in task.indices]
    return task.number, rows


def _clean_metrics(metrics: Any) -> dict[str, Any]:
    if not isinstance(metrics, dict):
        raise TypeError(f"the runner returned {type(metrics).__name__}, expected a dict of metrics")
    clean: dict[str, Any] = {}
    for name, value in metrics.items():
        if not isinstance(name, str) or not name or name in FIXED_COLUMNS or name.startswith("input."):
            raise ValueError(f"metric name {name!r} is reserved or not a non-empty string")
        if hasattr(value, "item") and callable(value.item):  # numpy scalar
            value = value.item()
        if value is not None and not isinstance(value, (bool, int, float, str)):
            raise TypeError(
                f"metric {name!r} has type {type(value).__name__}; allowed: float, int, bool, str, None"
            )
        clean[name] = value
    return clean


def code_version() -> str:
    """``deorbit.__version__`` if importable, else the installed distribution's version, else "unknown"."""
    try:
        import deorbit

        version = getattr(deorbit, "__version__", None)
    except Exception:  # noqa: BLE001 (the package may be half-built; the version is informational)
        version = None
    if version:
        return str(version)
    from importlib.metadata import PackageNotFoundError
    from importlib.metadata import version as dist_version

    try:
        return dist_version("deorbit")
    except PackageNotFoundError:
        return "unknown"


def _now() -> str:
    return _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds")


def _auto_chunk_size(pending: int, workers: int | None) -> int:
    return max(1, min(100, math.ceil(pending / (20 * (workers or 16)))))


def _prepare(spec: CampaignSpec, runner: str, progress: bool) -> list[str]:
    resolve(runner)  # fail before any run if the simulation cannot be imported
    found = check_campaign(spec, progress=progress)
    for message in found:
        warnings.warn(message, CampaignWarning, stacklevel=3)
    return found


def check_chunk_size(chunk_size: object, name: str = "chunk_size") -> int | None:
    """``chunk_size`` if it is None or an allowed chunk size; :class:`CampaignError` naming ``name``."""
    if chunk_size is None:
        return None
    if (
        isinstance(chunk_size, bool)
        or not isinstance(chunk_size, int)
        or not 1 <= chunk_size <= MAX_CHUNK_SIZE
    ):
        raise CampaignError(
            f"{name} must be an integer from 1 to {MAX_CHUNK_SIZE:,} (runs per stored chunk), got {chunk_size!r}"
        )
    return chunk_size


def _check_new_out_dir(out: Path) -> None:
    """Refuse an output directory that holds something, or that cannot be created (before any connection)."""
    if (out / MANIFEST).exists():
        raise CampaignError(f"{str(out)!r} already holds a campaign; resume it or choose another directory")
    if out.exists() or out.is_symlink():
        if not out.is_dir():
            raise CampaignError(f"{str(out)!r} exists and is not an empty directory (it is a file)")
        try:
            empty = not any(out.iterdir())
        except OSError as exc:
            raise CampaignError(
                f"cannot read the output directory {str(out)!r}: {exc.strerror or exc}"
            ) from exc
        if not empty:
            raise CampaignError(f"{str(out)!r} exists and is not an empty directory")
    parent = out if out.is_dir() else out.parent
    while not parent.exists() and parent != parent.parent:
        parent = parent.parent
    if not parent.is_dir():
        raise CampaignError(f"cannot create the output directory {str(out)!r}: {str(parent)!r} is a file")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise CampaignError(
            f"cannot create the output directory {str(out)!r}: {str(parent)!r} is not writable"
        )


def _make_out_dir(out: Path) -> None:
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise CampaignError(
            f"cannot create the output directory {str(out)!r}: {exc.strerror or exc}"
        ) from exc


def run_campaign(
    campaign_path: str | Path,
    out_dir: str | Path,
    backend: str = "local",
    workers: int | None = None,
    scheduler: str | None = None,
    cluster: str | None = None,
    cluster_options: dict[str, Any] | None = None,
    progress: bool = True,
    chunk_size: int | None = None,
) -> CampaignReport:
    """Validate and run a campaign into a new (or empty) ``out_dir``; return what was done.

    Raises :class:`CampaignError` before any run, and before anything is written, on a bad campaign file,
    base scenario, non-physical dispersion range or draw, unknown backend or bad backend option, an
    unreachable scheduler, or an ``out_dir`` that already holds something or cannot be created.
    """
    chunk_size = check_chunk_size(chunk_size)
    spec = load_campaign(campaign_path)
    runner = runner_path(spec.kind)
    engine = make_backend(backend, workers, scheduler, cluster, cluster_options)
    out = Path(out_dir)
    _check_new_out_dir(out)
    found = _prepare(spec, runner, progress)
    with engine:  # connected (or started) before anything is written
        _make_out_dir(out)
        with CampaignLock(out):
            report = CampaignReport(out, spec.runs, 0, warnings=found)
            manifest = _new_manifest(spec, runner, engine, found)
            return _execute(spec, manifest, engine, report, set(), chunk_size, progress)


def _new_manifest(spec: CampaignSpec, runner: str, engine: Any, found: list[str]) -> dict[str, Any]:
    return {
        "format": FORMAT,
        "campaign_file": spec.campaign_path,
        "campaign_text": spec.campaign_text,
        "base_file": spec.file.base,
        "base_text": spec.base_text,
        "kind": spec.kind,
        "runner": runner,
        "seed": spec.seed,
        "runs": spec.runs,
        "code_version": code_version(),
        "created_utc": _now(),
        "backend": engine.describe(),
        "warnings": found,
        "spec_sha256": spec_hash(spec.campaign_text, spec.base_text),
        "sessions": [],
    }


def resume_campaign(
    out_dir: str | Path,
    backend: str = "local",
    workers: int | None = None,
    scheduler: str | None = None,
    cluster: str | None = None,
    cluster_options: dict[str, Any] | None = None,
    progress: bool = True,
    chunk_size: int | None = None,
    repair: bool = False,
) -> CampaignReport:
    """Run the runs of a campaign directory that have no stored result (none, if it is complete).

    The campaign and base scenario are read from the manifest (not from their files, which may have changed),
    so the resumed runs are exactly those an uninterrupted campaign would have produced. A chunk file that
    cannot be used (unreadable, damaged, of another campaign, repeating another chunk's runs) is an error
    naming it; with ``repair`` it is renamed ``*.damaged`` (with a :class:`CampaignWarning`) and its runs
    are run again.
    """
    chunk_size = check_chunk_size(chunk_size)
    out = Path(out_dir)
    manifest = read_manifest(out)
    spec = manifest_spec(out, manifest)
    runner = manifest["runner"]
    engine = make_backend(backend, workers, scheduler, cluster, cluster_options)
    if not os.access(out, os.W_OK | os.X_OK):
        raise CampaignError(f"cannot resume {str(out)!r}: the directory is not writable")
    found = _prepare(spec, runner, progress)
    with CampaignLock(out):
        scan = scan_chunks(out, manifest)
        if scan.bad and not repair:
            raise CampaignError(scan.problem(out))
        finished = scan.finished
        version = code_version()
        if version != manifest.get("code_version"):
            message = (
                f"resuming with code version {version}, the campaign was created with "
                f"{manifest.get('code_version')}"
            )
            warnings.warn(message, CampaignWarning, stacklevel=2)
            found = found + [message]
        report = CampaignReport(out, spec.runs, len(finished), warnings=found)
        remove_temporaries(out)
        if len(finished) == spec.runs and not scan.bad:
            return _execute(spec, manifest, engine, report, finished, chunk_size, progress)
        with engine:  # connected (or started) before anything is written
            for path, reason in scan.bad:
                moved = move_aside(path)
                message = f"{path.name} {reason}: moved it aside as {moved.name}; its runs are run again"
                warnings.warn(message, CampaignWarning, stacklevel=2)
                report.moved_aside.append(moved.name)
                report.warnings.append(message)
            return _execute(spec, manifest, engine, report, finished, chunk_size, progress)


def _execute(
    spec: CampaignSpec,
    manifest: dict[str, Any],
    engine: Any,
    report: CampaignReport,
    finished: set[int],
    chunk_size: int | None,
    progress: bool,
) -> CampaignReport:
    """Run the pending runs on the (entered) backend, writing each chunk as it returns."""
    from tqdm.auto import tqdm

    out = report.out_dir
    pending = [i for i in range(spec.runs) if i not in finished]
    size = chunk_size or spec.file.chunk_size or _auto_chunk_size(len(pending), engine.workers)
    session = {
        "started_utc": _now(),
        "backend": engine.describe(),
        "code_version": code_version(),
        "finished_before": len(finished),
        "pending": len(pending),
        "chunk_size": size,
    }
    if report.moved_aside:
        session["moved_aside"] = list(report.moved_aside)
    manifest["sessions"].append(session)
    manifest.setdefault("spec_sha256", spec_hash(spec.campaign_text, spec.base_text))
    write_json_atomic(out / MANIFEST, manifest)
    identity = ChunkIdentity.of(manifest)
    if pending:
        tasks = _tasks(next_chunk_number(out), manifest["runner"], spec, pending, size)
        with tqdm(
            total=spec.runs, initial=len(finished), unit="run", desc="campaign", disable=not progress
        ) as bar:
            for number, rows in engine.execute(run_chunk, tasks):
                write_chunk(out, number, rows, identity)
                report.ran += len(rows)
                bad = sum(1 for row in rows if row["status"] != "ok")
                report.errors += bad
                report.ok += len(rows) - bad
                bar.update(len(rows))
    session.update(completed_utc=_now(), ran=report.ran, ok=report.ok, errors=report.errors)
    write_json_atomic(out / MANIFEST, manifest)
    return report


def _tasks(first: int, runner: str, spec: CampaignSpec, pending: list[int], size: int) -> Iterator[ChunkTask]:
    """The chunk tasks of ``pending``, made as the backend asks for them."""
    for k, start in enumerate(range(0, len(pending), size)):
        yield ChunkTask(
            first + k, runner, spec.base, spec.plan, spec.seed, tuple(pending[start : start + size])
        )


__all__ = [
    "CampaignReport",
    "CampaignWarning",
    "ChunkTask",
    "check_chunk_size",
    "code_version",
    "resume_campaign",
    "run_campaign",
    "run_chunk",
    "run_one",
]
