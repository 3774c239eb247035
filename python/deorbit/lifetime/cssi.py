"""Reading and writing CelesTrak CSSI-format space-weather tables (the format the core reads).

Columns (1-based, FORMAT(I4,I3,I3,I5,I3,8I3,I4,8I4,I4,F4.1,I2,I4,F6.1,I2,5F6.1)): 1–3 date, 4 Bartels
rotation, 5 day of rotation, 6–13 Kp×10, 14 sum, 15–22 the eight 3-hourly ap, 23 Ap, 24 Cp, 25 C9, 26
ISN, 27 F10.7 adjusted to 1 AU, 28 flux qualifier, 29–30 adjusted 81-day centred / last-81-day mean,
31 observed F10.7, 32–33 observed centred / last 81-day means. The core reads 15–23, 31 and 32.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from deorbit.errors import DataError

#: Files larger than this are refused before reading (the full CelesTrak table is ≈ 3.5 MB).
MAX_TABLE_BYTES = 64 * 1024 * 1024
#: Data columns of a row.
N_COLUMNS = 33
_NAMES = (
    ["year", "month", "day", "Bartels rotation", "day of rotation"]
    + [f"Kp {k + 1}" for k in range(8)]
    + ["Kp sum"]
    + [f"ap {k + 1}" for k in range(8)]
    + ["Ap", "Cp", "C9", "ISN", "F10.7 adjusted", "flux qualifier", "Ctr81 adjusted", "Lst81 adjusted"]
    + ["F10.7 observed", "Ctr81 observed", "Lst81 observed"]
)
_INT_COLUMNS = frozenset(range(5))
SECTIONS = ("OBSERVED", "DAILY_PREDICTED", "MONTHLY_PREDICTED")
#: Bartels rotation 1 began on 1832-02-08 (MJD).
_BARTELS_EPOCH_MJD = -9779
#: ap at the 28 Kp levels 0o, 0+, 1-, 1o, ... 9o (Kp × 10 rounded: 0, 3, 7, 10, ...).
_AP_OF_KP = (
    0,
    2,
    3,
    4,
    5,
    6,
    7,
    9,
    12,
    15,
    18,
    22,
    27,
    32,
    39,
    48,
    56,
    67,
    80,
    94,
    111,
    132,
    154,
    179,
    207,
    236,
    300,
    400,
)
_KP10 = tuple(round(10 * i / 3) for i in range(28))


@dataclass
class CssiRows:
    """The rows of one table, in file order of sections, each as 33 numbers."""

    mjd: np.ndarray  # int64
    values: np.ndarray  # (rows, 33) float
    section: np.ndarray  # index into SECTIONS
    lines: list[str]  # the original text of each row

    def rows(self, section: str) -> np.ndarray:
        return np.flatnonzero(self.section == SECTIONS.index(section))


def mjd_of_date(year: int, month: int, day: int) -> int:
    a = (14 - month) // 12
    y, m = year + 4800 - a, month + 12 * a - 3
    return day + (153 * m + 2) // 5 + 365 * y + y // 4 - y // 100 + y // 400 - 32045 - 2400001


def date_of_mjd(mjd: int) -> tuple[int, int, int]:
    j = mjd + 2400001 + 68569
    n = 4 * j // 146097
    j -= (146097 * n + 3) // 4
    y = 4000 * (j + 1) // 1461001
    j = j - 1461 * y // 4 + 31
    m = 80 * j // 2447
    d = j - 2447 * m // 80
    j = m // 11
    return 100 * (n - 49) + y + j, m + 2 - 12 * j, d


def read_table(path: str, what: str = "space-weather file") -> CssiRows:
    """Parse a CSSI file; errors name the file, the line and the column. A file read before (same
    path, size and modification time) is not parsed again."""
    try:
        st = os.stat(path)
    except OSError as exc:
        raise DataError(f"{what} {path}: {exc.strerror or exc}") from None
    if st.st_size > MAX_TABLE_BYTES:
        raise DataError(f"{what} {path}: {st.st_size} bytes, more than the {MAX_TABLE_BYTES} allowed")
    return _read_table(os.path.abspath(path), st.st_size, st.st_mtime_ns, what, path)


@lru_cache(maxsize=4)
def _read_table(abspath: str, _size: int, _mtime_ns: int, what: str, path: str) -> CssiRows:
    from deorbit._input import read_bounded_text

    # (bounded as it is read too: a device such as /dev/zero has no size to check beforehand)
    text = read_bounded_text(abspath, what, MAX_TABLE_BYTES, DataError)
    return parse_table(text, f"{what} {path}")


def parse_table(text: str, where: str) -> CssiRows:
    fast = _parse_table_fast(text)
    if fast is not None:
        return fast
    return _parse_table_checked(text, where)


def _data_lines(text: str):
    """(line number, stripped line, raw line, section index) of every data row."""
    section = -1
    for no, raw in enumerate(text.splitlines(), start=1):
        line = raw.strip()
        if line.startswith("BEGIN "):
            name = line[6:].strip()
            section = SECTIONS.index(name) if name in SECTIONS else -1
            continue
        if line.startswith("END "):
            section = -1
        if section < 0 or not line or line.startswith("#"):
            continue
        yield no, line, raw, section


def _parse_table_fast(text: str) -> CssiRows | None:
    """The table converted in bulk (numpy), or None where any row breaks a rule: the row-by-row parse then
    finds it and names the line (the same values where every row is good)."""
    rows = list(_data_lines(text))
    if not rows:
        return None
    values = _values_uniform([line for _, line, _, _ in rows])
    if values is None:  # rows of different numbers of columns, or a token np.loadtxt does not take
        tokens = [line.split()[:N_COLUMNS] for _, line, _, _ in rows]
        if min(len(t) for t in tokens) < N_COLUMNS:
            return None
        if not all(x.isdigit() for t in tokens for x in t[:5]):  # the integer columns: digits only
            return None
        try:
            values = np.array([x for t in tokens for x in t], dtype=float).reshape(len(tokens), N_COLUMNS)
        except ValueError:
            return None
    ints = values[:, :5].astype(np.int64)
    if not (np.isfinite(values).all() and (values >= 0.0).all()):
        return None
    month, day = ints[:, 1], ints[:, 2]
    if not ((month >= 1) & (month <= 12) & (day >= 1) & (day <= 31)).all():
        return None
    y = ints[:, 0]
    a = (14 - month) // 12
    yy, mm = y + 4800 - a, month + 12 * a - 3
    mjd = day + (153 * mm + 2) // 5 + 365 * yy + yy // 4 - yy // 100 + yy // 400 - 32045 - 2400001
    section = np.array([r[3] for r in rows])
    same = section[1:] == section[:-1]
    if (same & (np.diff(mjd) <= 0)).any():
        return None
    return CssiRows(mjd.astype(np.int64), values, section, [raw.rstrip("\n") for _, _, raw, _ in rows])


def _values_uniform(lines: list[str]) -> np.ndarray | None:
    """The first N_COLUMNS numbers of every row where all rows hold the same number (at least N_COLUMNS) of
    whitespace-separated tokens, the first five digits only: read by np.loadtxt (in C; each token converted
    as float() converts it); None otherwise, or where np.loadtxt does not take a token (the caller then
    splits row by row)."""
    if not "".join(t for line in lines for t in line.split(None, 5)[:5]).isdigit():
        return None  # (tokens are never empty: their concatenation is digits only if each one is)
    try:
        values = np.loadtxt(lines, dtype=float, comments=None, ndmin=2)
    except ValueError:
        return None
    if values.shape != (len(lines), values.shape[1]) or values.shape[1] < N_COLUMNS:
        return None
    return np.ascontiguousarray(values[:, :N_COLUMNS])


def _parse_table_checked(text: str, where: str) -> CssiRows:
    mjd: list[int] = []
    values: list[list[float]] = []
    sections: list[int] = []
    lines: list[str] = []
    for no, line, raw, section in _data_lines(text):
        row = _parse_row(line, f"{where}: line {no}")
        day = mjd_of_date(int(row[0]), int(row[1]), int(row[2]))
        if mjd and section == sections[-1] and day <= mjd[-1]:
            raise DataError(f"{where}: line {no}: date {line[:10]} is not after the row before it")
        mjd.append(day)
        values.append(row)
        sections.append(section)
        lines.append(raw.rstrip("\n"))
    if not mjd:
        raise DataError(f"{where}: no OBSERVED or PREDICTED rows (is it a CSSI space-weather table?)")
    return CssiRows(np.asarray(mjd, dtype=np.int64), np.asarray(values), np.asarray(sections), lines)


def _parse_row(line: str, where: str) -> list[float]:
    tok = line.split()
    if len(tok) < N_COLUMNS:
        raise DataError(f"{where}: expected {N_COLUMNS} columns, found {len(tok)}")
    out: list[float] = []
    for i, t in enumerate(tok[:N_COLUMNS]):
        try:
            v = float(int(t)) if i in _INT_COLUMNS else float(t)
        except ValueError:
            kind = "an integer" if i in _INT_COLUMNS else "a number"
            raise DataError(f"{where}: column {i + 1} ({_NAMES[i]}) `{t}` is not {kind}") from None
        if not (math.isfinite(v) and v >= 0.0):
            raise DataError(f"{where}: column {i + 1} ({_NAMES[i]}) must be finite and >= 0, got {t}")
        out.append(v)
    if not (1 <= out[1] <= 12 and 1 <= out[2] <= 31):
        raise DataError(f"{where}: bad date {tok[0]}-{tok[1]}-{tok[2]}")
    return out


@lru_cache(maxsize=4096)
def kp10_of_ap(ap: float) -> int:
    """Kp × 10 (CSSI convention, thirds rounded) of the Kp level whose ap is nearest to `ap`."""
    k = min(range(len(_AP_OF_KP)), key=lambda i: abs(_AP_OF_KP[i] - ap))
    return _KP10[k]


#: kp10_of_ap of the whole numbers 0..400 (the rows' rounded 3-hourly ap), looked up instead of searched
_KP10_OF_INT_AP = tuple(kp10_of_ap(a) for a in range(_AP_OF_KP[-1] + 1))


def _kp10_of_int(ap: int) -> int:
    return _KP10_OF_INT_AP[ap] if 0 <= ap < len(_KP10_OF_INT_AP) else kp10_of_ap(ap)


def distance_factor(mjd: int) -> float:
    """(Sun–Earth distance / 1 AU)²: adjusted F10.7 = observed × this (a two-term Kepler series)."""
    mean_anomaly = 2.0 * math.pi * (mjd - 51547.5 - 2.0) / 365.2596  # perihelion ≈ 3 January
    r = 1.0 - 0.016709 * math.cos(mean_anomaly) - 0.00014 * math.cos(2.0 * mean_anomaly)
    return r * r


def format_row(
    mjd: int, ap3: np.ndarray, ap: float, f107: tuple[float, float, float], adj: tuple[float, float, float]
) -> str:
    """One forecast row: 3-hourly ap (rounded), Ap, observed (F10.7, Ctr81, Lst81) and adjusted ones.

    Kp comes from ap through the standard table; Cp, C9 and ISN are not forecast and are written 0."""
    y, m, d = date_of_mjd(mjd)
    n = mjd - _BARTELS_EPOCH_MJD
    ap3i = [round(a) for a in np.asarray(ap3, dtype=float).tolist()]
    if ap3i and ap3i.count(ap3i[0]) == len(ap3i):  # a forecast day: one value in all eight slots
        k = _kp10_of_int(ap3i[0])
        kp_text, kp_sum, ap_text = f"{k:3d}" * len(ap3i), k * len(ap3i), f"{ap3i[0]:4d}" * len(ap3i)
    else:
        kp = [_kp10_of_int(a) for a in ap3i]
        kp_text, kp_sum, ap_text = "".join(f"{k:3d}" for k in kp), sum(kp), "".join(f"{a:4d}" for a in ap3i)
    apd = round(float(ap))
    return (
        f"{y:4d} {m:02d} {d:02d}{n // 27 + 1:5d}{n % 27 + 1:3d}"
        + kp_text
        + f"{kp_sum:4d}"
        + ap_text
        + f"{apd:4d}{0.0:4.1f}{0:2d}{0:4d}{adj[0]:6.1f}{0:2d}{adj[1]:6.1f}{adj[2]:6.1f}"
        + f"{f107[0]:6.1f}{f107[1]:6.1f}{f107[2]:6.1f}"
    )


@lru_cache(maxsize=65536)
def _row_date(mjd: int) -> str:
    """The date and Bartels columns of a row (the same days recur in every member's table of an ensemble)."""
    y, m, d = date_of_mjd(mjd)
    n = mjd - _BARTELS_EPOCH_MJD
    return f"{y:4d} {m:02d} {d:02d}{n // 27 + 1:5d}{n % 27 + 1:3d}"


@lru_cache(maxsize=4096)
def _row_ap(ap: int) -> str:
    """Kp × 10 (eight slots and their sum), ap (eight slots and the daily Ap) of a forecast day whose eight
    3-hourly ap are all `ap`, then Cp, C9, ISN (0) and the adjusted F10.7's format string."""
    k = _kp10_of_int(ap)
    return f"{k:3d}" * 8 + f"{8 * k:4d}" + f"{ap:4d}" * 8 + f"{ap:4d}{0.0:4.1f}{0:2d}{0:4d}"


def format_rows(
    mjd: np.ndarray, ap: np.ndarray, f107: tuple[np.ndarray, ...], adj: tuple[np.ndarray, ...]
) -> list[str]:
    """:func:`format_row` of many forecast days at once, each with one ap in all eight slots (the same text:
    ``format_row(mjd[i], np.full(8, ap[i]), ap[i], (f107[0][i], ...), (adj[0][i], ...))``)."""
    days = np.asarray(mjd, dtype=np.int64).tolist()
    aps = [round(a) for a in np.asarray(ap, dtype=float).tolist()]
    cols = [np.asarray(c, dtype=float).tolist() for c in (*adj, *f107)]
    if not all(len(c) == len(days) for c in (aps, *cols)):
        raise ValueError("format_rows: columns of different lengths")
    # "%6.1f" formats a float as the format spec "6.1f" does (the same conversion)
    return [
        f"{_row_date(d)}{_row_ap(a)}%6.1f 0%6.1f%6.1f%6.1f%6.1f%6.1f" % (a0, a1, a2, f0, f1, f2)
        for d, a, a0, a1, a2, f0, f1, f2 in zip(days, aps, *cols, strict=True)
    ]


def with_centred(line: str, ctr81_obs: float, ctr81_adj: float) -> str:
    """An observed row with its two centred 81-day means replaced (the rest as published)."""
    head, middle, tail = _observed_parts(line)
    return f"{head}{ctr81_adj:6.1f}{middle}{ctr81_obs:6.1f}{tail}"


@lru_cache(maxsize=4096)
def _observed_parts(line: str) -> tuple[str, str, str]:
    """An observed row re-formatted, split around its two centred means (the same rows recur in every
    member's table of an ensemble)."""
    tok = line.split()
    y, m, d = (int(t) for t in tok[:3])
    head = f"{y:4d} {m:02d} {d:02d}{int(tok[3]):5d}{int(tok[4]):3d}"
    kp = "".join(f"{int(t):3d}" for t in tok[5:13]) + f"{int(tok[13]):4d}"
    ap = "".join(f"{int(float(t)):4d}" for t in tok[14:23])
    rest = f"{float(tok[23]):4.1f}{int(tok[24]):2d}{int(tok[25]):4d}{float(tok[26]):6.1f}{int(tok[27]):2d}"
    return head + kp + ap + rest, f"{float(tok[29]):6.1f}{float(tok[30]):6.1f}", f"{float(tok[32]):6.1f}"


def table_text(header: list[str], sections: dict[str, list[str]]) -> str:
    """A whole table: DATATYPE line, `#` comment lines, then each non-empty section."""
    out = ["DATATYPE CssiSpaceWeather", "VERSION 1.2"] + [f"# {h}" for h in header]
    for name in SECTIONS:
        rows = sections.get(name) or []
        if rows:
            out += [f"NUM_{name}_POINTS {len(rows)}", f"BEGIN {name}", *rows, f"END {name}"]
    return "\n".join(out) + "\n"


__all__ = [
    "MAX_TABLE_BYTES",
    "CssiRows",
    "date_of_mjd",
    "format_row",
    "mjd_of_date",
    "parse_table",
    "read_table",
]
