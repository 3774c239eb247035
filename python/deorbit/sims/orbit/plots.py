"""Plots of an orbit run (matplotlib, Agg): altitude, perigee and apogee, osculating elements."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import numpy as np

from deorbit.plots import _plt, _save
from deorbit.scenario.base import R_EARTH_EQ_KM
from deorbit.sims.units import DAY_S


def orbit_plots(cols: Mapping[str, np.ndarray], out_dir: Path, title: str = "") -> list[Path]:
    """Writes altitude.png, perigee_apogee.png and elements.png into ``out_dir``; returns their paths."""
    plt = _plt()
    out_dir = Path(out_dir)
    d = np.asarray(cols["t_s"]) / DAY_S
    paths = []
    fig, ax = plt.subplots(figsize=(7, 3.6))
    ax.plot(d, cols["altitude_km"], lw=0.6, label="geodetic altitude")
    ax.set_xlabel("time (days)")
    ax.set_ylabel("altitude (km)")
    ax.set_title(f"{title}: altitude")
    paths.append(_save(fig, out_dir / "altitude.png"))

    fig, ax = plt.subplots(figsize=(7, 3.6))
    ax.plot(d, cols["apogee_altitude_km"], lw=1.0, label="apogee")
    ax.plot(d, cols["perigee_altitude_km"], lw=1.0, label="perigee")
    ax.plot(d, cols["semi_major_axis_km"] - R_EARTH_EQ_KM, lw=0.8, ls="--", label="a − R_E")
    ax.set_xlabel("time (days)")
    ax.set_ylabel("altitude above R_E (km)")
    ax.legend()
    ax.set_title(f"{title}: perigee and apogee")
    paths.append(_save(fig, out_dir / "perigee_apogee.png"))

    fig, axs = plt.subplots(2, 2, figsize=(8, 5), sharex=True)
    for ax, (key, label) in zip(
        axs.flat,
        [
            ("semi_major_axis_km", "a (km)"),
            ("eccentricity", "e"),
            ("inclination_deg", "i (deg)"),
            ("raan_deg", "RAAN (deg)"),
        ],
    ):
        ax.plot(d, cols[key], lw=0.7)
        ax.set_ylabel(label)
    for ax in axs[1]:
        ax.set_xlabel("time (days)")
    fig.suptitle(f"{title}: osculating elements")
    paths.append(_save(fig, out_dir / "elements.png"))
    return paths


__all__ = ["orbit_plots"]
