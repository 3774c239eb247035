"""Lifetime prediction benchmark (issue 20): the orbit-averaged propagator on a ~25-year lifetime (one core,
CPU time, best of `--reps`) and a batch of `--runs` 5-year predictions on `--processes` processes (wall time),
each run with its own ballistic coefficient (±10 %, seeded) as a `--runs N` campaign would.

    python benchmarks/lifetime.py [--reps 5] [--runs 1000] [--processes 2]

Prints one JSON object (figures, lifetimes, commit, date). Goals: 25-year case ≤ 0.1 s (aim 0.02 s); 1000
five-year runs ≤ 60 s on 2 cores. No peer package is measured here (see BENCHMARKS.md).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import time
from concurrent.futures import ProcessPoolExecutor
from datetime import UTC, datetime
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
EPOCH = "2024-01-01T00:00:00Z"
R_EQ_M = 6_378_137.0
# (mean altitude km, eccentricity, C_d A / m in m2/kg): 51.6 deg, shipped CSSI table (observed + predicted)
CASE_25Y = (600.0, 0.001, 0.015)
CASE_5Y = (500.0, 0.001, 0.010)


def _state(alt_km: float, e: float) -> tuple[list[float], list[float]]:
    from deorbit import _native

    r, v = _native.elements_to_state(R_EQ_M + alt_km * 1e3, e, np.radians(51.6), 0.4, 1.0, 0.2)
    return list(r), list(v)


def _predict(case: tuple[float, float, float], cb_factor: float = 1.0) -> tuple[float, float | None]:
    from deorbit.lifetime.propagators import predict_decay

    r, v = _state(case[0], case[1])
    t0 = time.process_time()
    res = predict_decay(EPOCH, r, v, ballistic_coefficient_m2_kg=case[2] * cb_factor, method="averaged")
    return time.process_time() - t0, res.lifetime_days


def _batch_worker(factors: list[float]) -> list[float | None]:
    return [_predict(CASE_5Y, f)[1] for f in factors]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--reps", type=int, default=5)
    ap.add_argument("--runs", type=int, default=1000)
    ap.add_argument("--processes", type=int, default=2)
    args = ap.parse_args()
    # first call: the shipped tables parsed, the averaged propagator's Earth-orientation nodes computed (kept for
    # the process, as in a campaign's worker); reported apart as the cold figure
    cold, _ = _predict(CASE_25Y)
    times, life25 = [], None
    for _ in range(args.reps):
        cpu, life25 = _predict(CASE_25Y)
        times.append(cpu)
    cpu5, life5 = _predict(CASE_5Y)
    rng = np.random.default_rng(20)
    factors = list(1.0 + 0.1 * rng.uniform(-1.0, 1.0, args.runs))
    chunks = [factors[i :: args.processes] for i in range(args.processes)]
    t0 = time.perf_counter()
    with ProcessPoolExecutor(args.processes) as pool:
        lifetimes = [x for part in pool.map(_batch_worker, chunks) for x in part]
    wall = time.perf_counter() - t0
    done = [x for x in lifetimes if x is not None]
    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True, check=False,
                            text=True).stdout.strip()
    print(json.dumps({
        "date": datetime.now(UTC).strftime("%Y-%m-%d %H:%M UTC"),
        "commit": commit,
        "cpus": os.cpu_count(),
        "case_25y": {"state": CASE_25Y, "lifetime_years": life25 / 365.25 if life25 else None,
                     "cpu_s_best": min(times), "cpu_s_all": times, "cpu_s_first_call": cold},
        "case_5y": {"state": CASE_5Y, "lifetime_years": life5 / 365.25 if life5 else None, "cpu_s": cpu5},
        "batch": {"runs": args.runs, "processes": args.processes, "wall_s": wall,
                  "reentered": len(done),
                  "lifetime_years_p05_p50_p95": [float(np.percentile(done, q)) / 365.25 for q in (5, 50, 95)]
                  if done else None},
    }, indent=2))


if __name__ == "__main__":
    main()
