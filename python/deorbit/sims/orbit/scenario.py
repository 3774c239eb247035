"""Orbit-only scenarios (`kind = "orbit"`): a point-mass spacecraft with drag."""

from __future__ import annotations

from typing import Literal

from pydantic import Field

from deorbit.scenario.base import EnvironmentSpec, EpochMixin, OrbitSpec, OutputSpec, Strict
from deorbit.schema import Tags, bounds
from deorbit.sims.units import DAY_S


class DragBody(Strict):
    mass_kg: float = Field(..., gt=0.0, le=10000.0)
    cd: float = Field(2.2, **bounds("spacecraft.cd"))
    area_m2: float = Field(..., **bounds("spacecraft.area_m2"))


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
