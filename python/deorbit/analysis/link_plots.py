"""The figure of `deorbit link -o DIR`: the downlink margin over the day's passes (D3 paper §6.2).

Over a pass only the slant range changes the budget (the losses and the noise are the scenario's), so the
margin at each sample is the budget's at that sample's range (:func:`deorbit.analysis.link.budget`). The
passes come from the same propagation as the contact windows (circular orbit, J2, no drag).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from deorbit.plots import pyplot, save_figure

MINUTE_S = 60.0
LINK_FIGURE = "link_passes.png"


def pass_series(scn: Any) -> dict[str, Any]:
    """Time (s from the epoch), elevation (deg) and range (km) of every sample, and the passes."""
    from deorbit.analysis.link import pass_series as link_pass_series

    return link_pass_series(scn)[1]


def margin_dB(scn: Any, range_km: np.ndarray) -> np.ndarray:
    """The budget's margin against the target BER at each slant range."""
    from deorbit.analysis.link import budget

    return np.array([budget(scn, range_km=float(r))["margin_dB"] for r in range_km])


def link_pass_plot(scn: Any, path: Path, title: str = "") -> Path:
    """Margin (dB, against the target BER) and elevation over each pass above the mask, minutes from its
    AOS; the pass with the highest elevation drawn bold, the budget point's margin as a reference line."""
    from deorbit.analysis.link import budget

    plt = pyplot()
    series = pass_series(scn)
    t, el, rng = series["t_s"], series["elevation_deg"], series["range_km"]
    passes = series["passes"]
    mask = scn.station.elevation_mask_deg
    fig, axs = plt.subplots(2, 1, figsize=(8, 6), sharex=True, gridspec_kw={"height_ratios": [1.4, 1.0]})
    best = max(range(len(passes)), key=lambda i: passes[i]["max_elevation_deg"]) if passes else None
    for i, ps in enumerate(passes):
        sel = (t >= ps["aos_s"]) & (t <= ps["los_s"])
        if not sel.any():
            continue
        minutes = (t[sel] - ps["aos_s"]) / MINUTE_S
        bold = i == best
        style = (
            {"lw": 1.6, "color": "C3", "zorder": 3} if bold else {"lw": 0.7, "color": "0.55", "alpha": 0.8}
        )
        label = f"highest pass, max elevation {ps['max_elevation_deg']:.0f} deg" if bold else None
        if not bold and i == (0 if best != 0 else 1):
            label = "other passes"
        axs[0].plot(minutes, margin_dB(scn, rng[sel]), label=label, **style)
        axs[1].plot(minutes, el[sel], **style)
    ref = budget(scn)
    axs[0].axhline(0.0, color="k", lw=0.8, label=f"zero margin (BER {scn.radio.target_ber:g})")
    axs[0].axhline(
        ref["margin_dB"],
        color="C0",
        ls="--",
        lw=0.8,
        label=f"budget point: {scn.geometry.elevation_deg:g} deg at {scn.geometry.altitude_km:g} km, "
        f"{ref['margin_dB']:+.1f} dB",
    )
    axs[0].set_ylabel("link margin (dB)")
    axs[0].legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    axs[1].axhline(mask, color="k", ls=":", lw=0.8, label=f"elevation mask {mask:g} deg")
    axs[1].set_ylabel("elevation (deg)")
    axs[1].set_xlabel("time from acquisition of signal (min)")
    axs[1].legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    if not passes:
        axs[0].text(0.5, 0.5, "no pass above the mask", transform=axs[0].transAxes, ha="center", va="center")
    head = (
        f"{scn.radio.rf_power_W:g} W at {scn.radio.frequency_MHz:g} MHz over {scn.station.name}: "
        f"{len(passes)} passes in {scn.passes.duration_h:g} h"
    )
    axs[0].set_title(f"{title}: {head}" if title else head, fontsize=9)
    return save_figure(fig, path)


def write_link_outputs(scn: Any, result: dict[str, Any], out_dir: Path) -> list[Path]:
    """summary.json (the result printed by ``--json``) and, with the passes enabled, the pass figure."""
    from deorbit._io import write_json

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    write_json(out / "summary.json", {"kind": "link", **result})
    paths = [out / "summary.json"]
    if scn.passes.enabled:
        paths.append(link_pass_plot(scn, out / LINK_FIGURE, title=scn.name))
    return paths


__all__ = ["LINK_FIGURE", "link_pass_plot", "margin_dB", "pass_series", "write_link_outputs"]
