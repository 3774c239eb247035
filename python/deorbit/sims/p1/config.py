"""The P1 scenario as the core's nested configuration (`_native.p1_simulate`).

The one translation between the scenario file's fields (units in their names) and the core's
`P1Config` (SI, the same sections); the core owns the defaults and the checks.
"""

from __future__ import annotations

import math
from typing import Any

from deorbit.sims.fields import Field, FieldMap
from deorbit.sims.p1.scenario import P1Scenario
from deorbit.sims.units import DAY_S, HOUR_S

NT = 1e-9
MN = 1e-3

FIELDS = FieldMap(
    {
        # the core's field (SI): the scenario's field, the factor from its unit to SI, its unit
        "simulation.duration_s": Field("simulation.duration_days", DAY_S, "days"),
        "simulation.stop_altitude_m": Field("simulation.stop_altitude_km", 1000.0, "km"),
        "simulation.sample_interval_s": Field("output.sample_interval_s", 1.0, "s"),
        "sensors.magnetometer_bias_T": Field("sensors.magnetometer_bias_nT", NT, "nT"),
        "sensors.magnetometer_noise_T": Field("sensors.magnetometer_noise_nT", NT, "nT"),
        "attitude.initial_error_rad": Field("attitude.initial_error_deg", math.pi / 180.0, "deg"),
        "thruster.thrust_N": Field("thruster.thrust_mN", MN, "mN"),
        "thruster.lifetime_s": Field("thruster.lifetime_limit_h", HOUR_S, "h"),
        "control.detumble_until_rad_s": Field("control.detumble_until_rate_rad_s"),
        "spacecraft.gravity_gradient_torque": Field("environment.gravity_gradient"),
    }
)
"""The one map between the P1 scenario and the core's `P1Config`: `core_config` converts through it and
`deorbit.sims.p1.job.simulate` tells the core's input errors in the scenario's names and units with it."""


def core_config(
    scn: P1Scenario, duration_days: float | None = None, base_dir: str | None = None
) -> dict[str, Any]:
    """Nested config dict for `_native.p1_simulate` (SI units, the core's field names)."""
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
    days = duration_days if duration_days is not None else sim.duration_days
    return {
        "orbit": {"epoch": scn.epoch, "r_gcrf_m": list(r0), "v_gcrf_m_s": list(v0)},
        "spacecraft": {
            "mass_kg": sc.mass_kg,
            "inertia_kg_m2": sc.inertia_kg_m2.matrix(),
            "cd": sc.cd,
            "drag_area": sc.drag_area,
            "dims_m": list(sc.dims_m),
            "constant_area_m2": sc.constant_area_m2,
            "com_offset_body_m": list(sc.com_offset_body_m),
            "aero_torque": sc.aero_torque,
            "gravity_gradient_torque": env.gravity_gradient,
        },
        "attitude": {
            "mode": att.mode,
            "initial_error_rad": FIELDS.si("attitude.initial_error_rad", att.initial_error_deg or 0.0),
            "quaternion": att.quaternion,
            "rate_rad_s": list(att.rate_rad_s),
        },
        "control": {
            "law": ctl.law,
            "k1": ctl.k1,
            "k2": ctl.k2,
            "bdot_gain": ctl.bdot_gain,
            "detumble_until_rad_s": ctl.detumble_until_rate_rad_s,
            "torquer_on_s": ctl.torquer_on_s,
            "measure_s": ctl.measure_s,
            "dipole_max_A_m2": ctl.dipole_max_A_m2,
        },
        "thruster": {
            "engine": thr.engine,
            "thrust_N": FIELDS.si("thruster.thrust_N", thr.thrust_mN),
            "isp_s": thr.isp_s,
            "thrust_model": thr.thrust_model,
            "propellant_depletion": thr.propellant_depletion,
            "lifetime_s": FIELDS.si("thruster.lifetime_s", thr.lifetime_limit_h),
        },
        "sensors": {
            "magnetometer_noise_T": FIELDS.si("sensors.magnetometer_noise_T", sen.magnetometer_noise_nT),
            "magnetometer_bias_T": FIELDS.each_si("sensors.magnetometer_bias_T", sen.magnetometer_bias_nT),
            "gyro_noise_rad_s": sen.gyro_noise_rad_s,
            "gyro_bias_rad_s": list(sen.gyro_bias_rad_s),
            "gps_position_noise_m": sen.gps_position_noise_m,
            "gps_velocity_noise_m_s": sen.gps_velocity_noise_m_s,
        },
        "environment": {
            "gravity": env.gravity,
            "atmosphere": env.atmosphere,
            "space_weather": env.space_weather_config(base_dir),
            "magnetic_field": env.magnetic_field,
            "onboard_field": env.onboard_field,
            "use_eop": env.use_eop,
        },
        "simulation": {
            "duration_s": FIELDS.si("simulation.duration_s", days),
            "stop_altitude_m": FIELDS.si("simulation.stop_altitude_m", sim.stop_altitude_km),
            "substeps_torquer": sim.substeps_torquer,
            "substeps_measure": sim.substeps_measure,
            "sample_interval_s": FIELDS.si("simulation.sample_interval_s", scn.output.sample_interval_s),
            "seed": scn.seed,
        },
    }


__all__ = ["FIELDS", "core_config"]
