"""The simulated D3 spacecraft behind the flight software's interfaces (:mod:`deorbit.fsw.hardware`).

Each class implements one protocol on the simulator's state; the models are the core's (the truth orbit,
the dart attitude plant, the boom deployers, the C_b map of the booms) through ``deorbit._native``. The flight
software reaches them only through the protocols. The battery is energy bookkeeping on the loads the flight
software switches (docs/mission.md, "Power").
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from deorbit.fsw.hardware import BOOM_COUNT, GpsFix, GroundCommand, Load, MotorDrive, Vector3
from deorbit.sims.mission.scenario import PowerSpec

WH_J = 3600.0
EMPTY_VOLTAGE_V = 6.0
FULL_VOLTAGE_V = 8.2
"""Two Li-ion cells in series: the open-circuit voltage taken linear in the charge between these."""
ORBIT_RATE_RAD_S = 1.1e-3
"""What the gyro reads once the dart flies passively, velocity-aligned (about one turn per orbit)."""
_DRIVE_COMMAND = {MotorDrive.OFF: "off", MotorDrive.DEPLOY: "deploy", MotorDrive.RETRACT: "retract"}


class MissionClock:
    def __init__(self) -> None:
        self.now_s = 0.0

    def met_s(self) -> float:
        return self.now_s


class SimBattery:
    """Charge bookkeeping: the surplus of generation over load charges (times the charge efficiency), a
    deficit drains (over the discharge efficiency); the charge stays within [0, capacity]."""

    def __init__(self, spec: PowerSpec) -> None:
        self.spec = spec
        self.capacity_J = spec.capacity_Wh * WH_J
        self.energy_J = spec.initial_soc * self.capacity_J
        self.unmet_J = 0.0

    def state_of_charge(self) -> float:
        return self.energy_J / self.capacity_J

    def voltage_V(self) -> float:
        return EMPTY_VOLTAGE_V + (FULL_VOLTAGE_V - EMPTY_VOLTAGE_V) * self.state_of_charge()

    def generation_W(self) -> float:
        return self.spec.orbit_average_generation_W

    def integrate(self, dt_s: float, load_W: float, powered: bool) -> None:
        net = (self.generation_W() if powered else 0.0) - (load_W if powered else 0.0)
        change = net * self.spec.charge_efficiency if net > 0.0 else net / self.spec.discharge_efficiency
        self.energy_J += change * dt_s
        if self.energy_J < 0.0:
            self.unmet_J += -self.energy_J
            self.energy_J = 0.0
        self.energy_J = min(self.energy_J, self.capacity_J)


class SimInhibits:
    def __init__(self, clock: MissionClock, release_s: float) -> None:
        self.clock, self.release_s = clock, release_s

    def released(self) -> bool:
        return self.clock.now_s >= self.release_s


class SimAntenna:
    def __init__(self, clock: MissionClock, deploy_s: float, works: bool = True) -> None:
        self.clock, self.deploy_s, self.works = clock, deploy_s, works
        self.fired_s: float | None = None
        self.fires = 0

    def deploy(self) -> None:
        self.fires += 1
        if self.fired_s is None:
            self.fired_s = self.clock.now_s

    def deployed(self) -> bool:
        return self.works and self.fired_s is not None and self.clock.now_s >= self.fired_s + self.deploy_s


@dataclass
class SimRadio:
    """The beacon and downlink go nowhere but into counters; ground telecommands reach the router
    directly (:class:`~deorbit.sims.mission.sim.MissionSimulation`), so the ConOps uplink queue is empty."""

    beacons: int = 0
    downlinks: int = 0
    last_beacon: Mapping[str, object] = field(default_factory=dict)

    def beacon(self, payload: Mapping[str, object]) -> None:
        self.beacons += 1
        self.last_beacon = dict(payload)

    def downlink(self, payload: Mapping[str, object]) -> None:
        self.downlinks += 1

    def poll_uplink(self) -> Sequence[GroundCommand]:
        return ()


class SimAttitude:
    """Ideal gyro and magnetometer of the dart plant while it is simulated (deployment to the end of boom
    deployment); afterwards the dart is taken as passively velocity-aligned (docs/mission.md)."""

    def __init__(self, plant: Any | None) -> None:
        self.plant = plant
        self.rate: Vector3 = (0.0, 0.0, 0.0)
        self.field: Vector3 = (0.0, 0.0, 0.0)
        if plant is not None:
            _, self.rate, self.field, _ = plant.sample()

    def body_rate_rad_s(self) -> Vector3:
        return self.rate

    def field_body_T(self) -> Vector3:
        return self.field

    def passive(self) -> None:
        self.plant = None
        self.rate = (0.0, 0.0, ORBIT_RATE_RAD_S)


class SimTorquers:
    def __init__(self, max_dipole_A_m2: float) -> None:
        self.max = max_dipole_A_m2
        self.dipole: Vector3 = (0.0, 0.0, 0.0)
        self.enabled = False
        self.on_time_s = [0.0, 0.0, 0.0]

    def command_dipole_A_m2(self, dipole_body_A_m2: Vector3) -> None:
        self.dipole = tuple(float(x) for x in dipole_body_A_m2)  # type: ignore[assignment]

    def applied(self) -> Vector3:
        return self.dipole if self.enabled else (0.0, 0.0, 0.0)

    def duty(self) -> float:
        """Fraction of full dipole, averaged over the three axes."""
        return sum(min(abs(m) / self.max, 1.0) for m in self.applied()) / 3.0


class SimMotors:
    """:class:`~deorbit.fsw.hardware.DeployerMotors` of the four core deployers: the controller's drive is
    held over the next step (nothing moves while the motor power switch is off); readings are the latest
    step's telemetry."""

    def __init__(self, deployers: list[Any]) -> None:
        self.deployers = deployers
        self.drive = [MotorDrive.OFF] * len(deployers)
        self.telemetry: list[Any] = [None] * len(deployers)
        self.powered = False
        self.energy_J = 0.0

    def set_drive(self, boom: int, drive: MotorDrive) -> None:
        self.drive[boom] = drive

    def motor_current_A(self, boom: int) -> float:
        t = self.telemetry[boom]
        return 0.0 if t is None else t.current_A

    def encoder_counts(self, boom: int) -> int:
        t = self.telemetry[boom]
        return 0 if t is None else t.counts

    def encoder_direction(self, boom: int) -> int:
        t = self.telemetry[boom]
        return 0 if t is None else t.direction

    def running(self) -> bool:
        return self.powered and any(d is not MotorDrive.OFF for d in self.drive)

    def step(self, dt_s: float, idle_too: bool = True) -> None:
        """Steps the deployers whose motor is driven (and, once more, those just switched off, so that their
        readings show the motor at rest); with ``idle_too`` every deployer."""
        for i, dep in enumerate(self.deployers):
            drive = self.drive[i] if self.powered else MotorDrive.OFF
            t = self.telemetry[i]
            if not idle_too and drive is MotorDrive.OFF and t is not None and t.current_A == 0.0:
                continue
            self.telemetry[i] = dep.step(dt_s, _DRIVE_COMMAND[drive])
            self.energy_J += self.telemetry[i].power_W * dt_s

    def lengths_m(self) -> list[float]:
        return [d.length_m for d in self.deployers]


class SimGps:
    """A fix of the truth (the core's GPS noise) once per step, only while the GPS is switched on."""

    def __init__(self, orbit: Any, clock: MissionClock) -> None:
        self.orbit, self.clock = orbit, clock
        self.enabled = False
        self._fix: GpsFix | None = None
        self._fix_t: float | None = None
        self.last_fix: GpsFix | None = None

    def fix(self) -> GpsFix | None:
        if not self.enabled:
            return None
        if self._fix_t != self.clock.now_s:
            r, v = self.orbit.gps()
            self._fix, self._fix_t = GpsFix(self.clock.now_s, r, v), self.clock.now_s
            self.last_fix = self._fix
        return self._fix


class SimOrbitEstimate:
    """The onboard mean semi-major axis (the core's one-orbit average of the guidance model) of the latest
    GPS fix, recomputed every ``update_s``; it coasts on the last value while the GPS is off."""

    def __init__(self, orbit: Any, gps: SimGps, update_s: float, cb_now: Any) -> None:
        self.orbit, self.gps, self.update_s, self.cb_now = orbit, gps, update_s, cb_now
        self.value: float | None = None
        self._at: float | None = None

    def semi_major_axis_m(self) -> float | None:
        fix = self.gps.fix()
        if fix is not None and (self._at is None or fix.time_s - self._at >= self.update_s):
            self.value = self.orbit.mean_sma_m(fix.time_s, fix.r_gcrf_m, fix.v_gcrf_m_s, self.cb_now())
            self._at = fix.time_s
        return self.value

    def refresh_soon(self) -> None:
        """Recompute at the next read (close to the targeting horizon or re-entry)."""
        self._at = None


class SimPowerSwitches:
    def __init__(self, torquers: SimTorquers, motors: SimMotors, gps: SimGps) -> None:
        self.torquers, self.motors, self.gps = torquers, motors, gps
        self.enabled: dict[Load, bool] = {load: False for load in Load}

    def set_enabled(self, load: Load, enabled: bool) -> None:
        self.enabled[load] = bool(enabled)
        if load is Load.TORQUERS:
            self.torquers.enabled = bool(enabled)
        elif load is Load.BOOM_MOTORS:
            # without the supply no motor turns, whatever its H-bridge applies; nothing tells the deployer
            # controller (the flight software stops the motors before it switches their supply off)
            self.motors.powered = bool(enabled)
        elif load is Load.GPS:
            self.gps.enabled = bool(enabled)


def lengths_tuple(lengths: Sequence[float]) -> tuple[float, float, float, float]:
    out = tuple(float(x) for x in lengths)
    if len(out) != BOOM_COUNT or not all(math.isfinite(x) for x in out):
        raise ValueError(f"four finite boom lengths needed, got {lengths!r}")
    return out  # type: ignore[return-value]
