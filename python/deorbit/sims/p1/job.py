"""P1 — electric-thruster deorbit with the geomagnetic field tracker: the Python job around the
core simulation (scenario -> config -> core -> files, plots, summary)."""

from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from deorbit import _native
from deorbit._io import write_json, write_table
from deorbit.sims.fields import call_core
from deorbit.sims.p1.config import FIELDS, core_config
from deorbit.sims.p1.scenario import P1Scenario
from deorbit.sims.units import DAY_S, HOUR_S


def simulate(
    scn: P1Scenario,
    progress: Callable[[float], Any] | None = None,
    duration_days: float | None = None,
    base_dir: str | None = None,
) -> dict[str, Any]:
    """Runs the core simulation; returns {'series': {...arrays}, 'summary': {...}}. A relative
    `environment.space_weather_file` is read from `base_dir` (default: the working directory). The core's
    input errors are raised in the scenario's field names and units (`FIELDS`)."""
    config = core_config(scn, duration_days, base_dir)
    return call_core(FIELDS, _native.p1_simulate, config, progress)


def series_columns(series: dict[str, np.ndarray], epoch: str) -> dict[str, np.ndarray]:
    """Flat output columns of a P1 run (SI, plus nT/km/deg where named)."""
    from deorbit.orbit import element_columns, state_columns

    r = np.asarray(series["r_gcrf_m"])
    v = np.asarray(series["v_gcrf_m_s"])
    q = np.asarray(series["quaternion"])
    w = np.asarray(series["omega_body_rad_s"])
    m = np.asarray(series["dipole_A_m2"])
    b = np.asarray(series["b_body_T"]) * 1e9
    cols: dict[str, np.ndarray] = {"t_s": np.asarray(series["t_s"])}
    cols.update({f"q{k + 1}": q[:, k] for k in range(4)})
    cols.update({f"w{a}_rad_s": w[:, k] for k, a in enumerate("xyz")})
    cols.update({f"m{a}_A_m2": m[:, k] for k, a in enumerate("xyz")})
    cols.update({f"b{a}_body_nT": b[:, k] for k, a in enumerate("xyz")})
    cols["thruster_on"] = np.asarray(series["thruster_on"], dtype=np.int8)
    cols["b_lvlh_x_nT"] = np.asarray(series["b_lvlh_x_T"]) * 1e9
    cols["tracking_error_deg"] = np.asarray(series["tracking_error_deg"])
    cols["altitude_km"] = np.asarray(series["altitude_m"]) / 1000.0
    cols.update(element_columns(r, v))
    cols["energy_semi_major_axis_km"] = _native.energy_sma_series(epoch, cols["t_s"], r, v) / 1000.0
    cols["mass_kg"] = np.asarray(series["mass_kg"])
    cols.update(state_columns(r, v))
    return cols


def summary_dict(
    scn: P1Scenario, core_summary: dict[str, Any], compute_s: float | None = None
) -> dict[str, Any]:
    """The run's summary (days, km, hours) from the core's (SI)."""
    s = core_summary
    dt = s["deorbit_time_s"]
    out = {
        "kind": "p1",
        "name": scn.name,
        "engine": scn.thruster.engine,
        "thrust_model": scn.thruster.thrust_model,
        "attitude_mode": scn.attitude.mode,
        "deorbited": bool(s["deorbited"]),
        "deorbit_time_days": None if dt is None else dt / DAY_S,
        "end_time_days": s["end_time_s"] / DAY_S,
        "initial_perigee_altitude_km": s["initial_perigee_altitude_m"] / 1000.0,
        "final_perigee_altitude_km": s["final_perigee_altitude_m"] / 1000.0,
        "final_apogee_altitude_km": s["final_apogee_altitude_m"] / 1000.0,
        "perigee_drop_km": (s["initial_perigee_altitude_m"] - s["final_perigee_altitude_m"]) / 1000.0,
        "tracking_error_deg_median_after_1d": s["tracking_error_deg_median_after_1d"],
        "tracking_error_deg_max_after_1d": s["tracking_error_deg_max_after_1d"],
        "thruster_duty_fraction": s["thruster_duty_fraction"],
        "thruster_on_time_h": s["thruster_on_time_s"] / HOUR_S,
        "thruster_exhausted": bool(s["thruster_exhausted"]),
        "propellant_used_kg": s["propellant_used_kg"],
        "cycles": s["cycles"],
        "integration_steps": s["steps"],
    }
    if compute_s is not None:
        out["compute_s"] = compute_s
    return out


def run(
    scn: P1Scenario,
    out_dir: Path,
    base_dir: str | None = None,
    fmt: str | None = None,
    plots: bool | None = None,
    progress: bool = True,
) -> dict[str, Any]:
    """The `deorbit run` job of a P1 scenario: time series, summary.json, plots; returns the summary."""
    from deorbit.progress import progress_bar

    t0 = time.perf_counter()
    with progress_bar(f"p1 {scn.name}", enabled=progress) as cb:
        res = simulate(scn, progress=cb, base_dir=base_dir)
    wall = time.perf_counter() - t0
    cols = series_columns(res["series"], scn.epoch)
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    path = write_table(
        out_dir / "timeseries",
        cols,
        fmt or scn.output.format,
        metadata={"scenario": scn.name, "epoch": scn.epoch, "frame": "GCRF; body rates in body axes"},
    )
    summary = summary_dict(scn, res["summary"], wall)
    summary["timeseries_file"] = path.name
    write_json(out_dir / "summary.json", summary)
    if scn.output.plots if plots is None else plots:
        from deorbit.sims.p1.plots import p1_plots

        p1_plots(cols, out_dir, title=scn.name)
    return summary


__all__ = ["run", "series_columns", "simulate", "summary_dict"]
