"""P2 scenarios (`kind = "p2"`): drag-modulated re-entry targeting with the D3 drag device.

Defaults are the core's (Omar & Bevilacqua 2019's nominal case, with our stated choices where the paper
gives none, docs/); every one can be changed in the file. Ranges come from the core's limits
(`deorbit.schema`), converted to the units in the field names (degrees, km, days, hours).
"""

from __future__ import annotations

import datetime as _dt
import math
from functools import cache
from typing import Any, Literal, Self

from pydantic import Field, field_validator, model_validator

from deorbit.scenario.base import EpochStr, SpaceWeatherFields, Strict, field_error
from deorbit.schema import Tags, bounds, round_bound
from deorbit.sims.units import DAY_S, HOUR_S

DEG_PER_RAD = 180.0 / math.pi
KM_PER_M = 1e-3
MIN_PER_S = 1.0 / 60.0
MAX_EPOCH_OFFSET_DAYS = 36525.0
TARGET_REACH_MARGIN_DEG = 0.0
"""A target must lie strictly inside the band of latitudes the ground track reaches (|lat| < i)."""


@cache
def p2_defaults() -> dict[str, Any]:
    """The core's defaults of every P2 configuration section (SI units)."""
    from deorbit import _native

    return _native.p2_defaults()


def p2_default(path: str, scale: float = 1.0) -> Any:
    """A P2 default by dotted path (``"guidance.step_s"``), numbers converted by `scale`."""
    value: Any = p2_defaults()
    for part in path.split("."):
        value = value[part]
    if isinstance(value, float):
        return round_bound(value * scale)
    if isinstance(value, (list, tuple)) and all(isinstance(v, float) for v in value):
        return [round_bound(v * scale) for v in value]
    return value


def epoch_datetime(epoch: str) -> _dt.datetime:
    """An ISO UTC epoch (already checked by the core) as an aware datetime."""
    text = epoch.strip().replace("z", "Z")
    if text.endswith("Z"):
        text = text[:-1] + "+00:00"
    t = _dt.datetime.fromisoformat(text)
    return t.replace(tzinfo=_dt.UTC) if t.tzinfo is None else t.astimezone(_dt.UTC)


def utc_after(epoch: str, seconds: float | None) -> str | None:
    """The ISO UTC time ``seconds`` after ``epoch`` (millisecond precision; leap seconds not counted)."""
    if seconds is None or not math.isfinite(seconds):
        return None
    t = epoch_datetime(epoch) + _dt.timedelta(seconds=float(seconds))
    return t.strftime("%Y-%m-%dT%H:%M:%S.") + f"{t.microsecond // 1000:03d}Z"


Interpolation = Tags("interpolation")
SpaceWeatherKind = Tags("space_weather")
Gravity = Tags("gravity")
Atmosphere = Tags("atmosphere", exclude=("none",))  # no drag: nothing to target with
LongitudeRate = Tags("guidance.longitude_rate")


class P2Orbit(Strict):
    epoch: EpochStr = "2018-01-01T00:00:00Z"
    epoch_offset_days: float = Field(
        0.0,
        ge=0.0,
        le=MAX_EPOCH_OFFSET_DAYS,
        description="the run starts this many days after `epoch` (a campaign disperses it)",
    )
    inclination_deg: float = Field(
        p2_default("orbit.inclination_rad", DEG_PER_RAD), **bounds("p2.orbit.inclination_rad", DEG_PER_RAD)
    )
    raan_deg: float = Field(p2_default("orbit.raan_rad", DEG_PER_RAD), ge=-360.0, le=360.0)
    arg_latitude_deg: float = Field(p2_default("orbit.arg_latitude_rad", DEG_PER_RAD), ge=-360.0, le=360.0)
    altitude_km: float | None = Field(
        None,
        **bounds("p2.orbit.altitude_m", KM_PER_M),
        description="circular start altitude above the equatorial radius; absent: computed from lifetime_days",
    )
    lifetime_days: float = Field(
        p2_default("orbit.lifetime_s", 1.0 / DAY_S), **bounds("p2.orbit.lifetime_s", 1.0 / DAY_S)
    )

    def start_epoch(self) -> str:
        """The ISO UTC start: `epoch` plus `epoch_offset_days`."""
        if self.epoch_offset_days == 0.0:
            return self.epoch
        return utc_after(self.epoch, self.epoch_offset_days * DAY_S)  # type: ignore[return-value]


class P2Target(Strict):
    lat_deg: float = Field(
        p2_default("target.lat_rad", DEG_PER_RAD), ge=-90.0, le=90.0, description="geodetic"
    )
    lon_deg: float = Field(p2_default("target.lon_rad", DEG_PER_RAD), ge=-360.0, le=360.0)


class P2Device(Strict):
    """The spacecraft with the D3 drag device (C_b = cd (bus_area + boom share of device_area) / mass)."""

    mass_kg: float = Field(p2_default("device.mass_kg"), **bounds("drag_device.mass_kg"))
    cd: float = Field(p2_default("device.cd"), **bounds("drag_device.cd"))
    bus_area_m2: float = Field(p2_default("device.bus_area_m2"), **bounds("drag_device.bus_area_m2"))
    device_area_m2: float = Field(p2_default("device.device_area_m2"), **bounds("drag_device.device_area_m2"))
    boom_length_max_m: float = Field(
        p2_default("device.boom_length_max_m"), **bounds("drag_device.boom_length_max_m")
    )
    quantum_m: float = Field(p2_default("device.quantum_m"), **bounds("drag_device.quantum_m"))
    boom_speed_m_s: float = Field(p2_default("device.boom_speed_m_s"), **bounds("drag_device.boom_speed_m_s"))
    deadband_m: float = Field(p2_default("device.deadband_m"), **bounds("drag_device.deadband_m"))


class P2Guidance(Strict):
    method: Tags("guidance.method") = p2_default("guidance.method")
    longitude_rate: LongitudeRate = p2_default("guidance.longitude_rate")
    inner_iterations: int = Field(
        p2_default("guidance.inner_iterations"), **bounds("guidance.inner_iterations")
    )
    step_hours: float = Field(
        p2_default("guidance.step_s", 1.0 / HOUR_S), **bounds("guidance.step_s", 1.0 / HOUR_S)
    )
    stop_error_km: float = Field(
        p2_default("guidance.stop_error_m", KM_PER_M), **bounds("guidance.stop_error_m", KM_PER_M)
    )
    min_lifetime_days: float = Field(
        p2_default("guidance.min_lifetime_s", 1.0 / DAY_S), **bounds("guidance.min_lifetime_s", 1.0 / DAY_S)
    )
    terminal_altitude_km: float = Field(
        p2_default("guidance.terminal_altitude_m", KM_PER_M),
        **bounds("guidance.terminal_altitude_m", KM_PER_M),
    )
    terminal_cb_m2_kg: float | None = Field(
        p2_default("guidance.terminal_cb_m2_kg"),
        **bounds("guidance.terminal_cb_m2_kg"),
        description="C_b below the terminal altitude; absent: the device's middle",
    )
    deorbit_altitude_km: float = Field(
        p2_default("guidance.deorbit_altitude_m", KM_PER_M), **bounds("guidance.deorbit_altitude_m", KM_PER_M)
    )
    tracking_margin: float = Field(
        p2_default("guidance.tracking_margin"), **bounds("guidance.tracking_margin")
    )
    tracking_density_margin: float = Field(
        p2_default("guidance.tracking_density_margin"),
        **bounds("guidance.tracking_density_margin"),
        description="relative density error the tracker must absorb at either end of the C_b range: "
        "planned C_b also within [C_b,min (1 + δ), C_b,max (1 − δ)]; 0: none",
    )
    max_lifetime_change_days: float = Field(
        p2_default("guidance.max_lifetime_change_s", 1.0 / DAY_S),
        allow_inf_nan=True,
        description="cap on the change of the predicted lifetime per solve; inf: no cap",
    )
    drag_work_enforcement: bool = p2_default("guidance.drag_work_enforcement")
    knowledge: Tags("knowledge") = p2_default("guidance.knowledge")
    rtol: float = Field(p2_default("guidance.rtol"), **bounds("propagation.rtol"))
    atol_m: float = Field(p2_default("guidance.atol_m"), **bounds("propagation.atol_m"))
    drag_work_rtol: float = Field(p2_default("guidance.drag_work_rtol"), **bounds("guidance.drag_work_rtol"))
    max_solves: int = Field(p2_default("guidance.max_solves"), **bounds("guidance.max_solves"))
    record_step_s: float = Field(p2_default("guidance.record_step_s"), **bounds("guidance.record_step_s"))
    max_horizon_days: float = Field(
        p2_default("guidance.max_horizon_s", 1.0 / DAY_S), **bounds("guidance.max_horizon_s", 1.0 / DAY_S)
    )
    min_band_hours: float = Field(
        p2_default("guidance.min_band_s", 1.0 / HOUR_S), **bounds("guidance.min_band_s", 1.0 / HOUR_S)
    )
    spread: int = Field(p2_default("guidance.spread"), **bounds("guidance.spread"))

    @field_validator("max_lifetime_change_days")
    @classmethod
    def _cap(cls, v: float) -> float:
        lo, hi = (b / DAY_S for b in _limit("guidance.max_lifetime_change_s"))
        if math.isnan(v) or v <= lo or (math.isfinite(v) and v > hi):
            raise ValueError(f"must be > {lo:g} and <= {hi:g} days, or inf (no cap)")
        return v

    @model_validator(mode="after")
    def _recorded_samples(self) -> Self:
        n = self.max_horizon_days * DAY_S / self.record_step_s
        most = _limit("count.guidance_recorded_samples")[1]
        if n > most:
            raise field_error(
                "record_step_s",
                f"{self.record_step_s:g} s over max_horizon_days = {self.max_horizon_days:g} records "
                f"{n:.3g} samples a prediction; at most {most:,.0f} (raise record_step_s to at least "
                f"{self.max_horizon_days * DAY_S / most:.3g} s or shorten max_horizon_days)",
            )
        return self

    def max_lifetime_change_s(self) -> float | None:
        d = self.max_lifetime_change_days
        return None if math.isinf(d) else d * DAY_S


def _limit(key: str) -> tuple[float, float]:
    from deorbit.schema import limits

    lo, hi, _lo_open, _hi_open, _unit = limits()[key]
    return lo, hi


class P2Truth(SpaceWeatherFields):
    """The true environment and the truth density's error against the model."""

    space_weather: SpaceWeatherKind = p2_default("truth.environment.space_weather.kind")
    interpolation: Interpolation = p2_default("truth.environment.space_weather.interpolation")
    gravity: Gravity = p2_default("truth.environment.gravity")
    atmosphere: Atmosphere = p2_default("truth.environment.atmosphere")
    use_eop: bool = p2_default("truth.environment.use_eop")
    density_error: Tags("density_error") = p2_default("truth.density_error.kind")
    amplitudes: list[float] = Field(
        default_factory=lambda: p2_default("truth.density_error.amplitudes"),
        max_length=16,
        description="fractional amplitudes A_k of rho_true = rho_model (1 + sum A_k sin(2 pi t / P_k + phi_k))",
    )
    periods_days: list[float] = Field(
        default_factory=lambda: p2_default("truth.density_error.periods_s", 1.0 / DAY_S), max_length=16
    )
    phases_deg: list[float] | None = Field(None, max_length=16, description="absent: the core's phases")

    @field_validator("amplitudes")
    @classmethod
    def _amplitudes(cls, v: list[float]) -> list[float]:
        lo, hi = _limit("truth.density_error.amplitudes")
        for a in v:
            if not lo <= a <= hi:
                raise ValueError(f"each amplitude must be >= {lo:g} and <= {hi:g}, got {a:g}")
        if sum(v) >= 1.0:
            raise ValueError(f"must sum to less than 1 (the density must stay positive), got {sum(v):g}")
        return v

    @field_validator("periods_days")
    @classmethod
    def _periods(cls, v: list[float]) -> list[float]:
        lo, hi = (b / DAY_S for b in _limit("truth.density_error.periods_s"))
        for p in v:
            if not lo < p <= hi:
                raise ValueError(f"each period must be > {lo:g} and <= {hi:g} days, got {p:g}")
        return v

    @model_validator(mode="after")
    def _lengths(self) -> P2Truth:
        if len(self.periods_days) != len(self.amplitudes):
            raise field_error(
                "periods_days",
                f"needs one period per amplitude ({len(self.amplitudes)}), got {len(self.periods_days)}",
            )
        if self.phases_deg is not None and len(self.phases_deg) != len(self.periods_days):
            raise field_error(
                "phases_deg",
                f"needs one phase per period ({len(self.periods_days)}), got {len(self.phases_deg)}",
            )
        return self


class P2Tracking(Strict):
    q_diag: list[float] = Field(
        default_factory=lambda: list(p2_default("tracking.q_diag")),
        min_length=4,
        max_length=4,
        description="LQR state weights [x, y, xdot, ydot]",
    )
    r: float = Field(p2_default("tracking.r"), gt=0.0, le=1e30, description="LQR control weight")
    recompute_minutes: float = Field(
        p2_default("tracking.recompute_interval_s", MIN_PER_S), gt=0.0, le=30.0 * 24.0 * 60.0
    )

    @field_validator("q_diag")
    @classmethod
    def _q(cls, v: list[float]) -> list[float]:
        if any(q < 0.0 for q in v) or not any(q > 0.0 for q in v):
            raise ValueError("weights must be >= 0 and not all zero")
        return v


class P2Navigation(Strict):
    gps_sigma_pos_m: float = Field(p2_default("navigation.gps_sigma_pos_m"), ge=0.0, le=1e5)
    gps_sigma_vel_m_s: float = Field(p2_default("navigation.gps_sigma_vel_m_s"), ge=0.0, le=1e3)
    accel_noise_fraction: float = Field(
        p2_default("navigation.accel_noise_fraction"),
        ge=0.0,
        le=100.0,
        description="the filter's acceleration noise as a fraction of rho v^2 C_b",
    )
    covariance_inflation: float = Field(
        p2_default("navigation.lambda"), ge=1.0, le=10.0, description="lambda: P <- lambda P at each update"
    )
    density_state: bool = p2_default("navigation.density_state")
    density_sigma0: float = Field(p2_default("navigation.density_sigma0"), ge=0.0, le=10.0)
    density_random_walk_per_sqrt_s: float = Field(
        p2_default("navigation.density_random_walk_per_sqrt_s"), ge=0.0, le=1.0
    )


class P2Refresh(Strict):
    enabled: bool = p2_default("refresh.enabled")
    threshold_km: float = Field(
        p2_default("refresh.threshold_m", KM_PER_M), **bounds("p2.refresh.threshold_m", KM_PER_M)
    )
    check_hours: float = Field(
        p2_default("refresh.check_interval_s", 1.0 / HOUR_S),
        **bounds("p2.refresh.check_interval_s", 1.0 / HOUR_S),
    )
    saturation_hours: float = Field(
        p2_default("refresh.saturation_s", 1.0 / HOUR_S),
        **bounds("p2.refresh.check_interval_s", 1.0 / HOUR_S),
    )
    min_lifetime_days: float = Field(
        p2_default("refresh.min_lifetime_s", 1.0 / DAY_S), **bounds("guidance.min_lifetime_s", 1.0 / DAY_S)
    )


class P2Simulation(Strict):
    control_step_s: float = Field(
        p2_default("simulation.control_step_s"), **bounds("p2.simulation.control_step_s")
    )
    final_altitude_km: float = Field(
        p2_default("simulation.final_altitude_m", KM_PER_M),
        **bounds("p2.simulation.final_altitude_m", KM_PER_M),
    )
    seed: int = Field(p2_default("simulation.seed"), ge=0, le=2**63 - 1, description="GPS noise")
    rtol: float = Field(p2_default("simulation.rtol"), **bounds("propagation.rtol"))
    atol_m: float = Field(p2_default("simulation.atol_m"), **bounds("propagation.atol_m"))


class P2Output(Strict):
    format: Literal["parquet", "csv"] = "parquet"
    plots: bool = True


class P2Sections(Strict):
    """The sections a P2 simulation reads, with their cross-section checks: a ``p2`` scenario is these and
    its output; a ``mission`` scenario carries them for its targeting."""

    orbit: P2Orbit = P2Orbit()
    target: P2Target = P2Target()
    device: P2Device = P2Device()
    guidance: P2Guidance = P2Guidance()
    truth: P2Truth = P2Truth()
    tracking: P2Tracking = P2Tracking()
    navigation: P2Navigation = P2Navigation()
    refresh: P2Refresh = P2Refresh()
    simulation: P2Simulation = P2Simulation()

    @property
    def epoch(self) -> str:
        """The run's start (ISO UTC)."""
        return self.orbit.start_epoch()

    def p2_sections(self) -> dict[str, Any]:
        """The P2 sections by name (to build a p2 scenario from another that carries them)."""
        return {name: getattr(self, name) for name in P2Sections.model_fields}

    @model_validator(mode="after")
    def _physical(self) -> Self:
        inc = self.orbit.inclination_deg
        reach = min(inc, 180.0 - inc) - TARGET_REACH_MARGIN_DEG
        if not abs(self.target.lat_deg) < reach:
            raise field_error(
                "target.lat_deg",
                f"{self.target.lat_deg:g} deg is outside the latitudes the ground track reaches "
                f"(|lat| < {reach:g} deg for orbit.inclination_deg {inc:g})",
            )
        g, sim = self.guidance, self.simulation
        if sim.final_altitude_km > g.deorbit_altitude_km:
            raise field_error(
                "simulation.final_altitude_km",
                f"{sim.final_altitude_km:g} km is above guidance.deorbit_altitude_km {g.deorbit_altitude_km:g} km",
            )
        if g.deorbit_altitude_km > g.terminal_altitude_km:
            raise field_error(
                "guidance.deorbit_altitude_km",
                f"{g.deorbit_altitude_km:g} km is above guidance.terminal_altitude_km "
                f"{g.terminal_altitude_km:g} km",
            )
        h = self.orbit.altitude_km
        if h is not None and g.terminal_altitude_km >= h:
            raise field_error(
                "guidance.terminal_altitude_km",
                f"{g.terminal_altitude_km:g} km is not below orbit.altitude_km {h:g} km",
            )
        return self


class P2Scenario(P2Sections):
    kind: Literal["p2"] = "p2"
    name: str = "p2"
    description: str = ""
    output: P2Output = P2Output()


__all__ = ["P2Scenario", "P2Sections", "epoch_datetime", "p2_default", "p2_defaults", "utc_after"]
