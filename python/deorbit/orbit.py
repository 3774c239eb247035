"""Orbit propagation: the Python API over the core propagator, and the orbit-scenario job."""

from __future__ import annotations

import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from deorbit import _native
from deorbit._io import write_json, write_table

R_EARTH_EQ_M = 6378137.0


def propagate(
    epoch: str,
    r_gcrf_m: Sequence[float],
    v_gcrf_m_s: Sequence[float],
    duration_s: float,
    *,
    gravity: str = "j2",
    atmosphere: str = "none",
    f107: float | None = None,
    f107a: float | None = None,
    ap: float | None = None,
    space_weather_text: str | None = None,
    interpolation: str = "step",
    ap_history: bool = False,
    cd: float = 2.2,
    area_m2: float = 0.0,
    mass_kg: float = 1.0,
    stop_altitude_km: float | None = None,
    output_step_s: float = 60.0,
    method: str = "dop853",
    rtol: float = 1e-10,
    atol_m: float = 1e-4,
    use_eop: bool = True,
) -> dict[str, Any]:
    """Cowell propagation in GCRF with point-mass/J2/J4 gravity and drag in a co-rotating atmosphere.

    Space weather: give ``f107``, ``f107a`` and ``ap`` for constant indices, or none of them for the
    shipped CSSI history table (or ``space_weather_text``, a table of the same format). Returns a dict
    with arrays ``t_s``, ``r_gcrf_m`` (N×3), ``v_gcrf_m_s``, ``drag_work_j_kg``, ``altitude_m``
    (geodetic), and ``reentry_time_s`` (None unless the stop altitude was crossed).
    """
    return _native.propagate(
        epoch,
        list(map(float, r_gcrf_m)),
        list(map(float, v_gcrf_m_s)),
        float(duration_s),
        gravity=gravity,
        atmosphere=atmosphere,
        f107=f107,
        f107a=f107a,
        ap=ap,
        space_weather_text=space_weather_text,
        interpolation=interpolation,
        ap_history=ap_history,
        cd=cd,
        area_m2=area_m2,
        mass_kg=mass_kg,
        stop_altitude_km=stop_altitude_km,
        output_step_s=output_step_s,
        method=method,
        rtol=rtol,
        atol_m=atol_m,
        use_eop=use_eop,
    )


def state_columns(r_gcrf_m: np.ndarray, v_gcrf_m_s: np.ndarray) -> dict[str, np.ndarray]:
    """GCRF position and velocity as the columns x_m ... vz_m_s."""
    r = np.asarray(r_gcrf_m)
    v = np.asarray(v_gcrf_m_s)
    names = ("x_m", "y_m", "z_m", "vx_m_s", "vy_m_s", "vz_m_s")
    return dict(zip(names, (r[:, 0], r[:, 1], r[:, 2], v[:, 0], v[:, 1], v[:, 2]), strict=True))


def element_columns(r_gcrf_m: np.ndarray, v_gcrf_m_s: np.ndarray) -> dict[str, np.ndarray]:
    """Osculating elements of a state series (km, deg), with perigee and apogee altitudes above R_E."""
    el = _native.elements_series(np.asarray(r_gcrf_m), np.asarray(v_gcrf_m_s))
    return {
        "semi_major_axis_km": el["a_m"] / 1000.0,
        "eccentricity": el["e"],
        "inclination_deg": np.degrees(el["i_rad"]),
        "raan_deg": np.degrees(el["raan_rad"]),
        "argp_deg": np.degrees(el["argp_rad"]),
        "perigee_altitude_km": el["perigee_alt_m"] / 1000.0,
        "apogee_altitude_km": el["apogee_alt_m"] / 1000.0,
    }


def trajectory_columns(result: dict[str, Any]) -> dict[str, np.ndarray]:
    """Flat output columns (SI, plus km/deg where named) with osculating elements."""
    r, v = result["r_gcrf_m"], result["v_gcrf_m_s"]
    return {
        "t_s": np.asarray(result["t_s"]),
        **state_columns(r, v),
        "altitude_km": np.asarray(result["altitude_m"]) / 1000.0,
        "drag_work_j_kg": np.asarray(result["drag_work_j_kg"]),
        **element_columns(r, v),
    }


def run_orbit_scenario(
    scn: Any, out_dir: Path, base_dir: str | None = None, fmt: str | None = None, plots: bool | None = None
) -> dict[str, Any]:
    """Runs an `OrbitScenario`; writes trajectory, summary.json and plots into out_dir."""
    r0, v0 = scn.orbit.state()
    env = scn.environment
    sc = scn.spacecraft
    prop = scn.propagation
    t0 = time.perf_counter()
    res = propagate(
        scn.epoch,
        r0,
        v0,
        prop.duration_days * 86400.0,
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
    wall = time.perf_counter() - t0
    cols = trajectory_columns(res)
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    path = write_table(
        out_dir / "trajectory",
        cols,
        fmt or scn.output.format,
        metadata={"scenario": scn.name, "epoch": scn.epoch, "frame": "GCRF"},
    )
    rt = res["reentry_time_s"]
    summary = {
        "kind": "orbit",
        "name": scn.name,
        "epoch": scn.epoch,
        "reentered": rt is not None,
        "reentry_time_s": rt,
        "reentry_time_days": None if rt is None else rt / 86400.0,
        "final_time_s": res["final_t_s"],
        "initial_altitude_km": float(cols["altitude_km"][0]),
        "final_altitude_km": float(cols["altitude_km"][-1]),
        "final_perigee_altitude_km": float(cols["perigee_altitude_km"][-1]),
        "final_apogee_altitude_km": float(cols["apogee_altitude_km"][-1]),
        "drag_work_j_kg": float(cols["drag_work_j_kg"][-1]),
        "n_steps": res["n_steps"],
        "n_evals": res["n_evals"],
        "compute_s": wall,
        "trajectory_file": path.name,
        "models": {
            "gravity": env.gravity,
            "atmosphere": env.atmosphere,
            "space_weather": env.space_weather if env.atmosphere == "nrlmsise00" else None,
        },
    }
    write_json(out_dir / "summary.json", summary)
    if scn.output.plots if plots is None else plots:
        from deorbit import plots as _plots

        _plots.orbit_plots(cols, out_dir, title=scn.name)
    return summary
