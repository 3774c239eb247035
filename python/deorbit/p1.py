"""P1 — electric-thruster deorbit with the geomagnetic field tracker: the Python job around the
core simulation (scenario -> config -> core -> files, plots, summary)."""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from deorbit import _native
from deorbit._io import write_json, write_table
from deorbit.scenario.p1 import P1Scenario

R_EARTH_EQ_KM = 6378.137


def core_config(
    scn: P1Scenario, duration_days: float | None = None, base_dir: str | None = None
) -> dict[str, Any]:
    """Flat config dict for `_native.p1_simulate` (SI units)."""
    r0, v0 = scn.orbit.state()
    sc, att, ctl, thr, sen, env, sim = (
        scn.spacecraft,
        scn.attitude,
        scn.control,
        scn.thruster,
        scn.sensors,
        scn.environment,
        scn.simulation,
    )
    cfg: dict[str, Any] = {
        "epoch": scn.epoch,
        "r0_gcrf_m": r0,
        "v0_gcrf_m_s": v0,
        "mass_kg": sc.mass_kg,
        "inertia_kg_m2": sc.inertia_kg_m2.matrix(),
        "cd": sc.cd,
        "drag_area": sc.drag_area,
        "dims_m": sc.dims_m,
        "constant_area_m2": sc.constant_area_m2,
        "aero_torque": sc.aero_torque,
        "com_offset_body_m": sc.com_offset_body_m,
        "attitude_mode": att.mode,
        "initial_error_rad": None
        if att.quaternion is not None
        else math.radians(att.initial_error_deg or 0.0),
        "quaternion": att.quaternion,
        "omega0_body_rad_s": att.rate_rad_s,
        "k1": ctl.k1,
        "k2": ctl.k2,
        "law": ctl.law,
        "bdot_gain": ctl.bdot_gain,
        "detumble_until_rad_s": ctl.detumble_until_rate_rad_s,
        "torquer_on_s": ctl.torquer_on_s,
        "measure_s": ctl.measure_s,
        "dipole_max_a_m2": ctl.dipole_max_A_m2,
        "engine": thr.engine,
        "thrust_n": None if thr.thrust_mN is None else thr.thrust_mN * 1e-3,
        "isp_s": thr.isp_s,
        "thrust_model": thr.thrust_model,
        "propellant_depletion": thr.propellant_depletion,
        "lifetime_s": None if thr.lifetime_limit_h is None else thr.lifetime_limit_h * 3600.0,
        "magnetometer_sigma_t": sen.magnetometer_noise_nT * 1e-9,
        "magnetometer_bias_t": [b * 1e-9 for b in sen.magnetometer_bias_nT],
        "gyro_sigma_rad_s": sen.gyro_noise_rad_s,
        "gyro_bias_rad_s": sen.gyro_bias_rad_s,
        "gps_sigma_m": sen.gps_position_noise_m,
        "gps_sigma_m_s": sen.gps_velocity_noise_m_s,
        "gravity": env.gravity,
        "atmosphere": env.atmosphere,
        "space_weather": env.space_weather,
        **env.indices_kwargs(base_dir),
        "magnetic_field": env.magnetic_field,
        "onboard_field": env.onboard_field or env.magnetic_field,
        "gravity_gradient": env.gravity_gradient,
        "use_eop": env.use_eop,
        "duration_s": (duration_days if duration_days is not None else sim.duration_days) * 86400.0,
        "stop_altitude_m": sim.stop_altitude_km * 1000.0,
        "substeps_torquer": sim.substeps_torquer,
        "substeps_measure": sim.substeps_measure,
        "sample_interval_s": scn.output.sample_interval_s,
        "seed": scn.seed,
    }
    return cfg


def simulate(
    scn: P1Scenario,
    progress: Callable[[float], Any] | None = None,
    duration_days: float | None = None,
    base_dir: str | None = None,
) -> dict[str, Any]:
    """Runs the core simulation; returns {'series': {...arrays}, 'summary': {...}}. A relative
    `environment.space_weather_file` is read from `base_dir` (default: the working directory)."""
    return _native.p1_simulate(core_config(scn, duration_days, base_dir), progress)


def series_columns(series: dict[str, np.ndarray], epoch: str) -> dict[str, np.ndarray]:
    """Flat output columns of a P1 run (SI, plus nT/km/deg where named)."""
    from deorbit.orbit import element_columns, state_columns

    r = np.asarray(series["r_gcrf_m"])
    v = np.asarray(series["v_gcrf_m_s"])
    q = np.asarray(series["quaternion"])
    w = np.asarray(series["omega_body_rad_s"])
    m = np.asarray(series["dipole_a_m2"])
    b = np.asarray(series["b_body_t"]) * 1e9
    cols: dict[str, np.ndarray] = {"t_s": np.asarray(series["t_s"])}
    cols.update({f"q{k + 1}": q[:, k] for k in range(4)})
    cols.update({f"w{a}_rad_s": w[:, k] for k, a in enumerate("xyz")})
    cols.update({f"m{a}_A_m2": m[:, k] for k, a in enumerate("xyz")})
    cols.update({f"b{a}_body_nT": b[:, k] for k, a in enumerate("xyz")})
    cols["thruster_on"] = np.asarray(series["thruster_on"], dtype=np.int8)
    cols["b_lvlh_x_nT"] = np.asarray(series["b_lvlh_x_t"]) * 1e9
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
    s = core_summary
    dt = s["deorbit_time_s"]
    out = {
        "kind": "p1",
        "name": scn.name,
        "engine": scn.thruster.engine,
        "thrust_model": scn.thruster.thrust_model,
        "attitude_mode": scn.attitude.mode,
        "deorbited": bool(s["deorbited"]),
        "deorbit_time_days": None if dt is None else dt / 86400.0,
        "end_time_days": s["end_time_s"] / 86400.0,
        "initial_perigee_altitude_km": s["initial_perigee_altitude_m"] / 1000.0,
        "final_perigee_altitude_km": s["final_perigee_altitude_m"] / 1000.0,
        "final_apogee_altitude_km": s["final_apogee_altitude_m"] / 1000.0,
        "perigee_drop_km": (s["initial_perigee_altitude_m"] - s["final_perigee_altitude_m"]) / 1000.0,
        "tracking_error_deg_median_after_1d": s["tracking_error_deg_median_after_1d"],
        "tracking_error_deg_max_after_1d": s["tracking_error_deg_max_after_1d"],
        "thruster_duty_fraction": s["thruster_duty_fraction"],
        "thruster_on_time_h": s["thruster_on_time_s"] / 3600.0,
        "thruster_exhausted": bool(s["thruster_exhausted"]),
        "propellant_used_kg": s["propellant_used_kg"],
        "cycles": s["cycles"],
        "integration_steps": s["steps"],
    }
    if compute_s is not None:
        out["compute_s"] = compute_s
    return out


def run_p1_scenario(
    scn: P1Scenario,
    out_dir: Path,
    base_dir: str | None = None,
    fmt: str | None = None,
    plots: bool | None = None,
    progress: bool = True,
    duration_days: float | None = None,
) -> dict[str, Any]:
    """The `deorbit run` job for a P1 scenario: time series, summary.json, plots."""
    from deorbit.progress import progress_bar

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
        from deorbit import plots_p1

        plots_p1.p1_plots(cols, out_dir, title=scn.name)
    return summary


def run_for_campaign(scenario: dict[str, Any], seed: int) -> dict[str, Any]:
    """Campaign runner: one dispersed scenario dict + run seed -> flat metrics (no files)."""
    from deorbit.scenario import scenario_from_dict

    data = dict(scenario)
    data["seed"] = int(seed) % (2**63)
    out = dict(data.get("output", {}))
    out["plots"] = False
    out.setdefault("sample_interval_s", 60.0)
    data["output"] = out
    scn = scenario_from_dict(data, source="campaign run")
    t0 = time.perf_counter()
    res = simulate(scn)
    summ = summary_dict(scn, res["summary"], time.perf_counter() - t0)
    return {k: v for k, v in summ.items() if k not in ("kind", "name")}


def validate_for_campaign(scenario: dict[str, Any]) -> list[str]:
    """Campaign validator: the dispersed scenario must pass the scenario schema (returns problems)."""
    from deorbit.errors import ScenarioError
    from deorbit.scenario import scenario_from_dict

    try:
        scenario_from_dict(scenario, source="dispersed scenario")
    except ScenarioError as exc:
        return [str(exc)]
    return []
