"""Output files and directories that appear whole or not at all.

A file is written to a temporary sibling (``.<name>.tmp-<pid>-<random>``) and renamed into place. A run's
output directory (``-o DIR`` of every command that writes one) is checked before any computation
(:func:`check_output_dir`), written as a temporary sibling directory that is made only when the first
output file is written (an interruption, a kill or an out-of-memory exit during the computation leaves
nothing), and moved into place by :func:`staged_output_dir`:

* a new or empty ``DIR``, or one holding a previous deorbit result, is replaced as a whole (the old
  result's files never stay beside the new ones); a previous result is a directory of regular files
  only, all of a result's types (:data:`RESULT_SUFFIXES`) with a ``summary.json`` among them, or all
  named in :data:`RESULT_FILES`;
* any other non-empty ``DIR`` is refused before the computation: a result never mixes with other files;
* ``DIR`` a symbolic link to a directory: the directory it points to is the one replaced (the link stays).

A crash or kill at any moment leaves the previous state or the complete result; the temporary siblings a
killed process left behind are removed by the next run writing the same output.
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import shutil
import sys
import tempfile
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import Any

from deorbit import _native
from deorbit.errors import InputError

RESULT_FILES = frozenset(
    {
        "summary.json",
        "trajectory.parquet",
        "trajectory.csv",
        "timeseries.parquet",
        "timeseries.csv",
        "floquet.csv",
        "floquet.json",
        "altitude.png",
        "perigee_apogee.png",
        "elements.png",
        "fig03_tracking_error.png",
        "fig04_floquet.png",
        "fig05_perigee_apogee.png",
        "fig06_semi_major_axis.png",
        "fig07_quaternions.png",
        "fig08_body_rates.png",
        "fig09_dipoles.png",
        "fig10_thruster_activity.png",
    }
)
"""The files a run of a built-in kind (or floquet) writes into its output directory: a directory holding
only these (and the files of the new result) is a previous result, replaced as a whole."""
_INNER_STAGE = ".deorbit.tmp-"


def _read_umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


_UMASK = _read_umask()


def _tmp_prefix(name: str) -> str:
    return f".{name}.tmp-{os.getpid()}-"


def _pid_alive(pid: int) -> bool:
    if pid == os.getpid():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except (PermissionError, OSError):
        return True
    return True


def clean_stale(directory: Path, name: str) -> None:
    """Removes the temporary siblings ``.<name>.tmp-<pid>-*`` in ``directory`` left by processes that
    are gone (a kill in the middle of writing ``name``)."""
    prefix = f".{name}.tmp-"
    try:
        entries = list(os.scandir(directory))
    except OSError:
        return
    for entry in entries:
        if not entry.name.startswith(prefix):
            continue
        pid_text = entry.name[len(prefix) :].split("-", 1)[0]
        if not pid_text.isdigit() or _pid_alive(int(pid_text)):
            continue
        with contextlib.suppress(OSError):
            if entry.is_dir(follow_symlinks=False):
                shutil.rmtree(entry.path)
            else:
                os.unlink(entry.path)


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike[str]) -> Iterator[Path]:
    """Yields a temporary path in the same directory; renames it to ``path`` on success."""
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    clean_stale(target.parent, target.name)
    fd, tmp = tempfile.mkstemp(prefix=_tmp_prefix(target.name), dir=target.parent)
    os.close(fd)
    try:
        yield Path(tmp)
        os.chmod(tmp, 0o666 & ~_UMASK)  # mkstemp makes 0600; give the file the usual permissions
        os.replace(tmp, target)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise


def _why_not(err: OSError) -> str:
    return err.strerror or type(err).__name__


def _writable_dir(directory: Path, what: str) -> None:
    """Raises InputError unless files can be created in the existing ``directory``."""
    try:
        fd, probe = tempfile.mkstemp(prefix=_tmp_prefix("probe"), dir=directory)
    except OSError as exc:
        raise InputError(f"invalid {what}: cannot write in {directory}: {_why_not(exc)}") from None
    os.close(fd)
    os.unlink(probe)


def _nearest_existing(path: Path) -> Path:
    p = path
    while not os.path.lexists(p) and p != p.parent:
        p = p.parent
    return p


def _check_parent_chain(target: Path, what: str) -> None:
    """``target`` does not exist: its nearest existing ancestor must be a writable directory."""
    base = _nearest_existing(target.parent)
    if not base.is_dir():
        raise InputError(f"invalid {what}: {base} is an existing file, not a directory")
    _writable_dir(base, what)


def check_output_file(path: str | os.PathLike[str], what: str = "--out") -> Path:
    """Checks, before any computation, that the file ``path`` can be written (atomically); returns it
    as an absolute path (the file a symbolic link points to, for a link). An existing device, pipe or
    socket is refused: the atomic write would replace it with a file."""
    target = Path(os.path.abspath(path))
    if target.is_symlink():  # a link stands for the file it points to (the link itself is kept)
        real = Path(os.path.realpath(target))
        if not real.exists():
            raise InputError(f"invalid {what}: {target} is a symbolic link to {real}, which does not exist")
        target = real
    if target.is_dir():
        raise InputError(f"invalid {what}: {target} is a directory; give a file name")
    if os.path.lexists(target) and not target.is_file():
        raise InputError(
            f"invalid {what}: {target} is not a regular file (a device, pipe or socket); give a file name"
        )
    if os.path.lexists(target) or target.parent.is_dir():
        if not target.parent.is_dir():
            raise InputError(f"invalid {what}: {target.parent} is not a directory")
        _writable_dir(target.parent, what)
    else:
        _check_parent_chain(target, what)
    return target


RESULT_SUFFIXES = frozenset({".json", ".jsonl", ".csv", ".parquet", ".png", ".txt", ".log", ".toml", ".html",
                             ".rdm", ".oem", ".czml"})
"""The types of the files a result directory holds (summary, tables, events, plots, logs, the scenario it
came from, its report, the exchange messages of a lifetime or compliance run)."""
RUNS_DIR = "runs"
"""The one sub-directory a result may hold: the campaign of a lifetime or compliance prediction's runs
(recognised by its manifest.json)."""
_FOREIGN_SHOWN = 3


def _resolve_link(target: Path, what: str) -> Path:
    """``target`` itself, or the directory a symbolic link ``target`` points to."""
    if not target.is_symlink():
        return target
    real = Path(os.path.realpath(target))
    if not real.exists():
        raise InputError(f"invalid {what}: {target} is a symbolic link to {real}, which does not exist")
    return real


def _entries(directory: Path) -> list[os.DirEntry[str]]:
    return [e for e in os.scandir(directory) if not e.name.startswith(_INNER_STAGE)]


def is_previous_result(directory: Path) -> bool:
    """An existing directory a new result may replace as a whole: empty, or regular files only, either all
    of :data:`RESULT_FILES` or a ``summary.json`` and files of the types in :data:`RESULT_SUFFIXES` (then
    also the :data:`RUNS_DIR` campaign of a lifetime or compliance prediction)."""
    entries = _entries(directory)
    names = {e.name for e in entries}
    runs = [e for e in entries if e.name == RUNS_DIR and e.is_dir(follow_symlinks=False)
            and os.path.isfile(os.path.join(e.path, "manifest.json"))]
    if not all(e.is_file(follow_symlinks=False) for e in entries if e not in runs):
        return False
    if runs:
        if "summary.json" not in names:
            return False
        names -= {RUNS_DIR}
    typed = all(os.path.splitext(n)[1] in RESULT_SUFFIXES and not n.startswith(".") for n in names)
    return names <= RESULT_FILES or ("summary.json" in names and typed)


def check_output_dir(path: str | os.PathLike[str], what: str = "--out") -> Path:
    """Checks, before any computation, that a run's output directory ``path`` can be written: new, or an
    existing directory that is empty or holds a previous result (replaced as a whole), where files can be
    created. A symbolic link stands for the directory it points to. Returns the absolute path (the link's
    target for a link)."""
    target = _resolve_link(Path(os.path.abspath(path)), what)
    if os.path.lexists(target):
        if not target.is_dir():
            raise InputError(f"invalid {what}: {target} is an existing file, not a directory")
        try:
            previous = is_previous_result(target)
            names = sorted(e.name for e in _entries(target))
        except OSError as exc:
            raise InputError(f"invalid {what}: cannot read {target}: {_why_not(exc)}") from None
        if not previous:
            shown = ", ".join(names[:_FOREIGN_SHOWN]) + (", ..." if len(names) > _FOREIGN_SHOWN else "")
            raise InputError(
                f"invalid {what}: {target} is not empty and holds no deorbit result ({shown}); a result "
                "replaces its directory as a whole: give a new or empty directory"
            )
        _writable_dir(target, what)
    else:
        _check_parent_chain(target, what)
    return target


def _holds_cwd(target: Path) -> bool:
    try:
        cwd = Path(os.getcwd()).resolve()
        return cwd == target.resolve() or target.resolve() in cwd.parents
    except OSError:
        return True


def _exchange(a: Path, b: Path) -> bool:
    """Swaps two directory entries in one atomic step (Linux renameat2 RENAME_EXCHANGE); False if the
    system or file system cannot."""
    import ctypes
    import sys

    if not sys.platform.startswith("linux"):
        return False
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        renameat2 = libc.renameat2
    except (OSError, AttributeError):
        return False
    at_fdcwd, rename_exchange = -100, 2
    renameat2.argtypes = [ctypes.c_int, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_uint]
    rc = renameat2(at_fdcwd, os.fsencode(a), at_fdcwd, os.fsencode(b), rename_exchange)
    return rc == 0


def _remove(entry: Path) -> None:
    if entry.is_dir() and not entry.is_symlink():
        shutil.rmtree(entry)
    else:
        entry.unlink()


def _replace_in_place(stage: Path, target: Path) -> None:
    """The target cannot be swapped (it holds the working directory, or its parent is not writable): the
    previous result's files go, then the new ones move in one by one (each atomically), summary last."""
    for entry in _entries(target):
        p = Path(entry.path)
        if p != stage:
            _remove(p)
    for p in sorted(stage.iterdir(), key=lambda p: (p.name == "summary.json", p.name)):
        os.replace(p, target / p.name)
    shutil.rmtree(stage, ignore_errors=True)


def _commit(stage: Path, target: Path, inner: bool, what: str) -> None:
    """Puts the complete result in ``stage`` at ``target``, replacing what was there as a whole."""
    if os.path.lexists(target) and not is_previous_result(target):  # other files appeared during the run
        raise InputError(
            f"invalid {what}: {target} now holds other files than a deorbit result: nothing written"
        )
    if inner:
        _replace_in_place(stage, target)
        return
    if not os.path.lexists(target):
        os.rename(stage, target)
        return
    if _holds_cwd(target):
        _replace_in_place(stage, target)
        return
    with contextlib.suppress(OSError):
        os.chmod(stage, target.stat().st_mode & 0o7777)
    if _exchange(stage, target):
        shutil.rmtree(stage, ignore_errors=True)  # the old result, now under the temporary name
        return
    old = Path(tempfile.mkdtemp(prefix=_tmp_prefix(target.name), dir=target.parent))
    os.rename(target, old / "old")  # no atomic swap here: move the old result aside, the new one in
    try:
        os.rename(stage, target)
    except BaseException:
        os.rename(old / "old", target)
        raise
    finally:
        shutil.rmtree(old, ignore_errors=True)


def _reserve(parent: Path, prefix: str) -> Path:
    """A temporary directory name of this process in ``parent``, not created: the run makes it when it
    writes its first file (its writers make their parent directories)."""
    stage = Path(tempfile.mkdtemp(prefix=prefix, dir=parent))
    stage.rmdir()
    return stage


@contextlib.contextmanager
def staged_output_dir(path: str | os.PathLike[str], what: str = "--out") -> Iterator[Path]:
    """Checks that the output directory ``path`` can be written (raising :class:`InputError` before
    anything is computed), yields the path of a temporary directory to write the result into (made by the
    first write), and on success puts the result at ``path`` as a whole (see the module's docstring). On
    an error or Ctrl-C nothing changes."""
    target = check_output_dir(path, what)
    parent = target.parent
    parent.mkdir(parents=True, exist_ok=True)
    clean_stale(parent, target.name)
    inner = False
    try:
        stage = _reserve(parent, _tmp_prefix(target.name))
    except OSError:  # the parent is not writable but the directory is: stage inside it
        target.mkdir(exist_ok=True)
        clean_stale(target, "deorbit")
        stage = _reserve(target, f"{_INNER_STAGE}{os.getpid()}-")
        inner = True
    try:
        yield stage
        stage.mkdir(mode=0o777, exist_ok=True)
        _commit(stage, target, inner, what)
    except BaseException:
        shutil.rmtree(stage, ignore_errors=True)
        raise


def _jsonable(x: Any) -> Any:
    if isinstance(x, dict):
        return {k: _jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_jsonable(v) for v in x]
    np = sys.modules.get("numpy")  # numpy values exist only where numpy was imported: never import it here
    if np is not None:
        if isinstance(x, np.ndarray):
            return _jsonable(x.tolist())
        if isinstance(x, (np.floating,)):
            x = float(x)
        if isinstance(x, (np.integer,)):
            return int(x)
        if isinstance(x, (np.bool_,)):
            return bool(x)
    if isinstance(x, float) and not math.isfinite(x):
        return None
    return x


def write_json(path: str | os.PathLike[str], data: dict[str, Any]) -> None:
    with atomic_path(path) as tmp:
        tmp.write_text(json.dumps(_jsonable(data), indent=2, sort_keys=False) + "\n")


def write_table(
    path: str | os.PathLike[str],
    columns: Mapping[str, Any],
    fmt: str = "parquet",
    metadata: dict[str, str] | None = None,
) -> Path:
    """Writes equal-length 1-D columns (a :class:`deorbit._native.Columns`, or a mapping of name -> array)
    as Parquet (default) or CSV. Returns the final path.

    Parquet is written by the native writer (``crates/deorbit-io``: one row group, plain encoding,
    Snappy, the schema metadata ``metadata``) from a ``Columns`` as it is, without numpy or pyarrow, or
    from numpy columns of float64, int64, int32, int8, bool or text; a column of another type (uint8,
    float32, objects, ...) sends the whole table through pyarrow instead (:func:`write_table_pyarrow`),
    which reads back alike."""
    target = Path(path)
    if fmt == "csv":
        import numpy as np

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
    target = target.with_suffix(".parquet")
    native = columns if isinstance(columns, _native.Columns) else _native_columns(columns)
    if native is None:
        return write_table_pyarrow(target, columns, metadata)
    with atomic_path(target) as tmp:
        _native.write_parquet(tmp, native, {k: str(v) for k, v in (metadata or {}).items()})
    return target


_NATIVE_KINDS = {("f", 8), ("i", 8), ("i", 4), ("i", 1), ("b", 1)}


def _native_columns(columns: Mapping[str, Any]) -> _native.Columns | None:
    """The numpy columns as a native table; None if one has a type the native writer does not take."""
    import numpy as np

    out = _native.Columns()
    for name, values in columns.items():
        a = np.asarray(values)
        if a.ndim != 1:
            return None
        if a.dtype.kind == "U":
            out.insert(name, a.tolist())
        elif (a.dtype.kind, a.dtype.itemsize) in _NATIVE_KINDS and a.dtype.isnative:
            out.insert(name, a)
        else:
            return None
    return out


def write_table_pyarrow(
    path: str | os.PathLike[str], columns: Mapping[str, Any], metadata: dict[str, str] | None = None
) -> Path:
    """Writes equal-length 1-D columns as Parquet through pyarrow (plain encoding, Snappy); the way
    every table was written before the native writer, kept for the column types that writer does not
    take."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    target = Path(path).with_suffix(".parquet")
    table = pa.Table.from_arrays([_arrow_array(columns[n]) for n in columns], names=list(columns))
    if metadata:
        table = table.replace_schema_metadata(
            {**(table.schema.metadata or {}), **{k: str(v) for k, v in metadata.items()}}
        )
    with atomic_path(target) as tmp:
        # plain encoding: float samples rarely repeat, and dictionary pages cost 5x the write time
        pq.write_table(table, tmp, use_dictionary=False)
    return target


def _arrow_array(values: Any) -> Any:
    """A pyarrow array of a 1-D column; fixed-width numbers are wrapped without copying or converting,
    booleans and text are built from their buffers, all without pyarrow's `pa.array` path, which imports
    pandas (≈ 0.3 s, and as much again when the interpreter exits) when it is installed."""
    import numpy as np
    import pyarrow as pa
    a = np.asarray(values)
    if a.ndim == 1 and a.dtype.kind in "iuf" and a.dtype.isnative:
        a = np.ascontiguousarray(a)
        return pa.Array.from_buffers(pa.from_numpy_dtype(a.dtype), len(a), [None, pa.py_buffer(a)])
    if a.ndim == 1 and a.dtype.kind == "b":  # Arrow packs booleans eight to a byte, least significant first
        bits = np.packbits(a.astype(np.uint8), bitorder="little")
        return pa.Array.from_buffers(pa.bool_(), len(a), [None, pa.py_buffer(bits)])
    if a.ndim == 1 and a.dtype.kind == "U":  # text (a mission's phase and mode): UTF-8 bytes and offsets
        encoded = [s.encode("utf-8") for s in a.tolist()]
        ends = np.cumsum([len(b) for b in encoded], dtype=np.int64)
        if len(ends) == 0 or ends[-1] < 2**31:  # 32-bit offsets (Arrow's `string`, as pa.array gives)
            offsets = np.concatenate([np.zeros(1, np.int32), ends.astype(np.int32)])
            data = pa.py_buffer(b"".join(encoded))
            return pa.Array.from_buffers(pa.string(), len(a), [None, pa.py_buffer(offsets), data])
    return pa.array(a)
