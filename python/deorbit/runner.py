"""Runs a scenario file of any kind (the `deorbit run` job)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from deorbit.scenario import load_scenario


def run_scenario_file(
    path: str | Path,
    out_dir: Path,
    fmt: str | None = None,
    plots: bool = True,
    progress: bool = True,
    duration_days: float | None = None,
) -> dict[str, Any]:
    scn = load_scenario(path)
    base_dir = str(Path(path).resolve().parent)
    if scn.kind == "orbit":
        from deorbit.orbit import run_orbit_scenario

        if duration_days is not None:
            scn = scn.model_copy(
                update={"propagation": scn.propagation.model_copy(update={"duration_days": duration_days})}
            )
        return run_orbit_scenario(scn, out_dir, base_dir=base_dir, fmt=fmt, plots=plots)
    if scn.kind == "p1":
        from deorbit.p1 import run_p1_scenario

        return run_p1_scenario(
            scn,
            out_dir,
            base_dir=base_dir,
            fmt=fmt,
            plots=plots,
            progress=progress,
            duration_days=duration_days,
        )
    raise AssertionError(f"unhandled scenario kind {scn.kind}")
