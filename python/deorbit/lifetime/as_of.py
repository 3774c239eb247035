"""The ``as-of`` space-weather tables: observed history up to the epoch, then the forecast made from it
(docs/models.md#space-weather-as-it-was-known). Only rows dated before the epoch's UTC day are read."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from deorbit.errors import DataError, InputError
from deorbit.lifetime import cssi
from deorbit.lifetime import solar_cycle as sc
from deorbit.lifetime.space_weather import (
    _AP,
    _F107_ADJ,
    _F107_OBS,
    DAILY_FORECAST_DAYS,
    HISTORY_DAYS,
    PLOT_HISTORY_DAYS,
    SpaceWeatherSource,
    _iso_day,
    _series,
)

#: An as-of epoch may lie this many days after the last observed day (a stale table: the forecast starts
#: from the last observed day).
MAX_STALE_DAYS = 366
#: Half-width of the centred mean (days).
CENTRED_HALF_DAYS = 40


def _centred81(x: np.ndarray) -> np.ndarray:
    c = np.concatenate([[0.0], np.cumsum(x)])
    out = np.full(x.size, np.nan)
    w = 2 * CENTRED_HALF_DAYS + 1
    out[CENTRED_HALF_DAYS:-CENTRED_HALF_DAYS] = (c[w:] - c[:-w]) / w
    return out


def _trailing81(x: np.ndarray) -> np.ndarray:
    c = np.concatenate([[0.0], np.cumsum(x)])
    out = np.full(x.size, np.nan)
    out[80:] = (c[81:] - c[:-81]) / 81.0
    return out


def as_of_source(rows: cssi.CssiRows, t_mjd: float, end_day: int, cache: Path, shifts) -> SpaceWeatherSource:
    day = int(np.floor(t_mjd))
    obs = rows.rows("OBSERVED")
    if obs.size == 0:
        raise DataError("observed space-weather table: no OBSERVED section")
    first, last_obs = int(rows.mjd[obs[0]]), int(rows.mjd[obs].max())
    if day - 1 < first + HISTORY_DAYS:
        raise InputError(
            f"invalid epoch {_iso_day(day)}: before the observed space-weather table ({_iso_day(first)} on)"
        )
    if day - 1 > last_obs + MAX_STALE_DAYS:
        raise InputError(
            f"invalid epoch {_iso_day(day)}: more than {MAX_STALE_DAYS} days after the last observed day "
            f"{_iso_day(last_obs)}; give a newer table with --space-weather file:PATH"
        )
    e = min(day - 1, last_obs)  # the last day used
    keep = obs[rows.mjd[obs] <= e]
    mjd = rows.mjd[keep]
    gaps = np.flatnonzero(np.diff(mjd) != 1)
    if gaps.size:
        raise DataError(f"observed space-weather table: days missing after {_iso_day(int(mjd[gaps[0]]))}")
    v = rows.values[keep]
    f_hist, a_hist, adj_hist = v[:, _F107_OBS], v[:, _AP], v[:, _F107_ADJ]
    n_days = end_day - e + CENTRED_HALF_DAYS + 62
    m_first = int(sc.month_of_mjd(np.array([e]))[0])
    n_months = int(sc.month_of_mjd(np.array([e + n_days]))[0]) - m_first + 2
    try:
        cyc = sc.forecast_cycles(first, f_hist, a_hist, n_months, phase_shifts_months=tuple(shifts))
    except sc.NoCycleError:
        raise DataError(
            f"as-of space weather at {_iso_day(day)}: the observed history before it holds no complete solar "
            "cycle (two minima) to forecast from; use --space-weather observed or constant"
        ) from None
    days = e + 1 + np.arange(n_days)
    months = cyc.first_month + np.arange(cyc.f107.shape[1])
    starts = sc.mjd_of_month_start(np.concatenate([months, [months[-1] + 1]]))
    mids = 0.5 * (starts[:-1] + starts[1:] - 1)
    level_f = np.array([np.interp(days, mids, m) for m in cyc.f107])
    level_a = np.array([np.interp(days, mids, m) for m in cyc.ap])
    f_fc = sc.daily_forecast(f_hist, level_f, floor=float(f_hist.min()))
    a_fc = sc.daily_forecast(a_hist, level_a, floor=0.0)
    n = f_fc.shape[0]
    f_med, a_med = np.median(f_fc, axis=0), np.median(a_fc, axis=0)
    minima = ", ".join(f"{m // 12}-{m % 12 + 1:02d}" for m in cyc.minima_months)
    label = (
        f"as-of {_iso_day(day)} (observed to {_iso_day(e)}; persistence and 27-day recurrence, then a "
        f"{n}-member ensemble of past solar cycles, phase {cyc.phase_months / 12:.1f} yr"
        + ("" if cyc.spread is not None else "; band not calibrated: only one past cycle")
        + ")"
    )
    header = [
        f"deorbit as-of space weather at {_iso_day(day)}: observed rows up to {_iso_day(e)}, forecast after.",
        f"Cycle minima found in the history: {minima}; phase {cyc.phase_months} months.",
        "Forecast rows: Kp from ap by the standard table; Cp, C9 and ISN not forecast (0).",
        "Centred 81-day means of observed rows formed from the daily values; the last 40 use the forecast.",
    ]
    # (Sun–Earth distance)² of every forecast day, shared by the median's and every member's table
    ratio = np.fromiter(map(cssi.distance_factor, days.tolist()), dtype=float, count=days.size)
    ctx = (rows, keep, e, f_hist, adj_hist, days, end_day, header, ratio)

    def text(member: int | None) -> str:
        if member is None:
            return _table(ctx, f_med, a_med, "the ensemble median")
        return _table(
            ctx,
            f_fc[member],
            a_fc[member],
            f"member {member} (analogue from minimum "
            f"{cyc.analogues[member] // 12}-{cyc.analogues[member] % 12 + 1:02d}, scale {cyc.scales[member]:.3f})",
        )

    lo = max(0, f_hist.size - PLOT_HISTORY_DAYS)
    nan_f = np.full(days.size, np.nan)
    dates = np.concatenate([mjd[lo:], days])
    sel = dates <= end_day

    def pct(x: np.ndarray) -> list[np.ndarray]:
        """The 50th, 5th and 95th percentiles of the members each day (one call: the same values)."""
        head = np.full(f_hist.size - lo, np.nan)
        return [np.concatenate([head, p]) for p in np.percentile(x, [50, 5, 95], axis=0)]

    (f50, f05, f95), (a50, a05, a95) = pct(f_fc), pct(a_fc)
    series = _series(
        dates,
        np.concatenate([f_hist[lo:], nan_f]),
        np.concatenate([a_hist[lo:], nan_f]),
        f50,
        a50,
        f05,
        f95,
        a05,
        a95,
    )
    series = {k: val[sel] for k, val in series.items()}
    return SpaceWeatherSource("as-of", label, text, n, series, cache)


def _table(ctx, f_fc: np.ndarray, a_fc: np.ndarray, what: str) -> str:
    rows, keep, e, f_hist, adj_hist, days, end_day, header, ratio = ctx
    f_all = np.concatenate([f_hist, f_fc])
    adj_all = np.concatenate([adj_hist, f_fc * ratio])
    ctr, ctr_adj = _centred81(f_all), _centred81(adj_all)
    lst, lst_adj = _trailing81(f_all), _trailing81(adj_all)
    h = f_hist.size
    # Every observed row's centred means are formed here from the daily values: for the last 40 days
    # with the forecast, before that from observed days only (the same as CelesTrak's column except in
    # its last months, where that column was computed otherwise; docs/models.md).
    observed = [
        cssi.with_centred(rows.lines[keep[j]], ctr[j], ctr_adj[j]) for j in range(max(0, h - HISTORY_DAYS), h)
    ]
    last_daily_month = int(sc.month_of_mjd(np.array([e + DAILY_FORECAST_DAYS]))[0])
    daily_end = int(sc.mjd_of_month_start(last_daily_month + 1))  # first day of the monthly rows
    nd = daily_end - e - 1  # daily forecast rows
    daily = cssi.format_rows(
        days[:nd],
        a_fc[:nd],
        (f_fc[:nd], ctr[h : h + nd], lst[h : h + nd]),
        (adj_all[h : h + nd], ctr_adj[h : h + nd], lst_adj[h : h + nd]),
    )
    monthly: list[str] = []
    # monthly rows: the means of the daily values over each calendar month up to the one holding end_day
    last_month = int(sc.month_of_mjd(np.array([end_day]))[0])
    months = np.arange(last_daily_month + 1, last_month + 1)
    if months.size:
        bounds = sc.mjd_of_month_start(np.concatenate([months, [months[-1] + 1]]))
        starts, stops = bounds[:-1], bounds[1:]
        cut = starts - e - 1  # day offsets of the months' first days (forecast index)
        n_days = stops - starts

        def means(x: np.ndarray, offset: int) -> np.ndarray:
            return np.add.reduceat(x[cut[0] + offset : cut[-1] + n_days[-1] + offset], cut - cut[0]) / n_days

        cols = [
            means(a_fc, 0),
            means(f_fc, 0),
            means(ctr, h),
            means(lst, h),
            means(adj_all, h),
            means(ctr_adj, h),
            means(lst_adj, h),
        ]
        monthly = cssi.format_rows(starts, cols[0], (cols[1], cols[2], cols[3]), (cols[4], cols[5], cols[6]))
    return cssi.table_text(
        header + [f"This table: {what}."],
        {"OBSERVED": observed, "DAILY_PREDICTED": daily, "MONTHLY_PREDICTED": monthly},
    )
