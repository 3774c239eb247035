"""Statistics and histograms of a campaign's results.

:func:`summarize` gives counts, per-metric and per-input statistics over the successful runs, plus the
statistics of the campaign's simulation kind where it has a summary hook (for ``p1``: the deorbit-time
figures of P1 §IV.B, Fig 11, result R11; for ``orbit``: the orbital lifetime). :func:`plot_histograms` draws
one histogram per numeric metric, the kind's headline metrics (deorbit time, lifetime) first.
"""

from __future__ import annotations

import math
from collections import Counter
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa
import pyarrow.compute as pc

from deorbit.sims.registry import find_kind

from .errors import CampaignError
from .spec import CampaignSpec
from .store import FIXED_COLUMNS, load_results, manifest_spec, read_manifest

PERCENTILES = (5, 25, 75, 95)
MAX_LISTED_ERRORS = 20
MAX_DEADLINE_DAYS = 36_525.0  # a century: the longest deorbit deadline a summary takes
MAX_BINS = 1000


def check_deadline_days(deadline_days: object, name: str = "deadline_days") -> float | None:
    """``deadline_days`` as a float if it is None or a finite number of days in (0, MAX_DEADLINE_DAYS];
    :class:`CampaignError` naming ``name`` and the allowed range otherwise."""
    if deadline_days is None:
        return None
    number = isinstance(deadline_days, (int, float)) and not isinstance(deadline_days, bool)
    if not number or not math.isfinite(deadline_days) or not 0.0 < deadline_days <= MAX_DEADLINE_DAYS:
        what = (
            "finite" if number and not math.isfinite(deadline_days) else f"> 0 and <= {MAX_DEADLINE_DAYS:g}"
        )
        raise CampaignError(f"{name} must be a number of days, {what}, got {deadline_days!r}")
    return float(deadline_days)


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


def float_values(column: pa.ChunkedArray) -> np.ndarray:
    """A numeric column as floats, NaN where a value is missing."""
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
        return numeric_stats(float_values(column))
    if pa.types.is_string(kind):
        counts = Counter(v for v in column.to_pylist() if v is not None)
        return {"count": sum(counts.values()), "values": dict(sorted(counts.items()))}
    return None


def summarize(out_dir: str | Path, deadline_days: float | None = None) -> dict[str, Any]:
    """A JSON-ready summary of a campaign directory (also of an unfinished one). ``deadline_days`` goes to
    the kind's summary hook (``p1``: the deorbit deadline, default 20 days). :class:`CampaignError` naming
    the file if the manifest or a chunk file cannot be used."""
    deadline_days = check_deadline_days(deadline_days)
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
            "total_run_s": float(np.nansum(float_values(table.column("wall_time_s")))),
            "per_run_s": numeric_stats(float_values(table.column("wall_time_s"))),
        }
    kind = find_kind(manifest["kind"])
    hook = None if kind is None else kind.summary_hook()
    if hook is not None:
        summary[kind.name] = hook(ok_table, summary, deadline_days)
    return summary


def plot_histograms(
    out_dir: str | Path, out_png: str | Path, metrics: list[str] | None = None, bins: int = 30
) -> Path:
    """Histograms (P1 Fig 11 style) of the numeric metrics of the successful runs; by default those that vary,
    the kind's headline metrics (P1: deorbit time) first. The PNG appears atomically (temporary file, rename)."""
    if isinstance(bins, bool) or not isinstance(bins, int) or not 1 <= bins <= MAX_BINS:
        raise CampaignError(f"bins must be an integer from 1 to {MAX_BINS}, got {bins!r}")
    path = Path(out_png)
    if path.is_dir():
        raise CampaignError(f"cannot write the histograms to {str(path)!r}: it is a directory")
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.ticker import MaxNLocator

    kind = find_kind(read_manifest(out_dir)["kind"])
    first = list(kind.histograms_first) if kind is not None else []
    labels = dict(kind.metric_labels) if kind is not None else {}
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
        # the default view: metrics that vary between runs, the kind's headline metrics first
        varying = [n for n in numeric if n not in BOOKKEEPING and _varies(ok.column(n))]
        chosen = sorted(varying, key=lambda n: (first.index(n) if n in first else len(first), n))
    else:
        chosen = metrics
    unknown = [n for n in chosen if n not in numeric]
    if unknown:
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
        values = float_values(ok.column(name))
        values = values[np.isfinite(values)]
        ax.hist(values, bins=bins, color="tab:blue", edgecolor="black", linewidth=0.5)
        ax.set_xlabel(labels.get(name, name))
        ax.set_ylabel("runs")
        ax.set_title(f"{name} (n = {values.size})", fontsize=9)
        ax.ticklabel_format(axis="x", useOffset=False)  # the values themselves, never "1e-7 + 1"
        ax.xaxis.set_major_locator(MaxNLocator(nbins=4))  # long plain labels need room
        ax.yaxis.set_major_locator(MaxNLocator(integer=True))  # a count of runs
        for label in ax.get_xticklabels():  # labels such as 1.000000150 would run into each other
            label.set(rotation=20, ha="right", rotation_mode="anchor")
        ax.grid(alpha=0.3)
    if not chosen:
        axes[0, 0].text(0.5, 0.5, "no numeric metrics", ha="center", va="center")
    fig.suptitle(f"Monte Carlo: {ok.num_rows} successful runs", fontsize=10)
    fig.tight_layout(rect=(0.0, 0.0, 1.0, 1.0 - 0.35 / (3.4 * rows)))  # leave the title its own band
    from deorbit._io import atomic_path

    try:
        with atomic_path(path) as tmp:
            fig.savefig(tmp, dpi=120, format="png")
    except OSError as exc:
        raise CampaignError(f"cannot write the histograms to {str(path)!r}: {exc.strerror or exc}") from exc
    finally:
        plt.close(fig)
    return path


# per-run bookkeeping that is not a result (left out of the default histograms)
BOOKKEEPING = {"compute_s", "cycles", "integration_steps", "end_time_days"}


def _varies(column: pa.ChunkedArray) -> bool:
    values = float_values(column)
    values = values[np.isfinite(values)]
    return values.size > 0 and float(values.max()) > float(values.min())


def summary_spec(out_dir: str | Path) -> CampaignSpec:
    """The validated campaign of an output directory, rebuilt from its manifest."""
    return manifest_spec(out_dir)


__all__ = [
    "check_deadline_days",
    "float_values",
    "numeric_stats",
    "plot_histograms",
    "summarize",
    "summary_spec",
]
