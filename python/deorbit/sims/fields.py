"""The one mapping between a kind's scenario fields (units in their names) and its core configuration
(SI): the kind's `config.py` builds the core's dict through it, and the core's input errors are told in
the scenario's names and units from it.

The core's input errors cross the FFI as data (:class:`deorbit.errors.InputError` with ``field`` and
``reason``; :class:`deorbit.errors.LimitError` also with ``value``, ``lo``, ``hi``, ``lo_open``, ``hi_open``,
``unit`` and ``quantity``): nothing here reads the core's sentences.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import Any


@dataclass(frozen=True)
class Field:
    """Where one field of the core's configuration comes from: the scenario's ``path``, the factor from
    the scenario's unit to SI, and the scenario's unit (``""``: a number, or already SI).

    ``per_si`` (instead of ``to_si``): how many of the scenario's unit make one SI unit, where dividing by
    it is the exact conversion (100 cm/s per m/s: ``x / 100`` is correctly rounded, ``x * 0.01`` is not).
    """

    path: str
    to_si: float = 1.0
    unit: str = ""
    per_si: float | None = None

    def si(self, value: float) -> float:
        """``value`` (the scenario's unit) in SI."""
        return value / self.per_si if self.per_si is not None else value * self.to_si

    @property
    def from_si(self) -> float:
        """The factor from SI to the scenario's unit (for messages)."""
        return self.per_si if self.per_si is not None else 1.0 / self.to_si

    @property
    def is_si(self) -> bool:
        return self.per_si is None and self.to_si == 1.0


class FieldMap:
    """Core configuration path -> :class:`Field`. A path not listed is the scenario's own (same name, SI);
    a key ending in ``.`` maps a whole section (``"drag_device."`` -> ``Field("device.")``)."""

    def __init__(self, fields: Mapping[str, Field]) -> None:
        self._fields = dict(fields)

    def si(self, core_path: str, value: float | None) -> float | None:
        """The scenario's value of ``core_path`` in SI (``None`` stays ``None``)."""
        return None if value is None else self._fields[core_path].si(value)

    def each_si(self, core_path: str, values: Iterable[float]) -> list[float]:
        f = self._fields[core_path]
        return [f.si(v) for v in values]

    def field_of(self, core_path: str) -> Field:
        """The scenario field of a core path (an element index ``[i]`` is kept)."""
        base, bracket, index = core_path.partition("[")
        found = self._fields.get(base)
        if found is None:
            sections = [k for k in self._fields if k.endswith(".") and base.startswith(k)]
            if sections:
                key = max(sections, key=len)
                found = Field(self._fields[key].path + base[len(key) :])
            else:
                found = Field(base)
        if bracket:
            return Field(f"{found.path}[{index}", found.to_si, found.unit, found.per_si)
        return found

    def message(self, exc: BaseException) -> str | None:
        """The core's input error in the scenario's names and units; ``None`` if it names no field."""
        core_path = getattr(exc, "field", None)
        if not isinstance(core_path, str):
            return None
        f = self.field_of(core_path)
        if not hasattr(exc, "lo"):
            return f"invalid {f.path}: {exc.reason}"  # type: ignore[attr-defined]
        scale = f.from_si
        si_unit = exc.unit if f.is_si else ""  # type: ignore[attr-defined]
        unit = f" {f.unit or si_unit}" if (f.unit or si_unit) else ""

        def num(x: float) -> str:
            return f"{x * scale:.6g}"

        lo = "> " if exc.lo_open else ">= "  # type: ignore[attr-defined]
        hi = "< " if getattr(exc, "hi_open", False) else "<= "
        # a limit on a vector's norm (its key ends in `_norm`) bounds the norm of the field's value
        what = "its norm must be" if str(getattr(exc, "limit", "")).endswith("_norm") else "must be"
        if math.isinf(exc.hi):  # type: ignore[attr-defined]
            allowed = f"{what} {lo}{num(exc.lo)}{unit}"  # type: ignore[attr-defined]
        else:
            allowed = f"{what} {lo}{num(exc.lo)} and {hi}{num(exc.hi)}{unit}"  # type: ignore[attr-defined]
        value = exc.value  # type: ignore[attr-defined]
        got = f"got {num(value)}" if math.isfinite(value) else f"it must be finite (got {value})"
        return f"invalid {f.path}: {allowed}; {got}"

    def user_error(self, exc: BaseException) -> BaseException:
        """``exc`` re-raised in the scenario's words: the same type, ``field`` the scenario's path (the data
        otherwise unchanged, SI); ``exc`` itself if it names no field."""
        text = self.message(exc)
        if text is None:
            return exc
        new = type(exc)(text)
        for name, value in vars(exc).items():
            setattr(new, name, value)
        new.field = self.field_of(exc.field).path  # type: ignore[attr-defined]
        new.core_field = exc.field  # type: ignore[attr-defined]
        return new


def call_core(fields: FieldMap, fn: Any, *args: Any) -> Any:
    """Calls the core; its input errors are raised in the scenario's names and units."""
    from deorbit.errors import InputError

    try:
        return fn(*args)
    except InputError as exc:
        translated = fields.user_error(exc)
        if translated is exc:
            raise
        raise translated from None


__all__ = ["Field", "FieldMap", "call_core"]
