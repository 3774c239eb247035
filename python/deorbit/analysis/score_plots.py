"""The figure of `deorbit score -o DIR`: each item of the D3 mission success score (D3 paper §8.2, Fig 22),
its weight and what the mission scored, grouped by objective, with the total."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from deorbit.plots import pyplot, save_figure

SCORE_FIGURE = "score.png"


def score_plot(result: dict[str, Any], path: Path, title: str = "") -> Path:
    """Horizontal bars: an item's weight (outline) and its score (filled), objectives in colour."""
    plt = pyplot()
    labels: list[str] = []
    weights: list[float] = []
    scores: list[float] = []
    colors: list[str] = []
    for k, obj in enumerate(result["objectives"]):
        for it in obj["items"]:
            labels.append(it["item"])
            weights.append(it["weight_pct"])
            scores.append(it["score_pct"])
            colors.append(f"C{k}")
    y = np.arange(len(labels))[::-1]
    fig, ax = plt.subplots(figsize=(8, 0.42 * len(labels) + 1.6))
    ax.barh(y, weights, color="none", edgecolor=colors, lw=1.0, label="weight")
    ax.barh(y, scores, color=colors, alpha=0.75, label="scored")
    for yi, s, w in zip(y, scores, weights):
        ax.text(max(w, s) + 0.4, yi, f"{s:g} / {w:g} %", va="center", fontsize=7)
    ax.set_yticks(y, labels, fontsize=7)
    ax.set_xlim(0, max(weights + [1.0]) * 1.35)
    ax.set_xlabel("percent of the mission score")
    for k, obj in enumerate(result["objectives"]):
        ax.plot(
            [],
            [],
            color=f"C{k}",
            lw=6,
            label=f"{obj['objective']}: {obj['score_pct']:g} / {obj['weight_pct']:g} %",
        )
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    head = f"D3 mission success score: {result['total_pct']:g} %"
    ax.set_title(f"{title}: {head}" if title else head, fontsize=9)
    return save_figure(fig, path)


def write_score_outputs(result: dict[str, Any], out_dir: Path) -> list[Path]:
    """summary.json (the score as printed by ``--json``) and the figure."""
    from deorbit._io import write_json

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    write_json(out / "summary.json", {"kind": "score", **result})
    return [out / "summary.json", score_plot(result, out / SCORE_FIGURE)]


__all__ = ["SCORE_FIGURE", "score_plot", "write_score_outputs"]
