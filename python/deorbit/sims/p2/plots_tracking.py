"""P2 plots over time: the Fig 9 analogue (position error, ballistic coefficient, density error and the
filter's estimate of it) and the guidance's C_b profile with the boom.

The loop tracks the guidance down to the spacecraft's 120 km crossing; after it, both fall uncontrolled at
the terminal C_b to 90 km. That part is drawn, shaded, but does not set the scale of the tracking panel
(its largest error is written on the figure instead), and the crossing is marked on every panel.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from deorbit.plots import pyplot, save_figure
from deorbit.sims.units import DAY_S, HOUR_S

M_PER_KM = 1000.0
PERCENT = 100.0
SCALE_PAD = 0.12
"""Fraction of the tracked data's span added above and below it in the tracking panel."""
DEVICE_BOUND_STYLES = {
    "cb_min_m2_kg": ("device min (booms in)", {"color": "tab:red", "ls": "--", "lw": 0.9}),
    "cb_max_m2_kg": ("device max (booms out)", {"color": "tab:purple", "ls": "-.", "lw": 0.9}),
}
COMPONENTS = {"x": ("δx radial", "C0"), "y": ("δy along-track", "C1"), "z": ("δz cross-track", "C2")}


def _col(cols: Mapping[str, Any] | None, key: str) -> np.ndarray | None:
    if cols is None or key not in cols or cols[key] is None:
        return None
    return np.asarray(cols[key], dtype=float)


def _num(d: Mapping[str, Any] | None, key: str) -> float:
    v = None if d is None else d.get(key)
    try:
        return float(v) if v is not None else float("nan")
    except (TypeError, ValueError):
        return float("nan")


def _dots(n: int) -> dict:
    return {"marker": "o", "ms": 3} if n < 2 else {}


def _title(title: str, text: str) -> str:
    return f"{title}: {text}" if title else text


def control_end_h(summary: Mapping[str, Any] | None) -> float:
    """Hours from the start to the spacecraft's 120 km crossing (NaN without one)."""
    return _num(summary, "reentry_days") * DAY_S / HOUR_S


def device_bounds(ax, summary: Mapping[str, Any] | None) -> None:
    """The device's C_b range, each bound in its own style."""
    for key, (label, style) in DEVICE_BOUND_STYLES.items():
        v = _num(summary, key)
        if np.isfinite(v):
            ax.axhline(v, label=f"{label} {v:.4g}", **style)


def _mark_control_end(axs, t_end_h: float, h: np.ndarray) -> None:
    if not np.isfinite(t_end_h):
        return
    for ax in axs:
        ax.axvline(
            t_end_h,
            color="0.3",
            lw=0.8,
            ls=":",
            label="120 km crossing: control ends" if ax is axs[0] else None,
        )
        if h.size and h[-1] > t_end_h:
            ax.axvspan(t_end_h, h[-1], color="0.85", alpha=0.6, lw=0)


def _tracking_limits(ax, h: np.ndarray, series: list[np.ndarray], t_end_h: float) -> str:
    """Y limits from the tracked samples (t <= the 120 km crossing); a note when later ones go off scale."""
    tracked = h <= t_end_h if np.isfinite(t_end_h) else np.ones(h.size, dtype=bool)
    inside = [s[tracked] for s in series]
    values = np.concatenate([v[np.isfinite(v)] for v in inside]) if inside else np.array([])
    if values.size == 0:
        return ""
    lo, hi = float(values.min()), float(values.max())
    pad = SCALE_PAD * max(hi - lo, 1e-3)
    ax.set_ylim(lo - pad, hi + pad)
    after = [s[~tracked] for s in series]
    rest = np.concatenate([v[np.isfinite(v)] for v in after]) if after else np.array([])
    if rest.size and (rest.max() > hi + pad or rest.min() < lo - pad):
        return f"after control ends: up to {np.max(np.abs(rest)):.2f} km (off scale)"
    return ""


def tracking_plot(cols: Mapping[str, Any], summary: Mapping[str, Any] | None, path: Path, title: str) -> Path:
    """Fig 9 analogue: position error vs the guidance (LVLH components and norm, with the navigation
    estimate), the ballistic coefficient (guidance, commanded, actual, device bounds) and, where given,
    the density error the tracker compensates beside the filter's estimate of it."""
    plt = pyplot()
    h = _col(cols, "t_s") / HOUR_S
    dots = _dots(h.size)
    t_end = control_end_h(summary)
    density = _col(cols, "density_error")
    with_density = density is not None and np.any(np.isfinite(density))
    ratios = [2.0, 2.0, 1.2] if with_density else [2.0, 2.0]
    fig, axs = plt.subplots(
        len(ratios),
        1,
        figsize=(9, 7.0 if with_density else 5.8),
        sharex=True,
        gridspec_kw={"height_ratios": ratios},
    )
    ax = axs[0]
    comps = {k: _col(cols, f"d{k}_m") for k in "xyz"}
    drawn: list[np.ndarray] = []
    present = [c for c in comps.values() if c is not None]
    if present:
        norm_km = np.sqrt(sum(c**2 for c in present)) / M_PER_KM
        ax.plot(h, norm_km, color="k", lw=1.0, label="|δr|", zorder=3, **dots)
        drawn.append(norm_km)
    for k, c in comps.items():
        name, color = COMPONENTS[k]
        if c is not None:
            ax.plot(h, c / M_PER_KM, color=color, lw=0.5, alpha=0.8, label=name, **dots)
            drawn.append(c / M_PER_KM)
        est = _col(cols, f"est_d{k}_m")
        if est is not None:
            ax.plot(
                h, est / M_PER_KM, color=color, lw=0.7, ls="--", label=f"{name.split()[0]} estimate", **dots
            )
    _mark_control_end(axs, t_end, h)
    note = _tracking_limits(ax, h, drawn, t_end)
    if note:  # outside the data, under the legend
        ax.text(
            1.01,
            0.0,
            note.replace(": ", ":\n", 1),
            transform=ax.transAxes,
            ha="left",
            va="bottom",
            fontsize=7,
        )
    ax.set_ylabel("position − guidance (km)")
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    err = _num(summary, "tracking_error_km_at_120km")
    tracked = _num(summary, "max_position_error_km_to_120km")
    parts = [f"at 120 km {err:.2f} km" if np.isfinite(err) else "", f"max while tracked {tracked:.2f} km"
             if np.isfinite(tracked) else ""]  # fmt: skip
    tail = "; ".join(p for p in parts if p)
    ax.set_title(
        _title(title, "position error and ballistic coefficient (P2 Fig 9)") + (f"\n{tail}" if tail else "")
    )

    ax = axs[1]
    for key, lab, color, lw, z in (
        ("cb_command_m2_kg", "commanded", "C1", 0.5, 1),
        ("cb_actual_m2_kg", "actual (boom)", "C0", 0.7, 2),
        ("cb_guidance_m2_kg", "guidance", "k", 1.3, 4),
    ):
        c = _col(cols, key)
        if c is not None:
            ax.step(h, c, where="post", color=color, lw=lw, label=lab, zorder=z, **dots)
    device_bounds(ax, summary)
    ax.set_ylabel("C_b = C_D A / (2m)\n(m²/kg)")
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    if with_density:
        ax = axs[2]
        ax.plot(h, PERCENT * density, color="C4", lw=0.7, label="truth − guidance model", **dots)
        est = _col(cols, "density_error_est")
        if est is not None and np.any(np.isfinite(est)):
            ax.plot(h, PERCENT * est, color="k", lw=0.6, ls="--", label="filter's estimate", **dots)
        ax.set_ylabel("density error (%)")
        ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    axs[-1].set_xlabel("time from start (h)")
    return save_figure(fig, path)


def _profile_xy(profile) -> tuple[np.ndarray, np.ndarray]:
    """Corner points (hours, C_b) of a piecewise-constant profile; NaN between segments that do not touch."""
    xs: list[float] = []
    ys: list[float] = []
    for seg in sorted(profile, key=lambda s: _num(s, "start_s")):
        a, b, cb = _num(seg, "start_s") / HOUR_S, _num(seg, "end_s") / HOUR_S, _num(seg, "cb_m2_kg")
        if xs and abs(a - xs[-1]) > 1e-9:
            xs.append(np.nan)
            ys.append(np.nan)
        xs += [a, b]
        ys += [cb, cb]
    return np.array(xs), np.array(ys)


def cb_profile_plot(
    cols: Mapping[str, Any] | None,
    guidance: Mapping[str, Any] | None,
    summary: Mapping[str, Any] | None,
    path: Path,
    title: str,
) -> Path:
    """The guidance's piecewise-constant C_b profile with the actual C_b (top) and, below, the boom length
    with the samples after which the boom moved; the title gives the deployer's on-time over the flight
    time (the summary's ``motor_on_fraction``), legends outside the data."""
    plt = pyplot()
    h = _col(cols, "t_s")
    boom = _col(cols, "boom_length_m")
    with_boom = h is not None and boom is not None
    fig, axs = plt.subplots(
        2 if with_boom else 1, 1, figsize=(9, 5.2 if with_boom else 3.8), sharex=True, squeeze=False,
        gridspec_kw={"height_ratios": [2.0, 1.0] if with_boom else [1.0]},
    )  # fmt: skip
    axs = axs[:, 0]
    ax = axs[0]
    xs, ys = _profile_xy((guidance or {}).get("cb_profile") or [])
    if h is not None:
        h = h / HOUR_S
        cb = _col(cols, "cb_actual_m2_kg")
        if cb is not None:
            ax.step(h, cb, where="post", color="C0", lw=0.6, label="actual (boom)", zorder=2, **_dots(h.size))
    if xs.size:
        segments = np.count_nonzero(np.isfinite(xs)) // 2
        ax.plot(xs, ys, color="k", lw=1.3, label=f"guidance profile ({segments} segments)", zorder=4)
    device_bounds(ax, summary)
    _mark_control_end(axs, control_end_h(summary), h if h is not None else np.array([]))
    if not xs.size and h is None:
        ax.text(0.5, 0.5, "no C_b profile", transform=ax.transAxes, ha="center", va="center")
    else:
        ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    ax.set_ylabel("C_b (m²/kg)")
    on = _num(summary, "motor_on_fraction")
    tail = f"; deployer on {PERCENT * on:.1f} % of the flight time" if np.isfinite(on) else ""
    ax.set_title(_title(title, f"guidance ballistic-coefficient profile and D3 boom{tail}"))
    if with_boom:
        ax = axs[1]
        ax.step(h, boom, where="post", color="C2", lw=0.7, label="boom length", **_dots(h.size))
        motor = _col(cols, "motor_on")
        if motor is not None and motor.size:
            moved = np.nan_to_num(motor) > 0.5
            rug = ax.get_xaxis_transform()
            ax.vlines(h[moved], 0.0, 0.06, transform=rug, color="C3", lw=0.5,
                      label=f"boom moved in the next step ({PERCENT * moved.mean():.0f} % of samples)")  # fmt: skip
        ax.set_ylabel("boom length (m)")
        ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    axs[-1].set_xlabel("time from start (h)")
    return save_figure(fig, path)


__all__ = ["cb_profile_plot", "control_end_h", "device_bounds", "tracking_plot"]
