"""The spacecraft's UDP link: telecommands in, router reports and periodic housekeeping out (no Yamcs)."""

from __future__ import annotations

import socket
import time

import pytest
from deorbit.fsw.commands import SetDeorbitTarget
from deorbit.fsw.housekeeping import ErrorsHk, PowerHk
from deorbit.fsw.ids import ErrorCode
from deorbit.fsw.router import Router
from deorbit.fsw.udp_link import SpacecraftLink
from deorbit.ground.commands import GroundLink
from deorbit.ground.telemetry import HousekeepingMessage, VerificationReport, decode_telemetry

KEY = b"0123456789abcdef0123456789abcdef"
TIMEOUT_S = 5.0


@pytest.fixture
def ground():
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.bind(("127.0.0.1", 0))
    s.settimeout(0.2)
    yield s
    s.close()


def _collect(sock, until, timeout_s=TIMEOUT_S):
    got, deadline = [], time.monotonic() + timeout_s
    while time.monotonic() < deadline and not until(got):
        try:
            got.append(decode_telemetry(sock.recvfrom(65535)[0]))
        except TimeoutError:
            pass
    return got


def _reports(messages):
    return [(m.stage, m.success, m.code) for m in messages if isinstance(m, VerificationReport)]


def test_a_command_is_executed_and_reported(ground):
    router = Router({1: KEY})
    targets = []
    router.register(SetDeorbitTarget, lambda c: targets.append((c.latitude_deg, c.longitude_deg)))
    with SpacecraftLink(router, ground.getsockname()[1], hk_period_s=60.0, include_errors=False) as link:
        ground.sendto(GroundLink(KEY).set_deorbit_target(10.0, 20.0), ("127.0.0.1", link.tc_port))
        got = _collect(ground, lambda g: len(_reports(g)) >= 3)
    assert targets == [(10.0, 20.0)]
    assert _reports(got) == [("acceptance", True, None), ("start", True, None), ("completion", True, None)]
    assert link.received == 1


def test_garbage_is_refused_and_counted_in_the_errors_set(ground):
    router = Router({1: KEY})
    with SpacecraftLink(router, ground.getsockname()[1], hk_period_s=0.2) as link:
        ground.sendto(b"\x00\x01\x02", ("127.0.0.1", link.tc_port))

        def refused_in_errors_set(g):
            return any(isinstance(m, HousekeepingMessage) and isinstance(m.sample, ErrorsHk)
                       and m.sample.count_for(ErrorCode.TOO_SHORT) == 1 for m in g)
        got = _collect(ground, refused_in_errors_set)
    assert ("acceptance", False, ErrorCode.TOO_SHORT) in _reports(got)
    assert refused_in_errors_set(got)


def test_housekeeping_is_periodic_and_time_tagged_by_the_onboard_clock(ground):
    offset_s = -1000.0
    router = Router({1: KEY}, clock=lambda: time.time() + offset_s)
    sample = PowerHk(7.0, (1.0, 2.0, 3.0, 4.0, 5.0), 50.0)
    with SpacecraftLink(router, ground.getsockname()[1], housekeeping=lambda: [sample], hk_period_s=0.1,
                        include_errors=False):
        got = _collect(ground, lambda g: len(g) >= 3)
    assert len(got) >= 3 and all(isinstance(m, HousekeepingMessage) and m.sample == sample for m in got)
    assert all(abs(m.time_unix_s - (time.time() + offset_s)) < 10.0 for m in got)
    assert got[1].time_unix_s > got[0].time_unix_s


def test_a_failing_housekeeping_source_does_not_stop_the_link(ground):
    router = Router({1: KEY})

    def broken():
        raise RuntimeError("sensor bus")
    with SpacecraftLink(router, ground.getsockname()[1], housekeeping=broken, hk_period_s=0.05) as link:
        ground.sendto(b"\xff", ("127.0.0.1", link.tc_port))
        got = _collect(ground, lambda g: len(_reports(g)) >= 1)
    assert link.hk_failures >= 1
    assert _reports(got)[0][:2] == ("acceptance", False)
