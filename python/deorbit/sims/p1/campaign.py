"""P1 campaigns: the runner of one dispersed run, its input validator, and the deorbit-time statistics of a
campaign (P1 §IV.B, Fig 11, result R11)."""

from __future__ import annotations

import math
import time
from typing import TYPE_CHECKING, Any

import numpy as np

from deorbit.sims.p1.job import simulate, summary_dict

if TYPE_CHECKING:
    import pyarrow as pa

DEADLINE_DAYS = 20.0
"""P1's requirement: deorbit within 20 days."""
DEORBIT_TIME = "deorbit_time_days"
DEORBITED = "deorbited"
HISTOGRAM_BIN_DAYS = 0.25


def run(scenario: dict[str, Any], seed: int) -> dict[str, Any]:
    """One dispersed scenario dict + run seed -> flat metrics (no files): the run summary's numbers."""
    from deorbit.scenario import scenario_from_dict

    data = dict(scenario)
    data["seed"] = int(seed) % (2**63)
    out = dict(data.get("output", {}))
    out["plots"] = False
    out.setdefault("sample_interval_s", 60.0)
    data["output"] = out
    scn = scenario_from_dict(data, source="campaign run")
    t0 = time.perf_counter()
    res = simulate(scn)
    summ = summary_dict(scn, res["summary"], time.perf_counter() - t0)
    return {k: v for k, v in summ.items() if k not in ("kind", "name")}


def validate(scenario: dict[str, Any]) -> list[str]:
    """Every dispersed P1 scenario must pass the scenario schema (ranges, types) before any run starts."""
    from deorbit.scenario import scenario_problems

    return scenario_problems(scenario, source="dispersed scenario")


def summarize_runs(
    ok_table: pa.Table, summary: dict[str, Any], deadline_days: float | None = None
) -> dict[str, Any]:
    """Deorbit-time distribution, maximum and share of runs deorbited within ``deadline_days`` (P1 R11)."""
    from deorbit.campaign.summary import float_values, numeric_stats

    if deadline_days is None:
        deadline_days = DEADLINE_DAYS
    names = ok_table.column_names
    if DEORBITED not in names or DEORBIT_TIME not in names:
        return {"note": f"metrics {DEORBITED!r} and {DEORBIT_TIME!r} are missing"}
    deorbited = [bool(v) for v in ok_table.column(DEORBITED).to_pylist()]
    days = float_values(ok_table.column(DEORBIT_TIME))
    reached = np.array(deorbited) & np.isfinite(days)
    within = reached & (days <= deadline_days)
    n_ok = ok_table.num_rows
    times = days[reached]
    counts, edges = np.histogram(times, bins=_day_bins(times)) if times.size else (np.array([]), np.array([]))
    return {
        "deadline_days": deadline_days,
        "deorbited": int(reached.sum()),
        "share_deorbited": float(reached.sum() / n_ok) if n_ok else None,
        "within_deadline": int(within.sum()),
        "share_within_deadline": float(within.sum() / n_ok) if n_ok else None,
        "all_runs_within_deadline": bool(
            n_ok and within.all() and summary["missing"] == 0 and summary["error"] == 0
        ),
        "max_deorbit_time_days": float(times.max()) if times.size else None,
        "deorbit_time_days": numeric_stats(times),
        "histogram": {"edges_days": [float(e) for e in edges], "counts": [int(c) for c in counts]},
    }


def _day_bins(times: np.ndarray) -> np.ndarray:
    step = HISTOGRAM_BIN_DAYS
    lo, hi = math.floor(times.min() / step) * step, math.ceil(times.max() / step) * step
    if hi <= lo:
        hi = lo + step
    return np.arange(lo, hi + step + 1e-9, step) if (hi - lo) / step <= 80 else np.linspace(lo, hi, 41)


__all__ = ["DEADLINE_DAYS", "run", "summarize_runs", "validate"]
