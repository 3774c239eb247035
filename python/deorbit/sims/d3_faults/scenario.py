"""D3 deployer fault scenarios (`kind = "d3_faults"`): one boom deployer of the core driven through a profile
of commanded lengths by the flight-software controller, with at most one injected fault.

Units are in the field names. Defaults are the core's D3 deployer (docs/models.md#d3-deployer) and the
controller's thresholds (:mod:`deorbit.fsw.deployer`).
"""

from __future__ import annotations

from typing import Literal

from pydantic import Field, field_validator, model_validator

from deorbit.scenario.base import Strict, field_error
from deorbit.schema import boom_length_m, tags
from deorbit.sims.units import DAY_S

D3_BOOM_LENGTH_M = boom_length_m()
"""The boom strips' length (the core's)."""
MAX_PROFILE_MOVES = 50
MAX_DURATION_S = DAY_S

FAULT_KINDS: tuple[str, ...] = tags("deployer_fault")
"""The core deployer's fault kinds (`DeployerFault`, exported by the vocabulary)."""
FaultKind = Literal[("none", *FAULT_KINDS)]  # type: ignore[valid-type]
"""The injectable faults (the software-visible rows of D3 paper Table 3)."""


class D3Deployer(Strict):
    """The deployer's values a scenario may change (the motor constants follow from the paper's power
    figures at the supply voltage)."""

    supply_voltage_V: float = Field(8.2, gt=0.0, le=50.0, description="battery voltage at the H-bridge")
    boom_length_max_m: float = Field(D3_BOOM_LENGTH_M, gt=0.0, le=D3_BOOM_LENGTH_M)
    initial_length_m: float = Field(0.0, ge=0.0, le=D3_BOOM_LENGTH_M)
    current_noise_mA: float = Field(2.0, ge=0.0, le=1000.0, description="1-sigma current-sense noise")
    rolling_radius_tolerance_percent: float = Field(
        0.4, ge=0.0, le=10.0, description="bound of the encoder wheel's rolling-radius error"
    )

    @model_validator(mode="after")
    def _stroke(self) -> D3Deployer:
        if self.initial_length_m > self.boom_length_max_m:
            raise field_error(
                "initial_length_m",
                f"{self.initial_length_m:g} m is beyond boom_length_max_m = {self.boom_length_max_m:g} m",
            )
        return self


class D3Profile(Strict):
    lengths_m: list[float] = Field(
        [D3_BOOM_LENGTH_M, 2.0],
        min_length=1,
        max_length=MAX_PROFILE_MOVES,
        description="boom lengths commanded one after the other",
    )
    hold_s: float = Field(5.0, ge=0.0, le=3600.0, description="wait after each move before the next")

    @field_validator("lengths_m")
    @classmethod
    def _lengths(cls, v: list[float]) -> list[float]:
        for i, length in enumerate(v):
            if not 0.0 <= length <= D3_BOOM_LENGTH_M:
                raise ValueError(f"lengths_m[{i}] = {length:g} m: must be in [0, {D3_BOOM_LENGTH_M}] m")
        return v


class D3Fault(Strict):
    kind: FaultKind = "none"
    onset_s: float = Field(
        60.0,
        ge=0.0,
        le=MAX_DURATION_S,
        description="when the fault begins; encoder_dead is dead from power-on and ignores it",
    )
    reported_direction: Literal["deploy", "retract"] = Field(
        "retract", description="encoder_channel: the direction every count is read as"
    )


class D3Control(Strict):
    """The flight-software controller's cycle and detection thresholds."""

    step_s: float = Field(0.02, gt=0.0, le=1.0, description="control cycle (also the simulation step)")
    stall_current_A: float = Field(0.35, gt=0.0, le=100.0)
    stall_debounce_s: float = Field(0.1, ge=0.0, le=60.0)
    no_count_timeout_s: float = Field(2.0, gt=0.0, le=3600.0)
    mismatch_counts: int = Field(3, ge=1, le=1000)
    end_stop_margin_m: float = Field(0.05, ge=0.0, le=1.0)
    nominal_speed_m_s: float = Field(0.01, gt=0.0, le=1.0, description="for the run-time length estimate")


class D3Simulation(Strict):
    seed: int = Field(1, ge=0, le=2**63 - 1, description="rolling-radius draw and current noise")
    duration_s: float | None = Field(
        None, gt=0.0, le=MAX_DURATION_S, description="longest run; absent: twice the profile at 1 cm/s"
    )


class D3Output(Strict):
    format: Literal["parquet", "csv"] = "parquet"
    sample_interval_s: float = Field(0.1, gt=0.0, le=3600.0)
    plots: bool = True


class D3FaultsScenario(Strict):
    kind: Literal["d3_faults"] = "d3_faults"
    name: str = "d3_deployer"
    description: str = ""
    deployer: D3Deployer = D3Deployer()
    profile: D3Profile = D3Profile()
    fault: D3Fault = D3Fault()
    control: D3Control = D3Control()
    simulation: D3Simulation = D3Simulation()
    output: D3Output = D3Output()

    @model_validator(mode="after")
    def _reachable(self) -> D3FaultsScenario:
        lmax = self.deployer.boom_length_max_m
        for i, length in enumerate(self.profile.lengths_m):
            if length > lmax:
                raise field_error(
                    f"profile.lengths_m[{i}]", f"{length:g} m is beyond deployer.boom_length_max_m = {lmax:g} m"
                )
        return self


__all__ = [
    "D3_BOOM_LENGTH_M",
    "FAULT_KINDS",
    "D3Control",
    "D3Deployer",
    "D3Fault",
    "D3FaultsScenario",
    "D3Output",
    "D3Profile",
    "D3Simulation",
]
