"""P2 guidance generation beside reference propagations, measured in the same run, alternating.

    python benchmarks/p2_guidance.py [--reps 3] [--baseline DIR]

The machine is shared and its speed changes several-fold over a day, so a guidance time alone says little: this
script times, in turn and each in a fresh subprocess (CPU time, the minimum over `--reps`):

* the 14-day reference propagation of BENCHMARKS.md (`cases.REFERENCE_14D`: J2 + NRLMSISE-00, rtol 2e-11);
* the issue's yardstick, one 17-day J2 + NRLMSISE-00 propagation to 120 km (`cases.YARDSTICK_17D`: 405 km
  circular, 51.6°, C_b = 0.1095 m²/kg, F10.7 = F10.7a = 150, Ap = 4, rtol 1e-10: the guidance's first
  propagation of the shipped case, ending at 17.5 days);
* the guidance of the shipped `scenarios/p2/targeting.toml` for three targets (the core's own
  `guidance_compute_s`: the guidance alone, without the start-altitude search).

With `--baseline DIR` (the `python/` directory of another checkout whose native module is built, e.g. the
commit before a speed-up) the two propagations also run with that build, alternating with ours: the guidance is
then also given in units of the *baseline's* 17-day propagation, the yardstick the issue's target was set against
("≤ 2 s, where one 17-day propagation takes ≈ 0.3 s"). Prints one JSON object.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
TARGETS = ((30.0, 45.0), (-40.0, 120.0), (10.0, -70.0))
"""The shipped target and two others (south, west): three different solves."""
REFERENCE_TABLE_S = 0.150
"""The 14-day reference propagation's CPU time in the first table of BENCHMARKS.md (a quiet machine)."""
ISSUE_YARDSTICK_S = 0.3
"""The issue's figure for one 17-day propagation to 120 km, against which its ≤ 2 s target is set."""
ISSUE_TARGET_S = 2.0

CASE = r"""
import json, sys
sys.path.insert(0, sys.argv[1])  # benchmarks/, for cases.py
case = sys.argv[2]
if case in ("reference_14d", "yardstick_17d"):
    import cases
    out = cases.timed_propagation(cases.REFERENCE_14D if case == "reference_14d" else cases.YARDSTICK_17D)
else:
    from deorbit.scenario import load_scenario
    from deorbit.sims.p2.job import simulate, with_overrides
    root, lat, lon = sys.argv[3], float(sys.argv[4]), float(sys.argv[5])
    scn = with_overrides(load_scenario(root + "/scenarios/p2/targeting.toml"), None, lat, lon)
    res = simulate(scn, base_dir=root + "/scenarios/p2", closed_loop=False)
    s = res["summary"]
    out = {"cpu_s": s["guidance_compute_s"], "propagations": s["guidance_propagations"],
           "error_km": s["guidance_error_m"] / 1e3}
print(json.dumps(out))
"""


def run(pythonpath: str | None, *args: str) -> dict:
    env = dict(os.environ)
    if pythonpath:
        env["PYTHONPATH"] = pythonpath + os.pathsep + env.get("PYTHONPATH", "")
    out = subprocess.run([sys.executable, "-c", CASE, str(ROOT / "benchmarks"), *args], capture_output=True, text=True, check=True,
                         cwd="/tmp", env=env, timeout=900)
    return json.loads(out.stdout.strip().splitlines()[-1])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--reps", type=int, default=3)
    ap.add_argument("--baseline", help="python/ directory of another built checkout (the yardstick's build)")
    args = ap.parse_args()
    builds = {"ours": str(ROOT / "python")}
    if args.baseline:
        builds["baseline"] = str(Path(args.baseline).resolve())
    best: dict[str, dict] = {}

    def keep(key: str, res: dict) -> None:
        if key not in best or res["cpu_s"] < best[key]["cpu_s"]:
            best[key] = res

    for _ in range(args.reps):
        for name, path in builds.items():
            for case in ("reference_14d", "yardstick_17d"):
                keep(f"{name}/{case}", run(path, case))
        for lat, lon in TARGETS:
            keep(f"guidance/{lat}/{lon}", run(builds["ours"], "guidance", str(ROOT), str(lat), str(lon)))
    ref = best["ours/reference_14d"]["cpu_s"]
    yard = best["ours/yardstick_17d"]["cpu_s"]
    cases = []
    for lat, lon in TARGETS:
        g = best[f"guidance/{lat}/{lon}"]
        cases.append({"target_lat_deg": lat, "target_lon_deg": lon, "guidance_s": g["cpu_s"],
                      "propagations": g["propagations"], "error_km": g["error_km"],
                      "guidance_over_reference_14d": g["cpu_s"] / ref, "guidance_over_yardstick_17d": g["cpu_s"] / yard})
    mean_g = sum(c["guidance_s"] for c in cases) / len(cases)
    out = {
        "reference_14d_cpu_s": ref,
        "yardstick_17d_cpu_s": yard,
        "yardstick_17d_reentry_days": best["ours/yardstick_17d"]["reentry_s"] / 86400.0,
        "cases": cases,
        "guidance_s_mean": mean_g,
        "guidance_over_reference_14d_mean": mean_g / ref,
        "reference_table_s": REFERENCE_TABLE_S,
    }
    if "baseline" in builds:
        b_ref = best["baseline/reference_14d"]["cpu_s"]
        b_yard = best["baseline/yardstick_17d"]["cpu_s"]
        same = best["baseline/yardstick_17d"]["final"] == best["ours/yardstick_17d"]["final"]
        out.update({
            "baseline_reference_14d_cpu_s": b_ref,
            "baseline_yardstick_17d_cpu_s": b_yard,
            "propagation_speedup_14d": b_ref / ref,
            "propagation_speedup_17d": b_yard / yard,
            "final_states_identical": same and (
                best["baseline/reference_14d"]["final"] == best["ours/reference_14d"]["final"]),
            "guidance_over_baseline_yardstick_mean": mean_g / b_yard,
            # the issue's target (≤ 2 s where its yardstick takes 0.3 s), in its own units
            "issue_target_in_yardsticks": ISSUE_TARGET_S / ISSUE_YARDSTICK_S,
            "guidance_s_at_issue_yardstick": mean_g / b_yard * ISSUE_YARDSTICK_S,
            "guidance_s_at_reference_table_speed": mean_g / b_ref * REFERENCE_TABLE_S,
        })
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
