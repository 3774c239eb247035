"""Lifetime scenarios (`kind = "lifetime"`): the fields of `deorbit lifetime`, in a TOML file.

Either ``tle`` (a TLE/3LE/OMM history, relative paths beside the scenario file) with an optional ``at``, or
``epoch`` with an ``[orbit]`` (as the orbit kind's) and the spacecraft's ``mass_kg``, ``area_m2``, ``cd``.
``ballistic_coefficient_m2_kg`` (C_d A / m) may replace the three; a campaign's runs give it, the state
(``orbit.r_gcrf_m`` / ``v_gcrf_m_s``), ``density_scale`` and ``space_weather_member`` directly.
"""

from __future__ import annotations

from typing import Literal

from pydantic import Field, field_validator, model_validator

from deorbit.scenario.base import OrbitSpec, Strict, field_error

METHODS = ("auto", "averaged", "numerical")
MAX_RUNS = 100_000
MAX_YEARS = 200.0
"""The longest horizon: the core's limit of a decay (lifetime.max_duration_s, 200 years)."""
MIN_YEARS = 1.0 / 365.25
"""The shortest horizon (one day): the propagators need a day of space weather after the epoch."""
MIN_CB_M2_KG = 1e-7
"""The smallest C_d A / m taken (a tonne behind 0.05 mm²): below it drag is nil over any horizon, and the fit's
prior (a 50 % 1σ of it) would vanish."""
FIRST_YEAR, LAST_YEAR = 1957, 2200
"""The years an epoch may lie in: from the first satellite to well past the shipped space-weather tables."""


def utc_text(value: str | None) -> str | None:
    """A UTC epoch field checked where it is read (ISO 8601, year FIRST_YEAR-LAST_YEAR); the text is kept."""
    if value is None:
        return None
    from deorbit.lifetime.tle import utc

    try:
        t = utc(value)
    except Exception:  # noqa: BLE001 (InputError, or an offset pushing the date out of range)
        raise ValueError(f"must be an ISO 8601 UTC time such as 2024-01-01T12:00:00Z, got {value!r}") from None
    if not FIRST_YEAR <= t.year <= LAST_YEAR:
        raise ValueError(f"must be in the years {FIRST_YEAR} to {LAST_YEAR}, got {value!r}")
    return value


class LifetimeOutput(Strict):
    format: Literal["parquet", "csv"] = "parquet"
    plots: bool = True


class LifetimeScenario(Strict):
    kind: Literal["lifetime"] = "lifetime"
    name: str = "lifetime"
    description: str = ""
    tle: str | None = Field(None, description="TLE/3LE or CCSDS OMM (KVN, XML) file of one object")
    at: str | None = Field(None, description="prediction epoch (UTC); default: the last element set's epoch")
    epoch: str | None = Field(None, description="epoch (UTC) of `orbit`, in place of `tle`")
    orbit: OrbitSpec | None = None
    mass_kg: float | None = Field(None, gt=0.0, le=10000.0)
    area_m2: float | None = Field(None, gt=0.0, le=1000.0)
    cd: float | None = Field(None, gt=0.0, le=10.0)
    ballistic_coefficient_m2_kg: float | None = Field(None, ge=MIN_CB_M2_KG, le=1.0)
    ballistic_coefficient_sigma_m2_kg: float | None = Field(None, ge=0.0, le=1.0)
    space_weather: str = "as-of"
    f107: float | None = Field(None, ge=0.0, le=1000.0)
    f107a: float | None = Field(None, ge=0.0, le=1000.0)
    ap: float | None = Field(None, ge=0.0, le=400.0)
    space_weather_member: int | None = Field(None, ge=0)
    density_scale: float = Field(1.0, gt=0.0, le=10.0)
    method: Literal["auto", "averaged", "numerical"] = "auto"
    runs: int = Field(100, ge=1, le=MAX_RUNS)
    seed: int = Field(0, ge=0, le=(1 << 63) - 1)
    max_years: float = Field(100.0, ge=MIN_YEARS, le=MAX_YEARS)
    reentry_altitude_km: float = Field(120.0, ge=60.0, le=200.0)
    fit_span_days: float | None = Field(None, ge=0.5, le=3650.0)  # (the fit's shortest window, a quarter of 2 days)
    output: LifetimeOutput = LifetimeOutput()

    @field_validator("at", "epoch")
    @classmethod
    def _utc(cls, value: str | None) -> str | None:
        return utc_text(value)

    @model_validator(mode="after")
    def _one_source(self) -> LifetimeScenario:
        if self.tle is None and self.orbit is None:
            raise field_error("tle", "give either tle (a tracking-data file) or epoch with [orbit]")
        if self.tle is not None and self.orbit is not None:
            raise field_error("orbit", "give either tle (a tracking-data file) or epoch with [orbit], not both")
        if self.orbit is not None and self.epoch is None:
            raise field_error("epoch", "an [orbit] needs its epoch (UTC)")
        if self.tle is not None and self.epoch is not None:
            raise field_error("epoch", "epoch goes with [orbit]; with tle, give the prediction epoch as at")
        if self.orbit is not None and self.orbit.r_gcrf_m is None:
            from deorbit.orbit import R_EARTH_EQ_M

            size = "altitude_km" if self.orbit.altitude_km is not None else "semi_major_axis_km"
            perigee_km = self.orbit.a_km() * (1.0 - self.orbit.eccentricity) - R_EARTH_EQ_M / 1000.0
            if perigee_km <= self.reentry_altitude_km:
                raise field_error(
                    f"orbit.{size}",
                    f"perigee altitude {perigee_km:.1f} km is not above the re-entry altitude "
                    f"{self.reentry_altitude_km:g} km: nothing to predict",
                )
        body = [n for n in ("mass_kg", "area_m2", "cd") if getattr(self, n) is not None]
        if body and len(body) < 3:
            missing = [n for n in ("mass_kg", "area_m2", "cd") if getattr(self, n) is None]
            raise field_error(missing[0], "give mass_kg, area_m2 and cd together (the prior C_d A / m)")
        if len(body) == 3 and self.cd * self.area_m2 / self.mass_kg < MIN_CB_M2_KG:  # type: ignore[operator]
            raise field_error(
                "area_m2",
                f"C_d A / m = cd × area_m2 / mass_kg = {self.cd * self.area_m2 / self.mass_kg:.3g} m²/kg is below "  # type: ignore[operator]
                f"the {MIN_CB_M2_KG:g} m²/kg allowed",
            )
        if self.orbit is not None and not body and self.ballistic_coefficient_m2_kg is None:
            raise field_error("mass_kg", "without tracking data, give mass_kg, area_m2 and cd")
        constant = [n for n in ("f107", "f107a", "ap") if getattr(self, n) is not None]
        if self.space_weather == "constant" and len(constant) < 3:
            raise field_error("f107", "space_weather = 'constant' needs f107, f107a and ap")
        if constant and self.space_weather != "constant":
            raise field_error(constant[0], "only with space_weather = 'constant'")
        if self.space_weather not in ("as-of", "observed", "constant") and not self.space_weather.startswith(
            "file:"
        ):
            raise field_error("space_weather", "allowed: 'as-of', 'observed', 'file:PATH', 'constant'")
        return self

    def prior_m2_kg(self) -> float | None:
        if self.ballistic_coefficient_m2_kg is not None:
            return self.ballistic_coefficient_m2_kg
        if self.mass_kg is not None:
            return self.cd * self.area_m2 / self.mass_kg  # type: ignore[operator]
        return None


__all__ = ["METHODS", "LifetimeOutput", "LifetimeScenario"]
