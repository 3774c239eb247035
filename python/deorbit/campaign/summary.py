"""Statistics and histograms of a campaign's results.

:func:`summarize` gives counts, per-metric and per-input statistics over the successful runs and, for
``kind = "p1"``, the deorbit-time figures of P1 §IV.B (Fig 11, result R11). :func:`plot_histograms` draws
one histogram per numeric metric, deorbit time first.
"""

from __future__ import annotations

import math
from collections import Counter
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa
import pyarrow.compute as pc

from .spec import CampaignSpec
from .store import FIXED_COLUMNS, load_results, read_manifest

PERCENTILES = (5, 25, 75, 95)
P1_DEADLINE_DAYS = 20.0
DEORBIT_TIME = "deorbit_time_days"
DEORBITED = "deorbited"
MAX_LISTED_ERRORS = 20


def numeric_stats(values: np.ndarray) -> dict[str, Any]:
    """count, min, max, mean, std (sample, ddof = 1), median and percentiles of the finite values."""
    finite = values[np.isfinite(values)]
    stats: dict[str, Any] = {"count": int(finite.size)}
    if finite.size == 0:
        return stats
    stats.update(
        min=float(finite.min()),
        max=float(finite.max()),
        mean=float(finite.mean()),
        std=float(finite.std(ddof=1)) if finite.size > 1 else 0.0,
        median=float(np.median(finite)),
    )
    for p, v in zip(PERCENTILES, np.percentile(finite, PERCENTILES)):
        stats[f"p{p:02d}"] = float(v)
    return stats


def _floats(column: pa.ChunkedArray) -> np.ndarray:
    return np.array([math.nan if v is None else float(v) for v in column.to_pylist()], dtype=float)


def _column_stats(table: pa.Table, name: str) -> dict[str, Any] | None:
    column = table.column(name)
    kind = column.type
    if pa.types.is_boolean(kind):
        values = [v for v in column.to_pylist() if v is not None]
        return {
            "count": len(values),
            "true": sum(values),
            "share_true": (sum(values) / len(values)) if values else None,
        }
    if pa.types.is_integer(kind) or pa.types.is_floating(kind):
        return numeric_stats(_floats(column))
    if pa.types.is_string(kind):
        counts = Counter(v for v in column.to_pylist() if v is not None)
        return {"count": sum(counts.values()), "values": dict(sorted(counts.items()))}
    return None


def summarize(out_dir: str | Path, deadline_days: float = P1_DEADLINE_DAYS) -> dict[str, Any]:
    """A JSON-ready summary of a campaign directory (also of an unfinished one)."""
    manifest = read_manifest(out_dir)
    table = load_results(out_dir)
    status = table.column("status").to_pylist() if table.num_rows else []
    ok_mask = pa.array([s == "ok" for s in status], type=pa.bool_())
    ok_table = table.filter(ok_mask) if table.num_rows else table
    errors = table.filter(pc.invert(ok_mask)) if table.num_rows else table
    summary: dict[str, Any] = {
        "kind": manifest["kind"],
        "seed": manifest["seed"],
        "runs": manifest["runs"],
        "finished": table.num_rows,
        "missing": manifest["runs"] - table.num_rows,
        "ok": ok_table.num_rows,
        "error": errors.num_rows,
        "errors": [
            {"run_index": r["run_index"], "seed": r["seed"], "error": r["error"]}
            for r in errors.select(["run_index", "seed", "error"]).to_pylist()[:MAX_LISTED_ERRORS]
        ],
        "metrics": {},
        "inputs": {},
    }
    for name in table.column_names:
        if name in FIXED_COLUMNS:
            continue
        stats = _column_stats(ok_table, name)
        if stats is None:
            continue
        if name.startswith("input."):
            summary["inputs"][name[len("input.") :]] = stats
        else:
            summary["metrics"][name] = stats
    if table.num_rows:
        summary["timing"] = {
            "total_run_s": float(np.nansum(_floats(table.column("wall_time_s")))),
            "per_run_s": numeric_stats(_floats(table.column("wall_time_s"))),
        }
    if manifest["kind"] == "p1":
        summary["p1"] = p1_summary(ok_table, summary, deadline_days)
    return summary


def p1_summary(ok_table: pa.Table, summary: dict[str, Any], deadline_days: float) -> dict[str, Any]:
    """Deorbit-time distribution, maximum and share of runs deorbited within ``deadline_days`` (P1 R11)."""
    names = ok_table.column_names
    if DEORBITED not in names or DEORBIT_TIME not in names:
        return {"note": f"metrics {DEORBITED!r} and {DEORBIT_TIME!r} are missing"}
    deorbited = [bool(v) for v in ok_table.column(DEORBITED).to_pylist()]
    days = _floats(ok_table.column(DEORBIT_TIME))
    reached = np.array(deorbited) & np.isfinite(days)
    within = reached & (days <= deadline_days)
    n_ok = ok_table.num_rows
    times = days[reached]
    counts, edges = np.histogram(times, bins=_day_bins(times)) if times.size else (np.array([]), np.array([]))
    return {
        "deadline_days": deadline_days,
        "deorbited": int(reached.sum()),
        "share_deorbited": float(reached.sum() / n_ok) if n_ok else None,
        "within_deadline": int(within.sum()),
        "share_within_deadline": float(within.sum() / n_ok) if n_ok else None,
        "all_runs_within_deadline": bool(
            n_ok and within.all() and summary["missing"] == 0 and summary["error"] == 0
        ),
        "max_deorbit_time_days": float(times.max()) if times.size else None,
        "deorbit_time_days": numeric_stats(times),
        "histogram": {"edges_days": [float(e) for e in edges], "counts": [int(c) for c in counts]},
    }


def _day_bins(times: np.ndarray) -> np.ndarray:
    lo, hi = math.floor(times.min() * 4) / 4, math.ceil(times.max() * 4) / 4
    if hi <= lo:
        hi = lo + 0.25
    return np.arange(lo, hi + 0.25 + 1e-9, 0.25) if (hi - lo) / 0.25 <= 80 else np.linspace(lo, hi, 41)


def plot_histograms(
    out_dir: str | Path, out_png: str | Path, metrics: list[str] | None = None, bins: int = 30
) -> Path:
    """Histograms (P1 Fig 11 style) of deorbit time and the other numeric metrics of the successful runs."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    table = load_results(out_dir)
    ok = (
        table.filter(pa.array([s == "ok" for s in table.column("status").to_pylist()], type=pa.bool_()))
        if table.num_rows
        else table
    )
    numeric = [
        n
        for n in ok.column_names
        if n not in FIXED_COLUMNS
        and not n.startswith("input.")
        and (pa.types.is_integer(ok.column(n).type) or pa.types.is_floating(ok.column(n).type))
    ]
    if metrics is None:
        # the default view: metrics that vary between runs, deorbit time first, bookkeeping last
        varying = [n for n in numeric if n not in BOOKKEEPING and _varies(ok.column(n))]
        chosen = sorted(varying, key=lambda n: (n != DEORBIT_TIME, n))
    else:
        chosen = metrics
    unknown = [n for n in chosen if n not in numeric]
    if unknown:
        from .errors import CampaignError

        raise CampaignError(
            f"not numeric metrics of this campaign: {', '.join(unknown)} "
            f"(numeric metrics: {', '.join(numeric) or 'none'})"
        )
    cols = min(3, max(1, len(chosen)))
    rows = max(1, math.ceil(len(chosen) / cols))
    fig, axes = plt.subplots(rows, cols, figsize=(4.5 * cols, 3.4 * rows), squeeze=False)
    for ax in axes.flat[len(chosen) :]:
        ax.set_visible(False)
    for ax, name in zip(axes.flat, chosen):
        values = _floats(ok.column(name))
        values = values[np.isfinite(values)]
        ax.hist(values, bins=bins, color="tab:blue", edgecolor="black", linewidth=0.5)
        ax.set_xlabel("deorbit time [days]" if name == DEORBIT_TIME else name)
        ax.set_ylabel("runs")
        ax.set_title(f"{name} (n = {values.size})", fontsize=9)
        ax.grid(alpha=0.3)
    if not chosen:
        axes[0, 0].text(0.5, 0.5, "no numeric metrics", ha="center", va="center")
    fig.suptitle(f"Monte Carlo: {ok.num_rows} successful runs", fontsize=10)
    fig.tight_layout()
    path = Path(out_png)
    from deorbit._io import atomic_path

    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=120, format="png")
    plt.close(fig)
    return path


# per-run bookkeeping that is not a result (left out of the default histograms)
BOOKKEEPING = {"compute_s", "cycles", "integration_steps", "end_time_days"}


def _varies(column: pa.ChunkedArray) -> bool:
    values = _floats(column)
    values = values[np.isfinite(values)]
    return values.size > 0 and float(values.max()) > float(values.min())


def summary_spec(out_dir: str | Path) -> CampaignSpec:
    """The validated campaign of an output directory, rebuilt from its manifest."""
    manifest = read_manifest(out_dir)
    return CampaignSpec.from_texts(
        manifest["campaign_text"], manifest["base_text"], manifest.get("campaign_file")
    )


__all__ = ["numeric_stats", "p1_summary", "plot_histograms", "summarize", "summary_spec"]
