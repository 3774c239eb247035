"""Runs a scenario file of any kind (the `deorbit run` job), through the simulation-kind registry."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

from pydantic import BaseModel

from deorbit.errors import InputError
from deorbit.scenario import load_scenario, with_updates
from deorbit.sims.registry import get_kind

DURATION_FLAG = "--duration-days"


def duration_path(scn: BaseModel) -> str | None:
    """The dotted path of the scenario's duration in days (``simulation.duration_days``, ...), if any."""
    for name in type(scn).model_fields:
        section = getattr(scn, name)
        if isinstance(section, BaseModel) and "duration_days" in type(section).model_fields:
            return f"{name}.duration_days"
    return None


def with_duration(scn: BaseModel, duration_days: float, source: str = "scenario") -> tuple[BaseModel, bool]:
    """The scenario with its duration overridden, validated like the file (``--duration-days`` in the
    message); the flag says whether the scenario has a duration field to hold it."""
    if not math.isfinite(duration_days):
        raise InputError(f"{DURATION_FLAG} must be finite, got {duration_days}")
    path = duration_path(scn)
    if path is None:
        if duration_days <= 0:
            raise InputError(f"{DURATION_FLAG} must be > 0 days, got {duration_days:g}")
        return scn, False
    return with_updates(scn, {path: duration_days}, {path: DURATION_FLAG}, source), True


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
