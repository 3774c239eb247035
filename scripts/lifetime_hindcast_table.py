"""The Delfi-PQ hindcast table of docs/VALIDATION.md (issue 20, item 7), in the `as-of` and `observed` modes.

1. The re-entry epoch: no shipped file states it, so it is estimated from the last element set (2024-01-06
   11:57 UTC, mean altitude ≈ 155 km) with our own model and the observed space weather: the median of the
   runs, with their 5-95 % range as its uncertainty (printed). This makes the shortest horizons partly circular
   (the truth comes from the same model); from 10 days on, the truth's uncertainty is small beside the horizon.
2. For every horizon h, the history is cut at truth - h and predicted with only the sets before the cut, in
   both space-weather modes; the error is in days and in % of h; the window is 5-95 % of the runs.

Usage: python scripts/lifetime_hindcast_table.py [--runs N] [--workers W] [--horizons 720,365,...] [-o DIR]
Prints Markdown (commit, date, the table of each mode, the statistics) and writes DIR/hindcast_<mode>.json.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time
from datetime import UTC, datetime
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
TLE = ROOT / "data" / "tle" / "delfi-pq_51074.tle"


def _commit() -> str:
    try:
        out = subprocess.run(
            ["git", "rev-parse", "--short", "HEAD"], check=False, cwd=ROOT, capture_output=True, text=True
        )
        dirty = subprocess.run(
            ["git", "status", "--porcelain", "--untracked-files=no"],
            check=False,
            cwd=ROOT,
            capture_output=True,
            text=True,
        ).stdout.strip()
        return out.stdout.strip() + ("+dirty" if dirty else "")
    except OSError:
        return "unknown"


def main() -> int:
    from deorbit.lifetime.cli import table_text
    from deorbit.lifetime.hindcast import hindcast, parse_horizons
    from deorbit.lifetime.job import predict_lifetime
    from deorbit.lifetime.scenario import LifetimeScenario

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=40)
    ap.add_argument("--workers", type=int, default=None)
    ap.add_argument("--horizons", default="720,365,180,90,30,10,3")
    ap.add_argument("--method", default="auto")
    ap.add_argument("-o", "--out", default="out/lifetime-hindcast")
    args = ap.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    backend = {"backend": "local", "workers": args.workers, "progress": False}
    print(
        f"# Delfi-PQ hindcast — commit {_commit()}, run {datetime.now(UTC):%Y-%m-%d %H:%M} UTC, "
        f"{args.runs} runs per prediction, method {args.method}\n"
    )
    truth_scn = LifetimeScenario(
        tle=str(TLE), space_weather="observed", runs=max(args.runs, 20), seed=1, method=args.method
    )
    truth = predict_lifetime(truth_scn, backend=backend).summary
    print(
        f"Re-entry estimated from the last set ({truth['at_utc']}): {truth['reentry_utc']} "
        f"(5-95 %: {truth['reentry_utc_p05']} .. {truth['reentry_utc_p95']}; C_b {truth['ballistic_coefficient_m2_kg']:.4g} m²/kg)\n"
    )
    opts = {"runs": args.runs, "seed": 20, "method": args.method}
    for mode in ("as-of", "observed"):
        res = hindcast(
            str(TLE),
            truth["reentry_utc"],
            parse_horizons(args.horizons),
            options={**opts, "space_weather": mode},
            backend=backend,
        )
        res["truth_estimate"] = {
            k: truth[k] for k in ("at_utc", "reentry_utc", "reentry_utc_p05", "reentry_utc_p95")
        }
        (out / f"hindcast_{mode}.json").write_text(json.dumps(res, indent=2, default=str))
        print(f"## space weather `{mode}`\n")
        print(table_text(res))
        print()
    print(f"(total {time.perf_counter() - t0:.0f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
