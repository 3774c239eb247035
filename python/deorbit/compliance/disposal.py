"""Disposal options, from a given epoch, with the project's own models.

* ``none``: the object decays with its fitted (or given) ballistic coefficient.
* ``drag-device``: the D3 drag device at full deployment from the disposal epoch on. Its C_b is the core's
  C_b map of the P2 device (``cb_from_boom_lengths_m2_kg`` with the four booms at their full length: the
  P2 spacecraft, bus and device, as the P2 simulation flies it), or, with a user-given deployed area, the
  fitted C_b plus C_d A_device / m (the object's own mass and C_d).
* ``thrust``: an electric thruster of the P1 catalogue fired with the P1 duty cycle, from the disposal epoch
  for a thrust time. Its effect is the orbit-averaged deceleration that a P1 simulation of that engine
  measures on the object's orbit (the slope of the energy semi-major axis of a one-day P1 run, the field
  tracker and the thrust rule in the loop), turned into a lowering of the near-circular orbit by Gauss's
  equation for a tangential deceleration a_t, da/dt = -2 a_t sqrt(a^3/mu), integrated in closed form:
  a(T)^(-1/2) = a0^(-1/2) + a_t T / sqrt(mu). The decay then starts from the lowered orbit at the end of
  the thrust arc. The measured deceleration includes the drag of the P1 run's altitude (small beside the
  thrust above ~500 km).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from datetime import datetime, timedelta
from typing import Any

import numpy as np

from deorbit.errors import InputError
from deorbit.scenario.base import MU_EARTH_M3_S2
from deorbit.sims.units import DAY_S

DISPOSALS = ("none", "drag-device", "thrust")
BOOM_COUNT = 4
P1_MEASURE_DAYS = 1.0
"""Length of the P1 run that measures the thruster's orbit-averaged deceleration (about 14 orbits: many
duty cycles and field-tracker periods)."""
P1_EPOCH = "2018-01-01T00:00:00Z"  # the P1 scenarios' epoch (IGRF-12 valid)


@dataclass(frozen=True)
class Disposal:
    kind: str
    start_utc: datetime
    ballistic_coefficient_m2_kg: float  # after the disposal starts (drag device) or the object's (thrust)
    thrust_time_days: float = 0.0
    deceleration_m_s2: float = 0.0  # the P1-measured orbit-averaged tangential deceleration
    note: str = ""


def p2_device_cb_m2_kg() -> float:
    """C_b of the P2 spacecraft with the D3 booms fully deployed (the core's map)."""
    from deorbit import _native
    from deorbit.sims.p2.scenario import P2Device

    device = P2Device().model_dump()
    return float(_native.cb_from_boom_lengths_m2_kg([device["boom_length_max_m"]] * BOOM_COUNT, device))


def device_cb_m2_kg(fitted_cb: float, area_m2: float | None, mass_kg: float | None, cd: float | None) -> float:
    """C_b with the device deployed: the P2 device's map, or the fitted C_b plus C_d A / m of a given area."""
    from deorbit._input import check_number

    if area_m2 is None:
        return p2_device_cb_m2_kg()
    if mass_kg is None:
        raise InputError("invalid --device-area-m2: give the object's --mass-kg too (C_d A / m of the device)")
    fitted_cb = check_number("fitted_cb", fitted_cb, 0.0, 1.0, lo_open=True, unit="m²/kg")
    area_m2 = check_number("area_m2", area_m2, 0.0, 100.0, lo_open=True, unit="m²")
    mass_kg = check_number("mass_kg", mass_kg, 0.0, 10_000.0, lo_open=True, unit="kg")
    cd = 2.2 if cd is None else check_number("cd", cd, 0.0, 10.0, lo_open=True)
    cb = fitted_cb + cd * area_m2 / mass_kg
    if not math.isfinite(cb):  # a mass so small (a denormal) that C_d A / m overflows
        raise InputError(
            f"invalid mass_kg {mass_kg:g} kg: the device's C_d A / m ({cd:g} × {area_m2:g} m² / mass) is not finite"
        )
    return cb


def thruster_engines() -> list[str]:
    """The P1 catalogue's engines (the core's vocabulary, less the user-defined ``custom``)."""
    from deorbit import _native

    return [e for e in _native.vocabulary()["engine"] if e != "custom"]


def measure_p1_deceleration(engine: str, altitude_km: float, inclination_deg: float,
                            mass_kg: float | None) -> tuple[float, dict[str, Any]]:
    """The orbit-averaged tangential deceleration (m/s^2) that a one-day P1 run of ``engine`` measures: the
    P1 case (its 3U spacecraft, field tracker, duty cycle and thrust rule: the core's P1 defaults, epoch
    P1_EPOCH) on the object's altitude and inclination, with the object's mass where given."""
    from deorbit import _native
    from deorbit.scenario import scenario_from_dict
    from deorbit.sims.p1.job import simulate

    if engine not in thruster_engines():
        raise InputError(f"invalid --thruster {engine!r}: allowed {', '.join(thruster_engines())}")
    data: dict[str, Any] = {
        "kind": "p1", "name": f"thrust disposal ({engine})", "epoch": P1_EPOCH,
        "orbit": {"altitude_km": altitude_km, "inclination_deg": inclination_deg},
        "thruster": {"engine": engine},
    }
    if mass_kg is not None:
        data["spacecraft"] = {"mass_kg": mass_kg}
    scn = scenario_from_dict(data, source="thrust disposal")
    res = simulate(scn, duration_days=P1_MEASURE_DAYS)
    series = res["series"]
    t = np.asarray(series["t_s"], dtype=float)
    a = np.asarray(_native.energy_sma_series(scn.epoch, t, np.asarray(series["r_gcrf_m"]),
                                             np.asarray(series["v_gcrf_m_s"])), dtype=float)
    slope = float(np.polyfit(t, a, 1)[0])  # m/s
    decel = -0.5 * slope * math.sqrt(MU_EARTH_M3_S2 / float(a.mean()) ** 3)
    if not decel > 0:
        raise InputError(f"the P1 run of engine {engine!r} did not lower the orbit (da/dt = {slope:.3g} m/s)")
    return decel, {"engine": engine, "da_dt_km_per_day": slope * DAY_S / 1000.0, "deceleration_m_s2": decel,
                   "duty_fraction": res["summary"].get("thruster_duty_fraction"), "run_days": P1_MEASURE_DAYS,
                   "mass_kg": float(scn.spacecraft.mass_kg)}


def lowered_sma_m(a0_m: float, deceleration_m_s2: float, thrust_s: float) -> float:
    """Semi-major axis after ``thrust_s`` of tangential deceleration (Gauss, near-circular, closed form)."""
    from deorbit._input import check_number

    a0_m = check_number("a0_m", a0_m, 6.4e6, 1e12, unit="m")
    deceleration_m_s2 = check_number("deceleration_m_s2", deceleration_m_s2, 0.0, 1.0, unit="m/s²")
    thrust_s = check_number("thrust_s", thrust_s, 0.0, 3650.0 * DAY_S, unit="s")
    return (a0_m**-0.5 + deceleration_m_s2 * thrust_s / math.sqrt(MU_EARTH_M3_S2)) ** -2


def lowered_state(r_gcrf_m, v_gcrf_m_s, a_new_m: float) -> tuple[list[float], list[float]]:
    """The state with its semi-major axis replaced (shape and orientation kept; eccentricity capped so that
    the perigee stays above the surface)."""
    from deorbit import _native
    from deorbit._input import check_number

    a_new_m = check_number("a_new_m", a_new_m, 6.4e6, 1e12, unit="m")
    r = [check_number(f"r_gcrf_m[{k}]", x, -1e9, 1e9, unit="m") for k, x in enumerate(r_gcrf_m)]
    v = [check_number(f"v_gcrf_m_s[{k}]", x, -1e5, 1e5, unit="m/s") for k, x in enumerate(v_gcrf_m_s)]
    try:
        _a, e, i, raan, argp, ta = _native.state_to_elements(r, v)
    except InputError as exc:
        raise InputError(f"invalid r_gcrf_m, v_gcrf_m_s: {exc}") from None
    r, v = _native.elements_to_state(a_new_m, min(e, 0.5 * (1.0 - 6.4e6 / a_new_m)) if a_new_m > 6.4e6 else e,
                                     i, raan, argp, ta)
    return list(r), list(v)


def start_after(at: datetime, disposal: Disposal) -> datetime:
    return disposal.start_utc + timedelta(days=disposal.thrust_time_days)


__all__ = ["DISPOSALS", "Disposal", "device_cb_m2_kg", "lowered_sma_m", "lowered_state",
           "measure_p1_deceleration", "p2_device_cb_m2_kg"]
