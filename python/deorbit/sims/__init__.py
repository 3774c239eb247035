"""Simulation kinds: one package per kind (``orbit``, ``p1``), each with its scenario model, job, plots and
campaign runner, registered once in :mod:`deorbit.sims.registry`."""

from deorbit.sims.registry import (
    SimKind,
    find_kind,
    get_kind,
    kind_names,
    kinds,
    register_kind,
    unregister_kind,
)

__all__ = ["SimKind", "find_kind", "get_kind", "kind_names", "kinds", "register_kind", "unregister_kind"]
