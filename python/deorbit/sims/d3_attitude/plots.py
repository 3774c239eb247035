"""D3 dart attitude plots: body rates, pointing errors, boom lengths and the torques."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import numpy as np

from deorbit.plots import pyplot, save_figure

MIN_S = 60.0


def d3_attitude_plots(
    cols: Mapping[str, np.ndarray], out_dir: Path, title: str = "", threshold_rpm: float = 1.0
) -> list[Path]:
    plt = pyplot()
    out = Path(out_dir)
    t = np.asarray(cols["t_s"]) / MIN_S
    paths: list[Path] = []

    fig, axs = plt.subplots(2, 1, figsize=(7, 5), sharex=True)
    for a in "xyz":
        axs[0].plot(t, cols[f"w{a}_deg_s"], lw=0.8, label=f"ω_{a}")
    axs[0].set_ylabel("body rate (deg/s)")
    axs[0].legend(loc="upper right", fontsize=8)
    axs[1].semilogy(t, np.maximum(cols["rate_rpm"], 1e-6), lw=0.8, label="|ω|")
    axs[1].axhline(threshold_rpm, color="k", ls="--", lw=0.8, label=f"{threshold_rpm:g} RPM")
    axs[1].set_ylabel("rate (RPM)")
    axs[1].set_xlabel("time (min)")
    axs[1].legend(loc="upper right", fontsize=8)
    fig.suptitle(f"{title}: body rates")
    paths.append(save_figure(fig, out / "rates.png"))

    fig, ax = plt.subplots(figsize=(7, 3.6))
    ax.plot(t, cols["velocity_error_deg"], lw=0.8, label="+z to velocity")
    ax.plot(t, cols["nadir_error_deg"], lw=0.8, label="min-inertia axis to vertical")
    ax.axhline(15.0, color="k", ls="--", lw=0.8, label="15 deg")
    ax.set_ylabel("pointing error (deg)")
    ax.set_xlabel("time (min)")
    peak = np.nanmax(np.r_[cols["velocity_error_deg"], cols["nadir_error_deg"], 15.0])
    ax.set_ylim(0.0, min(180.0, 1.1 * float(peak)))
    ax.legend(loc="upper right", fontsize=8)
    ax.set_title(f"{title}: pointing errors")
    paths.append(save_figure(fig, out / "pointing_errors.png"))

    fig, ax = plt.subplots(figsize=(7, 3.2))
    for n, lab in (("px", "+x"), ("py", "+y"), ("mx", "-x"), ("my", "-y")):
        ax.plot(t, cols[f"boom_{n}_m"], lw=1.0, label=f"boom {lab}")
    ax.set_ylabel("boom length (m)")
    ax.set_xlabel("time (min)")
    ax.legend(loc="lower right", fontsize=8)
    ax.set_title(f"{title}: boom lengths")
    paths.append(save_figure(fig, out / "boom_lengths.png"))

    fig, ax = plt.subplots(figsize=(7, 3.4))
    for key, lab in (
        ("aero_torque_N_m", "aerodynamic"),
        ("gravity_gradient_torque_N_m", "gravity gradient"),
        ("magnetic_torque_N_m", "torquers"),
    ):
        tau = np.asarray(cols[key], dtype=float)
        # a torque that is exactly zero (torquers switched off) has no place on a log axis: leave a gap
        ax.semilogy(t, np.where(tau > 0.0, tau, np.nan), lw=0.8, label=lab)
        off = bool(np.any(tau <= 0.0)) and key == "magnetic_torque_N_m"
    ax.set_ylabel("torque magnitude |τ| (N m)")
    ax.set_xlabel("time (min)")
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8)
    ax.set_title(f"{title}: torques" + (" (no line: torquers off)" if off else ""))
    paths.append(save_figure(fig, out / "torques.png"))
    return paths


__all__ = ["d3_attitude_plots"]
