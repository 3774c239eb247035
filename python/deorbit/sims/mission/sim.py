"""The D3 mission with the flight software in the loop (docs/mission.md).

:class:`MissionSimulation` builds the simulated spacecraft (:mod:`deorbit.sims.mission.hardware`), boots the
flight software through :meth:`deorbit.fsw.onboard.FlightSoftware.boot` under a
:class:`~deorbit.fsw.watchdog.Supervisor` (which reboots it from the retained state after a missed heartbeat),
and steps both: one flight-software step, then the hardware advanced over the step with the software's
commands held (the deployers at their control rate while a motor runs, the dart attitude plant until the end
of boom deployment, the battery, the truth orbit with the C_b the booms really give). The step depends on the
phase: the B-dot period while the attitude matters, the P2 control step during guidance and tracking, long
chunks in the maximum-drag decay. Ground commands are encoded by :class:`deorbit.ground.commands.GroundLink`
and go through the router (authenticated); the telemetry it returns is decoded on the ground side and counted.
"""

from __future__ import annotations

import datetime as _dt
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from deorbit.fsw.commands import (
    HkRequest,
    RequestTelemetry,
    ResetMicrocontroller,
    SpaceWeatherSample,
    UpdateBdotGain,
    UpdateLqrWeights,
    UploadSpaceWeather,
)
from deorbit.fsw.conops import ConopsConfig, Phase, Services
from deorbit.fsw.deployer import DeployerController
from deorbit.fsw.hardware import BOOM_COUNT, Hardware, Load, MotorDrive
from deorbit.fsw.housekeeping import ROUTER_SETS, AdcsHk, DeployerHk, GuidanceHk, NavigationHk, PowerHk
from deorbit.fsw.ids import HkSet, Mode
from deorbit.fsw.onboard import FlightSoftware
from deorbit.fsw.router import Outcome
from deorbit.fsw.watchdog import DEFAULT_DEADLINES_S, Event, EventLog, MemoryStore, Supervisor
from deorbit.sims.mission import hardware as hw
from deorbit.sims.mission.scenario import CommandSpec, FaultSpec, MissionScenario
from deorbit.sims.mission.services import BoomMap, GenerationInterrupted, MissionGnc
from deorbit.sims.mission.uplink import SPI, GroundSide, deferred_interrupt
from deorbit.sims.units import DAY_S

R_EQ_M = 6378137.0
KM = 1000.0
MINUTE_S = 60.0
NT_PER_T = 1e9
DEG_PER_RAD = 180.0 / math.pi
IDLE_STEP_S = 1.0
"""The longest step the core deployer takes (idle motors are not stepped further)."""
NO_SEGMENT = 0xFFFF
KEY_BYTES = 32
"""Size of the random link key of a run whose scenario names none."""
_HK_SET = {"power": HkSet.POWER, "deployer": HkSet.DEPLOYER, "adcs": HkSet.ADCS, "navigation": HkSet.NAVIGATION,
           "errors": HkSet.ERRORS, "guidance": HkSet.GUIDANCE, "link": HkSet.LINK}
PHASE_CODES = {p.name: i for i, p in enumerate(Phase)}
MODE_CODES = {"NORMAL": 0, "DEBUG": 1, "BARE_BONES": 2}
PASSIVE_PHASES = {Phase.MAX_DRAG_DECAY, Phase.GUIDANCE, Phase.TRACKING, Phase.REENTRY}
"""Once one of these is reached the dart flies passively and its attitude plant is no longer stepped (until then,
SAFE included, it is)."""


def unix_of(epoch: str) -> float:
    return _dt.datetime.fromisoformat(epoch).timestamp()


@dataclass
class Timed:
    """A fault injection or a ground command, due ``after_s`` after the first entry into its phase."""

    spec: FaultSpec | CommandSpec
    index: int
    due_s: float | None = None
    done: bool = False
    count: int = 0


@dataclass
class MissionResult:
    rows: dict[str, list[Any]]
    events: list[dict[str, Any]]
    summary: dict[str, Any]
    guidances: list[dict[str, Any]] = field(default_factory=list)


class MissionSimulation:
    """One mission run (see the module docs). ``run()`` returns the telemetry rows, events and summary."""

    def __init__(self, scn: MissionScenario, base_dir: str | None = None,
                 progress: Callable[[float], Any] | None = None, run_id: int | None = None) -> None:
        from deorbit import _native
        from deorbit.sims.p2.config import core_config

        self.scn, self.progress = scn, progress
        self.p2cfg = core_config(scn.p2(), base_dir)
        self.epoch_unix = unix_of(scn.epoch)
        m = scn.mission
        span_s = m.max_days * DAY_S + DAY_S
        self.horizon_m = _native.p2_start_altitude_m(self.p2cfg)
        if self.horizon_m >= m.deploy_altitude_km * KM:
            from deorbit.errors import InputError

            raise InputError(f"orbit.lifetime_days: the targeting horizon {self.horizon_m / KM:.1f} km is not "
                             f"below mission.deploy_altitude_km = {m.deploy_altitude_km} km")
        self.orbit = _native.MissionOrbit(self.p2cfg, m.deploy_altitude_km * KM, span_s)
        self.clock = hw.MissionClock()
        self.battery = hw.SimBattery(scn.power)
        self.inhibits = hw.SimInhibits(self.clock, m.inhibit_release_s)
        self.antenna = hw.SimAntenna(self.clock, m.antenna_deploy_s)
        self.radio = hw.SimRadio()
        self.attitude_plant = _native.DartAttitude(self._dart_config(), span_s)
        self.attitude = hw.SimAttitude(self.attitude_plant)
        self.torquers = hw.SimTorquers(scn.dart.max_dipole_A_m2)
        defaults = _native.deployer_defaults()
        self.deployers = [_native.Deployer(defaults, seed=scn.simulation.seed * 8 + i) for i in range(BOOM_COUNT)]
        self.motors = hw.SimMotors(self.deployers)
        self.controller = DeployerController(self.motors)
        self.gps = hw.SimGps(self.orbit, self.clock)
        self.boom_map = BoomMap.of(self.p2cfg["device"])
        self.cb_actual = self.boom_map.c0
        self.nav = hw.SimOrbitEstimate(self.orbit, self.gps, m.nav_update_s, lambda: self.cb_actual)
        self.power = hw.SimPowerSwitches(self.torquers, self.motors, self.gps)
        self.hw = Hardware(clock=self.clock, battery=self.battery, inhibits=self.inhibits, antenna=self.antenna,
                           radio=self.radio, attitude=self.attitude, torquers=self.torquers, booms=self.controller,
                           gps=self.gps, orbit=self.nav, power=self.power)
        self.gnc = MissionGnc(self.p2cfg, lambda: self.controller, scn.dart.bdot_gain, m.attitude_step_s,
                              scn.dart.max_dipole_A_m2, self.gps.fix)
        c = scn.conops
        reentry_km = c.reentry_altitude_km if c.reentry_altitude_km is not None else scn.guidance.deorbit_altitude_km
        self.conops = ConopsConfig(guidance_start_sma_m=R_EQ_M + self.horizon_m,
                                   reentry_altitude_m=reentry_km * KM, reentry_sma_m=R_EQ_M + reentry_km * KM,
                                   post_deploy_wait_s=c.post_deploy_wait_min * MINUTE_S,
                                   settle_s=c.settle_min * MINUTE_S,
                                   guidance_refresh_s=c.guidance_refresh_hours * 3600.0,
                                   uplink_lost_s=c.uplink_lost_days * DAY_S)
        import secrets

        self.key = scn.ground.key(base_dir) or secrets.token_bytes(KEY_BYTES)
        self.run_id = run_id if run_id is not None else secrets.randbelow(2**32 - 1) + 1
        """Id of this run (in the link telemetry set and the summary; tells runs of one archive apart)."""
        self.store = MemoryStore()
        self.log = EventLog()
        self.sim_events: list[Event] = []
        self.ground = GroundSide(self.key)
        self.space_weather: list[dict[str, float]] = []
        self._reset_requested: str | None = None
        self._pending_gain: float | None = None
        self._pending_lqr: tuple[tuple[float, ...], float] | None = None
        self._locked: set[str] = set()
        """Modules locked up by an injection (until the next reset)."""
        self.software: FlightSoftware | None = None
        self.supervisor = Supervisor(self._boot, now_s=0.0)
        self.faults = [Timed(f, i) for i, f in enumerate(scn.faults)]
        self.commands = [Timed(cmd, i) for i, cmd in enumerate(scn.commands)]
        self.phase_entered: dict[str, float] = {Phase.DEPLOYED.name: 0.0}
        self.extra_load: list[tuple[float, float]] = []
        """(until_s, W) of active low-battery injections."""
        self.uplink_down_until_s = -math.inf
        self.lock = None  # set by the --ground driver: held while the software steps

    # -- construction ----------------------------------------------------------------------------------

    def _dart_config(self) -> dict[str, Any]:
        import copy

        r, v = self.orbit.sample()["r_gcrf_m"], self.orbit.sample()["v_gcrf_m_s"]
        env = copy.deepcopy(self.p2cfg["truth"]["environment"])
        env["magnetic_field"] = "igrf14"
        env["onboard_field"] = None
        m = self.scn.mission
        return {
            "orbit": {"epoch": self.scn.epoch, "r_gcrf_m": list(r), "v_gcrf_m_s": list(v)},
            "environment": env,
            "attitude": {"rate_rad_s": [math.radians(w) for w in m.tumble_rate_deg_s]},
            "control": {"period_s": m.attitude_step_s, "bdot_gain": self.scn.dart.bdot_gain,
                        "max_dipole_A_m2": self.scn.dart.max_dipole_A_m2},
        }

    def _boot(self, now_s: float, cause: str | None, heartbeat: Any) -> FlightSoftware:
        """What the processor runs at power-on and after every reset (the supervisor's ``start``)."""
        if cause is not None:  # the reset clears a lock-up
            for module in self._locked:
                self.supervisor.suppress(module, now_s)
            self._locked.clear()
        self.gnc.on_reset()
        services = Services(guidance=self.gnc, tracking=self.gnc, detumble=self.gnc)
        handlers = {UploadSpaceWeather: self._on_space_weather, RequestTelemetry: self._on_request_telemetry,
                    UpdateBdotGain: self._on_bdot_gain, UpdateLqrWeights: self._on_lqr_weights,
                    ResetMicrocontroller: self._on_reset_command}
        self.software = FlightSoftware.boot(self.hw, services, self.conops, self.store, {SPI: self.key}, now_s,
                                            cause, heartbeat, self.log, handlers=handlers, clock=self.unix_now)
        self.software.router.run_id = self.run_id
        return self.software

    def unix_now(self) -> float:
        return self.epoch_unix + self.clock.now_s

    # -- command handlers (flight side) -----------------------------------------------------------------

    def _on_space_weather(self, command: Any) -> Outcome | None:
        self.space_weather = [{"start_unix_s": s.start_unix_s, "f107_sfu": s.f107_sfu,
                               "f107_avg81_sfu": s.f107_avg81_sfu, "ap": s.ap} for s in command.samples]
        return None

    def _on_request_telemetry(self, command: Any) -> Outcome | None:
        now = self.unix_now()
        samples = self.housekeeping({int(q.set_id) for q in command.requests})
        return Outcome(housekeeping=[(now, s) for s in samples])

    def _on_bdot_gain(self, command: Any) -> Outcome | None:
        # applied by the loop at its next step: with --ground this runs on the radio's thread, and the core's
        # objects stay on the simulation's
        self._pending_gain = float(command.gain_A_m2_s_per_T)
        return None

    def _on_lqr_weights(self, command: Any) -> Outcome | None:
        # like the B-dot gain: applied by the loop at its next step (on the simulation's thread)
        self._pending_lqr = (tuple(command.q_diag), float(command.r))
        return None

    def _on_reset_command(self, command: Any) -> Outcome | None:
        # both kinds restart the software from the retained state (the watchdog's power cycle included)
        self._reset_requested = f"ground command: reset microcontroller ({command.kind.name.lower()})"
        return None

    # -- housekeeping ----------------------------------------------------------------------------------

    def housekeeping(self, set_ids: set[int] | None = None) -> list[Any]:
        """The housekeeping sets (all but errors, which the router fills) from the spacecraft's state."""
        want = set_ids or {int(s) for s in HkSet if s not in ROUTER_SETS}
        out: list[Any] = []
        st = [self.controller.status(i) for i in range(BOOM_COUNT)]
        if HkSet.POWER in want:
            solar = self.battery.spec.orbit_average_generation_W > 0.0
            out.append(PowerHk(self.battery.voltage_V(), (8.0 if solar else 0.0,) * 5,
                               100.0 * self.battery.state_of_charge()))
        if HkSet.DEPLOYER in want:
            mask = sum(1 << i for i in range(BOOM_COUNT) if self.motors.drive[i] is not MotorDrive.OFF)
            out.append(DeployerHk(tuple(s.reported_length_m for s in st),
                                  tuple(int(self.controller.motor_on_s(i)) for i in range(BOOM_COUNT)),
                                  tuple(self.motors.encoder_counts(i) for i in range(BOOM_COUNT)), mask))
        if HkSet.ADCS in want:
            out.append(AdcsHk(tuple(b * NT_PER_T for b in self.attitude.field),
                              tuple(w * DEG_PER_RAD for w in self.attitude.rate),
                              tuple(self.torquers.applied()), tuple(int(t) for t in self.torquers.on_time_s)))
        if HkSet.NAVIGATION in want:
            fix = self.gps.last_fix
            r = fix.r_gcrf_m if fix else (0.0, 0.0, 0.0)
            v = fix.v_gcrf_m_s if fix else (0.0, 0.0, 0.0)
            out.append(NavigationHk(int(self.gps.enabled and fix is not None), 8 if self.gps.enabled else 0,
                                    tuple(r), tuple(v)))
        if HkSet.GUIDANCE in want:
            out.append(self._guidance_hk())
        return out

    def _guidance_hk(self) -> GuidanceHk:
        sw = self.software
        state = sw.machine.state if sw else None
        rec = self.gnc.tracked
        lat = state.target_latitude_deg if state and state.target_latitude_deg is not None else 0.0
        lon = state.target_longitude_deg if state and state.target_longitude_deg is not None else 0.0
        if rec is None:
            return GuidanceHk(MODE_CODES[state.operating_mode] if state else 0, 0, NO_SEGMENT, 0, 0.0, lat, lon,
                              0.0, 0.0, 0)
        info = rec.info
        t = self.clock.now_s
        profile = info["profile"]
        active = next((k for k, s in enumerate(profile) if s["start_s"] <= t - info["start_s"] < s["end_s"]),
                      NO_SEGMENT)
        nxt = profile[active + 1] if active != NO_SEGMENT and active + 1 < len(profile) else None
        return GuidanceHk(MODE_CODES[state.operating_mode], len(profile), active,
                          int(self.epoch_unix + info["start_s"] + nxt["start_s"]) if nxt else 0,
                          float(nxt["cb_m2_kg"]) if nxt else 0.0, lat, lon, info["reentry_lat_deg"],
                          info["reentry_lon_deg"], int(self.epoch_unix + info["reentry_s"]))

    # -- the loop --------------------------------------------------------------------------------------

    @property
    def machine(self) -> Any:
        return self.supervisor.software.machine

    def _step_s(self, phase: Phase) -> float:
        m, h = self.scn.mission, self.scn.simulation.control_step_s
        if phase in (Phase.GUIDANCE, Phase.TRACKING, Phase.REENTRY):
            return h
        if phase in (Phase.DETUMBLE, Phase.BOOM_DEPLOY) or self.motors.running():
            return m.attitude_step_s
        if phase is Phase.DEPLOYED:
            return max(m.inhibit_release_s, m.attitude_step_s)
        if phase is Phase.MAX_DRAG_DECAY:
            step = m.decay_step_s
            sma = self.nav.value
            if sma is not None:  # finer close to the targeting horizon (the guidance starts within a step)
                above_km = (sma - self.conops.guidance_start_sma_m) / KM
                step = min(step, max(h, above_km * 0.25 * DAY_S))
            if self.extra_load or self.uplink_down_until_s > self.clock.now_s:
                step = min(step, m.wait_step_s)
            return self._until_due(max(step, h))
        return self._until_due(m.wait_step_s)

    def _until_due(self, step: float) -> float:
        """The step shortened to end at the next due injection or command (never below one second)."""
        now = self.clock.now_s
        due = [i.due_s for i in (*self.faults, *self.commands) if not i.done and i.due_s is not None
               and i.due_s > now]
        return max(min(step, min(due) - now), 1.0) if due else step

    def _inject_faults(self, t: float) -> None:
        for item in self.faults:
            f = item.spec
            if item.done or item.due_s is None or t < item.due_s:
                continue
            assert isinstance(f, FaultSpec)
            item.done = True
            detail = ""
            if f.kind == "deployer_jam":
                dep = self.deployers[f.boom]
                dep.inject_fault({"kind": "jam"}, dep.time_s)
                detail = f"boom {f.boom} jams at {dep.length_m:.2f} m"
            elif f.kind == "seu_reset":  # locked up until the watchdog resets the processor
                self.supervisor.suppress(f.module, math.inf)
                self._locked.add(f.module)
                detail = f"{f.module} locked up (no heartbeat; deadline {DEFAULT_DEADLINES_S[f.module]:.0f} s)"
            elif f.kind == "uplink_lost":
                self.uplink_down_until_s = t + f.duration_s
                detail = f"no uplink for {f.duration_s / DAY_S:.2f} days"
            elif f.kind == "low_battery":
                self.extra_load.append((t + f.duration_s, f.extra_load_W))
                detail = f"{f.extra_load_W} W load stuck on for {f.duration_s:.0f} s"
            self._sim_event(t, "injection", f.kind, detail)

    def _send_commands(self, t: float) -> None:
        for item in self.commands:
            c = item.spec
            if item.done or item.due_s is None or t < item.due_s:
                continue
            assert isinstance(c, CommandSpec)
            if c.every_s is None:
                item.done = True
            else:
                item.due_s += c.every_s * max(1, math.ceil((t - item.due_s) / c.every_s + 1e-12))
            item.count += 1
            packet = self._encode(c)
            if packet is None:
                continue
            self.ground.sent += 1
            if t < self.uplink_down_until_s:
                self.ground.lost += 1
                self._sim_event(t, "telecommand", c.command, "lost: uplink outage")
                continue
            replies = self.supervisor.software.handle(packet)
            outcome, detail = self.ground.read(replies)
            self._sim_event(t, "telecommand", c.command + (" (replayed)" if c.replay else ""),
                            outcome + (f": {detail}" if detail else ""))

    def _encode(self, c: CommandSpec) -> bytes | None:
        link = self.ground.link
        if c.replay:
            return self.ground.last_packet
        if c.command == "set_target":
            packet = link.set_deorbit_target(c.latitude_deg, c.longitude_deg)
        elif c.command == "upload_space_weather":
            now = int(self.unix_now())
            packet = link.upload_space_weather([SpaceWeatherSample(now, c.f107_sfu, c.f107_avg81_sfu, c.ap)])
        elif c.command == "change_mode":
            packet = link.change_mode(Mode[c.mode.upper()])
        elif c.command == "request_telemetry":
            packet = link.request_telemetry([HkRequest(_HK_SET[s]) for s in c.sets])
        elif c.command == "update_bdot_gain":
            packet = link.update_bdot_gain(c.gain)
        else:
            packet = link.reset_microcontroller()
        self.ground.last_packet = packet
        return packet

    def _sim_event(self, t: float, kind: str, cause: str, detail: str) -> None:
        phase = self.machine.phase.name if self.software else None
        self.sim_events.append(Event(0, t, kind, phase, None, cause, detail))

    def _schedule(self, t: float) -> None:
        phase = self.machine.phase.name
        self.phase_entered.setdefault(phase, t)
        for item in (*self.faults, *self.commands):
            if item.due_s is None and not item.done:
                base = 0.0 if item.spec.phase is None else self.phase_entered.get(item.spec.phase)
                if base is not None:
                    item.due_s = base + item.spec.after_s

    def _advance_hardware(self, t: float, dt: float) -> tuple[float, float]:
        """Holds the software's commands over [t, t + dt]; returns (mean C_b, mean load W)."""
        m = self.scn.mission
        motor_j0 = self.motors.energy_J
        if self.motors.running():
            sub, n_sub, done = m.deployer_step_s, 0, 0.0
            cb_int = 0.0
            while done < dt - 1e-9:
                h = min(sub, dt - done)
                self.motors.step(h, idle_too=False)
                done += h
                n_sub += 1
                self.controller.update(t + done)
                cb_int += h * self._cb_now()
                if not self.motors.running():
                    rest = dt - done
                    if rest > 1e-9:  # one idle step refreshes the readings; nothing moves after it
                        self.motors.step(min(rest, IDLE_STEP_S))
                        cb_int += rest * self._cb_now()
                        done = dt
            self.controller.update(t + dt)  # the controller runs every cycle, moving or not
            cb_mean = cb_int / dt if dt > 0 else self._cb_now()
        else:  # motors just stopped are stepped once more, so that their readings show them at rest
            self.motors.step(min(dt, IDLE_STEP_S), idle_too=False)
            self.controller.update(t + dt)
            cb_mean = self._cb_now()
        self.cb_actual = self._cb_now()
        if self.attitude.plant is not None:
            lengths = hw.lengths_tuple(self.motors.lengths_m())
            _, self.attitude.rate, self.attitude.field, _ = self.attitude.plant.advance(
                dt, self.torquers.applied(), list(lengths))
        for k, m_axis in enumerate(self.torquers.applied()):
            if m_axis != 0.0:
                self.torquers.on_time_s[k] += dt
        p = self.scn.power
        on = self.power.enabled
        load = p.base_load_W + p.gps_W * on[Load.GPS] + p.downlink_W * on[Load.DOWNLINK]
        load += p.torquer_full_W * self.torquers.duty()
        load += (self.motors.energy_J - motor_j0) / dt if dt > 0 else 0.0
        self.extra_load = [(until, w) for until, w in self.extra_load if until > t]
        load += sum(w * min(1.0, max(0.0, (until - t) / dt)) for until, w in self.extra_load)
        self.battery.integrate(dt, load, self.inhibits.released())
        return cb_mean, load

    def _cb_now(self) -> float:
        """The C_b the booms give now (the core's map, linear in the mean boom length)."""
        lengths = self.motors.lengths_m()
        return self.boom_map.c0 + self.boom_map.c1 * sum(lengths) / len(lengths)

    def run(self, wall_limit_s: float | None = None,
            pace: Callable[[float, float, Callable[[], bool]], None] | None = None) -> MissionResult:
        """Runs to the final altitude or ``mission.max_days``. ``pace(t_s, dt_s, interrupted)`` (the
        ``--ground`` driver) is called after each step to slow the mission down (``interrupted()``: Ctrl-C
        was pressed; stop waiting). After Ctrl-C the run ends at the step under way; the summary says
        ``interrupted``."""
        with deferred_interrupt() as interrupted:
            self.gnc.interrupted = interrupted
            try:
                return self._run(wall_limit_s, pace, interrupted)
            finally:
                self.gnc.interrupted = None

    def _run(self, wall_limit_s: float | None, pace: Callable[[float, float, Callable[[], bool]], None] | None,
             interrupted: Callable[[], bool]) -> MissionResult:
        started = time.perf_counter()
        scn, m = self.scn, self.scn.mission
        end_s = m.max_days * DAY_S
        rec = Recorder(self)
        t = 0.0
        sample = self.orbit.sample()
        first_alt = sample["altitude_m"]
        final_alt = scn.simulation.final_altitude_km * KM
        crossing_phase: str | None = None
        while True:
            self.clock.now_s = t
            self._schedule(t)
            self._inject_faults(t)
            try:
                if self.lock is not None:
                    with self.lock:
                        self._fsw_step(t)
                else:
                    self._fsw_step(t)
            except GenerationInterrupted:  # Ctrl-C during a guidance generation: the run ends before this step
                break
            self._schedule(t)
            phase = self.machine.phase
            if phase in PASSIVE_PHASES and self.attitude.plant is not None:
                self.attitude.passive()
            if self.gnc.tracked is not None and phase is Phase.TRACKING:
                self.orbit.track_sample(self.gnc.tracked.guidance)  # the core keeps the largest
            rec.row(t, sample, phase)
            if sample["stopped"] or t >= end_s:
                break
            if wall_limit_s is not None and time.perf_counter() - started > wall_limit_s:
                break
            if interrupted():
                break
            dt = min(self._step_s(phase), end_s - t)
            motor_j0 = self.motors.energy_J
            cb_mean, _ = self._advance_hardware(t, dt)
            rec.motor_J[phase.name] = rec.motor_J.get(phase.name, 0.0) + self.motors.energy_J - motor_j0
            before = self.orbit.crossing()
            sample = self.orbit.advance(dt, cb_mean)
            if before is None and self.orbit.crossing() is not None:
                crossing_phase = phase.name
            t = sample["t_s"]
            if self.nav.value is not None and self.nav.value - self.conops.reentry_sma_m < 30 * KM:
                self.nav.update_s = min(self.nav.update_s, scn.simulation.control_step_s)
            if pace is not None and not interrupted():
                pace(t, dt, interrupted)
            if self.progress is not None:
                self.progress(max(t / end_s, (first_alt - sample["altitude_m"]) / (first_alt - final_alt)))
        if interrupted() and rec.rows["t_s"] and rec.rows["t_s"][-1] < t:  # the state where it stopped
            rec.row(t, sample, self.machine.phase, force=True)
        wall = time.perf_counter() - started
        result = rec.finish(t, sample, wall, crossing_phase)
        result.summary["interrupted"] = interrupted()
        return result

    def _fsw_step(self, t: float) -> None:
        if self._pending_gain is not None:
            self.gnc.set_bdot_gain(self._pending_gain)
            self._pending_gain = None
        if self._pending_lqr is not None:
            (q_diag, r), self._pending_lqr = self._pending_lqr, None
            try:
                self.gnc.set_lqr_weights(q_diag, r)
                detail = f"LQR weights Q = {list(q_diag)}, R = {r:g} in use"
            except Exception as exc:  # noqa: BLE001 - the core refuses weights it cannot make a gain of
                detail = f"LQR weights refused by the tracker, previous ones kept: {exc}"
            self._sim_event(t, "lqr_weights", "ground command", detail)
        self.supervisor.step(t)
        self._send_commands(t)
        if self._reset_requested is not None:
            cause, self._reset_requested = self._reset_requested, None
            self.supervisor.reset(t, cause)


class Recorder:
    """Telemetry rows (at most one per ``mission.telemetry_step_s``, plus one at every phase change) and the
    summary at the end."""

    def __init__(self, sim: MissionSimulation) -> None:
        self.sim = sim
        self.rows: dict[str, list[Any]] = {k: [] for k in (
            "t_s", "t_days", "phase", "phase_code", "mode", "mode_code", "soc", "battery_voltage_V",
            "shedding", "rate_deg_s", "boom0_m", "boom1_m", "boom2_m", "boom3_m", "boom0_cmd_m", "boom1_cmd_m",
            "boom2_cmd_m", "boom3_cmd_m", "cb_actual_m2_kg", "cb_command_m2_kg", "cb_guidance_m2_kg",
            "altitude_km", "lat_deg", "lon_deg", "nav_sma_km", "density_error", "density_error_est", "resets",
            "gps_on", "torquers_on", "motors_on", "downlink_on")}
        self.next_t = 0.0
        self.last_phase: str | None = None
        self.min_soc = 1.0
        self.shed_s = 0.0
        self.last_t = 0.0
        self.cb_max = 0.0
        self.motor_J: dict[str, float] = {}
        """Boom-motor energy drawn in each phase."""

    def row(self, t: float, sample: dict[str, Any], phase: Phase, force: bool = False) -> None:
        sim = self.sim
        machine = sim.machine
        soc = sim.battery.state_of_charge()
        self.min_soc = min(self.min_soc, soc)
        if machine.state.shedding:
            self.shed_s += t - self.last_t
        self.last_t = t
        self.cb_max = max(self.cb_max, sim.cb_actual)
        if t < self.next_t and phase.name == self.last_phase and not sample["stopped"] and not force:
            return
        self.next_t = t + sim.scn.mission.telemetry_step_s
        self.last_phase = phase.name
        st = [sim.controller.status(i) for i in range(BOOM_COUNT)]
        cmd = sim.gnc.last_command if phase is Phase.TRACKING else {}
        on = sim.power.enabled
        values = {
            "t_s": t, "t_days": t / DAY_S, "phase": phase.name, "phase_code": PHASE_CODES[phase.name],
            "mode": machine.state.operating_mode, "mode_code": MODE_CODES[machine.state.operating_mode],
            "soc": soc, "battery_voltage_V": sim.battery.voltage_V(), "shedding": bool(machine.state.shedding),
            "rate_deg_s": math.sqrt(sum(w * w for w in sim.attitude.rate)) * DEG_PER_RAD,
            "cb_actual_m2_kg": sim.cb_actual, "cb_command_m2_kg": cmd.get("cb_command_m2_kg", math.nan),
            "cb_guidance_m2_kg": cmd.get("cb_guidance_m2_kg", math.nan),
            "altitude_km": sample["altitude_m"] / KM, "lat_deg": sample["lat_deg"], "lon_deg": sample["lon_deg"],
            "nav_sma_km": (sim.nav.value / KM) if sim.nav.value is not None else math.nan,
            "density_error": sample["density_error"], "density_error_est": cmd.get("density_error_est", math.nan),
            "resets": machine.state.reset_count, "gps_on": bool(on[Load.GPS]),
            "torquers_on": bool(on[Load.TORQUERS]), "motors_on": bool(on[Load.BOOM_MOTORS]),
            "downlink_on": bool(on[Load.DOWNLINK]),
        }
        for i in range(BOOM_COUNT):
            values[f"boom{i}_m"] = st[i].reported_length_m
            values[f"boom{i}_cmd_m"] = st[i].commanded_length_m
        for k, v in values.items():
            self.rows[k].append(v)

    def events(self) -> list[dict[str, Any]]:
        fsw = [dict(e.to_dict(), source="fsw") for e in self.sim.log.events]
        sim = [dict(e.to_dict(), source="simulator") for e in self.sim.sim_events]
        for e in sim:
            e.pop("seq")
        merged = sorted(fsw + sim, key=lambda e: (e["time_s"], e["source"] != "fsw", e.get("seq", 0)))
        for e in merged:  # beside the mission time, the UTC (leap seconds not counted, as in the summary)
            e["utc"] = _utc(self.sim.epoch_unix + e["time_s"])
        return merged

    def finish(self, t_end: float, sample: dict[str, Any], wall_s: float, crossing_phase: str | None) -> MissionResult:
        from deorbit import _native
        from deorbit.analysis.score import MissionOutcome, score

        sim, scn = self.sim, self.sim.scn
        max_track_err_m = sim.orbit.max_tracking_error_m  # over the TRACKING samples (the core's)
        machine = sim.machine
        state = machine.state
        transitions = [e for e in sim.log.events if e.kind == "transition"]
        durations: dict[str, float] = {}
        entered: list[tuple[str, float]] = [(Phase.DEPLOYED.name, 0.0)] + [(e.target, e.time_s) for e in transitions]
        for k, (name, t0) in enumerate(entered):
            t1 = entered[k + 1][1] if k + 1 < len(entered) else t_end
            durations[name] = durations.get(name, 0.0) + (t1 - t0)
        target = (state.target_latitude_deg, state.target_longitude_deg)
        crossing = sim.orbit.crossing()
        reentered = bool(sample["stopped"])
        guidances = [dict(rec.info, profile_id=pid, kept_from=rec.kept_from)
                     for pid, rec in sorted(sim.gnc.profiles.items())]
        first = next((g for g in guidances if g["kept_from"] is None), None)
        last = sim.gnc.tracked
        # the crossings scored by the core as the P2 closed loop scores them (docs/mission.md)
        metrics = sim.orbit.reentry_metrics(last.guidance if last is not None else None, *target)
        tracking_err_120 = None
        reentry: dict[str, Any] = {}
        if crossing is not None:
            tc, lat, lon, _ = crossing
            at120 = metrics["deorbit_altitude"]
            reentry = {"t_days": tc / DAY_S, "utc": _utc(sim.epoch_unix + tc), "lat_deg": lat, "lon_deg": lon,
                       "phase_at_crossing": crossing_phase}
            if target[0] is not None:
                reentry["miss_target_km"] = at120["miss_target_m"] / KM
            if last is not None:
                if at120["tracking_error_m"] is not None:
                    tracking_err_120 = at120["tracking_error_m"] / KM
                reentry["miss_guidance_km"] = at120["miss_guidance_m"] / KM
        miss90 = None
        if reentered and target[0] is not None:
            miss90 = metrics["final_altitude"]["miss_target_m"] / KM
        detumbled = any(e.source == Phase.DETUMBLE.name and e.target == Phase.BOOM_DEPLOY.name for e in transitions)
        held120 = crossing_phase in (Phase.TRACKING.name, Phase.GUIDANCE.name)
        held90 = reentered and machine.phase in (Phase.TRACKING, Phase.GUIDANCE)
        tracked = any(e.target == Phase.TRACKING.name for e in transitions)
        device = sim.p2cfg["device"]
        cb_full = _native.cb_from_boom_lengths_m2_kg([device["boom_length_max_m"]] * BOOM_COUNT, device)
        outcome = MissionOutcome(
            cb_max_m2_kg=self.cb_max, cb_expected_m2_kg=cb_full,
            deorbited_in_interval=reentered,
            detumbled_below_1rpm=detumbled,
            velocity_alignment_error_deg=None, nadir_error_deg=None,
            tracking_error_km=(max_track_err_m / KM) if tracked else None,
            target_error_km_at_90km=miss90,
            tracking_held_to_120km=held120 if miss90 is not None else None,
            tracking_held_to_90km=(held90 and held120) if miss90 is not None else None,
            notes=(("velocity and nadir alignment are not simulated in the mission (the dart flies passively "
                    "after boom deployment): see scenarios/d3/passive.toml and `deorbit score`"),
                   "de-orbit within the interval: re-entered before mission.max_days"),
        )
        scored = score(outcome)
        g = sim.ground
        summary = {
            "kind": "mission", "name": scn.name,
            "reentered": reentered,
            "final_phase": machine.phase.name,
            "final_mode": state.operating_mode,
            "success_score_percent": scored["total_pct"],
            "resets": state.reset_count,
            "faults_detected": dict(sorted(state.fault_counts.items())),
            "mission_elapsed_days": t_end / DAY_S,
            "wall_time_s": wall_s,
            "epoch": scn.epoch,
            "deploy_altitude_km": scn.mission.deploy_altitude_km,
            "targeting_horizon_km": sim.horizon_m / KM,
            "phase_first_entry_days": {k: v / DAY_S for k, v in sim.phase_entered.items()},
            "phase_durations_days": {k: v / DAY_S for k, v in durations.items()},
            "target": {"lat_deg": target[0], "lon_deg": target[1]},
            "reentry_120km": reentry,
            "final_altitude_km": sample["altitude_m"] / KM,
            "miss_target_km_at_90km": miss90,
            "guidance_error_km": first["error_m"] / KM if first else None,
            "final_guidance_error_km": last.info["error_m"] / KM if last else None,
            "guidances_generated": sim.gnc.generations,
            "guidances_kept": sim.gnc.kept,
            "guidance_compute_s": sim.gnc.guidance_compute_s,
            "tracking_error_km_at_120km": tracking_err_120,
            "max_tracking_error_km": (max_track_err_m / KM) if tracked else None,
            "min_battery_soc": self.min_soc,
            "load_shedding_s": self.shed_s,
            "boom_motor_energy_Wh_by_phase": {k: v / hw.WH_J for k, v in sorted(self.motor_J.items())},
            "tracking_motor_mean_W": (self.motor_J.get(Phase.TRACKING.name, 0.0) / durations[Phase.TRACKING.name]
                                      if durations.get(Phase.TRACKING.name) else None),
            "boom_motor_on_s": [sim.controller.motor_on_s(i) for i in range(BOOM_COUNT)],
            "booms_excluded": [i for i in range(BOOM_COUNT) if state.boom_excluded[i]],
            "boom_lengths_m": [sim.controller.status(i).reported_length_m for i in range(BOOM_COUNT)],
            "cb_max_m2_kg": self.cb_max, "cb_full_deployment_m2_kg": cb_full,
            "commands": {"sent": g.sent, "executed": g.executed, "failed": g.failed,
                         "refused": dict(sorted(g.refused.items())), "lost_in_outage": g.lost,
                         "housekeeping_reports": g.housekeeping},
            "ground_commands": {"received": g.from_yamcs, "outcomes": dict(sorted(g.ground_outcomes.items()))},
            "anti_replay_last_accepted": dict(sorted(state.replay_last_accepted.items())),
            "run_id": sim.run_id,
            "interrupted": False,
            "beacons": sim.radio.beacons,
            "injections": [{"kind": i.spec.kind, "phase": i.spec.phase, "after_s": i.spec.after_s,
                            "done": i.done, "at_days": None if i.due_s is None else i.due_s / DAY_S}
                           for i in sim.faults],
            "score": scored,
            "score_outcome": {k: v for k, v in vars(outcome).items() if k != "notes"},  # `deorbit score` reads it
            "phase_codes": PHASE_CODES,
        }
        return MissionResult(self.rows, self.events(), summary, guidances)


def _utc(unix_s: float) -> str:
    return _dt.datetime.fromtimestamp(unix_s, _dt.UTC).isoformat().replace("+00:00", "Z")

