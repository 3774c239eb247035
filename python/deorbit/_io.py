"""Atomic output files: everything is written to a temporary file beside the target and renamed
into place, so a crash never leaves a half-written file behind."""

from __future__ import annotations

import contextlib
import json
import os
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np


def _read_umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


_UMASK = _read_umask()


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike[str]) -> Iterator[Path]:
    """Yields a temporary path in the same directory; renames it to ``path`` on success."""
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=target.parent)
    os.close(fd)
    try:
        yield Path(tmp)
        os.chmod(tmp, 0o666 & ~_UMASK)  # mkstemp makes 0600; give the file the usual permissions
        os.replace(tmp, target)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise


def _jsonable(x: Any) -> Any:
    if isinstance(x, dict):
        return {k: _jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_jsonable(v) for v in x]
    if isinstance(x, np.ndarray):
        return _jsonable(x.tolist())
    if isinstance(x, (np.floating,)):
        x = float(x)
    if isinstance(x, (np.integer,)):
        return int(x)
    if isinstance(x, (np.bool_,)):
        return bool(x)
    if isinstance(x, float) and not np.isfinite(x):
        return None
    return x


def write_json(path: str | os.PathLike[str], data: dict[str, Any]) -> None:
    with atomic_path(path) as tmp:
        tmp.write_text(json.dumps(_jsonable(data), indent=2, sort_keys=False) + "\n")


def write_table(
    path: str | os.PathLike[str],
    columns: dict[str, np.ndarray],
    fmt: str = "parquet",
    metadata: dict[str, str] | None = None,
) -> Path:
    """Writes equal-length 1-D columns as Parquet (default) or CSV. Returns the final path."""
    target = Path(path)
    if fmt == "csv":
        target = target.with_suffix(".csv")
        names = list(columns)
        data = (
            np.column_stack([np.asarray(columns[n], dtype=float) for n in names])
            if names
            else np.empty((0, 0))
        )
        with atomic_path(target) as tmp:
            np.savetxt(tmp, data, delimiter=",", header=",".join(names), comments="", fmt="%.10g")
        return target
    if fmt != "parquet":
        raise ValueError(f"output format must be 'parquet' or 'csv', got {fmt!r}")
    import pyarrow as pa
    import pyarrow.parquet as pq

    target = target.with_suffix(".parquet")
    table = pa.table({k: np.asarray(v) for k, v in columns.items()})
    if metadata:
        table = table.replace_schema_metadata(
            {**(table.schema.metadata or {}), **{k: str(v) for k, v in metadata.items()}}
        )
    with atomic_path(target) as tmp:
        pq.write_table(table, tmp)
    return target
