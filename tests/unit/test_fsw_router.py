"""The C&DH router: every refusal reason is refused with its own code, reported (TM[1,2] + event) and
counted; accepted commands reach their handler and are verified (TM[1,1], TM[1,7]/[1,8]); a fuzz of
random and mutated packets never crashes the router and never executes a packet that is not authentic."""

from __future__ import annotations

import itertools
import random
import struct
import zlib
from dataclasses import dataclass, field
from typing import ClassVar

import pytest
from deorbit.fsw import commands as cmd
from deorbit.fsw.housekeeping import ErrorsHk, GuidanceHk, PowerHk
from deorbit.fsw.ids import ErrorCode, EventId, HkSet, Mode, Severity
from deorbit.fsw.packets import EventReport, TmFactory, build_telecommand
from deorbit.fsw.router import CommandFailed, Outcome, Router
from deorbit.ground.commands import GroundLink, LinkError, request_id_of_tc
from deorbit.ground.telemetry import EventMessage, HousekeepingMessage, VerificationReport, decode_telemetry
from fsw_support import crc16_ccitt

KEY = bytes(range(100, 132))
T0_UNIX_S = 1_800_000_000.0
INCLINATION_DEG = 51.6


def fix_crc(raw: bytes | bytearray) -> bytes:
    """What an adversary who knows the (public) CRC but not the key can do."""
    body = bytes(raw[:-2])
    return body + struct.pack("!H", crc16_ccitt(body))


@dataclass
class FakeSpacecraft:
    """In-memory stand-in for the flight software's state, with one handler per command."""

    mode: Mode = Mode.NORMAL
    target: tuple[float, float] | None = None
    guidance: cmd.FollowGuidance | None = None
    chunks: list[bytes] = field(default_factory=list)
    images: dict[int, bytes] = field(default_factory=dict)
    executed: list[cmd.Command] = field(default_factory=list)
    history: ClassVar[list[tuple[float, object]]] = [
        (T0_UNIX_S - 120.0, PowerHk(7.5, (1.0, 2.0, 3.0, 4.0, 0.5), 70.0)),
        (T0_UNIX_S - 60.0, PowerHk(7.25, (1.0, 2.0, 3.0, 4.0, 0.5), 69.0)),
        (T0_UNIX_S, PowerHk(7.0, (1.0, 2.0, 3.0, 4.0, 0.5), 68.0)),
    ]

    def handle(self, command: cmd.Command) -> Outcome | None:
        self.executed.append(command)
        if isinstance(command, cmd.SetDeorbitTarget):
            if abs(command.latitude_deg) > INCLINATION_DEG:
                raise CommandFailed(ErrorCode.TARGET_UNREACHABLE)
            self.target = (command.latitude_deg, command.longitude_deg)
        elif isinstance(command, cmd.SoftwareChunk):
            return self._chunk(command)
        elif isinstance(command, cmd.ChangeMode):
            self.mode = command.mode
            return Outcome(events=[(Severity.INFO, EventReport(EventId.MODE_CHANGED, 0, 0, int(command.mode)))])
        elif isinstance(command, cmd.FollowGuidance):
            self.guidance = command
        elif isinstance(command, cmd.RequestTelemetry):
            out = Outcome()
            for q in command.requests:
                if q.set_id == HkSet.POWER:
                    out.housekeeping += self.history[-q.samples:]
                elif q.set_id == HkSet.GUIDANCE:
                    n = 0 if self.guidance is None else len(self.guidance.segments)
                    out.housekeeping.append((T0_UNIX_S, GuidanceHk(int(self.mode), n, 0, 0, 0.1, 0, 0, 0, 0, 0)))
            return out
        return None

    def _chunk(self, chunk: cmd.SoftwareChunk) -> None:
        if chunk.chunk_index != len(self.chunks):
            self.chunks.clear()
            raise CommandFailed(ErrorCode.IMAGE_CHUNK_OUT_OF_ORDER)
        self.chunks.append(chunk.data)
        if chunk.chunk_index == chunk.chunk_count - 1:
            image = b"".join(self.chunks)
            self.chunks.clear()
            if len(image) != chunk.image_size_bytes or zlib.crc32(image) != chunk.image_crc32:
                raise CommandFailed(ErrorCode.IMAGE_CHECKSUM_MISMATCH)
            self.images[chunk.image_id] = image


def make_router(window: int = 64) -> tuple[Router, FakeSpacecraft]:
    router = Router({1: KEY}, window=window, clock=lambda: T0_UNIX_S)
    craft = FakeSpacecraft()
    for command_type in cmd.ALL_COMMANDS:
        router.register(command_type, craft.handle)
    return router, craft


def decode_all(packets: list[bytes]) -> list:
    return [decode_telemetry(p) for p in packets]


def assert_refused(router: Router, craft: FakeSpacecraft, raw: bytes, code: ErrorCode) -> None:
    before_exec, before_count = len(craft.executed), router.refused_counts[code]
    messages = decode_all(router.handle(raw))
    assert len(messages) == 2, messages
    report, event = messages
    assert isinstance(report, VerificationReport)
    assert (report.stage, report.success, report.code) == ("acceptance", False, code)
    assert isinstance(event, EventMessage)
    assert event.report.event_id == EventId.COMMAND_REFUSED and event.report.code == code
    assert event.report.request_id == report.request_id
    if len(raw) >= 4:
        assert report.request_id == request_id_of_tc(raw)
    assert len(craft.executed) == before_exec
    assert router.refused_counts[code] == before_count + 1


def test_accepted_command_is_verified_and_executed():
    router, craft = make_router()
    raw = GroundLink(KEY).set_deorbit_target(28.5, -80.6)
    messages = decode_all(router.handle(raw))
    assert [(m.stage, m.success) for m in messages] == [("acceptance", True), ("start", True), ("completion", True)]
    assert {m.request_id for m in messages} == {request_id_of_tc(raw)}
    assert craft.target == (28.5, -80.6)
    assert router.replay.last_accepted == 1


def test_completion_failure_from_the_handler():
    router, craft = make_router()
    messages = decode_all(router.handle(GroundLink(KEY).set_deorbit_target(60.0, 0.0)))
    assert [(m.stage, m.success) for m in messages[:3]] == [("acceptance", True), ("start", True),
                                                            ("completion", False)]
    assert messages[2].code == ErrorCode.TARGET_UNREACHABLE
    assert messages[3].report.event_id == EventId.COMMAND_FAILED
    assert craft.target is None and router.refused_counts[ErrorCode.TARGET_UNREACHABLE] == 1


def test_a_crashing_handler_is_a_completion_failure():
    router, _ = make_router()

    def broken(_command: cmd.Command) -> None:
        raise RuntimeError("bug")

    router.register(cmd.UpdateBdotGain, broken)
    messages = decode_all(router.handle(GroundLink(KEY).update_bdot_gain(1e5)))
    assert messages[2].code == ErrorCode.HANDLER_FAULT and not messages[2].success


def test_software_upload_end_to_end():
    router, craft = make_router()
    image = bytes(random.Random(3).randrange(256) for _ in range(1500))
    link = GroundLink(KEY)
    for raw in link.upload_software(image, image_id=4):
        assert all(m.success for m in decode_all(router.handle(raw)))
    assert craft.images[4] == image
    # a corrupted first chunk followed by the clean upload's later chunks: the CRC-32 of the clean image,
    # carried by every chunk, no longer matches what was stored
    bad = link.upload_software(bytes([image[0] ^ 1]) + image[1:], image_id=5)
    good = link.upload_software(image, image_id=5)
    for raw in [bad[0], *good[1:-1]]:
        assert decode_all(router.handle(raw))[2].success
    messages = decode_all(router.handle(good[-1]))
    assert (messages[2].stage, messages[2].success, messages[2].code) == (
        "completion", False, ErrorCode.IMAGE_CHECKSUM_MISMATCH)
    late = link.upload_software(image, image_id=6)
    assert decode_all(router.handle(late[2]))[2].code == ErrorCode.IMAGE_CHUNK_OUT_OF_ORDER
    assert 5 not in craft.images


def test_request_telemetry_returns_time_tagged_samples_and_error_counters():
    router, _ = make_router()
    link = GroundLink(KEY)
    router.handle(b"\x00" * 40)  # one refusal (wrong APID), to be counted
    raw = link.request_telemetry([cmd.HkRequest(HkSet.POWER, 3), cmd.HkRequest(HkSet.ERRORS)])
    messages = decode_all(router.handle(raw))
    hk = [m for m in messages if isinstance(m, HousekeepingMessage)]
    power = [m for m in hk if isinstance(m.sample, PowerHk)]
    assert [m.time_unix_s for m in power] == [T0_UNIX_S - 120.0, T0_UNIX_S - 60.0, T0_UNIX_S]
    assert [m.sample.battery_voltage_V for m in power] == [7.5, 7.25, 7.0]
    errors = [m.sample for m in hk if isinstance(m.sample, ErrorsHk)]
    assert len(errors) == 1 and sum(n for _, n in errors[0].refused_counts) == 1


def test_fault_events_show_in_the_error_telemetry():
    router, _ = make_router()
    (event,) = decode_all(router.report_fault(ErrorCode.DEPLOYER_STALL, aux=2))
    assert event.report.event_id == EventId.FAULT_DETECTED and event.report.aux == 2
    assert router.errors_sample().active_codes == (int(ErrorCode.DEPLOYER_STALL),)


@dataclass(frozen=True)
class RawCommand(cmd.Command):
    """A command with arbitrary service/subtype/function and argument bytes (to forge bad content)."""

    payload: bytes = b""

    def pack_args(self) -> bytes:
        return self.payload


_FORGED_SEQUENCE = itertools.count(1)


def forged(service: int, subtype: int, function: int | None, payload: bytes) -> bytes:
    """Authentic (right key, fresh sequence number) but with content the ground would never send."""
    kind = type("Forged", (RawCommand,), {"SERVICE": service, "SUBTYPE": subtype, "FUNCTION": function})
    return build_telecommand(kind(payload), KEY, 1, next(_FORGED_SEQUENCE))


def with_length_field(raw: bytes, data_len: int) -> bytes:
    return raw[:4] + struct.pack("!H", data_len) + raw[6:]


def refusal_cases() -> list[tuple[str, bytes, ErrorCode]]:
    good = GroundLink(KEY).set_deorbit_target(10.0, 20.0)
    flipped_mac = bytearray(good)
    flipped_mac[-5] ^= 0x40
    flipped_arg = bytearray(good)
    flipped_arg[25] ^= 0x01
    pus_a = bytearray(good)
    pus_a[6] = (1 << 4) | (pus_a[6] & 0x0F)
    tm = TmFactory().housekeeping(PowerHk(7.0, (0.0,) * 5, 50.0), T0_UNIX_S)
    return [
        ("empty", b"", ErrorCode.TOO_SHORT),
        ("four bytes", good[:4], ErrorCode.TOO_SHORT),
        ("truncated", good[:-1], ErrorCode.TRUNCATED),
        ("extended", good + b"\x00", ErrorCode.LENGTH_MISMATCH),
        ("length field too small", with_length_field(good, len(good) - 8), ErrorCode.LENGTH_MISMATCH),
        ("length field too large", with_length_field(good, len(good) - 6), ErrorCode.TRUNCATED),
        ("header-only packet", fix_crc(with_length_field(good[:20], 13)), ErrorCode.TOO_SHORT),
        ("wrong apid", GroundLink(KEY, apid=0x0D4).set_deorbit_target(1.0, 2.0), ErrorCode.WRONG_APID),
        ("telemetry sent up", tm, ErrorCode.NOT_A_TELECOMMAND),
        ("pus-a header", fix_crc(pus_a), ErrorCode.BAD_PUS_VERSION),
        ("bad crc", good[:-1] + bytes([good[-1] ^ 0xFF]), ErrorCode.BAD_CRC),
        ("flipped mac, crc fixed", fix_crc(flipped_mac), ErrorCode.BAD_MAC),
        ("tampered argument, crc fixed", fix_crc(flipped_arg), ErrorCode.BAD_MAC),
        ("wrong key", GroundLink(bytes(32)).set_deorbit_target(10.0, 20.0), ErrorCode.BAD_MAC),
        ("unknown key id", GroundLink(KEY, key_id=2).set_deorbit_target(10.0, 20.0), ErrorCode.UNKNOWN_KEY),
        ("too far ahead", GroundLink(KEY, next_sequence=1_000_000).set_deorbit_target(10.0, 20.0),
         ErrorCode.SEQUENCE_TOO_FAR_AHEAD),
        ("unknown service", forged(17, 1, None, b""), ErrorCode.UNKNOWN_SERVICE),
        ("unknown subtype", forged(8, 2, 4, struct.pack("!dd", 1.0, 2.0)), ErrorCode.UNKNOWN_SUBTYPE),
        ("unknown hk subtype", forged(3, 5, None, b"\x01\x00\x01\x01"), ErrorCode.UNKNOWN_SUBTYPE),
        ("unknown function", forged(8, 1, 99, b""), ErrorCode.UNKNOWN_FUNCTION),
        ("no function id", forged(8, 1, None, b"\x04"), ErrorCode.MALFORMED_ARGUMENTS),
        ("short arguments", forged(8, 1, 4, struct.pack("!d", 1.0)), ErrorCode.MALFORMED_ARGUMENTS),
        ("extra argument byte", forged(8, 1, 4, struct.pack("!dd", 1.0, 2.0) + b"\x00"),
         ErrorCode.MALFORMED_ARGUMENTS),
        ("latitude out of range", forged(8, 1, 4, struct.pack("!dd", 95.0, 2.0)), ErrorCode.ARGUMENT_OUT_OF_RANGE),
        ("nan longitude", forged(8, 1, 4, struct.pack("!dd", 5.0, float("nan"))), ErrorCode.ARGUMENT_OUT_OF_RANGE),
        ("boom too long", forged(8, 1, 7, struct.pack("!IBHdd", 0, 15, 1, 0.0, 3.75)),
         ErrorCode.ARGUMENT_OUT_OF_RANGE),
        ("unknown mode", forged(8, 1, 6, b"\x07"), ErrorCode.ARGUMENT_OUT_OF_RANGE),
        ("f10.7 too low", forged(8, 1, 3, struct.pack("!BIddd", 1, 5, 40.0, 100.0, 3.0)),
         ErrorCode.ARGUMENT_OUT_OF_RANGE),
    ]


@pytest.mark.parametrize(("name", "raw", "code"), refusal_cases(), ids=lambda v: v if isinstance(v, str) else "")
def test_each_refusal_has_its_code(name: str, raw: bytes, code: ErrorCode):
    router, craft = make_router()
    assert_refused(router, craft, raw, code)


def test_replayed_and_old_sequence_numbers_are_refused():
    router, craft = make_router()
    link = GroundLink(KEY)
    first, second, third = (link.change_mode(m) for m in (Mode.DEBUG, Mode.NORMAL, Mode.BARE_BONES))
    router.handle(first)
    assert_refused(router, craft, first, ErrorCode.SEQUENCE_NOT_NEWER)
    router.handle(third)
    assert_refused(router, craft, second, ErrorCode.SEQUENCE_NOT_NEWER)  # older than the last accepted
    assert craft.mode == Mode.BARE_BONES and len(craft.executed) == 2


def test_window_edge_and_a_forgery_does_not_move_the_window():
    router, craft = make_router(window=64)
    forgery = fix_crc(bytearray(GroundLink(bytes(32), next_sequence=64).change_mode(Mode.DEBUG)))
    assert_refused(router, craft, forgery, ErrorCode.BAD_MAC)
    assert router.replay.last_accepted == 0
    messages = decode_all(router.handle(GroundLink(KEY, next_sequence=64).change_mode(Mode.DEBUG)))
    assert messages[0].success and craft.mode == Mode.DEBUG
    fresh, fresh_craft = make_router(window=64)
    assert_refused(fresh, fresh_craft, GroundLink(KEY, next_sequence=65).change_mode(Mode.DEBUG),
                   ErrorCode.SEQUENCE_TOO_FAR_AHEAD)


def test_refusals_are_counted_by_reason():
    router, craft = make_router()
    expected: dict[int, int] = {}
    for _name, raw, code in refusal_cases():
        router.handle(raw)
        expected[int(code)] = expected.get(int(code), 0) + 1
    assert dict(router.errors_sample().refused_counts) == expected
    assert craft.executed == []


FUZZ_PACKETS = 10_000


def test_fuzz_never_crashes_and_never_executes_a_forgery():
    rng = random.Random(20261216)
    router, craft = make_router(window=4096)
    link = GroundLink(KEY)
    authentic_fed: list[cmd.Command] = []
    n_fed = 0
    last_refusal = b""
    samples = _sample_commands()
    while n_fed < FUZZ_PACKETS:
        kind = rng.random()
        if kind < 0.3:
            raw = rng.randbytes(rng.randrange(0, 90))
            expect_refusal = True
        else:
            command = samples[rng.randrange(len(samples))]
            original = link.encode(command)
            raw = _mutate(rng, original)
            expect_refusal = raw != original
        packets = router.handle(raw)
        n_fed += 1
        assert packets and all(isinstance(p, bytes) for p in packets)
        # first reply: TM[1,2] acceptance failure (service, subtype at bytes 7, 8; code before the CRC)
        if expect_refusal:
            assert packets[0][7:9] == b"\x01\x02"
            assert struct.unpack("!H", packets[0][-4:-2])[0] != ErrorCode.HANDLER_FAULT
            last_refusal = packets[0]
        elif kind >= 0.3:  # the flips cancelled out: this is the authentic packet
            authentic_fed.append(command)
            continue
        if kind >= 0.3 and rng.random() < 0.25:
            router.handle(original)  # the authentic packet, never accepted before: must execute
            n_fed += 1
            authentic_fed.append(command)
    assert craft.executed == authentic_fed
    assert len(authentic_fed) > 1000
    assert decode_telemetry(last_refusal).code == ErrorCode(struct.unpack("!H", last_refusal[-4:-2])[0])
    assert router.refused_counts[ErrorCode.HANDLER_FAULT] == 0
    reasons = {c for c, n in router.refused_counts.items() if n}
    for must in (ErrorCode.BAD_MAC, ErrorCode.BAD_CRC, ErrorCode.TRUNCATED, ErrorCode.LENGTH_MISMATCH,
                 ErrorCode.WRONG_APID, ErrorCode.TOO_SHORT):
        assert must in reasons


def _sample_commands() -> list[cmd.Command]:
    return [
        cmd.SetDeorbitTarget(10.0, 20.0),
        cmd.ChangeMode(Mode.DEBUG),
        cmd.UpdateBdotGain(1e5),
        cmd.UpdateLqrWeights((1.0, 1.0, 0.0, 0.0), 1e10),
        cmd.FollowGuidance(0, (cmd.GuidanceSegment(0.0, 100.0, 0.1),)),
        cmd.ManualBoomProfile(0, 3, (cmd.BoomSetpoint(0.0, 1.0),)),
        cmd.UploadSpaceWeather((cmd.SpaceWeatherSample(0, 100.0, 100.0, 4.0),)),
        cmd.RequestTelemetry((cmd.HkRequest(HkSet.GUIDANCE),)),
        cmd.ResetMicrocontroller(),
    ]


def _mutate(rng: random.Random, raw: bytes) -> bytes:
    """Bit flips (with or without a repaired CRC), truncation, extension, or a mix."""
    data = bytearray(raw)
    choice = rng.randrange(5)
    if choice in (0, 1, 4):
        for _ in range(rng.randint(1, 4)):
            i = rng.randrange(len(data))
            data[i] ^= 1 << rng.randrange(8)
    if choice == 1 and len(data) > 2:
        data = bytearray(fix_crc(data))
    if choice in (2, 4):
        del data[rng.randrange(len(data)):]
    if choice == 3:
        data += rng.randbytes(rng.randint(1, 8))
        if rng.random() < 0.5:  # also claim the new length and repair the CRC
            data = bytearray(fix_crc(with_length_field(bytes(data), len(data) - 7)))
    return bytes(data)


@pytest.mark.parametrize("junk", ["not bytes", 40, None, [1, 2, 3]])
def test_non_bytes_input_is_refused_not_raised(junk):
    router, craft = make_router()
    (report, _event) = decode_all(router.handle(junk))  # type: ignore[arg-type]
    assert (report.stage, report.success) == ("acceptance", False)
    assert craft.executed == []


def test_each_source_has_its_own_anti_replay_counter():
    """The operator's commands and a scenario's scheduled ones cannot refuse each other's numbers."""
    from deorbit.fsw.ids import GROUND_SOURCE_ID, SCHEDULE_SOURCE_ID

    router, craft = make_router()
    schedule = GroundLink(KEY, source_id=SCHEDULE_SOURCE_ID)
    ground = GroundLink(KEY, source_id=GROUND_SOURCE_ID)
    def completed(raw: bytes) -> bool:
        reports = [m for m in decode_all(router.handle(raw)) if isinstance(m, VerificationReport)]
        return reports[-1].stage == "completion" and reports[-1].success

    for _ in range(5):
        assert completed(schedule.change_mode(Mode.NORMAL))
    assert completed(ground.change_mode(Mode.DEBUG))  # sequence 1: still new
    assert (router.windows[GROUND_SOURCE_ID].last_accepted, router.windows[SCHEDULE_SOURCE_ID].last_accepted) == (1, 5)
    link = router.link_sample()
    assert (link.last_sequence_ground, link.last_sequence_schedule, link.commands_accepted) == (1, 5, 6)
    unknown = build_telecommand(cmd.ChangeMode(Mode.NORMAL), KEY, 1, 1, 1, source_id=7)  # authentic, no such source
    assert_refused(router, craft, unknown, ErrorCode.UNKNOWN_SOURCE)
    for bad in ({"next_sequence": True}, {"next_sequence": 1.5}, {"key_id": "1"}, {"source_id": 7}):
        with pytest.raises(LinkError, match=next(iter(bad))):
            GroundLink(KEY, **bad)


def test_request_ids_follow_the_sequence_number():
    link = GroundLink(KEY, next_sequence=16_383)
    ids = [request_id_of_tc(link.change_mode(Mode.NORMAL)) for _ in range(3)]
    assert [i & 0x3FFF for i in ids] == [16_383, 0, 1]  # the 14-bit count is the number modulo 2^14
    assert len({request_id_of_tc(GroundLink(KEY, next_sequence=n).change_mode(Mode.NORMAL)) for n in range(1, 200)}) \
        == 199


def test_a_defined_function_without_a_handler_is_not_implemented():
    router = Router({1: KEY}, clock=lambda: T0_UNIX_S)
    link = GroundLink(KEY)
    messages = decode_all(router.handle(link.update_lqr_weights((1.0, 1.0, 1.0, 1.0), 1.0)))
    assert (messages[0].stage, messages[0].success, messages[0].code) == ("acceptance", False,
                                                                          ErrorCode.NOT_IMPLEMENTED)
    messages = decode_all(router.handle(forged(8, 1, 99, b"")))  # an id the link does not define
    assert messages[0].code == ErrorCode.UNKNOWN_FUNCTION
