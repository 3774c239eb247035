"""P1 scenarios (`kind = "p1"`): electric-thruster deorbit with the geomagnetic field tracker.

Defaults are the paper's nominal case (Morales et al. 2019), with stated choices where the paper gives
none; every one can be changed in the file.
"""

from __future__ import annotations

from typing import Literal

from pydantic import Field, model_validator

from deorbit.scenario.base import EpochMixin, OrbitSpec, OutputSpec, SpaceWeatherFields, Strict

ENGINES = ("electrospray", "uppt", "hall", "cat", "ucat", "custom")


class InertiaSpec(Strict):
    xx: float = 0.01
    yy: float = 0.0506
    zz: float = 0.0506
    xy: float = 0.0
    xz: float = 0.0
    yz: float = 0.0

    def matrix(self) -> list[list[float]]:
        return [[self.xx, self.xy, self.xz], [self.xy, self.yy, self.yz], [self.xz, self.yz, self.zz]]


class P1Spacecraft(Strict):
    mass_kg: float = Field(3.5, gt=0.0, le=1000.0)
    inertia_kg_m2: InertiaSpec = InertiaSpec()
    cd: float = Field(2.2, ge=0.0, le=10.0)
    drag_area: Literal["box", "constant"] = "box"
    dims_m: list[float] = Field(
        default_factory=lambda: [0.3, 0.1, 0.1],
        min_length=3,
        max_length=3,
        description="box edges along body x, y, z (3U: A = 0.01|v.x| + 0.03(|v.y| + |v.z|))",
    )
    constant_area_m2: float = Field(0.02, gt=0.0, le=100.0)
    aero_torque: bool = False
    com_offset_body_m: list[float] = Field(
        default_factory=lambda: [0.0, 0.0, 0.0],
        min_length=3,
        max_length=3,
        description="centre of mass minus geometric centre (aero torque arm)",
    )

    @model_validator(mode="after")
    def _dims(self) -> P1Spacecraft:
        if any(not (0.0 < d <= 100.0) for d in self.dims_m):
            raise ValueError(f"dims_m must be three edges in (0, 100] m, got {self.dims_m}")
        return self


class P1Attitude(Strict):
    mode: Literal["full", "ideal_tracking"] = "full"
    initial_error_deg: float | None = Field(
        100.0, ge=0.0, le=180.0, description="angle between body +x and the field at t0 (U5)"
    )
    quaternion: list[float] | None = Field(
        None,
        min_length=4,
        max_length=4,
        description="[q1 q2 q3 q4], scalar last, ECI->body; overrides the error",
    )
    rate_rad_s: list[float] = Field(default_factory=lambda: [0.0, 0.0, 0.0], min_length=3, max_length=3)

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
    k1: float = Field(0.5, ge=0.0, le=1e6)
    k2: float = Field(25.0, ge=0.0, le=1e8)
    law: Literal["gyro", "magnetometer", "bdot"] = "gyro"
    bdot_gain: float = Field(1.0e5, ge=0.0, le=1e12, description="B-dot gain, A m^2 per T/s")
    detumble_until_rate_rad_s: float | None = Field(
        None,
        ge=0.0,
        le=10.0,
        description="B-dot first until the measured rate is below this, then the tracker",
    )
    torquer_on_s: float = Field(4.0, gt=0.0, le=600.0)
    measure_s: float = Field(1.0, gt=0.0, le=600.0)
    dipole_max_A_m2: float = Field(0.2, gt=0.0, le=1000.0)


class P1Thruster(Strict):
    engine: Literal["electrospray", "uppt", "hall", "cat", "ucat", "custom"] = "electrospray"
    thrust_model: Literal["physical", "anti_velocity"] = "physical"
    thrust_mN: float | None = Field(None, gt=0.0, le=1e5, description="custom engine / override")
    isp_s: float | None = Field(None, gt=0.0, le=1e5)
    propellant_depletion: bool = True
    lifetime_limit_h: float | None = Field(
        None, gt=0.0, le=1e6, description="stop firing after this much on-time (e.g. 650)"
    )

    @model_validator(mode="after")
    def _custom(self) -> P1Thruster:
        if self.engine == "custom" and (self.thrust_mN is None or self.isp_s is None):
            raise ValueError("engine = 'custom' needs thrust_mN and isp_s")
        return self


class P1Sensors(Strict):
    magnetometer_noise_nT: float = Field(0.0, ge=0.0, le=1e5)
    magnetometer_bias_nT: list[float] = Field(
        default_factory=lambda: [0.0, 0.0, 0.0], min_length=3, max_length=3
    )
    gyro_noise_rad_s: float = Field(0.0, ge=0.0, le=1.0)
    gyro_bias_rad_s: list[float] = Field(default_factory=lambda: [0.0, 0.0, 0.0], min_length=3, max_length=3)
    gps_position_noise_m: float = Field(0.0, ge=0.0, le=1e5)
    gps_velocity_noise_m_s: float = Field(0.0, ge=0.0, le=1e3)


class P1Environment(SpaceWeatherFields):
    space_weather: Literal["table", "constant"] = "constant"
    gravity: Literal["point", "j2", "j4"] = "j2"
    atmosphere: Literal["none", "us76", "nrlmsise00", "exponential"] = "us76"
    magnetic_field: Literal["igrf14", "igrf13", "igrf12", "dipole", "aligned_dipole"] = "igrf12"
    onboard_field: Literal["igrf14", "igrf13", "igrf12", "dipole", "aligned_dipole"] | None = None
    gravity_gradient: bool = True
    use_eop: bool = True


class P1Simulation(Strict):
    duration_days: float = Field(20.0, gt=0.0, le=3650.0)
    stop_altitude_km: float = Field(100.0, ge=0.0, le=2000.0)
    substeps_torquer: int = Field(1, ge=1, le=1000, description="RK4 steps per torquer-on phase")
    substeps_measure: int = Field(1, ge=1, le=1000, description="RK4 steps per measurement window")


class P1Output(OutputSpec):
    sample_interval_s: float = Field(60.0, gt=0.0, le=86400.0)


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
