"""Orbit campaigns (orbital lifetime Monte Carlo): the runner of one dispersed run, its input validator, and
the lifetime statistics of a campaign.

Metrics of a run:

* ``reentered``: whether the stop altitude was crossed within ``propagation.duration_days``;
* ``reentry_time_days``: when it was crossed (``None`` if it was not);
* ``lifetime_days``: the orbital lifetime, i.e. the re-entry time; ``None`` when the spacecraft did not re-enter
  within the simulated span, so the lifetime is only known to exceed ``end_time_days``;
* ``end_time_days``: the simulated span (the re-entry time, or the whole duration);
* ``final_altitude_km``, ``final_perigee_altitude_km``: geodetic altitude and osculating perigee altitude
  above the equatorial radius at the last sample;
* ``compute_s``: the propagation's wall time.

The propagation has no random element: the run seed is accepted (every runner receives one) and unused.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from deorbit.orbit import trajectory_columns
from deorbit.sims.orbit.job import simulate, summary_dict
from deorbit.sims.units import DAY_S

if TYPE_CHECKING:
    import pyarrow as pa

LIFETIME = "lifetime_days"
REENTERED = "reentered"


def run(scenario: dict[str, Any], seed: int) -> dict[str, Any]:
    """One dispersed scenario dict (+ run seed, unused) -> flat metrics (no files)."""
    from deorbit.scenario import scenario_from_dict

    del seed
    data = dict(scenario)
    data["output"] = {**data.get("output", {}), "plots": False}
    scn = scenario_from_dict(data, source="campaign run")
    res, wall = simulate(scn)
    summ = summary_dict(scn, res, trajectory_columns(res), wall)
    reentry_days = summ["reentry_time_days"]
    return {
        "reentered": summ["reentered"],
        "reentry_time_days": reentry_days,
        "lifetime_days": reentry_days if summ["reentered"] else None,
        "end_time_days": summ["final_time_s"] / DAY_S,
        "final_altitude_km": summ["final_altitude_km"],
        "final_perigee_altitude_km": summ["final_perigee_altitude_km"],
        "compute_s": wall,
    }


def validate(scenario: dict[str, Any]) -> list[str]:
    """Every dispersed orbit scenario must pass the scenario schema (ranges, types) before any run starts."""
    from deorbit.scenario import scenario_problems

    return scenario_problems(scenario, source="dispersed scenario")


def summarize_runs(
    ok_table: pa.Table, summary: dict[str, Any], deadline_days: float | None = None
) -> dict[str, Any]:
    """Runs re-entered, and the lifetime distribution of those that did; with ``deadline_days``, also the
    share of runs that re-entered within it."""
    from deorbit.campaign.summary import float_values, numeric_stats

    names = ok_table.column_names
    if REENTERED not in names or LIFETIME not in names:
        return {"note": f"metrics {REENTERED!r} and {LIFETIME!r} are missing"}
    reentered = np.array([bool(v) for v in ok_table.column(REENTERED).to_pylist()], dtype=bool)
    days = float_values(ok_table.column(LIFETIME))
    known = reentered & np.isfinite(days)
    n_ok = ok_table.num_rows
    lifetimes = days[known]
    out: dict[str, Any] = {
        "reentered": int(known.sum()),
        "share_reentered": float(known.sum() / n_ok) if n_ok else None,
        "not_reentered": int(n_ok - known.sum()),
        "max_lifetime_days": float(lifetimes.max()) if lifetimes.size else None,
        "lifetime_days": numeric_stats(lifetimes),
    }
    if deadline_days is not None:
        within = known & (days <= deadline_days)
        out["deadline_days"] = deadline_days
        out["within_deadline"] = int(within.sum())
        out["share_within_deadline"] = float(within.sum() / n_ok) if n_ok else None
    return out


__all__ = ["run", "summarize_runs", "validate"]
