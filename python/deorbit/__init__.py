"""deorbit — CubeSat end-of-life GNC.

Electric-thruster deorbit with a geomagnetic field tracker (P1) and drag-modulated targeted re-entry
(P2), on a Rust core with validated environment models.
"""

from __future__ import annotations

from deorbit._native import __version__
from deorbit.errors import DataError, DeorbitError, InputError, IntegrationError, ScenarioError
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
