"""Identifiers of the D3 command and telemetry link, all in one place.

Layout (why these services): the D3 mission paper (Omar & Bevilacqua 2019, §5) lists nine ground
commands, all mission-specific, plus "request telemetry". ECSS PUS-C has no standard service for
"upload F10.7/Ap" or "follow this drag profile", and its function-management service (8) exists for
exactly that: ``TC[8,1] perform a function`` carries a function id and its arguments. So every paper
command except one is a function of service 8 with its own :class:`FunctionId`. "Request telemetry" is
the standard housekeeping one-shot request ``TC[3,27]`` (generate a report of the given structures),
answered by ``TM[3,25]`` housekeeping reports. Verification of every telecommand uses service 1
(acceptance ``TM[1,1]/[1,2]``, completion ``TM[1,7]/[1,8]``) and refusals and faults are service-5
event reports (severity as the subtype).

One application process (APID) carries both directions, the usual CCSDS pattern for a small spacecraft
with a single command-and-data-handling computer.
"""

from __future__ import annotations

import enum

APID_CDH = 0x0D3
"""APID of the command & data handling application (telecommands to it, telemetry from it)."""

GROUND_SOURCE_ID = 0x0001
"""PUS source id of the operator's telecommands (``deorbit ground send``, Yamcs)."""
SCHEDULE_SOURCE_ID = 0x0002
"""PUS source id of the time-tagged telecommands a mission scenario sends (its ``[[commands]]``)."""
SOURCES: dict[int, str] = {GROUND_SOURCE_ID: "ground", SCHEDULE_SOURCE_ID: "schedule"}
"""The telecommand sources the flight software accepts, by PUS source id. Each has its own anti-replay
counter (and its own 14-bit CCSDS count, so its own request ids): the two cannot refuse each other's
commands."""

SERVICE_VERIFICATION = 1
SERVICE_HOUSEKEEPING = 3
SERVICE_EVENT = 5
SERVICE_FUNCTION = 8

SUBTYPE_PERFORM_FUNCTION = 1
"""TC[8,1]: perform a function."""
SUBTYPE_HK_ONE_SHOT = 27
"""TC[3,27]: generate a one-shot report of the listed housekeeping structures."""
SUBTYPE_HK_REPORT = 25
"""TM[3,25]: housekeeping parameter report."""


class FunctionId(enum.IntEnum):
    """Function ids of TC[8,1], one per paper command (the two gain updates are split)."""

    RESET_MICROCONTROLLER = 1
    UPDATE_SOFTWARE = 2
    UPLOAD_SPACE_WEATHER = 3
    SET_DEORBIT_TARGET = 4
    FOLLOW_GUIDANCE = 5
    CHANGE_MODE = 6
    MANUAL_BOOM_PROFILE = 7
    UPDATE_BDOT_GAIN = 8
    UPDATE_LQR_WEIGHTS = 9


class Mode(enum.IntEnum):
    """Operating modes selectable from the ground."""

    NORMAL = 0
    DEBUG = 1
    BARE_BONES = 2


class ResetKind(enum.IntEnum):
    SOFTWARE = 0
    """Restart the flight software processes."""
    WATCHDOG = 1
    """Stop the heartbeat so that the hardware watchdog power-cycles the computer."""


class HkSet(enum.IntEnum):
    """Housekeeping structure ids (TC[3,27] arguments, first field of every TM[3,25])."""

    POWER = 1
    DEPLOYER = 2
    ADCS = 3
    NAVIGATION = 4
    ERRORS = 5
    GUIDANCE = 6
    LINK = 7


class EventId(enum.IntEnum):
    """Event report ids (first field of every TM[5,x])."""

    COMMAND_REFUSED = 1
    COMMAND_FAILED = 2
    FAULT_DETECTED = 3
    MODE_CHANGED = 4


class Severity(enum.IntEnum):
    """TM[5,x] subtype = severity."""

    INFO = 1
    LOW = 2
    MEDIUM = 3
    HIGH = 4


class ErrorCode(enum.IntEnum):
    """Failure codes of verification reports, events and the error-code telemetry.

    0x01xx: the packet was refused before its content was trusted (link, framing, authentication);
    0x02xx: authenticated but not acceptable or not executable; 0x03xx: on-board faults (the paper's
    failure-mode table). ``describe(code)`` gives the text.
    """

    NONE = 0x0000
    TOO_SHORT = 0x0101
    BAD_PRIMARY_HEADER = 0x0102
    NOT_A_TELECOMMAND = 0x0103
    WRONG_APID = 0x0104
    TRUNCATED = 0x0105
    LENGTH_MISMATCH = 0x0106
    BAD_CRC = 0x0107
    BAD_PUS_VERSION = 0x0108
    UNKNOWN_KEY = 0x0109
    BAD_MAC = 0x010A
    SEQUENCE_NOT_NEWER = 0x010B
    SEQUENCE_TOO_FAR_AHEAD = 0x010C
    UNKNOWN_SOURCE = 0x010D
    UNKNOWN_SERVICE = 0x0201
    UNKNOWN_SUBTYPE = 0x0202
    UNKNOWN_FUNCTION = 0x0203
    MALFORMED_ARGUMENTS = 0x0204
    ARGUMENT_OUT_OF_RANGE = 0x0205
    NOT_ALLOWED_IN_MODE = 0x0206
    TARGET_UNREACHABLE = 0x0207
    IMAGE_CHECKSUM_MISMATCH = 0x0208
    IMAGE_CHUNK_OUT_OF_ORDER = 0x0209
    HANDLER_FAULT = 0x020A
    NOT_IMPLEMENTED = 0x020B
    DEPLOYER_STALL = 0x0301
    ENCODER_NO_COUNTS = 0x0302
    ENCODER_DEAD = 0x0303
    ENCODER_DIRECTION_MISMATCH = 0x0304
    WATCHDOG_RESET = 0x0305
    BATTERY_LOW = 0x0306
    GPS_NO_FIX = 0x0307
    BOOT_FROM_BACKUP = 0x0308


_DESCRIPTIONS: dict[ErrorCode, str] = {
    ErrorCode.NONE: "no error",
    ErrorCode.TOO_SHORT: "packet shorter than the smallest authenticated telecommand",
    ErrorCode.BAD_PRIMARY_HEADER: "CCSDS primary header invalid (version not 0, no secondary header, or segmented)",
    ErrorCode.NOT_A_TELECOMMAND: "packet type bit says telemetry",
    ErrorCode.WRONG_APID: "APID is not the command & data handling application",
    ErrorCode.TRUNCATED: "fewer bytes than the packet length field announces",
    ErrorCode.LENGTH_MISMATCH: "more bytes than the packet length field announces",
    ErrorCode.BAD_CRC: "packet error control (CRC-16) does not match",
    ErrorCode.BAD_PUS_VERSION: "PUS secondary header is not PUS-C",
    ErrorCode.UNKNOWN_KEY: "security parameter index names no key on board",
    ErrorCode.BAD_MAC: "message authentication code does not verify",
    ErrorCode.SEQUENCE_NOT_NEWER: "anti-replay: sequence number not newer than the last accepted (replay)",
    ErrorCode.SEQUENCE_TOO_FAR_AHEAD: "anti-replay: sequence number beyond the acceptance window",
    ErrorCode.UNKNOWN_SOURCE: "PUS source id is not one of the link's telecommand sources",
    ErrorCode.UNKNOWN_SERVICE: "PUS service not implemented",
    ErrorCode.UNKNOWN_SUBTYPE: "PUS message subtype not implemented for this service",
    ErrorCode.UNKNOWN_FUNCTION: "function id not defined",
    ErrorCode.MALFORMED_ARGUMENTS: "application data does not decode to the command's arguments",
    ErrorCode.ARGUMENT_OUT_OF_RANGE: "an argument is outside its allowed range",
    ErrorCode.NOT_ALLOWED_IN_MODE: "command not allowed in the current operating mode or phase",
    ErrorCode.TARGET_UNREACHABLE: "re-entry target cannot be reached (latitude above the inclination)",
    ErrorCode.IMAGE_CHECKSUM_MISMATCH: "uploaded software image does not match its CRC-32",
    ErrorCode.IMAGE_CHUNK_OUT_OF_ORDER: "software chunk index or count inconsistent with the upload",
    ErrorCode.HANDLER_FAULT: "the command handler failed unexpectedly",
    ErrorCode.NOT_IMPLEMENTED: "function defined by the link but not implemented by this flight software",
    ErrorCode.DEPLOYER_STALL: "deployer motor stall-current spike (jam or motor failure)",
    ErrorCode.ENCODER_NO_COUNTS: "motor running without encoder counts (boom lost encoder contact)",
    ErrorCode.ENCODER_DEAD: "encoder silent: boom length estimated from motor run time",
    ErrorCode.ENCODER_DIRECTION_MISMATCH: "commanded and reported boom direction differ (encoder channel)",
    ErrorCode.WATCHDOG_RESET: "computer was reset by the watchdog (lock-up, e.g. single-event upset)",
    ErrorCode.BATTERY_LOW: "battery below the load-shedding threshold",
    ErrorCode.GPS_NO_FIX: "GPS receiver has no valid fix",
    ErrorCode.BOOT_FROM_BACKUP: "booted from the backup operating-system image",
}


def describe(code: int) -> str:
    """Human-readable text of an error code (also for codes this build does not know)."""
    try:
        return _DESCRIPTIONS[ErrorCode(code)]
    except ValueError:
        return f"unknown error code 0x{code:04X}"
