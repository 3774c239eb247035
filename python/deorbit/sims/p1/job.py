"""P1 — electric-thruster deorbit with the geomagnetic field tracker: the Python job around the
core simulation (scenario -> config -> core -> files, plots, summary)."""

from __future__ import annotations

import math
import re
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from deorbit import _native
from deorbit._io import write_json, write_table
from deorbit.errors import InputError
from deorbit.sims.p1.config import core_config
from deorbit.sims.p1.scenario import P1Scenario
from deorbit.sims.units import DAY_S, HOUR_S

CORE_FIELDS: dict[str, tuple[str, float, str, str]] = {
    # the core's field (SI): (the scenario's field, scale SI -> its unit, SI unit, its unit)
    "simulation.duration_s": ("simulation.duration_days", 1.0 / DAY_S, "s", "days"),
    "simulation.stop_altitude_m": ("simulation.stop_altitude_km", 1e-3, "m", "km"),
    "simulation.sample_interval_s": ("output.sample_interval_s", 1.0, "s", "s"),
    "simulation.substeps": ("simulation.substeps_torquer/substeps_measure", 1.0, "", ""),
    "sensors.magnetometer_bias_T": ("sensors.magnetometer_bias_nT", 1e9, "T", "nT"),
    "sensors.magnetometer_noise_T": ("sensors.magnetometer_noise_nT", 1e9, "T", "nT"),
    "magnetometer.bias_T": ("sensors.magnetometer_bias_nT", 1e9, "T", "nT"),
    "magnetometer.noise_T": ("sensors.magnetometer_noise_nT", 1e9, "T", "nT"),
    "attitude.initial_error_rad": ("attitude.initial_error_deg", 180.0 / math.pi, "rad", "deg"),
    "thruster.thrust_N": ("thruster.thrust_mN", 1e3, "N", "mN"),
    "thruster.lifetime_s": ("thruster.lifetime_limit_h", 1.0 / HOUR_S, "s", "h"),
    "control.detumble_until_rad_s": ("control.detumble_until_rate_rad_s", 1.0, "rad/s", "rad/s"),
    "spacecraft.gravity_gradient_torque": ("environment.gravity_gradient", 1.0, "", ""),
}
"""Where a field of the core's configuration comes from in the scenario file, for the core's messages
(the scenario model checks these first; the core's check is the safety net)."""

_NUMBER = re.compile(r"-?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?")


def user_message(message: str) -> str:
    """A message of the core in the scenario's field names and units."""
    for key, (field, scale, si_unit, unit) in CORE_FIELDS.items():
        at = message.find(key)
        if at < 0 or (message[at + len(key) : at + len(key) + 1].isalnum()):
            continue
        head, tail = message[:at], message[at + len(key) :]
        if scale != 1.0:
            tail = _NUMBER.sub(lambda m, k=scale: f"{float(m.group()) * k:.6g}", tail)
        if si_unit and si_unit != unit:
            tail = re.sub(rf"(?<=[\d\])]) {re.escape(si_unit)}\b", f" {unit}", tail)
        return f"{head}{field}{tail}"
    return message


def simulate(
    scn: P1Scenario,
    progress: Callable[[float], Any] | None = None,
    duration_days: float | None = None,
    base_dir: str | None = None,
) -> dict[str, Any]:
    """Runs the core simulation; returns {'series': {...arrays}, 'summary': {...}}. A relative
    `environment.space_weather_file` is read from `base_dir` (default: the working directory). The core's
    input errors are raised in the scenario's field names and units."""
    config = core_config(scn, duration_days, base_dir)
    try:
        return _native.p1_simulate(config, progress)
    except InputError as exc:
        translated = user_message(str(exc))
        if translated == str(exc):
            raise
        raise type(exc)(translated) from None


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
    duration_days: float | None = None,
) -> dict[str, Any]:
    """The `deorbit run` job of a P1 scenario: time series, summary.json, plots; returns the summary."""
    from deorbit.progress import progress_bar

    if duration_days is not None:  # validated like the file, then part of the scenario
        from deorbit.scenario import with_updates

        path = "simulation.duration_days"
        scn = with_updates(scn, {path: duration_days}, {path: "duration_days"})  # type: ignore[assignment]
        duration_days = None
    t0 = time.perf_counter()
    with progress_bar(f"p1 {scn.name}", enabled=progress) as cb:
        res = simulate(scn, progress=cb, duration_days=duration_days, base_dir=base_dir)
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


__all__ = ["CORE_FIELDS", "run", "series_columns", "simulate", "summary_dict", "user_message"]
