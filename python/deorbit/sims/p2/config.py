"""The P2 scenario as the core's nested configuration (`_native.p2_run`, `_native.p2_guidance`).

The one translation between the scenario file's fields (degrees, km, days, hours in their names) and the
core's P2 configuration (SI, the same sections); the core owns the defaults and the checks.
"""

from __future__ import annotations

import math
from typing import Any

from deorbit.sims.fields import Field, FieldMap
from deorbit.sims.p2.scenario import P2Scenario
from deorbit.sims.units import DAY_S, HOUR_S

KM = 1000.0
MINUTE_S = 60.0
RAD = math.pi / 180.0  # math.radians(x) == x * RAD, bit for bit

FIELDS = FieldMap(
    {
        # the core's field (SI): the scenario's field, the factor from its unit to SI, its unit
        "orbit.inclination_rad": Field("orbit.inclination_deg", RAD, "deg"),
        "orbit.raan_rad": Field("orbit.raan_deg", RAD, "deg"),
        "orbit.arg_latitude_rad": Field("orbit.arg_latitude_deg", RAD, "deg"),
        "orbit.altitude_m": Field("orbit.altitude_km", KM, "km"),
        "orbit.lifetime_s": Field("orbit.lifetime_days", DAY_S, "days"),
        # the start-altitude search (sim/p2/run.rs) names the lifetime by its limit key
        "p2.orbit.lifetime_s": Field("orbit.lifetime_days", DAY_S, "days"),
        "target.lat_rad": Field("target.lat_deg", RAD, "deg"),
        "target.lon_rad": Field("target.lon_deg", RAD, "deg"),
        "guidance.step_s": Field("guidance.step_hours", HOUR_S, "h"),
        "guidance.stop_error_m": Field("guidance.stop_error_km", KM, "km"),
        "guidance.min_lifetime_s": Field("guidance.min_lifetime_days", DAY_S, "days"),
        "guidance.terminal_altitude_m": Field("guidance.terminal_altitude_km", KM, "km"),
        "guidance.deorbit_altitude_m": Field("guidance.deorbit_altitude_km", KM, "km"),
        "guidance.max_lifetime_change_s": Field("guidance.max_lifetime_change_days", DAY_S, "days"),
        "guidance.max_horizon_s": Field("guidance.max_horizon_days", DAY_S, "days"),
        "guidance.min_band_s": Field("guidance.min_band_hours", HOUR_S, "h"),
        "truth.density_error.kind": Field("truth.density_error"),
        "truth.density_error.amplitudes": Field("truth.amplitudes"),
        "truth.density_error.periods_s": Field("truth.periods_days", DAY_S, "days"),
        "truth.density_error.phases_rad": Field("truth.phases_deg", RAD, "deg"),
        "truth.density_error": Field("truth.density_error"),
        "tracking.recompute_interval_s": Field("tracking.recompute_minutes", MINUTE_S, "min"),
        "navigation.lambda": Field("navigation.covariance_inflation"),
        "refresh.threshold_m": Field("refresh.threshold_km", KM, "km"),
        "refresh.check_interval_s": Field("refresh.check_hours", HOUR_S, "h"),
        "refresh.saturation_s": Field("refresh.saturation_hours", HOUR_S, "h"),
        "refresh.min_lifetime_s": Field("refresh.min_lifetime_days", DAY_S, "days"),
        "simulation.final_altitude_m": Field("simulation.final_altitude_km", KM, "km"),
    }
)
"""The one map between the P2 scenario and the core's P2 configuration: `core_config` converts through it
and the jobs tell the core's input errors in the scenario's names and units with it (a core field not
listed has the scenario's name and SI unit)."""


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
            "inclination_rad": FIELDS.si("orbit.inclination_rad", o.inclination_deg),
            "raan_rad": FIELDS.si("orbit.raan_rad", o.raan_deg),
            "arg_latitude_rad": FIELDS.si("orbit.arg_latitude_rad", o.arg_latitude_deg),
            "altitude_m": FIELDS.si("orbit.altitude_m", o.altitude_km),
            "lifetime_s": FIELDS.si("orbit.lifetime_s", o.lifetime_days),
        },
        "target": {
            "lat_rad": FIELDS.si("target.lat_rad", t.lat_deg),
            "lon_rad": FIELDS.si("target.lon_rad", t.lon_deg),
        },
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
            "step_s": FIELDS.si("guidance.step_s", g.step_hours),
            "stop_error_m": FIELDS.si("guidance.stop_error_m", g.stop_error_km),
            "min_lifetime_s": FIELDS.si("guidance.min_lifetime_s", g.min_lifetime_days),
            "terminal_altitude_m": FIELDS.si("guidance.terminal_altitude_m", g.terminal_altitude_km),
            "terminal_cb_m2_kg": g.terminal_cb_m2_kg,
            "deorbit_altitude_m": FIELDS.si("guidance.deorbit_altitude_m", g.deorbit_altitude_km),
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
            "max_horizon_s": FIELDS.si("guidance.max_horizon_s", g.max_horizon_days),
            "min_band_s": FIELDS.si("guidance.min_band_s", g.min_band_hours),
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
                "periods_s": FIELDS.each_si("truth.density_error.periods_s", tr.periods_days),
                "phases_rad": None
                if tr.phases_deg is None
                else FIELDS.each_si("truth.density_error.phases_rad", tr.phases_deg),
            },
        },
        "tracking": {
            "q_diag": list(trk.q_diag),
            "r": trk.r,
            "recompute_interval_s": FIELDS.si("tracking.recompute_interval_s", trk.recompute_minutes),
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
            "threshold_m": FIELDS.si("refresh.threshold_m", ref.threshold_km),
            "check_interval_s": FIELDS.si("refresh.check_interval_s", ref.check_hours),
            "saturation_s": FIELDS.si("refresh.saturation_s", ref.saturation_hours),
            "min_lifetime_s": FIELDS.si("refresh.min_lifetime_s", ref.min_lifetime_days),
        },
        "simulation": {
            "closed_loop": closed_loop,
            "control_step_s": sim.control_step_s,
            "final_altitude_m": FIELDS.si("simulation.final_altitude_m", sim.final_altitude_km),
            "seed": sim.seed,
            "rtol": sim.rtol,
            "atol_m": sim.atol_m,
        },
    }


__all__ = ["FIELDS", "core_config"]
