"""P2 campaigns: the runner of one dispersed run, its input validator, the statistics of a campaign (Omar &
Bevilacqua 2019, Monte Carlo results and Fig 8) and its Fig 8 histograms.

The dispersions themselves (epoch, RAAN, argument of latitude, lifetime, target, density-error phases) are
ordinary campaign dispersions of the scenario's fields (scenarios/p2/montecarlo*.toml); the runner gives
each run its own GPS noise seed.
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from deorbit.sims.p2.job import simulate, summary_dict

if TYPE_CHECKING:
    import pyarrow as pa

GUIDANCE_ERROR = "guidance_error_km"
TRACKING_ERROR = "tracking_error_km_at_120km"
MAX_POSITION_ERROR = "max_position_error_km"
MOTOR_ON = "motor_on_fraction"
GUIDANCE_GOAL_KM = 25.0
"""The guidance's stop threshold in the paper: a de-orbit point within 25 km of the target."""
TRACKING_GOAL_KM = 7.0
"""The paper's reported final tracking accuracy at 120 km (a few km): share of runs below 7 km."""
MAX_POSITION_GOAL_KM = 100.0
"""Runs whose largest position error against the guidance stays below this never lost the reference."""
FIG08_FILE = "fig08_histograms.png"
_DROPPED = ("kind", "name", "epoch", "method", "knowledge", "density_error")


def run(scenario: dict[str, Any], seed: int) -> dict[str, Any]:
    """One dispersed scenario dict + run seed -> flat metrics (no files): the run summary's numbers; the run
    seed drives the GPS noise."""
    from deorbit.scenario import scenario_from_dict

    data = dict(scenario)
    sim = dict(data.get("simulation", {}))
    sim["seed"] = int(seed) % (2**63)
    data["simulation"] = sim
    out = dict(data.get("output", {}))
    out["plots"] = False
    data["output"] = out
    scn = scenario_from_dict(data, source="campaign run")
    t0 = time.perf_counter()
    res = simulate(scn)
    summ = summary_dict(scn, res["summary"], time.perf_counter() - t0)
    return {k: v for k, v in summ.items() if k not in _DROPPED}


def validate(scenario: dict[str, Any]) -> list[str]:
    """Every dispersed P2 scenario must pass the scenario schema (ranges, reachable target) before any run
    starts."""
    from deorbit.scenario import scenario_problems

    return scenario_problems(scenario, source="dispersed scenario")


def _values(table: pa.Table, name: str) -> np.ndarray:
    from deorbit.campaign.summary import float_values

    if name not in table.column_names:
        return np.array([], dtype=float)
    return float_values(table.column(name))


def _share_below(values: np.ndarray, limit: float, n_ok: int) -> float | None:
    finite = values[np.isfinite(values)]
    return float(np.count_nonzero(finite < limit) / n_ok) if n_ok else None


def _stats(values: np.ndarray) -> dict[str, Any]:
    finite = values[np.isfinite(values)]
    if finite.size == 0:
        return {"count": 0, "mean": None, "std": None, "max": None}
    return {
        "count": int(finite.size),
        "mean": float(finite.mean()),
        "std": float(finite.std(ddof=1)) if finite.size > 1 else 0.0,
        "max": float(finite.max()),
    }


def summarize_runs(
    ok_table: pa.Table, summary: dict[str, Any], deadline_days: float | None = None
) -> dict[str, Any]:
    """Guidance and tracking errors of the successful runs: mean, std, max, the share of runs within the
    paper's goals (guidance < 25 km, tracking at 120 km < 7 km, never more than 100 km off the guidance),
    the mean motor-on fraction. ``deadline_days`` is not used (P2 has no deadline). A share counts every
    successful run, so a run without a value (no re-entry) counts as missing the goal."""
    n_ok = ok_table.num_rows
    guidance = _values(ok_table, GUIDANCE_ERROR)
    tracking = _values(ok_table, TRACKING_ERROR)
    max_pos = _values(ok_table, MAX_POSITION_ERROR)
    motor = _values(ok_table, MOTOR_ON)
    deorbited = (
        [bool(v) for v in ok_table.column("deorbited").to_pylist()]
        if "deorbited" in ok_table.column_names
        else []
    )
    motor = motor[np.isfinite(motor)]
    return {
        "runs_ok": n_ok,
        "deorbited": int(sum(deorbited)),
        GUIDANCE_ERROR: _stats(guidance),
        f"share_guidance_error_below_{GUIDANCE_GOAL_KM:g}km": _share_below(guidance, GUIDANCE_GOAL_KM, n_ok),
        TRACKING_ERROR: _stats(tracking),
        f"share_tracking_error_below_{TRACKING_GOAL_KM:g}km": _share_below(tracking, TRACKING_GOAL_KM, n_ok),
        "motor_on_fraction_mean": float(motor.mean()) if motor.size else None,
        f"share_max_position_error_below_{MAX_POSITION_GOAL_KM:g}km": _share_below(
            max_pos, MAX_POSITION_GOAL_KM, n_ok
        ),
    }


def plot_fig08(out_dir: str | Path, title: str = "") -> Path:
    """Draws the Fig 8 histograms (guidance error, tracking error at 120 km) of a campaign directory's
    successful runs into ``fig08_histograms.png`` there; returns its path."""
    import pyarrow as pa

    from deorbit.campaign.store import load_results
    from deorbit.sims.p2.plots import fig08_histograms

    table = load_results(out_dir)
    if table.num_rows:
        ok = pa.array([s == "ok" for s in table.column("status").to_pylist()], type=pa.bool_())
        table = table.filter(ok)
    return fig08_histograms(
        _values(table, GUIDANCE_ERROR), _values(table, TRACKING_ERROR), Path(out_dir) / FIG08_FILE, title
    )


def campaign_figures(out_dir: str | Path) -> dict[str, str]:
    """The kind's figures of `deorbit campaign summary` (the ``campaign_figures`` hook): Fig 8."""
    return {"fig08_file": str(plot_fig08(out_dir))}


__all__ = ["FIG08_FILE", "campaign_figures", "plot_fig08", "run", "summarize_runs", "validate"]
