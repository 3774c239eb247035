"""P2 — drag-modulated re-entry targeting (Omar & Bevilacqua 2019): the Python jobs around the core
(scenario -> config -> core -> files, plots, summary). `run` is `deorbit run` (guidance and the closed
loop), `guidance` is `deorbit guidance` (the guidance alone)."""

from __future__ import annotations

import csv
import math
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from deorbit._io import atomic_path, write_json, write_table
from deorbit.sims.fields import call_core
from deorbit.sims.p2.config import FIELDS, core_config
from deorbit.sims.p2.scenario import P2Scenario, utc_after
from deorbit.sims.units import DAY_S, HOUR_S

KM_PER_M = 1e-3
DEG_PER_RAD = 180.0 / math.pi


def simulate(
    scn: P2Scenario,
    progress: Callable[[float], Any] | None = None,
    base_dir: str | None = None,
    closed_loop: bool = True,
) -> dict[str, Any]:
    """Runs the core: the guidance and (``closed_loop``) the closed-loop run; returns the core's dict. The
    core's input errors are raised in the scenario's field names and units."""
    from deorbit import _native

    config = core_config(scn, base_dir, closed_loop=closed_loop)
    call = _native.p2_run if closed_loop else _native.p2_guidance
    return call_core(FIELDS, call, config, progress)


def series_columns(series: dict[str, Any]) -> dict[str, np.ndarray]:
    """Flat output columns of a closed-loop run (one row per control step; SI plus km/deg where named)."""
    from deorbit.orbit import state_columns

    dr = np.asarray(series["dr_m"])
    dv = np.asarray(series["dv_m_s"])
    est = np.asarray(series["est"])
    cols: dict[str, np.ndarray] = {"t_s": np.asarray(series["t_s"], dtype=float)}
    cols["altitude_km"] = np.asarray(series["altitude_m"]) * KM_PER_M
    cols["guidance_altitude_km"] = np.asarray(series["guidance_altitude_m"]) * KM_PER_M
    cols.update({f"d{a}_m": dr[:, k] for k, a in enumerate("xyz")})
    cols.update({f"d{a}dot_m_s": dv[:, k] for k, a in enumerate("xyz")})
    for k, name in enumerate(("est_dx_m", "est_dy_m", "est_dxdot_m_s", "est_dydot_m_s")):
        cols[name] = est[:, k]
    for name in (
        "lat_deg",
        "lon_deg",
        "guidance_lat_deg",
        "guidance_lon_deg",
        "density_error",
        "density_error_est",
        "cb_guidance_m2_kg",
        "cb_command_m2_kg",
        "cb_actual_m2_kg",
        "boom_length_m",
    ):
        cols[name] = np.asarray(series[name], dtype=float)
    cols["motor_on"] = np.asarray(series["motor_on"], dtype=bool)  # the boom moved after this sample
    cols["saturated"] = np.asarray(series["saturated"], dtype=bool)
    cols.update(state_columns(np.asarray(series["r_gcrf_m"]), np.asarray(series["v_gcrf_m_s"])))
    return cols


def _deg(x: float | None) -> float | None:
    return None if x is None else math.degrees(x)


def _km(x: float | None) -> float | None:
    return None if x is None or not math.isfinite(x) else x * KM_PER_M


def cb_bounds_m2_kg(scn: P2Scenario) -> tuple[float, float]:
    """The device's smallest and largest C_b = C_d A / (2 m) (booms retracted, fully deployed)."""
    d = scn.device
    lo = d.cd * d.bus_area_m2 / (2.0 * d.mass_kg)
    return lo, d.cd * (d.bus_area_m2 + d.device_area_m2) / (2.0 * d.mass_kg)


def summary_dict(
    scn: P2Scenario, core_summary: dict[str, Any], compute_s: float | None = None
) -> dict[str, Any]:
    """The run's summary (degrees, km, days, ISO UTC) from the core's (SI)."""
    s = core_summary
    epoch = scn.epoch
    deorbit_km = scn.guidance.deorbit_altitude_km
    final_km = scn.simulation.final_altitude_km
    cb_min, cb_max = cb_bounds_m2_kg(scn)
    max_pos = s.get("max_position_error_m")
    out: dict[str, Any] = {
        "kind": "p2",
        "name": scn.name,
        "epoch": epoch,
        "method": scn.guidance.method,
        "knowledge": scn.guidance.knowledge,
        "density_error": scn.truth.density_error,
        "deorbited": bool(s["deorbited"]),
        "start_altitude_km": s["start_altitude_m"] * KM_PER_M,
        "target_lat_deg": _deg(s["target_lat_rad"]),
        "target_lon_deg": _deg(s["target_lon_rad"]),
        "guidance_error_km": _km(s["guidance_error_m"]),
        "guidance_internal_error_km": _km(s.get("guidance_internal_error_m")),
        "guidance_converged": bool(s["guidance_converged"]),
        "guidance_reentry_days": None if s["guidance_reentry_s"] is None else s["guidance_reentry_s"] / DAY_S,
        "guidance_reentry_lat_deg": _deg(s["guidance_reentry_lat_rad"]),
        "guidance_reentry_lon_deg": _deg(s["guidance_reentry_lon_rad"]),
        "guidance_reentry_utc": utc_after(epoch, s["guidance_reentry_s"]),
        "final_guidance_error_km": _km(s.get("final_guidance_error_m")),
        "final_guidance_reentry_lat_deg": _deg(s.get("final_guidance_reentry_lat_rad")),
        "final_guidance_reentry_lon_deg": _deg(s.get("final_guidance_reentry_lon_rad")),
        "final_guidance_reentry_utc": utc_after(epoch, s.get("final_guidance_reentry_s")),
        "guidance_propagations": s["guidance_propagations"],
        "guidance_compute_s": s["guidance_compute_s"],
        "refresh_compute_s": s.get("refresh_compute_s"),
        "refreshes": s.get("refreshes"),
        "refresh_checks": s.get("refresh_checks"),
        "reentry_days": None if s["reentry_s"] is None else s["reentry_s"] / DAY_S,
        "reentry_lat_deg": _deg(s["reentry_lat_rad"]),
        "reentry_lon_deg": _deg(s["reentry_lon_rad"]),
        "reentry_utc": utc_after(epoch, s["reentry_s"]),
        "reentry_miss_target_km": _km(s.get("reentry_miss_target_m")),
        "reentry_miss_guidance_km": _km(s.get("reentry_miss_guidance_m")),
        "deorbit_altitude_km": deorbit_km,
        "final_altitude_km": final_km,
        # the keys name the paper's altitudes; deorbit_altitude_km / final_altitude_km say which were used
        "tracking_error_km_at_120km": _km(s.get("tracking_error_m_at_deorbit_altitude")),
        # at 90 km: between the points where the spacecraft and the guidance each cross it (at the
        # same instant the two are tens of km apart from timing alone, given beside it)
        "tracking_error_km_at_90km": _km(s.get("tracking_error_m_at_final_altitude")),
        "position_error_km_at_90km_same_time": _km(s.get("position_error_m_at_final_altitude_same_time")),
        "miss_target_km_at_90km": _km(s.get("final_altitude_miss_target_m")),
        "max_position_error_km": _km(max_pos),  # the whole run, the fall below 120 km included
        "max_position_error_km_to_120km": _km(s.get("max_position_error_m_tracked")),  # while tracked
        "motor_on_fraction": s.get("motor_on_fraction"),  # on-time / flight time (not the motor_on column)
        "motor_on_h": None if s.get("motor_on_s") is None else s["motor_on_s"] / HOUR_S,
        "end_days": s["end_s"] / DAY_S,
        "cycles": s.get("cycles"),
        "cb_min_m2_kg": cb_min,
        "cb_max_m2_kg": cb_max,
    }
    if compute_s is not None:
        out["compute_s"] = compute_s
    return out


def guidance_dict(result: dict[str, Any]) -> dict[str, Any]:
    """The guidance of a run for guidance.json and the plots: its solves (hours, km), its profile (seconds
    from its start), the spliced profile flown (seconds from the run start), convergence."""
    g = result["guidance"]
    iterations = [
        {
            **it,
            "epoch_offset_h": it["epoch_offset_s"] / HOUR_S,
            "error_km": _km(it["error_m"]),
            "predicted_error_km": _km(it.get("predicted_error_m")),
            "schedule_error_km": _km(it.get("schedule_error_m")),
            "deorbit_days": None if it.get("deorbit_s") is None else it["deorbit_s"] / DAY_S,
        }
        for it in g["iterations"]
    ]
    return {
        "converged": bool(g["converged"]),
        "error_km": _km(g["error_m"]),
        "reentry_s": g["reentry_s"],
        "reentry_lat_deg": _deg(g["reentry_lat_rad"]),
        "reentry_lon_deg": _deg(g["reentry_lon_rad"]),
        "propagations": g["propagations"],
        "terminal_cb_m2_kg": g.get("terminal_cb_m2_kg"),
        "iterations": iterations,
        "profile": list(g["profile"]),
        "cb_profile": list(result["cb_profile"]),
        "refreshes": [
            {"t0_s": t0, "error_km": _km(r["error_m"])} for t0, r in result.get("guidances", [])[1:]
        ],
    }


def write_cb_profile(path: Path, epoch: str, profile: list[dict[str, float]]) -> Path:
    """The flown C_b profile as CSV (start_utc, end_utc, cb_m2_kg), written atomically."""
    with atomic_path(path) as tmp, tmp.open("w", newline="", encoding="utf-8") as f:
        w = csv.writer(f)
        w.writerow(["start_utc", "end_utc", "cb_m2_kg"])
        for seg in profile:
            w.writerow(
                [utc_after(epoch, seg["start_s"]), utc_after(epoch, seg["end_s"]), repr(seg["cb_m2_kg"])]
            )
    return Path(path)


def _job(
    scn: P2Scenario,
    out_dir: Path,
    closed_loop: bool,
    base_dir: str | None,
    fmt: str | None,
    plots: bool | None,
    progress: bool,
) -> dict[str, Any]:
    from deorbit.progress import progress_bar

    what = "run" if closed_loop else "guidance"
    t0 = time.perf_counter()
    with progress_bar(f"p2 {what} {scn.name}", enabled=progress) as cb:
        res = simulate(scn, progress=cb, base_dir=base_dir, closed_loop=closed_loop)
    wall = time.perf_counter() - t0
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    summary = summary_dict(scn, res["summary"], wall)
    cols = None
    if res.get("series") is not None:
        cols = series_columns(res["series"])
        path = write_table(
            out_dir / "timeseries",
            cols,
            fmt or scn.output.format,
            metadata={
                "scenario": scn.name,
                "epoch": scn.epoch,
                "frame": "GCRF; d*: true minus guidance in LVLH (x radial, y along-track, z normal)",
            },
        )
        summary["timeseries_file"] = path.name
    guid = guidance_dict(res)
    write_json(out_dir / "guidance.json", guid)
    write_cb_profile(out_dir / "cb_profile.csv", scn.epoch, guid["cb_profile"])
    write_json(out_dir / "summary.json", summary)
    if scn.output.plots if plots is None else plots:
        from deorbit.sims.p2.plots import p2_plots

        p2_plots(cols, guid, summary, out_dir, title=scn.name)
    return summary


def run(
    scn: P2Scenario,
    out_dir: Path,
    base_dir: str | None = None,
    fmt: str | None = None,
    plots: bool | None = None,
    progress: bool = True,
) -> dict[str, Any]:
    """The `deorbit run` job of a P2 scenario: guidance, closed loop, time series, cb_profile.csv,
    guidance.json, summary.json, plots; returns the summary. (``--duration-days`` sets the orbit's
    lifetime, the start altitude computed from it: the kind's duration field.)"""
    return _job(scn, out_dir, True, base_dir, fmt, plots, progress)


def guidance(
    scn: P2Scenario,
    out_dir: Path,
    base_dir: str | None = None,
    plots: bool | None = None,
    progress: bool = True,
) -> dict[str, Any]:
    """The `deorbit guidance` job: the guidance alone (cb_profile.csv, guidance.json, summary.json,
    plots); returns the summary."""
    return _job(scn, out_dir, False, base_dir, None, plots, progress)


__all__ = [
    "cb_bounds_m2_kg",
    "guidance",
    "guidance_dict",
    "run",
    "series_columns",
    "simulate",
    "summary_dict",
    "write_cb_profile",
]
