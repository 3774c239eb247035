"""Command & data handling router: one raw telecommand in, a list of telemetry packets out.

Checks, in order (the first failure refuses the packet with that :class:`ErrorCode`):

1. framing (:func:`deorbit.fsw.packets.parse_frame`): size, primary header, telecommand type, APID,
   length field against the bytes received, PUS-C version, CRC-16;
2. authentication: known SPI, MAC (constant-time compare), a known source id (the PUS source id of
   :data:`~deorbit.fsw.ids.SOURCES`), the anti-replay window of that source; only then is the sequence
   number committed (and handed to ``on_sequence_committed``, which keeps it in the retained state so that
   it survives a reset), so a forged or corrupted packet never moves the window. Each source has its own
   window: the operator's commands and a mission's scheduled ones cannot refuse each other's numbers;
3. content: service, subtype, function id defined (``UNKNOWN_FUNCTION`` otherwise) and a handler registered
   (``NOT_IMPLEMENTED`` otherwise: a command the link defines but this software does not run), arguments
   decode to exactly the command's layout and are in range;
4. mode gate: ``mode_gate(command_type)`` (given by whoever owns the operating mode and the phase, e.g.
   :meth:`deorbit.fsw.conops.ConopsMachine.command_refusal`) returns None to allow the command or the
   code to refuse it with (``NOT_ALLOWED_IN_MODE``). The commands of
   :data:`~deorbit.fsw.commands.RECOVERY_COMMANDS` (reset, mode change, telemetry request) are never
   put to the gate. The router knows nothing of modes or phases; without a gate everything is allowed.

A command refused at step 3 or 4 has already committed its sequence number: it was authentic, so the
window moves past it and the same packet can never be replayed later (for instance after a mode change
that would allow it). The ground sends a new command, with a new number, when it wants it again.

A refused packet yields an acceptance-failure report TM[1,2] and a COMMAND_REFUSED event TM[5,x], and
is counted by reason. An accepted one is reported to ``on_accepted`` (uplink contact, whatever the
command), yields TM[1,1], then TM[1,3] (start of execution) as its handler starts, then TM[1,7] or
TM[1,8] (+ a COMMAND_FAILED event) and whatever telemetry the handler returned. Reports are always sent, whatever
the PUS acknowledgement flags ask: the mission acknowledges every command. :meth:`Router.handle` never
raises.
"""

from __future__ import annotations

import contextlib
import struct
import time
from collections import Counter
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

from spacepackets.ecss.pus_1_verification import MessageSubtype
from spacepackets.ecss.req_id import RequestId

from deorbit.fsw._codec import ArgumentError
from deorbit.fsw.auth import DEFAULT_WINDOW, ReplayWindow, check_key, mac_matches
from deorbit.fsw.commands import FUNCTIONS, RECOVERY_COMMANDS, Command, RequestTelemetry
from deorbit.fsw.housekeeping import ROUTER_SETS, ErrorsHk, HkSample, LinkHk
from deorbit.fsw.ids import (
    APID_CDH,
    GROUND_SOURCE_ID,
    SCHEDULE_SOURCE_ID,
    SERVICE_FUNCTION,
    SERVICE_HOUSEKEEPING,
    SOURCES,
    SUBTYPE_HK_ONE_SHOT,
    SUBTYPE_PERFORM_FUNCTION,
    ErrorCode,
    EventId,
    HkSet,
    Severity,
)
from deorbit.fsw.packets import (
    FUNCTION_ID_FORMAT,
    EventReport,
    FrameRefused,
    TcFrame,
    TmFactory,
    parse_frame,
    request_id_of,
)

COUNTER_MAX = 2**32 - 1
"""Refusal counters saturate at the u32 telemetry field's maximum."""
_SEVERE_REFUSALS = {ErrorCode.BAD_MAC, ErrorCode.UNKNOWN_KEY, ErrorCode.SEQUENCE_NOT_NEWER,
                    ErrorCode.SEQUENCE_TOO_FAR_AHEAD}
"""Refusals that may be an attack: reported at medium severity, the rest at low."""


class CommandFailed(Exception):
    """Raised by a handler that accepted a command but could not execute it."""

    def __init__(self, code: ErrorCode, aux: int = 0) -> None:
        super().__init__(code.name)
        self.code = code
        self.aux = aux


@dataclass
class Outcome:
    """What a handler may return besides success: telemetry samples and events to send down."""

    housekeeping: list[tuple[float, HkSample]] = field(default_factory=list)
    """(sample time, Unix UTC s; sample) pairs, each sent as one time-tagged TM[3,25]."""
    events: list[tuple[Severity, EventReport]] = field(default_factory=list)


Handler = Callable[[Command], Outcome | None]
ModeGate = Callable[[type[Command]], ErrorCode | None]
"""Says whether a command type may run now: None (allowed) or the refusal code."""
SequenceSink = Callable[[int, int], None]
"""Told every committed anti-replay (source id, sequence number) (to keep it across resets); may raise to
veto."""
AcceptanceSink = Callable[[type[Command]], None]
"""Told the type of every command accepted (TM[1,1] sent), before it runs: proof of uplink contact."""


class Router:
    """Verifies, authenticates and dispatches telecommands; see the module docstring."""

    def __init__(self, keys: Mapping[int, bytes], *, window: int = DEFAULT_WINDOW,
                 last_accepted: int | Mapping[int, int] = 0, apid: int = APID_CDH,
                 clock: Callable[[], float] = time.time, mode_gate: ModeGate | None = None,
                 on_sequence_committed: SequenceSink | None = None,
                 on_accepted: AcceptanceSink | None = None) -> None:
        """``window`` and ``last_accepted`` restore the anti-replay state (from the retained record after a
        reset): one number for every source, or {source id: number}; ``on_sequence_committed(source,
        sequence)`` is called right after each commit, before the command runs, so that the new number is
        saved first. If it raises, the command is refused (HANDLER_FAULT)
        and not executed: a command whose number might be forgotten by a reset must not take effect.
        ``on_accepted(command_type)`` is told every command that passed all the checks (authentic, new, well
        formed, allowed), whatever its handler then does; a refused packet is never reported to it. If it
        raises, the command still runs (the report is bookkeeping, not a check)."""
        self._keys = {int(spi): check_key(k) for spi, k in keys.items()}
        last = last_accepted if isinstance(last_accepted, Mapping) else dict.fromkeys(SOURCES, last_accepted)
        self.windows = {source: ReplayWindow(window, int(last.get(source, 0))) for source in SOURCES}
        """Anti-replay window of each telecommand source (PUS source id)."""
        self.mode_gate = mode_gate
        self.on_sequence_committed = on_sequence_committed
        self.on_accepted = on_accepted
        self.apid = apid
        self.clock = clock
        self.tm = TmFactory(apid)
        self._handlers: dict[type[Command], Handler] = {}
        self.refused_counts: Counter[ErrorCode] = Counter()
        """Commands refused at acceptance or failed at completion, by reason."""
        self.accepted_count = 0
        self.active_faults: set[int] = set()
        self.run_id = 0
        """Id of the simulated run, reported in the link set (0: none)."""

    @property
    def replay(self) -> ReplayWindow:
        """The operator's (ground source's) anti-replay window."""
        return self.windows[GROUND_SOURCE_ID]

    def register(self, command_type: type[Command], handler: Handler) -> None:
        self._handlers[command_type] = handler

    def handle(self, raw: bytes) -> list[bytes]:
        """Process one received packet; always returns telemetry packets, never raises."""
        try:
            if not isinstance(raw, bytes | bytearray | memoryview):
                raise TypeError(f"a packet is bytes, not {type(raw).__name__}")
            return self._handle(bytes(raw))
        except Exception:  # noqa: BLE001 - the router must survive anything, and say so
            try:
                return self._refuse(ErrorCode.HANDLER_FAULT, RequestId.empty())
            except Exception:  # noqa: BLE001
                return []

    def report_fault(self, code: ErrorCode, aux: int = 0, severity: Severity = Severity.MEDIUM) -> list[bytes]:
        """An on-board fault (e.g. a deployer stall): remember it as active and emit an event."""
        self.active_faults.add(int(code))
        return [self.tm.event(severity, EventReport(EventId.FAULT_DETECTED, int(code), 0, aux), self.clock())]

    def errors_sample(self) -> ErrorsHk:
        counts = tuple(sorted((int(c), min(n, COUNTER_MAX)) for c, n in self.refused_counts.items()))
        return ErrorsHk(tuple(sorted(self.active_faults)), counts)

    def link_sample(self) -> LinkHk:
        refused = sum(self.refused_counts.values())
        return LinkHk(self.windows[GROUND_SOURCE_ID].last_accepted, self.windows[SCHEDULE_SOURCE_ID].last_accepted,
                      min(self.accepted_count, COUNTER_MAX), min(refused, COUNTER_MAX), self.run_id)

    def router_sample(self, set_id: HkSet) -> Any:
        """The sample of a set the router fills itself (:data:`~deorbit.fsw.housekeeping.ROUTER_SETS`)."""
        return self.errors_sample() if set_id == HkSet.ERRORS else self.link_sample()

    # -- internals -------------------------------------------------------------------------------

    def _handle(self, raw: bytes) -> list[bytes]:
        request_id = request_id_of(raw)
        try:
            frame = parse_frame(raw, self.apid)
        except FrameRefused as refusal:
            return self._refuse(refusal.code, request_id)
        key = self._keys.get(frame.key_id)
        if key is None:
            return self._refuse(ErrorCode.UNKNOWN_KEY, request_id)
        if not mac_matches(key, frame.covered, frame.mac):
            return self._refuse(ErrorCode.BAD_MAC, request_id)
        window = self.windows.get(frame.tc.source_id)
        if window is None:
            return self._refuse(ErrorCode.UNKNOWN_SOURCE, request_id)
        verdict = window.classify(frame.sequence)
        if verdict != "ok":
            code = ErrorCode.SEQUENCE_NOT_NEWER if verdict == "not_newer" else ErrorCode.SEQUENCE_TOO_FAR_AHEAD
            return self._refuse(code, request_id)
        window.commit(frame.sequence)
        try:
            if self.on_sequence_committed is not None:
                self.on_sequence_committed(frame.tc.source_id, frame.sequence)
        except Exception:  # noqa: BLE001 - not saved: refuse rather than run a command a reset could replay
            return self._refuse(ErrorCode.HANDLER_FAULT, request_id)
        try:
            command_type, args = self._command_type(frame)
            command = command_type.decode(args)
        except FrameRefused as refusal:
            return self._refuse(refusal.code, request_id)
        except ArgumentError as bad:
            return self._refuse(bad.code, request_id)
        refusal_code = self._gate(command_type)
        if refusal_code is not None:
            return self._refuse(refusal_code, request_id)
        return self._execute(command, request_id)

    def _gate(self, command_type: type[Command]) -> ErrorCode | None:
        """The mode gate's verdict (None: allowed); a gate that fails refuses with HANDLER_FAULT."""
        if self.mode_gate is None or command_type in RECOVERY_COMMANDS:
            return None
        try:
            code = self.mode_gate(command_type)
            return None if code is None or code == ErrorCode.NONE else ErrorCode(code)
        except Exception:  # noqa: BLE001 - a broken gate refuses, it does not let everything through
            return ErrorCode.HANDLER_FAULT

    def _command_type(self, frame: TcFrame) -> tuple[type[Command], bytes]:
        service, subtype, body = frame.tc.service, frame.tc.message_subtype, frame.body
        if service == SERVICE_FUNCTION:
            if subtype != SUBTYPE_PERFORM_FUNCTION:
                raise FrameRefused(ErrorCode.UNKNOWN_SUBTYPE)
            if len(body) < struct.calcsize(FUNCTION_ID_FORMAT):
                raise FrameRefused(ErrorCode.MALFORMED_ARGUMENTS)
            (function_id,) = struct.unpack_from(FUNCTION_ID_FORMAT, body)
            command_type = FUNCTIONS.get(function_id)
            if command_type is None:
                raise FrameRefused(ErrorCode.UNKNOWN_FUNCTION)
            if command_type not in self._handlers:
                raise FrameRefused(ErrorCode.NOT_IMPLEMENTED)
            return command_type, body[struct.calcsize(FUNCTION_ID_FORMAT):]
        if service == SERVICE_HOUSEKEEPING:
            if subtype != SUBTYPE_HK_ONE_SHOT:
                raise FrameRefused(ErrorCode.UNKNOWN_SUBTYPE)
            return RequestTelemetry, body
        raise FrameRefused(ErrorCode.UNKNOWN_SERVICE)

    def _execute(self, command: Command, request_id: RequestId) -> list[bytes]:
        now = self.clock()
        self.accepted_count += 1
        if self.on_accepted is not None:
            with contextlib.suppress(Exception):  # bookkeeping: it must not fail a command already accepted
                self.on_accepted(type(command))
        out = [self.tm.verification(MessageSubtype.TM_ACCEPTANCE_SUCCESS, request_id, now),
               self.tm.verification(MessageSubtype.TM_START_SUCCESS, request_id, now)]
        extra: list[tuple[float, HkSample]] = []
        if isinstance(command, RequestTelemetry):
            extra = [(now, self.router_sample(q.set_id)) for q in command.requests if q.set_id in ROUTER_SETS]
            rest = tuple(q for q in command.requests if q.set_id not in ROUTER_SETS)
            if not rest:
                return self._complete(out, Outcome(housekeeping=extra), request_id)
            command = RequestTelemetry(rest)
        handler = self._handlers.get(type(command))
        if handler is None:
            return self._fail(out, ErrorCode.NOT_IMPLEMENTED, request_id, 0)
        try:
            outcome = handler(command) or Outcome()
        except CommandFailed as failure:
            return self._fail(out, failure.code, request_id, failure.aux)
        except Exception:  # noqa: BLE001 - a broken handler must not take the router down
            return self._fail(out, ErrorCode.HANDLER_FAULT, request_id, 0)
        outcome.housekeeping = extra + list(outcome.housekeeping)
        return self._complete(out, outcome, request_id)

    def _complete(self, out: list[bytes], outcome: Outcome, request_id: RequestId) -> list[bytes]:
        now = self.clock()
        out.append(self.tm.verification(MessageSubtype.TM_COMPLETION_SUCCESS, request_id, now))
        out += [self.tm.housekeeping(sample, t) for t, sample in outcome.housekeeping]
        out += [self.tm.event(severity, report, now) for severity, report in outcome.events]
        return out

    def _fail(self, out: list[bytes], code: ErrorCode, request_id: RequestId, aux: int) -> list[bytes]:
        now = self.clock()
        self.refused_counts[code] += 1
        out.append(self.tm.verification(MessageSubtype.TM_COMPLETION_FAILURE, request_id, now, code))
        report = EventReport(EventId.COMMAND_FAILED, int(code), request_id.as_u32(), aux)
        out.append(self.tm.event(Severity.LOW, report, now))
        return out

    def _refuse(self, code: ErrorCode, request_id: RequestId) -> list[bytes]:
        now = self.clock()
        self.refused_counts[code] += 1
        severity = Severity.MEDIUM if code in _SEVERE_REFUSALS else Severity.LOW
        report = EventReport(EventId.COMMAND_REFUSED, int(code), request_id.as_u32(), 0)
        return [self.tm.verification(MessageSubtype.TM_ACCEPTANCE_FAILURE, request_id, now, code),
                self.tm.event(severity, report, now)]
