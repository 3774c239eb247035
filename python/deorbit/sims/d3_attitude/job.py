"""D3 dart attitude — the Python job around the core simulation (scenario -> config -> core -> time series,
summary.json, plots)."""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from deorbit import _native
from deorbit._io import write_json, write_table
from deorbit.sims.d3_attitude.scenario import RPM_DEG_S, D3AttitudeScenario
from deorbit.sims.fields import Field, FieldMap, call_core

RAD_S_PER_RPM = 2.0 * math.pi / 60.0
RAD_PER_DEG = math.pi / 180.0

FIELDS = FieldMap(
    {
        "dart.boom_angle_rad": Field("dart.boom_angle_deg", RAD_PER_DEG, "deg"),
        "attitude.velocity_offset_rad": Field("attitude.velocity_offset_deg", RAD_PER_DEG, "deg"),
        "attitude.rate_rad_s": Field("attitude.rate_deg_s", RAD_PER_DEG, "deg/s"),
        "booms.speed_m_s": Field("booms.speed_cm_s", unit="cm/s", per_si=100.0),
        "control.detumble_rate_rad_s": Field("control.detumble_rate_rpm", RAD_S_PER_RPM, "RPM"),
        "simulation.sample_interval_s": Field("output.sample_interval_s", 1.0, "s"),
    }
)
"""The one map between the D3 attitude scenario and the core's configuration (the fields whose scenario name
or unit differs; the others are the scenario's own, SI): `core_config` converts through it and `simulate`
tells the core's input errors in the scenario's names and units with it."""


def core_config(scn: D3AttitudeScenario, base_dir: str | None = None) -> dict[str, Any]:
    """Nested config dict for `_native.d3_attitude_simulate` (SI units, the core's field names)."""
    r0, v0 = scn.orbit.state()
    d, att, b, c, env, sim = scn.dart, scn.attitude, scn.booms, scn.control, scn.environment, scn.simulation
    return {
        "orbit": {"epoch": scn.epoch, "r_gcrf_m": list(r0), "v_gcrf_m_s": list(v0)},
        "environment": {
            "gravity": env.gravity,
            "atmosphere": env.atmosphere,
            "space_weather": env.space_weather_config(base_dir),
            "magnetic_field": env.magnetic_field,
            "onboard_field": None,
            "use_eop": env.use_eop,
        },
        "dart": {
            "bus_dims_m": list(d.bus_dims_m),
            "bus_mass_kg": d.bus_mass_kg,
            "boom_mass_kg": d.boom_mass_kg,
            "boom_length_max_m": d.boom_length_max_m,
            "boom_width_m": d.boom_width_m,
            "boom_angle_rad": FIELDS.si("dart.boom_angle_rad", d.boom_angle_deg),
            "boom_root_radius_m": d.boom_root_radius_m,
            "cd": d.cd,
            "boom_segments": d.boom_segments,
        },
        "attitude": {
            "quaternion": att.quaternion,
            "velocity_offset_rad": FIELDS.si("attitude.velocity_offset_rad", att.velocity_offset_deg),
            "rate_rad_s": FIELDS.each_si("attitude.rate_rad_s", att.rate_deg_s),
        },
        "booms": {
            "initial_lengths_m": list(b.initial_lengths_m),
            "speed_m_s": FIELDS.si("booms.speed_m_s", b.speed_cm_s),
            "schedule": [{"t_s": s.t_s, "lengths_m": list(s.lengths_m)} for s in b.schedule],
            "deploy_after_detumble": b.deploy_after_detumble,
            "deploy_lengths_m": list(b.deploy_lengths_m),
        },
        "control": {
            "bdot": c.bdot,
            "bdot_gain": c.bdot_gain,
            "max_dipole_A_m2": c.max_dipole_A_m2,
            "period_s": c.period_s,
            "torquers_off_after_s": c.torquers_off_after_s,
            "detumble_rate_rad_s": FIELDS.si("control.detumble_rate_rad_s", c.detumble_rate_rpm),
            "full_dipole_power_W": c.full_dipole_power_W,
        },
        "simulation": {
            "duration_s": sim.duration_s,
            "substeps": sim.substeps,
            "sample_interval_s": FIELDS.si("simulation.sample_interval_s", scn.output.sample_interval_s),
            "aero_torque": sim.aero_torque,
            "gravity_gradient": sim.gravity_gradient,
        },
    }


def simulate(
    scn: D3AttitudeScenario, progress: Callable[[float], Any] | None = None, base_dir: str | None = None
) -> dict[str, Any]:
    """Runs the core simulation; returns {'series': {...arrays}, 'summary': {...}} (SI)."""
    return call_core(FIELDS, _native.d3_attitude_simulate, core_config(scn, base_dir), progress)


def series_columns(series: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """Flat output columns (SI, plus deg, RPM and km where named)."""
    w = np.asarray(series["omega_body_rad_s"])
    q = np.asarray(series["quaternion"])
    lengths = np.asarray(series["boom_lengths_m"])
    m = np.asarray(series["dipole_A_m2"])
    cols: dict[str, np.ndarray] = {"t_s": np.asarray(series["t_s"])}
    cols.update({f"q{k + 1}": q[:, k] for k in range(4)})
    cols.update({f"w{a}_deg_s": np.degrees(w[:, k]) for k, a in enumerate("xyz")})
    cols["rate_rpm"] = np.linalg.norm(w, axis=1) / RAD_S_PER_RPM
    cols.update({f"boom_{n}_m": lengths[:, k] for k, n in enumerate(("px", "py", "mx", "my"))})
    cols.update({f"m{a}_A_m2": m[:, k] for k, a in enumerate("xyz")})
    for key in ("velocity_error_deg", "nadir_error_deg", "density_kg_m3", "torquer_power_W"):
        cols[key] = np.asarray(series[key])
    for key in ("aero_torque_N_m", "gravity_gradient_torque_N_m", "magnetic_torque_N_m"):
        cols[key] = np.asarray(series[key])
    cols["altitude_km"] = np.asarray(series["altitude_m"]) / 1000.0
    r = np.asarray(series["r_gcrf_m"])
    v = np.asarray(series["v_gcrf_m_s"])
    cols.update({f"r{a}_gcrf_m": r[:, k] for k, a in enumerate("xyz")})
    cols.update({f"v{a}_gcrf_m_s": v[:, k] for k, a in enumerate("xyz")})
    return cols


def window_stats(t_s: np.ndarray, x: np.ndarray, window: list[float] | None) -> dict[str, float] | None:
    """Mean, max and last value of x over [start, end] (None without a window or samples in it)."""
    if window is None:
        return None
    sel = (t_s >= window[0]) & (t_s <= window[1])
    if not sel.any():
        return None
    xs = x[sel]
    return {"mean": float(xs.mean()), "max": float(xs.max()), "last": float(xs[-1])}


def _max_mean_length(cols: dict[str, Any]) -> float:
    lengths = np.asarray(cols["boom_lengths_m"], dtype=float)
    return float(lengths.mean(axis=1).max()) if lengths.size else float("nan")


def summary_dict(
    scn: D3AttitudeScenario, res: dict[str, Any], compute_s: float | None = None
) -> dict[str, Any]:
    """The run's summary (RPM, deg) from the core's (SI) and the series."""
    s = res["summary"]
    cols = res["series"]
    t = np.asarray(cols["t_s"])
    crit = scn.metrics.criterion_deg
    out: dict[str, Any] = {
        "kind": "d3_attitude",
        "name": scn.name,
        "detumbled": bool(s["detumbled"]),
        "detumble_time_s": s["detumble_time_s"],
        "detumble_threshold_rpm": scn.control.detumble_rate_rpm,
        "initial_rate_rpm": s["initial_rate_rad_s"] / RAD_S_PER_RPM,
        "initial_rate_deg_s": list(scn.attitude.rate_deg_s),
        "final_rate_rpm": s["final_rate_rad_s"] / RAD_S_PER_RPM,
        "torquer_energy_J": s["torquer_energy_J"],
        "torquer_on_time_s": s["torquer_on_time_s"],
        "deploy_command_s": s["deploy_command_s"],
        "final_boom_lengths_m": list(s["final_lengths_m"]),
        # the mission score's C_b items (deorbit.analysis.score): how far the booms went out, mean of the four
        "boom_length_max_m": scn.dart.boom_length_max_m,
        "initial_mean_boom_length_m": float(np.mean(scn.booms.initial_lengths_m)),
        "max_mean_boom_length_m": _max_mean_length(cols),
        "end_time_s": s["end_time_s"],
    }
    for name, key, window in (
        ("velocity", "velocity_error_deg", scn.metrics.velocity_window_s),
        ("nadir", "nadir_error_deg", scn.metrics.nadir_window_s),
    ):
        st = window_stats(t, np.asarray(cols[key]), window)
        out[f"{name}_window_s"] = window
        out[f"{name}_error_deg_mean"] = None if st is None else st["mean"]
        out[f"{name}_error_deg_max"] = None if st is None else st["max"]
        out[f"{name}_error_deg_last"] = None if st is None else st["last"]
        out[f"{name}_aligned_within_criterion"] = None if st is None else st["max"] <= crit
    out["criterion_deg"] = crit
    # the names the mission score reads (deorbit.analysis.score, d3_results.json): the worst error in each window
    out["velocity_alignment_error_deg"] = out["velocity_error_deg_max"]
    out["nadir_error_deg"] = out["nadir_error_deg_max"]
    out["integration_steps"] = s["steps"]
    if compute_s is not None:
        out["compute_s"] = compute_s
    return out


def run(
    scn: D3AttitudeScenario,
    out_dir: Path,
    base_dir: str | None = None,
    fmt: str | None = None,
    plots: bool | None = None,
    progress: bool = True,
) -> dict[str, Any]:
    """The `deorbit run` job of a d3_attitude scenario: time series, summary.json, plots; returns the summary."""
    from deorbit.progress import progress_bar

    t0 = time.perf_counter()
    with progress_bar(f"d3_attitude {scn.name}", enabled=progress) as cb:
        res = simulate(scn, progress=cb, base_dir=base_dir)
    wall = time.perf_counter() - t0
    cols = series_columns(res["series"])
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    path = write_table(
        out_dir / "timeseries",
        cols,
        fmt or scn.output.format,
        metadata={"scenario": scn.name, "epoch": scn.epoch, "frame": "GCRF; body rates in body axes"},
    )
    summary = summary_dict(scn, res, wall)
    summary["timeseries_file"] = path.name
    write_json(out_dir / "summary.json", summary)
    if scn.output.plots if plots is None else plots:
        from deorbit.sims.d3_attitude.plots import d3_attitude_plots

        d3_attitude_plots(cols, out_dir, title=scn.name, threshold_rpm=scn.control.detumble_rate_rpm)
    return summary


__all__ = [
    "FIELDS",
    "RPM_DEG_S",
    "core_config",
    "run",
    "series_columns",
    "simulate",
    "summary_dict",
    "window_stats",
]
