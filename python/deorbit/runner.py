"""Runs a scenario file of any kind (the `deorbit run` job), through the simulation-kind registry."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from deorbit.scenario import load_scenario
from deorbit.sims.registry import get_kind


def run_scenario_file(
    path: str | Path,
    out_dir: Path,
    fmt: str | None = None,
    plots: bool = True,
    progress: bool = True,
    duration_days: float | None = None,
) -> dict[str, Any]:
    """Loads ``path``, runs its kind's job into ``out_dir`` (a relative file named in the scenario is read
    beside the scenario file) and returns the run's summary."""
    scn = load_scenario(path)
    return get_kind(scn.kind).run(
        scn,
        out_dir,
        base_dir=str(Path(path).resolve().parent),
        fmt=fmt,
        plots=plots,
        progress=progress,
        duration_days=duration_days,
    )
