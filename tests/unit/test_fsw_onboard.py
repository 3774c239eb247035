"""Commands refused by operating mode and phase (the ``COMMAND_RULES`` table through the router's mode gate),
and the anti-replay state kept across a processor reset (retained record -> router rebuilt at boot)."""

from __future__ import annotations

import itertools
import json
import zlib
from pathlib import Path

import pytest
from deorbit.fsw import commands as cmd
from deorbit.fsw.conops import (
    COMMAND_RULES,
    ConopsMachine,
    OperatingMode,
    Phase,
    Services,
    command_allowed,
    command_rules_markdown,
)
from deorbit.fsw.ids import ErrorCode, HkSet, Mode
from deorbit.fsw.onboard import FlightSoftware
from deorbit.fsw.router import Router
from deorbit.fsw.watchdog import (
    RECORD_VERSION,
    EventLog,
    FileStore,
    MemoryStore,
    RetainedState,
    Supervisor,
    Watchdog,
)
from deorbit.ground.commands import GroundLink
from deorbit.ground.telemetry import VerificationReport
from test_fsw_conops import DT_S, FakeDetumble, FakeGuidance, FakeSat, FakeTracking, config
from test_fsw_router import KEY, T0_UNIX_S, _sample_commands, assert_refused, decode_all, make_router

DOC = Path(__file__).resolve().parents[2] / "docs" / "operations.md"


def sample_of_each_type() -> dict[type[cmd.Command], cmd.Command]:
    samples = {type(c): c for c in _sample_commands()}
    samples[cmd.SoftwareChunk] = cmd.SoftwareChunk(7, 0, 1, 3, zlib.crc32(b"abc"), b"abc")
    assert set(samples) == set(cmd.ALL_COMMANDS)
    return samples


def outcome(messages: list) -> tuple[str, bool, ErrorCode]:
    report = messages[0] if messages[0].success is False else messages[-1]
    return report.stage, report.success, report.code


# --- The table ----------------------------------------------------------------------------------------


def test_every_command_has_a_rule_and_recovery_commands_are_allowed_everywhere():
    assert set(COMMAND_RULES) == set(cmd.ALL_COMMANDS)
    assert cmd.RECOVERY_COMMANDS == {cmd.ResetMicrocontroller, cmd.ChangeMode, cmd.RequestTelemetry}
    for command_type, mode, phase in itertools.product(cmd.RECOVERY_COMMANDS, OperatingMode, Phase):
        assert command_allowed(command_type, mode, phase)


@pytest.mark.parametrize(("command_type", "mode", "phase"), [
    (cmd.ManualBoomProfile, OperatingMode.NORMAL, Phase.DETUMBLE),
    (cmd.ManualBoomProfile, OperatingMode.DEBUG, Phase.BEACON),
    (cmd.ManualBoomProfile, OperatingMode.DEBUG, Phase.DEPLOYED),
    (cmd.ManualBoomProfile, OperatingMode.BARE_BONES, Phase.TRACKING),
    (cmd.FollowGuidance, OperatingMode.BARE_BONES, Phase.TRACKING),
    (cmd.FollowGuidance, OperatingMode.NORMAL, Phase.BOOM_DEPLOY),
    (cmd.SetDeorbitTarget, OperatingMode.BARE_BONES, Phase.MAX_DRAG_DECAY),
    (cmd.UpdateLqrWeights, OperatingMode.BARE_BONES, Phase.TRACKING),
    (cmd.SoftwareChunk, OperatingMode.NORMAL, Phase.TRACKING),
    (cmd.SetDeorbitTarget, OperatingMode.NORMAL, Phase.REENTRY),
])
def test_the_rules_that_matter_refuse(command_type, mode, phase):
    assert not command_allowed(command_type, mode, phase)


@pytest.mark.parametrize(("command_type", "mode", "phase"), [
    (cmd.ManualBoomProfile, OperatingMode.DEBUG, Phase.BOOM_DEPLOY),
    (cmd.ManualBoomProfile, OperatingMode.NORMAL, Phase.SAFE),
    (cmd.FollowGuidance, OperatingMode.NORMAL, Phase.TRACKING),
    (cmd.SetDeorbitTarget, OperatingMode.DEBUG, Phase.BEACON),
    (cmd.SoftwareChunk, OperatingMode.BARE_BONES, Phase.SAFE),
    (cmd.UploadSpaceWeather, OperatingMode.BARE_BONES, Phase.MAX_DRAG_DECAY),
])
def test_the_rules_that_matter_allow(command_type, mode, phase):
    assert command_allowed(command_type, mode, phase)


def test_every_mode_phase_and_command_through_the_router():
    """Table-driven: every operating mode x phase x command type, sent as an authentic packet."""
    router, craft = make_router()
    current: dict[str, object] = {}

    def gate(command_type: type[cmd.Command]) -> ErrorCode | None:
        allowed = command_allowed(command_type, current["mode"], current["phase"])  # type: ignore[arg-type]
        return None if allowed else ErrorCode.NOT_ALLOWED_IN_MODE

    router.mode_gate = gate
    link = GroundLink(KEY)
    samples = sample_of_each_type()
    refused = accepted = 0
    for mode, phase, command_type in itertools.product(OperatingMode, Phase, cmd.ALL_COMMANDS):
        current.update(mode=mode, phase=phase)
        command = samples[command_type]
        if isinstance(command, cmd.SoftwareChunk):  # a fresh one-chunk image each time
            craft.chunks.clear()
        raw = link.encode(command)
        if command_allowed(command_type, mode, phase):
            before = len(craft.executed)
            messages = decode_all(router.handle(raw))
            assert (messages[0].stage, messages[0].success) == ("acceptance", True), (mode, phase, command_type)
            assert craft.executed[before:] == [command]
            accepted += 1
        else:
            assert command_type not in cmd.RECOVERY_COMMANDS
            assert_refused(router, craft, raw, ErrorCode.NOT_ALLOWED_IN_MODE)
            refused += 1
        assert router.replay.last_accepted == link.next_sequence - 1  # committed either way
    assert refused > 0 and accepted > 0
    counts = dict(router.errors_sample().refused_counts)
    assert counts[int(ErrorCode.NOT_ALLOWED_IN_MODE)] == refused


def test_the_router_does_not_ask_the_gate_about_recovery_commands():
    router, craft = make_router()
    asked: list[type[cmd.Command]] = []
    router.mode_gate = lambda t: asked.append(t) or ErrorCode.NOT_ALLOWED_IN_MODE
    link = GroundLink(KEY)
    for command in (cmd.ResetMicrocontroller(), cmd.ChangeMode(Mode.NORMAL),
                    cmd.RequestTelemetry((cmd.HkRequest(HkSet.ERRORS),))):
        messages = decode_all(router.handle(link.encode(command)))
        assert (messages[0].stage, messages[0].success) == ("acceptance", True)
    assert asked == []
    assert_refused(router, craft, link.set_deorbit_target(1.0, 2.0), ErrorCode.NOT_ALLOWED_IN_MODE)
    assert asked == [cmd.SetDeorbitTarget]


def test_a_refused_command_has_used_its_sequence_number():
    """Authentic but refused: the number is committed, so the same packet is a replay once it would be allowed."""
    router, craft = make_router()
    allowed = {"now": False}
    router.mode_gate = lambda t: None if allowed["now"] else ErrorCode.NOT_ALLOWED_IN_MODE
    raw = GroundLink(KEY).set_deorbit_target(10.0, 20.0)
    assert_refused(router, craft, raw, ErrorCode.NOT_ALLOWED_IN_MODE)
    allowed["now"] = True
    assert_refused(router, craft, raw, ErrorCode.SEQUENCE_NOT_NEWER)
    assert craft.target is None


def test_a_failing_gate_is_a_refusal_not_a_crash():
    router, craft = make_router()
    router.mode_gate = lambda t: 1 / 0  # type: ignore[assignment,return-value]
    assert_refused(router, craft, GroundLink(KEY).set_deorbit_target(1.0, 2.0), ErrorCode.HANDLER_FAULT)


def test_the_operations_doc_shows_the_table():
    assert command_rules_markdown() in DOC.read_text(encoding="utf-8")


# --- The flight software: machine + router ------------------------------------------------------------


class Onboard:
    """The fake satellite and its flight software (state machine + router) under a supervisor."""

    def __init__(self, store: MemoryStore | FileStore, window: int | None = None, **cfg_kw: object) -> None:
        self.sat = FakeSat(inhibits=True)
        self.services = Services(FakeGuidance(), FakeTracking(), FakeDetumble())
        self.cfg, self.store, self.log = config(**cfg_kw), store, EventLog()

        def start(now_s: float, cause: str | None, beat) -> FlightSoftware:
            return FlightSoftware.boot(self.sat.hardware(), self.services, self.cfg, self.store, {1: KEY}, now_s,
                                       cause, beat, self.log, window=window, clock=lambda: T0_UNIX_S)

        self.sup = Supervisor(start, Watchdog(), now_s=self.sat.t_s)

    @property
    def software(self) -> FlightSoftware:
        return self.sup.software  # type: ignore[return-value]

    @property
    def machine(self) -> ConopsMachine:
        return self.software.machine

    def step(self, n: int = 1) -> None:
        for _ in range(n):
            self.sat.advance(DT_S)
            self.sup.step(self.sat.t_s)

    def send(self, raw: bytes) -> list:
        return decode_all(self.software.handle(raw))


def test_a_command_refused_by_the_mode_changes_no_state():
    fsw = Onboard(MemoryStore())
    link = GroundLink(KEY)
    fsw.step()
    assert [m.success for m in fsw.send(link.change_mode(Mode.BARE_BONES))] == [True, True, True]
    assert fsw.machine.mode is OperatingMode.BARE_BONES
    before = fsw.machine.state.to_record()
    events_before = len(fsw.log.events)
    stage, success, code = outcome(fsw.send(link.set_deorbit_target(28.5, -80.6)))
    assert (stage, success, code) == ("acceptance", False, ErrorCode.NOT_ALLOWED_IN_MODE)
    after = fsw.machine.state.to_record()
    assert after.pop("replay_last_accepted")["ground"] == before.pop("replay_last_accepted")["ground"] + 1
    assert after == before
    assert len(fsw.log.events) == events_before
    assert fsw.machine.state.target_latitude_deg is None
    # and the same command in a mode that allows it does act
    fsw.send(link.change_mode(Mode.NORMAL))
    assert outcome(fsw.send(link.set_deorbit_target(28.5, -80.6)))[1] is True
    assert fsw.machine.state.target_latitude_deg == 28.5


def test_the_machine_gate_follows_its_mode_and_phase():
    fsw = Onboard(MemoryStore())
    for mode, phase, command_type in itertools.product(OperatingMode, Phase, cmd.ALL_COMMANDS):
        fsw.machine.state.operating_mode, fsw.machine.state.phase = mode.name, phase.name
        expected = None if command_allowed(command_type, mode, phase) else ErrorCode.NOT_ALLOWED_IN_MODE
        assert fsw.machine.command_refusal(command_type) == expected


def test_retained_record_carries_the_replay_state_and_refuses_other_versions():
    state = RetainedState(replay_last_accepted=41, replay_window=16)
    record = json.loads(json.dumps(state.to_record()))
    assert RetainedState.from_record(record) == state
    assert RECORD_VERSION >= 2
    for version in (1, RECORD_VERSION + 1, None):
        with pytest.raises(ValueError, match="version"):
            RetainedState.from_record({**record, "version": version})


@pytest.mark.parametrize("storage", ["memory", "file"])
def test_a_command_captured_before_a_reset_is_refused_after_it(storage: str, tmp_path: Path):
    store = MemoryStore() if storage == "memory" else FileStore(tmp_path / "retained.json")
    fsw = Onboard(store, window=16)
    link = GroundLink(KEY)
    fsw.step()
    captured_mode = link.change_mode(Mode.DEBUG)
    captured_target = link.set_deorbit_target(28.5, -80.6)
    assert outcome(fsw.send(captured_mode))[1] is True
    assert outcome(fsw.send(captured_target))[1] is True
    saved = store.load()
    assert saved is not None and saved["replay_last_accepted"]["ground"] == 2 and saved["replay_window"] == 16
    # the ground changes its mind, then the processor resets
    assert outcome(fsw.send(link.change_mode(Mode.NORMAL)))[1] is True
    old_router = fsw.software.router
    fsw.sup.reset(fsw.sat.t_s, "single-event upset")
    assert fsw.software.router is not old_router and fsw.sup.resets == 1
    assert (fsw.software.router.replay.last_accepted, fsw.software.router.replay.window) == (3, 16)
    fsw.step()
    for captured in (captured_mode, captured_target):
        assert outcome(fsw.send(captured)) == ("acceptance", False, ErrorCode.SEQUENCE_NOT_NEWER)
    assert fsw.machine.mode is OperatingMode.NORMAL
    # the ground's next command still goes through, and is retained in turn
    assert outcome(fsw.send(link.set_deorbit_target(-10.0, 5.0)))[1] is True
    assert fsw.machine.state.target_latitude_deg == -10.0
    assert store.load()["replay_last_accepted"]["ground"] == 4  # type: ignore[index]
    if storage == "file":  # a second software instance booting from the same file sees the same
        reread = FileStore(tmp_path / "retained.json").load()
        assert reread is not None and reread["replay_last_accepted"]["ground"] == 4


def test_every_accepted_command_is_uplink_contact_and_refused_ones_are_not():
    """Commands the router handles itself (here telemetry requests) restart the uplink-loss timer; forged
    and replayed packets do not; the next accepted one of any kind ends the loss."""
    limit_s = 600.0
    fsw = Onboard(MemoryStore(), uplink_lost_s=limit_s)
    link, forger = GroundLink(KEY), GroundLink(bytes(32), next_sequence=1000)
    fsw.step()
    lost = lambda: [e for e in fsw.log.events if e.kind == "fault" and e.cause == "uplink_lost"]

    def executed(raw: bytes) -> bool:
        return [m.success for m in fsw.send(raw) if isinstance(m, VerificationReport)] == [True, True, True]

    sent = []
    for _ in range(8):  # 8 x 300 s: four uplink-loss limits of nothing but telemetry requests
        fsw.step(30)
        sent.append(link.request_telemetry([HkSet.ERRORS]))
        assert executed(sent[-1])
    assert not lost() and not fsw.machine.state.uplink_lost
    assert fsw.machine.state.last_uplink_s == fsw.sat.t_s
    for k in range(4):  # then only refused packets: a forgery and a replay every 300 s
        fsw.step(30)
        assert outcome(fsw.send(forger.request_telemetry([HkSet.ERRORS])))[2] is ErrorCode.BAD_MAC
        assert outcome(fsw.send(sent[k]))[2] is ErrorCode.SEQUENCE_NOT_NEWER
    assert len(lost()) == 1 and fsw.machine.state.uplink_lost
    assert lost()[0].time_s == pytest.approx(fsw.machine.state.last_uplink_s + limit_s, abs=DT_S)
    assert executed(link.request_telemetry([HkSet.ERRORS]))
    assert not fsw.machine.state.uplink_lost
    regained = [e for e in fsw.log.events if e.kind == "uplink_regained"]
    assert len(regained) == 1 and regained[0].detail == "RequestTelemetry"


def test_a_sequence_number_that_cannot_be_saved_does_not_run_its_command():
    class FailingStore(MemoryStore):
        broken = False

        def save(self, record) -> None:
            if self.broken:
                raise OSError("flash write failed")
            super().save(record)

    store = FailingStore()
    fsw = Onboard(store)
    fsw.step()
    store.broken = True
    messages = fsw.send(GroundLink(KEY).set_deorbit_target(28.5, -80.6))
    assert isinstance(messages[0], VerificationReport)
    assert (messages[0].stage, messages[0].success, messages[0].code) == ("acceptance", False,
                                                                          ErrorCode.HANDLER_FAULT)
    assert fsw.machine.state.target_latitude_deg is None


def test_a_router_without_hooks_behaves_as_before():
    router = Router({1: KEY}, clock=lambda: T0_UNIX_S)
    assert router.mode_gate is None and router.on_sequence_committed is None
