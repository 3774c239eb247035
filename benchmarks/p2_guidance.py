"""P2 guidance generation beside the 14-day reference propagation, measured in the same process, alternating.

    python benchmarks/p2_guidance.py [--reps 3]

The machine is shared and its speed changes several-fold over a day, so a guidance time alone says little: this
script times, in turn, the reference propagation of BENCHMARKS.md (14 days, J2 + NRLMSISE-00, rtol 2e-11, CPU
time) and the guidance of the shipped `scenarios/p2/targeting.toml` for three targets (the core's own
`guidance_compute_s`: the guidance alone, without the start-altitude search; and the CPU time of the whole call),
`--reps` times, and keeps the minimum of each. It prints one JSON object: both figures, the guidance in units of
the reference, and what that ratio means on the machine of the reference figure at the top of BENCHMARKS.md
(`reference_table_s`).
"""

from __future__ import annotations

import argparse
import json
import math
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DAY_S = 86400.0
TARGETS = ((30.0, 45.0), (-40.0, 120.0), (10.0, -70.0))
"""The shipped target and two others (south, west): three different solves."""
REFERENCE_TABLE_S = 0.150
"""The 14-day reference propagation's CPU time in the first table of BENCHMARKS.md (a quiet machine)."""


def reference_s() -> float:
    import deorbit
    from deorbit import _native

    r, v = _native.elements_to_state(6778.137e3, 0.0, math.radians(51.6), 0.0, 0.0, 0.0)
    kw = {"gravity": "j2", "atmosphere": "nrlmsise00", "f107": 150.0, "f107a": 150.0, "ap": 4.0, "cd": 2.2,
          "area_m2": 0.05, "mass_kg": 2.6, "output_step_s": 14 * DAY_S, "rtol": 2e-11, "atol_m": 2e-5}
    t0 = time.process_time()
    deorbit.propagate("2018-01-01T00:00:00Z", r, v, 14 * DAY_S, **kw)
    return time.process_time() - t0


def guidance(lat: float, lon: float) -> dict:
    from deorbit.scenario import load_scenario
    from deorbit.sims.p2.job import simulate, with_overrides

    scn = with_overrides(load_scenario(ROOT / "scenarios" / "p2" / "targeting.toml"), None, lat, lon)
    t0 = time.process_time()
    res = simulate(scn, base_dir=str(ROOT / "scenarios" / "p2"), closed_loop=False)
    cpu = time.process_time() - t0
    s = res["summary"]
    return {"guidance_s": s["guidance_compute_s"], "call_cpu_s": cpu, "propagations": s["guidance_propagations"],
            "error_km": s["guidance_error_m"] / 1e3}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--reps", type=int, default=3)
    args = ap.parse_args()
    reference_s()  # warm the caches (coefficient tables, frames)
    refs: list[float] = []
    best: dict[tuple[float, float], dict] = {}
    for _ in range(args.reps):
        refs.append(reference_s())
        for target in TARGETS:
            g = guidance(*target)
            if target not in best or g["guidance_s"] < best[target]["guidance_s"]:
                best[target] = g
    ref = min(refs)
    cases = [{"target_lat_deg": t[0], "target_lon_deg": t[1], **g, "guidance_over_reference": g["guidance_s"] / ref}
             for t, g in best.items()]
    mean_ratio = sum(c["guidance_over_reference"] for c in cases) / len(cases)
    print(json.dumps({
        "reference_14d_cpu_s": ref,
        "reference_14d_cpu_s_all": refs,
        "cases": cases,
        "guidance_s_mean": sum(c["guidance_s"] for c in cases) / len(cases),
        "guidance_over_reference_mean": mean_ratio,
        "reference_table_s": REFERENCE_TABLE_S,
        "guidance_s_at_reference_table_speed": mean_ratio * REFERENCE_TABLE_S,
    }, indent=2))


if __name__ == "__main__":
    main()
