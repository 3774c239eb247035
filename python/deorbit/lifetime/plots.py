"""The four plots of a lifetime prediction: decay (element sets, fit, prediction and its 5-95 % band), the
space weather used, the histogram of re-entry epochs, and the fit residuals."""

from __future__ import annotations

from datetime import datetime, timedelta
from pathlib import Path
from typing import Any

import numpy as np

from deorbit.lifetime.tle import utc


def _dates(at: datetime, days: np.ndarray) -> list[datetime]:
    return [at + timedelta(days=float(d)) for d in np.asarray(days, dtype=float)]


def _save(fig: Any, path: Path) -> None:
    """Lays ``fig`` out (tight) and writes it as a PNG at 110 dpi (atomically, as every plot), then closes it."""
    from deorbit.plots import save_figure

    fig.tight_layout()
    # tight_layout leaves a placeholder layout engine, for which savefig draws the whole figure once more
    # before drawing it for the file (needed only for a layout computed at draw time): the layout is done
    fig.set_layout_engine(None)
    save_figure(fig, path, dpi=110, bbox_inches=None)


def lifetime_plots(pred: Any, out_dir: Path) -> list[str]:
    """Writes decay.png, space_weather.png, reentry_histogram.png and, where the ballistic coefficient was fitted
    to the element sets, fit_residuals.png; returns their names."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    at = utc(pred.summary["at_utc"])
    title = pred.summary.get("object_name") or pred.summary.get("object_id") or pred.summary.get("name")
    names = []

    fig, ax = plt.subplots(figsize=(9, 5))
    fit = pred.fit
    if fit is not None and fit.t_days.size:
        used = fit.used
        ax.plot(
            _dates(at, fit.t_days[used]),
            fit.observed_km[used],
            ".",
            ms=3,
            color="k",
            label="element sets (ā − R_E)",
        )
        if (~used).any():
            ax.plot(
                _dates(at, fit.t_days[~used]), fit.observed_km[~used], "x", color="r", label="rejected sets"
            )
        if fit.method == "decay fit":
            ax.plot(
                _dates(at, fit.t_days[used]), fit.model_km[used], "-", color="tab:blue", label="fitted model"
            )
    nom = pred.nominal
    ax.plot(
        _dates(at, nom.t_days), nom.mean_altitude_km, "-", color="tab:orange", label="prediction (nominal)"
    )
    if pred.band is not None:
        lo, hi = pred.band
        for res, style in ((lo, "--"), (hi, "--")):
            ax.plot(_dates(at, res.t_days), res.mean_altitude_km, style, color="tab:orange", lw=0.8)
        grid = np.linspace(0.0, max(float(lo.t_days[-1]), float(hi.t_days[-1])), 400)
        y_lo = np.interp(grid, lo.t_days, lo.mean_altitude_km)  # after its re-entry: its last altitude
        y_hi = np.interp(grid, hi.t_days, hi.mean_altitude_km)
        ax.fill_between(
            _dates(at, grid),
            np.fmin(y_lo, y_hi),
            np.fmax(y_lo, y_hi),
            color="tab:orange",
            alpha=0.2,
            label="5–95 % runs",
        )
    s = pred.summary
    for key, style in (("reentry_utc", "-"), ("reentry_utc_p05", ":"), ("reentry_utc_p95", ":")):
        if s.get(key):
            ax.axvline(utc(s[key]), color="tab:red", ls=style, lw=1)
    ax.axvline(at, color="grey", lw=0.8)
    ax.set_ylabel("mean altitude [km]")
    ax.set_title(f"{title}: decay, prediction at {s['at_utc'][:16]}")
    ax.legend(fontsize=8)
    fig.autofmt_xdate()
    _save(fig, out_dir / "decay.png")
    names.append("decay.png")

    fig, (a1, a2) = plt.subplots(2, 1, figsize=(9, 6), sharex=True)
    try:
        from deorbit.lifetime.space_weather import plot_space_weather

        plot_space_weather(pred.source, a1, a2)
    except Exception as exc:  # noqa: BLE001 (a plot must not lose the prediction)
        a1.text(0.5, 0.5, f"no space-weather series: {exc}", transform=a1.transAxes, ha="center")
    last = max(
        [
            float(x)
            for x in (s.get("lifetime_days_p95"), s.get("lifetime_days"), nom.t_days[-1])
            if x is not None
        ]
    )
    a2.set_xlim(at - timedelta(days=max(60.0, 0.3 * last)), at + timedelta(days=1.1 * last + 5.0))
    a1.set_title(f"space weather: {pred.source.label}", fontsize=8, wrap=True)
    _save(fig, out_dir / "space_weather.png")
    names.append("space_weather.png")

    fig, ax = plt.subplots(figsize=(8, 4.5))
    days = np.array(
        [
            r["lifetime_days"]
            for r in pred.runs
            if r.get("status") == "ok" and r.get("lifetime_days") is not None
        ]
    )
    if days.size:
        ax.hist(_dates(at, days), bins=min(40, max(5, days.size // 3)), color="tab:blue", alpha=0.8)
        for key in ("reentry_utc_p05", "reentry_utc", "reentry_utc_p95"):
            if s.get(key):
                ax.axvline(utc(s[key]), color="tab:red", ls="-" if key == "reentry_utc" else ":")
        import matplotlib.dates as mdates

        # hours or decades apart: at most 7 ticks, labelled without repeating the year on each
        locator = mdates.AutoDateLocator(maxticks=7)
        ax.xaxis.set_major_locator(locator)
        ax.xaxis.set_major_formatter(mdates.ConciseDateFormatter(locator))
    else:
        ax.text(0.5, 0.5, "no runs re-entered (or --runs 1)", transform=ax.transAxes, ha="center")
    ax.set_xlabel("re-entry epoch (UTC)")
    ax.set_ylabel("runs")
    ax.set_title(f"{title}: re-entry epochs of {s['runs']} runs (median, 5 %, 95 %)")
    _save(fig, out_dir / "reentry_histogram.png")
    names.append("reentry_histogram.png")

    if fit is None or not fit.t_days.size or fit.method != "decay fit":
        return names  # no fit (elements given, or a single element set): no residuals to draw
    fig, ax = plt.subplots(figsize=(8, 4.5))
    res = (fit.observed_km - fit.model_km) * 1e3
    ax.plot(fit.t_days[fit.used], res[fit.used], ".", color="k", label=f"used (rms {fit.rms_km * 1e3:.0f} m)")
    if (~fit.used).any():
        ax.plot(fit.t_days[~fit.used], res[~fit.used], "x", color="r", label="rejected")
    ax.axhline(0, color="grey", lw=0.8)
    ax.legend(fontsize=8)
    ax.set_xlabel("days before the prediction epoch")
    ax.set_ylabel("ā observed − fitted [m]")
    ax.set_title(f"{title}: fit residuals, C_b = {fit.ballistic_coefficient_m2_kg:.4g} ± {fit.sigma_m2_kg:.2g} m²/kg")
    _save(fig, out_dir / "fit_residuals.png")
    names.append("fit_residuals.png")
    return names


__all__ = ["lifetime_plots"]
