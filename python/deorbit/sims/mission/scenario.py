"""Mission scenarios (`kind = "mission"`): the whole D3 mission, ISS deployment to re-entry, with the flight
software (`deorbit.fsw`) in the loop (docs/mission.md).

The P2 sections (`orbit`, `target`, `device`, `guidance`, `truth`, `tracking`, `navigation`, `refresh`,
`simulation`) are those of a `p2` scenario and mean the same: `orbit.lifetime_days` (or `orbit.altitude_km`)
sets the targeting horizon, the altitude at which the flight software leaves the maximum-drag decay and
generates its guidance. The mission's own sections: `mission` (deployment altitude, tumble, time steps),
`conops` (flight-software thresholds that differ from the defaults), `power`, `faults` (injections) and
`commands` (time-tagged ground commands), `ground` (the `--ground` run against Yamcs).

An injection or a command happens ``after_s`` seconds after the flight software first enters ``phase`` (or
after deployment when ``phase`` is absent). Units are in the field names.
"""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field, model_validator

from deorbit.fsw import commands as tc
from deorbit.fsw.conops_tables import OperatingMode, Phase
from deorbit.scenario.base import Strict, field_error
from deorbit.schema import bounds, d3_default
from deorbit.sims.p2.scenario import P2Output, P2Scenario, P2Sections
from deorbit.sims.units import DAY_S

PHASES: tuple[str, ...] = tuple(p.name for p in Phase)
"""The flight software's phases (deorbit.fsw.conops_tables.Phase, the one list)."""
PhaseName = Literal[PHASES]  # type: ignore[valid-type]
MODES: tuple[str, ...] = tuple(m.value for m in OperatingMode)
"""The flight software's operating modes (deorbit.fsw.conops_tables.OperatingMode)."""
MAX_MISSION_DAYS = 730.0
MAX_AFTER_S = MAX_MISSION_DAYS * DAY_S
RATE_LIMIT_DEG_S = 30.0
BOOM_COUNT = 4

Rate = Annotated[float, Field(ge=-RATE_LIMIT_DEG_S, le=RATE_LIMIT_DEG_S)]


class MissionSpec(Strict):
    deploy_altitude_km: float = Field(400.0, **bounds("p2.orbit.altitude_m", 1e-3),
                                      description="circular altitude of the ISS deployment")
    tumble_rate_deg_s: list[Rate] = Field(default_factory=lambda: [3.0, -3.0, 2.0], min_length=3, max_length=3,
                                          description="body rate after the deployment")
    max_days: float = Field(180.0, gt=0.0, le=MAX_MISSION_DAYS, description="the run stops here at the latest")
    inhibit_release_s: float = Field(1.0, ge=0.0, le=3600.0, description="deployment to power-on")
    antenna_deploy_s: float = Field(5.0, ge=0.0, le=600.0, description="burn wire to the deployed sensor")
    attitude_step_s: float = Field(1.0, ge=0.1, le=10.0,
                                   description="flight-software step while the attitude matters (B-dot period)")
    wait_step_s: float = Field(60.0, ge=1.0, le=600.0, description="step during the waits and SAFE")
    decay_step_s: float = Field(3600.0, ge=60.0, le=DAY_S,
                                description="step of the maximum-drag decay (orbit propagated in chunks)")
    deployer_step_s: float = Field(0.2, ge=0.01, le=0.5,
                                   description="deployer control step while a motor runs (the stall debounce is 0.1 s)")
    nav_update_s: float = Field(600.0, ge=60.0, le=DAY_S,
                                description="how often the onboard mean semi-major axis is recomputed")
    telemetry_step_s: float = Field(60.0, ge=1.0, le=DAY_S,
                                    description="at most one telemetry row this often (plus every transition)")


class ConopsSpec(Strict):
    """Flight-software thresholds that differ from the defaults (deorbit.fsw.conops_tables.ConopsConfig)."""

    guidance_refresh_hours: float = Field(24.0, gt=0.0, le=24.0 * 30)
    post_deploy_wait_min: float = Field(30.0, ge=0.0, le=24.0 * 60)
    settle_min: float = Field(30.0, ge=0.0, le=24.0 * 60)
    uplink_lost_days: float = Field(7.0, gt=0.0, le=365.0)
    reentry_altitude_km: float | None = Field(
        None, ge=80.0, le=200.0,
        description="REENTRY (tracking stops) at this geodetic altitude of the GPS fix (without a fix: this "
                    "semi-major axis above the equatorial radius); default the guidance's de-orbit altitude "
                    "(guidance.deorbit_altitude_km)")


class PowerSpec(Strict):
    capacity_Wh: float = Field(20.0, gt=0.0, le=1000.0, description="the D3 paper's 20 Wh battery")
    initial_soc: float = Field(0.9, ge=0.0, le=1.0)
    orbit_average_generation_W: float = Field(
        2.7, ge=0.0, le=100.0,
        description="between `deorbit power` worst (1.88 W, beta 0) and best (3.57 W) cases, drag attitude")
    base_load_W: float = Field(1.41, ge=0.0, le=50.0,
                               description="Table 1: BeagleBone 1 W, EPS 0.16 W, receiver 0.25 W")
    gps_W: float = Field(0.239, ge=0.0, le=20.0, description="Table 1: piNAV-NG and its patch antenna")
    downlink_W: float = Field(0.083, ge=0.0, le=20.0,
                              description="Table 1: 4 W more while transmitting 30 min a day, averaged")
    torquer_full_W: float = Field(1.0, ge=0.0, le=20.0, description="three torquers at full dipole")
    charge_efficiency: float = Field(0.95, gt=0.0, le=1.0)
    discharge_efficiency: float = Field(0.95, gt=0.0, le=1.0)


class DartSpec(Strict):
    bdot_gain: float = Field(d3_default("control.bdot_gain"), **bounds("d3.control.bdot_gain"),
                             description="A m^2 per T/s")
    max_dipole_A_m2: float = Field(d3_default("control.max_dipole_A_m2"), **bounds("d3.control.max_dipole_A_m2"),
                                   description="the torquers' largest dipole (the core's D3 default and range)")


class When(Strict):
    phase: PhaseName | None = Field(None, description="counted from the first entry into this phase")
    after_s: float = Field(0.0, ge=0.0, le=MAX_AFTER_S)


class FaultSpec(When):
    kind: Literal["deployer_jam", "seu_reset", "uplink_lost", "low_battery"]
    boom: int = Field(0, ge=0, le=BOOM_COUNT - 1, description="deployer_jam: which boom")
    duration_s: float = Field(3600.0, gt=0.0, le=MAX_AFTER_S,
                              description="uplink_lost: the outage; low_battery: how long the extra load draws")
    extra_load_W: float = Field(6.0, gt=0.0, le=100.0, description="low_battery: a load stuck on")
    module: Literal["cdh", "comms", "attitude", "deployer", "guidance", "tracking"] = Field(
        "cdh", description="seu_reset: the module whose heartbeats stop (a lock-up)")


class CommandSpec(When):
    command: Literal["set_target", "upload_space_weather", "change_mode", "request_telemetry",
                     "update_bdot_gain", "reset"]
    # (the ranges of a telecommand's arguments are the flight software's, which checks them on board)
    latitude_deg: float = Field(0.0, ge=-tc.LATITUDE_MAX_DEG, le=tc.LATITUDE_MAX_DEG)
    longitude_deg: float = Field(0.0, ge=-tc.LONGITUDE_MAX_DEG, le=tc.LONGITUDE_MAX_DEG)
    f107_sfu: float = Field(70.0, ge=tc.F107_MIN_SFU, le=tc.F107_MAX_SFU)
    f107_avg81_sfu: float = Field(70.0, ge=tc.F107_MIN_SFU, le=tc.F107_MAX_SFU)
    ap: float = Field(4.0, ge=tc.AP_MIN, le=tc.AP_MAX)
    mode: Literal[MODES] = "normal"  # type: ignore[valid-type]
    sets: list[Literal["power", "deployer", "adcs", "navigation", "errors", "guidance", "link"]] = Field(
        default_factory=lambda: ["power", "guidance"], min_length=1, max_length=7)
    gain: float = Field(d3_default("control.bdot_gain"), gt=0.0, le=tc.BDOT_GAIN_MAX,
                        description="update_bdot_gain, A m^2 per T/s")
    replay: bool = Field(False, description="send the previous packet again (it must be refused)")
    every_s: float | None = Field(None, ge=60.0, le=MAX_AFTER_S, description="repeat with this period")


class GroundSpec(Strict):
    time_scale: float = Field(3600.0, ge=1.0, le=1e7,
                              description="--ground: mission seconds per wall-clock second (at most)")
    key_file: str | None = Field(None, min_length=1, max_length=4096,
                                 description="the shared telecommand key: a file of hex digits, relative to the "
                                             "scenario file (the one `deorbit ground send --key-file` is given)")
    key_hex: str | None = Field(None, min_length=32, max_length=128, pattern="^[0-9a-fA-F]+$",
                                description="the key itself, instead of key_file; with neither, a random key "
                                            "of the run (its own commands work, the ground cannot command)")
    hk_period_s: float = Field(1.0, gt=0.0, le=60.0, description="--ground: housekeeping every this (wall)")

    @model_validator(mode="after")
    def _one_key(self) -> GroundSpec:
        if self.key_file is not None and self.key_hex is not None:
            raise field_error("ground.key_hex", "give ground.key_file or ground.key_hex, not both")
        return self

    def key(self, base_dir: str | None) -> bytes | None:
        """The link key (None: none given); a key file is read relative to ``base_dir``."""
        if self.key_hex is not None:
            return bytes.fromhex(self.key_hex)
        if self.key_file is None:
            return None
        import os

        from deorbit.ground.commands import read_key_file

        path = self.key_file if base_dir is None else os.path.join(base_dir, os.path.expanduser(self.key_file))
        return read_key_file(path, "ground.key_file")


class MissionScenario(P2Sections):
    """The mission: the P2 sections (its targeting, checked as a p2 scenario's) and the rest of the mission."""

    kind: Literal["mission"] = "mission"
    name: str = "mission"
    description: str = ""
    mission: MissionSpec = MissionSpec()
    conops: ConopsSpec = ConopsSpec()
    power: PowerSpec = PowerSpec()
    dart: DartSpec = DartSpec()
    faults: list[FaultSpec] = Field(default_factory=list, max_length=32)
    commands: list[CommandSpec] = Field(default_factory=list, max_length=256)
    ground: GroundSpec = GroundSpec()
    output: P2Output = P2Output()

    def p2(self) -> P2Scenario:
        """The P2 part as a p2 scenario (its translation to the core)."""
        return P2Scenario(**self.p2_sections())

    @model_validator(mode="after")
    def _consistent(self) -> MissionScenario:
        if self.orbit.altitude_km is not None and self.orbit.altitude_km >= self.mission.deploy_altitude_km:
            raise field_error("orbit.altitude_km", f"the targeting horizon {self.orbit.altitude_km} km must be "
                              f"below mission.deploy_altitude_km = {self.mission.deploy_altitude_km} km")
        for i, f in enumerate(self.faults):
            if f.kind == "seu_reset" and f.phase in ("DEPLOYED", "WAIT", "ANTENNA") and f.module != "cdh":
                raise field_error(f"faults[{i}].module", f"no {f.module} software runs in {f.phase}")
        return self
