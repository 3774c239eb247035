"""The P2 scenario as the core's nested configuration (`_native.p2_run`, `_native.p2_guidance`).

The one translation between the scenario file's fields (degrees, km, days, hours in their names) and the
core's P2 configuration (SI, the same sections); the core owns the defaults and the checks.
"""

from __future__ import annotations

import math
from typing import Any

from deorbit.sims.p2.scenario import P2Scenario
from deorbit.sims.units import DAY_S, HOUR_S

KM = 1000.0
MINUTE_S = 60.0


def core_config(scn: P2Scenario, base_dir: str | None = None, closed_loop: bool = True) -> dict[str, Any]:
    """Nested config dict for the core (SI units, the core's field names). A relative
    `truth.space_weather_file` is read from `base_dir`."""
    o, t, d, g, tr, trk, nav, ref, sim = (
        scn.orbit,
        scn.target,
        scn.device,
        scn.guidance,
        scn.truth,
        scn.tracking,
        scn.navigation,
        scn.refresh,
        scn.simulation,
    )
    return {
        "orbit": {
            "epoch": o.start_epoch(),
            "inclination_rad": math.radians(o.inclination_deg),
            "raan_rad": math.radians(o.raan_deg),
            "arg_latitude_rad": math.radians(o.arg_latitude_deg),
            "altitude_m": None if o.altitude_km is None else o.altitude_km * KM,
            "lifetime_s": o.lifetime_days * DAY_S,
        },
        "target": {"lat_rad": math.radians(t.lat_deg), "lon_rad": math.radians(t.lon_deg)},
        "device": {
            "mass_kg": d.mass_kg,
            "cd": d.cd,
            "bus_area_m2": d.bus_area_m2,
            "device_area_m2": d.device_area_m2,
            "boom_length_max_m": d.boom_length_max_m,
            "quantum_m": d.quantum_m,
            "boom_speed_m_s": d.boom_speed_m_s,
            "deadband_m": d.deadband_m,
        },
        "guidance": {
            "method": g.method,
            "longitude_rate": g.longitude_rate,
            "inner_iterations": g.inner_iterations,
            "step_s": g.step_hours * HOUR_S,
            "stop_error_m": g.stop_error_km * KM,
            "min_lifetime_s": g.min_lifetime_days * DAY_S,
            "terminal_altitude_m": g.terminal_altitude_km * KM,
            "terminal_cb_m2_kg": g.terminal_cb_m2_kg,
            "deorbit_altitude_m": g.deorbit_altitude_km * KM,
            "tracking_margin": g.tracking_margin,
            "tracking_density_margin": g.tracking_density_margin,
            "max_lifetime_change_s": g.max_lifetime_change_s(),
            "drag_work_enforcement": g.drag_work_enforcement,
            "drag_work_rtol": g.drag_work_rtol,
            "knowledge": g.knowledge,
            "rtol": g.rtol,
            "atol_m": g.atol_m,
            "max_solves": g.max_solves,
            "record_step_s": g.record_step_s,
            "max_horizon_s": g.max_horizon_days * DAY_S,
            "min_band_s": g.min_band_hours * HOUR_S,
            "spread": g.spread,
        },
        "truth": {
            "environment": {
                "gravity": tr.gravity,
                "atmosphere": tr.atmosphere,
                "space_weather": tr.space_weather_config(base_dir),
                "magnetic_field": None,
                "onboard_field": None,
                "use_eop": tr.use_eop,
            },
            "density_error": {
                "kind": tr.density_error,
                "amplitudes": list(tr.amplitudes),
                "periods_s": [p * DAY_S for p in tr.periods_days],
                "phases_rad": None if tr.phases_deg is None else [math.radians(p) for p in tr.phases_deg],
            },
        },
        "tracking": {
            "q_diag": list(trk.q_diag),
            "r": trk.r,
            "recompute_interval_s": trk.recompute_minutes * MINUTE_S,
        },
        "navigation": {
            "gps_sigma_pos_m": nav.gps_sigma_pos_m,
            "gps_sigma_vel_m_s": nav.gps_sigma_vel_m_s,
            "accel_noise_fraction": nav.accel_noise_fraction,
            "lambda": nav.covariance_inflation,
            "density_state": nav.density_state,
            "density_sigma0": nav.density_sigma0,
            "density_random_walk_per_sqrt_s": nav.density_random_walk_per_sqrt_s,
        },
        "refresh": {
            "enabled": ref.enabled,
            "threshold_m": ref.threshold_km * KM,
            "check_interval_s": ref.check_hours * HOUR_S,
            "saturation_s": ref.saturation_hours * HOUR_S,
            "min_lifetime_s": ref.min_lifetime_days * DAY_S,
        },
        "simulation": {
            "closed_loop": closed_loop,
            "control_step_s": sim.control_step_s,
            "final_altitude_m": sim.final_altitude_km * KM,
            "seed": sim.seed,
            "rtol": sim.rtol,
            "atol_m": sim.atol_m,
        },
    }


__all__ = ["core_config"]
