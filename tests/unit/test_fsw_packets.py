"""D3 link packets: every telecommand and telemetry packet round-trips, layouts match the documented
byte positions (checked here with hmac/struct and a CRC written out, not with the code under test),
and every argument range is enforced on the ground with an error naming the field."""

from __future__ import annotations

import ast
import hashlib
import hmac
import math
import struct
import sys
import zlib
from pathlib import Path

import pytest
from deorbit.errors import DeorbitError
from deorbit.fsw import commands as cmd
from deorbit.fsw.auth import ReplayWindow
from deorbit.fsw.housekeeping import (
    AdcsHk,
    DeployerHk,
    ErrorsHk,
    GuidanceHk,
    LinkHk,
    NavigationHk,
    PowerHk,
    pack_hk,
    unpack_hk,
)
from deorbit.fsw.ids import (
    APID_CDH,
    ErrorCode,
    EventId,
    FunctionId,
    HkSet,
    Mode,
    ResetKind,
    Severity,
    describe,
)
from deorbit.fsw.packets import EventReport, TmFactory, parse_frame
from deorbit.ground.commands import CommandArgumentError, GroundLink, LinkError, request_id_of_tc
from deorbit.ground.telemetry import (
    EventMessage,
    HousekeepingMessage,
    TelemetryError,
    VerificationReport,
    decode_telemetry,
    to_dict,
)
from fsw_support import crc16_ccitt
from spacepackets.ecss.pus_1_verification import MessageSubtype
from spacepackets.ecss.req_id import RequestId

KEY = bytes(range(32))
T0_UNIX_S = 1_800_000_000.0


SAMPLE_COMMANDS: list[cmd.Command] = [
    cmd.ResetMicrocontroller(ResetKind.WATCHDOG),
    cmd.SoftwareChunk(7, 1, 3, 1200, 0xDEADBEEF, b"\x01\x02" * 100),
    cmd.UploadSpaceWeather((cmd.SpaceWeatherSample(1_800_000_000, 150.5, 140.25, 12.0),
                            cmd.SpaceWeatherSample(1_800_086_400, 50.0, 400.0, 400.0))),
    cmd.SetDeorbitTarget(-33.25, 151.125),
    cmd.FollowGuidance(1_800_000_000, (cmd.GuidanceSegment(0.0, 3600.5, 0.215),
                                       cmd.GuidanceSegment(3600.5, 86_400.0, 0.0042))),
    cmd.ChangeMode(Mode.BARE_BONES),
    cmd.ManualBoomProfile(1_800_000_000, 0b0101, (cmd.BoomSetpoint(0.0, 0.0), cmd.BoomSetpoint(60.0, 3.7))),
    cmd.RequestTelemetry((cmd.HkRequest(HkSet.POWER, 3), cmd.HkRequest(HkSet.GUIDANCE))),
    cmd.UpdateBdotGain(2.5e5),
    cmd.UpdateLqrWeights((1.0, 0.0, 1e3, 1e-6), 1e12),
]


def test_every_command_type_has_a_sample():
    assert {type(c) for c in SAMPLE_COMMANDS} == set(cmd.ALL_COMMANDS)
    assert set(cmd.FUNCTIONS) == set(FunctionId)


@pytest.mark.parametrize("command", SAMPLE_COMMANDS, ids=lambda c: type(c).__name__)
def test_command_round_trip_and_frame_layout(command: cmd.Command):
    link = GroundLink(KEY, key_id=3, next_sequence=41)
    raw = link.encode(command)
    assert link.next_sequence == 42
    # primary header: version 0, TC, secondary header, our APID; length field = total - 7
    word0, psc, data_len = struct.unpack("!HHH", raw[:6])
    assert word0 >> 13 == 0 and (word0 >> 12) & 1 == 1 and (word0 >> 11) & 1 == 1
    assert word0 & 0x7FF == APID_CDH
    assert psc >> 14 == 0b11
    assert data_len == len(raw) - 7
    # PUS-C TC header: version 2, service, subtype
    assert raw[6] >> 4 == 2 and raw[7] == command.SERVICE and raw[8] == command.SUBTYPE
    # security header, MAC over everything before it, CRC over everything before it
    spi, seq = struct.unpack("!HI", raw[11:17])
    assert (spi, seq) == (3, 41)
    assert raw[-18:-2] == hmac.new(KEY, raw[:-18], hashlib.sha256).digest()[:16]
    assert struct.unpack("!H", raw[-2:])[0] == crc16_ccitt(raw[:-2])
    body = raw[17:-18]
    if command.FUNCTION is not None:
        assert struct.unpack("!H", body[:2])[0] == command.FUNCTION
        body = body[2:]
    assert body == command.pack_args()
    frame = parse_frame(raw)
    decoded = type(command).decode(body)
    assert decoded == command
    assert frame.sequence == 41 and frame.key_id == 3


def test_target_layout_is_two_doubles():
    raw = GroundLink(KEY).set_deorbit_target(12.5, -45.0)
    assert raw[17:-18] == struct.pack("!Hdd", FunctionId.SET_DEORBIT_TARGET, 12.5, -45.0)


def test_sequence_numbers_and_request_ids_advance():
    link = GroundLink(KEY)
    first, second = link.change_mode(Mode.DEBUG), link.change_mode(Mode.NORMAL)
    assert struct.unpack("!I", first[13:17])[0] + 1 == struct.unpack("!I", second[13:17])[0]
    assert request_id_of_tc(first) != request_id_of_tc(second)


def test_software_upload_chunks_reassemble_to_the_image():
    image = bytes((i * 7 + 3) % 256 for i in range(1300))
    packets = GroundLink(KEY).upload_software(image, image_id=9, chunk_bytes=512)
    chunks = [cmd.SoftwareChunk.decode(parse_frame(p).body[2:]) for p in packets]
    assert [c.chunk_index for c in chunks] == [0, 1, 2] and {c.chunk_count for c in chunks} == {3}
    assert b"".join(c.data for c in chunks) == image
    assert {c.image_crc32 for c in chunks} == {zlib.crc32(image)}


BAD_ARGUMENTS = [
    (cmd.SetDeorbitTarget(90.001, 0.0), "latitude_deg"),
    (cmd.SetDeorbitTarget(0.0, -180.5), "longitude_deg"),
    (cmd.SetDeorbitTarget(math.nan, 0.0), "latitude_deg"),
    (cmd.UploadSpaceWeather((cmd.SpaceWeatherSample(1, 49.9, 100.0, 5.0),)), "samples[0].f107_sfu"),
    (cmd.UploadSpaceWeather((cmd.SpaceWeatherSample(1, 100.0, 100.0, 400.5),)), "samples[0].ap"),
    (cmd.UploadSpaceWeather((cmd.SpaceWeatherSample(5, 100.0, 100.0, 5.0),
                             cmd.SpaceWeatherSample(5, 100.0, 100.0, 5.0))), "samples[1].start_unix_s"),
    (cmd.UploadSpaceWeather(()), "samples"),
    (cmd.FollowGuidance(0, (cmd.GuidanceSegment(0.0, 10.0, 0.6),)), "segments[0].cb_m2_kg"),
    (cmd.FollowGuidance(0, (cmd.GuidanceSegment(0.0, 10.0, 0.1), cmd.GuidanceSegment(5.0, 20.0, 0.1))),
     "segments[1].start_offset_s"),
    (cmd.FollowGuidance(0, (cmd.GuidanceSegment(10.0, 10.0, 0.1),)), "segments[0].end_offset_s"),
    (cmd.ManualBoomProfile(0, 0b1111, (cmd.BoomSetpoint(0.0, 3.71),)), "setpoints[0].boom_length_m"),
    (cmd.ManualBoomProfile(0, 0b1111, (cmd.BoomSetpoint(0.0, -0.01),)), "setpoints[0].boom_length_m"),
    (cmd.ManualBoomProfile(0, 0, (cmd.BoomSetpoint(0.0, 1.0),)), "boom_mask"),
    (cmd.ManualBoomProfile(0, 1, (cmd.BoomSetpoint(5.0, 1.0), cmd.BoomSetpoint(5.0, 2.0))),
     "setpoints[1].time_offset_s"),
    (cmd.RequestTelemetry((cmd.HkRequest(HkSet.POWER, 17),)), "requests[0].samples"),
    (cmd.UpdateBdotGain(0.0), "gain_A_m2_s_per_T"),
    (cmd.UpdateBdotGain(math.inf), "gain_A_m2_s_per_T"),
    (cmd.UpdateLqrWeights((1.0, -1.0, 0.0, 0.0), 1.0), "q_diag[1]"),
    (cmd.UpdateLqrWeights((1.0, 1.0, 1.0, 1.0), 0.0), "r"),
    (cmd.SoftwareChunk(1, 3, 3, 100, 0, b"x"), "chunk_index"),
    (cmd.SoftwareChunk(1, 0, 1, 100, 0, b"x" * 513), "data"),
]


@pytest.mark.parametrize(("command", "field"), BAD_ARGUMENTS, ids=lambda v: v if isinstance(v, str) else "")
def test_ground_refuses_out_of_range_arguments(command: cmd.Command, field: str):
    link = GroundLink(KEY)
    with pytest.raises(CommandArgumentError) as info:
        link.encode(command)
    assert info.value.field == field
    assert field in str(info.value) and "allowed" in str(info.value)
    assert isinstance(info.value, DeorbitError)
    assert link.next_sequence == 1  # a refused command uses no sequence number


def test_range_edges_are_inclusive():
    link = GroundLink(KEY)
    link.set_deorbit_target(90.0, -180.0)
    link.upload_space_weather([(1, 50.0, 400.0, 0.0), (2, 400.0, 50.0, 400.0)])
    link.manual_boom_profile(0, [(0.0, 3.7), (1.0, 0.0)])
    assert link.next_sequence == 4


def test_link_configuration_errors():
    with pytest.raises(LinkError):
        GroundLink(b"short")
    with pytest.raises(LinkError):
        GroundLink(KEY, next_sequence=0)
    link = GroundLink(KEY, next_sequence=2**32 - 1)
    link.change_mode(Mode.NORMAL)
    with pytest.raises(LinkError):
        link.change_mode(Mode.NORMAL)


HK_SAMPLES = [
    PowerHk(7.75, (4.5, 4.25, 0.0, 0.5, 2.0), 62.5),
    DeployerHk((3.5, 3.5, 1.25, 0.0), (120, 118, 3600, 0), (4200, 4199, -12, 0), 0b0100),
    AdcsHk((21000.5, -1500.25, 40000.0), (0.5, -0.25, 0.125), (0.1875, 0.0, -0.1875), (10, 20, 30)),
    NavigationHk(1, 9, (6_778_137.123, -1.5e3, 2.5), (-7.5e3, 0.001, 7612.4)),
    ErrorsHk((int(ErrorCode.DEPLOYER_STALL), int(ErrorCode.GPS_NO_FIX)),
             ((int(ErrorCode.BAD_MAC), 3), (int(ErrorCode.SEQUENCE_NOT_NEWER), 70_000))),
    GuidanceHk(0, 12, 3, 1_800_003_600, 0.125, -33.25, 151.125, -33.5, 151.0, 1_801_000_000),
    LinkHk(17, 4_000_000_000, 21, 3, 0xDEADBEEF),
]


def test_every_hk_set_has_a_sample():
    assert {s.SET_ID for s in HK_SAMPLES} == set(HkSet)


@pytest.mark.parametrize("sample", HK_SAMPLES, ids=lambda s: type(s).__name__)
def test_housekeeping_round_trip_with_time_tag(sample):
    raw = TmFactory().housekeeping(sample, T0_UNIX_S + 12.345)
    assert struct.unpack("!H", raw[:2])[0] & 0x7FF == APID_CDH and (raw[0] >> 4) & 1 == 0  # TM
    assert raw[7] == 3 and raw[8] == 25
    assert struct.unpack("!H", raw[-2:])[0] == crc16_ccitt(raw[:-2])
    message = decode_telemetry(raw)
    assert isinstance(message, HousekeepingMessage)
    assert message.sample == sample
    assert message.time_unix_s == pytest.approx(T0_UNIX_S + 12.345, abs=1e-3)
    assert to_dict(message)["set"] == sample.SET_ID.name.lower()
    assert unpack_hk(pack_hk(sample)) == sample


def test_power_layout_field_by_field():
    raw = pack_hk(HK_SAMPLES[0])
    assert raw == struct.pack("!Hf5ff", HkSet.POWER, 7.75, 4.5, 4.25, 0.0, 0.5, 2.0, 62.5)


@pytest.mark.parametrize("subtype", [MessageSubtype.TM_ACCEPTANCE_SUCCESS, MessageSubtype.TM_ACCEPTANCE_FAILURE,
                                     MessageSubtype.TM_COMPLETION_SUCCESS, MessageSubtype.TM_COMPLETION_FAILURE])
def test_verification_reports_round_trip(subtype):
    tc = GroundLink(KEY).change_mode(Mode.DEBUG)
    failure = subtype % 2 == 0
    code = ErrorCode.ARGUMENT_OUT_OF_RANGE if failure else None
    raw = TmFactory().verification(subtype, RequestId.unpack(tc[:4]), T0_UNIX_S, code)
    report = decode_telemetry(raw)
    assert isinstance(report, VerificationReport)
    assert report.success is not failure
    assert report.stage == ("acceptance" if subtype <= 2 else "completion")
    assert report.request_id == request_id_of_tc(tc)
    assert report.code == code
    if failure:
        assert struct.unpack("!H", raw[-4:-2])[0] == ErrorCode.ARGUMENT_OUT_OF_RANGE


def test_event_round_trip():
    event = EventReport(EventId.FAULT_DETECTED, int(ErrorCode.ENCODER_NO_COUNTS), 0, 2)
    message = decode_telemetry(TmFactory().event(Severity.HIGH, event, T0_UNIX_S))
    assert isinstance(message, EventMessage)
    assert message.severity == Severity.HIGH and message.report == event


def test_corrupted_telemetry_is_a_clear_error():
    raw = bytearray(TmFactory().housekeeping(HK_SAMPLES[0], T0_UNIX_S))
    raw[20] ^= 0x01
    with pytest.raises(TelemetryError, match="rejected"):
        decode_telemetry(bytes(raw))
    with pytest.raises(TelemetryError):
        decode_telemetry(b"\x08")


def test_error_codes_are_described_and_distinct():
    texts = [describe(c) for c in ErrorCode]
    assert all(texts) and len(set(texts)) == len(texts)
    assert "unknown" in describe(0xFFFF)


def test_replay_window():
    w = ReplayWindow(window=4)
    assert [w.classify(s) for s in (0, 1, 4, 5)] == ["not_newer", "ok", "ok", "too_far"]
    w.commit(3)
    assert [w.classify(s) for s in (2, 3, 4, 7, 8)] == ["not_newer", "not_newer", "ok", "ok", "too_far"]
    with pytest.raises(ValueError):
        w.commit(3)


LINK_MODULES = ["_codec", "auth", "commands", "housekeeping", "ids", "packets", "router"]


@pytest.mark.parametrize("name", LINK_MODULES)
def test_flight_modules_import_no_simulator(name: str):
    source = (Path(cmd.__file__).parent / f"{name}.py").read_text()
    allowed = set(sys.stdlib_module_names) | {"spacepackets", "numpy"}
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            modules = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            modules = [node.module or ""]
        else:
            continue
        for module in modules:
            assert module.split(".")[0] in allowed or module.startswith("deorbit.fsw"), module


def test_operations_doc_lists_every_code_and_function():
    doc = (Path(__file__).resolve().parents[2] / "docs" / "operations.md").read_text()
    for code in ErrorCode:
        assert f"| 0x{code.value:04X} | `{code.name}` | {describe(code)} |" in doc
    for function in FunctionId:
        assert f"| {function.value} `{function.name}` |" in doc
