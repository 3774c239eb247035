"""Reading a user's input files with their size bounded before the content is read, and checking the
numeric arguments of the public Python functions.

Every file the command line reads on a user's behalf (scenario, campaign, budget and space-weather files)
goes through :func:`read_bounded_bytes`: a regular file larger than the limit is refused from its size
alone, and anything else (``/dev/zero``, a pipe) is read up to one byte past the limit, so no input can
make deorbit read until it runs out of memory.
"""

from __future__ import annotations

import math
import os
import stat
from pathlib import Path

from deorbit.errors import InputError

MAX_INPUT_BYTES = 64 * 1024 * 1024
"""The largest input file read (64 MiB): the shipped CSSI space-weather table is under 3 MiB and a
scenario or campaign file a few kB."""
_CHUNK_BYTES = 1024 * 1024


class ArgumentError(InputError, ValueError):
    """A public function's argument is not a finite number in its range (a :class:`ValueError` too, as
    Python's own functions raise)."""


def _size_text(n: int) -> str:
    return f"{n / (1024 * 1024):g} MiB" if n >= 1024 * 1024 else f"{n} bytes"


def read_bounded_bytes(
    path: str | Path,
    what: str = "file",
    limit: int = MAX_INPUT_BYTES,
    error: type[InputError] = InputError,
) -> bytes:
    """The bytes of the file at ``path``, at most ``limit`` of them; a directory, an unreadable file or one
    larger than ``limit`` raises ``error`` naming ``what`` and the path."""
    p = Path(path)
    too_big = f"cannot read {what} {p}: it is larger than the {_size_text(limit)} allowed"
    try:
        fd = os.open(p, os.O_RDONLY)
    except IsADirectoryError:
        raise error(f"cannot read {what} {p}: it is a directory") from None
    except OSError as exc:
        raise error(f"cannot read {what} {p}: {exc.strerror or exc}") from None
    try:
        info = os.fstat(fd)
        if stat.S_ISDIR(info.st_mode):
            raise error(f"cannot read {what} {p}: it is a directory")
        if stat.S_ISREG(info.st_mode) and info.st_size > limit:
            raise error(too_big)
        parts: list[bytes] = []
        total = 0
        while total <= limit:
            chunk = os.read(fd, min(_CHUNK_BYTES, limit + 1 - total))
            if not chunk:
                break
            parts.append(chunk)
            total += len(chunk)
        if total > limit:
            raise error(too_big)
        return b"".join(parts)
    except OSError as exc:
        raise error(f"cannot read {what} {p}: {exc.strerror or exc}") from None
    finally:
        os.close(fd)


def read_bounded_text(
    path: str | Path,
    what: str = "file",
    limit: int = MAX_INPUT_BYTES,
    error: type[InputError] = InputError,
) -> str:
    """The UTF-8 text of a user's file (size bounded as :func:`read_bounded_bytes`); a binary file raises
    ``error`` naming the byte and its line."""
    data = read_bounded_bytes(path, what, limit, error)
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = data[: exc.start].count(b"\n") + 1
        raise error(
            f"{path}: not UTF-8 text (byte 0x{data[exc.start]:02x} on line {line}); save the {what} as UTF-8"
        ) from None


def read_json_object(
    path: str | Path,
    what: str = "JSON file",
    limit: int = MAX_INPUT_BYTES,
    error: type[InputError] = InputError,
) -> dict:
    """The JSON object in a user's file (size bounded as :func:`read_bounded_bytes`); a file that is not
    UTF-8, not JSON, nested too deeply or not an object raises ``error`` naming ``what`` and the path."""
    import json

    text = read_bounded_text(path, what, limit, error)
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise error(
            f"cannot read {what} {path}: not valid JSON ({exc.msg} at line {exc.lineno}, column {exc.colno})"
        ) from None
    except RecursionError:
        raise error(f"cannot read {what} {path}: its JSON is nested too deeply") from None
    if not isinstance(data, dict):
        raise error(f"cannot read {what} {path}: expected a JSON object, got a {type(data).__name__}")
    return data


def check_number(
    name: str,
    value: object,
    lo: float = -math.inf,
    hi: float = math.inf,
    *,
    lo_open: bool = False,
    hi_open: bool = False,
    unit: str = "",
) -> float:
    """``value`` as a float if it is a finite number in the interval; else :class:`InputError` naming the
    argument ``name``, the interval (with its unit) and the value."""
    u = f" {unit}" if unit else ""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        try:  # numpy scalars
            value = float(value)  # type: ignore[arg-type]
        except (TypeError, ValueError):
            raise ArgumentError(f"invalid {name}: must be a number, got {value!r}") from None
    x = float(value)
    if not math.isfinite(x):
        raise ArgumentError(f"invalid {name}: must be finite, got {x}")
    below = x < lo or (lo_open and x == lo)
    above = x > hi or (hi_open and x == hi)
    if below or above:
        parts = []
        if math.isfinite(lo):
            parts.append(f"{'>' if lo_open else '>='} {lo:g}")
        if math.isfinite(hi):
            parts.append(f"{'<' if hi_open else '<='} {hi:g}")
        raise ArgumentError(f"invalid {name}: must be {' and '.join(parts)}{u}, got {x:g}{u}")
    return x


__all__ = [
    "MAX_INPUT_BYTES",
    "ArgumentError",
    "check_number",
    "read_bounded_bytes",
    "read_bounded_text",
    "read_json_object",
]
