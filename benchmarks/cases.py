"""The reference propagations the benchmark scripts time, defined once.

`run_benchmarks.py` scans the tolerance of the 14-day case and writes the first table of BENCHMARKS.md;
`same_run.py` and `p2_guidance.py` time the cases in fresh subprocesses, possibly of another build, through
`timed_propagation` (which uses only the public `deorbit.propagate`, so an older build runs it too).
"""

from __future__ import annotations

import math
import time

DAY_S = 86400.0
EPOCH = "2018-01-01T00:00:00Z"

REFERENCE_14D = {
    # 400 km circular, 51.6°, Cd 2.2, A 0.05 m², m 2.6 kg, J2 + NRLMSISE-00 at constant indices; rtol 2e-11 is
    # the converged tolerance that run_benchmarks.py's scan finds
    "elements": [6778.137e3, 0.0, math.radians(51.6), 0.0, 0.0, 0.0],
    "span_s": 14 * DAY_S,
    "kw": {"gravity": "j2", "atmosphere": "nrlmsise00", "f107": 150.0, "f107a": 150.0, "ap": 4.0, "cd": 2.2,
           "area_m2": 0.05, "mass_kg": 2.6, "output_step_s": 14 * DAY_S, "rtol": 2e-11, "atol_m": 2e-5},
}
"""The 14-day propagation of issue 2 (elements: a m, e, i, RAAN, argument of perigee, true anomaly, rad)."""

YARDSTICK_17D = {
    # 405 km circular, 51.6°, C_b = cd·A/(2m) = 0.1095 m²/kg, the guidance's tolerance, to 120 km (17.5 d)
    "elements": [6378.137e3 + 405e3, 0.0, math.radians(51.6), 0.3, 0.0, 0.2],
    "span_s": 20 * DAY_S,
    "kw": {"gravity": "j2", "atmosphere": "nrlmsise00", "f107": 150.0, "f107a": 150.0, "ap": 4.0, "cd": 2.2,
           "area_m2": 2 * 0.1095 / 2.2, "mass_kg": 1.0, "output_step_s": 20 * DAY_S, "rtol": 1e-10,
           "atol_m": 1e-4, "stop_altitude_km": 120.0},
}
"""Issue 9's yardstick: one 17-day J2 + NRLMSISE-00 propagation to 120 km (the guidance's first propagation of
the shipped P2 case)."""


def initial_state(case: dict) -> tuple[list[float], list[float]]:
    from deorbit import _native

    return _native.elements_to_state(*case["elements"])


def timed_propagation(case: dict) -> dict:
    """CPU time of one propagation of `case` after a one-hour warm-up (tables and frames), its final state, steps
    and re-entry time."""
    import deorbit

    r, v = initial_state(case)
    deorbit.propagate(EPOCH, r, v, 3600.0, **case["kw"])
    t0 = time.process_time()
    res = deorbit.propagate(EPOCH, r, v, case["span_s"], **case["kw"])
    cpu = time.process_time() - t0
    return {"cpu_s": cpu, "final": list(res["final_state"][:6]), "steps": res["n_steps"],
            "reentry_s": res["reentry_time_s"]}
