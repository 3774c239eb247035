"""The re-entry window on the offline coastline map: the ground track over the 5-95 % window, the median
re-entry point, and the arc between the 5 % and 95 % points along the track (deorbit.mapdata, as the P2
ground-track plots draw the world)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from deorbit.sims.units import DAY_S

WORLD = ((-180.0, 180.0), (-90.0, 90.0))

WIDE_WINDOW_REVOLUTIONS = 15.0
"""Above this many revolutions between the 5 % and 95 % epochs (about a day in LEO) the map shows the band of
latitudes the track covers, not its lines: they fill the band and no point along it is predictable."""


def track_period_s(track: Any) -> float:
    """The mean period of the track, from its equator crossings (two a revolution), where it is sampled
    finely enough to count them (steps of 5 minutes or less) and crosses at least three times; else 90
    minutes (LEO: 87 to 127 minutes)."""
    lat = np.asarray(track.lat_deg)
    t_s = np.asarray(track.t_days) * DAY_S
    span_s = (track.end_days - track.start_days) * DAY_S
    if t_s.size < 2 or span_s <= 0 or np.max(np.diff(t_s)) > 300.0:
        return 5400.0
    at = np.flatnonzero(np.diff(np.signbit(lat)))  # a sign change between samples k and k+1
    if at.size < 3:
        return 5400.0
    return float(2.0 * (t_s[at[-1]] - t_s[at[0]]) / (at.size - 1))  # between the first and last change


def footprint_plot(track: Any, out_path: Path, title: str = "") -> Path:
    """Writes the footprint map of a :class:`~deorbit.exchange.groundtrack.WindowTrack` to ``out_path``."""
    from deorbit.mapdata import break_at_jumps, draw_coastlines
    from deorbit.plots import pyplot, save_figure

    plt = pyplot()
    fig, ax = plt.subplots(figsize=(9.0, 4.8))
    draw_coastlines(ax, *WORLD)
    span = track.end_days - track.start_days
    revs = span * DAY_S / track_period_s(track)
    lat_max = float(np.max(np.abs(track.lat_deg)))
    k = track.median_index
    if revs > WIDE_WINDOW_REVOLUTIONS:
        # Many revolutions between the 5 % and 95 % epochs: the track covers the whole band and where along
        # it the object comes down is not predictable, so the band is drawn, not the lines (which would only
        # paint it over), and the points say that they are nominal.
        ax.axhspan(-lat_max, lat_max, color="tab:orange", alpha=0.25, lw=0,
                   label=f"possible re-entry latitudes, |lat| <= {lat_max:.1f} deg")
        ax.plot([track.lon_deg[k]], [track.lat_deg[k]], "*", color="tab:red", ms=14,
                label="median epoch's point (nominal: any longitude of the band)")
        note = (f"the 5-95 % window spans {span:.4g} days, {revs:.0f} revolutions: "
                "the along-track position at re-entry is unknown")
    else:
        x, y = break_at_jumps(np.asarray(track.lon_deg), np.asarray(track.lat_deg))
        ax.plot(x, y, color="tab:orange", lw=0.8, alpha=0.9, label="ground track over the 5-95 % window")
        ax.plot([track.lon_deg[0]], [track.lat_deg[0]], "v", color="tab:blue", ms=7, label="5 % epoch")
        ax.plot([track.lon_deg[-1]], [track.lat_deg[-1]], "^", color="tab:purple", ms=7, label="95 % epoch")
        ax.plot([track.lon_deg[k]], [track.lat_deg[k]], "*", color="tab:red", ms=14, label="median re-entry")
        note = f"the 5-95 % window spans {span * 24.0:.3g} hours, {revs:.2g} revolutions"
    ax.set_xlim(*WORLD[0])
    ax.set_ylim(*WORLD[1])
    ax.set_aspect("equal")
    ax.set_xlabel("longitude [deg]")
    ax.set_ylabel("latitude [deg]")
    ax.set_title((title + "\n" if title else "re-entry window footprint\n") + note, fontsize=9)
    # below the map: inside, it hides the coastlines and the track under it (the 5 % point often lies there)
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.13), ncol=2, fontsize=7, frameon=False)
    return save_figure(fig, Path(out_path))


__all__ = ["footprint_plot"]
