"""Statistical solar-cycle forecast from the F10.7 / Ap history up to an epoch (docs/models.md#solar-cycle-forecast).

An ensemble of past cycles aligned on cycle phase: every complete cycle of the history (minimum to minimum,
both minima found in the data itself) is one analogue. Each analogue is read from the current cycle's
phase on, its amplitude above the quiet-Sun floor scaled to the current cycle's progress, and continued
through the cycles recorded after it (the library wraps around when it runs out), so that a forecast of
any length is a sequence of real cycles. Ap comes from the same analogue, unscaled: its climatology by
cycle phase. Everything here is a function of the arrays it is given; the caller cuts them at the epoch.

Months are counted as ``12 * year + month - 1``; a *level* is a 13-month smoothed monthly mean.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np

#: Half-width of the 13-month smoothing window (months); the end months weigh one half.
SMOOTH_HALF_MONTHS = 6
#: A minimum is the lowest level within this many months either side...
MINIMUM_HALF_WINDOW_MONTHS = 48
#: ...and is only confirmed once this many months of levels follow it.
MINIMUM_CONFIRM_MONTHS = 12
#: Months of the current cycle compared with each analogue to scale it.
SCALE_WINDOW_MONTHS = 36
#: Weight of the prior scale 1, in months of an average cycle's excess over the floor.
SCALE_PRIOR_MONTHS = 12
#: Bounds of the amplitude scale.
SCALE_RANGE = (0.25, 4.0)
#: Alignments tried per analogue (months added to the phase): the spread of cycle shapes about a phase.
DEFAULT_PHASE_SHIFTS_MONTHS = (-6, 0, 6)


def month_of_mjd(mjd: np.ndarray) -> np.ndarray:
    """Month index ``12 * year + month - 1`` of integer UTC MJDs."""
    # Civil date from MJD (Fliegel & Van Flandern's integer algorithm on the Julian day number).
    j = np.asarray(mjd, dtype=np.int64) + 2400001 + 68569
    n = 4 * j // 146097
    j = j - (146097 * n + 3) // 4
    y = 4000 * (j + 1) // 1461001
    j = j - 1461 * y // 4 + 31
    m = 80 * j // 2447
    m2 = m + 2 - 12 * (m // 11)
    year = 100 * (n - 49) + y + m // 11
    return 12 * year + m2 - 1


def mjd_of_month_start(month: np.ndarray | int) -> np.ndarray:
    """UTC MJD of the first day of month index `month`."""
    month = np.asarray(month, dtype=np.int64)
    y, m = month // 12, month % 12 + 1
    a = (14 - m) // 12
    yy, mm = y + 4800 - a, m + 12 * a - 3
    jdn = 1 + (153 * mm + 2) // 5 + 365 * yy + yy // 4 - yy // 100 + yy // 400 - 32045
    return jdn - 2400001


def monthly_means(first_mjd: int, daily: np.ndarray) -> tuple[int, np.ndarray]:
    """(first month index, means of the complete months) of a daily series starting at `first_mjd`."""
    mjd = first_mjd + np.arange(daily.size)
    months = month_of_mjd(mjd)
    m0 = int(months[0])
    k = months - m0
    count = np.bincount(k)
    total = np.bincount(k, weights=daily)
    full = np.diff(mjd_of_month_start(np.arange(m0, m0 + count.size + 1)))
    means = total / np.maximum(count, 1)
    complete = count == full
    # Only whole months: a partial first or last month is dropped.
    lo = 0 if complete[0] else 1
    hi = count.size if complete[-1] else count.size - 1
    return m0 + lo, means[lo:hi]


def smooth13(monthly: np.ndarray) -> np.ndarray:
    """The standard 13-month smoothed series (NaN where the window is incomplete)."""
    h = SMOOTH_HALF_MONTHS
    w = np.ones(2 * h + 1)
    w[0] = w[-1] = 0.5
    out = np.full(monthly.size, np.nan)
    if monthly.size >= w.size:
        out[h:-h] = np.convolve(monthly, w / (2 * h), mode="valid")
    return out


def find_minima(level: np.ndarray) -> list[int]:
    """Indices of the cycle minima of a level series: the lowest value within ±4 years, confirmed by a
    year of levels after it, with two years of levels before it (so the start of a record is no minimum)."""
    ok = np.flatnonzero(np.isfinite(level))
    if ok.size == 0:
        return []
    lo, hi = int(ok[0]), int(ok[-1])
    w = MINIMUM_HALF_WINDOW_MONTHS
    minima: list[int] = []
    for m in range(lo + 24, hi - MINIMUM_CONFIRM_MONTHS + 1):
        window = level[max(lo, m - w) : min(hi, m + w) + 1]
        if level[m] <= np.nanmin(window) and (not minima or m - minima[-1] > w):
            minima.append(m)
    return minima


@dataclass(frozen=True)
class CycleForecast:
    """Monthly F10.7 and Ap levels of every ensemble member from `first_month` on."""

    first_month: int
    f107: np.ndarray  # (members, months), sfu, observed (not 1 AU adjusted) flux
    ap: np.ndarray  # (members, months)
    minima_months: tuple[int, ...]  # the cycle minima found in the history
    phase_months: int  # months since the last minimum at `first_month`
    floor_f107: float  # the quiet-Sun floor: the lowest level of the history
    scales: np.ndarray  # amplitude scale of each member
    analogues: tuple[int, ...]  # the minimum month each member's analogue starts at


class NoCycleError(ValueError):
    """The history holds no complete solar cycle (two confirmed minima)."""


def forecast_cycles(
    first_mjd: int,
    f107_daily: np.ndarray,
    ap_daily: np.ndarray,
    n_months: int,
    *,
    phase_shifts_months: tuple[int, ...] = DEFAULT_PHASE_SHIFTS_MONTHS,
) -> CycleForecast:
    """Forecast the monthly levels after the last complete month of a daily history (which must end at
    the epoch: nothing later is given, so nothing later can be used)."""
    m0, f_month = monthly_means(first_mjd, f107_daily)
    _, a_month = monthly_means(first_mjd, ap_daily)
    f_level, a_level = smooth13(f_month), smooth13(a_month)
    minima = find_minima(f_level)
    if len(minima) < 2:
        raise NoCycleError("fewer than two solar-cycle minima in the history")
    first = f_month.size  # index (from m0) of the first forecast month
    floor = float(np.nanmin(f_level))
    segments = list(itertools.pairwise(minima))
    excess = np.concatenate([f_level[a:b] - floor for a, b in segments])
    prior = SCALE_PRIOR_MONTHS * float(np.mean(excess))
    phase = first - minima[-1]

    def walk(start_seg: int, offset: int, length: int) -> tuple[np.ndarray, int]:
        """History indices of `length` months read from `offset` months after the minimum of segment
        `start_seg`, through the following segments (wrapping), and the count of leading months in the
        first segment visited."""
        idx: list[int] = []
        seg, pos, first_len = start_seg, offset, -1
        while pos < 0:  # a negative shift starts in the previous segment
            seg = (seg - 1) % len(segments)
            pos += segments[seg][1] - segments[seg][0]
        while len(idx) < length:
            a, b = segments[seg]
            if pos < b - a:
                take = min(b - a - pos, length - len(idx))
                idx.extend(range(a + pos, a + pos + take))
                if first_len < 0:
                    first_len = take
                pos = 0
            else:
                pos -= b - a
            seg = (seg + 1) % len(segments)
        return np.asarray(idx, dtype=np.int64), max(first_len, 0)

    window = min(SCALE_WINDOW_MONTHS, phase)
    members_f, members_a, scales, starts = [], [], [], []
    for k in range(len(segments)):
        for shift in phase_shifts_months:
            s = 1.0
            if window > 0:
                past, _ = walk(k, phase - window + shift, window)
                y = f_month[first - window : first] - floor
                x = f_month[past] - floor
                s = float(np.clip((y.sum() + prior) / (x.sum() + prior), *SCALE_RANGE))
            idx, n_cur = walk(k, phase + shift, n_months)
            scale = np.ones(n_months)
            scale[:n_cur] = s
            members_f.append(floor + scale * (f_level[idx] - floor))
            members_a.append(a_level[idx])
            scales.append(s)
            starts.append(m0 + segments[k][0])
    return CycleForecast(
        first_month=m0 + first,
        f107=np.asarray(members_f),
        ap=np.asarray(members_a),
        minima_months=tuple(m0 + m for m in minima),
        phase_months=phase,
        floor_f107=floor,
        scales=np.asarray(scales),
        analogues=tuple(starts),
    )


#: Days over which the offset between the recent 81-day mean and the cycle level fades out.
LEVEL_BLEND_DAYS = 81
#: Solar rotations (27 days each) over which the 27-day recurrence is carried.
RECURRENCE_ROTATIONS = 3
#: Days of history used to estimate the recurrence and persistence correlations (one cycle).
CORRELATION_DAYS = 4018
ROTATION_DAYS = 27


def _trailing81(x: np.ndarray) -> np.ndarray:
    c = np.concatenate([[0.0], np.cumsum(x)])
    out = np.full(x.size, np.nan)
    out[80:] = (c[81:] - c[:-81]) / 81.0
    return out


def _lag_correlation(d: np.ndarray, lag: int) -> float:
    a, b = d[lag:], d[:-lag]
    ok = np.isfinite(a) & np.isfinite(b)
    if ok.sum() < 3 * lag or np.std(a[ok]) == 0.0 or np.std(b[ok]) == 0.0:
        return 0.0
    return float(max(0.0, np.corrcoef(a[ok], b[ok])[0, 1]))


def daily_forecast(history: np.ndarray, level: np.ndarray, *, floor: float = 0.0) -> np.ndarray:
    """Daily values after a daily `history` (ending the day before the first forecast day), given the
    forecast cycle `level` on the same days (members × days).

    The level is joined to the recent past by the offset of the last 81-day mean from it, fading out
    linearly over 81 days; on top rides the departure of each day from its trailing 81-day mean,
    carried forward by persistence (lag-1 correlation, decaying as its power) and by the 27-day
    recurrence (lag-27 correlation, one power per rotation, for three rotations), both correlations
    estimated from the history's last cycle."""
    level = np.atleast_2d(level)
    n = level.shape[1]
    trail = _trailing81(history)
    dep = history - trail
    recent = dep[-CORRELATION_DAYS:]
    phi, rho = _lag_correlation(recent, 1), _lag_correlation(recent, ROTATION_DAYS)
    k = np.arange(1, n + 1)
    blend = np.clip(1.0 - k / LEVEL_BLEND_DAYS, 0.0, None)
    offset = (trail[-1] - level[:, :1]) * blend
    rot = np.ceil(k / ROTATION_DAYS).astype(np.int64)
    past = history.size - 1 + k - ROTATION_DAYS * rot  # index of the same day one or more rotations back
    carried = k <= RECURRENCE_ROTATIONS * ROTATION_DAYS
    recur = np.zeros(n)
    recur[carried] = rho ** rot[carried] * np.nan_to_num(dep[past[carried]])
    pers = phi**k
    departure = pers * np.nan_to_num(dep[-1]) + (1.0 - pers) * recur
    return np.maximum(level + offset + departure, floor)


__all__ = [
    "CycleForecast",
    "NoCycleError",
    "daily_forecast",
    "find_minima",
    "forecast_cycles",
    "mjd_of_month_start",
    "month_of_mjd",
    "monthly_means",
    "smooth13",
]
