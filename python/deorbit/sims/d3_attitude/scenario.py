"""D3 dart attitude scenarios (`kind = "d3_attitude"`): the 2U D3 CubeSat after ISS deployment, B-dot detumble
with the D3 torquers, boom deployment, passive aerodynamic (velocity) and gravity-gradient (nadir)
stabilisation (Omar & Bevilacqua 2019 §2, §8.1).

Units are in the field names. Defaults are the core's dart and controller (docs/models.md, "D3 dart
attitude"); the torquer dipole and power are our assumptions (the paper gives neither).
"""

from __future__ import annotations

import math
from typing import Annotated, Literal

from pydantic import Field, model_validator

from deorbit.scenario.base import (
    EnvironmentSpec,
    EpochMixin,
    OrbitSpec,
    OutputSpec,
    Strict,
    field_error,
    sample_count_problem,
)
from deorbit.schema import Tags, boom_length_m, bounds, d3_default, limits

D3_BOOM_LENGTH_M = boom_length_m()
"""The boom strips' length (the core's): no boom can be longer."""
MAX_DURATION_S = limits()["d3.simulation.duration_s"][1]
"""The longest run (the core's `d3.simulation.duration_s`)."""
MAX_SCHEDULE = 50
RPM_DEG_S = 6.0
"""One revolution per minute in deg/s."""
DEG_PER_RAD = 180.0 / math.pi
RPM_PER_RAD_S = 60.0 / (2.0 * math.pi)
"""Every range below is the core's (limits.rs), converted to the field's unit with these."""

BoomLength = Annotated[float, Field(**bounds("drag_device.boom_length_m"))]
"""A boom's deployed length, in the core's range (0 to the strip length)."""
Rate = Annotated[float, Field(**bounds("d3.attitude.rate_rad_s", DEG_PER_RAD))]
Edge = Annotated[float, Field(**bounds("dart.bus_dims_m"))]


class D3Dart(Strict):
    """Geometry and mass of the dart (booms +x, +y, -x, -y, swept back toward -z)."""

    bus_dims_m: list[Edge] = Field(default_factory=lambda: [0.1, 0.1, 0.225], min_length=3, max_length=3)
    bus_mass_kg: float = Field(
        2.232, **bounds("dart.bus_mass_kg"), description="everything but the four strips"
    )
    boom_mass_kg: float = Field(0.095, **bounds("dart.boom_mass_kg"), description="one full strip")
    boom_length_max_m: float = Field(D3_BOOM_LENGTH_M, **bounds("drag_device.boom_length_max_m"))
    boom_width_m: float = Field(0.04, **bounds("dart.boom_width_m"))
    boom_angle_deg: float = Field(
        20.0, **bounds("dart.boom_angle_rad", DEG_PER_RAD), description="sweep from the x-y face toward -z"
    )
    boom_root_radius_m: float = Field(0.05, **bounds("dart.boom_root_radius_m"))
    cd: float = Field(2.2, **bounds("dart.cd"))
    boom_segments: int = Field(20, **bounds("dart.boom_segments"), description="facets per boom")


class D3AttitudeSpec(Strict):
    quaternion: list[float] | None = Field(
        None, min_length=4, max_length=4, description="[q1 q2 q3 q4], scalar last, GCRF->body"
    )
    velocity_offset_deg: float = Field(
        0.0,
        **bounds("d3.attitude.velocity_offset_rad", DEG_PER_RAD),
        description="+z on the velocity, +y zenith, turned about body x",
    )
    rate_deg_s: list[Rate] = Field(default_factory=lambda: [0.0, 0.0, 0.0], min_length=3, max_length=3)

    @model_validator(mode="after")
    def _q(self) -> D3AttitudeSpec:
        if self.quaternion is not None:
            # the core's `d3.attitude.quaternion_norm`, an interval open at both ends
            lo, hi, lo_open, hi_open, _unit = limits()["d3.attitude.quaternion_norm"]
            n = math.sqrt(sum(x * x for x in self.quaternion))
            above = n > lo if lo_open else n >= lo
            below = n < hi if hi_open else n <= hi
            if not (math.isfinite(n) and above and below):
                allowed = f"{'>' if lo_open else '>='} {lo:g} and {'<' if hi_open else '<='} {hi:g}"
                raise field_error("quaternion", f"its norm must be {allowed} (it is normalised); got {n:.3g}")
        return self


class BoomCommandSpec(Strict):
    t_s: float = Field(**bounds("d3.time_s"))
    lengths_m: list[BoomLength] = Field(min_length=4, max_length=4)


class D3Booms(Strict):
    initial_lengths_m: list[BoomLength] = Field(
        default_factory=lambda: [0.0] * 4, min_length=4, max_length=4, description="+x, +y, -x, -y"
    )
    speed_cm_s: float = Field(1.0, **bounds("d3.booms.speed_m_s", 100.0))
    deploy_after_detumble: bool = False
    deploy_lengths_m: list[BoomLength] = Field(
        default_factory=lambda: [D3_BOOM_LENGTH_M] * 4, min_length=4, max_length=4
    )
    schedule: list[BoomCommandSpec] = Field(default_factory=list, max_length=MAX_SCHEDULE)

    @model_validator(mode="after")
    def _ordered(self) -> D3Booms:
        for i in range(1, len(self.schedule)):
            if self.schedule[i].t_s < self.schedule[i - 1].t_s:
                raise field_error(f"schedule[{i}].t_s", "commands must be in increasing time")
        return self


class D3ControlSpec(Strict):
    bdot: bool = True
    bdot_gain: float = Field(
        d3_default("control.bdot_gain"), **bounds("d3.control.bdot_gain"), description="A m^2 per T/s"
    )
    max_dipole_A_m2: float = Field(
        0.2, **bounds("d3.control.max_dipole_A_m2"), description="per axis (our assumption)"
    )
    period_s: float = Field(1.0, **bounds("d3.control.period_s"))
    torquers_off_after_s: float | None = Field(None, **bounds("d3.time_s"))
    detumble_rate_rpm: float = Field(1.0, **bounds("d3.control.detumble_rate_rad_s", RPM_PER_RAD_S))
    full_dipole_power_W: float = Field(
        1.0 / 3.0, **bounds("d3.control.full_dipole_power_W"), description="one torquer at full dipole"
    )


class D3Environment(EnvironmentSpec):
    space_weather: Tags("space_weather") = "constant"
    magnetic_field: Tags("magnetic_field") = "igrf14"


class D3SimulationSpec(Strict):
    duration_s: float = Field(10_800.0, **bounds("d3.simulation.duration_s"))
    substeps: int = Field(2, **bounds("d3.simulation.substeps"), description="RK4 steps per control period")
    aero_torque: bool = True
    gravity_gradient: bool = True


class D3Metrics(Strict):
    """Time windows over which the summary reports the pointing errors."""

    velocity_window_s: list[float] | None = Field(None, min_length=2, max_length=2)
    nadir_window_s: list[float] | None = Field(None, min_length=2, max_length=2)
    criterion_deg: float = Field(15.0, gt=0.0, le=90.0, description="the paper's success criterion")

    @model_validator(mode="after")
    def _windows(self) -> D3Metrics:
        for name in ("velocity_window_s", "nadir_window_s"):
            w = getattr(self, name)
            if w is not None and not 0.0 <= w[0] < w[1]:
                raise field_error(name, f"needs 0 <= start < end, got {w}")
        return self


class D3Output(OutputSpec):
    sample_interval_s: float = Field(10.0, **bounds("simulation.sample_interval_s"))


class D3AttitudeScenario(EpochMixin):
    kind: Literal["d3_attitude"] = "d3_attitude"
    name: str = "d3_attitude"
    description: str = ""
    orbit: OrbitSpec
    environment: D3Environment = D3Environment()
    dart: D3Dart = D3Dart()
    attitude: D3AttitudeSpec = D3AttitudeSpec()
    booms: D3Booms = D3Booms()
    control: D3ControlSpec = D3ControlSpec()
    simulation: D3SimulationSpec = D3SimulationSpec()
    metrics: D3Metrics = D3Metrics()
    output: D3Output = D3Output()

    @model_validator(mode="after")
    def _physical(self) -> D3AttitudeScenario:
        max_l = self.dart.boom_length_max_m
        for where, lengths in (
            ("booms.initial_lengths_m", self.booms.initial_lengths_m),
            ("booms.deploy_lengths_m", self.booms.deploy_lengths_m),
            *((f"booms.schedule[{i}].lengths_m", c.lengths_m) for i, c in enumerate(self.booms.schedule)),
        ):
            for k, length in enumerate(lengths):
                if length > max_l:
                    raise field_error(
                        f"{where}[{k}]", f"{length} m is longer than dart.boom_length_max_m = {max_l} m"
                    )
        problem = sample_count_problem(
            self.simulation.duration_s, self.output.sample_interval_s, "simulation.duration_s"
        )
        if problem:
            raise field_error("output.sample_interval_s", problem)
        step_s = self.control.period_s / self.simulation.substeps
        rate = math.radians(math.sqrt(sum(w * w for w in self.attitude.rate_deg_s)))
        if rate * step_s > 0.5:
            raise field_error(
                "simulation.substeps",
                f"the initial rate turns the body {rate * step_s:.2f} rad per RK4 step (at most 0.5); "
                "raise simulation.substeps or shorten control.period_s",
            )
        return self
