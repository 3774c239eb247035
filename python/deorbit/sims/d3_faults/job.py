"""The d3_faults kind's job: the core's deployer model coupled with the flight-software deployer controller,
stepped through the scenario's profile of commanded lengths with the scenario's fault injected; writes the
time series, summary.json and plots.

Latency. A fault is visible only while the motor is driven (a jam of a boom at rest draws no current), and a
dead encoder channel only while the motor turns against the direction the channel reads. The detection latency
is therefore counted from the exposure: the first control cycle at or after the onset in which the fault can
show (``exposure_s``); the latency from the onset itself is reported beside it.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from deorbit._io import write_json, write_table
from deorbit.fsw.deployer import DeployerControlConfig, DeployerController, Detection
from deorbit.fsw.hardware import BoomFault, MotorDrive
from deorbit.fsw.ids import ErrorCode
from deorbit.sims.d3_faults.scenario import PROFILE_SPEED_M_S, D3FaultsScenario  # noqa: F401 (re-exported)

EXPECTED_CODE: dict[str, ErrorCode] = {
    "jam": ErrorCode.DEPLOYER_STALL,
    "encoder_contact_lost": ErrorCode.ENCODER_NO_COUNTS,
    "encoder_dead": ErrorCode.ENCODER_DEAD,
    "encoder_channel": ErrorCode.ENCODER_DIRECTION_MISMATCH,
}
"""The error code each injected fault must raise."""
LATENCY_LIMIT_S: dict[str, float] = {
    "jam": 0.5,
    "encoder_contact_lost": 3.0,
    "encoder_dead": 3.0,
    "encoder_channel": 3.0,
}
"""The latest acceptable detection after the exposure: the stall debounce (0.1 s) plus margin; the count
timeout (2 s) plus a count interval; three half-rate counts (6.6 mm each) at the slowest boom speed (0.77 cm/s):
2.6 s."""
DEPLOYER_BOOM = 0
_KEEPS_BOOM = BoomFault.ENCODER_DEAD
"""The only fault after which the boom is still driven (on the run-time estimate)."""
_DRIVE_COMMAND = {MotorDrive.OFF: "off", MotorDrive.DEPLOY: "deploy", MotorDrive.RETRACT: "retract"}


class SimMotors:
    """:class:`~deorbit.fsw.hardware.DeployerMotors` of one simulated deployer (boom 0): the controller's
    drive is held over the next core step; the readings are the latest step's telemetry."""

    def __init__(self, deployer: Any) -> None:
        self.deployer = deployer
        self.drive = MotorDrive.OFF
        self.telemetry: Any = None

    def set_drive(self, boom: int, drive: MotorDrive) -> None:
        self.drive = drive

    def motor_current_A(self, boom: int) -> float:
        return 0.0 if self.telemetry is None else self.telemetry.current_A

    def encoder_counts(self, boom: int) -> int:
        return 0 if self.telemetry is None else self.telemetry.counts

    def encoder_direction(self, boom: int) -> int:
        return 0 if self.telemetry is None else self.telemetry.direction

    def step(self, dt_s: float) -> Any:
        self.telemetry = self.deployer.step(dt_s, _DRIVE_COMMAND[self.drive])
        return self.telemetry


@dataclass
class D3Run:
    """What one simulated run produced (series sampled every control cycle)."""

    series: dict[str, list[float]] = field(default_factory=dict)
    detections: list[Detection] = field(default_factory=list)
    end_stops: int = 0
    exposure_s: float | None = None
    moves_done: int = 0
    motor_on_s: float = 0.0
    rolling_radius_m: float = 0.0
    final_command_m: float = 0.0


def core_config(scn: D3FaultsScenario) -> dict[str, Any]:
    """The core deployer configuration (SI) of the scenario."""
    from deorbit import _native

    cfg = dict(_native.deployer_defaults())
    d = scn.deployer
    cfg.update(
        boom_length_max_m=d.boom_length_max_m,
        initial_length_m=d.initial_length_m,
        current_noise_A=d.current_noise_mA * 1e-3,
        rolling_radius_tolerance=d.rolling_radius_tolerance_percent * 1e-2,
    )
    if d.supply_voltage_V != cfg["supply_voltage_V"]:  # same motor: only the applied voltage changes
        cfg["supply_voltage_V"] = d.supply_voltage_V
    return cfg


def control_config(scn: D3FaultsScenario) -> DeployerControlConfig:
    c = scn.control
    return DeployerControlConfig(
        boom_count=1,
        boom_length_max_m=scn.deployer.boom_length_max_m,
        initial_length_m=scn.deployer.initial_length_m,
        nominal_speed_m_s=c.nominal_speed_m_s,
        stall_current_A=c.stall_current_A,
        stall_debounce_s=c.stall_debounce_s,
        no_count_timeout_s=c.no_count_timeout_s,
        mismatch_counts=c.mismatch_counts,
        end_stop_margin_m=c.end_stop_margin_m,
    )


def default_duration_s(scn: D3FaultsScenario) -> float:
    return scn.default_duration_s()


def _fault_spec(scn: D3FaultsScenario) -> tuple[dict[str, Any], float] | None:
    f = scn.fault
    if f.kind == "none":
        return None
    if f.kind == "encoder_channel":
        return {"kind": f.kind, "reported": f.reported_direction}, f.onset_s
    return {"kind": f.kind}, 0.0 if f.kind == "encoder_dead" else f.onset_s


def _exposed(scn: D3FaultsScenario, now_s: float, drive: MotorDrive) -> bool:
    """Whether the fault can show in this cycle (module docs)."""
    f = scn.fault
    onset = 0.0 if f.kind == "encoder_dead" else f.onset_s
    if f.kind == "none" or now_s < onset or drive is MotorDrive.OFF:
        return False
    if f.kind == "encoder_channel":
        return int(drive) != (1 if f.reported_direction == "deploy" else -1)
    return True


def simulate(scn: D3FaultsScenario, duration_s: float | None = None) -> D3Run:
    """Runs the profile (or until ``duration_s`` / the scenario's duration) and returns the record."""
    from deorbit import _native

    dep = _native.Deployer(core_config(scn), seed=scn.simulation.seed)
    spec = _fault_spec(scn)
    if spec is not None:
        dep.inject_fault(*spec)
    motors = SimMotors(dep)
    ctrl = DeployerController(motors, control_config(scn))
    dt = scn.control.step_s
    scn.check_steps(duration_s, "--duration-days")
    limit = duration_s or scn.simulation.duration_s or default_duration_s(scn)
    run = D3Run(rolling_radius_m=dep.rolling_radius_m)
    names = ("t_s", "length_m", "estimate_m", "command_m", "current_A", "power_W", "counts", "direction",
             "drive")
    cols: dict[str, list[float]] = {n: [] for n in names}
    targets = list(scn.profile.lengths_m)
    hold_until: float | None = None
    now = 0.0
    ctrl.command_length_m(DEPLOYER_BOOM, targets[0])
    run.final_command_m = targets[0]
    while now < limit:
        drive = motors.drive
        if run.exposure_s is None and _exposed(scn, now, drive):
            run.exposure_s = now
        tm = motors.step(dt)
        now = tm.time_s
        run.detections.extend(ctrl.update(now))
        status = ctrl.status(DEPLOYER_BOOM)
        for name, value in zip(names, (now, tm.length_m, status.reported_length_m, status.commanded_length_m,
                                       tm.current_A, tm.power_W, tm.counts, tm.direction, int(drive)),
                               strict=True):
            cols[name].append(float(value))
        if motors.drive is not MotorDrive.OFF:
            continue
        if hold_until is None:
            hold_until = now + scn.profile.hold_s
            run.moves_done += 1
        if now < hold_until:
            continue
        if run.moves_done >= len(targets) or status.faults & ~_KEEPS_BOOM:
            break
        hold_until = None
        run.final_command_m = targets[run.moves_done]
        ctrl.command_length_m(DEPLOYER_BOOM, run.final_command_m)
    run.series = cols
    run.end_stops = len(ctrl.end_stops)
    run.motor_on_s = ctrl.motor_on_s(DEPLOYER_BOOM)
    return run


def summary_dict(scn: D3FaultsScenario, run: D3Run, compute_s: float, series_file: str | None = None) -> dict:
    """The run's summary: the detection against the injected fault, the power figures, the final lengths."""
    s = {k: np.asarray(v) for k, v in run.series.items()}
    kind = scn.fault.kind
    expected = EXPECTED_CODE.get(kind)
    onset = 0.0 if kind == "encoder_dead" else scn.fault.onset_s
    hit = next((d for d in run.detections if d.code == expected), None) if expected else None
    false = [d for d in run.detections if d is not hit]
    latency = None if hit is None or run.exposure_s is None else hit.time_s - run.exposure_s
    limit = LATENCY_LIMIT_S.get(kind)
    detected = hit is not None and latency is not None and latency <= (limit or 0.0)
    power, drive = s["power_W"], s["drive"]
    running = (drive != 0) & (np.abs(s["current_A"]) < scn.control.stall_current_A)
    stalled = (drive != 0) & ~running
    final_len = float(s["length_m"][-1]) if s["length_m"].size else scn.deployer.initial_length_m
    final_est = float(s["estimate_m"][-1]) if s["estimate_m"].size else final_len
    return {
        "kind": "d3_faults",
        "name": scn.name,
        "fault_kind": kind,
        "fault_onset_s": None if kind == "none" else onset,
        "expected_code": None if expected is None else expected.name,
        "detected": detected if expected else None,
        "detected_code": None if hit is None else hit.code.name,
        "detection_time_s": None if hit is None else hit.time_s,
        "exposure_s": run.exposure_s,
        "detection_latency_s": latency,
        "latency_from_onset_s": None if hit is None else hit.time_s - onset,
        "detector_latency_s": None if hit is None else hit.time_s - hit.symptom_since_s,
        "latency_limit_s": limit,
        "reaction": None if hit is None else hit.reaction,
        "false_detections": len(false),
        "false_detection_codes": ",".join(d.code.name for d in false),
        "passed": (not false) and (detected if expected else True),
        "moves_done": run.moves_done,
        "final_command_m": run.final_command_m,
        "final_length_m": final_len,
        "final_estimate_m": final_est,
        "final_estimate_error_m": final_est - final_len,
        "final_command_error_m": final_len - run.final_command_m,
        "end_stops": run.end_stops,
        "motor_on_s": run.motor_on_s,
        "energy_J": float(np.sum(power) * scn.control.step_s),
        "deploy_power_W_mean": float(np.mean(np.abs(power[running]))) if running.any() else None,
        "stall_power_W_max": float(np.max(np.abs(power[stalled]))) if stalled.any() else None,
        "peak_power_W": float(np.max(np.abs(power))) if power.size else 0.0,
        "rolling_radius_mm": run.rolling_radius_m * 1e3,
        "seed": scn.simulation.seed,
        "duration_s": float(s["t_s"][-1]) if s["t_s"].size else 0.0,
        "compute_s": compute_s,
        "timeseries_file": series_file,
    }


def _decimate(series: dict[str, list[float]], step_s: float, interval_s: float) -> dict[str, np.ndarray]:
    every = max(1, round(interval_s / step_s))
    return {k: np.asarray(v, dtype=float)[::every] for k, v in series.items()}


def run(
    scn: D3FaultsScenario,
    out_dir: Path,
    base_dir: str | None = None,
    fmt: str | None = None,
    plots: bool | None = None,
    progress: bool = True,
) -> dict[str, Any]:
    """The `deorbit run` job: time series, summary.json, plots; returns the summary (``simulation.duration_s``
    caps the run; the profile usually ends first). ``base_dir`` and ``progress`` are not used (no input
    files, a run takes seconds)."""
    del base_dir, progress
    t0 = time.perf_counter()
    res = simulate(scn)
    wall = time.perf_counter() - t0
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    cols = _decimate(res.series, scn.control.step_s, scn.output.sample_interval_s)
    path = write_table(out_dir / "deployer", cols, fmt or scn.output.format,
                       metadata={"scenario": scn.name, "fault": scn.fault.kind})
    summary = summary_dict(scn, res, wall, series_file=path.name)
    write_json(out_dir / "summary.json", summary)
    if scn.output.plots if plots is None else plots:
        from deorbit.sims.d3_faults.plots import deployer_plot

        deployer_plot(cols, summary, out_dir / "deployer.png", title=scn.name)
    return summary


__all__ = ["EXPECTED_CODE", "LATENCY_LIMIT_S", "D3Run", "SimMotors", "run", "simulate", "summary_dict"]
