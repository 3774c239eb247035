"""Mission plots: the timeline (phase, operating mode, battery, loads) and the altitude with the C_b."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from deorbit.plots import _plt, _save
from deorbit.sims.units import DAY_S


def mission_plots(cols: Mapping[str, np.ndarray], events: Sequence[Mapping[str, Any]], phase_names: Sequence[str],
                  out_dir: Path, title: str = "") -> list[Path]:
    plt = _plt()
    out = Path(out_dir)
    t = np.asarray(cols["t_days"])
    paths: list[Path] = []

    fig, axs = plt.subplots(3, 1, figsize=(8, 6.5), sharex=True, gridspec_kw={"height_ratios": [2, 1.2, 1]})
    axs[0].step(t, cols["phase_code"], where="post", lw=1.0)
    axs[0].set_yticks(range(len(phase_names)), phase_names, fontsize=7)
    for e in events:
        if e["kind"] in ("fault", "reset", "injection"):
            axs[0].axvline(e["time_s"] / DAY_S, color="r" if e["kind"] != "injection" else "m", lw=0.6,
                           alpha=0.6)
    axs[0].set_ylabel("phase")
    axs[0].set_title("phase (red: faults and resets, magenta: injections)", fontsize=8)
    axs[1].plot(t, 100.0 * np.asarray(cols["soc"]), lw=0.9, label="charge")
    axs[1].fill_between(t, 0, 100 * np.asarray(cols["shedding"]), step="post", color="orange", alpha=0.3,
                        label="shedding")
    axs[1].axhline(50.0, color="k", ls="--", lw=0.6)
    axs[1].set_ylabel("battery (%)")
    axs[1].set_ylim(0, 100)
    axs[1].legend(loc="lower left", fontsize=7)
    for k, name in enumerate(("gps_on", "torquers_on", "motors_on", "downlink_on")):
        axs[2].step(t, np.asarray(cols[name]) * 0.8 + k, where="post", lw=0.9, label=name.removesuffix("_on"))
    axs[2].set_yticks([])
    axs[2].set_ylabel("loads on")
    axs[2].legend(loc="upper right", fontsize=6, ncol=4)
    axs[2].set_xlabel("mission elapsed time (days)")
    fig.suptitle(f"{title}: mission timeline")
    paths.append(_save(fig, out / "timeline.png"))

    fig, axs = plt.subplots(2, 1, figsize=(8, 5.5), sharex=True)
    axs[0].plot(t, cols["altitude_km"], lw=0.9)
    axs[0].set_ylabel("altitude (km)")
    axs[1].plot(t, cols["cb_actual_m2_kg"], lw=0.8, label="C_b of the booms")
    axs[1].plot(t, cols["cb_command_m2_kg"], lw=0.6, alpha=0.8, label="C_b commanded (tracking)")
    axs[1].plot(t, cols["cb_guidance_m2_kg"], lw=0.6, alpha=0.8, label="C_b of the guidance")
    axs[1].set_ylabel("C_b (m$^2$/kg)")
    axs[1].set_xlabel("mission elapsed time (days)")
    axs[1].legend(loc="upper left", fontsize=7)
    fig.suptitle(f"{title}: altitude and ballistic coefficient")
    paths.append(_save(fig, out / "altitude_cb.png"))
    return paths
