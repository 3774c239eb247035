"""Campaign output directory: ``manifest.json``, one Parquet file per finished chunk, and a lock.

Layout::

    out_dir/manifest.json              campaign + base scenario text, seed, runs, code version, sessions
    out_dir/runs/chunk-000000.parquet  one file per finished chunk, written atomically (temp + os.replace)
    out_dir/.lock                      host and pid of the process running the campaign

A chunk file exists only once all its runs are finished, so the set of finished runs is the union of the
``run_index`` columns of the chunk files; a campaign killed at any moment loses only unfinished chunks.

Every chunk carries, in its Parquet metadata, the campaign it belongs to (seed, kind, run count and a hash of
the campaign and base scenario texts), and page checksums. A chunk is read only after it is checked against the
manifest: unreadable (truncated, damaged), not a chunk of a campaign, or of another campaign, it is reported by
name (:class:`CampaignError`); resuming with ``repair`` moves such files aside as ``*.damaged`` and reruns their
runs.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import re
import socket
import time
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from dataclasses import field as dataclass_field
from pathlib import Path
from typing import Any

import pyarrow as pa
import pyarrow.compute as pc
import pyarrow.parquet as pq

from .errors import CampaignError
from .seeds import run_seed
from .spec import MAX_RUNS, CampaignSpec

MANIFEST = "manifest.json"
RUNS_DIR = "runs"
LOCK = ".lock"
FORMAT = "deorbit-campaign/1"
FIXED_COLUMNS = ("run_index", "seed", "status", "error", "wall_time_s")
DAMAGED_SUFFIX = ".damaged"
CHUNK_METADATA_KEY = b"deorbit.campaign"
MAX_LISTED_CHUNKS = 10  # unusable chunk files named in one message
SEEDS_CHECKED_PER_CHUNK = 3  # run seeds recomputed per chunk (first, middle, last row): ~30 us each
_CHUNK = re.compile(r"^chunk-(\d{6,})\.parquet$")
_NUMBERED = re.compile(r"^chunk-(\d{6,})\.parquet(\.damaged(\.\d+)?)?$")  # chunk numbers in use
# temporaries of write_json_atomic, write_chunk (.<name>.tmp-<pid>) and deorbit._io.atomic_path
# (.<name>.tmp-<pid>-<random>; formerly .<name>.<random>.tmp)
_TEMPORARY = re.compile(r"^\..+\.tmp(-(?P<pid>\d+)(-[A-Za-z0-9_]*)?)?$")
_STATUSES = ("ok", "error")
_REQUIRED_COLUMNS = {
    "run_index": pa.types.is_integer,
    "seed": pa.types.is_integer,
    "status": lambda t: pa.types.is_string(t) or pa.types.is_large_string(t),
}
# manifest keys a campaign directory cannot do without, and their JSON types
_MANIFEST_KEYS: dict[str, tuple[type, str]] = {
    "format": (str, "a string"),
    "campaign_text": (str, "a string (the campaign file)"),
    "base_text": (str, "a string (the base scenario file)"),
    "kind": (str, "a string"),
    "runner": (str, "a string ('module:function')"),
    "seed": (int, "an integer >= 0"),
    "runs": (int, f"an integer from 1 to {MAX_RUNS:,}"),
    "sessions": (list, "a list"),
}


def _sync_directory(folder: Path) -> None:
    """Make a rename in ``folder`` durable (where the platform allows opening a directory)."""
    with contextlib.suppress(OSError):
        fd = os.open(folder, os.O_RDONLY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)


def write_json_atomic(path: Path, data: dict[str, Any]) -> None:
    """Write ``data`` as JSON to ``path`` via a temporary file, fsync and ``os.replace``."""
    tmp = path.with_name(f".{path.name}.tmp-{os.getpid()}")
    try:
        with open(tmp, "w", encoding="utf-8") as handle:
            json.dump(data, handle, indent=2, sort_keys=False)
            handle.write("\n")
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp, path)
    except OSError as exc:
        with contextlib.suppress(OSError):
            tmp.unlink()
        raise CampaignError(f"cannot write {str(path)!r}: {exc.strerror or exc}") from exc
    _sync_directory(path.parent)


def spec_hash(campaign_text: str, base_text: str) -> str:
    """SHA-256 of the campaign and base scenario texts: the identity of a campaign's inputs."""
    digest = hashlib.sha256()
    for text in (campaign_text, base_text):
        data = text.encode("utf-8", "surrogatepass")
        digest.update(len(data).to_bytes(8, "little"))
        digest.update(data)
    return digest.hexdigest()


def read_manifest(out_dir: str | Path) -> dict[str, Any]:
    """The manifest of a campaign directory, checked for the keys a campaign needs.

    :class:`CampaignError` naming the file if there is none, it is not JSON, or a key is missing or mistyped.
    """
    path = Path(out_dir) / MANIFEST
    where = str(path)
    if not Path(out_dir).is_dir():
        what = "does not exist" if not Path(out_dir).exists() else "is not a directory"
        raise CampaignError(f"{str(out_dir)!r} is not a campaign directory (it {what})")
    if not path.exists() and not path.is_symlink():
        raise CampaignError(f"{str(out_dir)!r} is not a campaign directory (no {MANIFEST})")
    if path.is_dir():
        raise CampaignError(f"{where!r} is a directory, not a campaign manifest")
    from deorbit._input import read_bounded_bytes

    raw = read_bounded_bytes(path, "campaign manifest", error=CampaignError)  # (size bounded first)
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise CampaignError(f"{where!r} is damaged: not UTF-8 text (byte {exc.start})") from exc
    try:
        manifest = json.loads(text)
    except json.JSONDecodeError as exc:
        raise CampaignError(
            f"{where!r} is damaged: not valid JSON ({exc.msg} at line {exc.lineno}, column {exc.colno}); "
            "the campaign cannot be resumed or summarized from it"
        ) from exc
    except RecursionError:
        raise CampaignError(f"{where!r} is damaged: its JSON nests too deeply") from None
    if not isinstance(manifest, dict):
        raise CampaignError(
            f"{where!r} is damaged: a JSON object was expected, found {type(manifest).__name__}"
        )
    if manifest.get("format") != FORMAT:
        found = manifest.get("format")
        what = "has no 'format'" if found is None else f"has an unknown format {found!r}"
        raise CampaignError(f"{where!r} {what} (expected {FORMAT!r}): not a deorbit campaign manifest")
    missing = [key for key in _MANIFEST_KEYS if key not in manifest]
    if missing:
        raise CampaignError(
            f"{where!r} is damaged: missing key(s) {', '.join(repr(k) for k in missing)} "
            "(it was edited or not written by deorbit); the campaign cannot be resumed or summarized from it"
        )
    for key, (kind, described) in _MANIFEST_KEYS.items():
        value = manifest[key]
        wrong = not isinstance(value, kind) or isinstance(value, bool)
        if not wrong and key == "seed":
            wrong = value < 0
        if not wrong and key == "runs":
            wrong = not 1 <= value <= MAX_RUNS
        if wrong:
            raise CampaignError(f"{where!r} is damaged: {key!r} must be {described}, found {_short(value)}")
    return manifest


def _short(value: Any) -> str:
    text = json.dumps(value) if not isinstance(value, str) else repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def manifest_spec(out_dir: str | Path, manifest: dict[str, Any] | None = None) -> CampaignSpec:
    """The validated campaign stored in a directory's manifest, checked to agree with the manifest."""
    manifest = read_manifest(out_dir) if manifest is None else manifest
    where = str(Path(out_dir) / MANIFEST)
    try:
        spec = CampaignSpec.from_texts(
            manifest["campaign_text"], manifest["base_text"], manifest.get("campaign_file")
        )
    except CampaignError as exc:
        raise CampaignError(f"{where!r}: the campaign stored in it is invalid: {exc}") from exc
    for key, stored in (("seed", spec.seed), ("runs", spec.runs), ("kind", spec.kind)):
        if manifest[key] != stored:
            raise CampaignError(
                f"{where!r} is damaged: {key!r} is {manifest[key]!r} but the campaign text it holds says "
                f"{stored!r}"
            )
    return spec


@dataclass(frozen=True)
class ChunkIdentity:
    """What every chunk of one campaign records in its metadata (and is checked against)."""

    seed: int
    runs: int
    kind: str
    spec_sha256: str

    @classmethod
    def of(cls, manifest: dict[str, Any]) -> ChunkIdentity:
        return cls(
            int(manifest["seed"]),
            int(manifest["runs"]),
            str(manifest["kind"]),
            spec_hash(manifest["campaign_text"], manifest["base_text"]),
        )

    def metadata(self) -> dict[bytes, bytes]:
        data = {"format": FORMAT, "seed": self.seed, "runs": self.runs, "kind": self.kind}
        data["spec_sha256"] = self.spec_sha256
        return {CHUNK_METADATA_KEY: json.dumps(data).encode("utf-8")}


class _Unusable(Exception):
    """A chunk file that cannot be used; the message says why (its path is added by the caller)."""


def _runs_folder(out_dir: str | Path) -> Path | None:
    runs = Path(out_dir) / RUNS_DIR
    if not runs.exists() and not runs.is_symlink():
        return None
    if not runs.is_dir():
        raise CampaignError(
            f"{str(runs)!r} is not a directory: it must hold the campaign's chunk files; move or delete it "
            "(resuming then reruns the runs it should have held)"
        )
    return runs


def _listing(folder: Path) -> list[Path]:
    try:
        return list(folder.iterdir())
    except OSError as exc:
        raise CampaignError(f"cannot list {str(folder)!r}: {exc.strerror or exc}") from exc


def chunk_files(out_dir: str | Path) -> list[Path]:
    """The chunk files (not yet checked), in chunk-number order."""
    runs = _runs_folder(out_dir)
    if runs is None:
        return []
    found = [(int(m.group(1)), p) for p in _listing(runs) if (m := _CHUNK.match(p.name))]
    return [p for _, p in sorted(found)]


def next_chunk_number(out_dir: str | Path) -> int:
    """One more than the highest chunk number in use (also by files moved aside as damaged)."""
    runs = _runs_folder(out_dir)
    if runs is None:
        return 0
    numbers = [int(m.group(1)) for p in _listing(runs) if (m := _NUMBERED.match(p.name))]
    return max(numbers) + 1 if numbers else 0


def read_chunk(path: Path, identity: ChunkIdentity, columns: list[str] | None = None) -> pa.Table:
    """The table of one chunk file (``columns`` only, if given), checked to belong to the campaign
    ``identity``; :class:`CampaignError` naming the file and what is wrong."""
    try:
        return _read_checked(path, identity, columns)
    except _Unusable as exc:
        raise CampaignError(f"{str(path)!r} {exc}") from None


def _read_checked(path: Path, identity: ChunkIdentity, columns: list[str] | None) -> pa.Table:
    try:
        schema = pq.read_schema(path)
    except (OSError, pa.ArrowException, ValueError) as exc:
        raise _Unusable(f"is not a readable Parquet file (truncated or damaged: {_first_line(exc)})") from exc
    _check_identity(schema.metadata or {}, identity)
    for name, is_type in _REQUIRED_COLUMNS.items():
        index = schema.get_field_index(name)
        if index < 0:
            raise _Unusable(f"has no {name!r} column: it is not a chunk of a deorbit campaign")
        if not is_type(schema.field(index).type):
            raise _Unusable(f"has a {name!r} column of type {schema.field(index).type}: it is damaged")
    wanted = None if columns is None else list(dict.fromkeys([*_REQUIRED_COLUMNS, *columns]))
    try:
        table = pq.read_table(path, columns=wanted, page_checksum_verification=True)
    except (OSError, pa.ArrowException, ValueError) as exc:
        raise _Unusable(f"is damaged: its data cannot be read ({_first_line(exc)})") from exc
    _check_rows(table, identity)
    return table


def _first_line(exc: BaseException) -> str:
    text = str(exc).strip().splitlines()
    return text[0] if text else type(exc).__name__


def _check_identity(metadata: dict[bytes, bytes], identity: ChunkIdentity) -> None:
    raw = metadata.get(CHUNK_METADATA_KEY)
    if raw is None:
        return  # written before chunks carried their campaign; the rows are still checked
    try:
        found = json.loads(raw.decode("utf-8"))
    except ValueError as exc:  # (UnicodeDecodeError and JSONDecodeError are ValueErrors)
        raise _Unusable(f"is damaged: its campaign metadata is unreadable ({exc})") from exc
    if not isinstance(found, dict):
        raise _Unusable("is damaged: its campaign metadata is not a JSON object")
    if found.get("format") != FORMAT:
        raise _Unusable(f"was written in format {found.get('format')!r}, not {FORMAT!r}")
    for key, expected in (
        ("seed", identity.seed),
        ("kind", identity.kind),
        ("runs", identity.runs),
        ("spec_sha256", identity.spec_sha256),
    ):
        if found.get(key) != expected:
            shown = (lambda v: str(v)[:12]) if key == "spec_sha256" else repr
            detail = " (the campaign or base scenario text differs)" if key == "spec_sha256" else ""
            raise _Unusable(
                f"belongs to another campaign: its {key} is {shown(found.get(key))}, this campaign's is "
                f"{shown(expected)}{detail}"
            )


def _check_rows(table: pa.Table, identity: ChunkIdentity) -> None:
    if table.num_rows == 0:
        raise _Unusable("holds no runs: it is damaged")
    indices = table.column("run_index").to_pylist()
    if any(i is None for i in indices):
        raise _Unusable("has a run without a run_index: it is damaged")
    bad = [i for i in indices if not 0 <= i < identity.runs]
    if bad:
        raise _Unusable(
            f"holds run {bad[0]}, outside this campaign's runs 0..{identity.runs - 1}: it belongs to another "
            "campaign"
        )
    if len(set(indices)) != len(indices):
        raise _Unusable("holds a run twice: it is damaged")
    statuses = set(table.column("status").to_pylist())
    if not statuses <= set(_STATUSES):
        odd = sorted(str(s) for s in statuses - set(_STATUSES))
        raise _Unusable(f"has run status(es) {', '.join(odd)} (allowed: ok, error): it is damaged")
    seeds = table.column("seed").to_pylist()
    count = len(indices)
    for row in sorted({0, count // 2, count - 1})[:SEEDS_CHECKED_PER_CHUNK]:
        expected = run_seed(identity.seed, indices[row])
        if seeds[row] != expected:
            raise _Unusable(
                f"holds run {indices[row]} with seed {seeds[row]}, but run {indices[row]} of this campaign "
                f"(seed {identity.seed}) has seed {expected}: it belongs to another campaign"
            )


@dataclass
class ChunkScan:
    """The chunk files of a directory, checked: the usable ones (with their tables) and the others."""

    good: list[tuple[Path, pa.Table]] = dataclass_field(default_factory=list)
    bad: list[tuple[Path, str]] = dataclass_field(default_factory=list)

    @property
    def finished(self) -> set[int]:
        done: set[int] = set()
        for _, table in self.good:
            done.update(int(i) for i in table.column("run_index").to_pylist())
        return done

    def problem(self, out_dir: str | Path) -> str:
        """One message naming the unusable chunk files and what to do."""
        lines = [f"  {path.name}: {reason}" for path, reason in self.bad[:MAX_LISTED_CHUNKS]]
        if len(self.bad) > MAX_LISTED_CHUNKS:
            lines.append(f"  ... and {len(self.bad) - MAX_LISTED_CHUNKS} more")
        runs = Path(out_dir) / RUNS_DIR
        return (
            f"{len(self.bad)} chunk file(s) in {str(runs)!r} cannot be used:\n"
            + "\n".join(lines)
            + f"\nresume with repair (deorbit campaign resume {out_dir} --repair) to move them aside as "
            f"*{DAMAGED_SUFFIX} and rerun their runs"
        )


def scan_chunks(
    out_dir: str | Path, manifest: dict[str, Any], columns: Sequence[str] | None = ("run_index",)
) -> ChunkScan:
    """Check every chunk file against ``manifest`` (reading ``columns``; None: all of them)."""
    identity = ChunkIdentity.of(manifest)
    scan = ChunkScan()
    owner: dict[int, str] = {}
    for path in chunk_files(out_dir):
        try:
            table = _read_checked(path, identity, None if columns is None else list(columns))
        except _Unusable as exc:
            scan.bad.append((path, str(exc)))
            continue
        indices = table.column("run_index").to_pylist()
        repeated = [i for i in indices if i in owner]
        if repeated:
            scan.bad.append(
                (path, f"repeats run {repeated[0]} of {owner[repeated[0]]} (a copy of another chunk?)")
            )
            continue
        owner.update((int(i), path.name) for i in indices)
        scan.good.append((path, table))
    return scan


def finished_indices(out_dir: str | Path, manifest: dict[str, Any] | None = None) -> set[int]:
    """Run indices present in the chunk files; :class:`CampaignError` if a chunk file cannot be used."""
    manifest = read_manifest(out_dir) if manifest is None else manifest
    scan = scan_chunks(out_dir, manifest)
    if scan.bad:
        raise CampaignError(scan.problem(out_dir))
    return scan.finished


def move_aside(path: Path) -> Path:
    """Rename an unusable chunk file to ``<name>.damaged`` (``.damaged.1``, ... if taken); return the new path."""
    target = path.with_name(path.name + DAMAGED_SUFFIX)
    number = 0
    while target.exists():
        number += 1
        target = path.with_name(f"{path.name}{DAMAGED_SUFFIX}.{number}")
    try:
        os.replace(path, target)
    except OSError as exc:
        raise CampaignError(f"cannot move {str(path)!r} aside: {exc.strerror or exc}") from exc
    _sync_directory(path.parent)
    return target


def remove_temporaries(out_dir: str | Path) -> None:
    """Delete temporary files left by interrupted writes (of processes no longer running)."""
    for folder in (Path(out_dir), Path(out_dir) / RUNS_DIR):
        if folder.is_dir():
            for path in _listing(folder):
                match = _TEMPORARY.match(path.name)
                if match and path.is_file() and not _alive(match.group("pid")):
                    with contextlib.suppress(OSError):
                        path.unlink()


def _alive(pid: str | None) -> bool:
    """Whether process ``pid`` (of this host) runs, other than this one (None: unknown, taken as gone)."""
    if pid is None or int(pid) == os.getpid():
        return False
    try:
        os.kill(int(pid), 0)
    except ProcessLookupError:
        return False
    except (PermissionError, OverflowError, ValueError):
        return True
    return True


def write_chunk(
    out_dir: str | Path, number: int, rows: list[dict[str, Any]], identity: ChunkIdentity | None = None
) -> Path:
    """Write one finished chunk atomically (temporary file, fsync, rename) and return its path."""
    runs = Path(out_dir) / RUNS_DIR
    path = runs / f"chunk-{number:06d}.parquet"
    tmp = runs / f".{path.name}.tmp-{os.getpid()}"
    table = rows_to_table(rows)
    if identity is not None:
        table = table.replace_schema_metadata(identity.metadata())
    try:
        runs.mkdir(parents=True, exist_ok=True)
        if path.exists():
            raise CampaignError(f"{str(path)!r} already exists; is another process writing this campaign?")
        pq.write_table(table, tmp, write_page_checksum=True)
        with open(tmp, "rb+") as handle:
            os.fsync(handle.fileno())
        os.replace(tmp, path)
    except OSError as exc:
        with contextlib.suppress(OSError):
            tmp.unlink()
        raise CampaignError(
            f"cannot write {str(path)!r}: {exc.strerror or exc}; the chunks written before are kept, resume "
            "the campaign once this is fixed"
        ) from exc
    _sync_directory(runs)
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
    manifest = read_manifest(out_dir)
    manifest_spec(out_dir, manifest)  # the manifest agrees with the campaign it holds
    scan = scan_chunks(out_dir, manifest, columns=None)
    if scan.bad:
        raise CampaignError(scan.problem(out_dir))
    tables = [table for _, table in scan.good]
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
                try:
                    self.path.unlink(missing_ok=True)
                except OSError as exc:
                    raise CampaignError(
                        f"cannot remove the stale lock {str(self.path)!r}: {exc.strerror or exc}"
                    ) from exc
                continue
            except OSError as exc:
                raise CampaignError(
                    f"cannot take the lock {str(self.path)!r}: {exc.strerror or exc} (is the directory "
                    "writable?)"
                ) from exc
            try:
                with os.fdopen(fd, "w") as handle:
                    json.dump(me, handle)
            except OSError as exc:
                self.path.unlink(missing_ok=True)
                raise CampaignError(
                    f"cannot write the lock {str(self.path)!r}: {exc.strerror or exc}"
                ) from exc
            self._held = True
            return self
        raise CampaignError(f"cannot take the lock {str(self.path)!r}")

    def __exit__(self, *exc: object) -> None:
        if self._held:
            with contextlib.suppress(OSError):
                self.path.unlink(missing_ok=True)
            self._held = False

    def _owner(self) -> str:
        try:
            owner = json.loads(self.path.read_text(encoding="utf-8"))
            return f"host {owner.get('host')}, pid {owner.get('pid')}"
        except (OSError, ValueError):
            return "unknown owner"

    def _stale(self) -> bool:
        try:
            owner = json.loads(self.path.read_text(encoding="utf-8"))
        except FileNotFoundError:
            return True
        except (OSError, ValueError):
            return True  # a lock file killed half-written
        if not isinstance(owner, dict):
            return True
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
    "ChunkIdentity",
    "ChunkScan",
    "chunk_files",
    "finished_indices",
    "load_results",
    "manifest_spec",
    "move_aside",
    "read_chunk",
    "read_manifest",
    "rows_to_table",
    "scan_chunks",
    "spec_hash",
    "write_chunk",
]
