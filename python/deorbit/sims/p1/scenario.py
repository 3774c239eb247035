"""P1 scenarios (`kind = "p1"`): electric-thruster deorbit with the geomagnetic field tracker.

Defaults are the paper's nominal case (Morales et al. 2019), with stated choices where the paper gives
none (docs/models.md#our-decisions); every one can be changed in the file. Allowed values, ranges and
defaults come from the core (`deorbit.schema`), converted to the units in the field names.
"""

from __future__ import annotations

import math
from typing import Annotated, Literal

from pydantic import Field, model_validator

from deorbit.scenario.base import (
    EpochMixin,
    OrbitSpec,
    OutputSpec,
    SpaceWeatherFields,
    Strict,
    area_to_mass_problem,
    field_error,
    sample_count_problem,
    stop_altitude_problem,
)
from deorbit.schema import Tags, bounds, p1_default, tags
from deorbit.sims.units import DAY_S, HOUR_S

ENGINES = tags("engine")
NT_PER_T = 1e9
MN_PER_N = 1e3
DEG_PER_RAD = 180.0 / math.pi

_J = p1_default("spacecraft.inertia_kg_m2")
_J_BOUNDS = bounds("spacecraft.inertia_kg_m2")

DragArea = Tags("drag_area")
AttitudeMode = Tags("attitude_mode")
ControlLaw = Tags("control_law")
Engine = Tags("engine")
ThrustModel = Tags("thrust_model")
Gravity = Tags("gravity")
Atmosphere = Tags("atmosphere")
FieldModel = Tags("magnetic_field")
SpaceWeatherKind = Tags("space_weather")
Edge = Annotated[float, Field(**bounds("spacecraft.dims_m"))]
ComOffset = Annotated[float, Field(**bounds("spacecraft.com_offset_body_m"))]
BodyRate = Annotated[float, Field(**bounds("attitude.rate_rad_s"))]
BiasNt = Annotated[float, Field(**bounds("sensors.magnetometer_bias_T", NT_PER_T))]
GyroBias = Annotated[float, Field(**bounds("sensors.gyro_bias_rad_s"))]


class InertiaSpec(Strict):
    xx: float = Field(_J[0][0], **_J_BOUNDS)
    yy: float = Field(_J[1][1], **_J_BOUNDS)
    zz: float = Field(_J[2][2], **_J_BOUNDS)
    xy: float = Field(_J[0][1], **_J_BOUNDS)
    xz: float = Field(_J[0][2], **_J_BOUNDS)
    yz: float = Field(_J[1][2], **_J_BOUNDS)

    def matrix(self) -> list[list[float]]:
        return [[self.xx, self.xy, self.xz], [self.xy, self.yy, self.yz], [self.xz, self.yz, self.zz]]


class P1Spacecraft(Strict):
    mass_kg: float = Field(p1_default("spacecraft.mass_kg"), **bounds("spacecraft.mass_kg"))
    inertia_kg_m2: InertiaSpec = InertiaSpec()
    cd: float = Field(p1_default("spacecraft.cd"), **bounds("spacecraft.cd"))
    drag_area: DragArea = p1_default("spacecraft.drag_area")
    dims_m: list[Edge] = Field(
        default_factory=lambda: p1_default("spacecraft.dims_m"),
        min_length=3,
        max_length=3,
        description="box edges along body x, y, z (3U: A = 0.01|v.x| + 0.03(|v.y| + |v.z|))",
    )
    constant_area_m2: float = Field(
        p1_default("spacecraft.constant_area_m2"), **bounds("spacecraft.constant_area_m2")
    )
    aero_torque: bool = p1_default("spacecraft.aero_torque")
    com_offset_body_m: list[ComOffset] = Field(
        default_factory=lambda: p1_default("spacecraft.com_offset_body_m"),
        min_length=3,
        max_length=3,
        description="centre of mass minus geometric centre (aero torque arm)",
    )

    @model_validator(mode="after")
    def _physical(self) -> P1Spacecraft:
        x, y, z = self.dims_m
        area = (
            self.constant_area_m2
            if self.drag_area == "constant"
            else math.sqrt((y * z) ** 2 + (x * z) ** 2 + (x * y) ** 2)
        )  # the largest projected area of the box
        where = "constant_area_m2" if self.drag_area == "constant" else "the largest face of dims_m"
        problem = area_to_mass_problem(area, self.mass_kg, where)
        if problem:
            raise field_error("mass_kg", problem)
        return self


class P1Attitude(Strict):
    mode: AttitudeMode = p1_default("attitude.mode")
    initial_error_deg: float | None = Field(
        p1_default("attitude.initial_error_rad", DEG_PER_RAD),
        **bounds("attitude.initial_error_rad", DEG_PER_RAD),
        description="angle between body +x and the field at t0 (docs/models.md#initial-attitude)",
    )
    quaternion: list[float] | None = Field(
        None,
        min_length=4,
        max_length=4,
        description="[q1 q2 q3 q4], scalar last, ECI->body; overrides the error",
    )
    rate_rad_s: list[BodyRate] = Field(
        default_factory=lambda: p1_default("attitude.rate_rad_s"), min_length=3, max_length=3
    )

    @model_validator(mode="after")
    def _q(self) -> P1Attitude:
        if self.quaternion is not None:
            n = sum(x * x for x in self.quaternion) ** 0.5
            if not (0.5 < n < 2.0):
                raise ValueError(
                    f"quaternion norm {n:.3g} is not ~1 (it is normalised, but must be non-degenerate)"
                )
        return self


class P1Control(Strict):
    k1: float = Field(p1_default("control.k1"), **bounds("control.k1"))
    k2: float = Field(p1_default("control.k2"), **bounds("control.k2"))
    law: ControlLaw = p1_default("control.law")
    bdot_gain: float = Field(
        p1_default("control.bdot_gain"),
        **bounds("control.bdot_gain"),
        description="B-dot gain, A m^2 per T/s",
    )
    detumble_until_rate_rad_s: float | None = Field(
        p1_default("control.detumble_until_rad_s"),
        **bounds("control.detumble_until_rad_s"),
        description="B-dot first until the measured rate is below this, then the tracker",
    )
    torquer_on_s: float = Field(p1_default("control.torquer_on_s"), **bounds("control.torquer_on_s"))
    measure_s: float = Field(p1_default("control.measure_s"), **bounds("control.measure_s"))
    dipole_max_A_m2: float = Field(p1_default("control.dipole_max_A_m2"), **bounds("control.dipole_max_A_m2"))


class P1Thruster(Strict):
    engine: Engine = p1_default("thruster.engine")
    thrust_model: ThrustModel = p1_default("thruster.thrust_model")
    thrust_mN: float | None = Field(
        None, **bounds("thruster.thrust_N", MN_PER_N), description="custom engine / override"
    )
    isp_s: float | None = Field(None, **bounds("thruster.isp_s"))
    propellant_depletion: bool = p1_default("thruster.propellant_depletion")
    lifetime_limit_h: float | None = Field(
        None,
        **bounds("thruster.lifetime_s", 1.0 / HOUR_S),
        description="stop firing after this much on-time (e.g. 650)",
    )

    @model_validator(mode="after")
    def _custom(self) -> P1Thruster:
        if self.engine == "custom" and (self.thrust_mN is None or self.isp_s is None):
            raise ValueError("engine = 'custom' needs thrust_mN and isp_s")
        return self


class P1Sensors(Strict):
    magnetometer_noise_nT: float = Field(
        p1_default("sensors.magnetometer_noise_T", NT_PER_T),
        **bounds("sensors.magnetometer_noise_T", NT_PER_T),
    )
    magnetometer_bias_nT: list[BiasNt] = Field(
        default_factory=lambda: p1_default("sensors.magnetometer_bias_T", NT_PER_T),
        min_length=3,
        max_length=3,
    )
    gyro_noise_rad_s: float = Field(
        p1_default("sensors.gyro_noise_rad_s"), **bounds("sensors.gyro_noise_rad_s")
    )
    gyro_bias_rad_s: list[GyroBias] = Field(
        default_factory=lambda: p1_default("sensors.gyro_bias_rad_s"), min_length=3, max_length=3
    )
    gps_position_noise_m: float = Field(
        p1_default("sensors.gps_position_noise_m"), **bounds("sensors.gps_position_noise_m")
    )
    gps_velocity_noise_m_s: float = Field(
        p1_default("sensors.gps_velocity_noise_m_s"), **bounds("sensors.gps_velocity_noise_m_s")
    )


class P1Environment(SpaceWeatherFields):
    space_weather: SpaceWeatherKind = p1_default("environment.space_weather.kind")
    gravity: Gravity = p1_default("environment.gravity")
    atmosphere: Atmosphere = p1_default("environment.atmosphere")
    magnetic_field: FieldModel = p1_default("environment.magnetic_field")
    onboard_field: FieldModel | None = p1_default("environment.onboard_field")
    gravity_gradient: bool = p1_default("spacecraft.gravity_gradient_torque")
    use_eop: bool = p1_default("environment.use_eop")


class P1Simulation(Strict):
    duration_days: float = Field(
        p1_default("simulation.duration_s", 1.0 / DAY_S), **bounds("simulation.duration_s", 1.0 / DAY_S)
    )
    stop_altitude_km: float = Field(
        p1_default("simulation.stop_altitude_m", 1e-3), **bounds("simulation.stop_altitude_m", 1e-3)
    )
    substeps_torquer: int = Field(
        p1_default("simulation.substeps_torquer"),
        **bounds("simulation.substeps"),
        description="RK4 steps per torquer-on phase",
    )
    substeps_measure: int = Field(
        p1_default("simulation.substeps_measure"),
        **bounds("simulation.substeps"),
        description="RK4 steps per measurement window",
    )


class P1Output(OutputSpec):
    sample_interval_s: float = Field(
        p1_default("simulation.sample_interval_s"), **bounds("simulation.sample_interval_s")
    )


class P1Scenario(EpochMixin):
    kind: Literal["p1"] = "p1"
    name: str = "p1"
    description: str = ""
    seed: int = Field(0, ge=0, le=2**63 - 1)
    orbit: OrbitSpec
    spacecraft: P1Spacecraft = P1Spacecraft()
    attitude: P1Attitude = P1Attitude()
    control: P1Control = P1Control()
    thruster: P1Thruster = P1Thruster()
    sensors: P1Sensors = P1Sensors()
    environment: P1Environment = P1Environment()
    simulation: P1Simulation = P1Simulation()
    output: P1Output = P1Output()

    @model_validator(mode="after")
    def _physical(self) -> P1Scenario:
        problem = stop_altitude_problem(self.orbit, self.simulation.stop_altitude_km)
        if problem:
            raise field_error("simulation.stop_altitude_km", problem)
        problem = sample_count_problem(
            self.simulation.duration_days * DAY_S, self.output.sample_interval_s, "simulation.duration_days"
        )
        if problem:
            raise field_error("output.sample_interval_s", problem)
        return self
