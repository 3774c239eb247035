"""P1 — electric-thruster deorbit with the geomagnetic field tracker: the Python job around the
core simulation (scenario -> config -> core -> files, plots, summary)."""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

from deorbit import _native
from deorbit._io import write_json, write_table
from deorbit._layout import ELEMENT_LAYOUT, STATE_LAYOUT
from deorbit._layout import col as _col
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


OUTPUT_LAYOUT = [
    _col("t_s", "t_s"),
    *(_col(f"q{k + 1}", "quaternion", k) for k in range(4)),
    *(_col(f"w{a}_rad_s", "omega_body_rad_s", k) for k, a in enumerate("xyz")),
    *(_col(f"m{a}_A_m2", "dipole_A_m2", k) for k, a in enumerate("xyz")),
    *(_col(f"b{a}_body_nT", "b_body_T", k, times=1e9) for k, a in enumerate("xyz")),
    _col("thruster_on", "thruster_on", dtype="int8"),
    _col("b_lvlh_x_nT", "b_lvlh_x_T", times=1e9),
    _col("tracking_error_deg", "tracking_error_deg"),
    _col("altitude_km", "altitude_m", over=1000.0),
    *ELEMENT_LAYOUT,
    _col("energy_semi_major_axis_km", "energy_sma_m", over=1000.0),
    _col("mass_kg", "mass_kg"),
    *STATE_LAYOUT,
]
"""The columns of a P1 run's table (SI, plus nT/km/deg where named), in order, from the core's series
and the osculating and energy elements computed from it (`_native.elements_columns`,
`energy_sma_columns`); the element and state columns are `deorbit._layout`'s, those of every kind's table."""


def series_columns(series: _native.Columns | Mapping[str, Any], epoch: str) -> _native.Columns:
    """Flat output columns of a P1 run (:data:`OUTPUT_LAYOUT`), computed from the core's buffers
    without numpy; ``cols[name]`` is a numpy array. ``series`` is `p1_simulate`'s (a mapping of numpy
    arrays is taken too)."""
    if not isinstance(series, _native.Columns):
        import numpy as np

        table = _native.Columns()
        for name, values in series.items():
            a = np.asarray(values)
            table.insert(name, np.ascontiguousarray(a, dtype=float) if a.dtype.kind == "f" else a)
        series = table
    source = series.copy()
    source.update(_native.elements_columns(series))
    source.update(_native.energy_sma_columns(series, epoch))
    return source.derive(OUTPUT_LAYOUT)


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


__all__ = ["OUTPUT_LAYOUT", "run", "series_columns", "simulate", "summary_dict"]
