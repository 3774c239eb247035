"""P1 plots, one per figure of the paper (Morales et al. 2019): tracking error (Fig 3), perigee and
apogee (Fig 5), semi-major axis (Fig 6), quaternions (Fig 7), body rates (Fig 8), dipoles (Fig 9),
thruster activity (Fig 10)."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import numpy as np

from deorbit.plots import pyplot, save_figure
from deorbit.scenario.base import MU_EARTH_M3_S2
from deorbit.sims.units import DAY_S, HOUR_S


def _period_s(sma_km: np.ndarray) -> np.ndarray:
    """Keplerian period (s) of each sample's semi-major axis (NaN where a is not positive)."""
    a_m = np.asarray(sma_km, dtype=float) * 1e3
    with np.errstate(invalid="ignore"):
        return 2.0 * np.pi * np.sqrt(np.where(a_m > 0, a_m, np.nan) ** 3 / MU_EARTH_M3_S2)


def orbit_mean(t_s: np.ndarray, x: np.ndarray, period_s: np.ndarray) -> np.ndarray:
    """Centred moving average of x over one local orbital period (fewer samples at the ends; the
    sample itself where the period is unknown or shorter than the sampling)."""
    t = np.asarray(t_s, dtype=float)
    x = np.asarray(x, dtype=float)
    half = np.nan_to_num(np.asarray(period_s, dtype=float), nan=0.0) / 2.0
    csum = np.concatenate(([0.0], np.cumsum(x)))
    lo = np.searchsorted(t, t - half, side="left")
    hi = np.searchsorted(t, t + half, side="right")
    return (csum[hi] - csum[lo]) / np.maximum(hi - lo, 1)


def p1_plots(cols: Mapping[str, np.ndarray], out_dir: Path, title: str = "") -> list[Path]:
    plt = pyplot()
    out = Path(out_dir)
    t = np.asarray(cols["t_s"])
    d = t / DAY_S
    h = t / HOUR_S
    paths: list[Path] = []

    # Fig 3: tracking error
    fig, axs = plt.subplots(1, 2, figsize=(9, 3.6), layout="constrained")
    early = h <= min(12.0, h[-1])
    axs[0].plot(h[early], cols["tracking_error_deg"][early], lw=0.8)
    axs[0].set_xlabel("time (h)")
    axs[0].set_ylabel("angle between +x_B and B (deg)")
    axs[0].set_title("first hours")
    axs[1].plot(d, cols["tracking_error_deg"], lw=0.4)
    axs[1].set_xlabel("time (days)")
    axs[1].set_title("whole run")
    fig.suptitle(f"{title}: field-tracking error (P1 Fig 3)")
    paths.append(save_figure(fig, out / "fig03_tracking_error.png"))

    # Fig 5: perigee / apogee, osculating (J2 short-period band) and averaged over one orbit
    fig, ax = plt.subplots(figsize=(7, 3.6))
    period = _period_s(cols["energy_semi_major_axis_km"])
    for key, lab, color in (("apogee_altitude_km", "apogee", "C0"), ("perigee_altitude_km", "perigee", "C1")):
        ax.plot(d, cols[key], lw=0.3, color=color, alpha=0.35, label=f"{lab} (osculating)")
        ax.plot(d, orbit_mean(t, cols[key], period), lw=1.2, color=color, label=f"{lab} (orbit mean)")
    ax.axhline(100.0, color="k", lw=0.6, ls=":", label="100 km")
    ax.set_xlabel("time (days)")
    ax.set_ylabel("altitude above R_E (km)")
    ax.legend()
    ax.set_title(f"{title}: perigee and apogee (P1 Fig 5)")
    paths.append(save_figure(fig, out / "fig05_perigee_apogee.png"))

    # Fig 6: semi-major axis
    fig, axs = plt.subplots(1, 2, figsize=(9, 3.6), layout="constrained")
    axs[0].plot(d, cols["semi_major_axis_km"], lw=0.4, color="0.6", label="osculating")
    axs[0].plot(d, cols["energy_semi_major_axis_km"], lw=0.9, label="from energy (J2 incl.)")
    axs[0].set_xlabel("time (days)")
    axs[0].set_ylabel("a (km)")
    axs[0].legend()
    zoom = d <= min(d[0] + 0.5, d[-1])
    axs[1].plot(h[zoom], cols["semi_major_axis_km"][zoom], lw=0.5, color="0.6", label="osculating")
    axs[1].plot(h[zoom], cols["energy_semi_major_axis_km"][zoom], lw=1.0, label="from energy")
    axs[1].set_xlabel("time (h)")
    axs[1].set_title("first 12 h: staircase (thrust on half of each orbit)", fontsize=9)
    fig.suptitle(f"{title}: semi-major axis (P1 Fig 6)")
    paths.append(save_figure(fig, out / "fig06_semi_major_axis.png"))

    # Fig 7: quaternions
    fig, axs = plt.subplots(4, 1, figsize=(7, 6), sharex=True)
    for k, (ax, part) in enumerate(zip(axs, ("x", "y", "z", "scalar"))):
        ax.plot(d, cols[f"q{k + 1}"], lw=0.3)
        ax.set_ylabel(f"q{k + 1} ({part})")
        ax.set_ylim(-1.05, 1.05)
    axs[-1].set_xlabel("time (days)")
    fig.suptitle(f"{title}: attitude quaternion, ECI to body (P1 Fig 7)")
    paths.append(save_figure(fig, out / "fig07_quaternions.png"))

    # Fig 8: body rates
    fig, ax = plt.subplots(figsize=(7, 3.6))
    for k, lab in zip(("wx_rad_s", "wy_rad_s", "wz_rad_s"), ("ω_x", "ω_y", "ω_z")):
        ax.plot(d, np.degrees(cols[k]), lw=0.4, label=lab)
    ax.set_xlabel("time (days)")
    ax.set_ylabel("body rate (deg/s)")
    ax.legend()
    ax.set_title(f"{title}: body rates (P1 Fig 8)")
    paths.append(save_figure(fig, out / "fig08_body_rates.png"))

    # Fig 9: dipoles
    fig, axs = plt.subplots(1, 2, figsize=(9, 3.6), layout="constrained")
    for k, lab in zip(("mx_A_m2", "my_A_m2", "mz_A_m2"), ("m_x", "m_y", "m_z")):
        axs[0].plot(h[early], cols[k][early], lw=0.7, label=lab)
        axs[1].plot(d, cols[k], lw=0.3, label=lab)
    axs[0].set_xlabel("time (h)")
    axs[0].set_ylabel("commanded dipole (A m²)")
    axs[0].legend()
    axs[1].set_xlabel("time (days)")
    fig.suptitle(f"{title}: magnetorquer dipoles (P1 Fig 9)")
    paths.append(save_figure(fig, out / "fig09_dipoles.png"))

    # Fig 10: thruster activity over a few orbits
    fig, ax = plt.subplots(figsize=(7, 3.6))
    span = h <= min(h[0] + 5.0, h[-1])
    ax.step(h[span], cols["thruster_on"][span], where="post", lw=0.9, label="thruster ON")
    ax2 = ax.twinx()
    ax2.plot(h[span], cols["b_lvlh_x_nT"][span] / 1000.0, color="C1", lw=0.8, label="B_x LVLH")
    ax2.axhline(0.0, color="C1", lw=0.5, ls=":")
    ax.set_xlabel("time (h)")
    ax.set_ylabel("thruster")
    ax.set_yticks([0.0, 1.0], ["OFF", "ON"])
    ax2.set_ylabel("onboard B_x in LVLH (µT)")
    lines = ax.get_legend_handles_labels()[0] + ax2.get_legend_handles_labels()[0]
    ax.legend(lines, [ln.get_label() for ln in lines], loc="upper left", fontsize=8)
    ax.set_title(f"{title}: thruster activity (P1 Fig 10); duty {np.mean(cols['thruster_on']):.2f}")
    paths.append(save_figure(fig, out / "fig10_thruster_activity.png"))
    return paths
