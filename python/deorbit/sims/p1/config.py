"""The P1 scenario as the flat config dict of the core simulation (`_native.p1_simulate`).

The one translation between the scenario file's fields (units in their names) and the core's (SI).
"""

from __future__ import annotations

import math
from typing import Any

from deorbit.sims.p1.scenario import P1Scenario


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


__all__ = ["core_config"]
