"""CCSDS space packets with PUS-C headers for the D3 link, built and parsed with ``spacepackets``.

Telecommand (ground -> flight), one CCSDS space packet::

    primary header (6)      version 0, type TC, secondary header flag 1, APID, unsegmented, count, length
    PUS-C TC header (5)     PUS version 2 | ack flags, service, subtype, source id u16
    security header (6)     SPI u16 | anti-replay sequence u32                 (see deorbit.fsw.auth)
    function id (2)         u16, TC[8,1] only
    arguments (n)           the command's layout (deorbit.fsw.commands)
    MAC (16)                truncated HMAC-SHA256 over every byte before it
    packet error control    CRC-16/CCITT (PUS) over every byte before it

Telemetry (flight -> ground): PUS-C TM packets on the same APID, time-tagged with a 7-byte CCSDS
Day-Segmented (CDS short) time code, CRC-16 at the end. Verification TM[1,x] source data is the
request id of the telecommand (its first four header bytes) plus, on failure, the error code (u16);
events TM[5,severity] carry :class:`EventReport`; housekeeping TM[3,25] carries a set from
:mod:`deorbit.fsw.housekeeping`.
"""

from __future__ import annotations

import datetime
import struct
from dataclasses import dataclass

from spacepackets.ccsds.spacepacket import CCSDS_HEADER_LEN, PacketType, SequenceFlags, SpacePacketHeader
from spacepackets.ccsds.time import CdsShortTimestamp
from spacepackets.ecss.fields import PacketFieldEnum
from spacepackets.ecss.pus_1_verification import (
    FailureNotice,
    ManagedParamsVerification,
    MessageSubtype,
    Service1Tm,
    VerificationParams,
)
from spacepackets.ecss.req_id import RequestId
from spacepackets.ecss.tc import InvalidTcCrc16Error, PusTc, PusTcDataFieldHeader
from spacepackets.ecss.tm import PusTm

from deorbit.fsw.auth import MAC_LEN, SECURITY_HEADER_FORMAT, SECURITY_HEADER_LEN, compute_mac
from deorbit.fsw.commands import Command
from deorbit.fsw.housekeeping import HkSample, pack_hk
from deorbit.fsw.ids import (
    APID_CDH,
    GROUND_SOURCE_ID,
    SERVICE_EVENT,
    SERVICE_HOUSEKEEPING,
    SUBTYPE_HK_REPORT,
    ErrorCode,
    EventId,
    Severity,
)

PUS_C_VERSION = 2
CRC_LEN = 2
FUNCTION_ID_FORMAT = "!H"
TIMESTAMP_LEN = CdsShortTimestamp.TIMESTAMP_SIZE
ERROR_CODE_BYTES = 2
VERIFICATION_PARAMS = ManagedParamsVerification(bytes_step_id=1, bytes_err_code=ERROR_CODE_BYTES)
TC_HEADERS_LEN = CCSDS_HEADER_LEN + PusTcDataFieldHeader.PUS_C_SEC_HEADER_LEN
MIN_TC_LEN = TC_HEADERS_LEN + SECURITY_HEADER_LEN + MAC_LEN + CRC_LEN
"""Smallest authenticated telecommand (no arguments), bytes."""
CCSDS_SEQ_MODULO = 2**14
U16_MODULO = 2**16


def build_telecommand(command: Command, key: bytes, key_id: int, sequence: int, ccsds_count: int = 0,
                      apid: int = APID_CDH, source_id: int = GROUND_SOURCE_ID) -> bytes:
    """Pack, authenticate and checksum one telecommand (the caller validates ``command`` first)."""
    body = command.pack_args()
    if command.FUNCTION is not None:
        body = struct.pack(FUNCTION_ID_FORMAT, int(command.FUNCTION)) + body
    unsigned = struct.pack(SECURITY_HEADER_FORMAT, key_id, sequence) + body
    tc = PusTc(service=command.SERVICE, message_subtype=command.SUBTYPE, apid=apid,
               app_data=unsigned + bytes(MAC_LEN), seq_count=ccsds_count % CCSDS_SEQ_MODULO,
               source_id=source_id)
    covered = bytes(tc.pack())[: -(MAC_LEN + CRC_LEN)]
    tc.app_data = unsigned + compute_mac(key, covered)
    return bytes(tc.pack())


class FrameRefused(Exception):
    """A telecommand failed a structural check; ``code`` says which."""

    def __init__(self, code: ErrorCode) -> None:
        super().__init__(code.name)
        self.code = code


@dataclass(frozen=True)
class TcFrame:
    """A structurally valid telecommand, not yet authenticated."""

    tc: PusTc
    key_id: int
    sequence: int
    body: bytes
    """Function id (TC[8,1]) and arguments."""
    mac: bytes
    covered: bytes
    """The bytes the MAC must cover."""


def request_id_of(raw: bytes) -> RequestId:
    """Request id (first four header bytes) of whatever arrived, zero-padded if it is shorter."""
    return RequestId.unpack(bytes(raw[:4]).ljust(4, b"\x00"))


def parse_frame(raw: bytes, apid: int = APID_CDH) -> TcFrame:
    """Structural checks in order: size, primary header, APID, length field, PUS version, CRC.

    Raises :class:`FrameRefused`; never anything else for a ``bytes`` input.
    """
    if len(raw) < CCSDS_HEADER_LEN:
        raise FrameRefused(ErrorCode.TOO_SHORT)
    header = SpacePacketHeader.unpack(raw)
    if header.ccsds_version != 0 or not header.sec_header_flag or header.seq_flags != SequenceFlags.UNSEGMENTED:
        raise FrameRefused(ErrorCode.BAD_PRIMARY_HEADER)
    if header.packet_type != PacketType.TC:
        raise FrameRefused(ErrorCode.NOT_A_TELECOMMAND)
    if header.apid != apid:
        raise FrameRefused(ErrorCode.WRONG_APID)
    if len(raw) < header.packet_len:
        raise FrameRefused(ErrorCode.TRUNCATED)
    if len(raw) > header.packet_len:
        raise FrameRefused(ErrorCode.LENGTH_MISMATCH)
    if len(raw) < MIN_TC_LEN:
        raise FrameRefused(ErrorCode.TOO_SHORT)
    if raw[CCSDS_HEADER_LEN] >> 4 != PUS_C_VERSION:
        raise FrameRefused(ErrorCode.BAD_PUS_VERSION)
    try:
        tc = PusTc.unpack(bytes(raw))
    except InvalidTcCrc16Error:
        raise FrameRefused(ErrorCode.BAD_CRC) from None
    app = tc.app_data
    key_id, sequence = struct.unpack_from(SECURITY_HEADER_FORMAT, app)
    return TcFrame(tc=tc, key_id=key_id, sequence=sequence, body=app[SECURITY_HEADER_LEN:-MAC_LEN],
                   mac=app[-MAC_LEN:], covered=bytes(raw[: -(MAC_LEN + CRC_LEN)]))


def cds_time(t_unix_s: float) -> bytes:
    """7-byte CDS short time code of a Unix UTC time."""
    dt = datetime.datetime.fromtimestamp(t_unix_s, tz=datetime.UTC)
    return CdsShortTimestamp.from_datetime(dt).pack()


def cds_to_unix_s(timestamp: bytes) -> float:
    stamp = CdsShortTimestamp.unpack(timestamp)
    return stamp.as_unix_seconds()


@dataclass(frozen=True)
class EventReport:
    """TM[5,x] source data: ``event_id u16 | code u16 | request_id u32 | aux u32``.

    ``request_id`` is that of the telecommand concerned (0 for faults), ``aux`` is event specific
    (e.g. the boom index of a deployer fault, the new mode).
    """

    event_id: EventId
    code: int
    request_id: int = 0
    aux: int = 0

    FORMAT = "!HHII"

    def pack(self) -> bytes:
        return struct.pack(self.FORMAT, int(self.event_id), self.code, self.request_id, self.aux)

    @classmethod
    def unpack(cls, data: bytes) -> EventReport:
        if len(data) != struct.calcsize(cls.FORMAT):
            raise ValueError(f"event report needs {struct.calcsize(cls.FORMAT)} bytes, got {len(data)}")
        event_id, code, request_id, aux = struct.unpack(cls.FORMAT, data)
        return cls(EventId(event_id), code, request_id, aux)


class TmFactory:
    """Builds the flight side's telemetry packets with running CCSDS and PUS message counters."""

    def __init__(self, apid: int = APID_CDH, destination_id: int = GROUND_SOURCE_ID) -> None:
        self.apid = apid
        self.destination_id = destination_id
        self._ccsds_count = 0
        self._message_count = 0

    def _counters(self) -> tuple[int, int]:
        counts = (self._ccsds_count, self._message_count)
        self._ccsds_count = (self._ccsds_count + 1) % CCSDS_SEQ_MODULO
        self._message_count = (self._message_count + 1) % U16_MODULO
        return counts

    def verification(self, subtype: MessageSubtype, request_id: RequestId, t_unix_s: float,
                     code: ErrorCode | None = None) -> bytes:
        notice = None
        if code is not None:
            notice = FailureNotice(PacketFieldEnum.with_byte_size(ERROR_CODE_BYTES, int(code)), b"")
        ccsds_count, _ = self._counters()
        tm = Service1Tm(apid=self.apid, message_subtype=subtype, timestamp=cds_time(t_unix_s),
                        verif_params=VerificationParams(req_id=request_id, failure_notice=notice),
                        seq_count=ccsds_count, destination_id=self.destination_id)
        return bytes(tm.pack())

    def _tm(self, service: int, subtype: int, source: bytes, t_unix_s: float) -> bytes:
        ccsds_count, message_count = self._counters()
        tm = PusTm(service=service, message_subtype=subtype, timestamp=cds_time(t_unix_s), source_data=source,
                   apid=self.apid, seq_count=ccsds_count, message_counter=message_count,
                   destination_id=self.destination_id)
        return bytes(tm.pack())

    def event(self, severity: Severity, report: EventReport, t_unix_s: float) -> bytes:
        return self._tm(SERVICE_EVENT, int(severity), report.pack(), t_unix_s)

    def housekeeping(self, sample: HkSample, t_unix_s: float) -> bytes:
        return self._tm(SERVICE_HOUSEKEEPING, SUBTYPE_HK_REPORT, pack_hk(sample), t_unix_s)
