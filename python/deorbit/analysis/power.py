"""Solar generation and battery state of charge of the D3 CubeSat (D3 paper §6.1, eq 20, Table 2, Fig 18).

Each body face with cells gives (docs/models.md, "D3 power", states every assumption)

    P = eta * P_max * max(0, n . s) * nu        (D3 paper eq 20, with the eclipse and an efficiency factor)

n the face's outward normal, s the unit vector to the Sun, nu the illuminated fraction of the solar disc
(cylindrical shadow: 0 or 1; conical: umbra 0, penumbra between, from the core). The body axes follow the
mission phase: "drag" (the paper's power case: +z along the velocity, +y to zenith, +x along the orbit
normal) or "gravity_gradient" (+z to zenith, +x along the orbit normal). The orbit is the paper's circular
Kepler orbit or a J2 propagation by the core; the Sun is the core's almanac ephemeris. The battery is
charged by the generation and drained by the Table 1 loads (data/d3/budget.toml), with the sheddable loads
off while the charge is below the shedding threshold.
"""

from __future__ import annotations

import math
import tomllib
from pathlib import Path
from typing import Any, Literal

from pydantic import Field, ValidationError, model_validator

from deorbit.scenario.base import MU_EARTH_M3_S2, R_EARTH_EQ_KM, EpochStr, Strict, field_error
from deorbit.sims.units import DAY_S, HOUR_S

M_PER_KM = 1000.0
J_PER_WH = 3600.0
W_PER_MW = 1.0e-3
EARTH_ROTATION_RAD_S = 7.292115e-5
"""Earth's rotation rate (IERS conventional value), for the velocity relative to the rotating Earth."""
FACES = ("+x", "+y", "+z", "-x", "-y", "-z")
GAP_THRESHOLD_W = 1.0e-9
"""Generation below this counts as none (the longest gap without generation, R34)."""


# --------------------------------------------------------------------------------------------- the budget


class BudgetComponent(Strict):
    name: str
    mass_g: float = Field(ge=0.0)
    avg_power_mW: float = Field(ge=0.0, description="Table 1 average, as printed")
    cost_USD: float = Field(ge=0.0)
    peak_mW: float | None = Field(None, ge=0.0)
    base_mW: float = Field(0.0, ge=0.0, description="drawn continuously")
    burst_mW: float = Field(0.0, ge=0.0, description="drawn on top of base_mW during a burst")
    burst_duty: float = Field(0.0, ge=0.0, le=1.0)
    burst_period_s: float = Field(DAY_S, gt=0.0)
    sheddable: bool = False
    sheddable_burst: bool = False


class BudgetTotals(Strict):
    mass_g: float
    avg_power_mW: float
    cost_USD: float


class BudgetPanel(Strict):
    face: Literal["+x", "+y", "+z", "-x", "-y", "-z"]
    max_power_W: float = Field(ge=0.0, le=1000.0)


class BudgetBattery(Strict):
    capacity_Wh: float = Field(gt=0.0, le=1.0e6)


class Budget(Strict):
    component: list[BudgetComponent]
    totals: BudgetTotals
    panel: list[BudgetPanel]
    battery: BudgetBattery

    @model_validator(mode="after")
    def _faces_once(self) -> Budget:
        faces = [p.face for p in self.panel]
        if len(set(faces)) != len(faces):
            raise field_error("panel", f"each face at most once, got {faces}")
        return self

    def sums(self) -> dict[str, float]:
        """Mass, average power and cost added up over the components (the Table 1 totals row)."""
        return {
            "mass_g": sum(c.mass_g for c in self.component),
            "avg_power_mW": sum(c.avg_power_mW for c in self.component),
            "cost_USD": sum(c.cost_USD for c in self.component),
        }


def load_budget(path: str | Path | None = None) -> Budget:
    """The shipped Table 1/Table 2 budget (compiled into the bindings), or the TOML file at ``path``."""
    from deorbit.errors import ScenarioError
    from deorbit.scenario import format_errors

    if path is None:
        from deorbit import _native

        where, data = "data/d3/budget.toml", tomllib.loads(_native.d3_budget_toml())
    else:
        from deorbit.scenario import read_toml

        where, data = str(path), read_toml(path)
    try:
        return Budget.model_validate(data)
    except ValidationError as exc:
        raise ScenarioError(format_errors(exc, where)) from None


# ------------------------------------------------------------------------------------------- the scenario


class PowerOrbit(Strict):
    propagation: Literal["circular", "j2"] = Field("circular", description="the paper's Kepler orbit or J2")
    epoch: EpochStr = "2018-03-20T16:15:00Z"
    altitude_km: float = Field(400.0, ge=150.0, le=40_000.0, description="circular orbit")
    inclination_deg: float = Field(51.9, ge=0.0, le=180.0)
    raan_deg: float | None = Field(None, ge=-360.0, le=360.0, description="absent: from the Sun (below)")
    raan_offset_from_worst_deg: float = Field(
        0.0,
        ge=-360.0,
        le=360.0,
        description="added to the RAAN that puts the orbit normal at 90 deg to the Sun",
    )
    arg_latitude_deg: float = Field(0.0, ge=-360.0, le=360.0)


class PowerSun(Strict):
    eclipse: Literal["cylindrical", "conical"] = "conical"
    frozen_at_epoch: bool = Field(False, description="the Sun direction of the epoch throughout")


class PowerAttitude(Strict):
    phase: Literal["drag", "gravity_gradient"] = "drag"
    velocity: Literal["inertial", "earth_fixed"] = Field(
        "inertial", description="the velocity the drag attitude aligns +z with"
    )


class PowerPanels(Strict):
    efficiency: float = Field(1.0, gt=0.0, le=1.0, description="scales every panel's P_max (degradation)")


class PowerBatteryCfg(Strict):
    capacity_Wh: float | None = Field(None, gt=0.0, le=1.0e6, description="absent: the budget's battery")
    initial_soc: float = Field(1.0, ge=0.0, le=1.0)
    charge_efficiency: float = Field(0.95, gt=0.0, le=1.0)
    discharge_efficiency: float = Field(0.95, gt=0.0, le=1.0)
    shed_below_soc: float = Field(0.5, ge=0.0, le=1.0, description="load shedding below this charge")
    resume_above_soc: float = Field(0.6, ge=0.0, le=1.0, description="shedding ends above this charge")

    @model_validator(mode="after")
    def _hysteresis(self) -> PowerBatteryCfg:
        if self.resume_above_soc < self.shed_below_soc:
            raise field_error(
                "resume_above_soc",
                f"must be >= shed_below_soc ({self.shed_below_soc:g}), got {self.resume_above_soc:g}",
            )
        return self


class PowerLoads(Strict):
    extra_W: float = Field(0.0, ge=0.0, le=1000.0, description="a constant load added to Table 1's")
    scale: float = Field(1.0, ge=0.0, le=100.0, description="multiplies every Table 1 load")


class PowerRun(Strict):
    duration_h: float = Field(24.0, gt=0.0, le=240.0)
    step_s: float = Field(1.0, ge=0.1, le=60.0, description="time step of generation and battery")
    csv_step_s: float = Field(30.0, ge=0.1, le=3600.0, description="sampling of the CSV time series")


class PowerScenario(Strict):
    kind: Literal["power"] = "power"
    name: str = "power"
    budget: str | None = Field(None, description="a budget TOML; absent: the shipped Table 1/2 file")
    orbit: PowerOrbit = PowerOrbit()
    sun: PowerSun = PowerSun()
    attitude: PowerAttitude = PowerAttitude()
    panels: PowerPanels = PowerPanels()
    battery: PowerBatteryCfg = PowerBatteryCfg()
    loads: PowerLoads = PowerLoads()
    run: PowerRun = PowerRun()


def load_power(path: str | Path) -> PowerScenario:
    """Reads and validates a power file (problems raise ScenarioError naming the field)."""
    from deorbit.errors import ScenarioError
    from deorbit.scenario import format_errors, read_toml

    data = read_toml(path)
    try:
        scn = PowerScenario.model_validate(data)
    except ValidationError as exc:
        text = format_errors(exc, str(path))
        lines = text.splitlines()
        if len(lines) == 2:  # one problem: one line
            text = f"{path}: {lines[1].strip()}"
        raise ScenarioError(text) from None
    if scn.budget is not None:  # a relative budget file lies beside the scenario, as every other file
        budget = Path(scn.budget)
        if not budget.is_absolute():
            scn = scn.model_copy(update={"budget": str(Path(path).parent / budget)})
        try:
            load_budget(scn.budget)  # (checked before anything is computed or written)
        except ScenarioError as exc:
            raise ScenarioError(f"{path}: invalid budget: {exc}") from None
    return scn


# -------------------------------------------------------------------------------------------- geometry


def kepler_period_s(altitude_km: float) -> float:
    a_m = (R_EARTH_EQ_KM + altitude_km) * M_PER_KM
    return 2.0 * math.pi * math.sqrt(a_m**3 / MU_EARTH_M3_S2)


def worst_case_raan_rad(sun_gcrf, inclination_rad: float) -> float:
    """The RAAN whose orbit normal is at 90 deg to the Sun (beta = 0): sin(RAAN - ra) = -cot(i) tan(dec),
    the root nearer the Sun's right ascension."""
    from deorbit.errors import InputError

    s = [c / math.sqrt(sum(x * x for x in sun_gcrf)) for c in sun_gcrf]
    ra, dec = math.atan2(s[1], s[0]), math.asin(s[2])
    q = -math.tan(dec) / math.tan(inclination_rad) if math.sin(inclination_rad) > 0.0 else math.inf
    if abs(q) > 1.0:
        raise InputError(
            f"invalid orbit.inclination_deg: {math.degrees(inclination_rad):g} deg cannot put the orbit normal "
            f"at 90 deg to the Sun (declination {math.degrees(dec):.2f} deg); give orbit.raan_deg"
        )
    return ra + math.asin(q)


def beta_deg(r_gcrf, v_gcrf, sun_gcrf) -> float:
    """Angle of the Sun above the orbit plane."""
    import numpy as np

    h = np.cross(r_gcrf, v_gcrf)
    return float(np.degrees(np.arcsin(np.dot(h, sun_gcrf) / (np.linalg.norm(h) * np.linalg.norm(sun_gcrf)))))


def _orbit_states(scn: PowerScenario, sun0, duration_s: float):
    """Times, GCRF positions and velocities, RAAN and period of the scenario's orbit."""
    import numpy as np

    from deorbit import _native

    o = scn.orbit
    inc = math.radians(o.inclination_deg)
    if o.raan_deg is not None:
        raan = math.radians(o.raan_deg)
    else:
        raan = worst_case_raan_rad(sun0, inc) + math.radians(o.raan_offset_from_worst_deg)
    a_m = (R_EARTH_EQ_KM + o.altitude_km) * M_PER_KM
    u0 = math.radians(o.arg_latitude_deg)
    step = scn.run.step_s
    if o.propagation == "circular":
        n = math.sqrt(MU_EARTH_M3_S2 / a_m**3)
        t = np.arange(0.0, duration_s + 0.5 * step, step)
        u = u0 + n * t
        cw, sw, ci, si = math.cos(raan), math.sin(raan), math.cos(inc), math.sin(inc)
        p_hat = np.array([cw, sw, 0.0])
        q_hat = np.array([-sw * ci, cw * ci, si])
        r = a_m * (np.outer(np.cos(u), p_hat) + np.outer(np.sin(u), q_hat))
        v = a_m * n * (np.outer(-np.sin(u), p_hat) + np.outer(np.cos(u), q_hat))
        return t, r, v, raan, 2.0 * math.pi / n
    r0, v0 = _native.elements_to_state(a_m, 0.0, inc, raan, 0.0, u0)
    res = _native.propagate({"epoch": o.epoch, "r_gcrf_m": r0, "v_gcrf_m_s": v0, "duration_s": duration_s,
                             "gravity": "j2", "atmosphere": "none", "output_step_s": step})
    t, r, v = np.asarray(res["t_s"]), np.asarray(res["r_gcrf_m"]), np.asarray(res["v_gcrf_m_s"])
    return t, r, v, raan, _draconic_period_s(t, r, v, kepler_period_s(o.altitude_km))


def _draconic_period_s(t, r, v, fallback_s: float) -> float:
    """Time from the start to the next return to the start's argument of latitude (the J2 orbit's period),
    by linear interpolation; ``fallback_s`` where the series is too short."""
    import numpy as np

    h0 = np.cross(r[0], v[0])
    h0 /= np.linalg.norm(h0)
    e1 = r[0] / np.linalg.norm(r[0])
    e2 = np.cross(h0, e1)
    u = np.unwrap(np.arctan2(r @ e2, r @ e1))
    k = np.nonzero(u >= 2.0 * math.pi)[0]
    if len(k) == 0 or k[0] == 0:
        return fallback_s
    i = int(k[0])
    return float(t[i - 1] + (2.0 * math.pi - u[i - 1]) * (t[i] - t[i - 1]) / (u[i] - u[i - 1]))


def _unit(a):
    import numpy as np

    return a / np.linalg.norm(a, axis=1)[:, None]


def face_normals_gcrf(scn: PowerScenario, r, v) -> dict[str, Any]:
    """Outward normal (GCRF unit vectors, one row per sample) of each body face in the phase's attitude."""
    import numpy as np

    zenith = _unit(r)
    vel = v
    if scn.attitude.velocity == "earth_fixed":
        vel = v - np.cross(np.array([0.0, 0.0, EARTH_ROTATION_RAD_S]), r)
    along = _unit(vel - np.sum(vel * zenith, axis=1)[:, None] * zenith)
    normal = np.cross(zenith, along)
    if scn.attitude.phase == "drag":
        x, y, z = normal, zenith, along
    else:  # gravity gradient: the long (minimum-inertia) axis +z to zenith
        x, z = normal, zenith
        y = np.cross(z, x)
    return {"+x": x, "+y": y, "+z": z, "-x": -x, "-y": -y, "-z": -z}


# ------------------------------------------------------------------------------------------------ battery


def load_profile_W(budget: Budget, t_s, scale: float = 1.0, extra_W: float = 0.0):
    """The Table 1 loads over time: (all loads, the part that shedding switches off), W."""
    import numpy as np

    t = np.asarray(t_s, dtype=float)
    total = np.full(t.shape, extra_W)
    shed = np.zeros(t.shape)
    for c in budget.component:
        burst = (t % c.burst_period_s) < c.burst_duty * c.burst_period_s
        base = np.full(t.shape, c.base_mW * W_PER_MW * scale)
        extra = np.where(burst, c.burst_mW * W_PER_MW * scale, 0.0)
        total += base + extra
        if c.sheddable:
            shed += base + extra
        elif c.sheddable_burst:
            shed += extra
    return total, shed


def simulate_battery(
    t_s, generation_W, load_W, sheddable_W, capacity_J: float, cfg: PowerBatteryCfg
) -> dict[str, Any]:
    """State of charge over time: each step charges with the surplus (times the charge efficiency) or
    drains the deficit (over the discharge efficiency); the charge is held within [0, capacity] (surplus
    above full is not stored, a deficit at empty is unmet). The sheddable loads are off from a step whose
    charge is below ``shed_below_soc`` until the charge is back above ``resume_above_soc``."""
    import numpy as np

    n = len(t_s)
    soc = np.empty(n)
    shedding = np.zeros(n, dtype=bool)
    drawn = np.empty(n)
    energy = cfg.initial_soc * capacity_J
    unmet = 0.0
    events = 0
    shed_now = False
    dt = np.diff(np.asarray(t_s, dtype=float), append=t_s[-1])
    for k in range(n):
        s = energy / capacity_J
        soc[k] = s
        if not shed_now and s < cfg.shed_below_soc:
            shed_now = True
            events += 1
        elif shed_now and s > cfg.resume_above_soc:
            shed_now = False
        shedding[k] = shed_now
        drawn[k] = load_W[k] - (sheddable_W[k] if shed_now else 0.0)
        net = generation_W[k] - drawn[k]
        change = net * cfg.charge_efficiency if net > 0.0 else net / cfg.discharge_efficiency
        energy += change * dt[k]
        if energy < 0.0:
            unmet += -energy * cfg.discharge_efficiency
            energy = 0.0
        energy = min(energy, capacity_J)
    return {"soc": soc, "shedding": shedding, "load_W": drawn, "unmet_J": unmet, "shed_events": events}


# ------------------------------------------------------------------------------------------------ analysis


def _over_orbit(t, y, period_s: float) -> float:
    """Mean of ``y`` over [0, period_s] (trapezoids, the end point interpolated)."""
    import numpy as np

    end = float(np.interp(period_s, t, y))
    keep = t < period_s
    ts = np.append(t[keep], period_s)
    ys = np.append(y[keep], end)
    return float(np.trapezoid(ys, ts) / period_s)


def _longest_run_s(t, mask) -> float:
    import numpy as np

    best, start = 0.0, None
    for k, m in enumerate(np.append(mask, False)):
        if m and start is None:
            start = k
        elif not m and start is not None:
            best = max(best, float(t[min(k, len(t) - 1)] - t[start]))
            start = None
    return best


def analyse(scn: PowerScenario) -> dict[str, Any]:
    """Generation per face, eclipse, orbit averages of the first orbit, and the battery over the run."""
    import numpy as np

    from deorbit import _native

    budget = load_budget(scn.budget)
    sun0 = _native.sun_position_gcrf_m(scn.orbit.epoch, np.zeros(1))[0]
    period_guess = kepler_period_s(scn.orbit.altitude_km)
    duration = max(scn.run.duration_h * HOUR_S, 1.05 * period_guess)
    t, r, v, raan, period = _orbit_states(scn, sun0, duration)
    if scn.sun.frozen_at_epoch:
        sun = np.tile(sun0, (len(t), 1))
    else:
        sun = _native.sun_position_gcrf_m(scn.orbit.epoch, t)
    nu = _native.illuminated_fraction(r, sun, scn.sun.eclipse)
    s_hat = _unit(sun - r)
    normals = face_normals_gcrf(scn, r, v)
    max_power = {p.face: p.max_power_W for p in budget.panel}
    per_face = {}
    for face in FACES:
        cos_theta = np.clip(np.sum(normals[face] * s_hat, axis=1), 0.0, None)
        per_face[face] = scn.panels.efficiency * max_power.get(face, 0.0) * cos_theta * nu
    total = sum(per_face.values())
    load, sheddable = load_profile_W(budget, t, scn.loads.scale, scn.loads.extra_W)
    capacity_Wh = (
        scn.battery.capacity_Wh if scn.battery.capacity_Wh is not None else budget.battery.capacity_Wh
    )
    batt = simulate_battery(t, total, load, sheddable, capacity_Wh * J_PER_WH, scn.battery)
    avg = _over_orbit(t, total, period)
    span = float(t[-1] - t[0])
    load_avg = float(np.trapezoid(batt["load_W"], t) / span)
    sums = budget.sums()
    summary: dict[str, Any] = {
        "name": scn.name,
        "propagation": scn.orbit.propagation,
        "eclipse_model": scn.sun.eclipse,
        "attitude": scn.attitude.phase,
        "altitude_km": scn.orbit.altitude_km,
        "inclination_deg": scn.orbit.inclination_deg,
        "raan_deg": math.degrees(raan) % 360.0,
        "beta_deg": beta_deg(r[0], v[0], sun[0]),
        "period_s": period,
        "orbit_average_power_W": avg,
        "energy_per_orbit_J": avg * period,
        "eclipse_fraction": 1.0 - _over_orbit(t, nu, period),
        "umbra_fraction": _over_orbit(t, (nu <= 0.0).astype(float), period),
        "per_panel": {
            face: {
                "orbit_average_power_W": _over_orbit(t, per_face[face], period),
                "energy_per_orbit_J": _over_orbit(t, per_face[face], period) * period,
                "max_power_W": max_power.get(face, 0.0),
            }
            for face in FACES
        },
        "duration_h": span / HOUR_S,
        "run_average_power_W": float(np.trapezoid(total, t) / span),
        "table1_average_load_W": sums["avg_power_mW"] * W_PER_MW,
        "average_load_W": load_avg,
        "margin_W": avg - sums["avg_power_mW"] * W_PER_MW,
        "longest_generation_gap_s": _longest_run_s(t, total < GAP_THRESHOLD_W),
        "battery_capacity_Wh": capacity_Wh,
        "initial_soc": scn.battery.initial_soc,
        "min_soc": float(batt["soc"].min()),
        "final_soc": float(batt["soc"][-1]),
        "shed_events": batt["shed_events"],
        "shedding_fraction": float(batt["shedding"].mean()),
        "unmet_energy_J": batt["unmet_J"],
        "budget_totals": sums,
    }
    series = {
        "t_s": t,
        **{f"P_{face}_W": per_face[face] for face in FACES},
        "P_total_W": total,
        "load_W": batt["load_W"],
        "illuminated_fraction": nu,
        "soc": batt["soc"],
        "shedding": batt["shedding"].astype(float),
    }
    return {"summary": summary, "series": series}
