"""The four ``--space-weather`` modes of a lifetime prediction (docs/models.md#space-weather-as-it-was-known).

Every mode ends as CSSI-format tables that the core reads (``space_weather_file``), so one mechanism
drives both propagators:

* ``as-of``: the observed table up to the day before the epoch's UTC day (a day is known once it has
  ended), then a forecast made from that history alone (:mod:`deorbit.lifetime.solar_cycle`): a median
  table and one table per ensemble member. The centred 81-day means of the last 40 observed days are
  formed again with the forecast for their future half. Nothing dated on or after the epoch's day is read.
* ``observed``: the shipped table after the epoch too (a hindcast diagnostic).
* ``file:PATH``: a user's CSSI table, its predicted sections included.
* ``constant``: F10.7, F10.7a and Ap held constant.

Tables beyond the horizon a table covers are continued by repeating its last 11 years (as CSSI repeats its
mean cycle); the label says so. Tables are written into a cache directory under a name made of the hash of
their content; files not used for a week are removed.
"""

from __future__ import annotations

import contextlib
import hashlib
import math
import os
import tempfile
import time
from datetime import UTC, datetime
from functools import lru_cache
from numbers import Real
from pathlib import Path
from typing import Any

import numpy as np

from deorbit._io import atomic_path
from deorbit.errors import DataError, InputError
from deorbit.lifetime import cssi
from deorbit.lifetime import solar_cycle as sc
from deorbit.sims.units import DAY_S

MODES = ("as-of", "observed", "file:PATH", "constant")
CONSTANT_HISTORY_DAYS = 3660
"""How far before the epoch a constant table reaches: the longest fit window (fit_span_days <= 3650) and a
margin, so that the fit of a tracking history, which starts before the epoch, runs on the same indices."""
#: Observed days written before the epoch (the core needs 3; plots and short back-steps use more).
HISTORY_DAYS = 120
#: Days of the forecast written as daily rows (the rest as monthly rows, as CSSI does).
DAILY_FORECAST_DAYS = 180
#: Length of the stretch repeated to continue a table past its end (one mean solar cycle).
REPEAT_MONTHS = 132
MAX_HORIZON_YEARS = 300.0
#: Days before the epoch that `series()` holds (for plots).
PLOT_HISTORY_DAYS = 730
CACHE_MAX_AGE_S = 7 * DAY_S
#: The cache is trimmed (oldest first) to this size when a table is written.
CACHE_MAX_BYTES = 2 * 1024**3
#: A table may miss at most this many days in a row (the core's rule: the previous day holds).
MAX_GAP_DAYS = 31
_MJD0 = datetime(1858, 11, 17, tzinfo=UTC)
_F107_OBS, _CTR81_OBS, _LST81_OBS, _F107_ADJ, _AP = 30, 31, 32, 26, 22


def _utc_mjd(at: datetime | str) -> float:
    if isinstance(at, str):
        try:
            at = datetime.fromisoformat(at)
        except ValueError:
            raise InputError(f"invalid epoch {at!r}: expected an ISO 8601 UTC time") from None
    if not isinstance(at, datetime):
        raise InputError(f"invalid epoch {at!r}: expected a datetime")
    if at.tzinfo is None:
        at = at.replace(tzinfo=UTC)
    return (at - _MJD0).total_seconds() / DAY_S


def _iso_day(mjd: int) -> str:
    y, m, d = cssi.date_of_mjd(int(mjd))
    return f"{y:04d}-{m:02d}-{d:02d}"


def shipped_table_text() -> str:
    """The shipped CSSI table (data/space_weather/SpaceWeather-All-v1.2.txt), as compiled into the core."""
    from deorbit import _native

    return _native.shipped_space_weather_text()


@lru_cache(maxsize=1)
def shipped_rows() -> cssi.CssiRows:
    return cssi.parse_table(shipped_table_text(), "shipped space-weather table")


def default_cache_dir() -> Path:
    return Path(tempfile.gettempdir()) / "deorbit" / "space-weather"


def write_cached(text: str, cache_dir: Path) -> str:
    """Write `text` as ``sw-<hash>.txt`` in `cache_dir` (atomically, once) and return its path; files
    there unused for a week are removed."""
    cache_dir.mkdir(parents=True, exist_ok=True)
    path = cache_dir / f"sw-{hashlib.sha256(text.encode()).hexdigest()[:24]}.txt"
    now = time.time()
    if path.exists():
        os.utime(path, (now, now))
        return str(path)
    with atomic_path(path) as tmp:
        tmp.write_text(text, encoding="utf-8")
    _trim_cache(cache_dir, now, keep=path)
    return str(path)


def _trim_cache(cache_dir: Path, now: float, keep: Path) -> None:
    """Remove tables and campaign indexes unused for a week, then the oldest tables until the cache is under
    its size bound."""
    for f in cache_dir.glob("index-*.json"):  # (a stale index is ignored anyway: its key is a day's)
        with contextlib.suppress(OSError):
            if now - f.stat().st_mtime > CACHE_MAX_AGE_S:
                f.unlink(missing_ok=True)
    files = []
    for f in cache_dir.glob("sw-*.txt"):
        try:
            st = f.stat()
        except OSError:
            continue
        if f != keep and now - st.st_mtime > CACHE_MAX_AGE_S:
            f.unlink(missing_ok=True)
        else:
            files.append((st.st_mtime, st.st_size, f))
    total = sum(size for _, size, _ in files)
    for _, size, f in sorted(files):
        if total <= CACHE_MAX_BYTES:
            break
        if f != keep:
            f.unlink(missing_ok=True)
            total -= size


def _code_fingerprint() -> str:
    """What the as-of tables are computed by: the modules that build them and the core that holds the shipped
    table (size and modification time of each file), so that an index written by other code is not used."""
    import deorbit._native as native

    parts = []
    for f in (Path(__file__), Path(cssi.__file__), Path(sc.__file__), Path(__file__).with_name("as_of.py"),
              Path(native.__file__)):
        try:
            st = f.stat()
            parts.append(f"{f.name}:{st.st_size}:{st.st_mtime_ns}")
        except OSError:
            parts.append(f"{f.name}:?")
    return ";".join(parts)


def _index_path(key: str, cache_dir: Path) -> Path:
    return cache_dir / f"index-{hashlib.sha256(key.encode()).hexdigest()[:24]}.json"


class IndexedTables:
    """The table files of a source written by another process (:meth:`SpaceWeatherSource.write_index`): all a
    dispersed run needs (:meth:`table_path`), without building the forecast again."""

    def __init__(self, paths: dict[str, Any]):
        self._median, self._members = paths["median"], paths["members"]
        self.n_members = len(self._members)

    def table_path(self, member: int | None = None) -> str:
        if member is None:
            return self._median
        if not (isinstance(member, int) and 0 <= member < self.n_members):
            raise InputError(
                f"invalid space-weather member {member!r}: expected None or 0 to {self.n_members - 1}"
            )
        return self._members[member]


def _read_index(key: str, cache_dir: Path) -> IndexedTables | None:
    """The index of `key` if one is there, names `key` and all its files exist; else None."""
    import json

    try:
        data = json.loads(_index_path(key, cache_dir).read_text(encoding="utf-8"))
        if data.get("key") != key:
            return None
        paths = [data["median"], *data["members"]]
        if not all(isinstance(p, str) and Path(p).is_file() for p in paths):
            return None
        return IndexedTables(data)
    except (OSError, ValueError, KeyError, TypeError, AttributeError):
        return None


class SpaceWeatherSource:
    """Tables for the core plus the series they hold (for plots). Build with :func:`space_weather_source`."""

    def __init__(self, mode: str, label: str, texts, n_members: int, series: dict, cache_dir: Path):
        self.mode, self.label, self.n_members = mode, label, n_members
        self._texts, self._series, self._cache_dir = texts, series, cache_dir
        self._paths: dict[int | None, str] = {}
        #: what :func:`space_weather_source` was asked for (as-of: an index of the tables may be written)
        self.index_key: str | None = None

    def write_index(self) -> None:
        """Writes every table (the median and each member) into the cache and an index of them under
        :attr:`index_key`, so that the worker processes of a campaign asking :func:`space_weather_source`
        the same question (``tables_only``) read the files instead of computing the forecast again (the
        tables are the same: the index is found only for the same day, horizon, phase shifts and code)."""
        import json

        if self.index_key is None:
            return
        data = {
            "key": self.index_key,
            "median": self.table_path(None),
            "members": [self.table_path(m) for m in range(self.n_members)],
        }
        with atomic_path(_index_path(self.index_key, self._cache_dir)) as tmp:
            tmp.write_text(json.dumps(data), encoding="utf-8")

    def table_text(self, member: int | None = None) -> str:
        """The CSSI text of the median table (None) or of ensemble member 0..n_members-1."""
        if member is not None and not (isinstance(member, int) and 0 <= member < self.n_members):
            raise InputError(
                f"invalid space-weather member {member!r}: expected None or 0 to {self.n_members - 1}"
            )
        return self._texts(member)

    def table_path(self, member: int | None = None) -> str:
        """A CSSI file for the core (written on first use, into the cache directory)."""
        if member not in self._paths:
            text = self.table_text(member)
            try:
                self._paths[member] = write_cached(text, self._cache_dir)
            except OSError as exc:
                raise DataError(
                    f"space-weather cache directory {self._cache_dir}: {exc.strerror or exc}"
                ) from None
        return self._paths[member]

    def series(self) -> dict[str, np.ndarray]:
        """Daily ``date`` (datetime64[D]) with ``f107_observed``, ``ap_observed`` (NaN where not
        used as observed) and ``f107_median``, ``f107_p05``, ``f107_p95``, ``ap_median``, ``ap_p05``,
        ``ap_p95`` (NaN before the epoch; the band is the median where there is no ensemble)."""
        return {k: v.copy() for k, v in self._series.items()}


def space_weather_source(
    mode: str,
    at_utc: datetime | str,
    *,
    horizon_years: float,
    f107: float | None = None,
    f107a: float | None = None,
    ap: float | None = None,
    path: str | None = None,
    observed_path: str | None = None,
    cache_dir: str | os.PathLike | None = None,
    phase_shifts_months: tuple[int, ...] = sc.DEFAULT_PHASE_SHIFTS_MONTHS,
    tables_only: bool = False,
) -> SpaceWeatherSource | IndexedTables:
    """The indices a prediction at `at_utc` uses, for `horizon_years` after it.

    `mode` is ``as-of``, ``observed``, ``constant`` (with `f107`, `f107a`, `ap`) or ``file:PATH`` (or
    ``file`` with `path`). `observed_path` replaces the shipped observed table (as-of, observed).
    `tables_only`: the caller needs only :meth:`~SpaceWeatherSource.table_path` (a campaign's run): an as-of
    source whose tables another process has written with an index (:meth:`SpaceWeatherSource.write_index`)
    is then returned as :class:`IndexedTables`, without computing the forecast."""
    if not isinstance(mode, str):
        raise InputError(f"invalid --space-weather {mode!r}: expected one of {', '.join(MODES)}")
    if mode.startswith("file:"):
        mode, path = "file", mode[5:]
    if mode not in ("as-of", "observed", "constant", "file"):
        raise InputError(f"invalid --space-weather {mode!r}: expected one of {', '.join(MODES)}")
    if not (isinstance(horizon_years, Real) and 0.0 < horizon_years <= MAX_HORIZON_YEARS):
        raise InputError(
            f"invalid horizon_years {horizon_years!r}: expected more than 0 and at most {MAX_HORIZON_YEARS:g} years"
        )
    t = _utc_mjd(at_utc)
    if not math.isfinite(t):
        raise InputError(f"invalid epoch {at_utc!r}")
    day = math.floor(t)
    end_day = math.ceil(t + horizon_years * 365.25) + 1
    cache = Path(cache_dir) if cache_dir is not None else default_cache_dir()
    given = [n for n, v in (("--f107", f107), ("--f107a", f107a), ("--ap", ap)) if v is not None]
    if mode == "constant":
        return _constant(day, end_day, f107, f107a, ap, cache)
    if given:
        raise InputError(f"invalid {', '.join(given)}: only with --space-weather constant")
    if mode == "file":
        if not path:
            raise InputError("invalid --space-weather file:PATH: no PATH given")
        rows = cssi.read_table(path, "--space-weather file")
        return _whole_table("file", f"file {path}", rows, day, end_day, cache)
    key = None
    if mode == "as-of" and observed_path is None:
        key = repr(("as-of", day, end_day, tuple(phase_shifts_months), _code_fingerprint()))
        if tables_only:
            indexed = _read_index(key, cache)
            if indexed is not None:
                return indexed
    if observed_path is None:
        rows = shipped_rows()
    else:
        rows = cssi.read_table(observed_path, "observed space-weather table")
    if mode == "observed":
        what = "shipped table" if observed_path is None else observed_path
        return _whole_table("observed", f"observed ({what})", rows, day, end_day, cache)
    from deorbit.lifetime.as_of import as_of_source

    source = as_of_source(rows, t, end_day, cache, phase_shifts_months)
    source.index_key = key
    return source


def _constant(day, end_day, f107, f107a, ap, cache) -> SpaceWeatherSource:
    from deorbit.schema import limits

    lim = limits()
    vals = {}
    for flag, key, v in (
        ("--f107", "environment.f107", f107),
        ("--f107a", "environment.f107a", f107a),
        ("--ap", "environment.ap", ap),
    ):
        lo, hi, _, _, _ = lim[key]
        if v is None:
            raise InputError(f"invalid --space-weather constant: {flag} is required")
        if not (isinstance(v, Real) and not isinstance(v, bool) and math.isfinite(v) and lo <= v <= hi):
            raise InputError(f"invalid {flag} {v!r}: expected a number from {lo:g} to {hi:g}")
        vals[flag] = float(v)
    f, fa, a = vals["--f107"], vals["--f107a"], vals["--ap"]
    start = day - 4 - CONSTANT_HISTORY_DAYS  # (the fit of a tracking history propagates from before the epoch)
    first_month = int(sc.month_of_mjd(np.array([start]))[0])
    last_month = int(sc.month_of_mjd(np.array([end_day]))[0])
    rows = []
    for m in range(first_month, last_month + 1):
        mjd = int(sc.mjd_of_month_start(m))
        row = cssi.format_row(mjd, np.zeros(8), 0.0, (f, fa, fa), (f, fa, fa))
        tok = row.split()
        # exact values (the fixed format would round Ap to an integer and F10.7 to 0.1 sfu)
        tok[14:23] = [f"{a:.6g}"] * 9
        tok[30:33] = [f"{f:.6g}", f"{fa:.6g}", f"{fa:.6g}"]
        rows.append(" ".join(tok))
    text = cssi.table_text(
        ["deorbit constant space weather", f"F10.7 {f:g}, F10.7a {fa:g}, Ap {a:g}"],
        {"MONTHLY_PREDICTED": rows},
    )
    dates = np.arange(day, end_day)
    nan = np.full(dates.size, np.nan)
    series = _series(dates, nan, nan, np.full(dates.size, f), np.full(dates.size, a))
    label = f"constant F10.7 {f:g} sfu, F10.7a {fa:g} sfu, Ap {a:g}"
    return SpaceWeatherSource("constant", label, lambda _m: text, 1, series, cache)


def _series(dates, f_obs, a_obs, f_med, a_med, f_lo=None, f_hi=None, a_lo=None, a_hi=None) -> dict:
    return {
        "date": (np.asarray(dates, dtype=np.int64) - 40587).astype("datetime64[D]"),  # MJD 40587 = 1970-01-01
        "f107_observed": f_obs,
        "ap_observed": a_obs,
        "f107_median": f_med,
        "f107_p05": f_med if f_lo is None else f_lo,
        "f107_p95": f_med if f_hi is None else f_hi,
        "ap_median": a_med,
        "ap_p05": a_med if a_lo is None else a_lo,
        "ap_p95": a_med if a_hi is None else a_hi,
    }


def _daily(rows: cssi.CssiRows, where: str) -> tuple[int, np.ndarray]:
    """(first MJD, (days, 33) values) of a table, every day filled as the core fills it."""
    first, last = int(rows.mjd.min()), int(rows.mjd.max())
    monthly = rows.rows("MONTHLY_PREDICTED")
    if monthly.size:
        last = max(
            last, int(sc.mjd_of_month_start(sc.month_of_mjd(np.array([rows.mjd[monthly[-1]]]))[0] + 1)) - 1
        )
    out = np.full((last - first + 1, cssi.N_COLUMNS), np.nan)
    for k, i in enumerate(monthly):
        end = rows.mjd[monthly[k + 1]] if k + 1 < monthly.size else last + 1
        out[rows.mjd[i] - first : min(end, rows.mjd[i] + 31) - first] = rows.values[i]
    daily = np.flatnonzero(rows.section != cssi.SECTIONS.index("MONTHLY_PREDICTED"))
    out[rows.mjd[daily] - first] = rows.values[daily]
    gap = 0
    for j in range(1, out.shape[0]):
        if np.isnan(out[j, 0]):
            gap += 1
            if gap > MAX_GAP_DAYS:
                raise DataError(
                    f"{where}: more than {MAX_GAP_DAYS} days missing after {_iso_day(first + j - gap)}"
                )
            out[j] = out[j - 1]
        else:
            gap = 0
    return first, out


def _whole_table(mode, label, rows, day, end_day, cache) -> SpaceWeatherSource:
    first, vals = _daily(rows, label)
    last = first + vals.shape[0] - 1
    if not (first + 3 <= day <= last):
        raise InputError(
            f"invalid epoch {_iso_day(day)}: outside the {label} table, which covers {_iso_day(first + 3)} to {_iso_day(last)}"
        )
    obs = rows.rows("OBSERVED")
    last_obs = int(rows.mjd[obs].max()) if obs.size else first - 1
    header = [f"deorbit space weather: {label}"]
    extra = ""
    if end_day > last:
        extra, more = _repeat_tail(first, vals, end_day)
        vals = np.concatenate([vals, more])
        header.append(f"continued after {_iso_day(last)} by repeating its last 11 years of monthly means")
        label += f", its last 11 years repeated after {_iso_day(last)}"
    text = cssi.table_text(header, {}) + "\n".join(_raw_lines(rows)) + "\n" + extra
    if mode == "observed" and end_day > last_obs:
        label += f"; observed to {_iso_day(last_obs)}, the table's predictions after"
    lo = max(first, day - PLOT_HISTORY_DAYS)
    dates = np.arange(lo, min(end_day, first + vals.shape[0] - 1) + 1)
    v = vals[lo - first : lo - first + dates.size]
    is_obs = dates <= last_obs
    f, a = v[:, _F107_OBS], v[:, _AP]
    after = dates >= day
    series = _series(
        dates,
        np.where(is_obs, f, np.nan),
        np.where(is_obs, a, np.nan),
        np.where(after, f, np.nan),
        np.where(after, a, np.nan),
    )
    return SpaceWeatherSource(mode, label, lambda _m: text, 1, series, cache)


def _raw_lines(rows: cssi.CssiRows) -> list[str]:
    out, current = [], -1
    for sec, line in zip(rows.section, rows.lines, strict=True):
        if sec != current:
            if current >= 0:
                out.append(f"END {cssi.SECTIONS[current]}")
            out.append(f"BEGIN {cssi.SECTIONS[sec]}")
            current = sec
        out.append(line)
    out.append(f"END {cssi.SECTIONS[current]}")
    return out


def _repeat_tail(first: int, vals: np.ndarray, end_day: int) -> tuple[str, np.ndarray]:
    """A second MONTHLY_PREDICTED section that repeats the table's last 11 years of monthly means, and
    its values day by day (as the core fills them) from the day after the table's last."""
    mjd = first + np.arange(vals.shape[0])
    months = sc.month_of_mjd(mjd)
    full = np.unique(months)[1:-1] if np.unique(months).size > 2 else np.unique(months)
    means = np.array([vals[months == m].mean(axis=0) for m in full[-REPEAT_MONTHS:]])
    out, daily = [], []
    m = int(months[-1]) + 1
    k = 0
    while (start := int(sc.mjd_of_month_start(m))) <= end_day + 31:
        v = means[k % means.shape[0]]
        out.append(
            cssi.format_row(
                start,
                np.full(8, v[_AP]),
                v[_AP],
                (v[_F107_OBS], v[_CTR81_OBS], v[_LST81_OBS]),
                (v[_F107_ADJ], v[28], v[29]),
            )
        )
        daily.append(np.repeat(v[None, :], int(sc.mjd_of_month_start(m + 1)) - start, axis=0))
        m, k = m + 1, k + 1
    days = np.concatenate(daily)
    gap = int(sc.mjd_of_month_start(int(months[-1]) + 1)) - (
        first + vals.shape[0]
    )  # days the last value holds
    days = np.concatenate([np.repeat(vals[-1:], gap, axis=0), days])
    return "\n".join(["BEGIN MONTHLY_PREDICTED", *out, "END MONTHLY_PREDICTED"]) + "\n", days


def plot_space_weather(source: SpaceWeatherSource, ax_f107, ax_ap) -> None:
    """Observed indices, forecast median and 5–95 % band of a source on two matplotlib axes."""
    s = source.series()
    for ax, key, name in ((ax_f107, "f107", "F10.7 (sfu)"), (ax_ap, "ap", "Ap")):
        ax.plot(s["date"], s[f"{key}_observed"], color="0.3", lw=0.6, label="observed")
        ax.fill_between(
            s["date"], s[f"{key}_p05"], s[f"{key}_p95"], color="C0", alpha=0.25, lw=0, label="forecast 5–95 %"
        )
        ax.plot(s["date"], s[f"{key}_median"], color="C0", lw=1.0, label="forecast median")
        ax.set_ylabel(name)
        ax.grid(True, alpha=0.3)
    ax_f107.set_title(source.label, fontsize="small")
    ax_f107.legend(loc="upper right", fontsize="small")


__all__ = ["MODES", "SpaceWeatherSource", "plot_space_weather", "shipped_table_text", "space_weather_source"]
