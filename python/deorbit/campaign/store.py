"""Campaign output directory: ``manifest.json``, one Parquet file per finished chunk, and a lock.

Layout::

    out_dir/manifest.json              campaign + base scenario text, seed, runs, code version, sessions
    out_dir/runs/chunk-000000.parquet  one file per finished chunk, written atomically (temp + os.replace)
    out_dir/.lock                      host and pid of the process running the campaign

A chunk file exists only once all its runs are finished, so the set of finished runs is the union of the
``run_index`` columns of the chunk files; a campaign killed at any moment loses only unfinished chunks.
"""

from __future__ import annotations

import json
import os
import re
import socket
import time
from collections.abc import Iterable
from pathlib import Path
from typing import Any

import pyarrow as pa
import pyarrow.compute as pc
import pyarrow.parquet as pq

from .errors import CampaignError

MANIFEST = "manifest.json"
RUNS_DIR = "runs"
LOCK = ".lock"
FORMAT = "deorbit-campaign/1"
FIXED_COLUMNS = ("run_index", "seed", "status", "error", "wall_time_s")
_CHUNK = re.compile(r"^chunk-(\d{6,})\.parquet$")


def write_json_atomic(path: Path, data: dict[str, Any]) -> None:
    """Write ``data`` as JSON to ``path`` via a temporary file and ``os.replace``."""
    tmp = path.with_name(f".{path.name}.tmp-{os.getpid()}")
    with open(tmp, "w", encoding="utf-8") as handle:
        json.dump(data, handle, indent=2, sort_keys=False)
        handle.write("\n")
        handle.flush()
        os.fsync(handle.fileno())
    os.replace(tmp, path)


def read_manifest(out_dir: str | Path) -> dict[str, Any]:
    """The manifest of a campaign directory; :class:`CampaignError` if there is none."""
    path = Path(out_dir) / MANIFEST
    try:
        manifest = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise CampaignError(f"{str(out_dir)!r} is not a campaign directory (no {MANIFEST})") from None
    except (OSError, json.JSONDecodeError) as exc:
        raise CampaignError(f"cannot read {str(path)!r}: {exc}") from exc
    if manifest.get("format") != FORMAT:
        raise CampaignError(f"{str(path)!r}: unknown format {manifest.get('format')!r} (expected {FORMAT})")
    return manifest


def chunk_files(out_dir: str | Path) -> list[Path]:
    """The finished chunk files, in chunk-number order."""
    runs = Path(out_dir) / RUNS_DIR
    if not runs.is_dir():
        return []
    found = [(int(m.group(1)), p) for p in runs.iterdir() if (m := _CHUNK.match(p.name))]
    return [p for _, p in sorted(found)]


def next_chunk_number(out_dir: str | Path) -> int:
    files = chunk_files(out_dir)
    return int(_CHUNK.match(files[-1].name).group(1)) + 1 if files else 0  # type: ignore[union-attr]


def finished_indices(out_dir: str | Path) -> set[int]:
    """Run indices present in the chunk files."""
    done: set[int] = set()
    for path in chunk_files(out_dir):
        column = pq.read_table(path, columns=["run_index"]).column("run_index").to_pylist()
        done.update(int(i) for i in column)
    return done


def remove_temporaries(out_dir: str | Path) -> None:
    """Delete temporary files left by an interrupted write."""
    for folder in (Path(out_dir), Path(out_dir) / RUNS_DIR):
        if folder.is_dir():
            for path in folder.iterdir():
                if path.name.startswith(".") and ".tmp-" in path.name:
                    path.unlink(missing_ok=True)


def write_chunk(out_dir: str | Path, number: int, rows: list[dict[str, Any]]) -> Path:
    """Write one finished chunk atomically and return its path."""
    runs = Path(out_dir) / RUNS_DIR
    runs.mkdir(parents=True, exist_ok=True)
    path = runs / f"chunk-{number:06d}.parquet"
    if path.exists():
        raise CampaignError(f"{str(path)!r} already exists; is another process writing this campaign?")
    tmp = runs / f".{path.name}.tmp-{os.getpid()}"
    pq.write_table(rows_to_table(rows), tmp)
    with open(tmp, "rb+") as handle:
        os.fsync(handle.fileno())
    os.replace(tmp, path)
    return path


def rows_to_table(rows: list[dict[str, Any]]) -> pa.Table:
    """A table of result rows, one typed column per key (missing keys are null)."""
    names: list[str] = list(FIXED_COLUMNS)
    for row in rows:
        names.extend(k for k in row if k not in names)
    columns = {name: _column([row.get(name) for row in rows], name) for name in names}
    return pa.table(columns)


def _column(values: list[Any], name: str) -> pa.Array:
    if name in ("run_index", "seed"):
        return pa.array(values, type=pa.int64())
    if name in ("status", "error"):
        return pa.array(values, type=pa.string())
    kinds = {_kind(v) for v in values if v is not None}
    if not kinds:
        return pa.nulls(len(values), type=pa.null())
    if kinds == {"bool"}:
        return pa.array(values, type=pa.bool_())
    if kinds == {"int"}:
        return pa.array(values, type=pa.int64())
    if kinds <= {"int", "float"}:
        return pa.array([None if v is None else float(v) for v in values], type=pa.float64())
    return pa.array([None if v is None else str(v) for v in values], type=pa.string())


def _kind(value: Any) -> str:
    if isinstance(value, bool):
        return "bool"
    if isinstance(value, int):
        return "int"
    if isinstance(value, float):
        return "float"
    return "str"


def _unified_type(types: Iterable[pa.DataType]) -> pa.DataType:
    real = {t for t in types if not pa.types.is_null(t)}
    if not real:
        return pa.null()
    if len(real) == 1:
        return real.pop()
    if real <= {pa.int64(), pa.float64()}:
        return pa.float64()
    return pa.string()


def load_results(out_dir: str | Path) -> pa.Table:
    """Every finished run of a campaign as one table sorted by ``run_index``.

    Columns: run_index, seed, status ("ok"/"error"), error, wall_time_s, ``input.<path>`` (dispersed inputs),
    then the runner's metrics. A metric absent from some runs (e.g. failed ones) is null there.
    """
    read_manifest(out_dir)
    tables = [pq.read_table(p) for p in chunk_files(out_dir)]
    if not tables:
        return rows_to_table([])
    names: list[str] = []
    types: dict[str, list[pa.DataType]] = {}
    for table in tables:
        for field in table.schema:
            if field.name not in types:
                names.append(field.name)
                types[field.name] = []
            types[field.name].append(field.type)
    target = {name: _unified_type(types[name]) for name in names}
    ordered = (
        list(FIXED_COLUMNS)
        + sorted(n for n in names if n.startswith("input."))
        + [n for n in names if n not in FIXED_COLUMNS and not n.startswith("input.")]
    )
    schema = pa.schema([(name, target[name]) for name in ordered])
    aligned = []
    for table in tables:
        arrays = []
        for field in schema:
            if field.name in table.column_names:
                arrays.append(table.column(field.name).cast(field.type))
            else:
                arrays.append(pa.nulls(table.num_rows, type=field.type))
        aligned.append(pa.table(arrays, schema=schema))
    merged = pa.concat_tables(aligned)
    return merged.take(pc.sort_indices(merged, sort_keys=[("run_index", "ascending")]))


class CampaignLock:
    """An exclusive lock on a campaign directory; a stale lock of a dead process on this host is taken over."""

    def __init__(self, out_dir: str | Path) -> None:
        self.path = Path(out_dir) / LOCK
        self._held = False

    def __enter__(self) -> CampaignLock:  # noqa: PYI034 (Self needs Python 3.11)
        me = {"host": socket.gethostname(), "pid": os.getpid(), "since": time.time()}
        for _ in range(2):
            try:
                fd = os.open(self.path, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644)
            except FileExistsError:
                if not self._stale():
                    raise CampaignError(
                        f"{str(self.path.parent)!r} is in use by another process ({self._owner()}); "
                        f"if that process is gone, delete {str(self.path)!r}"
                    ) from None
                self.path.unlink(missing_ok=True)
                continue
            with os.fdopen(fd, "w") as handle:
                json.dump(me, handle)
            self._held = True
            return self
        raise CampaignError(f"cannot take the lock {str(self.path)!r}")

    def __exit__(self, *exc: object) -> None:
        if self._held:
            self.path.unlink(missing_ok=True)
            self._held = False

    def _owner(self) -> str:
        try:
            owner = json.loads(self.path.read_text(encoding="utf-8"))
            return f"host {owner.get('host')}, pid {owner.get('pid')}"
        except (OSError, json.JSONDecodeError):
            return "unknown owner"

    def _stale(self) -> bool:
        try:
            owner = json.loads(self.path.read_text(encoding="utf-8"))
        except FileNotFoundError:
            return True
        except (OSError, json.JSONDecodeError):
            return True  # a lock file killed half-written
        if owner.get("host") != socket.gethostname():
            return False
        try:
            os.kill(int(owner["pid"]), 0)
        except ProcessLookupError:
            return True
        except (PermissionError, KeyError, ValueError, TypeError):
            return False
        return False


__all__ = [
    "CampaignLock",
    "chunk_files",
    "finished_indices",
    "load_results",
    "read_manifest",
    "rows_to_table",
    "write_chunk",
]
