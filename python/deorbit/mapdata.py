"""Coastlines for plain longitude/latitude plots (no map-projection library).

The outline is the shipped ``python/deorbit/data/ne_110m_coastlines.txt`` (inside the package, so wheels carry it) (Natural Earth 1:110m land/sea
outline, public domain; made by ``scripts/make_coastlines.py``, listed in ``data/PROVENANCE.md``), read on
first use. Its longitudes lie in [-180, 180]; :func:`draw_coastlines` shifts polylines by ±360° so that a
view window may run past the antimeridian, e.g. ``lon_range=(170, 200)``.
"""

from __future__ import annotations

import functools
import warnings
from collections.abc import Iterable
from pathlib import Path

import numpy as np

COASTLINE_FILE = Path(__file__).resolve().parent / "data" / "ne_110m_coastlines.txt"
FULL_TURN_DEG = 360.0
HALF_TURN_DEG = 180.0
WORLD_LON_RANGE_DEG = (-180.0, 180.0)
WORLD_LAT_RANGE_DEG = (-90.0, 90.0)
COAST_STYLE = {"color": "0.55", "lw": 0.6, "zorder": 0.5}


def parse_polylines(text: str) -> list[np.ndarray]:
    """Polylines from ``lon lat`` lines, blank lines between polylines, ``#`` lines ignored."""
    lines: list[np.ndarray] = []
    current: list[tuple[float, float]] = []
    for raw in text.splitlines():
        s = raw.strip()
        if s.startswith("#"):
            continue
        if not s:
            if current:
                lines.append(np.array(current, dtype=float))
                current = []
            continue
        lon, lat = s.split()
        current.append((float(lon), float(lat)))
    if current:
        lines.append(np.array(current, dtype=float))
    return lines


@functools.lru_cache(maxsize=1)
def _cached(path: Path) -> tuple[np.ndarray, ...]:
    lines = parse_polylines(path.read_text())
    for line in lines:
        line.setflags(write=False)
    return tuple(lines)


def coastlines() -> list[np.ndarray]:
    """The shipped coastline polylines, each an (n, 2) array of lon, lat in degrees (read once, cached;
    the arrays are read-only). Raises ``FileNotFoundError`` when the data file is not installed."""
    return list(_cached(COASTLINE_FILE))


def lon_near(lon_deg: np.ndarray | float, center_deg: float) -> np.ndarray:
    """Longitudes shifted by whole turns into [center − 180, center + 180)."""
    lon = np.asarray(lon_deg, dtype=float)
    return center_deg + np.mod(lon - center_deg + HALF_TURN_DEG, FULL_TURN_DEG) - HALF_TURN_DEG


def break_at_jumps(lon_deg: np.ndarray, lat_deg: np.ndarray, jump_deg: float = HALF_TURN_DEG):
    """Copies of a track with NaN inserted where the longitude jumps by more than ``jump_deg`` between
    samples (a wrap at the window's edge), so a plotted line does not streak across the map."""
    lon = np.asarray(lon_deg, dtype=float)
    lat = np.asarray(lat_deg, dtype=float)
    if lon.size < 2:
        return lon.copy(), lat.copy()
    cut = np.flatnonzero(np.abs(np.diff(lon)) > jump_deg) + 1
    return np.insert(lon, cut, np.nan), np.insert(lat, cut, np.nan)


def window_shifts(lon_min: float, lon_max: float, lon_range: tuple[float, float]) -> list[float]:
    """The shifts (multiples of 360°) that bring a span [lon_min, lon_max] into overlap with lon_range."""
    lo, hi = sorted(float(v) for v in lon_range)
    k_lo = int(np.floor((lo - lon_max) / FULL_TURN_DEG))
    k_hi = int(np.ceil((hi - lon_min) / FULL_TURN_DEG))
    return [
        k * FULL_TURN_DEG
        for k in range(k_lo, k_hi + 1)
        if lon_max + k * FULL_TURN_DEG >= lo and lon_min + k * FULL_TURN_DEG <= hi
    ]


def coastlines_in_window(
    lon_range: tuple[float, float] | None = None,
    lat_range: tuple[float, float] | None = None,
    lines: Iterable[np.ndarray] | None = None,
) -> list[np.ndarray]:
    """The polylines (shifted by ±360° where needed) whose bounding box meets the window; the window's
    longitudes may lie outside [-180, 180] (e.g. (170, 200) across the antimeridian)."""
    lon_range = WORLD_LON_RANGE_DEG if lon_range is None else lon_range
    lat_lo, lat_hi = sorted(WORLD_LAT_RANGE_DEG if lat_range is None else lat_range)
    out: list[np.ndarray] = []
    for line in coastlines() if lines is None else lines:
        if line[:, 1].max() < lat_lo or line[:, 1].min() > lat_hi:
            continue
        for shift in window_shifts(line[:, 0].min(), line[:, 0].max(), lon_range):
            out.append(line + np.array([shift, 0.0]) if shift else line)
    return out


def draw_coastlines(
    ax,
    lon_range: tuple[float, float] | None = None,
    lat_range: tuple[float, float] | None = None,
    **style,
) -> int:
    """Draw the coastlines on a matplotlib axes in plain lon/lat degrees (x = longitude). With a range
    given, the axes limits are set to it; the longitude window may cross the antimeridian (values beyond
    ±180 are fine). ``style`` overrides the line style (``color``, ``lw``, ...). Returns the number of
    polylines drawn (0, with a warning, when the coastline data is not installed)."""
    from matplotlib.collections import LineCollection

    try:
        lines = coastlines_in_window(lon_range, lat_range)
    except FileNotFoundError:
        warnings.warn(f"coastline data not found at {COASTLINE_FILE}; map drawn without it", stacklevel=2)
        lines = []
    kw = dict(COAST_STYLE)
    kw.update(style)
    if "color" in kw:
        kw["colors"] = kw.pop("color")
    if "lw" in kw:
        kw["linewidths"] = kw.pop("lw")
    if lines:
        ax.add_collection(LineCollection(lines, **kw), autolim=False)
    if lon_range is not None:
        ax.set_xlim(*sorted(lon_range))
    if lat_range is not None:
        ax.set_ylim(*sorted(lat_range))
    return len(lines)


__all__ = [
    "COASTLINE_FILE",
    "break_at_jumps",
    "coastlines",
    "coastlines_in_window",
    "draw_coastlines",
    "lon_near",
    "parse_polylines",
    "window_shifts",
]
