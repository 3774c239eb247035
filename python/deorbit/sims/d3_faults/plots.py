"""Plot of a d3_faults run (matplotlib, Agg): boom length (true, estimated, commanded), motor current and
encoder counts, with the fault onset and its detection marked."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from deorbit.plots import pyplot, save_figure

MA_PER_A = 1e3


def deployer_plot(cols: Mapping[str, np.ndarray], summary: Mapping[str, Any], path: Path, title: str = "") -> Path:
    """Writes the three-panel plot to ``path``; returns it."""
    plt = pyplot()
    t = np.asarray(cols["t_s"])
    fig, axs = plt.subplots(3, 1, figsize=(8, 7), sharex=True)
    axs[0].plot(t, cols["length_m"], lw=1.2, label="true length")
    axs[0].plot(t, cols["estimate_m"], lw=0.9, ls="--", label="software estimate")
    axs[0].plot(t, cols["command_m"], lw=0.8, ls=":", label="command")
    axs[0].set_ylabel("boom length (m)")
    axs[0].legend(fontsize=8)
    axs[1].plot(t, np.asarray(cols["current_A"]) * MA_PER_A, lw=0.6)
    axs[1].set_ylabel("motor current (mA)")
    axs[2].plot(t, cols["counts"], lw=0.8)
    axs[2].set_ylabel("encoder counts")
    axs[2].set_xlabel("time (s)")
    marks = [(summary.get("fault_onset_s"), "onset", "tab:red"), (summary.get("detection_time_s"), "detected",
                                                                   "tab:green")]
    for when, label, color in marks:
        if when is not None:
            for ax in axs:
                ax.axvline(when, color=color, lw=0.8, ls="--", label=label if ax is axs[1] else None)
    if any(m[0] is not None for m in marks):
        axs[1].legend(fontsize=8)
    code = summary.get("detected_code") or "none detected"
    kind = summary.get("fault_kind")
    what = "no fault injected" if kind in (None, "none") else f"fault {kind} injected"
    fig.suptitle(f"{title}: {what}; detected: {code}" if title else f"{what}; detected: {code}")
    return save_figure(fig, path)


__all__ = ["deployer_plot"]
