"""P2 plots (Omar & Bevilacqua 2019): position error and ballistic coefficient over the run (Fig 9), the
ground track near re-entry over coastlines, the guidance's C_b profile with the D3 boom, the guidance
iterations, and the Monte Carlo guidance/tracking error histograms (Fig 8).

Inputs are plain arrays and dicts (see :func:`p2_plots`); every series is optional, so a guidance-only run
(no closed-loop columns) or a run that stopped early still gets its figures.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from deorbit.mapdata import break_at_jumps, draw_coastlines, lon_near
from deorbit.plots import pyplot, save_figure
from deorbit.sims.p2.plots_tracking import cb_profile_plot, tracking_plot
from deorbit.sims.units import HOUR_S

GUIDANCE_STOP_KM = 25.0
"""The guidance stops seeking a better solution once its de-orbit point is this close to the target
(Omar & Bevilacqua 2019, Monte Carlo results with their Fig 8)."""
GROUND_TRACK_SPAN_S = 2.0 * HOUR_S
TRACK_STEP_S = 5.0
"""The drawn ground track's step (the series' is the control step)."""
MEAN_EARTH_RADIUS_KM = 6371.0088
KM_PER_DEG = np.pi * MEAN_EARTH_RADIUS_KM / 180.0
M_PER_KM = 1000.0
PERCENT = 100.0
MIN_ZOOM_HALF_DEG = 0.15
"""Half-height of the window around the target at least (≈ 17 km): points km apart stay apart."""
ZOOM_SPREAD_FACTOR = 1.2
ANTIMERIDIAN_MARGIN_DEG = 60.0
"""A target this close to ±180° gets a world map centred on 180°, else the usual -180..180."""
WORLD_TICK_DEG = 60.0
MAX_COS_LAT_ASPECT = 0.2  # cos(lat) floor for the zoom's aspect ratio near the poles
KIND_COLORS = {"initial": "C0", "inner": "C1", "step": "C2", "final": "C3"}


def _title(title: str, text: str) -> str:
    return f"{title}: {text}" if title else text


def _col(cols: Mapping[str, Any] | None, key: str) -> np.ndarray | None:
    """A column as a float array, or None when it is missing."""
    if cols is None or key not in cols or cols[key] is None:
        return None
    return np.asarray(cols[key], dtype=float)


def _dots(n: int) -> dict:
    """Line style extras that keep a series of a single sample visible."""
    return {"marker": "o", "ms": 3} if n < 2 else {}


def _num(d: Mapping[str, Any] | None, key: str) -> float:
    """A summary value as a float (NaN when missing or None)."""
    v = None if d is None else d.get(key)
    try:
        return float(v) if v is not None else float("nan")
    except (TypeError, ValueError):
        return float("nan")


def _point(summary: Mapping[str, Any] | None, prefix: str) -> tuple[float, float] | None:
    """(lat, lon) of ``<prefix>_lat_deg`` / ``<prefix>_lon_deg``, None if either is missing or NaN."""
    lat, lon = _num(summary, f"{prefix}_lat_deg"), _num(summary, f"{prefix}_lon_deg")
    return (lat, lon) if np.isfinite(lat) and np.isfinite(lon) else None


def great_circle_km(a: tuple[float, float], b: tuple[float, float]) -> float:
    """Great-circle distance (km, mean Earth radius) between two (lat, lon) points in degrees."""
    lat1, lon1, lat2, lon2 = np.radians([a[0], a[1], b[0], b[1]])
    h = np.sin((lat2 - lat1) / 2) ** 2 + np.cos(lat1) * np.cos(lat2) * np.sin((lon2 - lon1) / 2) ** 2
    return float(2.0 * MEAN_EARTH_RADIUS_KM * np.arcsin(np.sqrt(min(h, 1.0))))


def nice_length(x: float) -> float:
    """The largest 1, 2 or 5 times a power of ten not above x (x > 0)."""
    p = 10.0 ** np.floor(np.log10(x))
    return float(max(m * p for m in (1.0, 2.0, 5.0) if m * p <= x))


def p2_plots(
    cols: Mapping[str, Any] | None,
    guidance: Mapping[str, Any] | None,
    summary: Mapping[str, Any] | None,
    out_dir: Path,
    title: str = "",
) -> list[Path]:
    """Writes the P2 figures of one run into ``out_dir`` and returns their paths.

    ``cols``: equal-length columns sampled every control step (``t_s``, ``altitude_km``, ``dx_m``, ``dy_m``,
    ``dz_m``, ``est_dx_m``, ``est_dy_m``, ``cb_guidance_m2_kg``, ``cb_command_m2_kg``, ``cb_actual_m2_kg``,
    ``boom_length_m``, ``motor_on``, ``lat_deg``, ``lon_deg``, ``guidance_lat_deg``, ``guidance_lon_deg``,
    ``density_error``), or None for a guidance-only run. ``guidance``: ``iterations`` (dicts with
    ``iteration``, ``epoch_offset_h``, ``error_km``, ``kind``) and ``cb_profile`` (dicts with ``start_s``,
    ``end_s``, ``cb_m2_kg``). ``summary``: target, predicted and actual re-entry points, errors, C_b bounds.
    Figures: ``fig09_tracking.png`` (only with columns), ``ground_track.png``, ``cb_profile.png``,
    ``guidance_convergence.png``."""
    out = Path(out_dir)
    t = _col(cols, "t_s")
    have_cols = t is not None and t.size > 0
    paths: list[Path] = []
    if have_cols:
        paths.append(tracking_plot(cols, summary, out / "fig09_tracking.png", title))
    paths.append(ground_track_plot(cols if have_cols else None, summary, out / "ground_track.png", title))
    paths.append(
        cb_profile_plot(cols if have_cols else None, guidance, summary, out / "cb_profile.png", title)
    )
    paths.append(convergence_plot(guidance, out / "guidance_convergence.png", title))
    return paths


def _catmull_rom(t: np.ndarray, y: np.ndarray, tq: np.ndarray) -> np.ndarray:
    """Cubic Hermite interpolation of y(t) at tq, slopes by central differences (one-sided at the ends)."""
    slope = np.gradient(y, t, axis=0)
    k = np.clip(np.searchsorted(t, tq, side="right") - 1, 0, t.size - 2)
    h = t[k + 1] - t[k]
    s = ((tq - t[k]) / h)[:, None]
    h00, h10, h01, h11 = 2 * s**3 - 3 * s**2 + 1, s**3 - 2 * s**2 + s, -2 * s**3 + 3 * s**2, s**3 - s**2
    return h00 * y[k] + h10 * h[:, None] * slope[k] + h01 * y[k + 1] + h11 * h[:, None] * slope[k + 1]


def densify_track(
    t_s: np.ndarray, lat_deg: np.ndarray, lon_deg: np.ndarray, step_s: float = TRACK_STEP_S
) -> tuple[np.ndarray, np.ndarray]:
    """A ground track sampled every control step, drawn every ``step_s``: the points as unit vectors,
    interpolated by cubic Hermite in time, so the line passes where the spacecraft does between samples (a
    straight chord between samples minutes apart misses the crossing points by km). Samples with NaN and
    tracks too short are returned as given."""
    t, lat, lon = (np.asarray(a, dtype=float) for a in (t_s, lat_deg, lon_deg))
    ok = np.isfinite(t) & np.isfinite(lat) & np.isfinite(lon)
    if not ok.all() or t.size < 3 or np.any(np.diff(t) <= 0):
        return lat, lon
    la, lo = np.radians(lat), np.radians(lon)
    u = np.column_stack([np.cos(la) * np.cos(lo), np.cos(la) * np.sin(lo), np.sin(la)])
    tq = np.union1d(np.arange(t[0], t[-1], step_s), t)
    v = _catmull_rom(t, u, tq)
    v /= np.linalg.norm(v, axis=1)[:, None]
    return np.degrees(np.arcsin(np.clip(v[:, 2], -1.0, 1.0))), np.degrees(np.arctan2(v[:, 1], v[:, 0]))


def _lon_label(x: float, _pos=None) -> str:
    """Tick label of a longitude shifted past ±180 (200 reads -160)."""
    v = float(lon_near(x, 0.0))
    return f"{180.0 if v == -180.0 and x > 0 else v:g}"  # the right edge of a -180..180 map reads 180


def zoom_window(
    points: list[tuple[float, float]], lon_c: float
) -> tuple[tuple[float, float], tuple[float, float]]:
    """Lon and lat ranges (deg) around the points, about square in km, longitudes near ``lon_c``."""
    lats = np.array([p[0] for p in points])
    lons = lon_near(np.array([p[1] for p in points]), lon_c)
    lat_c = 0.5 * (lats.min() + lats.max())
    lon_mid = 0.5 * (lons.min() + lons.max())
    cos_lat = max(np.cos(np.radians(lat_c)), MAX_COS_LAT_ASPECT)
    extent = max((lons.max() - lons.min()) * cos_lat, lats.max() - lats.min())
    half = max(MIN_ZOOM_HALF_DEG, ZOOM_SPREAD_FACTOR * extent)
    lat_range = (max(-90.0, lat_c - half), min(90.0, lat_c + half))
    lon_half = min(180.0, half / cos_lat)
    return (lon_mid - lon_half, lon_mid + lon_half), lat_range


def _scale_bar(ax, lon_range: tuple[float, float], lat_range: tuple[float, float]) -> None:
    """A north-south bar of a round length in km (a degree of latitude is the same length everywhere)."""
    height_km = (lat_range[1] - lat_range[0]) * KM_PER_DEG
    length_km = nice_length(0.25 * height_km)
    x = lon_range[0] + 0.06 * (lon_range[1] - lon_range[0])
    y0 = lat_range[0] + 0.06 * (lat_range[1] - lat_range[0])
    y1 = y0 + length_km / KM_PER_DEG
    ax.plot([x, x], [y0, y1], color="k", lw=2.0, solid_capstyle="butt")
    ax.text(x, y1, f" {length_km:g} km", fontsize=7, va="bottom", ha="left")


def ground_track_plot(
    cols: Mapping[str, Any] | None, summary: Mapping[str, Any] | None, path: Path, title: str
) -> Path:
    """The last orbits of the spacecraft and the guidance over coastlines (whole Earth, centred on the
    target) and a window around the target, the guidance's predicted and the actual re-entry points,
    with their great-circle distances in the legend and a scale bar."""
    plt = pyplot()
    from matplotlib.ticker import FuncFormatter, MultipleLocator

    target, predicted, actual = (_point(summary, p) for p in ("target", "guidance_reentry", "reentry"))
    tracks = []
    t = _col(cols, "t_s")
    if t is not None and t.size:
        last = t >= t[-1] - GROUND_TRACK_SPAN_S
        for key, lab, style in (
            ("", "spacecraft", {"color": "C0", "lw": 0.9}),
            ("guidance_", "guidance", {"color": "C1", "lw": 0.9, "ls": "--"}),
        ):
            lat, lon = _col(cols, f"{key}lat_deg"), _col(cols, f"{key}lon_deg")
            if lat is not None and lon is not None:
                dlat, dlon = densify_track(t[last], lat[last], lon[last])
                tracks.append((dlat, dlon, f"{lab} (last {GROUND_TRACK_SPAN_S / HOUR_S:g} h)", style))
    points = [p for p in (target, predicted, actual) if p is not None]
    if not points and tracks:
        ok = np.isfinite(tracks[0][0]) & np.isfinite(tracks[0][1])
        if ok.any():
            points = [(float(tracks[0][0][ok][-1]), float(tracks[0][1][ok][-1]))]
    lon_c = points[0][1] if points else 0.0

    marks = []
    if target is not None:
        marks.append((target, "target", {"marker": "*", "color": "C3", "s": 140}))
    if predicted is not None:
        lab = "guidance re-entry"
        if target is not None:
            lab += f": {great_circle_km(predicted, target):.1f} km from target"
        marks.append((predicted, lab, {"marker": "o", "facecolors": "none", "edgecolors": "C1", "s": 60}))
    if actual is not None:
        parts = [
            f"{great_circle_km(actual, ref):.1f} km from {name}"
            for ref, name in ((predicted, "guidance"), (target, "target"))
            if ref is not None
        ]
        lab = "actual re-entry" + (": " + ", ".join(parts) if parts else "")
        marks.append((actual, lab, {"marker": "x", "color": "C0", "s": 60}))

    fig, axs = plt.subplots(1, 2, figsize=(12, 4.8), gridspec_kw={"width_ratios": [1.6, 1.0]})
    world_c = 180.0 if abs(float(lon_near(lon_c, 0.0))) > 180.0 - ANTIMERIDIAN_MARGIN_DEG else 0.0
    world = ((world_c - 180.0, world_c + 180.0), (-90.0, 90.0))
    zoom = zoom_window(points, lon_c) if points else world
    for ax, (lon_range, lat_range) in zip(axs, (world, zoom)):
        center = 0.5 * (lon_range[0] + lon_range[1])
        draw_coastlines(ax, lon_range, lat_range)
        for lat, lon, lab, style in tracks:
            x, y = break_at_jumps(lon_near(lon, center), lat)
            ax.plot(x, y, label=lab, **style, **_dots(x.size))
        for (lat, lon), lab, style in marks:
            ax.scatter([float(lon_near(lon, center))], [lat], label=lab, zorder=5, **style)
        ax.set_xlim(*lon_range)
        ax.set_ylim(*lat_range)
        ax.set_xlabel("longitude (deg)")
        ax.set_ylabel("geodetic latitude (deg)")
        ax.xaxis.set_major_formatter(FuncFormatter(_lon_label))
        if ax is axs[0]:
            ax.xaxis.set_major_locator(MultipleLocator(WORLD_TICK_DEG))
        mid_lat = 0.5 * (lat_range[0] + lat_range[1])
        ax.set_aspect(1.0 / max(np.cos(np.radians(mid_lat)), MAX_COS_LAT_ASPECT), adjustable="box")
    if points:
        (x0, x1), (y0, y1) = zoom
        shift = float(lon_near(0.5 * (x0 + x1), world_c)) - 0.5 * (x0 + x1)
        axs[0].add_patch(plt.Rectangle((x0 + shift, y0), x1 - x0, y1 - y0, fill=False, ec="k", lw=0.6))
        _scale_bar(axs[1], *zoom)
    if tracks or marks:
        axs[1].legend(
            fontsize=7,
            loc="upper center",
            bbox_to_anchor=(0.5, -0.14),
            title="great-circle distances",
            title_fontsize=7,
        )
    g_err = _num(summary, "guidance_error_km")
    tail = f"; guidance error {g_err:.1f} km" if np.isfinite(g_err) else ""
    axs[0].set_title(_title(title, f"ground track near re-entry{tail}"))
    axs[1].set_title("around the target")
    return save_figure(fig, path)


def convergence_plot(guidance: Mapping[str, Any] | None, path: Path, title: str) -> Path:
    """Distance of each guidance solve's de-orbit point from the target (log scale), coloured by the kind
    of solve, with the 25 km stop threshold; crosses where a trajectory below it was replayed as a time
    schedule (that replay decides the stop); the solve's start epoch on a second axis. x is the
    ``iteration`` number where those increase, else the solve's place in the list."""
    plt = pyplot()
    its = list((guidance or {}).get("iterations") or [])
    fig, ax = plt.subplots(figsize=(7.5, 4.2))
    ax.axhline(GUIDANCE_STOP_KM, color="C3", lw=0.8, ls="--", label=f"{GUIDANCE_STOP_KM:g} km stop threshold")
    err = np.array([_num(it, "error_km") for it in its])
    n_bad = int(np.count_nonzero(~np.isfinite(err)))
    if its:
        numbers = np.array([_num(it, "iteration") for it in its])
        x = numbers if np.all(np.isfinite(numbers)) and np.all(np.diff(numbers) > 0) else np.arange(len(its))
        positive = err[np.isfinite(err) & (err > 0)]
        floor = 0.5 * positive.min() if positive.size else 1.0
        y = np.where(np.isfinite(err), np.maximum(err, floor), np.nan)
        ax.plot(x, y, color="0.6", lw=0.6, zorder=1)
        kinds = [str(it.get("kind", "?")) for it in its]
        for kind in dict.fromkeys(kinds):
            sel = np.array([k == kind for k in kinds])
            ax.scatter(x[sel], y[sel], color=KIND_COLORS.get(kind, "C7"), s=44, zorder=3, label=kind)
        replay = np.array([_num(it, "schedule_error_km") for it in its])
        shown = np.isfinite(replay)
        if np.any(shown):
            ax.scatter(
                x[shown],
                np.maximum(replay[shown], floor),
                marker="x",
                color="k",
                s=20,
                zorder=4,
                label="profile replayed as a time schedule (judges the stop)",
            )
        epoch = np.array([_num(it, "epoch_offset_h") for it in its])
        if np.any(np.isfinite(epoch)):
            ax2 = ax.twinx()
            ax2.grid(False)
            ax2.step(x, epoch, where="post", color="0.4", lw=0.6, ls=":")
            ax2.set_ylabel("solve start (h from run start, dotted)", color="0.4")
            ax.set_zorder(ax2.get_zorder() + 1)  # the points above the second axis's line
            ax.patch.set_visible(False)
        ax.set_yscale("log")
        low = np.nanmin(
            np.concatenate([y, np.where(shown, np.maximum(replay, floor), np.nan), [GUIDANCE_STOP_KM]])
        )
        high = np.nanmax(np.concatenate([y, [GUIDANCE_STOP_KM]]))
        ax.set_ylim(0.5 * low, 2.0 * high)  # every point inside the frame, the last one included
        ax.set_xlim(float(np.nanmin(x)) - 0.5, float(np.nanmax(x)) + 0.5)
        ax.set_xlabel("guidance iteration" if x is numbers else "guidance solve (in order)")
    else:
        ax.text(0.5, 0.5, "no guidance iterations", transform=ax.transAxes, ha="center", va="center")
        ax.set_xlabel("guidance iteration")
    ax.set_ylabel("de-orbit point − target (km)")
    ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.16), ncol=3)
    tail = f" ({n_bad} without an error value)" if n_bad else ""
    props = _num(guidance, "propagations")
    count = f"{len(its)} solves" + (f" ({props:.0f} propagations in all)" if np.isfinite(props) else "")
    ax.set_title(_title(title, f"guidance convergence, {count}{tail}"))
    return save_figure(fig, path)


def finite_values(values: Sequence[float | None] | np.ndarray | None) -> tuple[np.ndarray, int]:
    """The finite values as floats and how many were dropped (None, NaN, inf)."""
    raw = [] if values is None else list(values)
    arr = np.array([np.nan if v is None else float(v) for v in raw], dtype=float)
    ok = np.isfinite(arr)
    return arr[ok], int(np.count_nonzero(~ok))


def fig08_histograms(
    guidance_error_km: Sequence[float | None] | np.ndarray | None,
    tracking_error_km_at_120km: Sequence[float | None] | np.ndarray | None,
    out_path: Path,
    title: str = "",
) -> Path:
    """P2 Fig 8 analogue: histograms of the Monte Carlo guidance errors (with the 25 km stop threshold)
    and of the final tracking errors at 120 km geodetic altitude; mean and standard deviation in the
    titles, None/NaN values dropped and counted."""
    plt = pyplot()
    fig, axs = plt.subplots(1, 2, figsize=(10, 3.8))
    for ax, values, name, threshold in (
        (axs[0], guidance_error_km, "guidance error", GUIDANCE_STOP_KM),
        (axs[1], tracking_error_km_at_120km, "final tracking error at 120 km altitude", None),
    ):
        v, dropped = finite_values(values)
        head = f"{name}, {v.size} runs" + (f" ({dropped} dropped)" if dropped else "")
        if v.size:
            ax.hist(v, bins="auto" if v.size > 1 else 1, color="C0", alpha=0.8)
            std = float(np.std(v, ddof=1)) if v.size > 1 else float("nan")
            head += f"\nmean {v.mean():.2f} km, std {std:.2f} km, max {v.max():.1f} km"
        else:
            ax.text(0.5, 0.5, "no values", transform=ax.transAxes, ha="center", va="center")
        if threshold is not None:
            ax.axvline(threshold, color="C3", lw=0.9, ls="--", label=f"{threshold:g} km stop threshold")
            if v.size:
                head += f"; {np.count_nonzero(v < threshold)}/{v.size} below {threshold:g} km"
            ax.legend(fontsize=7)
        ax.set_title(head, fontsize=8)
        ax.set_xlabel(f"{name} (km)")
        ax.set_ylabel("runs")
    fig.suptitle(_title(title, "Monte Carlo guidance and tracking errors (P2 Fig 8)"), y=1.04)
    return save_figure(fig, Path(out_path))
