"""What the flight software can read and command, as interfaces (``typing.Protocol``) only.

The concept-of-operations state machine (:mod:`deorbit.fsw.conops`) never touches a device directly: a
simulator, a hardware-in-the-loop driver or a test fake implements these protocols. Everything here is
stdlib-only so that the flight software imports without numpy or the native core.

Units are in the names (SI): ``_s`` mission elapsed seconds, ``_V``, ``_A``, ``_m``, ``_m_s``, ``_rad_s``,
``_T``, ``_A_m2``. State of charge is a fraction in [0, 1].
"""

from __future__ import annotations

import enum
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Protocol

Vector3 = tuple[float, float, float]

BOOM_COUNT = 4
"""The D3 device has four tape-spring booms (D3 paper §2)."""


class BoomFault(enum.IntFlag):
    """Fault flags a boom deployer can report (the software-detectable rows of D3 paper Table 3)."""

    NONE = 0
    JAM = enum.auto()
    """Stalled motor: current spike while commanded (jammed deployer or failed motor)."""
    ENCODER_CONTACT_LOST = enum.auto()
    """Motor running without encoder counts: the boom slipped off its encoder wheel."""
    ENCODER_DEAD = enum.auto()
    """No encoder signal at all: the length can only be estimated from motor run time."""
    CHANNEL_MISMATCH = enum.auto()
    """Reported direction disagrees with the commanded one: one encoder channel has died."""


@dataclass(frozen=True)
class BoomStatus:
    """One boom deployer as its controller reports it."""

    commanded_length_m: float
    reported_length_m: float
    motor_current_A: float
    faults: BoomFault = BoomFault.NONE


@dataclass(frozen=True)
class GpsFix:
    """A GPS navigation solution (inertial position and velocity)."""

    time_s: float
    r_gcrf_m: Vector3
    v_gcrf_m_s: Vector3


class Load(enum.Enum):
    """Switchable power loads the software may shed (the beacon and the computer itself are never shed)."""

    GPS = "gps"
    TORQUERS = "torquers"
    BOOM_MOTORS = "boom_motors"
    DOWNLINK = "downlink"
    """Telemetry dumps and debug diagnostics beyond the basic beacon."""


class CommandKind(enum.Enum):
    """Ground commands the state machine acts on (decoded by the command router before they get here)."""

    FORCE_PHASE = "force_phase"
    """args: ``phase`` (a phase name)."""
    SET_OPERATING_MODE = "set_operating_mode"
    """args: ``mode`` (``normal``, ``debug`` or ``bare_bones``)."""
    EXIT_SAFE = "exit_safe"
    REFRESH_GUIDANCE = "refresh_guidance"
    SET_TARGET = "set_target"
    """args: ``latitude_deg``, ``longitude_deg``."""


@dataclass(frozen=True)
class GroundCommand:
    """One decoded telecommand, as the radio's uplink queue hands it over."""

    kind: CommandKind
    args: Mapping[str, object] = field(default_factory=dict)


# --- Devices ------------------------------------------------------------------------------------------


class Clock(Protocol):
    """The time source of the loop that drives the software (it calls ``ConopsMachine.step(clock.met_s())``)."""

    def met_s(self) -> float:
        """Mission elapsed time since power-on (s)."""
        ...


class Battery(Protocol):
    def state_of_charge(self) -> float:
        """State of charge as a fraction in [0, 1]."""
        ...

    def voltage_V(self) -> float: ...


class InhibitSwitches(Protocol):
    def released(self) -> bool:
        """True once the deployment (inhibit) switches have released, i.e. the satellite is powered."""
        ...


class AntennaDeployer(Protocol):
    def deploy(self) -> None:
        """Fires the antenna release once (burn wire); safe to repeat."""
        ...

    def deployed(self) -> bool:
        """The deployed-sensor reading."""
        ...


class Radio(Protocol):
    def beacon(self, payload: Mapping[str, object]) -> None:
        """Sends the basic health beacon."""
        ...

    def downlink(self, payload: Mapping[str, object]) -> None:
        """Queues a telemetry record for the next pass."""
        ...

    def poll_uplink(self) -> Sequence[GroundCommand]:
        """Returns (and removes) the commands received since the last poll, oldest first."""
        ...


class AttitudeSensors(Protocol):
    def body_rate_rad_s(self) -> Vector3:
        """Gyro angular rate in the body frame."""
        ...

    def field_body_T(self) -> Vector3:
        """Magnetometer reading in the body frame."""
        ...


class Torquers(Protocol):
    def command_dipole_A_m2(self, dipole_body_A_m2: Vector3) -> None: ...


class BoomDeployers(Protocol):
    def command_length_m(self, boom: int, length_m: float) -> None:
        """Drives boom ``boom`` (0..3) towards ``length_m``."""
        ...

    def stop(self, boom: int) -> None:
        """Stops the motor of boom ``boom`` where it is."""
        ...

    def status(self, boom: int) -> BoomStatus: ...


class MotorDrive(enum.IntEnum):
    """What a deployer's H-bridge applies to its motor (the value is the sign of the boom motion)."""

    OFF = 0
    DEPLOY = 1
    RETRACT = -1


class DeployerMotors(Protocol):
    """The D3 board's motor H-bridges, motor-current sense and encoder counters, one channel per boom.

    :class:`deorbit.fsw.deployer.DeployerController` closes the length loop on these and offers
    :class:`BoomDeployers` to the state machine."""

    def set_drive(self, boom: int, drive: MotorDrive) -> None:
        """Applies the supply to boom ``boom``'s motor in one direction, or switches it off."""
        ...

    def motor_current_A(self, boom: int) -> float:
        """Measured motor current (sign of the drive)."""
        ...

    def encoder_counts(self, boom: int) -> int:
        """The encoder counter (signed: deploying counts up)."""
        ...

    def encoder_direction(self, boom: int) -> int:
        """Direction bit of the latest count: +1 deploying, -1 retracting, 0 before the first count."""
        ...


class Gps(Protocol):
    def fix(self) -> GpsFix | None:
        """The latest solution, or None without one."""
        ...


class OrbitEstimate(Protocol):
    def semi_major_axis_m(self) -> float | None:
        """Mean semi-major axis of the navigation estimate, or None before the first estimate."""
        ...


class PowerSwitches(Protocol):
    def set_enabled(self, load: Load, enabled: bool) -> None: ...


@dataclass
class Hardware:
    """Every device interface the state machine uses, bundled for injection."""

    clock: Clock
    battery: Battery
    inhibits: InhibitSwitches
    antenna: AntennaDeployer
    radio: Radio
    attitude: AttitudeSensors
    torquers: Torquers
    booms: BoomDeployers
    gps: Gps
    orbit: OrbitEstimate
    power: PowerSwitches


# --- Software services the state machine calls --------------------------------------------------------


@dataclass(frozen=True)
class GuidanceRequest:
    """What onboard guidance generation is asked for; ``profile_id`` is assigned by the state machine."""

    profile_id: int
    met_s: float
    semi_major_axis_m: float | None
    target_latitude_deg: float | None
    target_longitude_deg: float | None
    fix: GpsFix | None


@dataclass(frozen=True)
class GuidanceResult:
    ok: bool
    reason: str = ""


class GuidanceService(Protocol):
    def generate(self, request: GuidanceRequest) -> GuidanceResult:
        """Generates (and stores under ``request.profile_id``) a drag profile and its trajectory."""
        ...


class TrackingService(Protocol):
    def start(self, profile_id: int, met_s: float) -> None:
        """Starts (or, after a reset, resumes) tracking the stored guidance ``profile_id``."""
        ...

    def boom_lengths_m(self, met_s: float) -> Sequence[float]:
        """The boom lengths the tracker wants now, one per boom."""
        ...


class DetumbleLaw(Protocol):
    def dipole_A_m2(self, field_body_T: Vector3, met_s: float) -> Vector3:
        """Torquer dipole for the latest magnetometer sample (B-dot or any other damping law)."""
        ...


class RetainedStore(Protocol):
    """Persistent storage of the retained-state record that survives a processor reset."""

    def save(self, record: Mapping[str, object]) -> None:
        """Replaces the stored record atomically (all or nothing)."""
        ...

    def load(self) -> dict[str, object] | None:
        """The last record saved, or None when nothing was ever saved."""
        ...
