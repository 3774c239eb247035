"""The ConOps state machine (D3 paper §8.1, Fig 21) against a small scripted fake satellite.

The fake is not physics: the body rate decays while the torquers push, booms move at 1 cm/s towards their
command, and the semi-major axis decays at a scripted rate (time-compressed so that a whole mission is a
few thousand 10 s steps). ``test_fsw_watchdog`` reuses it.
"""

from __future__ import annotations

import ast
import copy
import itertools
import json
import math
import subprocess
import sys
from dataclasses import dataclass, field
from pathlib import Path

import pytest
from deorbit.fsw import conops
from deorbit.fsw.conops import (
    FAULT_REACTIONS,
    LOADS_SHED,
    ConopsConfig,
    ConopsMachine,
    Fault,
    OperatingMode,
    Phase,
    SafeReason,
    Services,
)
from deorbit.fsw.deployer import COUNT_LENGTH_M, DeployerController
from deorbit.fsw.hardware import (
    BOOM_COUNT,
    BoomFault,
    BoomStatus,
    CommandKind,
    GpsFix,
    GroundCommand,
    GuidanceRequest,
    GuidanceResult,
    Hardware,
    Load,
    MotorDrive,
)
from deorbit.fsw.watchdog import EventLog, MemoryStore, RetainedState

ROOT = Path(__file__).resolve().parents[2]
EARTH_M = conops.EARTH_EQUATORIAL_RADIUS_M
DT_S = 10.0
START_SMA_M = EARTH_M + 400e3
GUIDANCE_SMA_M = EARTH_M + 250e3
INITIAL_RATE_RAD_S = 0.3
RATE_TAU_S = 600.0
BOOM_SPEED_M_S = 0.01
DECAY_M_S = 50.0


@dataclass
class FakeSat:
    """Implements every protocol of :class:`deorbit.fsw.hardware.Hardware` on one scripted state."""

    t_s: float = 0.0
    soc: float = 0.8
    volts: float = 8.0
    inhibits: bool = False
    antenna_up: bool = False
    antenna_fires: int = 0
    antenna_works: bool = True
    rate_rad_s: float = INITIAL_RATE_RAD_S
    sma_m: float | None = START_SMA_M
    decay_m_s: float = DECAY_M_S
    boom_cmd_m: list[float] = field(default_factory=lambda: [0.0] * BOOM_COUNT)
    boom_len_m: list[float] = field(default_factory=lambda: [0.0] * BOOM_COUNT)
    boom_current_A: list[float] = field(default_factory=lambda: [0.0] * BOOM_COUNT)
    boom_flags: list[BoomFault] = field(default_factory=lambda: [BoomFault.NONE] * BOOM_COUNT)
    boom_commands: list[tuple[float, int, float]] = field(default_factory=list)
    boom_stops: list[tuple[float, int]] = field(default_factory=list)
    dipole: tuple[float, float, float] = (0.0, 0.0, 0.0)
    loads: dict[Load, bool] = field(default_factory=dict)
    beacons: list[dict] = field(default_factory=list)
    downlinks: list[dict] = field(default_factory=list)
    uplink: list[GroundCommand] = field(default_factory=list)
    fix_r_m: tuple[float, float, float] | None = None
    """The GPS position, if not the scripted one (on the equator at the semi-major axis)."""
    fix_age_s: float | None = 0.0
    """Age of the GPS fix; None: no fix."""

    # -- protocols
    def met_s(self) -> float:
        return self.t_s

    def state_of_charge(self) -> float:
        return self.soc

    def voltage_V(self) -> float:
        return self.volts

    def released(self) -> bool:
        return self.inhibits

    def deploy(self) -> None:
        self.antenna_fires += 1
        self.antenna_up = self.antenna_works

    def deployed(self) -> bool:
        return self.antenna_up

    def beacon(self, payload) -> None:
        self.beacons.append(dict(payload))

    def downlink(self, payload) -> None:
        self.downlinks.append(dict(payload))

    def poll_uplink(self) -> list[GroundCommand]:
        out, self.uplink = self.uplink, []
        return out

    def body_rate_rad_s(self) -> tuple[float, float, float]:
        return (self.rate_rad_s, 0.0, 0.0)

    def field_body_T(self) -> tuple[float, float, float]:
        return (2e-5, 0.0, 3e-5)

    def command_dipole_A_m2(self, dipole) -> None:
        self.dipole = tuple(dipole)

    def command_length_m(self, boom: int, length_m: float) -> None:
        self.boom_cmd_m[boom] = length_m
        self.boom_commands.append((self.t_s, boom, length_m))

    def stop(self, boom: int) -> None:
        self.boom_cmd_m[boom] = self.boom_len_m[boom]
        self.boom_stops.append((self.t_s, boom))

    def status(self, boom: int) -> BoomStatus:
        return BoomStatus(self.boom_cmd_m[boom], self.boom_len_m[boom], self.boom_current_A[boom],
                          self.boom_flags[boom])

    def fix(self) -> GpsFix | None:
        if self.fix_age_s is None:
            return None
        r = self.fix_r_m if self.fix_r_m is not None else (self.sma_m or 0.0, 0.0, 0.0)
        return GpsFix(self.t_s - self.fix_age_s, r, (0.0, 7600.0, 0.0))

    def semi_major_axis_m(self) -> float | None:
        return self.sma_m

    def set_enabled(self, load: Load, enabled: bool) -> None:
        self.loads[load] = enabled

    # -- the scripted world
    def advance(self, dt_s: float) -> None:
        self.t_s += dt_s
        if any(self.dipole):
            self.rate_rad_s *= math.exp(-dt_s / RATE_TAU_S)
        if self.loads.get(Load.BOOM_MOTORS):
            for i in range(BOOM_COUNT):
                step = max(-BOOM_SPEED_M_S * dt_s, min(BOOM_SPEED_M_S * dt_s, self.boom_cmd_m[i] - self.boom_len_m[i]))
                self.boom_len_m[i] += step
        if self.sma_m is not None:  # decay: a fifth of the rate with the booms in, all of it with them out
            deployed = sum(self.boom_len_m) / (BOOM_COUNT * conops.BOOM_FULL_LENGTH_M)
            self.sma_m -= self.decay_m_s * dt_s * (0.2 + 0.8 * deployed)

    def hardware(self) -> Hardware:
        return Hardware(self, self, self, self, self, self, self, self, self, self, self)


@dataclass
class FakeGuidance:
    fail_first: int = 0
    requests: list[GuidanceRequest] = field(default_factory=list)

    def generate(self, request: GuidanceRequest) -> GuidanceResult:
        self.requests.append(request)
        ok = len(self.requests) > self.fail_first
        return GuidanceResult(ok, "" if ok else "no convergence")


@dataclass
class FakeTracking:
    starts: list[tuple[int, float]] = field(default_factory=list)
    raise_until_s: float = -1.0

    def start(self, profile_id: int, met_s: float) -> None:
        self.starts.append((profile_id, met_s))

    def boom_lengths_m(self, met_s: float) -> list[float]:
        if met_s < self.raise_until_s:
            raise RuntimeError("tracker stuck")
        length = 2.0 + 0.5 * math.sin(met_s / 500.0)
        return [length] * BOOM_COUNT


@dataclass
class FakeDetumble:
    def dipole_A_m2(self, field_body_T, met_s: float) -> tuple[float, float, float]:
        return (0.0, 0.1, 0.0)


def config(**kw: object) -> ConopsConfig:
    return ConopsConfig(guidance_start_sma_m=GUIDANCE_SMA_M, guidance_refresh_s=1000.0, **kw)  # type: ignore[arg-type]


@dataclass
class Rig:
    sat: FakeSat
    services: Services
    cfg: ConopsConfig
    store: MemoryStore
    log: EventLog
    machine: ConopsMachine

    def run_until(self, done, limit_s: float = 2e5) -> None:
        """Steps every DT_S until ``done(rig)`` holds (fails the test at ``limit_s``)."""
        while not done(self):
            assert self.sat.t_s < limit_s, f"stuck in {self.machine.phase} at {self.sat.t_s} s"
            self.sat.advance(DT_S)
            self.machine.step(self.sat.t_s)

    def run_for(self, duration_s: float) -> None:
        end = self.sat.t_s + duration_s
        self.run_until(lambda r: r.sat.t_s >= end - 1e-9)

    def until_phase(self, phase: Phase, limit_s: float = 2e5) -> None:
        self.run_until(lambda r: r.machine.phase is phase, limit_s)

    def events(self, kind: str) -> list:
        return [e for e in self.log.events if e.kind == kind]


def make_rig(sat: FakeSat | None = None, guidance: FakeGuidance | None = None, **cfg_kw: object) -> Rig:
    sat = FakeSat() if sat is None else sat
    services = Services(FakeGuidance() if guidance is None else guidance, FakeTracking(), FakeDetumble())
    cfg, store, log = config(**cfg_kw), MemoryStore(), EventLog()
    machine = ConopsMachine.boot(sat.hardware(), services, cfg, store, 0.0, log=log)
    sat.inhibits = True
    return Rig(sat, services, cfg, store, log, machine)


_CHECKPOINTS: dict[Phase, Rig] = {}


def rig_at(phase: Phase) -> Rig:
    """A copy of the nominal mission just after it entered ``phase`` (each checkpoint is run once)."""
    if phase not in _CHECKPOINTS:
        rig = make_rig()
        rig.until_phase(phase)
        _CHECKPOINTS[phase] = rig
    return copy.deepcopy(_CHECKPOINTS[phase])


def transitions(rig: Rig) -> list[tuple[str, str, str]]:
    return [(e.source, e.target, e.cause) for e in rig.log.transitions()]


NOMINAL = [
    ("DEPLOYED", "WAIT", "inhibit switches released: power on, charging"),
    ("WAIT", "ANTENNA", "mandatory post-deployment wait over"),
    ("ANTENNA", "BEACON", "antennas deployed"),
    ("BEACON", "DETUMBLE", "beacon on and power sufficient for detumble"),
    ("DETUMBLE", "BOOM_DEPLOY", "rate below the boom-deployment threshold"),
    ("BOOM_DEPLOY", "MAX_DRAG_DECAY", "booms deployed and attitude settled: torquers off"),
    ("MAX_DRAG_DECAY", "GUIDANCE", "semi-major axis at the targeting horizon"),
    ("GUIDANCE", "TRACKING", "guidance generated"),
]


def test_nominal_mission_reaches_reentry_with_the_causes_in_order(tmp_path: Path) -> None:
    rig = rig_at(Phase.REENTRY)
    got = transitions(rig)
    refresh = [("TRACKING", "GUIDANCE", "guidance refresh (schedule or ground request)"),
               ("GUIDANCE", "TRACKING", "guidance generated")]
    n_refresh = (len(got) - len(NOMINAL) - 1) // 2
    assert n_refresh >= 1
    assert got == NOMINAL + refresh * n_refresh + [
        (got[-1][0], "REENTRY", "re-entry: GPS altitude at the de-orbit altitude")]
    t = {e.target: e.time_s for e in reversed(rig.log.transitions())}
    assert t["ANTENNA"] - t["WAIT"] == pytest.approx(rig.cfg.post_deploy_wait_s, abs=DT_S)
    assert rig.sat.dipole == (0.0, 0.0, 0.0), "torquers off after the booms settled"
    profiles = [r.profile_id for r in rig.services.guidance.requests]
    assert profiles == list(range(1, n_refresh + 2))
    assert [p for p, _ in rig.services.tracking.starts] == profiles, "each new profile is tracked"
    assert rig.sat.beacons and rig.sat.beacons[-1]["phase"] in ("TRACKING", "REENTRY")
    assert rig.store.load()["phase"] == "REENTRY"
    path = tmp_path / "events.jsonl"
    rig.log.write_jsonl(path)
    lines = [json.loads(line) for line in path.read_text().splitlines()]
    assert [(d["from"], d["to"], d["cause"]) for d in lines if d["kind"] == "transition"] == got
    assert [d["seq"] for d in lines] == list(range(1, len(lines) + 1))


def test_phase_entry_conditions_of_fig_21() -> None:
    rig = rig_at(Phase.BOOM_DEPLOY)
    assert rig.sat.rate_rad_s < rig.cfg.detumble_rate_rad_s
    rig.until_phase(Phase.MAX_DRAG_DECAY)
    assert all(abs(x - rig.cfg.boom_full_length_m) <= rig.cfg.boom_length_tolerance_m for x in rig.sat.boom_len_m)
    assert rig.sat.rate_rad_s < rig.cfg.settle_rate_rad_s
    assert not rig.sat.loads[Load.TORQUERS]
    rig.until_phase(Phase.GUIDANCE)
    assert rig.sat.sma_m <= GUIDANCE_SMA_M
    rig.until_phase(Phase.TRACKING)
    rig.run_for(200.0)
    want = round((2.0 + 0.5 * math.sin(rig.sat.t_s / 500.0)) / conops.BOOM_QUANTUM_M) * conops.BOOM_QUANTUM_M
    assert rig.sat.boom_cmd_m[0] == pytest.approx(want, abs=conops.BOOM_QUANTUM_M + 1e-9)


def test_the_machine_is_deterministic() -> None:
    a, b = rig_at(Phase.REENTRY), make_rig()  # the nominal checkpoint and a fresh run
    b.until_phase(Phase.REENTRY)
    assert a.log.to_jsonl() == b.log.to_jsonl()


def test_antennas_wait_for_power_then_deploy() -> None:
    rig = make_rig(FakeSat(soc=0.4))
    rig.until_phase(Phase.ANTENNA)
    rig.run_for(3 * 3600.0)
    assert rig.machine.phase is Phase.ANTENNA and rig.sat.antenna_fires == 0
    assert [e.cause for e in rig.events("waiting")] == ["charge too low to deploy antennas"]
    rig.sat.soc = 0.8
    rig.run_for(2 * DT_S)
    assert rig.sat.antenna_fires == 1 and rig.machine.phase is Phase.BEACON


def test_unconfirmed_antenna_is_retried_then_the_beacon_starts_anyway() -> None:
    rig = make_rig(FakeSat(antenna_works=False))
    rig.until_phase(Phase.BEACON)
    fires = [e.time_s for e in rig.events("antenna_deploy")]
    assert len(fires) == rig.cfg.antenna_max_attempts
    assert all(b - a >= rig.cfg.antenna_retry_s for a, b in itertools.pairwise(fires))
    assert transitions(rig)[-1][2] == "antenna deployment unconfirmed after the last attempt: beacon anyway"


def test_detumble_waits_for_power() -> None:
    rig = make_rig(FakeSat(soc=0.52))
    rig.until_phase(Phase.BEACON)
    rig.run_for(3600.0)
    assert rig.machine.phase is Phase.BEACON, "no detumble below detumble_min_soc"
    rig.sat.soc = 0.8
    rig.run_for(2 * DT_S)
    assert rig.machine.phase is Phase.DETUMBLE and rig.sat.loads[Load.TORQUERS]
    rig.run_for(60.0)
    rate = rig.sat.rate_rad_s
    rig.sat.soc = 0.52
    rig.run_for(1800.0)
    assert rig.machine.phase is Phase.DETUMBLE
    assert rig.sat.dipole == (0.0, 0.0, 0.0) and not rig.sat.loads[Load.TORQUERS]
    assert rig.sat.rate_rad_s == pytest.approx(rate, rel=0.05), "no damping while paused"
    rig.sat.soc = 0.8
    rig.until_phase(Phase.BOOM_DEPLOY)


def test_load_shedding_below_50_percent_with_hysteresis() -> None:
    rig = rig_at(Phase.MAX_DRAG_DECAY)
    rig.sat.decay_m_s = 0.0
    shed = LOADS_SHED[Phase.MAX_DRAG_DECAY]
    assert shed and all(rig.sat.loads[ld] for ld in shed)
    for soc, shedding in [(0.55, False), (0.49, True), (0.55, True), (0.59, True), (0.61, False), (0.55, False)]:
        rig.sat.soc = soc
        rig.run_for(DT_S)
        assert rig.machine.state.shedding is shedding, soc
        assert all(rig.sat.loads[ld] is not shedding for ld in shed), soc
    assert len(rig.events("load_shed")) == 1 and len(rig.events("load_restore")) == 1
    assert rig.machine.state.fault_counts[Fault.BATTERY_LOW.name] == 1


def test_tracking_keeps_the_boom_motors_while_shedding() -> None:
    rig = rig_at(Phase.TRACKING)
    rig.sat.soc = 0.45
    rig.run_for(DT_S)
    assert rig.machine.state.shedding
    assert rig.sat.loads[Load.BOOM_MOTORS] and rig.sat.loads[Load.GPS] and not rig.sat.loads[Load.DOWNLINK]


@pytest.mark.parametrize("soc, volts", [(0.25, 8.0), (0.6, 6.0)])
def test_battery_critical_goes_safe_and_resumes_when_recovered(soc: float, volts: float) -> None:
    rig = rig_at(Phase.DETUMBLE)
    rig.sat.soc, rig.sat.volts = soc, volts
    rig.run_for(DT_S)
    assert rig.machine.phase is Phase.SAFE
    assert rig.machine.state.safe_reason == SafeReason.BATTERY.name
    assert rig.machine.state.resume_phase == "DETUMBLE"
    assert rig.sat.dipole == (0.0, 0.0, 0.0) and not any(rig.sat.loads.values())
    rig.sat.soc, rig.sat.volts = 0.6, 8.0  # above the critical level but below safe_exit_soc
    rig.run_for(3600.0)
    assert rig.machine.phase is Phase.SAFE
    rig.sat.soc = 0.7
    rig.run_for(DT_S)
    assert transitions(rig)[-1] == ("SAFE", "DETUMBLE", "battery recovered: resume")
    rig.run_for(rig.cfg.beacon_period_s)
    assert rig.sat.beacons[-1]["phase"] == "DETUMBLE"


def _tracking_rig() -> Rig:
    rig = rig_at(Phase.TRACKING)
    rig.run_for(100.0)
    return rig


@pytest.mark.parametrize("flag", [BoomFault.JAM, BoomFault.ENCODER_CONTACT_LOST, BoomFault.ENCODER_DEAD,
                                  BoomFault.CHANNEL_MISMATCH])
def test_boom_fault_reactions_follow_the_table(flag: BoomFault) -> None:
    rig = _tracking_rig()
    fault = conops.BOOM_FLAG_FAULTS[flag]
    reaction = FAULT_REACTIONS[fault]
    rig.sat.boom_flags[2] = flag
    n_stops, t_fault = len(rig.sat.boom_stops), rig.sat.t_s + DT_S
    rig.run_for(DT_S)
    faults = [e for e in rig.events("fault") if e.cause == fault.value]
    assert len(faults) == 1 and "boom 2" in faults[0].detail
    assert ((t_fault, 2) in rig.sat.boom_stops[n_stops:]) is reaction.stop_boom
    assert rig.machine.state.boom_excluded[2] is reaction.exclude_boom
    assert (rig.machine.phase is Phase.SAFE) is reaction.go_safe
    rig.run_for(600.0)
    assert len([e for e in rig.events("fault") if e.cause == fault.value]) == 1, "latched, logged once"
    later = [b for t, b, _ in rig.sat.boom_commands if t > t_fault]
    if not reaction.go_safe:
        assert rig.machine.phase is Phase.TRACKING
        assert (2 in later) is not reaction.exclude_boom
        assert {0, 1, 3} <= set(later)


def test_stall_current_is_detected_as_a_jam() -> None:
    rig = rig_at(Phase.BOOM_DEPLOY)
    rig.run_for(3 * DT_S)
    rig.sat.boom_current_A[1] = 0.5
    rig.run_for(DT_S)
    assert rig.machine.state.boom_faults[1] == int(BoomFault.JAM) and rig.machine.state.boom_excluded[1]
    rig.sat.boom_current_A[1] = 0.0
    rig.until_phase(Phase.MAX_DRAG_DECAY)  # the three healthy booms are enough to go on
    assert rig.sat.boom_len_m[1] < 1.0


def test_too_few_healthy_booms_goes_safe() -> None:
    rig = _tracking_rig()
    for i in (0, 1):
        rig.sat.boom_flags[i] = BoomFault.JAM
    rig.run_for(DT_S)
    assert rig.machine.phase is Phase.TRACKING, "two healthy booms remain"
    rig.sat.boom_flags[3] = BoomFault.JAM
    rig.run_for(DT_S)
    assert rig.machine.phase is Phase.SAFE
    assert transitions(rig)[-1][2] == "fault reaction requests SAFE"
    assert rig.log.transitions()[-1].detail == Fault.TOO_FEW_BOOMS.value


def test_guidance_failures_back_off_then_go_safe() -> None:
    rig = make_rig(guidance=FakeGuidance(fail_first=99))
    rig.until_phase(Phase.GUIDANCE)
    rig.until_phase(Phase.SAFE)
    times = [r.met_s for r in rig.services.guidance.requests]
    assert len(times) == rig.cfg.guidance_max_attempts
    gaps = [b - a for a, b in itertools.pairwise(times)]
    want = [rig.cfg.guidance_retry_s * rig.cfg.guidance_backoff ** k for k in range(len(gaps))]
    assert gaps == pytest.approx(want, abs=DT_S)
    assert transitions(rig)[-1] == ("GUIDANCE", "SAFE", "guidance generation failed after retries")
    assert rig.machine.state.safe_reason == SafeReason.GUIDANCE_FAILED.name


def test_failed_refresh_keeps_tracking_the_previous_profile() -> None:
    guidance = FakeGuidance()
    rig = make_rig(guidance=guidance)
    rig.until_phase(Phase.TRACKING)
    guidance.fail_first = 99
    rig.sat.uplink.append(GroundCommand(CommandKind.REFRESH_GUIDANCE))
    rig.run_for(DT_S)
    assert rig.machine.phase is Phase.GUIDANCE
    rig.until_phase(Phase.TRACKING)
    assert transitions(rig)[-1][2] == "guidance refresh failed: keep tracking the previous profile"
    assert rig.machine.state.guidance_profile_id == 1
    assert rig.services.tracking.starts[-1][0] == 1


def test_ground_commands_force_the_phase_and_bad_ones_are_rejected() -> None:
    rig = rig_at(Phase.DETUMBLE)
    rig.sat.uplink += [GroundCommand(CommandKind.FORCE_PHASE, {"phase": "warp"}),
                       GroundCommand(CommandKind.FORCE_PHASE, {"phase": "max_drag_decay"})]
    rig.run_for(DT_S)
    assert [e.cause for e in rig.events("command_rejected")] == ["force_phase"]
    assert transitions(rig)[-1] == ("DETUMBLE", "MAX_DRAG_DECAY", "ground command: force phase")
    rig.sat.uplink.append(GroundCommand(CommandKind.FORCE_PHASE, {"phase": "safe"}))
    rig.run_for(DT_S)
    assert rig.machine.phase is Phase.SAFE and rig.machine.state.safe_reason == SafeReason.GROUND.name
    rig.sat.uplink.append(GroundCommand(CommandKind.EXIT_SAFE))
    rig.run_for(DT_S)
    assert transitions(rig)[-1] == ("SAFE", "MAX_DRAG_DECAY", "ground command: exit SAFE")
    rig.sat.uplink.append(GroundCommand(CommandKind.SET_TARGET, {"latitude_deg": 28.5, "longitude_deg": -80.6}))
    rig.until_phase(Phase.TRACKING)
    assert rig.services.guidance.requests[0].target_latitude_deg == 28.5


def test_debug_mode_holds_the_phase_but_protective_rows_still_fire() -> None:
    rig = rig_at(Phase.BEACON)
    rig.sat.uplink.append(GroundCommand(CommandKind.SET_OPERATING_MODE, {"mode": "debug"}))
    rig.run_for(3600.0)
    assert rig.machine.mode is OperatingMode.DEBUG and rig.machine.phase is Phase.BEACON
    assert rig.sat.downlinks, "debug mode downlinks diagnostics"
    rig.sat.uplink.append(GroundCommand(CommandKind.FORCE_PHASE, {"phase": "detumble"}))
    rig.run_for(3600.0)
    assert rig.machine.phase is Phase.DETUMBLE and rig.sat.rate_rad_s < 0.01, "GNC runs, phase held"
    rig.sat.soc = 0.2
    rig.run_for(DT_S)
    assert rig.machine.phase is Phase.SAFE


def test_bare_bones_mode_stops_the_gnc_software_and_every_load() -> None:
    rig = rig_at(Phase.DETUMBLE)
    rig.sat.uplink.append(GroundCommand(CommandKind.SET_OPERATING_MODE, {"mode": "bare_bones"}))
    rig.run_for(DT_S)
    assert rig.machine.active_modules() == frozenset({"cdh", "comms"})
    dipoles_before = rig.sat.dipole
    rig.run_for(3600.0)
    assert rig.machine.phase is Phase.DETUMBLE and not any(rig.sat.loads.values())
    assert rig.sat.beacons[-1]["mode"] == "BARE_BONES" and dipoles_before == rig.sat.dipole
    rig.sat.uplink.append(GroundCommand(CommandKind.SET_OPERATING_MODE, {"mode": "normal"}))
    rig.until_phase(Phase.BOOM_DEPLOY)


def test_lost_uplink_returns_to_autonomous_operation() -> None:
    rig = make_rig(uplink_lost_s=2 * 3600.0)
    rig.until_phase(Phase.BEACON)
    rig.sat.uplink.append(GroundCommand(CommandKind.SET_OPERATING_MODE, {"mode": "debug"}))
    rig.run_for(DT_S)
    t_cmd = rig.sat.t_s
    rig.until_phase(Phase.DETUMBLE)
    lost = [e for e in rig.events("fault") if e.cause == Fault.UPLINK_LOST.value]
    assert len(lost) == 1 and lost[0].time_s - t_cmd == pytest.approx(rig.cfg.uplink_lost_s, abs=DT_S)
    assert rig.events("mode")[-1].target == "NORMAL"
    rig.sat.uplink.append(GroundCommand(CommandKind.REFRESH_GUIDANCE))
    rig.run_for(DT_S)
    assert len(rig.events("uplink_regained")) == 1 and not rig.machine.state.uplink_lost


def _geodetic_point_m(lat_deg: float, altitude_m: float) -> tuple[float, float, float]:
    """WGS-84 geodetic latitude and altitude to a position (longitude 30 deg), written out independently."""
    a, f = 6378137.0, 1.0 / 298.257223563
    e2 = f * (2.0 - f)
    lat, lon = math.radians(lat_deg), math.radians(30.0)
    n = a / math.sqrt(1.0 - e2 * math.sin(lat) ** 2)
    return ((n + altitude_m) * math.cos(lat) * math.cos(lon), (n + altitude_m) * math.cos(lat) * math.sin(lon),
            (n * (1.0 - e2) + altitude_m) * math.sin(lat))


@pytest.mark.parametrize("lat_deg", [-90.0, -51.6, 0.0, 0.0001, 30.0, 51.6, 89.9999, 90.0])
@pytest.mark.parametrize("altitude_m", [0.0, 90e3, 120e3, 400e3, 35_786e3])
def test_geodetic_altitude_inverts_the_ellipsoid(lat_deg: float, altitude_m: float) -> None:
    from deorbit.fsw.geodesy import geodetic_latitude_altitude

    lat, h = geodetic_latitude_altitude(_geodetic_point_m(lat_deg, altitude_m))
    assert h == pytest.approx(altitude_m, abs=1e-3)
    assert math.degrees(lat) == pytest.approx(lat_deg, abs=1e-9)


def test_reentry_is_judged_on_the_gps_altitude_and_on_the_sma_only_without_a_recent_fix() -> None:
    # below 130 km the osculating semi-major axis reads far below the altitude: tracking goes on
    rig = _tracking_rig()
    rig.sat.decay_m_s, rig.sat.sma_m = 0.0, EARTH_M + 80e3
    rig.sat.fix_r_m = _geodetic_point_m(51.6, 121e3)  # 6489 km from the centre: 111 km above the equator's radius
    rig.run_for(300.0)
    assert rig.machine.phase is Phase.TRACKING
    rig.sat.fix_r_m = _geodetic_point_m(51.6, 119.9e3)
    rig.run_for(DT_S)
    assert rig.machine.phase is Phase.REENTRY
    assert transitions(rig)[-1] == ("TRACKING", "REENTRY", "re-entry: GPS altitude at the de-orbit altitude")
    # without a fix (none, or one older than fix_max_age_s) the semi-major axis decides
    for age in (None, rig.cfg.fix_max_age_s + DT_S):
        rig = _tracking_rig()
        rig.sat.decay_m_s, rig.sat.sma_m, rig.sat.fix_age_s = 0.0, EARTH_M + 121e3, age
        rig.sat.fix_r_m = _geodetic_point_m(0.0, 60e3)  # ignored: no fix, or too old
        rig.run_for(300.0)
        assert rig.machine.phase is Phase.TRACKING
        rig.sat.sma_m = EARTH_M + 119e3
        rig.run_for(DT_S)
        assert transitions(rig)[-1] == ("TRACKING", "REENTRY",
                                        "re-entry: no GPS fix, semi-major axis below the re-entry level")


def test_reentry_from_safe() -> None:
    rig = rig_at(Phase.MAX_DRAG_DECAY)
    rig.sat.uplink.append(GroundCommand(CommandKind.FORCE_PHASE, {"phase": "safe"}))
    rig.until_phase(Phase.REENTRY)
    assert transitions(rig)[-1][0] == "SAFE"


# --- Generated documentation and import hygiene -------------------------------------------------------


def test_docs_conops_md_holds_the_generated_diagram_and_tables() -> None:
    text = (ROOT / "docs" / "conops.md").read_text(encoding="utf-8")
    assert conops.doc_blocks(text) == conops.generated_blocks(), (
        "docs/conops.md is stale: run `python -m deorbit.fsw.conops --update-docs docs/conops.md`")


def test_mermaid_cli_prints_the_transition_table(capsys: pytest.CaptureFixture[str]) -> None:
    assert conops.main(["--mermaid"]) == 0
    out = capsys.readouterr().out
    assert out == conops.mermaid_diagram() and out.startswith("stateDiagram-v2\n")
    for row in conops.TRANSITIONS:
        for source in row.sources:
            if row.target is not None:
                assert f"    {source.name} --> {row.target.name} : " in out
                assert row.label in out


def test_flight_software_imports_only_the_stdlib() -> None:
    for name in ("hardware", "conops", "conops_tables", "watchdog"):
        tree = ast.parse((ROOT / "python" / "deorbit" / "fsw" / f"{name}.py").read_text(encoding="utf-8"))
        for node in ast.walk(tree):
            if isinstance(node, ast.Import | ast.ImportFrom):
                mods = [a.name for a in node.names] if isinstance(node, ast.Import) else [node.module or ""]
                for mod in mods:
                    top = mod.split(".")[0]
                    assert top in sys.stdlib_module_names or mod.startswith("deorbit.fsw."), (name, mod)
    probe = ("import sys, deorbit.fsw.conops, deorbit.fsw.watchdog; "
             "print(sorted(m for m in sys.modules if m.split('.')[0] == 'numpy' or m.startswith('deorbit.sims')))")
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, check=True, timeout=60)
    assert out.stdout.strip() == "[]"


@dataclass
class PoweredMotors:
    """Four motors behind one supply switch: a driven, powered motor turns (0.12 A, 1 cm/s of boom, encoder
    counts); without the supply none turns and its current reads zero, whatever its H-bridge applies."""

    powered: bool = False
    drive: list[MotorDrive] = field(default_factory=lambda: [MotorDrive.OFF] * BOOM_COUNT)
    position_counts: list[float] = field(default_factory=lambda: [0.0] * BOOM_COUNT)
    switched_off_driving: list[float] = field(default_factory=list)
    """Times the supply was removed while a drive was on."""

    def set_drive(self, boom: int, drive: MotorDrive) -> None:
        self.drive[boom] = drive

    def turning(self, boom: int) -> bool:
        return self.powered and self.drive[boom] is not MotorDrive.OFF

    def motor_current_A(self, boom: int) -> float:
        return 0.12 * int(self.drive[boom]) if self.turning(boom) else 0.0

    def encoder_counts(self, boom: int) -> int:
        return math.floor(self.position_counts[boom])

    def encoder_direction(self, boom: int) -> int:
        return int(self.drive[boom])

    def advance(self, dt_s: float) -> None:
        for i in range(BOOM_COUNT):
            if self.turning(i):
                self.position_counts[i] += int(self.drive[i]) * BOOM_SPEED_M_S * dt_s / COUNT_LENGTH_M


def test_motor_supply_goes_off_only_with_the_motors_stopped_and_no_false_encoder_fault() -> None:
    """A refresh (TRACKING -> GUIDANCE) while the booms move: the software stops them, and switches their supply
    off only at a later step that reads them at rest; the deployer controller declares nothing."""
    sat = FakeSat(inhibits=True, sma_m=START_SMA_M)
    motors = PoweredMotors()
    controller = DeployerController(motors)

    class Switches:
        def set_enabled(self, load: Load, enabled: bool) -> None:
            sat.loads[load] = enabled
            if load is Load.BOOM_MOTORS:
                if motors.powered and not enabled and any(d is not MotorDrive.OFF for d in motors.drive):
                    motors.switched_off_driving.append(sat.t_s)
                motors.powered = enabled

    hw = sat.hardware()
    hw.booms, hw.power = controller, Switches()
    store, log = MemoryStore(), EventLog()
    # resume in TRACKING (the booms at 0 m, the tracker wants about 2 m) with a refresh due after 60 s, and a
    # generator that fails its first attempt so that GUIDANCE lasts a retry period with the supply off
    store.save(RetainedState(phase="TRACKING", power_on_s=0.0, guidance_profile_id=1, profile_seq=1,
                             next_refresh_s=60.0, target_latitude_deg=30.0, target_longitude_deg=45.0,
                             last_uplink_s=0.0, beacon_seq=1).to_record())
    services = Services(FakeGuidance(fail_first=1), FakeTracking(), FakeDetumble())
    machine = ConopsMachine.boot(hw, services, config(), store, 0.0, log=log)
    sub_s = 0.2
    while sat.t_s < 1200.0:
        machine.step(sat.t_s)
        for _ in range(round(DT_S / sub_s)):  # the hardware between two steps, the controller at its rate
            motors.advance(sub_s)
            sat.t_s += sub_s
            controller.update(sat.t_s)
    phases = [(e.source, e.target) for e in log.transitions()]
    assert ("TRACKING", "GUIDANCE") in phases and phases.count(("GUIDANCE", "TRACKING")) == 1
    off = next(e for e in log.transitions() if e.target == "GUIDANCE").time_s
    assert motors.switched_off_driving == []
    assert controller.detections == []
    assert not [e for e in log.events if e.kind == "fault" and e.cause.startswith("boom")]
    assert machine.phase is Phase.TRACKING and not any(machine.state.boom_excluded)
    assert off < 250.0, "the refresh came while the booms were still deploying"
    # the tracking drove the booms again after the refresh, to the tracker's command
    assert all(abs(controller.status(i).reported_length_m - FakeTracking().boom_lengths_m(sat.t_s)[i]) < 0.05
               for i in range(BOOM_COUNT))
