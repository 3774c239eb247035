"""What the core allows, for the scenario models and the command line.

The allowed tags of every enumerated choice, the range of every numeric value and the defaults of the
simulation configurations are defined once, in the Rust core, and read from it here (converted to the
units of the scenario files), so the schema, the CLI and the core can never disagree.
"""

from __future__ import annotations

import math
from functools import cache
from typing import Any, Literal

from deorbit import _native


@cache
def vocabulary() -> dict[str, tuple[str, ...]]:
    """{field: allowed tags} of every enumerated choice of the core."""
    return {k: tuple(v) for k, v in _native.vocabulary().items()}


def tags(field: str, exclude: tuple[str, ...] = ()) -> tuple[str, ...]:
    """The allowed tags of `field` (a key of :func:`vocabulary`), less `exclude`."""
    try:
        allowed = vocabulary()[field]
    except KeyError:
        raise KeyError(f"the core has no enumerated field {field!r}") from None
    return tuple(t for t in allowed if t not in exclude)


def Tags(field: str, exclude: tuple[str, ...] = ()) -> Any:
    """``Literal[...]`` of the allowed tags of `field`, for a pydantic annotation."""
    return Literal[tags(field, exclude)]  # type: ignore[valid-type]


@cache
def limits() -> dict[str, tuple[float, float, bool, str]]:
    """{key: (lo, hi, lo_exclusive, SI unit)} of every numeric value the core checks."""
    return dict(_native.limits())


def round_bound(x: float) -> float:
    """``x`` to 12 significant digits: a unit conversion must not turn 1e-4 T into 100000.00000000001 nT."""
    return float(f"{x:.12g}") if math.isfinite(x) else x


def bounds(key: str, scale: float = 1.0) -> dict[str, float]:
    """pydantic ``Field`` bounds of the core limit `key`, in units of `scale` per SI unit (e.g. 1e9 for
    a field in nT whose core value is in T)."""
    lo, hi, lo_open, hi_open, _unit = limits()[key]
    return {
        ("gt" if lo_open else "ge"): round_bound(lo * scale),
        ("lt" if hi_open else "le"): round_bound(hi * scale),
    }


def boom_length_m() -> float:
    """The length of the D3 boom strips (the core's `D3_BOOM_LENGTH_M`: no boom can be longer)."""
    return limits()["drag_device.boom_length_max_m"][1]


@cache
def d3_attitude_defaults() -> dict[str, Any]:
    """The core's defaults of every D3 attitude configuration section (SI units)."""
    return _native.d3_attitude_defaults()


def d3_default(path: str) -> Any:
    """A D3 attitude default by dotted path (``"control.bdot_gain"``), SI."""
    value: Any = d3_attitude_defaults()
    for part in path.split("."):
        value = value[part]
    return value


@cache
def p1_defaults() -> dict[str, Any]:
    """The core's defaults of every P1 configuration section (SI units)."""
    return _native.p1_defaults()


def p1_default(path: str, scale: float = 1.0) -> Any:
    """A P1 default by dotted path (``"control.k1"``), numbers converted by `scale`."""
    value: Any = p1_defaults()
    for part in path.split("."):
        value = value[part]
    if isinstance(value, float):
        return round_bound(value * scale)
    if isinstance(value, list) and all(isinstance(v, float) for v in value):
        return [round_bound(v * scale) for v in value]
    return value


__all__ = ["Tags", "bounds", "limits", "p1_default", "p1_defaults", "round_bound", "tags", "vocabulary"]
