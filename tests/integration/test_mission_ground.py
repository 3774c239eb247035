"""`deorbit mission --ground` through a real Yamcs: a short mission segment (deployment to boom deployment)
with its housekeeping archived by Yamcs and a "set target" and a "request telemetry" released from the Yamcs
side into the flight software's router. Yamcs is started as an operator does (`deorbit ground up` on free
loopback ports) and stopped by its process id."""

from __future__ import annotations

import gc
import math
import signal
import socket
import subprocess
import threading
import time

import pytest
from deorbit.errors import InputError
from deorbit.fsw.ids import HkSet
from deorbit.ground.commands import GroundLink
from deorbit.ground.yamcs import GroundStationError, YamcsOperator, find_java, free_port

try:
    find_java()
    JAVA_MISSING = None
except InputError as err:
    JAVA_MISSING = str(err)

pytestmark = pytest.mark.skipif(JAVA_MISSING is not None, reason=f"Yamcs needs Java 17: {JAVA_MISSING}")

STEP_TIMEOUT_S = 20.0
TARGET = (28.5, -80.5)
KEY_HEX = "00112233445566778899aabbccddeeff"


def test_mission_against_yamcs_takes_commands_and_is_archived(tmp_path):
    from deorbit.sims.mission.ground import GroundSession
    from deorbit.sims.mission.scenario import MissionScenario
    from deorbit.sims.mission.sim import MissionSimulation
    from test_yamcs_e2e import _alive, _start_ground, _wait

    tm_port, tc_port = free_port(socket.SOCK_DGRAM), free_port(socket.SOCK_DGRAM)
    ground, url, jvm_pid, _ = _start_ground(tm_port, tc_port)
    try:
        scn = MissionScenario(
            name="ground", orbit={"lifetime_days": 2.0}, truth={"density_error": "none"},
            mission={"deploy_altitude_km": 300.0, "max_days": 0.06},
            conops={"post_deploy_wait_min": 5.0, "settle_min": 5.0},
            ground={"time_scale": 200.0, "hk_period_s": 0.5, "key_hex": KEY_HEX},
        )
        session = GroundSession.from_args(scn, url=url, tm_port=tm_port, tc_port=tc_port)
        box: dict = {}

        def fly() -> None:  # the core's objects live (and die) on the thread that made them
            box["sim"] = sim = MissionSimulation(scn)
            box["result"] = session.run(sim)
            while box.get("sim_in_use"):
                time.sleep(0.1)
            del box["sim"], sim
            gc.collect()

        runner = threading.Thread(target=fly, daemon=True)
        runner.start()
        operator = YamcsOperator(url)
        link = GroundLink(bytes.fromhex(KEY_HEX))
        _wait(lambda: "sim" in box and box["sim"].software is not None
              and box["sim"].machine.phase.name != "DEPLOYED", "the power-on", 60.0)
        box["sim_in_use"] = True
        sim = box["sim"]

        def send(packet: bytes) -> tuple[str, str]:
            try:
                return operator.send(packet, STEP_TIMEOUT_S)
            except GroundStationError as exc:  # what the spacecraft side saw, for the report
                m = box["sim"]
                raise AssertionError(
                    f"{exc}; mission running: {runner.is_alive()}, at {m.clock.now_s:.0f} s of "
                    f"{scn.mission.max_days * 86400.0:.0f} s, phase {m.machine.phase.name}, telecommands "
                    f"from Yamcs so far {m.ground.from_yamcs}, last events {m.sim_events[-3:]}") from None

        assert send(link.set_deorbit_target(*TARGET)) == ("completion", "ok")
        assert (sim.machine.state.target_latitude_deg, sim.machine.state.target_longitude_deg) == TARGET
        assert send(link.request_telemetry([HkSet.GUIDANCE])) == ("completion", "ok")
        lat = _wait(lambda: operator.parameter_history("/D3/guidance/target_latitude_deg"),
                    "the guidance report in the archive", STEP_TIMEOUT_S)
        assert math.isclose(lat[0]["value"], TARGET[0], rel_tol=1e-5)
        soc = _wait(lambda: operator.parameter_history("/D3/power/battery_charge_percent", limit=5),
                    "the battery charge in the archive", STEP_TIMEOUT_S)
        assert 0.0 < soc[0]["value"] <= 100.0
        del sim
        box["sim_in_use"] = False
        runner.join(120.0)
        assert not runner.is_alive(), "the mission segment did not finish"
        summary = box["result"].summary
        assert summary["ground"]["telecommands_from_yamcs"] == 2
        assert summary["ground"]["outcomes"] == {"executed": 2}
        logged = [e for e in box["result"].events if e["kind"] == "ground_telecommand"]
        assert [(e["cause"].split()[0], e["detail"]) for e in logged] == [
            ("SetDeorbitTarget", "executed"), ("RequestTelemetry", "executed")]
        # the archive now holds this run: a second run against it is refused before anything is computed
        with pytest.raises(InputError, match="already holds the telemetry of run"):
            GroundSession.from_args(scn, url=url, tm_port=tm_port, tc_port=tc_port)
        assert summary["ground"]["telemetry_packets_sent"] > 10
        # the mission was slowed to the time scale: at least its mission time over the scale in wall time
        assert summary["wall_time_s"] >= summary["mission_elapsed_days"] * 86400.0 / 200.0 * 0.9
    finally:
        ground.send_signal(signal.SIGINT)
        try:
            ground.wait(timeout=30)
        except subprocess.TimeoutExpired:
            ground.kill()
            raise
    _wait(lambda: not _alive(jvm_pid), "the JVM to exit", 10.0)
