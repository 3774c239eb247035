"""Orbit-only scenarios (`kind = "orbit"`): a point-mass spacecraft with drag."""

from __future__ import annotations

from typing import Literal

from pydantic import Field

from deorbit.scenario.base import EnvironmentSpec, EpochMixin, OrbitSpec, OutputSpec, Strict


class DragBody(Strict):
    mass_kg: float = Field(..., gt=0.0, le=10000.0)
    cd: float = Field(2.2, ge=0.0, le=10.0)
    area_m2: float = Field(..., ge=0.0, le=1000.0)


class PropagationSpec(Strict):
    duration_days: float = Field(..., gt=0.0, le=36525.0)
    stop_altitude_km: float | None = Field(100.0, ge=0.0, le=2000.0)
    method: Literal["dop853", "dopri5"] = "dop853"
    rtol: float = Field(1e-10, ge=1e-14, le=1e-3)
    atol_m: float = Field(1e-4, gt=0.0, le=1e3)


class OrbitScenario(EpochMixin):
    kind: Literal["orbit"] = "orbit"
    name: str = "orbit"
    description: str = ""
    orbit: OrbitSpec
    spacecraft: DragBody
    environment: EnvironmentSpec = EnvironmentSpec()
    propagation: PropagationSpec
    output: OutputSpec = OutputSpec()
