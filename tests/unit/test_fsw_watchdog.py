"""Watchdog, retained state and resets of the flight software (D3 paper §7, Table 3 "single event upset").

Uses the scripted fake satellite of ``test_fsw_conops``.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest
from deorbit.fsw.conops import ConopsConfig, ConopsMachine, Phase, SafeReason, Services
from deorbit.fsw.hardware import BOOM_COUNT, RetainedStore
from deorbit.fsw.watchdog import (
    DEFAULT_DEADLINES_S,
    RECORD_VERSION,
    EventLog,
    FileStore,
    MemoryStore,
    RetainedState,
    Supervisor,
    Watchdog,
    reset_loop_tripped,
)
from test_fsw_conops import DT_S, FakeDetumble, FakeGuidance, FakeSat, FakeTracking, config

DTMF_RESET = "ground reset (DTMF line)"


class Flight:
    """The fake satellite, its software under a :class:`Supervisor`, one store and one event log."""

    def __init__(self, store: RetainedStore | None = None, cfg: ConopsConfig | None = None,
                 sat: FakeSat | None = None) -> None:
        self.sat = FakeSat(inhibits=True) if sat is None else sat
        self.services = Services(FakeGuidance(), FakeTracking(), FakeDetumble())
        self.cfg = config() if cfg is None else cfg
        self.store = MemoryStore() if store is None else store
        self.log = EventLog()

        def start(now_s: float, cause: str | None, beat) -> ConopsMachine:
            return ConopsMachine.boot(self.sat.hardware(), self.services, self.cfg, self.store, now_s, cause,
                                      beat, self.log)

        self.sup = Supervisor(start, Watchdog(), now_s=self.sat.t_s)

    @property
    def machine(self) -> ConopsMachine:
        return self.sup.software  # type: ignore[return-value]

    def run_until(self, done, limit_s: float = 2e5) -> None:
        while not done(self):
            assert self.sat.t_s < limit_s, f"stuck in {self.machine.phase}"
            self.sat.advance(DT_S)
            self.sup.step(self.sat.t_s)

    def run_for(self, duration_s: float) -> None:
        end = self.sat.t_s + duration_s
        self.run_until(lambda f: f.sat.t_s >= end - 1e-9)

    def until_phase(self, phase: Phase) -> None:
        self.run_until(lambda f: f.machine.phase is phase)

    def resets(self) -> list:
        return [e for e in self.log.events if e.kind == "reset"]


# --- The pieces ---------------------------------------------------------------------------------------


def test_watchdog_supervises_only_active_modules_and_flags_missed_deadlines() -> None:
    wd = Watchdog({"cdh": 100.0, "tracking": 300.0})
    wd.heartbeat("tracking", 0.0)  # not supervised yet: ignored
    wd.supervise({"cdh"}, 0.0)
    assert wd.overdue(100.0) == [] and wd.overdue(100.5) == ["cdh"]
    wd.heartbeat("cdh", 90.0)
    wd.supervise({"cdh", "tracking"}, 150.0)
    assert wd.overdue(190.0) == [] and wd.overdue(451.0) == ["cdh", "tracking"]
    wd.supervise({"cdh"}, 451.0)
    assert wd.overdue(451.0) == ["cdh"], "an inactive module is no longer supervised"
    with pytest.raises(KeyError, match="attitude"):
        wd.supervise({"attitude"}, 0.0)
    with pytest.raises(KeyError, match="attitude"):
        wd.heartbeat("attitude", 0.0)


def test_reset_loop_guard_counts_resets_in_the_window() -> None:
    assert not reset_loop_tripped([0.0, 100.0, 200.0], 200.0, max_resets=3, window_s=600.0)
    assert reset_loop_tripped([0.0, 100.0, 200.0, 600.0], 600.0, max_resets=3, window_s=600.0)
    assert not reset_loop_tripped([0.0, 100.0, 200.0, 601.0], 601.0, max_resets=3, window_s=600.0)


def test_retained_state_round_trips_and_rejects_other_versions() -> None:
    state = RetainedState(phase="TRACKING", guidance_profile_id=3, boom_commanded_m=[1.0, 1.02, 2.0, 3.7],
                          fault_counts={"BOOM_JAM": 1}, reset_times_s=[5.0])
    record = json.loads(json.dumps(state.to_record()))
    assert RetainedState.from_record(record) == state
    assert RetainedState.from_record({**record, "future_field": 1}) == state
    with pytest.raises(ValueError, match="version"):
        RetainedState.from_record({**record, "version": RECORD_VERSION + 1})


def test_file_store_replaces_the_record_atomically(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    store = FileStore(tmp_path / "flash" / "retained.json")
    assert store.load() is None
    store.save({"phase": "WAIT", "n": 1})
    store.save({"phase": "ANTENNA", "n": 2})
    assert store.load() == {"phase": "ANTENNA", "n": 2}
    with pytest.raises(TypeError):
        store.save({"phase": object()})  # fails while writing the temporary file
    assert store.load() == {"phase": "ANTENNA", "n": 2}

    def broken_replace(src: str, dst: str) -> None:
        raise OSError("power lost")

    monkeypatch.setattr(os, "replace", broken_replace)
    with pytest.raises(OSError, match="power lost"):
        store.save({"phase": "BEACON", "n": 3})
    monkeypatch.undo()
    assert store.load() == {"phase": "ANTENNA", "n": 2}
    assert sorted(p.name for p in store.path.parent.iterdir()) == ["retained.json"], "no temporary files left"
    store.path.write_text("{trunc", encoding="utf-8")
    assert store.load() is None


def test_the_retained_state_is_saved_at_every_event_and_every_step_that_changed_it() -> None:
    flight = Flight()
    saved_at_event = []
    real_save = flight.store.save

    def spy(record) -> None:
        saved_at_event.append((len(flight.log.events), record["event_seq"]))
        real_save(record)

    flight.store.save = spy  # type: ignore[method-assign]
    for _ in range(400):
        flight.run_for(DT_S)
        assert flight.store.load() == flight.machine.state.to_record()
    assert len(flight.log.transitions()) >= 4
    events_saved = {seq for n, seq in saved_at_event if n == seq}
    assert events_saved >= set(range(2, len(flight.log.events) + 1)), "a save right after each event"
    assert len(saved_at_event) < 400, "steps that change nothing do not write"


# --- Resets -------------------------------------------------------------------------------------------


def test_reset_mid_detumble_resumes_detumble_with_the_retained_state() -> None:
    flight = Flight()
    flight.until_phase(Phase.DETUMBLE)
    flight.run_for(60.0)
    before = flight.machine.state
    t_hang = flight.sat.t_s
    flight.sup.suppress("attitude", t_hang + 150.0)
    flight.run_until(lambda f: f.sup.resets == 1)
    reset = flight.resets()[-1]
    assert reset.cause == "watchdog: no heartbeat from attitude"
    assert reset.time_s - t_hang == pytest.approx(DEFAULT_DEADLINES_S["attitude"], abs=2 * DT_S)
    after = flight.machine.state
    assert after is not before and flight.machine.phase is Phase.DETUMBLE
    assert (after.power_on_s, after.phase_entered_s, after.beacon_seq) == (
        before.power_on_s, before.phase_entered_s, before.beacon_seq)
    assert after.reset_count == 1 and after.reset_times_s == [reset.time_s]
    flight.until_phase(Phase.BOOM_DEPLOY)
    kinds = [e.target for e in flight.log.transitions()]
    assert kinds.count("DETUMBLE") == 1 and "DEPLOYED" not in kinds, "not started again from DEPLOYED"
    seqs = [e.seq for e in flight.log.events]
    assert seqs == list(range(1, len(seqs) + 1)), "the event sequence counter survives the reset"


def test_reset_mid_tracking_resumes_the_same_profile_and_commands_every_boom() -> None:
    flight = Flight()
    flight.until_phase(Phase.TRACKING)
    flight.run_for(100.0)
    profile = flight.machine.state.guidance_profile_id
    commanded = list(flight.machine.state.boom_commanded_m)
    flight.sup.suppress("tracking", flight.sat.t_s + DEFAULT_DEADLINES_S["tracking"] + 2 * DT_S)
    flight.run_until(lambda f: f.sup.resets == 1)
    t_reset = flight.sat.t_s
    assert flight.machine.phase is Phase.TRACKING and flight.machine.state.guidance_profile_id == profile
    assert flight.machine.state.boom_commanded_m == pytest.approx(commanded, abs=0.2)
    flight.run_for(DT_S)
    assert flight.services.tracking.starts[-1] == (profile, t_reset + DT_S), "tracker restarted, same profile"
    resent = {b for t, b, _ in flight.sat.boom_commands if t == t_reset + DT_S}
    assert resent == set(range(BOOM_COUNT))
    assert flight.sup.resets == 1


def test_a_module_that_keeps_raising_gets_the_software_reset() -> None:
    flight = Flight()
    flight.until_phase(Phase.TRACKING)
    t0 = flight.sat.t_s
    flight.services.tracking.raise_until_s = t0 + 200.0  # fails for longer than one deadline
    flight.run_until(lambda f: f.sup.resets == 1)
    errors = [e for e in flight.log.events if e.kind == "fault" and e.cause == "module_error"]
    assert errors and "tracker stuck" in errors[0].detail
    # the deployer control runs only after a tracking cycle, and its deadline is the shorter one:
    assert flight.resets()[-1].cause == "watchdog: no heartbeat from deployer"
    assert flight.resets()[-1].time_s - t0 < 200.0
    flight.run_for(600.0)
    assert flight.machine.phase is Phase.TRACKING and flight.sup.resets == 1


def test_reset_loop_guard_sends_the_software_safe() -> None:
    flight = Flight(cfg=config(safe_hold_s=3600.0))
    flight.until_phase(Phase.DETUMBLE)
    flight.sup.suppress("attitude", float("inf"))
    flight.run_until(lambda f: f.machine.phase is Phase.SAFE, limit_s=flight.sat.t_s + 3600.0)
    state = flight.machine.state
    assert state.safe_reason == SafeReason.RESET_LOOP.name and state.resume_phase == "DETUMBLE"
    assert state.reset_count == flight.cfg.reset_loop_max + 1
    assert flight.log.transitions()[-1].cause == "reset-loop guard"
    flight.run_for(1800.0)
    assert flight.sup.resets == flight.cfg.reset_loop_max + 1, "SAFE runs no attitude software: no more resets"
    flight.sup.suppress("attitude", 0.0)
    flight.run_for(1800.0 + 2 * DT_S)
    assert flight.log.transitions()[-1].cause == "SAFE hold time over with power: resume autonomously"
    assert flight.machine.phase is Phase.DETUMBLE


def test_ground_resets_trip_the_guard_only_above_the_limit() -> None:
    flight = Flight()
    flight.until_phase(Phase.BEACON)
    for _ in range(flight.cfg.reset_loop_max):
        flight.sup.reset(flight.sat.t_s, DTMF_RESET)
        flight.run_for(60.0)
    assert flight.machine.phase is not Phase.SAFE
    flight.sup.reset(flight.sat.t_s, DTMF_RESET)
    assert flight.machine.phase is Phase.SAFE
    assert [e.cause for e in flight.resets()] == [DTMF_RESET] * (flight.cfg.reset_loop_max + 1)


def test_power_cycle_with_a_file_store_resumes_from_flash(tmp_path: Path) -> None:
    store = FileStore(tmp_path / "retained.json")
    flight = Flight(store=store)
    flight.until_phase(Phase.BOOM_DEPLOY)
    on_disk = json.loads(store.path.read_text(encoding="utf-8"))
    assert on_disk["phase"] == "BOOM_DEPLOY" and on_disk["power_on_s"] == flight.machine.state.power_on_s
    again = Flight(store=store, sat=flight.sat)
    assert again.machine.phase is Phase.BOOM_DEPLOY
    assert again.resets()[0].cause == "power-on with retained state"
    again.until_phase(Phase.MAX_DRAG_DECAY)
    store.path.write_text("not json", encoding="utf-8")
    cold = Flight(store=store, sat=FakeSat())
    assert cold.machine.phase is Phase.DEPLOYED
    assert cold.log.events[0].cause == "cold start: no retained state"
