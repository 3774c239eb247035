"""Typed telecommand arguments: one frozen dataclass per command, each with its byte layout.

Every command knows its PUS service/subtype (and function id for TC[8,1]), checks its own arguments
(``validate``: raises :class:`ArgumentError` naming the field and the allowed range), packs them
(``pack_args``) and decodes them (``unpack_args``, which validates too, so the flight side sees only
in-range values). All layouts are big-endian ``struct`` formats; floats are IEEE-754 binary64 so that a
value that passed the range check on the ground passes it on board unchanged.

The commands follow the D3 mission paper's ground-command list (Omar & Bevilacqua 2019, §5).
"""

from __future__ import annotations

import struct
from dataclasses import dataclass
from typing import ClassVar, Self

from deorbit.fsw._codec import ArgumentError, Reader, check_count, check_int, check_range, enum_value
from deorbit.fsw.ids import (
    SERVICE_FUNCTION,
    SERVICE_HOUSEKEEPING,
    SUBTYPE_HK_ONE_SHOT,
    SUBTYPE_PERFORM_FUNCTION,
    FunctionId,
    HkSet,
    Mode,
    ResetKind,
)

U16_MAX = 2**16 - 1
U32_MAX = 2**32 - 1

# Link-level validity ranges (the flight side may refuse more, e.g. a latitude above the inclination).
F107_MIN_SFU, F107_MAX_SFU = 50.0, 400.0
AP_MIN, AP_MAX = 0.0, 400.0
MAX_SPACE_WEATHER_SAMPLES = 32
LATITUDE_MAX_DEG = 90.0
LONGITUDE_MAX_DEG = 180.0
CB_MIN_M2_KG, CB_MAX_M2_KG = 0.001, 0.5
"""Sanity bound on a commanded ballistic coefficient; the device's own reach (about 0.004-0.22) is
checked by the guidance tracker, not by the link."""
MAX_GUIDANCE_SEGMENTS = 64
MAX_PROFILE_OFFSET_S = 366 * 86_400.0
"""Profiles (guidance, boom) may span at most a year from their epoch."""
BOOM_LENGTH_MAX_M = 3.7
MAX_BOOM_SETPOINTS = 64
ALL_BOOMS_MASK = 0b1111
MAX_CHUNK_BYTES = 512
MAX_IMAGE_BYTES = 16 * 2**20
MAX_HK_SAMPLES = 16
MAX_HK_REQUESTS = len(HkSet)
BDOT_GAIN_MAX = 1e9
LQR_WEIGHT_MAX = 1e20
LQR_STATE_DIM = 4


@dataclass(frozen=True)
class Command:
    """Base of all telecommands; subclasses set SERVICE, SUBTYPE and FUNCTION."""

    SERVICE: ClassVar[int] = SERVICE_FUNCTION
    SUBTYPE: ClassVar[int] = SUBTYPE_PERFORM_FUNCTION
    FUNCTION: ClassVar[FunctionId | None] = None

    def validate(self) -> None:  # pragma: no cover - every subclass overrides
        raise NotImplementedError

    def pack_args(self) -> bytes:  # pragma: no cover
        raise NotImplementedError

    @classmethod
    def unpack_args(cls, data: bytes) -> Self:  # pragma: no cover
        raise NotImplementedError

    @classmethod
    def decode(cls, data: bytes) -> Self:
        """Unpack and validate (what the flight side calls)."""
        command = cls.unpack_args(data)
        command.validate()
        return command


@dataclass(frozen=True)
class ResetMicrocontroller(Command):
    """Reset the flight computer. Layout: ``kind u8`` (:class:`ResetKind`)."""

    FUNCTION = FunctionId.RESET_MICROCONTROLLER
    kind: ResetKind = ResetKind.SOFTWARE

    def validate(self) -> None:
        enum_value("kind", ResetKind, int(self.kind))

    def pack_args(self) -> bytes:
        return struct.pack("!B", int(self.kind))

    @classmethod
    def unpack_args(cls, data: bytes) -> Self:
        r = Reader(data, "reset arguments")
        (kind,) = r.take("!B")
        r.finish()
        return cls(enum_value("kind", ResetKind, kind))


@dataclass(frozen=True)
class SoftwareChunk(Command):
    """One chunk of a software image upload.

    Layout: ``image_id u16 | chunk_index u16 | chunk_count u16 | image_size_bytes u32 | image_crc32 u32
    | chunk_len u16 | chunk bytes``. The on-board image store checks the CRC-32 (zlib polynomial) of the
    whole image when the last chunk arrives; each chunk is protected by the packet MAC.
    """

    FUNCTION = FunctionId.UPDATE_SOFTWARE
    image_id: int
    chunk_index: int
    chunk_count: int
    image_size_bytes: int
    image_crc32: int
    data: bytes

    def validate(self) -> None:
        check_int("image_id", self.image_id, 0, U16_MAX)
        check_int("chunk_count", self.chunk_count, 1, U16_MAX)
        check_int("chunk_index", self.chunk_index, 0, self.chunk_count - 1)
        check_int("image_size_bytes", self.image_size_bytes, 1, min(MAX_IMAGE_BYTES, self.chunk_count * MAX_CHUNK_BYTES))
        check_int("image_crc32", self.image_crc32, 0, U32_MAX)
        if not 1 <= len(self.data) <= MAX_CHUNK_BYTES:
            raise ArgumentError("data", f"1 to {MAX_CHUNK_BYTES} bytes", len(self.data))

    def pack_args(self) -> bytes:
        head = struct.pack("!HHHIIH", self.image_id, self.chunk_index, self.chunk_count,
                           self.image_size_bytes, self.image_crc32, len(self.data))
        return head + bytes(self.data)

    @classmethod
    def unpack_args(cls, data: bytes) -> Self:
        r = Reader(data, "software chunk")
        image_id, index, count, size, crc, n = r.take("!HHHIIH")
        chunk = r.take_bytes(n)
        r.finish()
        return cls(image_id, index, count, size, crc, chunk)


@dataclass(frozen=True)
class SpaceWeatherSample:
    """Indices valid from ``start_unix_s`` (UTC seconds since 1970) until the next sample."""

    start_unix_s: int
    f107_sfu: float
    f107_avg81_sfu: float
    ap: float


_SW_FORMAT = "!Iddd"


@dataclass(frozen=True)
class UploadSpaceWeather(Command):
    """F10.7 (daily and 81-day mean, sfu) and Ap indices for the density forecast.

    Layout: ``count u8 | count x (start_unix_s u32 | f107_sfu f64 | f107_avg81_sfu f64 | ap f64)``,
    start times strictly increasing.
    """

    FUNCTION = FunctionId.UPLOAD_SPACE_WEATHER
    samples: tuple[SpaceWeatherSample, ...]

    def validate(self) -> None:
        check_count("samples", self.samples, 1, MAX_SPACE_WEATHER_SAMPLES)
        previous = -1
        for i, s in enumerate(self.samples):
            check_int(f"samples[{i}].start_unix_s", s.start_unix_s, previous + 1, U32_MAX)
            check_range(f"samples[{i}].f107_sfu", s.f107_sfu, F107_MIN_SFU, F107_MAX_SFU)
            check_range(f"samples[{i}].f107_avg81_sfu", s.f107_avg81_sfu, F107_MIN_SFU, F107_MAX_SFU)
            check_range(f"samples[{i}].ap", s.ap, AP_MIN, AP_MAX)
            previous = s.start_unix_s

    def pack_args(self) -> bytes:
        out = bytearray(struct.pack("!B", len(self.samples)))
        for s in self.samples:
            out += struct.pack(_SW_FORMAT, s.start_unix_s, s.f107_sfu, s.f107_avg81_sfu, s.ap)
        return bytes(out)

    @classmethod
    def unpack_args(cls, data: bytes) -> Self:
        r = Reader(data, "space weather")
        (n,) = r.take("!B")
        samples = tuple(SpaceWeatherSample(*r.take(_SW_FORMAT)) for _ in range(n))
        r.finish()
        return cls(samples)


@dataclass(frozen=True)
class SetDeorbitTarget(Command):
    """Desired re-entry point, geodetic (WGS-84). Layout: ``latitude_deg f64 | longitude_deg f64``."""

    FUNCTION = FunctionId.SET_DEORBIT_TARGET
    latitude_deg: float
    longitude_deg: float

    def validate(self) -> None:
        check_range("latitude_deg", self.latitude_deg, -LATITUDE_MAX_DEG, LATITUDE_MAX_DEG)
        check_range("longitude_deg", self.longitude_deg, -LONGITUDE_MAX_DEG, LONGITUDE_MAX_DEG)

    def pack_args(self) -> bytes:
        return struct.pack("!dd", self.latitude_deg, self.longitude_deg)

    @classmethod
    def unpack_args(cls, data: bytes) -> Self:
        r = Reader(data, "de-orbit target")
        lat, lon = r.take("!dd")
        r.finish()
        return cls(lat, lon)


@dataclass(frozen=True)
class GuidanceSegment:
    """Hold ``cb_m2_kg`` from ``start_offset_s`` to ``end_offset_s`` after the profile epoch."""

    start_offset_s: float
    end_offset_s: float
    cb_m2_kg: float


_SEGMENT_FORMAT = "!ddd"


@dataclass(frozen=True)
class FollowGuidance(Command):
    """A pre-computed ballistic-coefficient profile to track.

    Layout: ``epoch_unix_s u32 | count u16 | count x (start_offset_s f64 | end_offset_s f64 |
    cb_m2_kg f64)``; segments non-empty, ordered and non-overlapping.
    """

    FUNCTION = FunctionId.FOLLOW_GUIDANCE
    epoch_unix_s: int
    segments: tuple[GuidanceSegment, ...]

    def validate(self) -> None:
        check_int("epoch_unix_s", self.epoch_unix_s, 0, U32_MAX)
        check_count("segments", self.segments, 1, MAX_GUIDANCE_SEGMENTS)
        previous_end = 0.0
        for i, seg in enumerate(self.segments):
            check_range(f"segments[{i}].start_offset_s", seg.start_offset_s, previous_end, MAX_PROFILE_OFFSET_S)
            check_range(f"segments[{i}].end_offset_s", seg.end_offset_s, seg.start_offset_s,
                        MAX_PROFILE_OFFSET_S, lo_open=True)
            check_range(f"segments[{i}].cb_m2_kg", seg.cb_m2_kg, CB_MIN_M2_KG, CB_MAX_M2_KG)
            previous_end = seg.end_offset_s

    def pack_args(self) -> bytes:
        out = bytearray(struct.pack("!IH", self.epoch_unix_s, len(self.segments)))
        for seg in self.segments:
            out += struct.pack(_SEGMENT_FORMAT, seg.start_offset_s, seg.end_offset_s, seg.cb_m2_kg)
        return bytes(out)

    @classmethod
    def unpack_args(cls, data: bytes) -> Self:
        r = Reader(data, "guidance profile")
        epoch, n = r.take("!IH")
        segments = tuple(GuidanceSegment(*r.take(_SEGMENT_FORMAT)) for _ in range(n))
        r.finish()
        return cls(epoch, segments)


@dataclass(frozen=True)
class ChangeMode(Command):
    """Layout: ``mode u8`` (:class:`Mode`: normal, debug, bare-bones)."""

    FUNCTION = FunctionId.CHANGE_MODE
    mode: Mode

    def validate(self) -> None:
        enum_value("mode", Mode, int(self.mode))

    def pack_args(self) -> bytes:
        return struct.pack("!B", int(self.mode))

    @classmethod
    def unpack_args(cls, data: bytes) -> Self:
        r = Reader(data, "mode")
        (mode,) = r.take("!B")
        r.finish()
        return cls(enum_value("mode", Mode, mode))


@dataclass(frozen=True)
class BoomSetpoint:
    """Drive the selected booms to ``boom_length_m`` at ``time_offset_s`` after the profile epoch."""

    time_offset_s: float
    boom_length_m: float


@dataclass(frozen=True)
class ManualBoomProfile(Command):
    """Manual deployment profile for a subset of the four booms.

    Layout: ``epoch_unix_s u32 | boom_mask u8 (bit i = boom i) | count u16 | count x (time_offset_s f64 |
    boom_length_m f64)``; times strictly increasing, lengths in [0, 3.7] m.
    """

    FUNCTION = FunctionId.MANUAL_BOOM_PROFILE
    epoch_unix_s: int
    boom_mask: int
    setpoints: tuple[BoomSetpoint, ...]

    def validate(self) -> None:
        check_int("epoch_unix_s", self.epoch_unix_s, 0, U32_MAX)
        check_int("boom_mask", self.boom_mask, 1, ALL_BOOMS_MASK)
        check_count("setpoints", self.setpoints, 1, MAX_BOOM_SETPOINTS)
        previous = -1.0
        for i, p in enumerate(self.setpoints):
            check_range(f"setpoints[{i}].time_offset_s", p.time_offset_s, max(previous, 0.0),
                        MAX_PROFILE_OFFSET_S, lo_open=previous >= 0.0)
            check_range(f"setpoints[{i}].boom_length_m", p.boom_length_m, 0.0, BOOM_LENGTH_MAX_M)
            previous = p.time_offset_s

    def pack_args(self) -> bytes:
        out = bytearray(struct.pack("!IBH", self.epoch_unix_s, self.boom_mask, len(self.setpoints)))
        for p in self.setpoints:
            out += struct.pack("!dd", p.time_offset_s, p.boom_length_m)
        return bytes(out)

    @classmethod
    def unpack_args(cls, data: bytes) -> Self:
        r = Reader(data, "boom profile")
        epoch, mask, n = r.take("!IBH")
        points = tuple(BoomSetpoint(*r.take("!dd")) for _ in range(n))
        r.finish()
        return cls(epoch, mask, points)


@dataclass(frozen=True)
class HkRequest:
    """The latest ``samples`` samples of one housekeeping set (newest last)."""

    set_id: HkSet
    samples: int = 1


@dataclass(frozen=True)
class RequestTelemetry(Command):
    """TC[3,27] one-shot housekeeping request. Layout: ``count u8 | count x (set_id u16 | samples u8)``."""

    SERVICE = SERVICE_HOUSEKEEPING
    SUBTYPE = SUBTYPE_HK_ONE_SHOT
    FUNCTION = None
    requests: tuple[HkRequest, ...]

    def validate(self) -> None:
        check_count("requests", self.requests, 1, MAX_HK_REQUESTS)
        for i, q in enumerate(self.requests):
            enum_value(f"requests[{i}].set_id", HkSet, int(q.set_id))
            check_int(f"requests[{i}].samples", q.samples, 1, MAX_HK_SAMPLES)

    def pack_args(self) -> bytes:
        out = bytearray(struct.pack("!B", len(self.requests)))
        for q in self.requests:
            out += struct.pack("!HB", int(q.set_id), q.samples)
        return bytes(out)

    @classmethod
    def unpack_args(cls, data: bytes) -> Self:
        r = Reader(data, "telemetry request")
        (n,) = r.take("!B")
        requests = []
        for i in range(n):
            set_id, samples = r.take("!HB")
            requests.append(HkRequest(enum_value(f"requests[{i}].set_id", HkSet, set_id), samples))
        r.finish()
        return cls(tuple(requests))


@dataclass(frozen=True)
class UpdateBdotGain(Command):
    """B-dot detumble gain k in m = -k dB/dt. Layout: ``gain_A_m2_s_per_T f64``, in (0, 1e9]."""

    FUNCTION = FunctionId.UPDATE_BDOT_GAIN
    gain_A_m2_s_per_T: float

    def validate(self) -> None:
        check_range("gain_A_m2_s_per_T", self.gain_A_m2_s_per_T, 0.0, BDOT_GAIN_MAX, lo_open=True)

    def pack_args(self) -> bytes:
        return struct.pack("!d", self.gain_A_m2_s_per_T)

    @classmethod
    def unpack_args(cls, data: bytes) -> Self:
        r = Reader(data, "B-dot gain")
        (gain,) = r.take("!d")
        r.finish()
        return cls(gain)


@dataclass(frozen=True)
class UpdateLqrWeights(Command):
    """LQR tracking weights: diagonal of Q (4 in-plane relative states) and the scalar R.

    Layout: ``q_diag 4 x f64 (each in [0, 1e20]) | r f64 (in (0, 1e20])``; the flight side recomputes
    the gain from them.
    """

    FUNCTION = FunctionId.UPDATE_LQR_WEIGHTS
    q_diag: tuple[float, float, float, float]
    r: float

    def validate(self) -> None:
        if len(self.q_diag) != LQR_STATE_DIM:
            raise ArgumentError("q_diag", f"{LQR_STATE_DIM} entries", len(self.q_diag))
        for i, q in enumerate(self.q_diag):
            check_range(f"q_diag[{i}]", q, 0.0, LQR_WEIGHT_MAX)
        check_range("r", self.r, 0.0, LQR_WEIGHT_MAX, lo_open=True)

    def pack_args(self) -> bytes:
        return struct.pack("!4dd", *self.q_diag, self.r)

    @classmethod
    def unpack_args(cls, data: bytes) -> Self:
        r = Reader(data, "LQR weights")
        *q, weight_r = r.take("!4dd")
        r.finish()
        return cls((q[0], q[1], q[2], q[3]), weight_r)


ALL_COMMANDS: tuple[type[Command], ...] = (
    ResetMicrocontroller, SoftwareChunk, UploadSpaceWeather, SetDeorbitTarget, FollowGuidance,
    ChangeMode, ManualBoomProfile, RequestTelemetry, UpdateBdotGain, UpdateLqrWeights,
)
FUNCTIONS: dict[int, type[Command]] = {c.FUNCTION: c for c in ALL_COMMANDS if c.FUNCTION is not None}
"""TC[8,1] function id -> command type."""
RECOVERY_COMMANDS: frozenset[type[Command]] = frozenset({ResetMicrocontroller, ChangeMode, RequestTelemetry})
"""Accepted in every operating mode and phase, whatever the mode gate says: the ground can always reset
the computer, change the mode and look at the telemetry, so no mode or phase can lock it out."""
