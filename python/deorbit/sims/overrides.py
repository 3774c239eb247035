"""The one path of the command line's scenario overrides (``--duration-days``, ``--target-lat-deg``,
``--target-lon-deg``), for every kind.

A kind declares where its scenario keeps each overridable value (``SimKind.duration``: a
:class:`DurationField`; ``SimKind.overrides``: override name -> dotted field path); :func:`with_overrides`
applies the values and validates the result like the file, so an override cannot pass a limit the file
could not, and the messages name the flags (in days for the duration, whatever unit the field has).
"""

from __future__ import annotations

import math
from typing import Any

from pydantic import BaseModel

from deorbit.errors import InputError
from deorbit.scenario import with_updates
from deorbit.sims.registry import DurationField
from deorbit.sims.units import DAY_S, YEAR_DAYS

DURATION_FLAG = "--duration-days"
OVERRIDE_FLAGS = {
    "duration_days": DURATION_FLAG,
    "target_lat_deg": "--target-lat-deg",
    "target_lon_deg": "--target-lon-deg",
}
"""The overrides a kind may declare, with their command-line flags."""


def _get(scn: BaseModel, path: str) -> Any:
    node: Any = scn
    for part in path.split("."):
        node = getattr(node, part)
    return node


def _field_bounds(scn: BaseModel, path: str) -> tuple[float | None, float | None, bool]:
    """(lower, upper, lower open) of the numeric field at ``path``, from its pydantic constraints."""
    *parents, leaf = path.split(".")
    model: Any = type(scn) if not parents else type(_get(scn, ".".join(parents)))
    lo = hi = None
    lo_open = False
    for m in model.model_fields[leaf].metadata:
        if getattr(m, "gt", None) is not None:
            lo, lo_open = float(m.gt), True
        if getattr(m, "ge", None) is not None:
            lo = float(m.ge)
        if getattr(m, "le", None) is not None:
            hi = float(m.le)
        if getattr(m, "lt", None) is not None:
            hi = float(m.lt)
    return lo, hi, lo_open


def _to_unit(days: float, unit: str) -> float:
    """``days`` in the field's unit (the conversions the kinds made before, bit for bit)."""
    if unit == "s":
        return days * DAY_S
    if unit == "years":
        return days / YEAR_DAYS
    return days


def _in_days(value: float, unit: str) -> float:
    return value / DAY_S if unit == "s" else value * YEAR_DAYS if unit == "years" else value


def _duration_value(scn: BaseModel, field: DurationField, days: float) -> float:
    """The duration override ``days`` in the unit of the kind's field, checked in days."""
    if not math.isfinite(days):
        raise InputError(f"{DURATION_FLAG} must be finite, got {days}")
    if field.at_least_days or field.shortens_only:  # a horizon: any positive span, clamped
        if not days > 0:
            raise InputError(f"{DURATION_FLAG} must be > 0 days, got {days:g}")
        value = _to_unit(max(days, field.at_least_days), field.unit)
        return min(value, _get(scn, field.path)) if field.shortens_only else value
    value = _to_unit(days, field.unit)
    if field.unit != "days":  # a field in another unit: its range said in days
        lo, hi, lo_open = _field_bounds(scn, field.path)
        if lo is not None and (value < lo or (lo_open and value == lo)):
            lo_days = _in_days(lo, field.unit)
            raise InputError(f"{DURATION_FLAG} must be {'>' if lo_open else '>='} {lo_days:g} days, got {days:g}")
        if hi is not None and value > hi:
            raise InputError(f"{DURATION_FLAG} must be <= {_in_days(hi, field.unit):g} days, got {days:g}")
    return value


def with_overrides(scn: BaseModel, values: dict[str, float | None], source: str = "scenario") -> BaseModel:
    """The scenario with the command line's ``values`` (override name -> value; None: not given) applied
    at the fields its kind declares, validated like the file. An override the kind does not declare is
    refused, naming the kinds that have it."""
    from deorbit.sims.registry import get_kind, kinds

    given = {k: v for k, v in values.items() if v is not None}
    if not given:
        return scn
    unknown = sorted(set(given) - set(OVERRIDE_FLAGS))
    if unknown:
        raise InputError(f"unknown override(s) {unknown}; allowed: {', '.join(OVERRIDE_FLAGS)}")
    kind = get_kind(scn.kind)
    updates: dict[str, Any] = {}
    flags: dict[str, str] = {}
    missing = []
    for name, value in given.items():
        flag = OVERRIDE_FLAGS[name]
        if name == "duration_days":
            if kind.duration is None:
                raise InputError(f"invalid {flag}: a {scn.kind} scenario has no duration (its kind declares none)")
            updates[kind.duration.path] = _duration_value(scn, kind.duration, value)
            flags[kind.duration.path] = flag
            for path in kind.duration.clears:
                updates[path] = None
        elif name in kind.overrides:
            updates[kind.overrides[name]] = value
            flags[kind.overrides[name]] = flag
        else:
            missing.append(name)
    if missing:
        having = sorted(k.name for k in kinds() if all(n in k.overrides for n in missing))
        flag_text = "/".join(OVERRIDE_FLAGS[n] for n in missing)
        raise InputError(
            f"{source}: invalid kind: {flag_text} needs a {' or '.join(having) or 'other'} scenario, got {scn.kind!r}"
        )
    return with_updates(scn, updates, flags, source)


def with_duration(scn: BaseModel, duration_days: float, source: str = "scenario") -> BaseModel:
    """The scenario with its duration overridden (:func:`with_overrides` of ``duration_days`` alone)."""
    return with_overrides(scn, {"duration_days": duration_days}, source)


__all__ = ["DURATION_FLAG", "OVERRIDE_FLAGS", "DurationField", "with_duration", "with_overrides"]
