"""The orbit kind's job: propagate the scenario's spacecraft (point mass with drag) and write its trajectory,
summary.json and plots."""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

import numpy as np

from deorbit._io import write_json, write_table
from deorbit.orbit import propagate, trajectory_columns
from deorbit.sims.orbit.scenario import OrbitScenario
from deorbit.sims.units import DAY_S


def simulate(scn: OrbitScenario, base_dir: str | None = None) -> tuple[dict[str, Any], float]:
    """Propagates the scenario; returns the propagator's result and the wall time (s). A relative
    ``environment.space_weather_file`` is read from ``base_dir`` (default: the working directory)."""
    r0, v0 = scn.orbit.state()
    env = scn.environment
    sc = scn.spacecraft
    prop = scn.propagation
    t0 = time.perf_counter()
    res = propagate(
        scn.epoch,
        r0,
        v0,
        prop.duration_days * DAY_S,
        gravity=env.gravity,
        atmosphere=env.atmosphere,
        cd=sc.cd,
        area_m2=sc.area_m2,
        mass_kg=sc.mass_kg,
        stop_altitude_km=prop.stop_altitude_km,
        output_step_s=scn.output.sample_interval_s,
        method=prop.method,
        rtol=prop.rtol,
        atol_m=prop.atol_m,
        use_eop=env.use_eop,
        **env.indices_kwargs(base_dir),
    )
    return res, time.perf_counter() - t0


def summary_dict(
    scn: OrbitScenario,
    res: dict[str, Any],
    cols: dict[str, np.ndarray],
    compute_s: float,
    trajectory_file: str | None = None,
) -> dict[str, Any]:
    """The run's summary (days, km) from the propagator's result and the trajectory columns."""
    env = scn.environment
    rt = res["reentry_time_s"]
    return {
        "kind": "orbit",
        "name": scn.name,
        "epoch": scn.epoch,
        "reentered": rt is not None,
        "reentry_time_s": rt,
        "reentry_time_days": None if rt is None else rt / DAY_S,
        "final_time_s": res["final_t_s"],
        "initial_altitude_km": float(cols["altitude_km"][0]),
        "final_altitude_km": float(cols["altitude_km"][-1]),
        "final_perigee_altitude_km": float(cols["perigee_altitude_km"][-1]),
        "final_apogee_altitude_km": float(cols["apogee_altitude_km"][-1]),
        "drag_work_j_kg": float(cols["drag_work_j_kg"][-1]),
        "n_steps": res["n_steps"],
        "n_evals": res["n_evals"],
        "compute_s": compute_s,
        "trajectory_file": trajectory_file,
        "models": {
            "gravity": env.gravity,
            "atmosphere": env.atmosphere,
            "space_weather": env.space_weather if env.atmosphere == "nrlmsise00" else None,
        },
    }


def run(
    scn: OrbitScenario,
    out_dir: Path,
    base_dir: str | None = None,
    fmt: str | None = None,
    plots: bool | None = None,
    progress: bool = True,
) -> dict[str, Any]:
    """The `deorbit run` job of an orbit scenario: trajectory, summary.json, plots; returns the summary.
    (The propagation is one quick core call: ``progress`` is accepted and unused.)"""
    del progress
    res, wall = simulate(scn, base_dir)
    cols = trajectory_columns(res)
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    path = write_table(
        out_dir / "trajectory",
        cols,
        fmt or scn.output.format,
        metadata={"scenario": scn.name, "epoch": scn.epoch, "frame": "GCRF"},
    )
    summary = summary_dict(scn, res, cols, wall, trajectory_file=path.name)
    write_json(out_dir / "summary.json", summary)
    if scn.output.plots if plots is None else plots:
        from deorbit.sims.orbit.plots import orbit_plots

        orbit_plots(cols, out_dir, title=scn.name)
    return summary


__all__ = ["run", "simulate", "summary_dict"]
