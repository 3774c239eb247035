"""Ground-side telecommand encoder for the D3 link.

:class:`GroundLink` holds the shared key, its security parameter index and the next anti-replay
sequence number; it validates typed arguments before encoding (raising :class:`CommandArgumentError`,
which names the field and its allowed range) and returns the authenticated packet bytes to uplink.
The packet layouts are those of :mod:`deorbit.fsw.packets` (one definition for both sides).
The telemetry decoder is :func:`deorbit.ground.telemetry.decode_telemetry` (re-exported here).
"""

from __future__ import annotations

import os
import zlib
from collections.abc import Iterable, Sequence

from deorbit.errors import InputError
from deorbit.fsw._codec import ArgumentError
from deorbit.fsw.auth import MIN_KEY_LEN, SEQUENCE_MAX, check_key
from deorbit.fsw.commands import (
    ALL_BOOMS_MASK,
    MAX_CHUNK_BYTES,
    BoomSetpoint,
    ChangeMode,
    Command,
    FollowGuidance,
    GuidanceSegment,
    HkRequest,
    ManualBoomProfile,
    RequestTelemetry,
    ResetMicrocontroller,
    SetDeorbitTarget,
    SoftwareChunk,
    SpaceWeatherSample,
    UpdateBdotGain,
    UpdateLqrWeights,
    UploadSpaceWeather,
)
from deorbit.fsw.ids import APID_CDH, GROUND_SOURCE_ID, SOURCES, HkSet, Mode, ResetKind
from deorbit.fsw.packets import CCSDS_SEQ_MODULO, build_telecommand
from deorbit.ground.telemetry import TelemetryError, decode_telemetry, to_dict

__all__ = ["CommandArgumentError", "GroundLink", "LinkError", "TelemetryError", "ccsds_count_of",
           "decode_telemetry", "read_key_file", "request_id_of_tc", "to_dict"]


class CommandArgumentError(InputError):
    """A telecommand argument is outside its allowed range; ``field`` and ``allowed`` say which and what."""

    def __init__(self, message: str, field: str, allowed: str) -> None:
        super().__init__(message)
        self.field = field
        self.allowed = allowed


class LinkError(InputError):
    """The link cannot encode any more commands (sequence numbers exhausted) or is misconfigured."""


def ccsds_count_of(sequence: int) -> int:
    """The 14-bit CCSDS sequence count of the telecommand with this anti-replay number: the number modulo
    2^14, so that the request ids (which carry the count) of one source repeat only after 16 384 commands
    and are unique across calls of ``deorbit ground send`` (the number is kept in a file)."""
    return sequence % CCSDS_SEQ_MODULO


def request_id_of_tc(raw: bytes) -> int:
    """The PUS request id (first four bytes) that verification reports of this telecommand carry."""
    return int.from_bytes(raw[:4], "big")


MAX_KEY_FILE_BYTES = 4096
"""A key file is a few lines of hex digits (and ``#`` comments); anything larger is not one (read bounded)."""


def read_key_file(path: str | os.PathLike, what: str = "--key-file") -> bytes:
    """The shared link key of a key file: hex digits (whitespace ignored), lines starting with ``#`` are
    comments. :class:`InputError` naming ``what`` for a missing, oversized, binary or malformed file."""
    try:
        with open(path, "rb") as fh:
            data = fh.read(MAX_KEY_FILE_BYTES + 1)
    except OSError as err:
        raise InputError(f"{what}: cannot read {str(path)!r}: {err.strerror or err}") from None
    if len(data) > MAX_KEY_FILE_BYTES:
        raise InputError(f"{what}: {str(path)!r} is larger than {MAX_KEY_FILE_BYTES} bytes; a key file holds hex "
                         "digits only (at least 32 of them)")
    try:
        text = data.decode("ascii")
    except UnicodeDecodeError:
        raise InputError(f"{what}: {str(path)!r} is not text; a key file holds hex digits only") from None
    digits = "".join(w for line in text.splitlines() if not line.lstrip().startswith("#") for w in line.split())
    try:
        key = bytes.fromhex(digits)
    except ValueError:
        raise InputError(f"{what}: {str(path)!r} must hold hex digits only (and # comment lines)") from None
    try:
        return check_key(key)
    except ValueError:
        raise InputError(f"{what}: {str(path)!r} holds {len(key)} bytes; a key has at least {MIN_KEY_LEN} "
                         f"({2 * MIN_KEY_LEN} hex digits)") from None


def _hk_set(value: HkSet | int | str) -> HkSet:
    try:
        return HkSet[value.upper()] if isinstance(value, str) else HkSet(value)
    except (KeyError, ValueError):
        allowed = ", ".join(s.name.lower() for s in HkSet)
        raise CommandArgumentError(f"set = {value!r} is not a housekeeping set; allowed: {allowed}", "set",
                                   allowed) from None


class GroundLink:
    """Builds authenticated telecommands; each successful ``encode`` uses one sequence number."""

    def __init__(self, key: bytes, *, key_id: int = 1, next_sequence: int = 1, apid: int = APID_CDH,
                 source_id: int = GROUND_SOURCE_ID) -> None:
        try:
            self._key = check_key(key)
        except ValueError as err:
            raise LinkError(str(err)) from None
        if type(key_id) is not int or not 0 <= key_id <= 0xFFFF:  # not True, 1.5 or "1"
            raise LinkError(f"key_id = {key_id!r} is not allowed; allowed: integer in [0, 65535]")
        if type(next_sequence) is not int or not 1 <= next_sequence <= SEQUENCE_MAX:
            raise LinkError(f"next_sequence = {next_sequence!r} is not allowed; allowed: integer in "
                            f"[1, {SEQUENCE_MAX}]")
        if source_id not in SOURCES:
            raise LinkError(f"source_id = {source_id!r} is not allowed; allowed: "
                            + ", ".join(f"{k} ({v})" for k, v in SOURCES.items()))
        self.key_id = key_id
        self.next_sequence = next_sequence
        self.apid = apid
        self.source_id = source_id

    def encode(self, command: Command) -> bytes:
        """Validate ``command`` and return the packet; raises :class:`CommandArgumentError`."""
        self._validate(command)
        if self.next_sequence > SEQUENCE_MAX:
            raise LinkError("anti-replay sequence numbers exhausted: rekey the link")
        raw = build_telecommand(command, self._key, self.key_id, self.next_sequence,
                                ccsds_count_of(self.next_sequence), self.apid, self.source_id)
        self.next_sequence += 1
        return raw

    # -- one helper per paper command --------------------------------------------------------------

    def reset_microcontroller(self, kind: ResetKind = ResetKind.SOFTWARE) -> bytes:
        return self.encode(ResetMicrocontroller(kind))

    def upload_software(self, image: bytes, image_id: int, chunk_bytes: int = MAX_CHUNK_BYTES) -> list[bytes]:
        """Split ``image`` into chunks, all carrying the image size and its CRC-32."""
        if not 1 <= chunk_bytes <= MAX_CHUNK_BYTES:
            raise CommandArgumentError(f"chunk_bytes = {chunk_bytes} is not allowed; allowed: [1, "
                                       f"{MAX_CHUNK_BYTES}]", "chunk_bytes", f"[1, {MAX_CHUNK_BYTES}]")
        if not image:
            raise CommandArgumentError("image is empty; allowed: 1 byte or more", "image", "1 byte or more")
        crc = zlib.crc32(image)
        pieces = [image[i:i + chunk_bytes] for i in range(0, len(image), chunk_bytes)]
        chunks = [SoftwareChunk(image_id, i, len(pieces), len(image), crc, p) for i, p in enumerate(pieces)]
        for chunk in chunks:  # validate all before using any sequence number
            self._validate(chunk)
        return [self.encode(c) for c in chunks]

    def upload_space_weather(self, samples: Iterable[SpaceWeatherSample | tuple[int, float, float, float]]) -> bytes:
        rows = tuple(s if isinstance(s, SpaceWeatherSample) else SpaceWeatherSample(*s) for s in samples)
        return self.encode(UploadSpaceWeather(rows))

    def set_deorbit_target(self, latitude_deg: float, longitude_deg: float) -> bytes:
        return self.encode(SetDeorbitTarget(latitude_deg, longitude_deg))

    def follow_guidance(self, epoch_unix_s: int,
                        segments: Iterable[GuidanceSegment | tuple[float, float, float]]) -> bytes:
        rows = tuple(s if isinstance(s, GuidanceSegment) else GuidanceSegment(*s) for s in segments)
        return self.encode(FollowGuidance(epoch_unix_s, rows))

    def change_mode(self, mode: Mode) -> bytes:
        return self.encode(ChangeMode(mode))

    def manual_boom_profile(self, epoch_unix_s: int, setpoints: Iterable[BoomSetpoint | tuple[float, float]],
                            boom_mask: int = ALL_BOOMS_MASK) -> bytes:
        rows = tuple(p if isinstance(p, BoomSetpoint) else BoomSetpoint(*p) for p in setpoints)
        return self.encode(ManualBoomProfile(epoch_unix_s, boom_mask, rows))

    def request_telemetry(self, requests: Sequence[HkRequest | HkSet | str]) -> bytes:
        """One-shot reports of housekeeping sets, given as requests, set ids or names (``"power"``, ...)."""
        rows = tuple(q if isinstance(q, HkRequest) else HkRequest(_hk_set(q)) for q in requests)
        return self.encode(RequestTelemetry(rows))

    def update_bdot_gain(self, gain_A_m2_s_per_T: float) -> bytes:
        return self.encode(UpdateBdotGain(gain_A_m2_s_per_T))

    def update_lqr_weights(self, q_diag: Sequence[float], r: float) -> bytes:
        return self.encode(UpdateLqrWeights(tuple(q_diag), r))  # type: ignore[arg-type]

    def _validate(self, command: Command) -> None:
        try:
            command.validate()
        except ArgumentError as bad:
            raise CommandArgumentError(f"{type(command).__name__}: {bad}", bad.field, bad.allowed) from None
