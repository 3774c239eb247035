"""Orbit-only scenarios (`kind = "orbit"`): a point-mass spacecraft with drag."""

from __future__ import annotations

from typing import Literal

from pydantic import Field, model_validator

from deorbit.scenario.base import (
    EnvironmentSpec,
    EpochMixin,
    OrbitSpec,
    OutputSpec,
    Strict,
    area_to_mass_problem,
    field_error,
    sample_count_problem,
    stop_altitude_problem,
)
from deorbit.schema import Tags, bounds
from deorbit.sims.units import DAY_S


class DragBody(Strict):
    mass_kg: float = Field(..., gt=0.0, le=10000.0)
    cd: float = Field(2.2, **bounds("spacecraft.cd"))
    area_m2: float = Field(..., **bounds("spacecraft.area_m2"))

    @model_validator(mode="after")
    def _physical(self) -> DragBody:
        problem = area_to_mass_problem(self.area_m2, self.mass_kg)
        if problem:
            raise field_error("mass_kg", problem)
        return self


class PropagationSpec(Strict):
    duration_days: float = Field(..., **bounds("propagation.duration_s", 1.0 / DAY_S))
    stop_altitude_km: float | None = Field(100.0, **bounds("simulation.stop_altitude_m", 1e-3))
    method: Tags("method") = "dop853"
    rtol: float = Field(1e-10, **bounds("propagation.rtol"))
    atol_m: float = Field(1e-4, **bounds("propagation.atol_m"))


class OrbitScenario(EpochMixin):
    kind: Literal["orbit"] = "orbit"
    name: str = "orbit"
    description: str = ""
    orbit: OrbitSpec
    spacecraft: DragBody
    environment: EnvironmentSpec = EnvironmentSpec()
    propagation: PropagationSpec
    output: OutputSpec = OutputSpec()

    @model_validator(mode="after")
    def _physical(self) -> OrbitScenario:
        problem = stop_altitude_problem(self.orbit, self.propagation.stop_altitude_km)
        if problem:
            raise field_error("propagation.stop_altitude_km", problem)
        problem = sample_count_problem(
            self.propagation.duration_days * DAY_S, self.output.sample_interval_s, "propagation.duration_days"
        )
        if problem:
            raise field_error("output.sample_interval_s", problem)
        return self
