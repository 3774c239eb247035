"""Skill of the as-of space-weather forecast on past solar cycles (docs/VALIDATION.md#space-weather-forecast-skill).

Run: ``python scripts/solar_cycle_skill.py [-o FILE.md]`` (≈ 1 min on one core). It reads the shipped
observed table (data/space_weather/SpaceWeather-All-v1.2.txt) and prints markdown tables:

1. the 13-month smoothed F10.7 forecast (deorbit.lifetime.solar_cycle) against what followed, by lead:
   * ``as-of``: at every 6th month from 1979 on the history is cut there; the minima, the analogue
     library, the amplitude scale and the calibration of the band all come from the cut history — exactly
     what a prediction at that date would have had;
   * ``leave-one-out``: each of cycles 20–24 in turn is forecast from the other four (its own months are
     never looked at, also not by the calibration);
   median absolute error of the median (sfu and % of the truth), of persistence (the last 12 monthly
   means), coverage of the 5–95 % band and its median half-width; the same errors for the 13-month
   smoothed Ap (the members' Ap is their analogue's: its climatology by cycle phase);
2. the as-of figures per target cycle;
3. the daily F10.7 and Ap of the first weeks (persistence + 27-day recurrence on the cycle level) against
   persistence of the last observed day, at leads of 1 day to a year.

``--plot FILE.png`` also draws the as-of forecasts made at the start of 2001, 2011, 2016 and 2022 (median
and 5–95 % band, ten years ahead) over the observed monthly means and their 13-month smoothed level.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
from deorbit.lifetime import cssi
from deorbit.lifetime import solar_cycle as sc
from deorbit.lifetime.space_weather import shipped_rows

LEADS_MONTHS = (6, 12, 24, 36, 60, 120)
CYCLE_NAMES = {1964: 20, 1976: 21, 1986: 22, 1996: 23, 2008: 24, 2019: 25}
DAILY_LEADS = (1, 3, 7, 14, 27, 45, 90, 180, 365)


def _history():
    rows = shipped_rows()
    obs = rows.rows("OBSERVED")
    return int(rows.mjd[obs[0]]), rows.values[obs, 30], rows.values[obs, 22]


def _lead_table(records: list[dict]) -> list[str]:
    out = [
        (
            "| lead (months) | n | median abs. error (sfu) | (% of truth) | persistence (sfu) | 5–95 % coverage "
            "| half-width (sfu) | Ap error | Ap persistence |"
        ),
        "|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for lead in LEADS_MONTHS:
        s = sc.skill_summary(records, lead)
        if s["n"]:
            out.append(
                f"| {lead} | {s['n']} | {s['median_abs_err_sfu']:.1f} | {s['median_abs_err_pct']:.1f} | "
                f"{s['persistence_abs_err_sfu']:.1f} | {s['coverage']:.2f} | {s['half_width_sfu']:.1f} | "
                f"{s['ap_median_abs_err']:.1f} | {s['ap_persistence_abs_err']:.1f} |"
            )
    return out


def _cycle_table(records: list[dict], minima: tuple[int, ...]) -> list[str]:
    out = ["| cycle | lead 12: error % / coverage | lead 36 | lead 60 | lead 120 |", "|---|---|---|---|---|"]
    for c in sorted({r["cycle"] for r in records}):
        name = CYCLE_NAMES.get(minima[c] // 12, f"from {minima[c] // 12}")
        cells = []
        for lead in (12, 36, 60, 120):
            s = sc.skill_summary([r for r in records if r["cycle"] == c], lead)
            cells.append(
                f"{s['median_abs_err_pct']:.0f} % / {s['coverage']:.2f} (n={s['n']})" if s["n"] else "–"
            )
        out.append(f"| {name} | " + " | ".join(cells) + " |")
    return out


def _daily_table(first_mjd: int, f107: np.ndarray, ap: np.ndarray) -> list[str]:
    """Daily forecasts from every 20th day of 1980–2025 (the cycle level from the uncalibrated ensemble's
    median, which the calibration does not move)."""
    err: dict[str, dict[int, list[float]]] = {k: {d: [] for d in DAILY_LEADS} for k in ("f", "fp", "a", "ap")}
    n = max(DAILY_LEADS)
    start = cssi.mjd_of_date(1980, 1, 1) - first_mjd
    for e in range(start, f107.size - n - 1, 20):
        fc = sc.forecast_cycles(first_mjd, f107[: e + 1], ap[: e + 1], 4, calibrate=False)
        days = first_mjd + e + 1 + np.arange(n)
        months = fc.first_month + np.arange(4)
        starts = sc.mjd_of_month_start(np.concatenate([months, [months[-1] + 1]]))
        mids = 0.5 * (starts[:-1] + starts[1:] - 1)
        lf = np.interp(days, mids, np.median(fc.f107, axis=0))
        la = np.interp(days, mids, np.median(fc.ap, axis=0))
        f_fc = sc.daily_forecast(f107[: e + 1], lf, floor=float(f107[: e + 1].min()))[0]
        a_fc = sc.daily_forecast(ap[: e + 1], la, floor=0.0)[0]
        for d in DAILY_LEADS:
            err["f"][d].append(abs(f_fc[d - 1] - f107[e + d]))
            err["fp"][d].append(abs(f107[e] - f107[e + d]))
            err["a"][d].append(abs(a_fc[d - 1] - ap[e + d]))
            err["ap"][d].append(abs(ap[e] - ap[e + d]))
    out = [
        "| lead (days) | n | F10.7 median abs. error (sfu) | persistence | Ap median abs. error | persistence |",
        "|---:|---:|---:|---:|---:|---:|",
    ]
    for d in DAILY_LEADS:
        m = {k: float(np.median(v[d])) for k, v in err.items()}
        out.append(
            f"| {d} | {len(err['f'][d])} | {m['f']:.1f} | {m['fp']:.1f} | {m['a']:.1f} | {m['ap']:.1f} |"
        )
    return out


PLOT_EPOCHS = (2001, 2011, 2016, 2022)


def plot(first_mjd: int, f107: np.ndarray, ap: np.ndarray, path: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    lib = sc.Library.from_daily(first_mjd, f107, ap)
    years = lambda m: m / 12.0 + 1 / 24.0  # month index -> decimal year, mid-month
    fig, axes = plt.subplots(len(PLOT_EPOCHS), 1, figsize=(8, 2.4 * len(PLOT_EPOCHS)), sharex=True)
    months = lib.first_month + np.arange(lib.f107_month.size)
    for ax, year in zip(axes, PLOT_EPOCHS, strict=True):
        cut = first_mjd + np.arange(f107.size) < cssi.mjd_of_date(year, 1, 1)
        fc = sc.forecast_cycles(first_mjd, f107[cut], ap[cut], 120)
        t = years(fc.first_month + np.arange(120))
        ax.plot(years(months), lib.f107_month, color="0.75", lw=0.6, label="observed monthly mean")
        ax.plot(years(months), lib.f107_level, color="0.2", lw=1.0, label="13-month smoothed")
        ax.fill_between(
            t, *np.percentile(fc.f107, [5, 95], axis=0), color="C0", alpha=0.25, lw=0, label="5–95 %"
        )
        ax.plot(t, np.median(fc.f107, axis=0), color="C0", lw=1.2, label="forecast median")
        ax.axvline(year, color="C3", lw=0.8)
        ax.set_ylabel("F10.7 (sfu)")
        ax.set_title(
            f"as-of {year}-01-01: {fc.f107.shape[0]} members, phase {fc.phase_months / 12:.1f} yr",
            fontsize="small",
        )
        ax.grid(True, alpha=0.3)
    axes[0].legend(fontsize="x-small", ncol=4, loc="upper right")
    axes[-1].set_xlim(1995, 2034)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("-o", "--output", help="also write the tables to this markdown file")
    ap.add_argument("--plot", help="draw four as-of forecasts into this PNG file")
    args = ap.parse_args(argv)
    first, f107, apd = _history()
    lib = sc.Library.from_daily(first, f107, apd)
    minima = tuple(lib.first_month + m for m in lib.minima)
    lines = [
        f"Observed history {cssi.date_of_mjd(first)} on, {f107.size} days; shipped table data/space_weather/SpaceWeather-All-v1.2.txt.",
        "",
    ]
    for scheme in ("as-of", "leave-one-out"):
        print(f"{scheme} ...", file=sys.stderr, flush=True)
        rec = sc.hindcast_records(first, f107, apd, scheme=scheme, leads_months=LEADS_MONTHS)
        lines += [f"### 13-month smoothed F10.7, {scheme}", "", *_lead_table(rec), ""]
        lines += [
            f"Per target cycle ({scheme}): median abs. error % / coverage",
            "",
            *_cycle_table(rec, minima),
            "",
        ]
    print("daily ...", file=sys.stderr, flush=True)
    lines += ["### Daily indices, first weeks (as-of)", "", *_daily_table(first, f107, apd), ""]
    text = "\n".join(lines)
    print(text)
    if args.output:
        Path(args.output).write_text(text + "\n")
    if args.plot:
        plot(first, f107, apd, args.plot)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
