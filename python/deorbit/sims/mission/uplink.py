"""The mission's ground segment as the simulator sees it: the encoder of the scenario's scheduled telecommands
and the decoded verification reports (:class:`GroundSide`), the log text of a received telecommand
(:func:`describe_telecommand`), and the Ctrl-C handling of the mission loop (:func:`deferred_interrupt`)."""

from __future__ import annotations

import contextlib
from collections.abc import Callable, Iterator
from typing import Any

from deorbit.fsw.commands import RequestTelemetry
from deorbit.fsw.ids import SCHEDULE_SOURCE_ID

SPI = 1
"""The security parameter index of the mission key."""


class GroundSide:
    """What the ground segment sends and sees: the encoder and the decoded verification reports."""

    def __init__(self, key: bytes) -> None:
        from deorbit.ground.commands import GroundLink

        self.link = GroundLink(key, key_id=SPI, source_id=SCHEDULE_SOURCE_ID)
        self.sent = 0
        self.executed = 0
        self.failed = 0
        self.refused: dict[str, int] = {}
        self.lost = 0
        self.from_yamcs = 0
        """--ground: telecommands received from Yamcs."""
        self.ground_outcomes: dict[str, int] = {}
        """--ground: the outcomes of the telecommands received from Yamcs ("executed", "refused: CODE", ...)."""
        self.last_packet: bytes | None = None
        self.housekeeping = 0

    def read(self, packets: list[bytes], count: bool = True) -> tuple[str, str]:
        """Decodes the router's reply to one telecommand: (outcome, detail); ``count``: add it to the
        scenario's command counters (not for the operator's commands, counted apart)."""
        from deorbit.ground.telemetry import HousekeepingMessage, VerificationReport, decode_telemetry

        outcome, detail = "no reply", ""
        for raw in packets:
            try:
                msg = decode_telemetry(raw)
            except Exception as exc:  # noqa: BLE001 - a bad TM is reported, not fatal
                detail = f"undecodable telemetry: {exc}"
                continue
            if isinstance(msg, HousekeepingMessage):
                self.housekeeping += count
            elif isinstance(msg, VerificationReport):
                code = None if msg.code is None else getattr(msg.code, "name", str(msg.code))
                if msg.stage == "acceptance" and not msg.success:
                    outcome, detail = "refused", str(code)
                    if count:
                        self.refused[str(code)] = self.refused.get(str(code), 0) + 1
                elif msg.stage == "completion":
                    outcome, detail = ("executed", "") if msg.success else ("failed", str(code))
                    if count and msg.success:
                        self.executed += 1
                    elif count:
                        self.failed += 1
        return outcome, detail

    def from_ground(self, raw: bytes, replies: list[bytes]) -> tuple[str, str]:
        """--ground: one telecommand from Yamcs and the router's reply: (what it was, outcome), counted."""
        outcome, detail = self.read(replies, count=False)
        text = outcome + (f": {detail}" if detail else "")
        self.from_yamcs += 1
        self.ground_outcomes[text] = self.ground_outcomes.get(text, 0) + 1
        return describe_telecommand(raw), text


def describe_telecommand(raw: bytes) -> str:
    """Name, source and sequence number of a received telecommand, as far as its bytes tell (nothing is
    trusted: this is for the log)."""
    import struct

    from deorbit.fsw.commands import FUNCTIONS
    from deorbit.fsw.ids import SERVICE_FUNCTION, SOURCES
    from deorbit.fsw.packets import FUNCTION_ID_FORMAT, FrameRefused, parse_frame

    try:
        frame = parse_frame(bytes(raw))
    except (FrameRefused, ValueError, struct.error):
        return f"unreadable packet ({len(raw)} bytes)"
    name = f"TC[{frame.tc.service},{frame.tc.message_subtype}]"
    if frame.tc.service == SERVICE_FUNCTION and len(frame.body) >= struct.calcsize(FUNCTION_ID_FORMAT):
        (fid,) = struct.unpack_from(FUNCTION_ID_FORMAT, frame.body)
        name = FUNCTIONS[fid].__name__ if fid in FUNCTIONS else f"function {fid}"
    elif frame.tc.service == RequestTelemetry.SERVICE:
        name = RequestTelemetry.__name__
    source = SOURCES.get(frame.tc.source_id, f"source {frame.tc.source_id}")
    return f"{name} ({source} sequence {frame.sequence})"


@contextlib.contextmanager
def deferred_interrupt() -> Iterator[Callable[[], bool]]:
    """Ctrl-C (SIGINT) during the loop ends it at the end of the step under way (so that what was
    simulated is consistent and can be written); a second Ctrl-C interrupts at once. Outside the main
    thread (where no handler can be installed) Ctrl-C is left as it is."""
    import signal
    import threading

    hits: list[int] = []
    if threading.current_thread() is not threading.main_thread():
        yield lambda: False
        return

    def _on_sigint(signum: int, frame: Any) -> None:
        hits.append(signum)
        if len(hits) > 1:
            raise KeyboardInterrupt

    previous = signal.signal(signal.SIGINT, _on_sigint)
    try:
        yield lambda: bool(hits)
    finally:
        signal.signal(signal.SIGINT, previous)
