"""Small helpers shared by the command and housekeeping payload codecs (big-endian ``struct``)."""

from __future__ import annotations

import enum
import math
import struct
from typing import TypeVar

from deorbit.fsw.ids import ErrorCode

E = TypeVar("E", bound=enum.IntEnum)


class ArgumentError(ValueError):
    """A command argument is malformed or outside its allowed range.

    ``field`` names the argument, ``allowed`` the allowed range in words, ``code`` is the
    :class:`~deorbit.fsw.ids.ErrorCode` the flight side reports.
    """

    def __init__(self, field: str, allowed: str, value: object, code: ErrorCode = ErrorCode.ARGUMENT_OUT_OF_RANGE):
        super().__init__(f"{field} = {value!r} is not allowed; allowed: {allowed}")
        self.field = field
        self.allowed = allowed
        self.value = value
        self.code = code


def check_range(field: str, value: float, lo: float, hi: float, *, lo_open: bool = False) -> None:
    """Raise :class:`ArgumentError` unless ``value`` is finite and in [lo, hi] (or (lo, hi])."""
    bad = (
        not isinstance(value, int | float)
        or isinstance(value, bool)
        or not math.isfinite(value)
        or value > hi
        or value < lo
        or (lo_open and value <= lo)
    )
    if bad:
        bracket = "(" if lo_open else "["
        raise ArgumentError(field, f"{bracket}{lo}, {hi}]", value)


def check_int(field: str, value: int, lo: int, hi: int) -> None:
    if not isinstance(value, int) or isinstance(value, bool) or not lo <= value <= hi:
        raise ArgumentError(field, f"integer in [{lo}, {hi}]", value)


def check_count(field: str, items: tuple, lo: int, hi: int) -> None:
    if not lo <= len(items) <= hi:
        raise ArgumentError(field, f"between {lo} and {hi} entries", len(items))


class Reader:
    """Sequential ``struct`` reader that raises :class:`ArgumentError` (malformed) on short data."""

    def __init__(self, data: bytes, what: str) -> None:
        self._data = bytes(data)
        self._pos = 0
        self._what = what

    def take(self, fmt: str) -> tuple:
        size = struct.calcsize(fmt)
        if self._pos + size > len(self._data):
            raise ArgumentError(self._what, f"at least {self._pos + size} bytes", len(self._data),
                                ErrorCode.MALFORMED_ARGUMENTS)
        values = struct.unpack_from(fmt, self._data, self._pos)
        self._pos += size
        return values

    def take_bytes(self, n: int) -> bytes:
        if n < 0 or self._pos + n > len(self._data):
            raise ArgumentError(self._what, f"at least {self._pos + n} bytes", len(self._data),
                                ErrorCode.MALFORMED_ARGUMENTS)
        chunk = self._data[self._pos:self._pos + n]
        self._pos += n
        return chunk

    def finish(self) -> None:
        if self._pos != len(self._data):
            raise ArgumentError(self._what, f"exactly {self._pos} bytes", len(self._data),
                                ErrorCode.MALFORMED_ARGUMENTS)


def enum_value(field: str, enum_type: type[E], raw: int) -> E:
    """``enum_type(raw)``, or :class:`ArgumentError` listing the allowed values."""
    try:
        return enum_type(raw)
    except ValueError:
        allowed = ", ".join(f"{m.value} ({m.name.lower()})" for m in enum_type)
        raise ArgumentError(field, allowed, raw) from None
