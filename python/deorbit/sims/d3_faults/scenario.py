"""D3 deployer fault scenarios (`kind = "d3_faults"`): one boom deployer of the core driven through a profile
of commanded lengths by the flight-software controller, with at most one injected fault.

Units are in the field names. Defaults are the core's D3 deployer (docs/models.md#d3-deployer) and the
controller's thresholds (:mod:`deorbit.fsw.deployer`).
"""

from __future__ import annotations

import itertools
from functools import cache
from typing import Literal

from pydantic import Field, field_validator, model_validator

from deorbit.scenario.base import Strict, field_error
from deorbit.schema import boom_length_m, bounds, tags
from deorbit.sims.units import DAY_S

D3_BOOM_LENGTH_M = boom_length_m()
"""The boom strips' length (the core's)."""
MAX_PROFILE_MOVES = 50
MAX_DURATION_S = DAY_S
PROFILE_SPEED_M_S = 0.005
"""The deployment speed a run's default length is planned for (half the nominal 1 cm/s)."""

FAULT_KINDS: tuple[str, ...] = tags("deployer_fault")
"""The core deployer's fault kinds (`DeployerFault`, exported by the vocabulary)."""
FaultKind = Literal[("none", *FAULT_KINDS)]  # type: ignore[valid-type]
"""The injectable faults (the software-visible rows of D3 paper Table 3)."""


@cache
def min_supply_voltage_V() -> float:
    """The lowest voltage at which the core's deployer motor starts: its stall torque k V / R equals the
    running load (the motor constants are the core's, from the paper's power figures)."""
    from deorbit import _native

    d = _native.deployer_defaults()
    return d["load_torque_N_m"] * d["winding_resistance_ohm"] / d["motor_constant_V_s_rad"]


class D3Deployer(Strict):
    """The deployer's values a scenario may change (the motor constants follow from the paper's power
    figures at the supply voltage)."""

    supply_voltage_V: float = Field(
        8.2, **bounds("deployer.supply_voltage_V"), description="battery voltage at the H-bridge"
    )
    boom_length_max_m: float = Field(D3_BOOM_LENGTH_M, **bounds("drag_device.boom_length_max_m"))
    initial_length_m: float = Field(0.0, **bounds("drag_device.boom_length_m"))
    current_noise_mA: float = Field(
        2.0, **bounds("deployer.current_noise_A", 1000.0), description="1-sigma current-sense noise"
    )
    rolling_radius_tolerance_percent: float = Field(
        0.4,
        **bounds("deployer.rolling_radius_tolerance", 100.0),
        description="bound of the encoder wheel's rolling-radius error",
    )

    @model_validator(mode="after")
    def _starts(self) -> D3Deployer:
        v_min = min_supply_voltage_V()
        if self.supply_voltage_V <= v_min:
            raise field_error(
                "supply_voltage_V",
                f"must be > {v_min:.3g} V, got {self.supply_voltage_V:g} V: at or below it the motor's stall "
                "torque (k V / R) does not exceed its running load, and it never starts",
            )
        return self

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

    def default_duration_s(self) -> float:
        """The longest run when ``simulation.duration_s`` is absent: the profile at the controller's
        planning speed, its holds, and a minute."""
        lengths = [self.deployer.initial_length_m, *self.profile.lengths_m]
        travel = sum(abs(b - a) for a, b in itertools.pairwise(lengths))
        return travel / PROFILE_SPEED_M_S + self.profile.hold_s * len(self.profile.lengths_m) + 60.0

    def check_steps(self, duration_s: float | None = None, what: str = "simulation.duration_s") -> None:
        """Refuses a run of more steps (duration / control.step_s) than the core's limit allows."""
        from deorbit.errors import ScenarioError
        from deorbit.schema import limits

        limit_s = duration_s or self.simulation.duration_s or self.default_duration_s()
        n = limit_s / self.control.step_s
        most = limits()["count.deployer_steps"][1]
        if n > most:
            raise ScenarioError(
                f"invalid control.step_s: {self.control.step_s:g} s over {what} = {limit_s:g} s is "
                f"{n:.3g} steps; at most {most:,.0f} (raise control.step_s to at least "
                f"{limit_s / most:.3g} s or shorten the run)"
            )

    @model_validator(mode="after")
    def _bounded(self) -> D3FaultsScenario:
        from deorbit.errors import ScenarioError

        try:
            self.check_steps()
        except ScenarioError as exc:
            raise field_error("control.step_s", str(exc).split(": ", 1)[1]) from None
        return self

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
