"""Same-run comparison of two builds of deorbit on the two reference cases: the 14-day J2 + NRLMSISE-00
propagation (rtol 2e-11, the converged tolerance of BENCHMARKS.md) and the 20-day P1 electrospray run.

    python benchmarks/same_run.py --other /path/to/other/venv/bin/python [--reps 5] [--p1-days 20]

Each case runs in a fresh subprocess of each interpreter, alternating, `--reps` times; the figure is the
minimum CPU time (the machine is shared and noisy). Prints one JSON object with both builds' figures, their
ratio and the final states (which must agree).
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

CASE = r"""
import json, sys, time
sys.path.insert(0, sys.argv[1])  # benchmarks/, for cases.py
case = sys.argv[2]
if case == "propagation":
    import cases
    out = cases.timed_propagation(cases.REFERENCE_14D)
else:
    from deorbit.scenario import load_scenario
    import deorbit.p1 as p1
    scn = load_scenario(sys.argv[3])
    days = float(sys.argv[4])
    scn = scn.model_copy(update={"simulation": scn.simulation.model_copy(update={"duration_days": days})})
    t0 = time.process_time()
    s = p1.simulate(scn)["summary"]
    cpu = time.process_time() - t0
    out = {"cpu_s": cpu, "final": [s["final_perigee_altitude_m"], s["final_altitude_m"]],
           "steps": s["steps"]}
print(json.dumps(out))
"""


def run(python: str, *args: str) -> dict:
    out = subprocess.run(
        [python, "-c", CASE, str(ROOT / "benchmarks"), *args], capture_output=True, text=True, check=True, cwd="/tmp", timeout=600
    )
    return json.loads(out.stdout.strip().splitlines()[-1])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--other", required=True, help="interpreter of the other build")
    ap.add_argument("--reps", type=int, default=5)
    ap.add_argument("--p1-days", type=float, default=20.0)
    a = ap.parse_args()
    scenario = str(ROOT / "scenarios/p1/electrospray.toml")
    builds = {"this": sys.executable, "other": a.other}
    cases = {"propagation_14d": ("propagation",), "p1": ("p1", scenario, str(a.p1_days))}
    res: dict = {}
    for name, args in cases.items():
        runs: dict[str, list] = {b: [] for b in builds}
        for _ in range(a.reps):
            for b, py in builds.items():
                runs[b].append(run(py, *args))
        row = {}
        for b in builds:
            row[b] = {"cpu_s_min": min(r["cpu_s"] for r in runs[b]), "final": runs[b][0]["final"],
                      "steps": runs[b][0]["steps"]}
        row["ratio_this_over_other"] = row["this"]["cpu_s_min"] / row["other"]["cpu_s_min"]
        res[name] = row
        print(name, json.dumps(row), flush=True)
    print(json.dumps(res, indent=2))


if __name__ == "__main__":
    main()
