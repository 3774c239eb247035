"""Ground-side telemetry decoder: raw TM packets from the D3 flight software to typed messages.

Every packet the router (:mod:`deorbit.fsw.router`) sends decodes to one of
:class:`VerificationReport` (TM[1,x]), :class:`EventMessage` (TM[5,x]) or
:class:`HousekeepingMessage` (TM[3,25]); :func:`to_dict` flattens any of them for logs and tables.
"""

from __future__ import annotations

import dataclasses
import enum
from dataclasses import dataclass

from spacepackets.ecss.pus_1_verification import MessageSubtype, Service1Tm
from spacepackets.ecss.tm import PusTm

from deorbit.errors import DataError
from deorbit.fsw.housekeeping import HkSample, unpack_hk
from deorbit.fsw.ids import (
    APID_CDH,
    SERVICE_EVENT,
    SERVICE_HOUSEKEEPING,
    SERVICE_VERIFICATION,
    SUBTYPE_HK_REPORT,
    ErrorCode,
    Severity,
    describe,
)
from deorbit.fsw.packets import TIMESTAMP_LEN, VERIFICATION_PARAMS, EventReport, cds_to_unix_s

_STAGES = {
    MessageSubtype.TM_ACCEPTANCE_SUCCESS: ("acceptance", True),
    MessageSubtype.TM_ACCEPTANCE_FAILURE: ("acceptance", False),
    MessageSubtype.TM_START_SUCCESS: ("start", True),
    MessageSubtype.TM_START_FAILURE: ("start", False),
    MessageSubtype.TM_COMPLETION_SUCCESS: ("completion", True),
    MessageSubtype.TM_COMPLETION_FAILURE: ("completion", False),
}


class TelemetryError(DataError):
    """A telemetry packet does not decode (corrupted, wrong APID, unknown service or layout)."""


@dataclass(frozen=True)
class VerificationReport:
    stage: str
    """'acceptance', 'start' or 'completion'."""
    success: bool
    request_id: int
    """Request id of the telecommand concerned (its first four header bytes)."""
    code: ErrorCode | int | None
    time_unix_s: float

    @property
    def description(self) -> str:
        return "ok" if self.code is None else describe(int(self.code))


@dataclass(frozen=True)
class EventMessage:
    severity: Severity
    report: EventReport
    time_unix_s: float


@dataclass(frozen=True)
class HousekeepingMessage:
    sample: HkSample
    time_unix_s: float
    """Sample time (the packet's CDS time field)."""


TelemetryMessage = VerificationReport | EventMessage | HousekeepingMessage


def _known(code: int) -> ErrorCode | int:
    try:
        return ErrorCode(code)
    except ValueError:
        return code


def decode_telemetry(raw: bytes, apid: int = APID_CDH) -> TelemetryMessage:
    """Decode one TM packet; raises :class:`TelemetryError` on anything it cannot trust."""
    try:
        tm = PusTm.unpack(bytes(raw), timestamp_len=TIMESTAMP_LEN)
        if len(raw) != tm.packet_len:
            raise ValueError(f"packet is {len(raw)} bytes but its length field says {tm.packet_len}")
        if tm.apid != apid:
            raise ValueError(f"APID 0x{tm.apid:03X} is not 0x{apid:03X}")
        t = cds_to_unix_s(tm.timestamp)
        if tm.service == SERVICE_VERIFICATION:
            report = Service1Tm.from_tm(tm, VERIFICATION_PARAMS)
            stage, success = _STAGES[MessageSubtype(tm.message_subtype)]
            code = None if report.error_code is None else _known(report.error_code.val)
            return VerificationReport(stage, success, report.tc_req_id.as_u32(), code, t)
        if tm.service == SERVICE_EVENT:
            return EventMessage(Severity(tm.message_subtype), EventReport.unpack(tm.source_data), t)
        if tm.service == SERVICE_HOUSEKEEPING and tm.message_subtype == SUBTYPE_HK_REPORT:
            return HousekeepingMessage(unpack_hk(tm.source_data), t)
        raise ValueError(f"TM[{tm.service},{tm.message_subtype}] is not a D3 telemetry packet")
    except TelemetryError:
        raise
    except Exception as err:
        raise TelemetryError(f"telemetry packet rejected: {err}") from err


def _plain(value: object) -> object:
    if isinstance(value, enum.Enum):
        return value.name.lower()
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return {f.name: _plain(getattr(value, f.name)) for f in dataclasses.fields(value)}
    if isinstance(value, tuple):
        return [_plain(v) for v in value]
    return value


def to_dict(message: TelemetryMessage) -> dict:
    """Flat-ish dict of a decoded message, with its kind and, for housekeeping, the set name."""
    out = {"kind": type(message).__name__}
    out.update(_plain(message))  # type: ignore[arg-type]
    if isinstance(message, HousekeepingMessage):
        out["set"] = message.sample.SET_ID.name.lower()
    return out
