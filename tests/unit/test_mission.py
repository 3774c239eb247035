"""`deorbit mission`: the D3 mission with the flight software in the loop (deorbit.sims.mission).

Short segments only (each well under a minute): deployment to the maximum-drag decay with the fault injections,
and a targeting segment from just above a short-lifetime horizon to re-entry. Each injection's test asserts the
flight software's documented reaction (docs/conops.md, "Fault reactions"; docs/mission.md).
"""

from __future__ import annotations

import json
import math

import pytest

pytest.importorskip("deorbit._native")

from deorbit.sims.mission.scenario import MissionScenario
from deorbit.sims.mission.sim import MissionSimulation

DAY_S = 86400.0
EARLY = {
    "name": "early",
    "orbit": {"lifetime_days": 2.0},
    "truth": {"density_error": "none"},
    "mission": {"deploy_altitude_km": 300.0, "max_days": 0.12, "tumble_rate_deg_s": [3.0, -3.0, 2.0]},
    "conops": {"post_deploy_wait_min": 5.0, "settle_min": 10.0, "uplink_lost_days": 0.015},
    "output": {"plots": False},
}
"""Deployment, detumble, boom deployment, into the maximum-drag decay (about 3 h of mission)."""


def early(**changes) -> MissionScenario:
    data = json.loads(json.dumps(EARLY))
    for key, value in changes.items():
        data[key] = value
    return MissionScenario(**data)


def run(scn: MissionScenario):
    return MissionSimulation(scn).run()


def kinds(events, kind):
    return [e for e in events if e["kind"] == kind]


@pytest.fixture(scope="module")
def faulty():
    """One early segment with a jam, a reset (and a replay after it), an uplink outage and a low battery."""
    scn = early(
        faults=[
            {"kind": "deployer_jam", "boom": 1, "phase": "BOOM_DEPLOY", "after_s": 60.0},
            {"kind": "seu_reset", "module": "cdh", "phase": "MAX_DRAG_DECAY", "after_s": 60.0},
            {"kind": "uplink_lost", "phase": "DEPLOYED", "after_s": 0.0, "duration_s": 1500.0},
            {"kind": "low_battery", "phase": "MAX_DRAG_DECAY", "after_s": 600.0, "extra_load_W": 20.0,
             "duration_s": 1800.0},
        ],
        commands=[
            {"command": "set_target", "latitude_deg": 30.0, "longitude_deg": 45.0, "phase": "WAIT"},
            {"command": "set_target", "latitude_deg": 20.0, "longitude_deg": 40.0, "phase": "MAX_DRAG_DECAY",
             "after_s": 30.0},
            {"command": "set_target", "replay": True, "phase": "MAX_DRAG_DECAY", "after_s": 1800.0},
            {"command": "request_telemetry", "sets": ["power", "deployer", "navigation"],
             "phase": "MAX_DRAG_DECAY", "after_s": 2400.0},
        ],
    )
    sim = MissionSimulation(scn)
    return sim, sim.run()


def test_nominal_early_segment_reaches_the_decay_with_all_booms_out():
    res = run(early())
    s = res.summary
    phases = [e["to"] for e in kinds(res.events, "transition")]
    assert phases[:6] == ["WAIT", "ANTENNA", "BEACON", "DETUMBLE", "BOOM_DEPLOY", "MAX_DRAG_DECAY"]
    assert s["final_phase"] == "MAX_DRAG_DECAY" and s["resets"] == 0 and not s["reentered"]
    assert all(abs(x - 3.7) < 0.03 for x in s["boom_lengths_m"])
    assert s["cb_max_m2_kg"] == pytest.approx(s["cb_full_deployment_m2_kg"], rel=0.01)
    # the tumble was damped by the core's B-dot through the flight software's torquer commands
    rows = res.rows
    rate = {p: [r for r, q in zip(rows["rate_deg_s"], rows["phase"], strict=True) if q == p]
            for p in ("DETUMBLE", "BOOM_DEPLOY")}
    assert rate["DETUMBLE"][0] > 4.0  # the deployment tumble, |(3, -3, 2)| deg/s
    assert rate["BOOM_DEPLOY"][-1] < 0.57  # the settle rate (0.01 rad/s) before the decay


def test_deployer_jam_is_detected_and_the_other_booms_deploy(faulty):
    _, res = faulty
    s = res.summary
    jam = [e for e in kinds(res.events, "fault") if e["cause"] == "boom_jam"]
    assert len(jam) == 1 and jam[0]["detail"].startswith("boom 1")
    assert s["faults_detected"]["BOOM_JAM"] == 1
    assert s["booms_excluded"] == [1]
    lengths = s["boom_lengths_m"]
    assert lengths[1] < 3.0  # stopped where it jammed (60 s of deployment)
    assert all(abs(lengths[i] - 3.7) < 0.03 for i in (0, 2, 3))
    # the reaction: continue with the others (no SAFE), the deployment completes
    assert any(e["to"] == "MAX_DRAG_DECAY" for e in kinds(res.events, "transition"))
    assert not any(e["to"] == "SAFE" and e["cause"].startswith("fault") for e in kinds(res.events, "transition"))


def test_seu_reset_reboots_from_the_retained_state_and_keeps_the_anti_replay_counter(faulty):
    sim, res = faulty
    s = res.summary
    resets = kinds(res.events, "reset")
    assert s["resets"] == 1 and len(resets) == 1
    assert resets[0]["cause"].startswith("watchdog: no heartbeat from cdh")
    assert resets[0]["from"] == resets[0]["to"] == "MAX_DRAG_DECAY"  # the phase survives
    # the command accepted before the reset, replayed after it, is refused by the rebuilt router
    tcs = kinds(res.events, "telecommand")
    replay = [e for e in tcs if e["cause"].endswith("(replayed)")]
    assert replay and replay[0]["time_s"] > resets[0]["time_s"]
    assert replay[0]["detail"] == "refused: SEQUENCE_NOT_NEWER"
    assert s["commands"]["refused"] == {"SEQUENCE_NOT_NEWER": 1}
    # what the reset could not lose: the boom exclusion and the target set before it
    assert sim.machine.state.boom_excluded[1]
    assert (sim.machine.state.target_latitude_deg, sim.machine.state.target_longitude_deg) == (20.0, 40.0)


def test_lost_uplink_loses_commands_and_the_software_goes_on_alone(faulty):
    _, res = faulty
    lost = [e for e in kinds(res.events, "telecommand") if e["detail"] == "lost: uplink outage"]
    assert len(lost) == 1 and lost[0]["cause"] == "set_target"  # the one sent in WAIT
    assert res.summary["commands"]["lost_in_outage"] == 1
    fault = [e for e in kinds(res.events, "fault") if e["cause"] == "uplink_lost"]
    assert fault, "no UPLINK_LOST after uplink_lost_days without a command"
    assert fault[0]["time_s"] >= 0.015 * DAY_S  # counted from power-on: no command had arrived
    # (later gaps of 0.015 days between targets count again: telemetry requests are no uplink contact)
    assert res.summary["faults_detected"]["UPLINK_LOST"] >= 1
    # the mission continued autonomously: the phases advanced during the outage
    during = [e for e in kinds(res.events, "transition") if e["time_s"] < 1500.0]
    assert len(during) >= 5
    # the first command after the outage counts as contact again
    assert kinds(res.events, "uplink_regained")


def test_low_battery_sheds_loads_and_they_come_back(faulty):
    _, res = faulty
    s = res.summary
    shed = kinds(res.events, "load_shed")
    assert shed and s["faults_detected"]["BATTERY_LOW"] >= 1
    assert s["min_battery_soc"] < 0.5 and s["load_shedding_s"] > 0
    rows = res.rows
    k = next(i for i, x in enumerate(rows["shedding"]) if x)
    assert rows["gps_on"][k] == 0.0  # the decay phase sheds the GPS and the downlink
    assert kinds(res.events, "load_restore") or rows["shedding"][-1] == 1.0


def test_telemetry_request_is_executed_through_the_router(faulty):
    _, res = faulty
    tcs = kinds(res.events, "telecommand")
    req = [e for e in tcs if e["cause"] == "request_telemetry"]
    assert req and req[0]["detail"] == "executed"
    assert res.summary["commands"]["housekeeping_reports"] >= 3


@pytest.fixture(scope="module")
def targeting():
    scn = MissionScenario(
        name="targeting",
        orbit={"lifetime_days": 2.5},
        target={"lat_deg": 30.0, "lon_deg": 45.0},
        mission={"deploy_altitude_km": 300.0, "max_days": 6.0, "deployer_step_s": 0.5},
        conops={"post_deploy_wait_min": 1.0, "settle_min": 5.0},
        power={"orbit_average_generation_W": 3.57},
        commands=[{"command": "set_target", "latitude_deg": 30.0, "longitude_deg": 45.0, "phase": "BEACON"}],
        faults=[{"kind": "deployer_jam", "boom": 0, "phase": "TRACKING", "after_s": 21600.0}],
    )
    sim = MissionSimulation(scn)
    return sim, sim.run()


def test_targeting_segment_re_enters_near_the_target_with_the_tracker_in_the_loop(targeting):
    _, res = targeting
    s = res.summary
    assert s["reentered"] and s["final_phase"] in ("TRACKING", "REENTRY")
    assert s["guidances_generated"] >= 1
    r = s["reentry_120km"]
    assert r["phase_at_crossing"] == "TRACKING"
    # REENTRY on the GPS fix's altitude (GPS noise included), within one control step of the 120 km crossing
    reentry = [e for e in kinds(res.events, "transition") if e["to"] == "REENTRY"]
    assert reentry and reentry[0]["cause"] == "re-entry: GPS altitude at the de-orbit altitude"
    assert abs(reentry[0]["time_s"] - r["t_days"] * DAY_S) <= 60.0 + 1e-6
    assert s["tracking_error_km_at_120km"] < 25.0
    assert r["miss_target_km"] < 100.0
    assert 0.0 < s["success_score_percent"] <= 100.0
    # the refreshes (TRACKING -> GUIDANCE) switch the motor supply off only with the motors stopped: the deployer
    # controller sees no driven motor without counts, so no false encoder fault
    refreshes = [e for e in kinds(res.events, "transition") if (e["from"], e["to"]) == ("TRACKING", "GUIDANCE")]
    assert refreshes and "BOOM_ENCODER_CONTACT_LOST" not in s["faults_detected"]
    # the booms really moved: commanded C_b below the maximum during tracking, the booms followed
    cmd = [x for x in res.rows["cb_command_m2_kg"] if not math.isnan(x)]
    assert min(cmd) < 0.9 * s["cb_full_deployment_m2_kg"]
    assert min(res.rows["boom0_m"]) < 3.5


def test_a_jam_during_tracking_is_detected_and_the_tracking_goes_on_with_three_booms(targeting):
    _, res = targeting
    s = res.summary
    jam = [e for e in kinds(res.events, "fault") if e["cause"] == "boom_jam"]
    # a jam shows only while the motor runs: detected at the next move of boom 0
    assert len(jam) == 1 and jam[0]["from"] == "TRACKING" and jam[0]["detail"].startswith("boom 0")
    t_jam = jam[0]["time_s"]
    assert s["booms_excluded"] == [0]
    assert not any(e["to"] == "SAFE" for e in kinds(res.events, "transition"))
    rows = res.rows
    after = [i for i, t in enumerate(rows["t_s"]) if t > t_jam + 3600.0 and rows["phase"][i] == "TRACKING"]
    stuck = {rows["boom0_m"][i] for i in after}
    assert len(stuck) == 1  # boom 0 stays where it jammed
    assert max(rows["boom1_m"][i] for i in after) - min(rows["boom1_m"][i] for i in after) > 0.5  # the others fly
    # the guidances after the jam were generated for the booms that still move
    gens = [g for g in res.guidances if g["kept_from"] is None and g["start_s"] > t_jam]
    assert all(g["error_m"] < 100e3 for g in gens)


def test_a_drained_battery_goes_safe_and_the_mission_resumes():
    scn = early(mission={"deploy_altitude_km": 300.0, "max_days": 0.45},
                power={"orbit_average_generation_W": 3.57},
                faults=[{"kind": "low_battery", "phase": "MAX_DRAG_DECAY", "after_s": 300.0, "extra_load_W": 40.0,
                         "duration_s": 1800.0}])
    res = run(scn)
    tr = kinds(res.events, "transition")
    safe = [e for e in tr if e["to"] == "SAFE"]
    assert safe and safe[0]["from"] == "MAX_DRAG_DECAY" and safe[0]["cause"].startswith("battery critical")
    assert res.summary["faults_detected"]["BATTERY_CRITICAL"] == 1
    back = [e for e in tr if e["from"] == "SAFE"]
    assert back and back[0]["to"] == "MAX_DRAG_DECAY" and back[0]["cause"] == "battery recovered: resume"
    assert res.summary["min_battery_soc"] < 0.30


def test_safe_during_detumble_keeps_the_tumble_and_the_detumble_resumes():
    scn = early(mission={"deploy_altitude_km": 300.0, "max_days": 0.3, "tumble_rate_deg_s": [10.0, 10.0, 10.0]},
                power={"orbit_average_generation_W": 3.57},
                faults=[{"kind": "low_battery", "phase": "DETUMBLE", "after_s": 20.0, "extra_load_W": 100.0,
                         "duration_s": 600.0}])
    res = run(scn)
    tr = [(e["from"], e["to"]) for e in kinds(res.events, "transition")]
    assert ("DETUMBLE", "SAFE") in tr and ("SAFE", "DETUMBLE") in tr
    rows = res.rows
    back = next(e["time_s"] for e in kinds(res.events, "transition") if e["from"] == "SAFE")
    resumed = [r for t, r, p in zip(rows["t_s"], rows["rate_deg_s"], rows["phase"], strict=True)
               if t >= back and p == "DETUMBLE"]
    assert resumed[0] > 1.0  # still tumbling: the plant was stepped through SAFE (no torquers)
    assert ("DETUMBLE", "BOOM_DEPLOY") in tr


def test_tracking_moves_the_truth_the_jammed_boom_changes_the_drag():
    from deorbit import _native

    d = {"cd": 2.2, "mass_kg": 2.612, "bus_area_m2": 0.01, "device_area_m2": 0.5, "boom_length_max_m": 3.7,
         "quantum_m": 0.02, "boom_speed_m_s": 0.01, "deadband_m": 0.02}
    full = _native.cb_from_boom_lengths_m2_kg([3.7] * 4, d)
    jammed = _native.cb_from_boom_lengths_m2_kg([3.7, 1.0, 3.7, 3.7], d)
    assert jammed < full
    from deorbit.sims.mission.services import BoomMap, effective_device

    eff = BoomMap.of(effective_device(d, {1: 1.0}))
    assert eff.c0 + eff.c1 * 3.7 == pytest.approx(jammed, rel=1e-12)  # healthy booms full: the reachable max


def test_bad_input_is_named_at_its_field():
    from pydantic import ValidationError

    with pytest.raises(ValidationError, match="faults.0.boom"):
        early(faults=[{"kind": "deployer_jam", "boom": 7}])
    with pytest.raises(ValidationError, match="mission.deploy_altitude_km"):
        MissionScenario(mission={"deploy_altitude_km": 5000.0})
    with pytest.raises(ValidationError, match="commands.0.phase"):
        early(commands=[{"command": "set_target", "phase": "LAUNCH"}])


def test_ground_pacer_never_catches_up_after_a_slow_step():
    """`--ground` slows the mission to at most `time_scale`: a step that took long (a busy machine) is not made
    up by running the following steps unslowed, which would end the mission before the operator's commands."""
    from deorbit.sims.mission.ground import Pacer

    now = [0.0]
    slept: list[float] = []

    def sleep(s: float) -> None:
        slept.append(s)
        now[0] += s

    pace = Pacer(200.0, clock=lambda: now[0], sleep=sleep)
    now[0] += 30.0  # a first step of 10 mission s that took 30 s of wall time
    pace(10.0, 10.0)
    assert slept == []
    for k in range(5):  # then fast steps of 20 mission s each: each is slowed to 0.1 s of wall time
        now[0] += 0.01
        pace(30.0 + 20.0 * k, 20.0)
    assert slept == pytest.approx([0.09] * 5)


def test_ctrl_c_ends_the_run_at_a_step_and_keeps_what_was_simulated(tmp_path):
    """SIGINT during the loop: the run stops at the end of the step under way, its rows are consistent and
    its summary says interrupted; the job writes them (no plots)."""
    import os
    import signal

    from deorbit.sims.mission import job

    calls = {"n": 0}

    def progress(_fraction: float) -> None:
        calls["n"] += 1
        if calls["n"] == 200:
            os.kill(os.getpid(), signal.SIGINT)

    res = MissionSimulation(early(), progress=progress).run()
    s = res.summary
    assert s["interrupted"] is True and 0.0 < s["mission_elapsed_days"] < EARLY["mission"]["max_days"]
    assert len({len(v) for v in res.rows.values()}) == 1  # every column has every row
    assert res.rows["t_s"][-1] == pytest.approx(s["mission_elapsed_days"] * DAY_S)
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler  # the handler is put back
    assert MissionSimulation(early()).run(wall_limit_s=0.0).summary["interrupted"] is False

    real = MissionSimulation

    class Interrupted(real):
        def __init__(self, *args, **kwargs):
            super().__init__(*args, **{**kwargs, "progress": progress})

    calls["n"] = 0
    orig = job.__dict__.get("MissionSimulation")
    import deorbit.sims.mission.sim as sim_module

    sim_module.MissionSimulation = Interrupted
    try:
        summary = job.run(early(output={"plots": True, "format": "csv"}), tmp_path, progress=False)
    finally:
        sim_module.MissionSimulation = real
    assert orig is None and summary["interrupted"] is True
    written = json.loads((tmp_path / "summary.json").read_text())
    assert written["interrupted"] is True and (tmp_path / "telemetry.csv").exists()
    assert not list(tmp_path.glob("*.png"))  # no plots after Ctrl-C


def test_ground_pacer_stops_waiting_on_ctrl_c():
    """A long paced wait (an hour's step at 3600x is a second) ends at the next slice once Ctrl-C is seen."""
    from deorbit.sims.mission.ground import SLICE_S, Pacer

    now = [0.0]
    slept: list[float] = []

    def sleep(s: float) -> None:
        slept.append(s)
        now[0] += s

    pace = Pacer(3600.0, clock=lambda: now[0], sleep=sleep)
    pace(0.0, 3600.0, lambda: False)
    assert sum(slept) == pytest.approx(1.0) and max(slept) <= SLICE_S
    slept.clear()
    pace(3600.0, 3600.0, lambda: len(slept) >= 2)  # Ctrl-C after two slices
    assert len(slept) == 2 and sum(slept) <= 2 * SLICE_S


def test_every_command_the_cli_offers_is_handled_by_the_missions_software():
    """`deorbit ground send` offers set-target, request-telemetry, change-mode, reset, bdot-gain and lqr-weights:
    the mission's flight software completes each; follow guidance (defined by the link, not offered) is
    NOT_IMPLEMENTED, not UNKNOWN_FUNCTION."""
    from deorbit.fsw.ids import ErrorCode, Mode, ResetKind
    from deorbit.ground.commands import GroundLink
    from deorbit.ground.telemetry import VerificationReport, decode_telemetry

    sim = MissionSimulation(early(ground={"key_hex": "00112233445566778899aabbccddeeff"}))
    sim.run()
    link = GroundLink(sim.key)

    def outcome(packet: bytes) -> tuple[str, object]:
        reports = [m for m in map(decode_telemetry, sim.supervisor.software.handle(packet))
                   if isinstance(m, VerificationReport)]
        return reports[-1].stage, reports[-1].code

    weights = ((2.0, 2.0, 3.0, 3.0), 5.0)
    for packet in (link.set_deorbit_target(10.0, 20.0), link.request_telemetry(["link", "power"]),
                   link.change_mode(Mode.DEBUG), link.update_bdot_gain(1e4), link.update_lqr_weights(*weights),
                   link.reset_microcontroller(ResetKind.WATCHDOG)):
        assert outcome(packet) == ("completion", None)
    sim._fsw_step(sim.clock.now_s)  # the loop applies the gains and the reset at its next step
    assert sim.gnc.config["tracking"]["q_diag"] == list(weights[0]) and sim.gnc.config["tracking"]["r"] == 5.0
    assert any(e.kind == "lqr_weights" and "in use" in e.detail for e in sim.sim_events)
    assert sim.machine.state.reset_count == 1
    assert outcome(link.follow_guidance(int(sim.unix_now()), [(0.0, 3600.0, 0.05)])) == (
        "acceptance", ErrorCode.NOT_IMPLEMENTED)
    link_hk = sim.supervisor.software.router.link_sample()
    assert link_hk.last_sequence_ground == link.next_sequence - 1 and link_hk.run_id == sim.run_id != 0


def test_new_lqr_weights_rebuild_the_tracker_in_use(targeting):
    """UPDATE_LQR_WEIGHTS while tracking: the tracker in use is rebuilt with them (its gain recomputed), the
    guidance's config takes them; weights the core cannot make a gain of leave everything as it was."""
    sim, _ = targeting
    gnc = sim.gnc
    assert gnc.tracker is not None and gnc.tracked is not None  # the segment ended in the tracking
    before = gnc.tracker
    gnc.set_lqr_weights((4.0, 4.0, 1.0, 1.0), 2.0)
    assert gnc.tracker is not before and gnc.tracked.config["tracking"]["r"] == 2.0
    kept = gnc.tracker
    with pytest.raises(Exception):  # noqa: B017 - the core's own error type for a gain it cannot compute
        gnc.set_lqr_weights((0.0, 0.0, 0.0, 0.0), -1.0)
    assert gnc.tracker is kept and gnc.tracked.config["tracking"]["r"] == 2.0
