"""How well the C_b fitted before a cut predicts the C_b of the decay after it, on one tracking history.

The `observed` hindcast error is, almost exactly, the change of the effective C_b (C_d A/m times NRLMSISE-00's
density error) between the fit window and the predicted decay (docs/VALIDATION.md, "Where the `observed` 6.9 %
comes from"). This measures that change on a long history that no hindcast scores (default Delfi-n3Xt, 10
years): for cuts every STEP days it fits C_b over the SPAN days before the cut (the default window's length)
and over the H days after it, for each horizon H, and prints the median and rms of log(C_b after / C_b before)
by horizon. It also regresses log C_b of the before-windows on a cubic trend in time plus cos ω and sin ω
(ω: the element sets' argument of perigee at the window's middle) and prints the amplitude of the ω term: a
model that misplaces the perigee height through the apsidal cycle (J2 without J3) shows up there.

Usage: python scripts/lifetime_cb_persistence.py [--tle FILE] [--span 60] [--step 30]
                                                 [--horizons 90,180,365,720] [-o FILE.json]
(≈ 4 min for Delfi-n3Xt on one core.)
"""

from __future__ import annotations

import argparse
import json
import math
import time
from datetime import timedelta
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--tle", default=str(ROOT / "data" / "tle" / "delfi-n3xt_39428.tle"))
    ap.add_argument("--span", type=float, default=60.0)
    ap.add_argument("--step", type=float, default=30.0)
    ap.add_argument("--horizons", default="90,180,365,720")
    ap.add_argument("-o", "--output", default=None)
    args = ap.parse_args()
    horizons = [int(h) for h in args.horizons.split(",") if h]

    from deorbit.lifetime.fit import fit_ballistic_coefficient
    from deorbit.lifetime.space_weather import space_weather_source
    from deorbit.lifetime.tle import iso, read_tracking

    hist = read_tracking(args.tle)
    first, last = hist.sets[0].epoch_utc, hist.latest().epoch_utc
    epochs = np.array([s.epoch_utc.timestamp() for s in hist.sets])
    argp = np.array([float(s.satrec.argpo) for s in hist.sets])  # type: ignore[attr-defined]

    def fit(end, span: float) -> float:
        table = space_weather_source("observed", end, horizon_years=1.0).table_path(None)
        f = fit_ballistic_coefficient(hist, end, space_weather_file=table, span_days=span, propagator="averaged")
        return f.ballistic_coefficient_m2_kg

    before: list[dict] = []
    after: list[dict] = []
    t0 = time.perf_counter()
    end = first + timedelta(days=args.span)
    while end <= last:
        mid = (end - timedelta(days=args.span / 2)).timestamp()
        w = float(argp[int(np.argmin(np.abs(epochs - mid)))])
        before.append({"cut_utc": iso(end), "cb": fit(end, args.span), "argp_mid_rad": w})
        for h in horizons:
            stop = end + timedelta(days=h)
            if stop <= last:
                after.append({"cut_utc": iso(end), "horizon_days": h, "cb": fit(stop, float(h))})
        print(f"{iso(end)}  C_b {before[-1]['cb']:.5f}  ({time.perf_counter() - t0:.0f} s)", flush=True)
        end += timedelta(days=args.step)

    x = np.log([b["cb"] for b in before])
    w = np.array([b["argp_mid_rad"] for b in before])
    tt = np.arange(len(x), dtype=float)
    trend = np.c_[np.ones_like(x), tt, tt**2, tt**3]
    full = np.c_[trend, np.cos(w), np.sin(w)]
    c, *_ = np.linalg.lstsq(full, x, rcond=None)
    c0, *_ = np.linalg.lstsq(trend, x, rcond=None)
    amp = float(np.hypot(c[4], c[5]))
    lag = max(1, round(args.span / args.step))  # the next window that does not overlap
    neighbours = float(np.median(np.abs(x[lag:] - x[:-lag]))) if len(x) > lag else float("nan")
    summary = {
        "windows": len(x),
        "argp_term_amplitude": amp,
        "argp_term_phase_deg": math.degrees(math.atan2(c[5], c[4])),
        "rms_about_trend": float(np.std(x - trend @ c0)),
        "rms_about_trend_and_argp": float(np.std(x - full @ c)),
        "neighbour_change_median": neighbours,
        "by_horizon": {},
    }
    print(
        f"{len(x)} windows of {args.span:g} days: the cos/sin ω term has amplitude {100 * amp:.1f} % "
        f"(phase {summary['argp_term_phase_deg']:.0f}°); rms about a cubic trend "
        f"{100 * summary['rms_about_trend']:.1f} %, {100 * summary['rms_about_trend_and_argp']:.1f} % with it; "
        f"neighbouring windows that do not overlap differ by {100 * neighbours:.1f} % (median)"
    )
    index = {b["cut_utc"]: k for k, b in enumerate(before)}
    print("horizon [d] | cuts | median |log(after/before)| | rms | mean")
    for h in horizons:
        d = np.array([math.log(a["cb"]) - x[index[a["cut_utc"]]] for a in after if a["horizon_days"] == h])
        if d.size == 0:
            continue
        row = {"cuts": int(d.size), "median_abs": float(np.median(np.abs(d))), "rms": float(np.sqrt(np.mean(d**2))),
               "mean": float(np.mean(d))}
        summary["by_horizon"][str(h)] = row
        print(f"{h} | {row['cuts']} | {100 * row['median_abs']:.1f} % | {100 * row['rms']:.1f} % | "
              f"{100 * row['mean']:+.1f} %")
    if args.output:
        Path(args.output).write_text(json.dumps({"before": before, "after": after, "summary": summary}, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
