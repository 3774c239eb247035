"""Compliance scenarios (`kind = "compliance"`): a lifetime scenario (the fields of `deorbit lifetime`) plus
the end of the mission, the disposal option and what to solve for."""

from __future__ import annotations

from typing import Literal

from pydantic import Field, field_validator, model_validator

from deorbit.lifetime.scenario import LifetimeScenario, utc_text
from deorbit.scenario.base import field_error


class ComplianceScenario(LifetimeScenario):
    kind: Literal["compliance"] = "compliance"  # type: ignore[assignment]
    name: str = "compliance"
    end_of_mission: str | None = Field(None, description="end of the mission (UTC); default: the prediction epoch")
    disposal: Literal["none", "drag-device", "thrust"] = "none"
    disposal_epoch: str | None = Field(None, description="start of the disposal (UTC); default: end_of_mission")
    device_area_m2: float | None = Field(
        None, gt=0.0, le=100.0, description="deployed drag-device area; absent: the P2 device's C_b map"
    )
    thruster: str = Field("electrospray", description="engine of the P1 catalogue (thrust disposal)")
    thrust_time_days: float | None = Field(None, ge=0.0, le=3650.0, description="thrust arc (thrust disposal)")
    solve_for: Literal["none", "area", "thrust-time"] = "none"
    oem_days: float = Field(1.0, gt=0.0, le=30.0, description="span of the OEM/CZML trajectory from the start")

    @field_validator("end_of_mission", "disposal_epoch")
    @classmethod
    def _utc(cls, value: str | None) -> str | None:
        return utc_text(value)

    @field_validator("thruster")
    @classmethod
    def _engine(cls, value: str) -> str:
        from deorbit.compliance.disposal import thruster_engines

        if value not in thruster_engines():
            raise ValueError(f"allowed: {', '.join(thruster_engines())}; got {value!r}")
        return value

    @model_validator(mode="after")
    def _disposal_fields(self) -> ComplianceScenario:
        if self.solve_for == "area" and self.disposal != "drag-device":
            raise field_error("solve_for", "solve_for = 'area' goes with disposal = 'drag-device'")
        if self.solve_for == "thrust-time" and self.disposal != "thrust":
            raise field_error("solve_for", "solve_for = 'thrust-time' goes with disposal = 'thrust'")
        if self.solve_for == "area" and self.mass_kg is None:
            raise field_error("mass_kg", "solving for the deployed area needs the object's mass_kg")
        if self.disposal == "thrust" and self.thrust_time_days is None and self.solve_for != "thrust-time":
            raise field_error("thrust_time_days", "a thrust disposal needs thrust_time_days (or solve_for)")
        if self.thrust_time_days is not None and self.disposal != "thrust":
            raise field_error("thrust_time_days", "only with disposal = 'thrust'")
        if self.disposal_epoch is not None and self.disposal == "none":
            raise field_error("disposal_epoch", "only with a disposal (disposal = 'drag-device' or 'thrust')")
        if self.device_area_m2 is not None and self.disposal != "drag-device":
            raise field_error("device_area_m2", "only with disposal = 'drag-device'")
        if self.device_area_m2 is not None and self.mass_kg is None:
            raise field_error("mass_kg", "a deployed area needs the object's mass_kg (C_d A / m)")
        return self

    def lifetime_part(self) -> LifetimeScenario:
        """The lifetime scenario inside (for `predict_lifetime`)."""
        keep = set(LifetimeScenario.model_fields) - {"kind"}
        return LifetimeScenario.model_validate(self.model_dump(include=keep))


__all__ = ["ComplianceScenario"]
