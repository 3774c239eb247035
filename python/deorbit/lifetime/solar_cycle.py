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
#: Months of Ap compared with each analogue's to scale its Ap (for the whole forecast: geomagnetic
#: activity drifts over decades, cycles 20–22 were more active than 23–25).
AP_SCALE_WINDOW_MONTHS = 36
#: Weight of the prior scale 1, in months of an average cycle's excess over the floor.
SCALE_PRIOR_MONTHS = 12
#: Bounds of the amplitude scale.
SCALE_RANGE = (0.25, 4.0)
#: Leads (months) at which the ensemble spread is calibrated, every this many months of each cycle, to
#: this coverage of the 5–95 % band.
SPREAD_LEADS_MONTHS = (6, 12, 24, 36, 60, 120, 240)
CALIBRATION_STEP_MONTHS = 6
COVERAGE_TARGET = 0.90
MIN_CALIBRATION_CASES = 5
#: The ensemble's own half-width is taken as at least this when it is stretched (sfu).
MIN_HALF_WIDTH_SFU = 1.0
#: Alignments tried per analogue (months added to the phase): the spread of cycle shapes about a phase.
DEFAULT_PHASE_SHIFTS_MONTHS = (-12, -6, 0, 6, 12)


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
    spread: np.ndarray | None = None  # calibrated band half-width per lead month, sfu (None: not calibrated)


class NoCycleError(ValueError):
    """The history holds no complete solar cycle (two confirmed minima)."""


@dataclass(frozen=True)
class Library:
    """Monthly means and levels of a history, and its complete cycles (minimum-to-minimum index pairs)."""

    first_month: int
    f107_month: np.ndarray
    ap_month: np.ndarray
    f107_level: np.ndarray
    ap_level: np.ndarray
    minima: tuple[int, ...]  # indices into the monthly arrays
    segments: tuple[tuple[int, int], ...]

    @staticmethod
    def from_daily(first_mjd: int, f107_daily: np.ndarray, ap_daily: np.ndarray) -> Library:
        m0, f_month = monthly_means(first_mjd, f107_daily)
        _, a_month = monthly_means(first_mjd, ap_daily)
        f_level = smooth13(f_month)
        minima = tuple(find_minima(f_level))
        segs = tuple(itertools.pairwise(minima))
        return Library(m0, f_month, a_month, f_level, smooth13(a_month), minima, segs)

    def without(self, segment: int) -> Library:
        """The same history with one cycle left out (for cross-validation)."""
        segs = tuple(s for k, s in enumerate(self.segments) if k != segment)
        return Library(
            self.first_month,
            self.f107_month,
            self.ap_month,
            self.f107_level,
            self.ap_level,
            self.minima,
            segs,
        )

    def walk(self, start_seg: int, offset: int, length: int) -> tuple[np.ndarray, int]:
        """Month indices of `length` months read from `offset` months after the minimum of segment
        `start_seg`, on through the following segments (wrapping around), and how many of them lie in
        the first segment visited."""
        segs = self.segments
        idx: list[int] = []
        seg, pos, first_len = start_seg, offset, -1
        while pos < 0:  # a negative shift starts in the segment before
            seg = (seg - 1) % len(segs)
            pos += segs[seg][1] - segs[seg][0]
        while len(idx) < length:
            a, b = segs[seg]
            if pos < b - a:
                take = min(b - a - pos, length - len(idx))
                idx.extend(range(a + pos, a + pos + take))
                if first_len < 0:
                    first_len = take
                pos = 0
            else:
                pos -= b - a
            seg = (seg + 1) % len(segs)
        return np.asarray(idx, dtype=np.int64), max(first_len, 0)


def forecast_cycles(
    first_mjd: int,
    f107_daily: np.ndarray,
    ap_daily: np.ndarray,
    n_months: int,
    *,
    phase_shifts_months: tuple[int, ...] = DEFAULT_PHASE_SHIFTS_MONTHS,
    calibrate: bool = True,
) -> CycleForecast:
    """Forecast the monthly levels after the last complete month of a daily history (which must end at
    the epoch: nothing later is given, so nothing later can be used)."""
    lib = Library.from_daily(first_mjd, f107_daily, ap_daily)
    if len(lib.segments) < 1:
        raise NoCycleError("fewer than two solar-cycle minima in the history")
    first = lib.f107_month.size
    spread = spread_factors(lib, n_months, phase_shifts_months) if calibrate else None
    return forecast_from_library(
        lib,
        lib.f107_month,
        first,
        first - lib.minima[-1],
        n_months,
        phase_shifts_months=phase_shifts_months,
        spread=spread,
        ap_month=lib.ap_month,
    )


def spread_factors(
    lib: Library, n_months: int, phase_shifts_months: tuple[int, ...], blind: tuple[int, int] | None = None
) -> np.ndarray | None:
    """Half-width (sfu) per lead month that the 5–95 % band must have to hold 90 % of the
    leave-one-cycle-out hindcasts of the library's own cycles. None when the library has fewer than
    two cycles (nothing to calibrate on). Truths in the month range `blind` are not looked at."""
    if len(lib.segments) < 2:
        return None
    leads = np.asarray([x for x in SPREAD_LEADS_MONTHS if x < n_months] or [n_months - 1])
    errors: list[list[float]] = [[] for _ in leads]
    for j, (a, b) in enumerate(lib.segments):
        loo = lib.without(j)
        for t in range(a + CALIBRATION_STEP_MONTHS, b, CALIBRATION_STEP_MONTHS):
            fc = forecast_from_library(
                loo, lib.f107_month, t, t - a, int(leads[-1]) + 1, phase_shifts_months=phase_shifts_months
            )
            # the members' median at every lead at once (the same values as column by column)
            med = np.median(fc.f107[:, leads], axis=0)
            for i, lead in enumerate(leads):
                seen = blind is None or not (blind[0] <= t + lead < blind[1])
                if seen and t + lead < lib.f107_level.size and np.isfinite(lib.f107_level[t + lead]):
                    errors[i].append(abs(lib.f107_level[t + lead] - float(med[i])))
    q = np.array(
        [np.quantile(r, COVERAGE_TARGET) if len(r) >= MIN_CALIBRATION_CASES else np.nan for r in errors]
    )
    ok = np.isfinite(q)
    if not ok.any():
        return None
    return np.interp(np.arange(n_months), leads[ok], q[ok])


def forecast_from_library(
    lib: Library,
    f107_month: np.ndarray,
    first: int,
    phase: int,
    n_months: int,
    *,
    phase_shifts_months: tuple[int, ...] = DEFAULT_PHASE_SHIFTS_MONTHS,
    spread: np.ndarray | None = None,
    ap_month: np.ndarray | None = None,
) -> CycleForecast:
    """The ensemble for the months from index `first` on, `phase` months after the current cycle's
    minimum, with the current cycle's monthly means `f107_month[:first]` (and `ap_month[:first]`, which
    scale the analogues' Ap to the recent level when given) and the analogues of `lib`."""
    segs = lib.segments
    f_level = lib.f107_level
    floor = float(min(np.min(f_level[a:b]) for a, b in segs))
    excess = np.concatenate([f_level[a:b] - floor for a, b in segs])
    prior = SCALE_PRIOR_MONTHS * float(np.mean(excess))
    window = min(SCALE_WINDOW_MONTHS, phase)
    ap_prior = SCALE_PRIOR_MONTHS * float(np.mean(np.concatenate([lib.ap_level[a:b] for a, b in segs])))
    members_f, members_a, scales, starts = [], [], [], []
    for k in range(len(segs)):
        for shift in phase_shifts_months:
            s = 1.0
            if window > 0:
                past, _ = lib.walk(k, phase - window + shift, window)
                y = f107_month[first - window : first] - floor
                x = lib.f107_month[past] - floor
                s = float(np.clip((y.sum() + prior) / (x.sum() + prior), *SCALE_RANGE))
            idx, n_cur = lib.walk(k, phase + shift, n_months)
            scale = np.ones(n_months)
            scale[:n_cur] = s
            members_f.append(floor + scale * (f_level[idx] - floor))
            s_ap = 1.0
            if ap_month is not None and first >= AP_SCALE_WINDOW_MONTHS:
                past_ap, _ = lib.walk(k, phase - AP_SCALE_WINDOW_MONTHS + shift, AP_SCALE_WINDOW_MONTHS)
                y_ap, x_ap = ap_month[first - AP_SCALE_WINDOW_MONTHS : first], lib.ap_month[past_ap]
                s_ap = float(np.clip((y_ap.sum() + ap_prior) / (x_ap.sum() + ap_prior), *SCALE_RANGE))
            members_a.append(s_ap * lib.ap_level[idx])
            scales.append(s)
            starts.append(lib.first_month + segs[k][0])
    f107 = np.asarray(members_f)
    if spread is not None:
        # Stretch the members about their median so that the band's half-width is at least `spread`.
        med = np.median(f107, axis=0)
        half = 0.5 * (np.percentile(f107, 95, axis=0) - np.percentile(f107, 5, axis=0))
        kappa = np.maximum(1.0, spread[: f107.shape[1]] / np.maximum(half, MIN_HALF_WIDTH_SFU))
        f107 = np.maximum(floor, med + kappa[None, :] * (f107 - med))
    return CycleForecast(
        first_month=lib.first_month + first,
        f107=f107,
        ap=np.asarray(members_a),
        minima_months=tuple(lib.first_month + m for m in lib.minima),
        phase_months=phase,
        floor_f107=floor,
        scales=np.asarray(scales),
        analogues=tuple(starts),
        spread=spread,
    )


#: Days over which the offset between the recent 81-day mean and the cycle level fades out (chosen by
#: scripts/solar_cycle_skill.py from 81, 243, 365 and 730 days: 81 is worse than persistence after 3 weeks,
#: 365 and 730 are alike).
LEVEL_BLEND_DAYS = 365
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
    linearly over a year; on top rides the departure of each day from its trailing 81-day mean,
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
    "Library",
    "NoCycleError",
    "daily_forecast",
    "find_minima",
    "forecast_cycles",
    "forecast_from_library",
    "hindcast_records",
    "mjd_of_month_start",
    "month_of_mjd",
    "monthly_means",
    "skill_summary",
    "smooth13",
]


def _band(fc: CycleForecast, lead: int) -> tuple[float, float, float]:
    col = fc.f107[:, lead]
    return float(np.median(col)), float(np.percentile(col, 5)), float(np.percentile(col, 95))


def hindcast_records(
    first_mjd: int,
    f107_daily: np.ndarray,
    ap_daily: np.ndarray,
    *,
    scheme: str,
    leads_months: tuple[int, ...],
    step_months: int = 6,
    first_month: int | None = None,
    phase_shifts_months: tuple[int, ...] = DEFAULT_PHASE_SHIFTS_MONTHS,
) -> list[dict]:
    """Forecasts of the 13-month smoothed F10.7 against what followed, one record per (epoch, lead)
    (as-of epochs from `first_month`, a month index, when given).

    ``scheme="as-of"``: at every `step_months`-th month the history is cut there and everything (minima,
    library, scale) comes from the cut history, as in a prediction. ``scheme="leave-one-out"``: each
    complete cycle of the whole history in turn is forecast from the other cycles, from every
    `step_months`-th month of it. The truth is the level of the whole history. Persistence (the mean of
    the last 12 monthly means) is recorded as a baseline."""
    full = Library.from_daily(first_mjd, f107_daily, ap_daily)
    truth = full.f107_level
    n = max(leads_months) + 1
    mjd = first_mjd + np.arange(f107_daily.size)
    out: list[dict] = []

    def record(fc: CycleForecast, t: int, cycle: int) -> None:
        persist = float(np.mean(full.f107_month[t - 12 : t]))
        ap_persist = float(np.mean(full.ap_month[t - 12 : t]))
        for lead in leads_months:
            if (
                t + lead < truth.size
                and np.isfinite(truth[t + lead])
                and np.isfinite(full.ap_level[t + lead])
            ):
                med, lo, hi = _band(fc, lead)
                out.append(
                    {
                        "month": full.first_month + t,
                        "cycle": cycle,
                        "lead": lead,
                        "phase": fc.phase_months,
                        "truth": float(truth[t + lead]),
                        "median": med,
                        "p05": lo,
                        "p95": hi,
                        "persistence": persist,
                        "ap_truth": float(full.ap_level[t + lead]),
                        "ap_median": float(np.median(fc.ap[:, lead])),
                        "ap_persistence": ap_persist,
                    }
                )

    if scheme == "as-of":
        t0 = full.minima[1] + 24 if first_month is None else max(0, first_month - full.first_month)
        for t in range(t0, full.f107_month.size, step_months):
            cut = mjd < int(mjd_of_month_start(full.first_month + t))
            try:
                fc = forecast_cycles(
                    first_mjd, f107_daily[cut], ap_daily[cut], n, phase_shifts_months=phase_shifts_months
                )
            except NoCycleError:
                continue
            cycle = int(np.searchsorted(np.asarray(full.minima), t, side="right")) - 1
            record(fc, t, cycle)
    elif scheme == "leave-one-out":
        for j, (a, b) in enumerate(full.segments):
            lib = full.without(j)
            spread = spread_factors(lib, n, phase_shifts_months, blind=(a, b))
            for t in range(a + step_months, b, step_months):
                fc = forecast_from_library(
                    lib,
                    full.f107_month,
                    t,
                    t - a,
                    n,
                    phase_shifts_months=phase_shifts_months,
                    spread=spread,
                    ap_month=full.ap_month,
                )
                record(fc, t, j)
    else:
        raise ValueError(f"unknown scheme {scheme!r}")
    return out


def skill_summary(records: list[dict], lead: int) -> dict[str, float]:
    """Median absolute error of the median and of persistence (sfu, and % of the truth), coverage of the
    5–95 % band and its median half-width, and the median absolute errors of the smoothed Ap (ensemble
    median and persistence), over the records of one lead."""
    r = [x for x in records if x["lead"] == lead]
    if not r:
        return {"n": 0}
    truth = np.array([x["truth"] for x in r])
    med = np.array([x["median"] for x in r])
    lo, hi = np.array([x["p05"] for x in r]), np.array([x["p95"] for x in r])
    per = np.array([x["persistence"] for x in r])
    return {
        "n": len(r),
        "median_abs_err_sfu": float(np.median(np.abs(med - truth))),
        "median_abs_err_pct": float(np.median(np.abs(med - truth) / truth) * 100),
        "persistence_abs_err_sfu": float(np.median(np.abs(per - truth))),
        "coverage": float(np.mean((lo <= truth) & (truth <= hi))),
        "half_width_sfu": float(np.median((hi - lo) / 2)),
        "ap_median_abs_err": float(np.median([abs(x["ap_median"] - x["ap_truth"]) for x in r])),
        "ap_persistence_abs_err": float(np.median([abs(x["ap_persistence"] - x["ap_truth"]) for x in r])),
    }
