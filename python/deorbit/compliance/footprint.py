"""The re-entry window on the offline coastline map: the ground track over the 5-95 % window, the median
re-entry point, and the arc between the 5 % and 95 % points along the track (deorbit.mapdata, as the P2
ground-track plots draw the world)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

WORLD = ((-180.0, 180.0), (-90.0, 90.0))


def footprint_plot(track: Any, out_path: Path, title: str = "") -> Path:
    """Writes the footprint map of a :class:`~deorbit.exchange.groundtrack.WindowTrack` to ``out_path``."""
    from deorbit.mapdata import break_at_jumps, draw_coastlines
    from deorbit.plots import pyplot, save_figure

    plt = pyplot()
    fig, ax = plt.subplots(figsize=(9.0, 4.8))
    draw_coastlines(ax, *WORLD)
    x, y = break_at_jumps(np.asarray(track.lon_deg), np.asarray(track.lat_deg))
    ax.plot(x, y, color="tab:orange", lw=0.6, alpha=0.8, label="ground track over the 5-95 % window")
    k = track.median_index
    ax.plot([track.lon_deg[0]], [track.lat_deg[0]], "v", color="tab:blue", ms=7, label="5 % epoch")
    ax.plot([track.lon_deg[-1]], [track.lat_deg[-1]], "^", color="tab:purple", ms=7, label="95 % epoch")
    ax.plot([track.lon_deg[k]], [track.lat_deg[k]], "*", color="tab:red", ms=14, label="median re-entry")
    ax.set_xlim(*WORLD[0])
    ax.set_ylim(*WORLD[1])
    ax.set_aspect("equal")
    ax.set_xlabel("longitude [deg]")
    ax.set_ylabel("latitude [deg]")
    span = track.end_days - track.start_days
    ax.set_title(title or f"re-entry window footprint ({span:.2f} days between 5 % and 95 %)", fontsize=9)
    ax.legend(loc="lower left", fontsize=7)
    return save_figure(fig, Path(out_path))


__all__ = ["footprint_plot"]
