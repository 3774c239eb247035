"""The D3 concept of operations (D3 paper §8.1, Fig 21) as an explicit, deterministic state machine.

Two independent axes (docs/conops.md):

* the **phase** (:class:`Phase`): where the mission is, DEPLOYED → … → REENTRY, plus SAFE. It advances
  through the rows of :data:`TRANSITIONS` (data: sources, target, guard, cause); the first matching row wins.
* the **operating mode** (:class:`OperatingMode`, the paper's normal / debug / bare-bones, §5), chosen by
  the ground: which software runs and whether the phase may advance on its own (:data:`MODE_PROFILES`).
  Protective rows (re-entry, SAFE entry) fire in every mode.

Which ground telecommands may run in which mode and phase is the data of :data:`COMMAND_RULES`;
:meth:`ConopsMachine.command_refusal` is the router's mode gate. Devices are reached only through
:mod:`deorbit.fsw.hardware`. :meth:`ConopsMachine.step` is called
periodically with the mission elapsed time; every transition, fault, command, reset and load change is an
:class:`Event`, and the retained state is saved after each one. The enums, thresholds and tables (data,
no logic) live in :mod:`deorbit.fsw.conops_tables` and are re-exported here. Stdlib only.
"""

from __future__ import annotations

import argparse
import enum
import json
import math
import sys
from collections.abc import Callable, Sequence
from pathlib import Path

from deorbit.fsw.commands import Command
from deorbit.fsw.conops_tables import (
    ACTIVE_PHASES,
    BOOM_FLAG_FAULTS,
    BOOM_FULL_LENGTH_M,
    BOOM_QUANTUM_M,
    COMMAND_RULES,
    DAY_S,
    DEORBIT_ALTITUDE_M,
    DEPLOYER_PHASES,
    EARTH_EQUATORIAL_RADIUS_M,
    FAULT_REACTIONS,
    GNC_MODULES,
    HOUR_S,
    LOADS_SHED,
    LOADS_WANTED,
    MINUTE_S,
    MODE_PROFILES,
    PHASE_MODULES,
    PRE_BEACON_PHASES,
    RPM_RAD_S,
    TRANSITIONS,
    ZERO_DIPOLE_A_M2,
    CommandRule,
    ConopsConfig,
    Fault,
    Guard,
    ModeProfile,
    OperatingMode,
    Phase,
    Reaction,
    SafeReason,
    Services,
    Snapshot,
    Transition,
)
from deorbit.fsw.geodesy import geodetic_altitude_m
from deorbit.fsw.hardware import (
    BOOM_COUNT,
    BoomFault,
    CommandKind,
    GroundCommand,
    GuidanceRequest,
    GuidanceResult,
    Hardware,
    Load,
    RetainedStore,
)
from deorbit.fsw.ids import SOURCES, ErrorCode
from deorbit.fsw.watchdog import Event, EventLog, Heartbeat, RetainedState, reset_loop_tripped

__all__ = [
    "ACTIVE_PHASES", "BOOM_FLAG_FAULTS", "BOOM_FULL_LENGTH_M", "BOOM_QUANTUM_M", "COMMAND_RULES", "DAY_S",
    "DEORBIT_ALTITUDE_M", "DEPLOYER_PHASES", "EARTH_EQUATORIAL_RADIUS_M", "FAULT_REACTIONS", "GNC_MODULES", "HOUR_S", "LOADS_SHED",
    "LOADS_WANTED", "MINUTE_S", "MODE_PROFILES", "PHASE_MODULES", "PRE_BEACON_PHASES", "RPM_RAD_S",
    "TRANSITIONS", "ZERO_DIPOLE_A_M2", "CommandRule", "ConopsConfig", "ConopsMachine", "Fault", "Guard",
    "ModeProfile", "OperatingMode", "Phase", "Reaction", "SafeReason", "Services", "Snapshot", "Transition",
    "command_allowed", "command_rules_markdown", "doc_blocks", "generated_blocks", "main", "markdown_tables",
    "mermaid_diagram", "update_doc",
]


# --- The machine --------------------------------------------------------------------------------------


def command_allowed(command_type: type[Command], mode: OperatingMode, phase: Phase) -> bool:
    """Whether :data:`COMMAND_RULES` allows the command in that mode and phase (no row: not allowed)."""
    rule = COMMAND_RULES.get(command_type)
    return rule is not None and mode in rule.modes and phase in rule.phases


class ConopsMachine:
    """The ConOps state machine; build it with :meth:`boot` (cold start or resume from retained state)."""

    def __init__(self, hw: Hardware, services: Services, config: ConopsConfig, store: RetainedStore,
                 state: RetainedState, log: EventLog | None = None, heartbeat: Heartbeat | None = None) -> None:
        self.hw, self.services, self.config, self.store = hw, services, config, store
        self.state = state
        self.log = EventLog() if log is None else log
        self._heartbeat = heartbeat
        # Volatile (lost on reset, rebuilt from the retained state and fresh readings):
        self.safe_request: Fault | None = None
        self.rate_ok_since_s: float | None = None
        self.guidance_ok = False
        self._tracking_started = False
        self._booms_synced = False
        self._last_beacon_s: float | None = None
        self._loads_applied: dict[Load, bool] = {}
        self._motors_stopping = False
        """The boom motors were stopped so that their supply can go off (at a step that reads them at rest)."""
        self._paused_logged = False
        self._saved: dict[str, object] | None = None

    # -- construction ----------------------------------------------------------------------------------

    @classmethod
    def boot(cls, hw: Hardware, services: Services, config: ConopsConfig, store: RetainedStore,
             now_s: float, reset_cause: str | None = None, heartbeat: Heartbeat | None = None,
             log: EventLog | None = None) -> ConopsMachine:
        """Starts the software: from DEPLOYED without a retained record, else where the record says."""
        record = store.load()
        if record is None:
            machine = cls(hw, services, config, store, RetainedState(phase_entered_s=now_s), log, heartbeat)
            machine._event(now_s, "boot", None, Phase.DEPLOYED.name, "cold start: no retained state")
            return machine
        state = RetainedState.from_record(record)
        machine = cls(hw, services, config, store, state, log, heartbeat)
        state.reset_count += 1
        state.reset_times_s = [t for t in state.reset_times_s if now_s - t <= config.reset_loop_window_s]
        state.reset_times_s.append(now_s)
        machine._event(now_s, "reset", state.phase, state.phase, reset_cause or "power-on with retained state",
                       f"reset {state.reset_count}")
        if (reset_loop_tripped(state.reset_times_s, now_s, config.reset_loop_max, config.reset_loop_window_s)
                and machine.phase is not Phase.REENTRY):
            machine._fault(now_s, Fault.RESET_LOOP, f"{len(state.reset_times_s)} resets")
            machine._enter_safe(now_s, SafeReason.RESET_LOOP, "reset-loop guard")
        return machine

    # -- small helpers ---------------------------------------------------------------------------------

    @property
    def phase(self) -> Phase:
        return Phase[self.state.phase]

    @property
    def mode(self) -> OperatingMode:
        return OperatingMode[self.state.operating_mode]

    @property
    def profile(self) -> ModeProfile:
        return MODE_PROFILES[self.mode]

    def active_modules(self) -> frozenset[str]:
        modules = PHASE_MODULES[self.phase] | {"cdh"}
        return modules if self.profile.runs_gnc else modules - GNC_MODULES

    def command_refusal(self, command_type: type[Command]) -> ErrorCode | None:
        """The router's mode gate: None if the command may run in the current mode and phase, else
        ``NOT_ALLOWED_IN_MODE``. Reads the state only; a refused command changes nothing here."""
        return None if command_allowed(command_type, self.mode, self.phase) else ErrorCode.NOT_ALLOWED_IN_MODE

    def record_sequence(self, source_id: int, sequence: int) -> None:
        """Keeps the router's newly committed anti-replay number of a telecommand source in the retained
        state, saved at once (before the command runs), so that the router rebuilt after a reset refuses a
        replay of it."""
        self.state.replay_last_accepted = {**self.state.replay_last_accepted, SOURCES[source_id]: int(sequence)}
        self._save()

    def replay_counters(self) -> dict[int, int]:
        """The retained last accepted number of every source, by PUS source id (what a router starts from)."""
        saved = self.state.replay_last_accepted
        return {source: int(saved.get(name, 0)) for source, name in SOURCES.items()}

    def uplink_contact(self, now_s: float, what: str = "ground command received") -> None:
        """An authenticated, accepted telecommand arrived (any kind): restarts the uplink-loss timer, clears
        an uplink loss, and is saved at once (so that a reset right after it keeps the contact time)."""
        self.state.last_uplink_s = now_s
        if self.state.uplink_lost:
            self.state.uplink_lost = False
            self._event(now_s, "uplink_regained", None, None, "ground command received", what)
        else:
            self._save()

    def ground_command(self, now_s: float, command: GroundCommand) -> None:
        """Applies a (decoded, accepted) ground command as if it had come over the uplink."""
        self._command(now_s, command)

    def healthy_booms(self) -> list[int]:
        return [i for i in range(BOOM_COUNT) if not self.state.boom_excluded[i]]

    def _event(self, now_s: float, kind: str, source: str | None, target: str | None, cause: str,
               detail: str = "") -> None:
        self.state.event_seq += 1
        self.log.events.append(Event(self.state.event_seq, now_s, kind, source, target, cause, detail))
        self._save()

    def _save(self) -> None:
        self._saved = self.state.to_record()
        self.store.save(self._saved)

    def _count(self, fault: Fault | None) -> None:
        if fault is not None:
            self.state.fault_counts[fault.name] = self.state.fault_counts.get(fault.name, 0) + 1

    def _fault(self, now_s: float, fault: Fault, detail: str) -> None:
        self._count(fault)
        self._event(now_s, "fault", self.state.phase, None, fault.value, detail)

    def _beat(self, module: str, now_s: float) -> None:
        if self._heartbeat is not None:
            self._heartbeat(module, now_s)

    def _guarded(self, module: str, now_s: float, work: Callable[[], None]) -> bool:
        """Runs one module's cycle; it heartbeats only if the cycle completes."""
        try:
            work()
        except Exception as exc:  # noqa: BLE001  (one module's failure must not stop the others)
            self._fault(now_s, Fault.MODULE_ERROR, f"{module}: {type(exc).__name__}: {exc}")
            return False
        self._beat(module, now_s)
        return True

    def _sample(self, now_s: float) -> Snapshot:
        hw = self.hw
        rate = hw.attitude.body_rate_rad_s()
        return Snapshot(now_s, hw.battery.state_of_charge(), hw.battery.voltage_V(), hw.inhibits.released(),
                        hw.antenna.deployed(), math.sqrt(sum(w * w for w in rate)), hw.orbit.semi_major_axis_m(),
                        tuple(hw.booms.status(i) for i in range(BOOM_COUNT)), self._fix_altitude_m(now_s))

    def _fix_altitude_m(self, now_s: float) -> float | None:
        """Geodetic altitude of the GPS fix if there is a recent one that is above the ground, else None."""
        fix = self.hw.gps.fix()
        if fix is None or not now_s - self.config.fix_max_age_s <= fix.time_s <= now_s:
            return None
        try:
            altitude = geodetic_altitude_m(fix.r_gcrf_m)
        except ValueError:
            return None
        return altitude if altitude >= 0.0 else None

    # -- the step --------------------------------------------------------------------------------------

    def step(self, now_s: float) -> None:
        """One periodic cycle: commands, faults, power, the phase's work, one transition, loads, beacon."""
        x = self._sample(now_s)
        for command in self.hw.radio.poll_uplink():
            self._command(now_s, command)
        self._check_uplink(now_s)
        if self.phase in DEPLOYER_PHASES:
            self._check_booms(x)
        self._check_power(x)
        self._do(x)
        self._transition(x)
        self._apply_loads(x)
        self._beacon(x)
        if self.state.to_record() != self._saved:  # boom commands, counters: whatever changed without an event
            self._save()
        self._beat("cdh", now_s)

    def _transition(self, x: Snapshot) -> None:
        if self.safe_request is not None and self.phase not in ACTIVE_PHASES:
            if self.phase is Phase.SAFE:  # a fault while safe: the hold starts again
                self._enter_safe(x.now_s, SafeReason.FAULT, "fault reaction requests SAFE", self.safe_request.value)
            self.safe_request = None
        autonomous = self.profile.autonomous
        for row in TRANSITIONS:
            if self.phase in row.sources and (autonomous or row.protective) and row.guard(self, x):
                if row.target is Phase.SAFE:
                    reason = row.safe_reason or SafeReason.FAULT
                    if reason is SafeReason.BATTERY:
                        self._count(Fault.BATTERY_CRITICAL)
                    detail = self.safe_request.value if self.safe_request is not None else ""
                    self._enter_safe(x.now_s, reason, row.cause, detail)
                else:
                    target = row.target if row.target is not None else Phase[self.state.resume_phase or "BEACON"]
                    self._go(x.now_s, target, row.cause)
                return

    def _go(self, now_s: float, target: Phase, cause: str, detail: str = "") -> None:
        source = self.phase
        if source is Phase.SAFE:
            self.state.resume_phase = self.state.safe_reason = None
        self.state.phase, self.state.phase_entered_s = target.name, now_s
        self._on_enter(now_s, target)
        self._event(now_s, "transition", source.name, target.name, cause, detail)

    def _enter_safe(self, now_s: float, reason: SafeReason, cause: str, detail: str = "") -> None:
        self.safe_request = None
        if self.phase is Phase.SAFE:  # already safe: the latest reason counts, the hold starts again
            self.state.safe_reason, self.state.phase_entered_s = reason.name, now_s
            self._event(now_s, "safe_reason", Phase.SAFE.name, Phase.SAFE.name, cause, detail)
            return
        self.state.resume_phase, self.state.safe_reason = self.state.phase, reason.name
        self._go(now_s, Phase.SAFE, cause, detail)

    def _on_enter(self, now_s: float, phase: Phase) -> None:
        self.rate_ok_since_s = None
        self.guidance_ok = False
        self._paused_logged = False
        self._booms_synced = False
        if "attitude" not in PHASE_MODULES[phase]:
            self.hw.torquers.command_dipole_A_m2(ZERO_DIPOLE_A_M2)
        if phase is Phase.WAIT:
            self.state.power_on_s = now_s
        elif phase is Phase.BOOM_DEPLOY:
            self.state.booms_at_length_s = None
        elif phase is Phase.GUIDANCE:
            self.state.guidance_attempts, self.state.next_guidance_try_s = 0, None
        elif phase is Phase.TRACKING:
            self._tracking_started = False
        elif phase is Phase.SAFE:
            for i in range(BOOM_COUNT):
                self.hw.booms.stop(i)

    # -- commands and faults ---------------------------------------------------------------------------

    def _command(self, now_s: float, command: GroundCommand) -> None:
        self.uplink_contact(now_s, command.kind.value)
        kind, args = command.kind, command.args
        try:
            if kind is CommandKind.FORCE_PHASE:
                target = Phase[str(args["phase"]).upper()]
                if target is Phase.SAFE:
                    self._enter_safe(now_s, SafeReason.GROUND, "ground command: force phase")
                elif target is not self.phase:
                    self._go(now_s, target, "ground command: force phase")
            elif kind is CommandKind.SET_OPERATING_MODE:
                self._set_mode(now_s, OperatingMode[str(args["mode"]).upper()], "ground command")
            elif kind is CommandKind.EXIT_SAFE:
                if self.phase is Phase.SAFE:
                    self._go(now_s, Phase[self.state.resume_phase or "BEACON"], "ground command: exit SAFE")
            elif kind is CommandKind.REFRESH_GUIDANCE:
                self.state.refresh_requested = True
            elif kind is CommandKind.SET_TARGET:
                lat, lon = float(args["latitude_deg"]), float(args["longitude_deg"])  # type: ignore[arg-type]
                if not (-90.0 <= lat <= 90.0 and -180.0 <= lon <= 360.0):
                    raise ValueError(f"target ({lat}, {lon}) deg out of range")
                self.state.target_latitude_deg, self.state.target_longitude_deg = lat, lon
        except (KeyError, TypeError, ValueError) as exc:
            self._event(now_s, "command_rejected", self.state.phase, None, kind.value, f"{exc!r}")
            return
        self._event(now_s, "command", self.state.phase, None, kind.value, json.dumps(dict(args), sort_keys=True))

    def _set_mode(self, now_s: float, mode: OperatingMode, cause: str) -> None:
        if mode is not self.mode:
            old, self.state.operating_mode = self.mode, mode.name
            self._event(now_s, "mode", old.name, mode.name, cause)

    def _check_uplink(self, now_s: float) -> None:
        last = self.state.last_uplink_s if self.state.last_uplink_s is not None else self.state.power_on_s
        if last is None or self.state.uplink_lost or now_s - last < self.config.uplink_lost_s:
            return
        self.state.uplink_lost = True
        self._fault(now_s, Fault.UPLINK_LOST, f"no command for {now_s - last:.0f} s")
        self._set_mode(now_s, OperatingMode.NORMAL, "uplink lost: continue autonomously")

    def _check_booms(self, x: Snapshot) -> None:
        for i, status in enumerate(x.booms):
            flags = status.faults
            moving = abs(status.commanded_length_m - status.reported_length_m) > self.config.boom_length_tolerance_m
            if moving and status.motor_current_A > self.config.stall_current_A:
                flags |= BoomFault.JAM
            new = flags & ~BoomFault(self.state.boom_faults[i])
            for flag, fault in BOOM_FLAG_FAULTS.items():
                if new & flag:
                    self._boom_fault(x.now_s, i, flag, fault)
        healthy = len(self.healthy_booms())
        if healthy < self.config.min_healthy_booms and Fault.TOO_FEW_BOOMS.name not in self.state.fault_counts:
            self._fault(x.now_s, Fault.TOO_FEW_BOOMS, f"{healthy} healthy booms")
            self.safe_request = self.safe_request or Fault.TOO_FEW_BOOMS

    def _boom_fault(self, now_s: float, boom: int, flag: BoomFault, fault: Fault) -> None:
        reaction = FAULT_REACTIONS[fault]
        self.state.boom_faults[boom] |= int(flag)
        if reaction.stop_boom:
            self.hw.booms.stop(boom)
        if reaction.exclude_boom:
            self.state.boom_excluded[boom] = True
        if reaction.go_safe:
            self.safe_request = self.safe_request or fault
        self._fault(now_s, fault, f"boom {boom}: {reaction.action}")

    def _check_power(self, x: Snapshot) -> None:
        if not self.state.shedding and x.soc < self.config.shed_below_soc:
            self.state.shedding = True
            self._count(Fault.BATTERY_LOW)
            self._event(x.now_s, "load_shed", self.state.phase, None, f"charge {x.soc:.2f} below shed level",
                        ",".join(sorted(ld.value for ld in LOADS_SHED.get(self.phase, frozenset()))))
        elif self.state.shedding and x.soc > self.config.restore_above_soc:
            self.state.shedding = False
            self._event(x.now_s, "load_restore", self.state.phase, None, f"charge {x.soc:.2f} above restore level")

    def wanted_loads(self, x: Snapshot) -> frozenset[Load]:
        """Loads on = the phase's ∩ the operating mode's − the shed ones − those paused for lack of power."""
        loads = LOADS_WANTED[self.phase] & self.profile.allowed_loads
        if self.state.shedding:
            loads -= LOADS_SHED.get(self.phase, frozenset())
        if self.phase is Phase.DETUMBLE and x.soc < self.config.detumble_min_soc:
            loads -= {Load.TORQUERS}
        if self.phase is Phase.BOOM_DEPLOY and x.soc < self.config.boom_min_soc:
            loads -= {Load.BOOM_MOTORS}
        return loads

    def _apply_loads(self, x: Snapshot) -> None:
        wanted = self.wanted_loads(x)
        for load in Load:
            on = load in wanted
            if load is Load.BOOM_MOTORS:
                if on:
                    self._motors_stopping = False
                elif self._loads_applied.get(load) is not False and not self._motors_at_rest(x):
                    continue  # the supply stays on until the motors are stopped and at rest
            if self._loads_applied.get(load) != on:
                self.hw.power.set_enabled(load, on)
                self._loads_applied[load] = on

    def _motors_at_rest(self, x: Snapshot) -> bool:
        """Before the boom-motor supply is removed: every motor stopped (this step, if not yet), and its
        supply removed only at a later step whose readings show every motor at rest. A motor whose supply
        went while it was driven would look, to the deployer controller, like a running motor without encoder
        counts (a lost encoder contact, which excludes the boom)."""
        if not self._motors_stopping:
            for i in range(BOOM_COUNT):
                self.hw.booms.stop(i)
            self._motors_stopping = True
            return False
        return all(abs(b.motor_current_A) < self.config.motor_rest_current_A for b in x.booms)

    # -- the phases' work ------------------------------------------------------------------------------

    def _do(self, x: Snapshot) -> None:
        phase, gnc = self.phase, self.profile.runs_gnc
        if phase is Phase.ANTENNA:
            self._do_antenna(x)
        if "attitude" in PHASE_MODULES[phase] and gnc:
            self._guarded("attitude", x.now_s, lambda: self._do_attitude(x))
        if phase is Phase.BOOM_DEPLOY and gnc:
            self._guarded("deployer", x.now_s, lambda: self._do_boom_deploy(x))
        elif phase is Phase.GUIDANCE and gnc:
            self._guarded("guidance", x.now_s, lambda: self._do_guidance(x))
        elif phase is Phase.TRACKING and gnc:
            if self._guarded("tracking", x.now_s, lambda: self._do_tracking(x)):
                self._beat("deployer", x.now_s)
        elif phase is Phase.MAX_DRAG_DECAY and not self._booms_synced:
            self._command_booms([self.state.boom_commanded_m[i] for i in range(BOOM_COUNT)], force=True)
            self._booms_synced = True

    def _do_antenna(self, x: Snapshot) -> None:
        last, cfg = self.state.last_antenna_try_s, self.config
        if x.antenna_deployed or self.state.antenna_attempts >= cfg.antenna_max_attempts:
            return
        if x.soc < cfg.antenna_min_soc:
            if not self._paused_logged:
                self._event(x.now_s, "waiting", self.state.phase, None, "charge too low to deploy antennas",
                            f"charge {x.soc:.2f}")
                self._paused_logged = True
            return
        if last is None or x.now_s - last >= cfg.antenna_retry_s:
            self.hw.antenna.deploy()
            self.state.antenna_attempts += 1
            self.state.last_antenna_try_s = x.now_s
            self._event(x.now_s, "antenna_deploy", self.state.phase, None, "antenna release fired",
                        f"attempt {self.state.antenna_attempts}")

    def _do_attitude(self, x: Snapshot) -> None:
        """B-dot while the power allows it; in DETUMBLE also the dwell below the boom-safe rate."""
        if self.phase is Phase.DETUMBLE:
            below = x.rate_rad_s < self.config.detumble_rate_rad_s
            self.rate_ok_since_s = (self.rate_ok_since_s if self.rate_ok_since_s is not None else x.now_s) \
                if below else None
        if Load.TORQUERS not in self.wanted_loads(x):
            self.hw.torquers.command_dipole_A_m2(ZERO_DIPOLE_A_M2)
            if not self._paused_logged:
                self._event(x.now_s, "waiting", self.state.phase, None, "torquers off: charge too low",
                            f"charge {x.soc:.2f}")
                self._paused_logged = True
            return
        self._paused_logged = False
        dipole = self.services.detumble.dipole_A_m2(self.hw.attitude.field_body_T(), x.now_s)
        self.hw.torquers.command_dipole_A_m2(dipole)

    def _command_booms(self, lengths_m: Sequence[float], force: bool = False) -> None:
        """Commands the healthy booms, clamped and quantised; changes below one quantum are not sent."""
        for i in self.healthy_booms():
            length = min(max(float(lengths_m[i]), 0.0), self.config.boom_full_length_m)
            length = round(length / BOOM_QUANTUM_M) * BOOM_QUANTUM_M
            if force or abs(length - self.state.boom_commanded_m[i]) >= BOOM_QUANTUM_M - 1e-12:
                self.state.boom_commanded_m[i] = length
                self.hw.booms.command_length_m(i, length)

    def _do_boom_deploy(self, x: Snapshot) -> None:
        if Load.BOOM_MOTORS not in self.wanted_loads(x):
            if self._booms_synced:
                for i in range(BOOM_COUNT):
                    self.hw.booms.stop(i)
                self._booms_synced = False
            return
        if not self._booms_synced:
            self._command_booms([self.config.boom_full_length_m] * BOOM_COUNT, force=True)
            self._booms_synced = True
        healthy = self.healthy_booms()
        tol = self.config.boom_length_tolerance_m
        done = bool(healthy) and all(abs(x.booms[i].reported_length_m - self.config.boom_full_length_m) <= tol
                                     for i in healthy)
        if done and self.state.booms_at_length_s is None:
            self.state.booms_at_length_s = x.now_s
            self._event(x.now_s, "booms_deployed", self.state.phase, None, "healthy booms at full length",
                        f"booms {healthy}")

    def _do_guidance(self, x: Snapshot) -> None:
        s, cfg = self.state, self.config
        if s.guidance_attempts >= cfg.guidance_max_attempts or (s.next_guidance_try_s or -math.inf) > x.now_s:
            return
        s.guidance_attempts += 1
        s.profile_seq += 1
        request = GuidanceRequest(s.profile_seq, x.now_s, x.sma_m, s.target_latitude_deg, s.target_longitude_deg,
                                  self.hw.gps.fix())
        try:
            result = self.services.guidance.generate(request)
        except Exception as exc:  # noqa: BLE001  (a crash of the generator is one failed attempt)
            result = GuidanceResult(False, f"{type(exc).__name__}: {exc}")
        s.next_refresh_s = x.now_s + cfg.guidance_refresh_s
        if result.ok:
            s.guidance_profile_id, s.last_guidance_s, s.refresh_requested = s.profile_seq, x.now_s, False
            self.guidance_ok = True
            self._event(x.now_s, "guidance", s.phase, None, "guidance generated", f"profile {s.profile_seq}")
            return
        s.next_guidance_try_s = x.now_s + cfg.guidance_retry_s * cfg.guidance_backoff ** (s.guidance_attempts - 1)
        if s.guidance_attempts >= cfg.guidance_max_attempts:
            s.refresh_requested = False
        self._fault(x.now_s, Fault.GUIDANCE_FAILED, f"attempt {s.guidance_attempts}: {result.reason}")

    def _do_tracking(self, x: Snapshot) -> None:
        if not self._tracking_started:
            self.services.tracking.start(self.state.guidance_profile_id, x.now_s)
            self._tracking_started = True
        lengths = self.services.tracking.boom_lengths_m(x.now_s)
        if len(lengths) != BOOM_COUNT:
            raise ValueError(f"tracking gave {len(lengths)} boom lengths, expected {BOOM_COUNT}")
        if Load.BOOM_MOTORS in self.wanted_loads(x):  # after a reset or SAFE, every boom is commanded again
            self._command_booms(lengths, force=not self._booms_synced)
            self._booms_synced = True

    def _beacon(self, x: Snapshot) -> None:
        if self.phase in PRE_BEACON_PHASES:
            return
        if self._last_beacon_s is None or x.now_s - self._last_beacon_s >= self.config.beacon_period_s:
            self._last_beacon_s = x.now_s
            self.state.beacon_seq += 1
            s = self.state
            payload = {"seq": s.beacon_seq, "met_s": x.now_s, "phase": s.phase, "mode": s.operating_mode,
                       "soc": round(x.soc, 3), "voltage_V": round(x.voltage_V, 3), "resets": s.reset_count,
                       "boom_faults": list(s.boom_faults), "profile": s.guidance_profile_id}
            self._guarded("comms", x.now_s, lambda: self.hw.radio.beacon(payload))
        else:
            self._beat("comms", x.now_s)
        if self.profile.diagnostics and Load.DOWNLINK in self.wanted_loads(x):
            self.hw.radio.downlink({"met_s": x.now_s, "state": self.state.to_record()})


# --- Generated documentation --------------------------------------------------------------------------


def mermaid_diagram() -> str:
    """A Mermaid ``stateDiagram-v2`` of :data:`TRANSITIONS` (edges between the same phases merged)."""
    safe_sources = [p for p in Phase if any(r.target is Phase.SAFE and p in r.sources for r in TRANSITIONS)]
    edges: dict[tuple[Phase, Phase], list[str]] = {}
    for row in TRANSITIONS:
        for source in row.sources:
            targets = [row.target] if row.target is not None else safe_sources
            for target in targets:
                label = row.label if row.target is not None else f"{row.label} (resume)"
                edges.setdefault((source, target), []).append(label)
    lines = ["stateDiagram-v2", f"    [*] --> {Phase.DEPLOYED.name}"]
    lines += [f"    {s.name} --> {t.name} : {' / '.join(labels)}" for (s, t), labels in edges.items()]
    lines.append(f"    {Phase.REENTRY.name} --> [*]")
    return "\n".join(lines) + "\n"


def _names(loads: frozenset[Load]) -> str:
    return ", ".join(ld.value for ld in Load if ld in loads) or "none"


def markdown_tables() -> dict[str, str]:
    """The load-shedding, operating-mode and fault-reaction tables, as Markdown, by block name."""
    loads = ["| phase | loads on | shed while the battery is low |", "|---|---|---|"]
    loads += [f"| {p.name} | {_names(LOADS_WANTED[p])} | {_names(LOADS_SHED.get(p, frozenset()))} |" for p in Phase]
    modes = ["| operating mode | GNC software runs | phase advances on its own | loads allowed | diagnostics |",
             "|---|---|---|---|---|"]
    modes += [f"| {m.name} | {'yes' if p.runs_gnc else 'no'} | {'yes' if p.autonomous else 'protective rows only'}"
              f" | {_names(p.allowed_loads)} | {'yes' if p.diagnostics else 'no'} |" for m, p in MODE_PROFILES.items()]
    faults = ["| fault | detected by | reaction | SAFE |", "|---|---|---|---|"]
    faults += [f"| {f.name} | {r.detected_by} | {r.action} | {'yes' if r.go_safe else 'no'} |"
               for f, r in FAULT_REACTIONS.items()]
    return {"loads": "\n".join(loads) + "\n", "modes": "\n".join(modes) + "\n", "faults": "\n".join(faults) + "\n"}


def _set_names(members: frozenset[OperatingMode] | frozenset[Phase], every: type[enum.Enum]) -> str:
    if members == frozenset(every):
        return "all"
    rest = [m.name for m in every if m not in members]
    if len(rest) == 1 and len(members) > 2:
        return "all but " + ", ".join(rest)
    return ", ".join(m.name for m in every if m in members)


def command_rules_markdown() -> str:
    """:data:`COMMAND_RULES` as a Markdown table (the one in docs/operations.md)."""
    rows = ["| command | operating modes | phases | why |", "|---|---|---|---|"]
    rows += [f"| `{c.__name__}` | {_set_names(r.modes, OperatingMode)} | {_set_names(r.phases, Phase)} | {r.why} |"
             for c, r in COMMAND_RULES.items()]
    return "\n".join(rows) + "\n"


def generated_blocks() -> dict[str, str]:
    """Every block of docs/conops.md that is generated from the tables (:mod:`deorbit.fsw.conops_tables`)."""
    return {"diagram": "```mermaid\n" + mermaid_diagram() + "```\n", **markdown_tables()}


def _begin(name: str) -> str:
    return f"<!-- BEGIN GENERATED {name} (python -m deorbit.fsw.conops --update-docs) -->\n"


def _end(name: str) -> str:
    return f"<!-- END GENERATED {name} -->"


def doc_blocks(text: str) -> dict[str, str]:
    """The generated blocks found in a document's text, by name."""
    found = {}
    for name in generated_blocks():
        start, stop = text.find(_begin(name)), text.find(_end(name))
        if start >= 0 and stop > start:
            found[name] = text[start + len(_begin(name)):stop]
    return found


def update_doc(text: str) -> str:
    for name, block in generated_blocks().items():
        start, stop = text.find(_begin(name)), text.find(_end(name))
        if start < 0 or stop < start:
            raise ValueError(f"no generated block {name!r} in the document")
        text = text[:start + len(_begin(name))] + block + text[stop:]
    return text


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m deorbit.fsw.conops", description=__doc__.splitlines()[0])
    group = parser.add_mutually_exclusive_group(required=True)
    group.add_argument("--mermaid", action="store_true", help="print the state diagram (Mermaid)")
    group.add_argument("--tables", action="store_true", help="print the load, mode and fault tables")
    group.add_argument("--update-docs", metavar="PATH", help="rewrite the generated blocks of PATH in place")
    args = parser.parse_args(argv)
    if args.mermaid:
        sys.stdout.write(mermaid_diagram())
    elif args.tables:
        sys.stdout.write("\n".join(markdown_tables().values()))
    else:
        path = Path(args.update_docs)
        path.write_text(update_doc(path.read_text(encoding="utf-8")), encoding="utf-8")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
