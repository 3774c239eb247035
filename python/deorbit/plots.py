"""Shared plotting helpers (matplotlib, Agg): the style, and atomic PNG writes. Each kind's plots live in
its package (``deorbit.sims.<kind>.plots``)."""

from __future__ import annotations

from pathlib import Path

PNG_OPTIONS = {"compress_level": 3}
"""How savefig's PNGs are compressed (zlib level 3: about 5 % larger files than matplotlib's 6, written in
two thirds of the time)."""


def pyplot():
    """matplotlib's pyplot on the Agg backend, with the house style."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    plt.rcParams.update({"figure.dpi": 110, "axes.grid": True, "grid.alpha": 0.3, "font.size": 9})
    return plt


def save_figure(fig, path: Path, *, dpi: float | None = None, bbox_inches: str | None = "tight") -> Path:
    """Writes ``fig`` as a PNG at ``path`` atomically, closes it and returns ``path``; ``dpi`` (default the
    figure's) and ``bbox_inches`` (None: the figure as laid out) as ``savefig`` takes them."""
    from deorbit._io import atomic_path

    more = {} if dpi is None else {"dpi": dpi}
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format="png", bbox_inches=bbox_inches, pil_kwargs=dict(PNG_OPTIONS), **more)
    import matplotlib.pyplot as plt

    plt.close(fig)
    return path


def __getattr__(name: str):  # the orbit plots moved to their kind; the old name still works
    if name == "orbit_plots":
        from deorbit.sims.orbit.plots import orbit_plots

        return orbit_plots
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
