"""Pydantic building blocks shared by every scenario kind. Units are in the field names."""

from __future__ import annotations

import math
from typing import Literal

from pydantic import BaseModel, ConfigDict, Field, field_validator, model_validator

from deorbit.schema import Tags, bounds

R_EARTH_EQ_KM = 6378.137
MU_EARTH_M3_S2 = 3.986004418e14


class Strict(BaseModel):
    """Unknown (e.g. mistyped) fields are errors."""

    model_config = ConfigDict(extra="forbid", validate_default=True)


class OrbitSpec(Strict):
    """Initial orbit: Keplerian elements (GCRF, osculating) or a Cartesian GCRF state."""

    altitude_km: float | None = Field(
        None, ge=80.0, le=100000.0, description="semi-major axis minus the equatorial radius"
    )
    semi_major_axis_km: float | None = Field(None, ge=6458.0, le=500000.0)
    eccentricity: float = Field(0.0, ge=0.0, lt=0.95)
    inclination_deg: float = Field(0.0, ge=0.0, le=180.0)
    raan_deg: float = Field(0.0, ge=-360.0, le=360.0)
    argp_deg: float = Field(0.0, ge=-360.0, le=360.0)
    mean_anomaly_deg: float | None = Field(None, ge=-360.0, le=360.0)
    true_anomaly_deg: float | None = Field(None, ge=-360.0, le=360.0)
    r_gcrf_m: list[float] | None = Field(None, min_length=3, max_length=3)
    v_gcrf_m_s: list[float] | None = Field(None, min_length=3, max_length=3)

    @model_validator(mode="after")
    def _one_way(self) -> OrbitSpec:
        cart = self.r_gcrf_m is not None or self.v_gcrf_m_s is not None
        if cart:
            if self.r_gcrf_m is None or self.v_gcrf_m_s is None:
                raise ValueError("give both r_gcrf_m and v_gcrf_m_s, or Keplerian elements")
            if self.altitude_km is not None or self.semi_major_axis_km is not None:
                raise ValueError("give either r_gcrf_m/v_gcrf_m_s or elements, not both")
            return self
        if (self.altitude_km is None) == (self.semi_major_axis_km is None):
            raise ValueError("give exactly one of altitude_km or semi_major_axis_km (or a Cartesian state)")
        if self.mean_anomaly_deg is not None and self.true_anomaly_deg is not None:
            raise ValueError("give mean_anomaly_deg or true_anomaly_deg, not both")
        a_km = self.a_km()
        if a_km * (1.0 - self.eccentricity) < R_EARTH_EQ_KM + 80.0:
            raise ValueError(
                f"perigee altitude {a_km * (1 - self.eccentricity) - R_EARTH_EQ_KM:.1f} km is below 80 km; "
                "raise altitude_km or lower eccentricity"
            )
        return self

    def a_km(self) -> float:
        return (
            self.semi_major_axis_km
            if self.semi_major_axis_km is not None
            else R_EARTH_EQ_KM + self.altitude_km
        )

    def state(self) -> tuple[list[float], list[float]]:
        """Initial GCRF state (m, m/s)."""
        from deorbit import _native

        if self.r_gcrf_m is not None:
            return list(self.r_gcrf_m), list(self.v_gcrf_m_s)
        e = self.eccentricity
        if self.true_anomaly_deg is not None:
            ta = math.radians(self.true_anomaly_deg)
        else:
            ta = _native.true_from_mean_anomaly(e, math.radians(self.mean_anomaly_deg or 0.0))
        r, v = _native.elements_to_state(
            self.a_km() * 1000.0,
            e,
            math.radians(self.inclination_deg),
            math.radians(self.raan_deg),
            math.radians(self.argp_deg),
            ta,
        )
        return list(r), list(v)


class SpaceWeatherFields(Strict):
    """The indices NRLMSISE-00 reads: constant, or a CSSI table (shipped or given), read as published
    (step) or continuously (cubic), optionally with the 3-hourly Ap history."""

    space_weather: Tags("space_weather") = "table"
    f107: float = Field(150.0, **bounds("environment.f107"))
    f107a: float = Field(150.0, **bounds("environment.f107a"))
    ap: float = Field(4.0, **bounds("environment.ap"))
    space_weather_file: str | None = Field(None, description="a CSSI-format table; default: the shipped one")
    interpolation: Tags("interpolation") = "step"
    ap_history: bool = False

    def space_weather_config(self, base_dir: str | None = None) -> dict:
        """The core's space-weather configuration (`kind` constant or table)."""
        kw = self.indices_kwargs(base_dir)
        if self.space_weather == "constant":
            return {"kind": "constant", **kw}
        return {
            "kind": "table",
            "text": kw.get("space_weather_text"),
            "interpolation": kw["interpolation"],
            "ap_history": kw["ap_history"],
        }

    def indices_kwargs(self, base_dir: str | None = None) -> dict:
        if self.space_weather == "constant":
            return {"f107": self.f107, "f107a": self.f107a, "ap": self.ap}
        kw: dict = {"interpolation": self.interpolation, "ap_history": self.ap_history}
        if self.space_weather_file:
            from pathlib import Path

            p = Path(self.space_weather_file)
            if base_dir and not p.is_absolute():
                p = Path(base_dir) / p
            try:
                kw["space_weather_text"] = p.read_text()
            except OSError as exc:
                from deorbit.errors import ScenarioError

                raise ScenarioError(
                    f"invalid environment.space_weather_file: cannot read {p}: {exc}"
                ) from exc
        return kw


class EnvironmentSpec(SpaceWeatherFields):
    gravity: Tags("gravity") = "j2"
    atmosphere: Tags("atmosphere") = "nrlmsise00"
    use_eop: bool = True


class OutputSpec(Strict):
    format: Literal["parquet", "csv"] = "parquet"
    sample_interval_s: float = Field(60.0, gt=0.0, le=86400.0)
    plots: bool = True


class EpochMixin(Strict):
    epoch: str = "2018-01-01T00:00:00Z"

    @field_validator("epoch")
    @classmethod
    def _epoch_ok(cls, v: str) -> str:
        from deorbit.timeutil import parse_epoch

        parse_epoch(v)
        return v
