"""End to end through a real Yamcs: `deorbit ground up`, a spacecraft segment on UDP, commands from Yamcs.

The ground station is started exactly as an operator does (the CLI, on free loopback ports; its first
stdout line is the web address). The spacecraft is the flight router with handlers for "set target"
and "request telemetry" behind :class:`deorbit.fsw.udp_link.SpacecraftLink`, sending housekeeping
every 0.5 s, with an on-board clock one hour behind the ground's so that the archive shows whether
Yamcs kept the on-board time tags. Commands are released from the Yamcs side: one through the official
``yamcs-client`` library, one through Yamcs's HTTP API (:class:`YamcsOperator`). The ground station is
stopped by the process id of the CLI (SIGINT, as Ctrl-C), and the JVM's own process id must be gone.
"""

from __future__ import annotations

import math
import os
import re
import signal
import socket
import subprocess
import sys
import threading
import time

import pytest
from deorbit.errors import InputError
from deorbit.fsw.commands import RequestTelemetry, SetDeorbitTarget
from deorbit.fsw.housekeeping import GuidanceHk, PowerHk
from deorbit.fsw.ids import HkSet, Mode
from deorbit.fsw.router import Outcome, Router
from deorbit.fsw.udp_link import SpacecraftLink
from deorbit.ground.commands import GroundLink, request_id_of_tc
from deorbit.ground.telemetry import HousekeepingMessage, VerificationReport, decode_telemetry
from deorbit.ground.yamcs import GroundStationError, YamcsOperator, find_java, free_port
from deorbit.ground.yamcs_mdb import COMMAND_NAME

KEY = bytes(range(32))
CLOCK_OFFSET_S = -3600.0
"""The spacecraft's clock runs one hour behind the ground's."""
HK_PERIOD_S = 0.5
TARGET_LAT_DEG, TARGET_LON_DEG = 34.5, -118.25
START_TIMEOUT_S = 90.0
STEP_TIMEOUT_S = 15.0
FLOAT32_TOL = 1e-5

try:
    find_java()
    JAVA_MISSING = None
except InputError as err:
    JAVA_MISSING = str(err)

pytestmark = pytest.mark.skipif(JAVA_MISSING is not None, reason=f"Yamcs needs Java 17: {JAVA_MISSING}")


class Spacecraft:
    """A short mission segment: the target and the guidance summary the ground can change and read."""

    def __init__(self) -> None:
        self.router = Router({1: KEY}, clock=lambda: time.time() + CLOCK_OFFSET_S)
        self.target = (0.0, 0.0)
        self.executed: list[str] = []
        self.router.register(SetDeorbitTarget, self._set_target)
        self.router.register(RequestTelemetry, self._request)

    def _set_target(self, command: SetDeorbitTarget) -> None:
        self.target = (command.latitude_deg, command.longitude_deg)
        self.executed.append("set_target")

    def guidance(self) -> GuidanceHk:
        return GuidanceHk(int(Mode.NORMAL), 0, 0xFFFF, 0, 0.0, *self.target, 0.0, 0.0, 0)

    def _request(self, command: RequestTelemetry) -> Outcome:
        self.executed.append("request_telemetry")
        samples = {HkSet.GUIDANCE: self.guidance, HkSet.POWER: self.power}
        now = self.router.clock()
        return Outcome(housekeeping=[(now, samples[q.set_id]()) for q in command.requests])

    @staticmethod
    def power() -> PowerHk:
        return PowerHk(7.4, (4.1, 4.2, 0.3, 0.4, 2.5), 87.5)


def _wait(predicate, what: str, timeout_s: float = STEP_TIMEOUT_S):
    """Polls ``predicate`` until it is truthy; a failed archive read (Yamcs answers some made while it
    archives with HTTP 500) is tried again, as the operator's verification wait does."""
    deadline = time.monotonic() + timeout_s
    last_error = None
    while time.monotonic() < deadline:
        try:
            value = predicate()
        except GroundStationError as exc:
            last_error, value = exc, None
        if value:
            return value
        time.sleep(0.2)
    pytest.fail(f"timed out waiting for {what}" + (f" (the last failed poll: {last_error})" if last_error else ""))


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    with open(f"/proc/{pid}/stat", encoding="ascii") as f:  # a zombie is not running
        return f.read().split(")")[-1].split()[0] != "Z"


def _command_history(url: str) -> list[dict]:
    """Yamcs's command history, oldest first: each command's attributes by name (string values)."""
    import json
    import urllib.request

    with urllib.request.urlopen(url + "api/archive/d3/commands?order=asc", timeout=10) as resp:
        found = json.load(resp).get("commands", [])
    return [{a["name"]: a["value"].get("stringValue") for a in c.get("attr", [])} for c in found]


def _start_ground(tm_port: int, tc_port: int) -> tuple[subprocess.Popen, str, int, float]:
    http_port = free_port()
    t0 = time.monotonic()
    proc = subprocess.Popen(
        [sys.executable, "-m", "deorbit.cli", "ground", "up", "--port", str(http_port), "--tm-port", str(tm_port),
         "--tc-port", str(tc_port)],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    lines: list[str] = []
    reader = threading.Thread(target=lambda: lines.extend(proc.stdout.readline() for _ in range(3)), daemon=True)
    reader.start()
    reader.join(START_TIMEOUT_S)
    if len(lines) < 3 or not lines[0]:
        proc.kill()
        pytest.fail(f"`deorbit ground up` did not start: {proc.stderr.read() if proc.poll() is not None else ''}")
    startup_s = time.monotonic() - t0
    assert lines[0] == f"http://127.0.0.1:{http_port}/\n"  # the web address is the first line
    jvm_pid = int(re.search(r"Yamcs pid (\d+)", lines[2]).group(1))
    return proc, lines[0].strip(), jvm_pid, startup_s


def test_commands_from_yamcs_reach_the_spacecraft_and_telemetry_is_archived():
    from yamcs.client import YamcsClient

    tm_port, tc_port = free_port(socket.SOCK_DGRAM), free_port(socket.SOCK_DGRAM)
    sc = Spacecraft()
    ground, url, jvm_pid, startup_s = _start_ground(tm_port, tc_port)
    link = SpacecraftLink(sc.router, tm_port, tc_port=tc_port, housekeeping=lambda: [sc.power()],
                          hk_period_s=HK_PERIOD_S).start()
    try:
        assert _alive(jvm_pid)
        operator = YamcsOperator(url)
        uplink = GroundLink(KEY)

        # 1. "set target" through the official Yamcs client library
        set_target = uplink.set_deorbit_target(TARGET_LAT_DEG, TARGET_LON_DEG)
        processor = YamcsClient(url.removeprefix("http://").rstrip("/")).get_processor("d3", "realtime")
        processor.issue_command(COMMAND_NAME, args={"packet": set_target,
                                                    "seq_count": request_id_of_tc(set_target) & 0x3FFF})
        _wait(lambda: sc.target == (TARGET_LAT_DEG, TARGET_LON_DEG), "the spacecraft to take the new target")
        assert operator.wait_verification(request_id_of_tc(set_target), STEP_TIMEOUT_S) == ("completion", "ok")

        # 2. "request telemetry" through the HTTP API; the guidance report carries the new target
        request = uplink.request_telemetry([HkSet.GUIDANCE])
        assert operator.send(request, STEP_TIMEOUT_S) == ("completion", "ok")
        assert sc.executed == ["set_target", "request_telemetry"]

        # the spacecraft sent acceptance and completion reports for both commands
        reports = [m for m in map(decode_telemetry, list(link.sent)) if isinstance(m, VerificationReport)]
        assert [(r.stage, r.success) for r in reports] == [("acceptance", True), ("start", True),
                                                            ("completion", True)] * 2
        # and Yamcs matched them to the two commands (its verifiers): acceptance, start, completion
        stages = ("Verifier_Accepted_Status", "Verifier_Execution_Status", "Verifier_Complete_Status",
                  "CommandComplete_Status")
        history = _wait(lambda: [c for c in _command_history(url) if c.get("CommandComplete_Status")][1:] and
                        [c for c in _command_history(url) if c.get("CommandComplete_Status")],
                        "both commands completed in Yamcs's command history", STEP_TIMEOUT_S)
        assert [[c[k] for k in stages] for c in history] == [["OK"] * 4] * 2

        # 3. Yamcs archived the telemetry as named parameters at their on-board time tags
        guidance = _wait(lambda: operator.parameter_history("/D3/guidance/target_latitude_deg"),
                         "the guidance report in the archive")
        assert math.isclose(guidance[0]["value"], TARGET_LAT_DEG, rel_tol=FLOAT32_TOL)
        lon = operator.parameter_history("/D3/guidance/target_longitude_deg")
        assert math.isclose(lon[0]["value"], TARGET_LON_DEG, rel_tol=FLOAT32_TOL)
        assert operator.parameter_history("/D3/guidance/mode")[0]["value"] == "NORMAL"

        volts = _wait(lambda: operator.parameter_history("/D3/power/battery_voltage_V", limit=5),
                      "battery voltage in the archive")
        sent_power_times = {round(m.time_unix_s, 3) for m in map(decode_telemetry, list(link.sent))
                            if isinstance(m, HousekeepingMessage) and isinstance(m.sample, PowerHk)}
        assert all(math.isclose(v["value"], 7.4, rel_tol=FLOAT32_TOL) for v in volts)
        assert {round(v["time_unix_s"], 3) for v in volts} <= sent_power_times  # on-board time tags
        assert abs(volts[0]["time_unix_s"] - (time.time() + CLOCK_OFFSET_S)) < 60.0
        panel = operator.parameter_history("/D3/power/solar_panel_voltage_V_4")
        assert math.isclose(panel[0]["value"], 2.5, rel_tol=FLOAT32_TOL)

        # 4. a replayed command is refused on board, and Yamcs shows why
        assert operator.send(set_target, STEP_TIMEOUT_S) == ("acceptance", "SEQUENCE_NOT_NEWER")
        assert sc.executed == ["set_target", "request_telemetry"]
        refused = _wait(lambda: [c for c in _command_history(url) if c.get("CommandComplete_Status") == "NOK"],
                        "the refusal in Yamcs's command history", STEP_TIMEOUT_S)
        assert refused[0]["Verifier_Accepted_Status"] == "NOK"
        assert refused[0]["CommandComplete_Message"] == "failed: SEQUENCE_NOT_NEWER"
    finally:
        link.stop()
        ground.send_signal(signal.SIGINT)  # Ctrl-C, by the process id
        try:
            ground.wait(timeout=30)
        except subprocess.TimeoutExpired:
            ground.kill()
            os.kill(jvm_pid, signal.SIGKILL)
            raise
    assert ground.returncode == 0, ground.stderr.read()
    _wait(lambda: not _alive(jvm_pid), "the JVM to exit", 10.0)
    print(f"Yamcs up in {startup_s:.1f} s")
