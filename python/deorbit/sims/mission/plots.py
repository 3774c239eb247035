"""Mission plots: the timeline (phase, operating mode, battery, loads) and the altitude with the C_b."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from deorbit.plots import pyplot, save_figure
from deorbit.sims.units import DAY_S

EVENT_STYLES = {
    "fault": {"color": "r", "ls": "-", "label": "fault detected"},
    "reset": {"color": "k", "ls": ":", "label": "processor reset"},
    "injection": {"color": "m", "ls": "--", "label": "fault injected"},
}
LOADS = ("gps_on", "torquers_on", "motors_on", "downlink_on")
LOAD_NAMES = {
    "gps_on": "GPS",
    "torquers_on": "torquers",
    "motors_on": "boom motors",
    "downlink_on": "downlink",
}


def mission_plots(
    cols: Mapping[str, np.ndarray],
    events: Sequence[Mapping[str, Any]],
    phase_names: Sequence[str],
    out_dir: Path,
    title: str = "",
) -> list[Path]:
    plt = pyplot()
    out = Path(out_dir)
    t = np.asarray(cols["t_days"])
    paths: list[Path] = []

    fig, axs = plt.subplots(3, 1, figsize=(8, 7.0), sharex=True, gridspec_kw={"height_ratios": [2, 1.2, 1.2]})
    axs[0].step(t, cols["phase_code"], where="post", lw=1.0, color="C0")
    axs[0].set_yticks(range(len(phase_names)), phase_names, fontsize=7)
    shown: set[str] = set()
    for e in events:
        style = EVENT_STYLES.get(e["kind"])
        if style is None:
            continue
        label = None if e["kind"] in shown else style["label"]
        shown.add(e["kind"])
        axs[0].axvline(
            e["time_s"] / DAY_S, color=style["color"], ls=style["ls"], lw=1.0, alpha=0.8, label=label
        )
    axs[0].set_ylabel("phase")
    if shown:
        axs[0].legend(loc="lower right", fontsize=7, framealpha=0.9)
    axs[1].plot(t, 100.0 * np.asarray(cols["soc"], dtype=float), lw=0.9, label="charge")
    axs[1].fill_between(
        t,
        0,
        100.0 * np.asarray(cols["shedding"], dtype=float),
        step="post",
        color="orange",
        alpha=0.3,
        label="loads shed",
    )
    axs[1].axhline(50.0, color="k", ls="--", lw=0.6, label="50 %")
    axs[1].set_ylabel("battery charge (%)")
    axs[1].set_ylim(0, 105)  # room above 100 %: a full battery is a line, not the frame
    axs[1].legend(loc="lower left", fontsize=7, ncol=3)
    for k, name in enumerate(LOADS):
        on = np.asarray(cols[name], dtype=float)
        axs[2].fill_between(t, k, k + 0.8 * on, step="post", color=f"C{k}", alpha=0.7, lw=0)
    axs[2].set_yticks([k + 0.4 for k in range(len(LOADS))], [LOAD_NAMES[n] for n in LOADS], fontsize=7)
    axs[2].set_ylim(-0.1, len(LOADS))
    axs[2].set_ylabel("loads on")
    axs[2].set_xlabel("mission elapsed time (days)")
    fig.suptitle(f"{title}: mission timeline" if title else "mission timeline")
    paths.append(save_figure(fig, out / "timeline.png"))

    fig, axs = plt.subplots(2, 1, figsize=(8, 5.5), sharex=True)
    axs[0].plot(t, cols["altitude_km"], lw=0.9)
    axs[0].set_ylabel("altitude (km)")
    axs[1].plot(t, cols["cb_command_m2_kg"], lw=0.5, alpha=0.6, color="C1", label="C_b commanded (tracking)")
    axs[1].plot(t, cols["cb_actual_m2_kg"], lw=0.8, color="C0", zorder=3, label="C_b of the booms")
    axs[1].plot(t, cols["cb_guidance_m2_kg"], lw=1.3, color="k", zorder=4, label="C_b of the guidance")
    axs[1].set_ylabel("C_b (m$^2$/kg)")
    axs[1].set_xlabel("mission elapsed time (days)")
    axs[1].legend(loc="center left", fontsize=7)  # below the full-deployment plateau
    fig.suptitle(f"{title}: altitude and ballistic coefficient")
    paths.append(save_figure(fig, out / "altitude_cb.png"))
    return paths
