"""deorbit — CubeSat end-of-life GNC.

Electric-thruster deorbit with a geomagnetic field tracker (P1) and drag-modulated targeted re-entry
(P2), on a Rust core with validated environment models.

Importing the package is cheap: the native core and the exceptions load at once (a few milliseconds),
while the names that pull in numpy and pydantic (``propagate``, ``load_scenario``) load on first use,
so ``deorbit --version`` and the one-shot environment queries start quickly.
"""

from __future__ import annotations

from deorbit._native import __version__
from deorbit.errors import DataError, DeorbitError, InputError, IntegrationError, ScenarioError

TYPE_CHECKING = False  # (not `typing.TYPE_CHECKING`: importing typing costs more than this whole module)
if TYPE_CHECKING:  # for type checkers and IDEs; at run time these load lazily via __getattr__
    from deorbit.orbit import propagate
    from deorbit.scenario import load_scenario

__all__ = [
    "DataError",
    "DeorbitError",
    "InputError",
    "IntegrationError",
    "ScenarioError",
    "__version__",
    "load_scenario",
    "propagate",
]

# Public name -> module that defines it (imported on first access, then cached in this module).
_LAZY_NAMES: dict[str, str] = {
    "propagate": "deorbit.orbit",
    "load_scenario": "deorbit.scenario",
}
# Submodules that `import deorbit` used to bind as a side effect; still reachable as attributes.
_LAZY_SUBMODULES: frozenset[str] = frozenset({"orbit", "scenario"})


def __getattr__(name: str) -> object:
    import importlib

    module_name = _LAZY_NAMES.get(name)
    if module_name is not None:
        value = getattr(importlib.import_module(module_name), name)
    elif name in _LAZY_SUBMODULES:
        value = importlib.import_module(f"{__name__}.{name}")
    else:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__) | _LAZY_SUBMODULES)
