"""Progress reporting for long core calls (tqdm on stderr; silent when disabled or not a TTY-less CI)."""

from __future__ import annotations

import contextlib
import sys
from collections.abc import Callable, Iterator


@contextlib.contextmanager
def progress_bar(label: str, enabled: bool = True) -> Iterator[Callable[[float], bool] | None]:
    """Yields a callback `cb(fraction) -> True` for the core, or None when disabled."""
    if not enabled:
        yield None
        return
    from tqdm import tqdm

    bar = tqdm(
        total=1000,
        desc=label,
        unit="‰",
        file=sys.stderr,
        leave=False,
        bar_format="{desc}: {percentage:3.0f}%|{bar}| {elapsed}<{remaining}",
    )
    state = {"n": 0}

    def cb(fraction: float) -> bool:
        n = int(max(0.0, min(1.0, fraction)) * 1000)
        if n > state["n"]:
            bar.update(n - state["n"])
            state["n"] = n
        return True

    try:
        yield cb
    finally:
        bar.close()
