"""d3_faults campaigns: the runner of one dispersed run, its input validator, and the detection statistics of
a campaign per fault kind.

The dispersions (fault kind, onset time) are ordinary campaign dispersions of the scenario's fields
(scenarios/d3/faults.toml); the runner gives each run its own seed (the wheel's rolling-radius draw and the
current-sense noise). A run whose injected fault is not detected with its error code within its latency limit,
or which declares a fault that was not injected, fails: the runner raises :class:`MissedDetection` or
:class:`FalseDetection`, so the engine records the run as an error whose message names the fault kind. The
summary reads the kind back from those messages to give the detection rate per kind.
"""

from __future__ import annotations

import re
import time
from typing import TYPE_CHECKING, Any

import numpy as np

from deorbit.sims.d3_faults.job import simulate, summary_dict
from deorbit.sims.d3_faults.scenario import FAULT_KINDS

if TYPE_CHECKING:
    import pyarrow as pa

_KEPT = (
    "fault_kind", "fault_onset_s", "expected_code", "detected", "detected_code", "detection_time_s",
    "exposure_s", "detection_latency_s", "latency_from_onset_s", "detector_latency_s", "false_detections",
    "final_length_m", "final_estimate_error_m", "final_command_error_m", "end_stops", "motor_on_s", "energy_J",
    "deploy_power_W_mean", "stall_power_W_max", "peak_power_W", "rolling_radius_mm", "compute_s",
)
_FAULT_IN_MESSAGE = re.compile(r"d3 fault '(\w+)'")


class MissedDetection(RuntimeError):
    """The injected fault was not detected with its error code within its latency limit."""


class FalseDetection(RuntimeError):
    """A fault was declared that had not been injected (or a second, wrong one)."""


def run(scenario: dict[str, Any], seed: int) -> dict[str, Any]:
    """One dispersed scenario dict + run seed -> flat metrics (no files); raises on a missed or false
    detection (module docs)."""
    from deorbit.scenario import scenario_from_dict

    data = dict(scenario)
    data["simulation"] = {**data.get("simulation", {}), "seed": int(seed) % (2**63)}
    data["output"] = {**data.get("output", {}), "plots": False}
    scn = scenario_from_dict(data, source="campaign run")
    t0 = time.perf_counter()
    summ = summary_dict(scn, simulate(scn), time.perf_counter() - t0)  # type: ignore[arg-type]
    kind = summ["fault_kind"]
    where = f"d3 fault '{kind}' (onset {summ['fault_onset_s']} s)"
    if summ["detected"] is False:
        got = summ["detected_code"] or summ["false_detection_codes"] or "nothing"
        raise MissedDetection(
            f"{where}: expected {summ['expected_code']} within {summ['latency_limit_s']} s of the exposure, "
            f"got {got} (latency {summ['detection_latency_s']})"
        )
    if summ["false_detections"]:
        raise FalseDetection(f"{where}: declared {summ['false_detection_codes']} that was not injected")
    return {k: summ[k] for k in _KEPT}


def validate(scenario: dict[str, Any]) -> list[str]:
    """Every dispersed d3_faults scenario must pass the scenario schema before any run starts."""
    from deorbit.scenario import scenario_problems

    return scenario_problems(scenario, source="dispersed scenario")


def _stats(values: np.ndarray) -> dict[str, Any]:
    finite = values[np.isfinite(values)]
    if finite.size == 0:
        return {"count": 0, "mean": None, "min": None, "max": None, "p95": None}
    return {
        "count": int(finite.size),
        "mean": float(finite.mean()),
        "min": float(finite.min()),
        "max": float(finite.max()),
        "p95": float(np.percentile(finite, 95)),
    }


def summarize_runs(
    ok_table: pa.Table, summary: dict[str, Any], deadline_days: float | None = None
) -> dict[str, Any]:
    """Per fault kind: runs, detections, failed runs (missed or false detections, read from the error
    messages), the detection rate and the latency (from the exposure) of the detected runs; the fault-free
    runs' false-alarm count. ``deadline_days`` is not used. The engine lists at most 20 errors: beyond that the
    failures it does not list are counted as ``unattributed_failures``."""
    from deorbit.campaign.summary import float_values

    del deadline_days
    kinds = [str(k) for k in ok_table.column("fault_kind").to_pylist()] if ok_table.num_rows else []
    latency = float_values(ok_table.column("detection_latency_s")) if ok_table.num_rows else np.array([])
    failures: dict[str, int] = {}
    for err in summary.get("errors", []):
        m = _FAULT_IN_MESSAGE.search(str(err.get("error", "")))
        if m:
            failures[m.group(1)] = failures.get(m.group(1), 0) + 1
    per_kind: dict[str, Any] = {}
    for kind in (*FAULT_KINDS, "none"):
        mask = np.array([k == kind for k in kinds], dtype=bool)
        ok = int(mask.sum())
        failed = failures.get(kind, 0)
        if ok + failed == 0:
            continue
        entry: dict[str, Any] = {"runs": ok + failed, "failed": failed}
        if kind == "none":
            entry["false_alarms"] = failed
        else:
            entry["detected"] = ok
            entry["detection_rate"] = ok / (ok + failed)
            entry["latency_s"] = _stats(latency[mask]) if latency.size else _stats(np.array([]))
        per_kind[kind] = entry
    attributed = sum(failures.values())
    return {
        "per_fault_kind": per_kind,
        "all_detected": all(e.get("failed", 0) == 0 for e in per_kind.values())
        and summary.get("error", 0) == attributed,
        "unattributed_failures": int(summary.get("error", 0)) - attributed,
    }


__all__ = ["FalseDetection", "MissedDetection", "run", "summarize_runs", "validate"]
