"""The spacecraft end of the radio link, as UDP datagrams: telecommands in, telemetry out.

:class:`SpacecraftLink` stands in for the on-board radio and its driver: each datagram received on the
telecommand port is one telecommand, handed to :meth:`deorbit.fsw.router.Router.handle`; every packet
the router returns, and the periodic housekeeping reports, go to the ground station's telemetry port,
one packet per datagram. Everything runs in one thread (the router and its telemetry counters are
never used from two threads). Standard library only, no simulator imports: the housekeeping values
come from a callable the caller provides (the simulator, or a test's stub).
"""

from __future__ import annotations

import contextlib
import select
import socket
import threading
import time
from collections import deque
from collections.abc import Callable, Iterable
from typing import Self

from deorbit.fsw.housekeeping import HkSample
from deorbit.fsw.router import Router

LOOPBACK = "127.0.0.1"
MAX_DATAGRAM_BYTES = 65_535
DEFAULT_HK_PERIOD_S = 1.0
SENT_LOG_PACKETS = 4096
"""How many of the last telemetry packets :attr:`SpacecraftLink.sent` keeps."""
_STOP_POLL_S = 0.2


class SpacecraftLink:
    """UDP radio stand-in around a :class:`Router`; ``start()`` / ``stop()`` or ``with``.

    ``housekeeping()`` returns the samples to send every ``hk_period_s`` (sample time = the router's
    clock); with ``include_errors`` the router's own sets (errors, link) are added to each round.
    """

    def __init__(self, router: Router, ground_tm_port: int, *, tc_port: int = 0, host: str = LOOPBACK,
                 housekeeping: Callable[[], Iterable[HkSample]] | None = None,
                 hk_period_s: float = DEFAULT_HK_PERIOD_S, include_errors: bool = True) -> None:
        if not hk_period_s > 0:
            raise ValueError(f"hk_period_s must be > 0, got {hk_period_s}")
        self.router = router
        self.ground = (host, ground_tm_port)
        self.housekeeping = housekeeping
        self.hk_period_s = hk_period_s
        self.include_errors = include_errors
        self._rx = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self._rx.bind((host, tc_port))
        self.tc_port = self._rx.getsockname()[1]
        self._tx = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.received = 0
        """Telecommand datagrams received."""
        self.sent: deque[bytes] = deque(maxlen=SENT_LOG_PACKETS)
        """The latest telemetry packets sent (oldest first)."""
        self.sent_count = 0
        self.hk_failures = 0
        """Housekeeping rounds skipped because ``housekeeping()`` raised."""
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._loop, name="spacecraft-link", daemon=True)

    def start(self) -> SpacecraftLink:
        self._thread.start()
        return self

    def stop(self) -> None:
        self._stop.set()
        if self._thread.is_alive():
            self._thread.join(timeout=5.0)
        self._rx.close()
        self._tx.close()

    def __enter__(self) -> Self:
        return self.start()

    def __exit__(self, *exc) -> None:
        self.stop()

    def send(self, packets: Iterable[bytes]) -> None:
        """Send telemetry packets now (call only from the link's thread or before ``start``)."""
        for packet in packets:
            with contextlib.suppress(OSError):  # a radio has no back-channel: a lost packet is lost
                self._tx.sendto(packet, self.ground)
            self.sent.append(packet)
            self.sent_count += 1

    def housekeeping_round(self) -> list[bytes]:
        samples: list[HkSample] = list(self.housekeeping()) if self.housekeeping is not None else []
        if self.include_errors:
            samples += [self.router.errors_sample(), self.router.link_sample()]
        now = self.router.clock()
        return [self.router.tm.housekeeping(s, now) for s in samples]

    def _loop(self) -> None:
        next_hk = time.monotonic()
        while not self._stop.is_set():
            now = time.monotonic()
            if now >= next_hk:
                try:
                    self.send(self.housekeeping_round())
                except Exception:  # noqa: BLE001 - a failing sensor read must not silence the link
                    self.hk_failures += 1
                next_hk = now + self.hk_period_s
            wait = max(0.0, min(next_hk - time.monotonic(), _STOP_POLL_S))
            try:
                readable, _, _ = select.select([self._rx], [], [], wait)
            except (OSError, ValueError):
                return
            if readable:
                try:
                    raw, _ = self._rx.recvfrom(MAX_DATAGRAM_BYTES)
                except OSError:
                    continue
                self.received += 1
                self.send(self.router.handle(raw))
