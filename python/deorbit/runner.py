"""Runs a scenario file of any kind (the `deorbit run` job), through the simulation-kind registry."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

from pydantic import BaseModel

from deorbit.errors import InputError
from deorbit.scenario import load_scenario, with_updates
from deorbit.sims.registry import get_kind
from deorbit.sims.units import DAY_S

DURATION_FLAG = "--duration-days"


DURATION_FIELDS = (("duration_days", 1.0), ("max_days", 1.0), ("duration_s", DAY_S))
"""The names a scenario's duration goes by, with the seconds per unit of each (the first found is used)."""


def _duration_field(scn: BaseModel) -> tuple[str, float] | None:
    """The dotted path of the scenario's duration and its seconds per unit, if it has one."""
    for field, scale in DURATION_FIELDS:
        for name in type(scn).model_fields:
            section = getattr(scn, name)
            if isinstance(section, BaseModel) and field in type(section).model_fields:
                return f"{name}.{field}", scale
    return None


def duration_path(scn: BaseModel) -> str | None:
    """The dotted path of the scenario's duration (``simulation.duration_days``, ...), if any."""
    found = _duration_field(scn)
    return None if found is None else found[0]


def _field_bounds(scn: BaseModel, path: str) -> tuple[float | None, float | None, bool]:
    """(lower, upper, lower open) of the numeric field at ``path``, from its pydantic constraints."""
    section, leaf = path.split(".")
    info = type(getattr(scn, section)).model_fields[leaf]
    lo = hi = None
    lo_open = False
    for m in info.metadata:
        if getattr(m, "gt", None) is not None:
            lo, lo_open = float(m.gt), True
        if getattr(m, "ge", None) is not None:
            lo = float(m.ge)
        if getattr(m, "le", None) is not None:
            hi = float(m.le)
        if getattr(m, "lt", None) is not None:
            hi = float(m.lt)
    return lo, hi, lo_open


def with_duration(scn: BaseModel, duration_days: float, source: str = "scenario") -> tuple[BaseModel, bool]:
    """The scenario with its duration overridden, validated like the file (``--duration-days`` in the
    message, in days whatever unit the field has); the flag says whether the scenario has a duration field
    to hold it (a p2 scenario's is its orbit's lifetime, applied by its job)."""
    if not math.isfinite(duration_days):
        raise InputError(f"{DURATION_FLAG} must be finite, got {duration_days}")
    found = _duration_field(scn)
    if found is None:
        if duration_days <= 0:
            raise InputError(f"{DURATION_FLAG} must be > 0 days, got {duration_days:g}")
        return scn, False
    path, scale = found
    if scale != 1.0:  # a field in seconds: its range said in days
        lo, hi, lo_open = _field_bounds(scn, path)
        value = duration_days * scale
        if lo is not None and (value < lo or (lo_open and value == lo)):
            raise InputError(f"{DURATION_FLAG} must be {'>' if lo_open else '>='} {lo / scale:g} days, "
                             f"got {duration_days:g}")
        if hi is not None and value > hi:
            raise InputError(f"{DURATION_FLAG} must be <= {hi / scale:g} days, got {duration_days:g}")
        duration = value
    else:
        duration = duration_days
    return with_updates(scn, {path: duration}, {path: DURATION_FLAG}, source), True


def run_scenario_file(
    path: str | Path,
    out_dir: Path,
    fmt: str | None = None,
    plots: bool = True,
    progress: bool = True,
    duration_days: float | None = None,
) -> dict[str, Any]:
    """Loads ``path``, runs its kind's job into ``out_dir`` (a relative file named in the scenario is read
    beside the scenario file) and returns the run's summary.

    Everything is checked before the run: the scenario (with the ``duration_days`` override applied and
    validated as if it were in the file) and the output directory; the outputs are written to a temporary
    sibling directory and moved into place when complete (:func:`deorbit._io.staged_output_dir`)."""
    from deorbit._io import staged_output_dir

    scn = load_scenario(path)
    kind = get_kind(scn.kind)
    if duration_days is not None:
        scn, applied = with_duration(scn, duration_days, source=str(path))
        if applied:
            duration_days = None
    with staged_output_dir(out_dir) as stage:
        return kind.run(
            scn,
            stage,
            base_dir=str(Path(path).resolve().parent),
            fmt=fmt,
            plots=plots,
            progress=progress,
            duration_days=duration_days,
        )
