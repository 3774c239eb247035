"""Plots of an orbit run (matplotlib, Agg): altitude, perigee and apogee, osculating elements."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import numpy as np

from deorbit.plots import pyplot, save_figure
from deorbit.scenario.base import R_EARTH_EQ_KM
from deorbit.sims.p1.plots import _period_s, orbit_mean
from deorbit.sims.units import DAY_S


def orbit_plots(cols: Mapping[str, np.ndarray], out_dir: Path, title: str = "") -> list[Path]:
    """Writes altitude.png, perigee_apogee.png and elements.png into ``out_dir``; returns their paths."""
    plt = pyplot()
    out_dir = Path(out_dir)
    d = np.asarray(cols["t_s"]) / DAY_S
    paths = []
    fig, ax = plt.subplots(figsize=(7, 3.6))
    ax.plot(d, cols["altitude_km"], lw=0.6, label="geodetic altitude")
    ax.set_xlabel("time (days)")
    ax.set_ylabel("altitude (km)")
    ax.set_title(f"{title}: altitude")
    paths.append(save_figure(fig, out_dir / "altitude.png"))

    fig, ax = plt.subplots(figsize=(7, 3.6))
    # the osculating values swing every orbit (J2): drawn faint, their orbit means bold
    t_s = np.asarray(cols["t_s"], dtype=float)
    period = _period_s(cols["semi_major_axis_km"])
    for key, lab, color, ls in (
        ("apogee_altitude_km", "apogee", "C0", "-"),
        ("perigee_altitude_km", "perigee", "C1", "-"),
        ("semi_major_axis_km", "a − R_E", "C2", "--"),
    ):
        x = np.asarray(cols[key], dtype=float) - (R_EARTH_EQ_KM if key == "semi_major_axis_km" else 0.0)
        ax.plot(d, x, lw=0.4, color=color, alpha=0.25, label=f"{lab} (osculating)")
        ax.plot(d, orbit_mean(t_s, x, period), lw=1.3, color=color, ls=ls, label=f"{lab} (orbit mean)")
    ax.set_xlabel("time (days)")
    ax.set_ylabel("altitude above R_E (km)")
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    ax.set_title(f"{title}: perigee and apogee")
    paths.append(save_figure(fig, out_dir / "perigee_apogee.png"))

    fig, axs = plt.subplots(2, 2, figsize=(9, 5.5), sharex=True, layout="constrained")
    for ax, (key, label) in zip(
        axs.flat,
        [
            ("semi_major_axis_km", "a (km)"),
            ("eccentricity", "e"),
            ("inclination_deg", "i (deg)"),
            ("raan_deg", "RAAN (deg, unwrapped)"),
        ],
    ):
        x = np.asarray(cols[key], dtype=float)
        if key == "raan_deg":  # continuous through 0/360 deg instead of a jump across the panel
            x = np.degrees(np.unwrap(np.radians(x)))
        ax.plot(d, x, lw=0.4, color="C0", alpha=0.3, label="osculating")
        ax.plot(d, orbit_mean(t_s, x, period), lw=1.2, color="C1", label="orbit mean")
        ax.set_ylabel(label)
    axs[0, 0].legend(fontsize=7, loc="upper right")
    for ax in axs[1]:
        ax.set_xlabel("time (days)")
    fig.suptitle(f"{title}: osculating elements (J2 swings each orbit) and their orbit means")
    paths.append(save_figure(fig, out_dir / "elements.png"))
    return paths


__all__ = ["orbit_plots"]
