"""Run seeds: a stable function of (campaign seed, run index), independent of backend and run order.

``run_seed(campaign_seed, i)`` is a 63-bit integer (it fits a signed 64-bit Parquet column) stored with each
result. Everything random about run ``i`` derives from it alone: the dispersion draws use one child stream
per dispersion (:func:`dispersion_rng`), and the simulation receives the run seed itself, so re-running a single
run from its stored seed reproduces it exactly.
"""

from __future__ import annotations

import numpy as np

_DISPERSION_STREAM = 0  # spawn-key branch of the run seed reserved for dispersion draws


def run_seed(campaign_seed: int, run_index: int) -> int:
    """The seed of run ``run_index`` of a campaign seeded with ``campaign_seed`` (both >= 0)."""
    if campaign_seed < 0 or run_index < 0:
        raise ValueError("campaign seed and run index must be >= 0")
    words = np.random.SeedSequence([campaign_seed, run_index]).generate_state(2, dtype=np.uint32)
    return ((int(words[0]) << 32) | int(words[1])) & ((1 << 63) - 1)


def dispersion_rng(seed: int, dispersion_index: int) -> np.random.Generator:
    """The generator of dispersion ``dispersion_index`` for the run with seed ``seed``."""
    sequence = np.random.SeedSequence(seed, spawn_key=(_DISPERSION_STREAM, dispersion_index))
    return np.random.Generator(np.random.PCG64(sequence))


__all__ = ["dispersion_rng", "run_seed"]
