"""The D3 deployer controller (flight software) on the core's deployer model: each Table 3 fault is detected
with its own error code within a stated latency and gets its reaction; a fault-free run declares nothing."""

from __future__ import annotations

import ast
import sys
from pathlib import Path

import pytest
from deorbit.fsw.deployer import DeployerControlConfig, DeployerController, LengthSource
from deorbit.fsw.hardware import BoomFault, MotorDrive
from deorbit.fsw.ids import ErrorCode
from deorbit.sims.d3_faults.job import simulate, summary_dict
from deorbit.sims.d3_faults.scenario import D3FaultsScenario

ROOT = Path(__file__).resolve().parents[2]
ONSET_S = 40.0
# The latencies we promise (from the first cycle the fault can show): the stall debounce is 0.1 s, the count
# timeout 2 s, three wrong-direction counts at half the count rate (6.6 mm each) take up to 2.6 s at the
# slowest boom speed (0.77 cm/s, nearly full deployment).
LATENCY_S = {"jam": 0.3, "encoder_contact_lost": 2.5, "encoder_dead": 2.5, "encoder_channel": 2.7}
CODE = {
    "jam": ErrorCode.DEPLOYER_STALL,
    "encoder_contact_lost": ErrorCode.ENCODER_NO_COUNTS,
    "encoder_dead": ErrorCode.ENCODER_DEAD,
    "encoder_channel": ErrorCode.ENCODER_DIRECTION_MISMATCH,
}


def _scenario(kind: str = "none", seed: int = 3, **fault: object) -> D3FaultsScenario:
    return D3FaultsScenario.model_validate(
        {"fault": {"kind": kind, "onset_s": ONSET_S, **fault}, "simulation": {"seed": seed}}
    )


def _run(scn: D3FaultsScenario):
    run = simulate(scn)
    return run, summary_dict(scn, run, 0.0)


@pytest.mark.parametrize("kind", sorted(CODE))
def test_each_fault_is_detected_with_its_code_in_time(kind: str):
    run, s = _run(_scenario(kind))
    assert s["detected"] is True and s["false_detections"] == 0, s
    assert s["detected_code"] == CODE[kind].name
    assert s["detection_latency_s"] <= LATENCY_S[kind], s["detection_latency_s"]
    det = run.detections[0]
    assert det.symptom_since_s <= det.time_s
    t, length = run.series["t_s"], run.series["length_m"]
    after = [x for ti, x in zip(t, length, strict=True) if ti >= det.time_s + 0.5]
    if kind == "encoder_dead":  # reaction: keep deploying on the run-time estimate
        assert s["final_length_m"] > 1.5 and s["moves_done"] == 2
        # the run-time estimate assumes 1 cm/s; the boom moves 0.77-1.19 cm/s as the spool empties
        assert abs(s["final_estimate_error_m"]) < 0.25, s["final_estimate_error_m"]
    else:  # reaction: motor stopped at once, the boom no longer moves
        assert max(after) - min(after) < 1e-3
        assert abs(after[0] - det.length_estimate_m) < 0.1 or kind == "encoder_contact_lost"
        assert s["final_length_m"] < 3.7 - 0.05, "stopped before the hard stop"


def test_lost_contact_stops_the_boom_within_a_few_cm():
    run, s = _run(_scenario("encoder_contact_lost"))
    t, length = run.series["t_s"], run.series["length_m"]
    at_onset = next(x for ti, x in zip(t, length, strict=True) if ti >= ONSET_S)
    assert 0.0 < s["final_length_m"] - at_onset < 0.05


def test_a_fault_free_run_declares_nothing_and_lands_within_two_cm():
    stalls = 0
    for seed in (1, 2, 3):
        _, s = _run(_scenario(seed=seed))
        assert s["false_detections"] == 0 and s["detected"] is None and s["passed"]
        assert abs(s["final_command_error_m"]) <= 0.02, s["final_command_error_m"]
        assert abs(s["deploy_power_W_mean"] - 1.0) < 0.05
        # a wheel rolling large counts late and the boom reaches the 3.7 m end stop first: recognised, no jam
        if s["stall_power_W_max"] is not None:
            stalls += 1
            assert s["end_stops"] == 1 and abs(s["stall_power_W_max"] - 4.1) < 0.1
    assert stalls >= 1


def test_a_channel_stuck_in_the_commanded_direction_is_seen_only_as_a_stall():
    # Known limit of the direction check: counts come at half rate in the right direction, so the estimate
    # lags, the boom reaches the end stop while the software thinks it is at half length, and the stall is
    # declared a jam. The reaction is still safe (motor stopped at the stall).
    run, s = _run(_scenario("encoder_channel", reported_direction="deploy"))
    assert s["detected"] is False and s["false_detection_codes"] == "DEPLOYER_STALL"
    assert s["final_length_m"] == 3.7 and run.detections[0].length_estimate_m < 2.5


class _Fake:
    """Motors that never move and never count: a boom commanded out sees a running current, no counts."""

    def __init__(self, current_A: float) -> None:
        self.current_A, self.drive = current_A, MotorDrive.OFF

    def set_drive(self, boom: int, drive: MotorDrive) -> None:
        self.drive = drive

    def motor_current_A(self, boom: int) -> float:
        return self.current_A if self.drive is not MotorDrive.OFF else 0.0

    def encoder_counts(self, boom: int) -> int:
        return 0

    def encoder_direction(self, boom: int) -> int:
        return 0


def test_controller_on_a_fake_dead_encoder_falls_back_to_run_time():
    motors = _Fake(0.12)
    ctrl = DeployerController(motors, DeployerControlConfig())
    ctrl.command_length_m(1, 1.0)
    found = []
    for i in range(1, 200):
        found += ctrl.update(i * 0.02)
    assert [d.code for d in found] == [ErrorCode.ENCODER_DEAD]
    assert ctrl.length_source(1) is LengthSource.RUN_TIME
    assert ctrl.status(1).faults == BoomFault.ENCODER_DEAD and motors.drive is MotorDrive.DEPLOY
    assert abs(ctrl.status(1).reported_length_m - 0.01 * 199 * 0.02) < 1e-9


def test_controller_refuses_bad_commands_naming_them():
    ctrl = DeployerController(_Fake(0.12))
    with pytest.raises(ValueError, match="length_m"):
        ctrl.command_length_m(0, 3.8)
    with pytest.raises(ValueError, match="boom"):
        ctrl.command_length_m(4, 1.0)
    with pytest.raises(ValueError, match="stall_current_A"):
        DeployerControlConfig(stall_current_A=-1.0)


def test_deployer_software_imports_only_the_stdlib():
    tree = ast.parse((ROOT / "python" / "deorbit" / "fsw" / "deployer.py").read_text(encoding="utf-8"))
    for node in ast.walk(tree):
        if isinstance(node, ast.Import | ast.ImportFrom):
            mods = [a.name for a in node.names] if isinstance(node, ast.Import) else [node.module or ""]
            for mod in mods:
                assert mod.split(".")[0] in sys.stdlib_module_names or mod.startswith("deorbit.fsw."), mod
