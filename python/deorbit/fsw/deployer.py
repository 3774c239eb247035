"""D3 deployer control and fault detection (Omar & Bevilacqua 2019, §2 and Table 3).

:class:`DeployerController` closes the boom-length loop on the encoder counts of each deployer and watches
the four Table 3 failures that software can see:

=====================  ======================================================  ==============================
failure                signature (what the controller sees)                    reaction
=====================  ======================================================  ==============================
jam / motor failure    motor current above ``stall_current_A`` for             stop the motor, mark the boom
                       ``stall_debounce_s`` away from a travel end             jammed (excluded)
                       (``DEPLOYER_STALL``)
lost encoder contact   motor running (current below the stall level), no       stop before the hard stop, mark
                       count for ``no_count_timeout_s`` after counts had been  the boom (excluded)
                       seen (``ENCODER_NO_COUNTS``)
dead encoder           the same, but this encoder has never counted            keep going: the length becomes
                       (``ENCODER_DEAD``)                                      a motor run-time estimate
one encoder channel    ``mismatch_counts`` consecutive counts whose reported   stop, mark the boom (excluded)
                       direction is not the commanded one
                       (``ENCODER_DIRECTION_MISMATCH``)
=====================  ======================================================  ==============================

A stall while the boom is within ``end_stop_margin_m`` of the travel end it is driven towards is the hard
stop, not a jam: the motor stops and the length estimate snaps to that end. Every detection is kept as a
:class:`Detection` with the time it was declared and the time its symptom began, so the latency of the
detector itself is on record. The controller implements :class:`~deorbit.fsw.hardware.BoomDeployers`, so the
concept-of-operations state machine drives it like any other deployer set; it sees the motors only through
:class:`~deorbit.fsw.hardware.DeployerMotors` (stdlib only, no simulator imports).
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass, field

from deorbit.fsw.hardware import BoomFault, BoomStatus, DeployerMotors, MotorDrive
from deorbit.fsw.ids import ErrorCode

D3_BOOM_LENGTH_M = 3.7
"""The boom strips are 3.7 m long: no boom can be commanded further."""
COUNT_LENGTH_M = 2.0 * math.pi * 6.35e-3 / 12
"""Boom travel per encoder count: 12 counts per turn of a 6.35 mm radius wheel (the controller's nominal
calibration; the real wheel's rolling radius differs by a fraction of a percent)."""
NOMINAL_SPEED_M_S = 0.01
"""Boom speed assumed for the run-time length estimate (the deployer's speed at half deployment)."""

EXCLUDING = BoomFault.JAM | BoomFault.ENCODER_CONTACT_LOST | BoomFault.CHANNEL_MISMATCH
"""Faults after which a boom is stopped and never driven again (until the ground clears it)."""


@dataclass(frozen=True)
class DeployerControlConfig:
    """Detection thresholds and calibration of the deployer controller (SI; docs/models.md#d3-deployer)."""

    boom_count: int = 4
    boom_length_max_m: float = D3_BOOM_LENGTH_M
    initial_length_m: float = 0.0
    count_length_m: float = COUNT_LENGTH_M
    nominal_speed_m_s: float = NOMINAL_SPEED_M_S
    stall_current_A: float = 0.35
    """Between the running current (0.12 A at 8.2 V) and the stall current (0.50 A)."""
    stall_debounce_s: float = 0.1
    """The current must stay above the stall level this long (the start transient lasts milliseconds)."""
    no_count_timeout_s: float = 2.0
    """About six count intervals at the nominal speed (one count every 0.33 s)."""
    mismatch_counts: int = 3
    """Consecutive wrong-direction counts that declare a dead channel (1 cm of boom)."""
    end_stop_margin_m: float = 0.05

    def __post_init__(self) -> None:
        checks = {
            "boom_length_max_m": 0.0 < self.boom_length_max_m <= D3_BOOM_LENGTH_M,
            "initial_length_m": 0.0 <= self.initial_length_m <= self.boom_length_max_m,
            "count_length_m": 0.0 < self.count_length_m < 1.0,
            "nominal_speed_m_s": 0.0 < self.nominal_speed_m_s < 1.0,
            "stall_current_A": 0.0 < self.stall_current_A < 100.0,
            "stall_debounce_s": 0.0 <= self.stall_debounce_s < 60.0,
            "no_count_timeout_s": 0.0 < self.no_count_timeout_s < 3600.0,
            "mismatch_counts": self.mismatch_counts >= 1,
            "end_stop_margin_m": 0.0 <= self.end_stop_margin_m < self.boom_length_max_m,
            "boom_count": self.boom_count >= 1,
        }
        for name, ok in checks.items():
            if not (ok and math.isfinite(float(getattr(self, name)))):
                raise ValueError(f"deployer control: invalid {name} = {getattr(self, name)!r}")


class LengthSource(enum.Enum):
    ENCODER = "encoder"
    RUN_TIME = "run_time"
    """Dead encoder: the length is integrated from the motor run time at the nominal speed."""


@dataclass(frozen=True)
class Detection:
    """One fault declared by the controller."""

    boom: int
    code: ErrorCode
    flag: BoomFault
    time_s: float
    """When the fault was declared."""
    symptom_since_s: float
    """When its symptom began (the stall current rose, the last count came, the wrong counts began)."""
    reaction: str
    length_estimate_m: float


@dataclass
class _Boom:
    target_m: float
    estimate_m: float
    drive: MotorDrive = MotorDrive.OFF
    source: LengthSource = LengthSource.ENCODER
    faults: BoomFault = BoomFault.NONE
    current_A: float = 0.0
    count_offset_m: float = 0.0
    last_counts: int = 0
    ever_counted: bool = False
    move_start_s: float = 0.0
    last_count_s: float = 0.0
    stall_since_s: float | None = None
    mismatch_run: int = 0
    mismatch_since_s: float = 0.0
    run_time_from_s: float = 0.0
    run_time_from_m: float = 0.0
    motor_on_s: float = 0.0


@dataclass
class DeployerController:
    """Boom-length control and Table 3 fault detection of the D3 deployers (module docs).

    Call :meth:`update` once per control cycle with the mission time; :meth:`command_length_m`,
    :meth:`stop` and :meth:`status` are the :class:`~deorbit.fsw.hardware.BoomDeployers` interface."""

    motors: DeployerMotors
    config: DeployerControlConfig = field(default_factory=DeployerControlConfig)
    detections: list[Detection] = field(default_factory=list)
    end_stops: list[tuple[int, float]] = field(default_factory=list)
    """(boom, time) of every stall recognised as the hard stop."""

    def __post_init__(self) -> None:
        c = self.config
        self._booms = [_Boom(c.initial_length_m, c.initial_length_m) for _ in range(c.boom_count)]
        for i, b in enumerate(self._booms):
            b.last_counts = self.motors.encoder_counts(i)
            b.count_offset_m = c.initial_length_m - b.last_counts * c.count_length_m
        self._now_s = 0.0

    # --- BoomDeployers --------------------------------------------------------------------------------

    def command_length_m(self, boom: int, length_m: float) -> None:
        """Drives boom ``boom`` towards ``length_m`` (ignored for a boom excluded by a fault)."""
        b = self._boom(boom)
        lmax = self.config.boom_length_max_m
        if not (isinstance(length_m, (int, float)) and math.isfinite(length_m) and 0.0 <= length_m <= lmax):
            raise ValueError(f"length_m must be a number in [0, {lmax}] m, got {length_m!r}")
        if b.faults & EXCLUDING:
            return
        b.target_m = float(length_m)
        if abs(b.target_m - b.estimate_m) <= 0.5 * self.config.count_length_m:
            self._set_drive(boom, MotorDrive.OFF)
            return
        want = MotorDrive.DEPLOY if b.target_m > b.estimate_m else MotorDrive.RETRACT
        if want is not b.drive:
            self._start(boom, want)

    def stop(self, boom: int) -> None:
        b = self._boom(boom)
        b.target_m = b.estimate_m
        self._set_drive(boom, MotorDrive.OFF)

    def status(self, boom: int) -> BoomStatus:
        b = self._boom(boom)
        return BoomStatus(b.target_m, b.estimate_m, b.current_A, b.faults)

    # --- the control cycle -----------------------------------------------------------------------------

    def update(self, now_s: float) -> list[Detection]:
        """Reads every deployer, updates the length estimates, detects faults and reacts; returns the
        detections declared in this cycle."""
        dt = max(0.0, now_s - self._now_s)
        self._now_s = now_s
        new: list[Detection] = []
        for i, b in enumerate(self._booms):
            b.current_A = self.motors.motor_current_A(i)
            counts = self.motors.encoder_counts(i)
            delta, b.last_counts = counts - b.last_counts, counts
            if b.drive is MotorDrive.OFF:
                self._track_idle(b, delta, now_s)
                continue
            b.motor_on_s += dt
            self._estimate(b, counts, delta, now_s)
            found = self._check_stall(i, b, now_s) or self._check_direction(i, b, delta, now_s)
            found = found or self._check_counts(i, b, now_s)
            if found is not None:
                new.append(found)
            if b.drive is not MotorDrive.OFF and b.drive * (b.target_m - b.estimate_m) <= self._arrive_m(b):
                self._set_drive(i, MotorDrive.OFF)
        self.detections.extend(new)
        return new

    def motor_on_s(self, boom: int) -> float:
        """Total time boom ``boom``'s motor has been driven."""
        return self._boom(boom).motor_on_s

    def length_source(self, boom: int) -> LengthSource:
        return self._boom(boom).source

    # --- internals -------------------------------------------------------------------------------------

    def _boom(self, boom: int) -> _Boom:
        if not (isinstance(boom, int) and 0 <= boom < len(self._booms)):
            raise ValueError(f"boom must be an integer in [0, {len(self._booms) - 1}], got {boom!r}")
        return self._booms[boom]

    def _set_drive(self, boom: int, drive: MotorDrive) -> None:
        b = self._booms[boom]
        if drive is MotorDrive.OFF and b.source is LengthSource.RUN_TIME:
            b.run_time_from_m = b.estimate_m
        b.drive = drive
        self.motors.set_drive(boom, drive)

    def _start(self, boom: int, drive: MotorDrive) -> None:
        b = self._booms[boom]
        b.move_start_s = b.last_count_s = b.run_time_from_s = self._now_s
        b.run_time_from_m = b.estimate_m
        b.stall_since_s, b.mismatch_run = None, 0
        self._set_drive(boom, drive)

    def _arrive_m(self, b: _Boom) -> float:
        return 0.5 * self.config.count_length_m if b.source is LengthSource.ENCODER else 0.0

    def _track_idle(self, b: _Boom, delta: int, now_s: float) -> None:
        if delta and b.source is LengthSource.ENCODER:
            b.ever_counted = True
            b.estimate_m = b.count_offset_m + b.last_counts * self.config.count_length_m
        b.stall_since_s = None

    def _estimate(self, b: _Boom, counts: int, delta: int, now_s: float) -> None:
        c = self.config
        if b.source is LengthSource.RUN_TIME:
            run_m = b.drive * c.nominal_speed_m_s * (now_s - b.run_time_from_s)
            b.estimate_m = min(max(b.run_time_from_m + run_m, 0.0), c.boom_length_max_m)
            return
        if delta:
            b.ever_counted = True
            b.last_count_s = now_s
        b.estimate_m = b.count_offset_m + counts * c.count_length_m

    def _declare(
        self, boom: int, code: ErrorCode, flag: BoomFault, now_s: float, since_s: float, reaction: str
    ) -> Detection:
        b = self._booms[boom]
        b.faults |= flag
        if flag & EXCLUDING:
            self._set_drive(boom, MotorDrive.OFF)
            b.target_m = b.estimate_m
        return Detection(boom, code, flag, now_s, since_s, reaction, b.estimate_m)

    def _check_stall(self, boom: int, b: _Boom, now_s: float) -> Detection | None:
        c = self.config
        if abs(b.current_A) <= c.stall_current_A:
            b.stall_since_s = None
            return None
        if b.stall_since_s is None:
            b.stall_since_s = now_s
        if now_s - b.stall_since_s < c.stall_debounce_s:
            return None
        end = c.boom_length_max_m if b.drive is MotorDrive.DEPLOY else 0.0
        if abs(end - b.estimate_m) <= c.end_stop_margin_m:
            self._snap_to_end(b, end)
            self._set_drive(boom, MotorDrive.OFF)
            b.target_m = end
            self.end_stops.append((boom, now_s))
            return None
        return self._declare(boom, ErrorCode.DEPLOYER_STALL, BoomFault.JAM, now_s, b.stall_since_s,
                             "motor stopped, boom marked jammed and excluded")

    def _snap_to_end(self, b: _Boom, end: float) -> None:
        b.estimate_m = end
        b.run_time_from_m = end
        b.count_offset_m = end - b.last_counts * self.config.count_length_m

    def _check_direction(self, boom: int, b: _Boom, delta: int, now_s: float) -> Detection | None:
        if not delta or b.source is not LengthSource.ENCODER:
            return None
        if self.motors.encoder_direction(boom) == int(b.drive):
            b.mismatch_run = 0
            return None
        if b.mismatch_run == 0:
            b.mismatch_since_s = now_s
        b.mismatch_run += abs(delta)
        if b.mismatch_run < self.config.mismatch_counts:
            return None
        return self._declare(boom, ErrorCode.ENCODER_DIRECTION_MISMATCH, BoomFault.CHANNEL_MISMATCH, now_s,
                             b.mismatch_since_s, "motor stopped, boom marked (encoder channel) and excluded")

    def _check_counts(self, boom: int, b: _Boom, now_s: float) -> Detection | None:
        c = self.config
        if b.source is not LengthSource.ENCODER or abs(b.current_A) > c.stall_current_A:
            return None
        silent_since = max(b.last_count_s, b.move_start_s)
        if now_s - silent_since < c.no_count_timeout_s:
            return None
        if b.ever_counted:
            return self._declare(boom, ErrorCode.ENCODER_NO_COUNTS, BoomFault.ENCODER_CONTACT_LOST, now_s,
                                 silent_since, "motor stopped before the hard stop, boom marked and excluded")
        # Never counted: a dead encoder. Keep moving, on the run-time estimate from the move's start.
        b.source = LengthSource.RUN_TIME
        b.run_time_from_s, b.run_time_from_m = b.move_start_s, b.estimate_m
        self._estimate(b, b.last_counts, 0, now_s)
        return self._declare(boom, ErrorCode.ENCODER_DEAD, BoomFault.ENCODER_DEAD, now_s, silent_since,
                             "length now estimated from motor run time; boom kept in use")


__all__ = [
    "COUNT_LENGTH_M",
    "D3_BOOM_LENGTH_M",
    "EXCLUDING",
    "NOMINAL_SPEED_M_S",
    "DeployerControlConfig",
    "DeployerController",
    "Detection",
    "LengthSource",
]
