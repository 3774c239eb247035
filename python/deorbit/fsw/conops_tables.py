"""The data of the D3 concept of operations (D3 paper §8.1, Fig 21): what :mod:`deorbit.fsw.conops` runs.

The phases, operating modes, SAFE reasons and faults; the thresholds (:class:`ConopsConfig`); and the tables
the state machine reads: modules and loads per phase, load shedding, the operating-mode profiles, the ground
commands allowed per mode and phase (:data:`COMMAND_RULES`), the fault reactions and the transition rows (:data:`TRANSITIONS`, whose guards read the machine's state). No machine
logic lives here. Import these names from :mod:`deorbit.fsw.conops`, which re-exports them. Stdlib only.
"""

from __future__ import annotations

import enum
import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

from deorbit.fsw.commands import (
    ChangeMode,
    Command,
    FollowGuidance,
    ManualBoomProfile,
    RequestTelemetry,
    ResetMicrocontroller,
    SetDeorbitTarget,
    SoftwareChunk,
    UpdateBdotGain,
    UpdateLqrWeights,
    UploadSpaceWeather,
)
from deorbit.fsw.hardware import (
    BoomFault,
    BoomStatus,
    DetumbleLaw,
    GuidanceService,
    Load,
    TrackingService,
    Vector3,
)

if TYPE_CHECKING:
    from deorbit.fsw.conops import ConopsMachine


MINUTE_S = 60.0
HOUR_S = 3600.0
DAY_S = 86400.0
RPM_RAD_S = 2.0 * math.pi / MINUTE_S
EARTH_EQUATORIAL_RADIUS_M = 6378137.0
DEORBIT_ALTITUDE_M = 120e3
"""The de-orbit altitude of the P2 guidance (its re-entry point is the 120 km crossing)."""
BOOM_FULL_LENGTH_M = 3.7
"""Full deployment of one D3 boom (D3 paper §2)."""
BOOM_QUANTUM_M = 0.02
"""Deployment repeatability: commands smaller than this are not sent."""
ZERO_DIPOLE_A_M2: Vector3 = (0.0, 0.0, 0.0)


class Phase(enum.Enum):
    DEPLOYED = "deployed"
    WAIT = "wait"
    ANTENNA = "antenna"
    BEACON = "beacon"
    DETUMBLE = "detumble"
    BOOM_DEPLOY = "boom_deploy"
    MAX_DRAG_DECAY = "max_drag_decay"
    GUIDANCE = "guidance"
    TRACKING = "tracking"
    REENTRY = "reentry"
    SAFE = "safe"


class OperatingMode(enum.Enum):
    NORMAL = "normal"
    DEBUG = "debug"
    BARE_BONES = "bare_bones"


class SafeReason(enum.Enum):
    BATTERY = "battery"
    FAULT = "fault"
    GUIDANCE_FAILED = "guidance_failed"
    RESET_LOOP = "reset_loop"
    GROUND = "ground"


class Fault(enum.Enum):
    BOOM_JAM = "boom_jam"
    BOOM_ENCODER_CONTACT_LOST = "boom_encoder_contact_lost"
    BOOM_ENCODER_DEAD = "boom_encoder_dead"
    BOOM_CHANNEL_MISMATCH = "boom_channel_mismatch"
    TOO_FEW_BOOMS = "too_few_booms"
    BATTERY_LOW = "battery_low"
    BATTERY_CRITICAL = "battery_critical"
    UPLINK_LOST = "uplink_lost"
    GUIDANCE_FAILED = "guidance_failed"
    RESET_LOOP = "reset_loop"
    MODULE_ERROR = "module_error"


@dataclass(frozen=True)
class ConopsConfig:
    """Thresholds of the concept of operations (our choices where the paper gives none)."""

    guidance_start_sma_m: float
    """Targeting horizon: the semi-major axis just high enough to reach any latitude below the inclination."""
    reentry_altitude_m: float = DEORBIT_ALTITUDE_M
    """REENTRY (tracking stops) at this geodetic altitude of the GPS fix: the guidance's de-orbit altitude."""
    reentry_sma_m: float = EARTH_EQUATORIAL_RADIUS_M + DEORBIT_ALTITUDE_M
    """Without a GPS fix only: REENTRY at this semi-major axis. Below about 130 km the osculating value falls
    much faster than the altitude (it reads about 80 km above the equatorial radius at a 120 km crossing), so
    this fallback stops early; it is there for a spacecraft whose GPS is off or silent."""
    fix_max_age_s: float = 10 * MINUTE_S
    """A GPS fix older than this is no fix (re-entry then falls back on the semi-major axis)."""
    post_deploy_wait_s: float = 30 * MINUTE_S
    antenna_min_soc: float = 0.50
    antenna_retry_s: float = 10 * MINUTE_S
    antenna_max_attempts: int = 5
    beacon_period_s: float = MINUTE_S
    detumble_min_soc: float = 0.55
    detumble_rate_rad_s: float = 1.0 * RPM_RAD_S
    rate_dwell_s: float = 5 * MINUTE_S
    boom_min_soc: float = 0.60
    boom_full_length_m: float = BOOM_FULL_LENGTH_M
    boom_length_tolerance_m: float = BOOM_QUANTUM_M
    settle_rate_rad_s: float = 0.01
    settle_s: float = 30 * MINUTE_S
    stall_current_A: float = 0.4
    motor_rest_current_A: float = 0.02
    """A motor reading below this (a sixth of the 0.12 A running current) is at rest: its supply may go off."""
    min_healthy_booms: int = 2
    guidance_retry_s: float = 5 * MINUTE_S
    guidance_backoff: float = 2.0
    guidance_max_attempts: int = 4
    guidance_refresh_s: float = DAY_S
    shed_below_soc: float = 0.50
    restore_above_soc: float = 0.60
    safe_below_soc: float = 0.30
    safe_below_voltage_V: float = 6.6
    safe_exit_soc: float = 0.65
    safe_hold_s: float = DAY_S
    uplink_lost_s: float = 7 * DAY_S
    reset_loop_max: int = 3
    reset_loop_window_s: float = 10 * MINUTE_S


@dataclass(frozen=True)
class Snapshot:
    """The inputs of one step, sampled once so that every guard of that step sees the same values."""

    now_s: float
    soc: float
    voltage_V: float
    inhibits_released: bool
    antenna_deployed: bool
    rate_rad_s: float
    sma_m: float | None
    booms: tuple[BoomStatus, ...]
    altitude_m: float | None = None
    """Geodetic (WGS-84) altitude of a recent, plausible GPS fix; None without one."""


@dataclass
class Services:
    """The software services the machine calls (onboard guidance, tracking, the detumble law)."""

    guidance: GuidanceService
    tracking: TrackingService
    detumble: DetumbleLaw


# --- The tables ---------------------------------------------------------------------------------------

PRE_BEACON_PHASES = (Phase.DEPLOYED, Phase.WAIT, Phase.ANTENNA)
ACTIVE_PHASES = (Phase.BEACON, Phase.DETUMBLE, Phase.BOOM_DEPLOY, Phase.MAX_DRAG_DECAY, Phase.GUIDANCE,
                 Phase.TRACKING)
"""Phases from which SAFE (and, with SAFE, re-entry) can be entered by the transition table."""
DEPLOYER_PHASES = frozenset({Phase.BOOM_DEPLOY, Phase.MAX_DRAG_DECAY, Phase.GUIDANCE, Phase.TRACKING,
                             Phase.SAFE, Phase.REENTRY})
"""Phases in which boom deployer status is watched for faults."""

PHASE_MODULES: dict[Phase, frozenset[str]] = {
    Phase.DEPLOYED: frozenset(), Phase.WAIT: frozenset(), Phase.ANTENNA: frozenset(),
    Phase.BEACON: frozenset({"comms"}),
    Phase.DETUMBLE: frozenset({"comms", "attitude"}),
    Phase.BOOM_DEPLOY: frozenset({"comms", "attitude", "deployer"}),
    Phase.MAX_DRAG_DECAY: frozenset({"comms"}),
    Phase.GUIDANCE: frozenset({"comms", "guidance"}),
    Phase.TRACKING: frozenset({"comms", "tracking", "deployer"}),
    Phase.REENTRY: frozenset({"comms"}),
    Phase.SAFE: frozenset({"comms"}),
}
"""Modules (besides ``cdh``, always on) that run, and so must send heartbeats, in each phase."""
GNC_MODULES = frozenset({"attitude", "deployer", "guidance", "tracking"})

_G, _D, _T, _B = Load.GPS, Load.DOWNLINK, Load.TORQUERS, Load.BOOM_MOTORS
LOADS_WANTED: dict[Phase, frozenset[Load]] = {
    Phase.DEPLOYED: frozenset(), Phase.WAIT: frozenset(), Phase.ANTENNA: frozenset(),
    Phase.BEACON: frozenset({_G, _D}),
    Phase.DETUMBLE: frozenset({_G, _D, _T}),
    Phase.BOOM_DEPLOY: frozenset({_G, _D, _T, _B}),
    Phase.MAX_DRAG_DECAY: frozenset({_G, _D}),
    Phase.GUIDANCE: frozenset({_G, _D}),
    Phase.TRACKING: frozenset({_G, _D, _B}),
    Phase.REENTRY: frozenset({_G, _D}),
    Phase.SAFE: frozenset(),
}
"""Loads each phase switches on (the beacon and the computer are always on)."""
LOADS_SHED: dict[Phase, frozenset[Load]] = {
    Phase.BEACON: frozenset({_G, _D}),
    Phase.DETUMBLE: frozenset({_G, _D}),
    Phase.BOOM_DEPLOY: frozenset({_G, _D}),
    Phase.MAX_DRAG_DECAY: frozenset({_G, _D}),
    Phase.GUIDANCE: frozenset({_D}),
    Phase.TRACKING: frozenset({_D}),
}
"""Loads shed while the battery is low (below ``shed_below_soc`` until above ``restore_above_soc``)."""


@dataclass(frozen=True)
class ModeProfile:
    runs_gnc: bool
    """Attitude, deployer, guidance and tracking software runs."""
    autonomous: bool
    """Non-protective transitions fire on their own (otherwise only the ground moves the phase on)."""
    allowed_loads: frozenset[Load]
    diagnostics: bool
    """Extra diagnostic downlink every step."""


MODE_PROFILES: dict[OperatingMode, ModeProfile] = {
    OperatingMode.NORMAL: ModeProfile(True, True, frozenset(Load), False),
    OperatingMode.DEBUG: ModeProfile(True, False, frozenset(Load), True),
    OperatingMode.BARE_BONES: ModeProfile(False, False, frozenset(), False),
}


@dataclass(frozen=True)
class CommandRule:
    """Where a ground command may run: in these operating modes *and* these phases (else refused)."""

    modes: frozenset[OperatingMode]
    phases: frozenset[Phase]
    why: str
    """One line for the operator documentation."""


ALL_MODES = frozenset(OperatingMode)
ALL_PHASES = frozenset(Phase)
GNC_MODES = frozenset({OperatingMode.NORMAL, OperatingMode.DEBUG})
"""Modes in which the GNC software runs (:data:`MODE_PROFILES`); bare-bones takes no GNC commands."""
MAINTENANCE_MODES = frozenset({OperatingMode.DEBUG, OperatingMode.BARE_BONES})
"""Modes in which the phase does not advance on its own, so nothing autonomous runs over a change."""
BOOM_PHASES = frozenset({Phase.BOOM_DEPLOY, Phase.MAX_DRAG_DECAY, Phase.GUIDANCE, Phase.TRACKING, Phase.SAFE})
"""Phases in which the booms may be driven: from boom deployment on (detumbled), SAFE included so that
the ground can work on a boom fault, re-entry excluded."""
DRAG_CONTROL_PHASES = frozenset({Phase.MAX_DRAG_DECAY, Phase.GUIDANCE, Phase.TRACKING})
"""Phases in which a drag profile can be flown: booms out, not SAFE, not re-entering."""
BEFORE_REENTRY = ALL_PHASES - {Phase.REENTRY}

COMMAND_RULES: dict[type[Command], CommandRule] = {
    ResetMicrocontroller: CommandRule(ALL_MODES, ALL_PHASES, "recovery: always allowed"),
    ChangeMode: CommandRule(ALL_MODES, ALL_PHASES, "recovery: always allowed"),
    RequestTelemetry: CommandRule(ALL_MODES, ALL_PHASES, "recovery: always allowed"),
    SoftwareChunk: CommandRule(MAINTENANCE_MODES, BEFORE_REENTRY,
                               "software is replaced only while nothing runs autonomously"),
    UploadSpaceWeather: CommandRule(ALL_MODES, BEFORE_REENTRY, "data for the density forecast, harmless"),
    SetDeorbitTarget: CommandRule(GNC_MODES, BEFORE_REENTRY, "guidance input; no guidance in bare-bones"),
    FollowGuidance: CommandRule(GNC_MODES, DRAG_CONTROL_PHASES, "needs the booms out and the tracker running"),
    ManualBoomProfile: CommandRule(GNC_MODES, BOOM_PHASES, "no boom motion before the booms may be deployed"),
    UpdateBdotGain: CommandRule(GNC_MODES, BEFORE_REENTRY, "GNC parameter; no GNC in bare-bones"),
    UpdateLqrWeights: CommandRule(GNC_MODES, BEFORE_REENTRY, "GNC parameter; no GNC in bare-bones"),
}
"""The ground commands allowed in each operating mode and phase (a command with no row is refused).
The recovery commands (:data:`~deorbit.fsw.commands.RECOVERY_COMMANDS`) are allowed everywhere."""


@dataclass(frozen=True)
class Reaction:
    detected_by: str
    stop_boom: bool
    exclude_boom: bool
    go_safe: bool
    action: str


FAULT_REACTIONS: dict[Fault, Reaction] = {
    Fault.BOOM_JAM: Reaction("deployer flag or motor current above the stall level", True, True, False,
                             "stop that boom, exclude it, continue with the others"),
    Fault.BOOM_ENCODER_CONTACT_LOST: Reaction("deployer flag (motor runs without encoder counts)", True, True,
                                              False, "stop that boom before the hard stop, exclude it, continue"),
    Fault.BOOM_ENCODER_DEAD: Reaction("deployer flag (no encoder signal)", False, False, False,
                                      "keep the boom; its length is the controller's run-time estimate"),
    Fault.BOOM_CHANNEL_MISMATCH: Reaction("deployer flag (reported vs commanded direction)", True, True, True,
                                          "stop and exclude that boom; SAFE until the ground looks at it"),
    Fault.TOO_FEW_BOOMS: Reaction("fewer healthy booms than min_healthy_booms", False, False, True,
                                  "SAFE: the drag profile cannot be flown"),
    Fault.BATTERY_LOW: Reaction("state of charge below shed_below_soc", False, False, False,
                                "shed the phase's loads until above restore_above_soc"),
    Fault.BATTERY_CRITICAL: Reaction("charge below safe_below_soc or voltage below safe_below_voltage_V",
                                     False, False, True, "SAFE until charge is above safe_exit_soc"),
    Fault.UPLINK_LOST: Reaction("no ground command for uplink_lost_s", False, False, False,
                                "continue autonomously: back to the normal operating mode"),
    Fault.GUIDANCE_FAILED: Reaction("guidance_max_attempts failures with backoff", False, False, True,
                                    "SAFE if no earlier profile exists, else keep tracking the old one"),
    Fault.RESET_LOOP: Reaction("more than reset_loop_max resets within reset_loop_window_s", False, False, True,
                               "SAFE for safe_hold_s"),
    Fault.MODULE_ERROR: Reaction("a software module raised an error", False, False, False,
                                 "log it; no heartbeat, so a repeat makes the watchdog reset"),
}
"""What the software does about each failure it can see (its share of D3 paper Table 3)."""
BOOM_FLAG_FAULTS: dict[BoomFault, Fault] = {
    BoomFault.JAM: Fault.BOOM_JAM,
    BoomFault.ENCODER_CONTACT_LOST: Fault.BOOM_ENCODER_CONTACT_LOST,
    BoomFault.ENCODER_DEAD: Fault.BOOM_ENCODER_DEAD,
    BoomFault.CHANNEL_MISMATCH: Fault.BOOM_CHANNEL_MISMATCH,
}

Guard = Callable[["ConopsMachine", Snapshot], bool]


@dataclass(frozen=True)
class Transition:
    sources: tuple[Phase, ...]
    target: Phase | None
    """None: back to the phase SAFE interrupted."""
    guard: Guard
    label: str
    """Short guard text for the diagram."""
    cause: str
    protective: bool = False
    safe_reason: SafeReason | None = None


def _battery_critical(m: ConopsMachine, x: Snapshot) -> bool:
    return x.soc < m.config.safe_below_soc or x.voltage_V < m.config.safe_below_voltage_V


def _attempts_exhausted(m: ConopsMachine, x: Snapshot) -> bool:
    return m.state.guidance_attempts >= m.config.guidance_max_attempts


def _safe_recovered(m: ConopsMachine, x: Snapshot, battery: bool) -> bool:
    if (m.state.safe_reason == SafeReason.BATTERY.name) != battery or x.soc < m.config.safe_exit_soc:
        return False
    return battery or x.now_s - m.state.phase_entered_s >= m.config.safe_hold_s


def _reentry_by_altitude(m: ConopsMachine, x: Snapshot) -> bool:
    return x.altitude_m is not None and x.altitude_m <= m.config.reentry_altitude_m


def _reentry_by_sma(m: ConopsMachine, x: Snapshot) -> bool:
    return x.altitude_m is None and x.sma_m is not None and x.sma_m <= m.config.reentry_sma_m


TRANSITIONS: tuple[Transition, ...] = (
    Transition((*ACTIVE_PHASES, Phase.SAFE), Phase.REENTRY, _reentry_by_altitude, "GPS altitude at re-entry",
               "re-entry: GPS altitude at the de-orbit altitude", protective=True),
    Transition((*ACTIVE_PHASES, Phase.SAFE), Phase.REENTRY, _reentry_by_sma, "no fix: SMA at re-entry",
               "re-entry: no GPS fix, semi-major axis below the re-entry level", protective=True),
    Transition(ACTIVE_PHASES, Phase.SAFE, _battery_critical, "battery critical",
               "battery critical (charge or voltage)", protective=True, safe_reason=SafeReason.BATTERY),
    Transition(ACTIVE_PHASES, Phase.SAFE, lambda m, x: m.safe_request is not None, "fault reaction",
               "fault reaction requests SAFE", protective=True, safe_reason=SafeReason.FAULT),
    Transition((Phase.GUIDANCE,), Phase.SAFE, lambda m, x: _attempts_exhausted(m, x) and m.state.guidance_profile_id == 0,
               "generation failed, no profile", "guidance generation failed after retries", protective=True,
               safe_reason=SafeReason.GUIDANCE_FAILED),
    Transition((Phase.DEPLOYED,), Phase.WAIT, lambda m, x: x.inhibits_released, "inhibits released",
               "inhibit switches released: power on, charging"),
    Transition((Phase.WAIT,), Phase.ANTENNA,
               lambda m, x: x.now_s - (m.state.power_on_s or 0.0) >= m.config.post_deploy_wait_s,
               "wait over", "mandatory post-deployment wait over"),
    Transition((Phase.ANTENNA,), Phase.BEACON, lambda m, x: x.antenna_deployed, "antennas deployed",
               "antennas deployed"),
    Transition((Phase.ANTENNA,), Phase.BEACON,
               lambda m, x: m.state.antenna_attempts >= m.config.antenna_max_attempts,
               "deployment unconfirmed", "antenna deployment unconfirmed after the last attempt: beacon anyway"),
    Transition((Phase.BEACON,), Phase.DETUMBLE,
               lambda m, x: m.state.beacon_seq > 0 and x.soc >= m.config.detumble_min_soc,
               "beacon on, power for detumble", "beacon on and power sufficient for detumble"),
    Transition((Phase.DETUMBLE,), Phase.BOOM_DEPLOY,
               lambda m, x: m.rate_ok_since_s is not None and x.now_s - m.rate_ok_since_s >= m.config.rate_dwell_s,
               "rate safe for booms", "rate below the boom-deployment threshold"),
    Transition((Phase.BOOM_DEPLOY,), Phase.MAX_DRAG_DECAY,
               lambda m, x: m.state.booms_at_length_s is not None
               and x.now_s - m.state.booms_at_length_s >= m.config.settle_s
               and x.rate_rad_s < m.config.settle_rate_rad_s,
               "booms out, attitude settled", "booms deployed and attitude settled: torquers off"),
    Transition((Phase.MAX_DRAG_DECAY,), Phase.GUIDANCE,
               lambda m, x: x.sma_m is not None and x.sma_m <= m.config.guidance_start_sma_m,
               "SMA at targeting horizon", "semi-major axis at the targeting horizon"),
    Transition((Phase.GUIDANCE,), Phase.TRACKING, lambda m, x: m.guidance_ok, "guidance generated",
               "guidance generated"),
    Transition((Phase.GUIDANCE,), Phase.TRACKING, _attempts_exhausted, "refresh failed",
               "guidance refresh failed: keep tracking the previous profile"),
    Transition((Phase.TRACKING,), Phase.GUIDANCE,
               lambda m, x: m.state.refresh_requested or x.now_s >= (m.state.next_refresh_s or math.inf),
               "refresh due", "guidance refresh (schedule or ground request)"),
    Transition((Phase.SAFE,), None, lambda m, x: _safe_recovered(m, x, battery=True), "battery recovered",
               "battery recovered: resume"),
    Transition((Phase.SAFE,), None, lambda m, x: _safe_recovered(m, x, battery=False), "hold time over",
               "SAFE hold time over with power: resume autonomously"),
)
"""The transitions of Fig 21 plus SAFE and re-entry; evaluated in this order, the first match fires."""
