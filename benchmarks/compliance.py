"""From a TLE file to the disposal verdict in one command: prints figures (nothing is asserted).

    python benchmarks/compliance.py [--tle data/tle/delfi-n3xt_39428.tle] [--runs 1000] [--workers 2]
                                    [--method averaged] [--repeat 1]

Runs, as a user would, the whole command in a fresh process:

    deorbit compliance --tle FILE --runs N --method averaged --workers W -o DIR --json --quiet

(the C_b fit to the element sets, the as-of space weather, the N dispersed runs through the campaign
engine, the verdicts of the three rules, RDM, OEM, CZML, the plots with the footprint map and the HTML
report) and prints the wall time of each repetition, the lifetime figures and the verdicts, and the files
written. The goal of issue 21 is <= 10 s for 1000 runs of the averaged propagator on 2 cores.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DEFAULT_TLE = ROOT / "data" / "tle" / "delfi-n3xt_39428.tle"
GOAL_S = 10.0


def _days(x: float | None) -> str:
    return "none" if x is None else f"{x:.1f}"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--tle", default=str(DEFAULT_TLE))
    ap.add_argument("--at", help="prediction epoch (default: the last element set's)")
    ap.add_argument("--runs", type=int, default=1000)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--method", default="averaged")
    ap.add_argument("--repeat", type=int, default=1)
    args = ap.parse_args()
    walls = []
    for k in range(args.repeat):
        with tempfile.TemporaryDirectory(prefix="deorbit-bench-") as tmp:
            out = Path(tmp) / "out"
            cmd = [sys.executable, "-m", "deorbit.cli", "compliance", "--tle", args.tle, "--runs", str(args.runs),
                   "--method", args.method, "--workers", str(args.workers), "-o", str(out), "--json", "--quiet"]
            if args.at:
                cmd += ["--at", args.at]
            t0 = time.perf_counter()
            p = subprocess.run(cmd, capture_output=True, text=True, check=False, env=dict(os.environ))
            wall = time.perf_counter() - t0
            if p.returncode != 0:
                print(p.stderr, file=sys.stderr)
                return p.returncode
            walls.append(wall)
            s = json.loads(p.stdout)
            files = sorted(f.name for f in out.iterdir())
            print(f"run {k + 1}: {wall:.2f} s wall (compute_s in the summary {s['compute_s']:.2f} s)")
    print(f"object {s.get('object_name') or s.get('object_id')}, prediction at {s['at_utc']}, method {s['method']}, "
          f"{s['runs']} runs, C_b {s['ballistic_coefficient_m2_kg']:.4g} m2/kg")
    print(f"lifetime {s['lifetime']} (5-95 %: {_days(s['lifetime_days_p05'])} .. {_days(s['lifetime_days_p95'])} days)")
    for r in s["rules"]:
        print(f"  {r['name']:<22} P = {r['probability']:.3f} (needs {r['required_probability']:g}) "
              f"{'COMPLIANT' if r['compliant'] else 'NOT COMPLIANT'}, margin {_days(r['margin_days'])}")
    print("files:", ", ".join(files))
    best = min(walls)
    print(f"best of {len(walls)}: {best:.2f} s (goal <= {GOAL_S:g} s: {'met' if best <= GOAL_S else 'NOT met'}); "
          f"{os.cpu_count()} CPUs seen, --workers {args.workers}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
