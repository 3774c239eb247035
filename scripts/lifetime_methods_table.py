"""The orbit-averaged propagator against the numerical one (issue 20, docs/VALIDATION.md): lifetime difference
over 300-800 km, e up to 0.05, several ballistic coefficients.

    python scripts/lifetime_methods_table.py [--processes 2] [--out FILE]

Each case: 51.6 deg, epoch 2019-03-01 (shipped CSSI table, observed indices), re-entry at 120 km, C_b = C_d A/m
chosen so that the numerical reference stays within minutes (lifetimes of weeks to about a year). Prints (and
with --out writes) a Markdown table headed by the commit and date.
"""

from __future__ import annotations

import argparse
import subprocess
import time
from concurrent.futures import ProcessPoolExecutor
from datetime import UTC, datetime
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
EPOCH = "2019-03-01T00:00:00Z"
R_EQ_M = 6_378_137.0
# (mean altitude km, eccentricity, C_d A / m in m2/kg)
CASES = [
    (300.0, 0.001, 0.01), (300.0, 0.001, 0.03),
    (400.0, 0.001, 0.05), (400.0, 0.001, 0.15),
    (500.0, 0.001, 0.15), (500.0, 0.001, 0.5), (500.0, 0.02, 0.2),
    (600.0, 0.001, 1.0), (600.0, 0.001, 3.0), (600.0, 0.02, 1.0),
    (700.0, 0.001, 3.0), (700.0, 0.05, 1.0),
    (800.0, 0.001, 8.0), (800.0, 0.001, 25.0), (800.0, 0.05, 2.0),
]


def run_case(case: tuple[float, float, float]) -> dict:
    from deorbit import _native
    from deorbit.lifetime.propagators import predict_decay

    alt_km, e, cb = case
    r, v = _native.elements_to_state(R_EQ_M + alt_km * 1e3, e, np.radians(51.6), 0.4, 1.0, 0.2)
    out = {"alt_km": alt_km, "e": e, "cb": cb}
    for method in ("averaged", "numerical"):
        t0 = time.process_time()
        res = predict_decay(EPOCH, list(r), list(v), ballistic_coefficient_m2_kg=cb, method=method, max_years=3.0)
        out[method] = res.lifetime_days
        out[method + "_cpu_s"] = time.process_time() - t0
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--processes", type=int, default=2)
    ap.add_argument("--out", type=Path)
    args = ap.parse_args()
    with ProcessPoolExecutor(args.processes) as pool:
        rows = list(pool.map(run_case, CASES))
    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True, check=False,
                            text=True).stdout.strip()
    date = datetime.now(UTC).strftime("%Y-%m-%d")
    lines = [
        f"`python scripts/lifetime_methods_table.py`, commit {commit}, {date}.",
        "",
        "| mean alt (km) | e | C_d A/m (m²/kg) | numerical (d) | averaged (d) | difference | CPU numerical / averaged (s) |",
        "|---|---|---|---|---|---|---|",
    ]
    diffs = []
    for row in rows:
        a, n = row["averaged"], row["numerical"]
        if a is None or n is None:
            diff = "n/a (beyond 3 years)"
        else:
            d = 100.0 * (a / n - 1.0)
            diffs.append(abs(d))
            diff = f"{d:+.2f} %"
        fmt = (lambda x: "—" if x is None else f"{x:.2f}")
        lines.append(
            f"| {row['alt_km']:.0f} | {row['e']:g} | {row['cb']:g} | {fmt(n)} | {fmt(a)} | {diff} | "
            f"{row['numerical_cpu_s']:.2f} / {row['averaged_cpu_s']:.3f} |"
        )
    if diffs:
        summary = f"Largest |difference| {max(diffs):.2f} %, median {float(np.median(diffs)):.2f} % ({len(diffs)} cases)."
        lines += ["", summary]
    text = "\n".join(lines)
    print(text)
    if args.out:
        args.out.write_text(text + "\n")


if __name__ == "__main__":
    main()
