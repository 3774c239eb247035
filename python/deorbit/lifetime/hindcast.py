"""Hindcasts: a tracking history cut at horizons before a known re-entry, each cut predicted with only what was
known then (the sets before the cut; the space weather of the chosen mode), and the errors tabulated.

For a horizon of h days the cut is at ``reentry - h``; the true remaining lifetime is h. The row holds the
median prediction's error in days and in % of h, whether the 5-95 % window of the runs held the truth, and the
window's half-width. A horizon before the first element set is a row saying so, not an error.
"""

from __future__ import annotations

import math
import sys
import time
from datetime import datetime, timedelta
from pathlib import Path
from typing import Any

import numpy as np

from deorbit.errors import InputError
from deorbit.lifetime.tle import TrackingDataError, iso, read_tracking, utc

HINDCAST_COLUMNS = (
    "horizon_days",
    "at_utc",
    "status",
    "predicted_reentry_utc",
    "predicted_lifetime_days",
    "error_days",
    "error_pct",
    "p05_days",
    "p95_days",
    "window_holds_truth",
    "half_width_days",
    "half_width_pct",
    "ballistic_coefficient_m2_kg",
    "ballistic_coefficient_sigma_m2_kg",
    "fit_sets_used",
    "fit_sets_rejected",
    "fit_span_days",
    "method",
    "compute_s",
)


MAX_HORIZONS = 100
"""The most horizons one hindcast takes (each is a prediction of its own, with its fit and runs)."""
MIN_HORIZON_DAYS = 0.01
"""The shortest horizon (about a quarter of an hour): the errors are given in % of it."""
MAX_HORIZON_DAYS = 36525.0


def parse_horizons(text: str, flag: str = "--horizons-days") -> list[float]:
    """``"720,365,3"`` -> [720.0, 365.0, 3.0]: at most MAX_HORIZONS different numbers of days, each from
    MIN_HORIZON_DAYS to MAX_HORIZON_DAYS."""
    parts = str(text).split(",")
    if len(parts) > MAX_HORIZONS:
        raise InputError(f"invalid {flag}: {len(parts)} horizons given; at most {MAX_HORIZONS} are allowed")
    out: list[float] = []
    for part in parts:
        try:
            value = float(part)
        except ValueError:
            shown = text if len(text) <= 60 else text[:57] + "..."
            raise InputError(
                f"invalid {flag} {shown!r}: expected numbers of days separated by commas, e.g. 30,10,3"
            ) from None
        if not (math.isfinite(value) and MIN_HORIZON_DAYS <= value <= MAX_HORIZON_DAYS):
            raise InputError(
                f"invalid {flag} {part.strip()!r}: each horizon must be from {MIN_HORIZON_DAYS:g} to "
                f"{MAX_HORIZON_DAYS:g} days"
            )
        if value in out:
            raise InputError(f"invalid {flag}: the horizon {value:g} days is given twice")
        out.append(value)
    return out


def hindcast(
    tle: str,
    reentry_utc: str | datetime,
    horizons_days: list[float],
    *,
    options: dict[str, Any] | None = None,
    out_dir: str | Path | None = None,
    backend: dict[str, Any] | None = None,
) -> dict[str, Any]:
    """Predicts from every cut; returns ``{"rows": [...], "stats": {...}, ...}``. ``options`` are further
    fields of the lifetime scenario (space_weather, runs, seed, method, mass_kg, area_m2, cd, ...); ``backend``
    the runs' campaign backend (keyword arguments of :func:`deorbit.campaign.run_campaign`)."""
    from deorbit.lifetime.job import predict_lifetime, write_outputs
    from deorbit.lifetime.scenario import LifetimeScenario, utc_text

    t0 = time.perf_counter()
    try:
        truth = utc(utc_text(reentry_utc) if isinstance(reentry_utc, str) else reentry_utc)
    except ValueError as exc:
        raise InputError(f"invalid --reentry-utc: {exc}") from None
    if isinstance(horizons_days, (str, bytes)) or not all(
        isinstance(h, (int, float)) and not isinstance(h, bool) for h in horizons_days
    ):
        raise InputError(f"invalid horizons_days: expected a list of numbers of days, got {horizons_days!r}")
    horizons_days = parse_horizons(",".join(repr(float(h)) for h in horizons_days), "horizons_days")
    hist = read_tracking(tle, "--tle")
    if truth <= hist.sets[0].epoch_utc:
        raise InputError(
            f"--reentry-utc {iso(truth)} is not after the first element set ({iso(hist.sets[0].epoch_utc)})"
        )
    rows = []
    opts = dict(options or {})
    progress = (backend or {}).get("progress", True)
    for h in horizons_days:
        at = truth - timedelta(days=h)
        row: dict[str, Any] = dict.fromkeys(HINDCAST_COLUMNS)
        row.update(horizon_days=h, at_utc=iso(at))
        try:
            hist.up_to(at)
        except TrackingDataError as exc:
            row["status"] = f"no element set at or before the cut ({exc})"
            rows.append(row)
            continue
        if progress:
            print(f"hindcast: {h:g} days before re-entry (cut at {iso(at)})", file=sys.stderr)
        scn = LifetimeScenario(tle=tle, at=iso(at), name=f"hindcast {h:g} d", **opts)
        sub = None if out_dir is None else Path(out_dir) / f"h{h:g}d"
        pred = predict_lifetime(scn, runs_dir=None if sub is None else sub / "runs", backend=backend)
        if sub is not None:
            write_outputs(pred, sub, plots=False)
        s = pred.summary
        life = s["lifetime_days"]
        p05, p95 = s["lifetime_days_p05"], s["lifetime_days_p95"]
        row.update(
            status="ok",
            predicted_reentry_utc=s["reentry_utc"],
            predicted_lifetime_days=life,
            error_days=None if life is None else life - h,
            error_pct=None if life is None else 100.0 * (life - h) / h,
            p05_days=p05,
            p95_days=p95,
            window_holds_truth=None
            if p05 is None
            else bool(p05 <= h <= (p95 if p95 is not None else math.inf)),
            half_width_days=None if p05 is None or p95 is None else 0.5 * (p95 - p05),
            ballistic_coefficient_m2_kg=s["ballistic_coefficient_m2_kg"],
            ballistic_coefficient_sigma_m2_kg=s["ballistic_coefficient_sigma_m2_kg"],
            fit_sets_used=s["fit_sets_used"],
            fit_sets_rejected=s["fit_sets_rejected"],
            fit_span_days=s["fit_span_days"],
            method=s["method"],
            compute_s=s["compute_s"],
        )
        if row["half_width_days"] is not None:
            row["half_width_pct"] = 100.0 * row["half_width_days"] / h
        rows.append(row)
    return {
        "tracking_file": tle,
        "object_id": hist.object_id,
        "reentry_utc": iso(truth),
        "space_weather": opts.get("space_weather", "as-of"),
        "runs": opts.get("runs", 100),
        "rows": rows,
        "stats": hindcast_stats(rows),
        "compute_s": time.perf_counter() - t0,
    }


def hindcast_stats(rows: list[dict[str, Any]]) -> dict[str, Any]:
    """Median |error| (% of the remaining lifetime), the share of windows holding the truth, the median
    half-width (%), over the rows that have a prediction."""
    ok = [r for r in rows if r["status"] == "ok" and r["error_pct"] is not None]
    err = np.array([abs(r["error_pct"]) for r in ok])
    held = [r["window_holds_truth"] for r in ok if r["window_holds_truth"] is not None]
    half = np.array([r["half_width_pct"] for r in ok if r["half_width_pct"] is not None])
    return {
        "predictions": len(ok),
        "median_abs_error_pct": float(np.median(err)) if err.size else None,
        "share_window_holds_truth": float(np.mean(held)) if held else None,
        "median_half_width_pct": float(np.median(half)) if half.size else None,
    }


__all__ = ["HINDCAST_COLUMNS", "hindcast", "hindcast_stats", "parse_horizons"]
