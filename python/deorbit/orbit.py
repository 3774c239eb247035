"""Orbit propagation: the Python API over the core propagator, and the output columns of its results.
(The orbit scenario kind built on it is :mod:`deorbit.sims.orbit`.)"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from deorbit import _native
from deorbit._layout import ELEMENT_LAYOUT, STATE_LAYOUT

R_EARTH_EQ_M = 6378137.0
MIN_RADIUS_M = 6_356_752.0
"""A start nearer the centre than the polar radius is inside the Earth."""


def propagate(
    epoch: str,
    r_gcrf_m: Sequence[float],
    v_gcrf_m_s: Sequence[float],
    duration_s: float,
    **options: Any,
) -> dict[str, Any]:
    """Cowell propagation in GCRF with point-mass/J2/J4 gravity and drag in a co-rotating atmosphere.

    ``options`` (keywords) are the core's propagation options, with the core's defaults (``PropagationInput``
    in ``crates/deorbit-core/src/sim/propagation_input.rs``): ``gravity`` ("j2"), ``atmosphere`` ("none"),
    ``f107``/``f107a``/``ap``, ``space_weather_text``, ``interpolation`` ("step"), ``ap_history`` (False),
    ``cd`` (2.2), ``area_m2`` (0), ``mass_kg`` (1), ``stop_altitude_km`` (None), ``output_step_s`` (60),
    ``method`` ("dop853"), ``rtol`` (1e-10), ``atol_m`` (1e-4), ``use_eop`` (True), ``third_bodies`` (False: the
    Moon's and the Sun's gravity); an unknown one is refused.

    Space weather: give ``f107``, ``f107a`` and ``ap`` for constant indices, or none of them for the
    shipped CSSI history table (or ``space_weather_text``, a table of the same format). Returns a dict
    with arrays ``t_s``, ``r_gcrf_m`` (N×3), ``v_gcrf_m_s``, ``drag_work_J_kg``, ``altitude_m``
    (geodetic), and ``reentry_time_s`` (None unless the stop altitude was crossed).
    """
    from deorbit._input import ArgumentError, check_number

    for name, vector, most, unit in (("r_gcrf_m", r_gcrf_m, 1.0e9, "m"), ("v_gcrf_m_s", v_gcrf_m_s, 1.0e5, "m/s")):
        if len(vector) != 3:
            raise ArgumentError(f"invalid {name}: must hold 3 components, got {len(vector)}")
        for i, x in enumerate(vector):
            check_number(f"{name}[{i}]", x, -most, most, unit=unit)
    if math.hypot(*map(float, r_gcrf_m)) < MIN_RADIUS_M:
        raise ArgumentError(
            f"invalid r_gcrf_m: {math.hypot(*map(float, r_gcrf_m)):g} m from the Earth's centre is below its "
            f"surface (at least {MIN_RADIUS_M:g} m)"
        )
    request = {
        "epoch": epoch,
        "r_gcrf_m": list(map(float, r_gcrf_m)),
        "v_gcrf_m_s": list(map(float, v_gcrf_m_s)),
        "duration_s": float(duration_s),
    }
    return _native.propagate({**options, **request})


def _state_table(r_gcrf_m: np.ndarray, v_gcrf_m_s: np.ndarray) -> _native.Columns:
    """The (N, 3) position and velocity series as a native table (an empty series as (0, 3))."""
    table = _native.Columns()
    for name, x in (("r_gcrf_m", r_gcrf_m), ("v_gcrf_m_s", v_gcrf_m_s)):
        a = np.ascontiguousarray(x, dtype=float)
        table.insert(name, a.reshape(0, 3) if a.size == 0 else a)
    return table


def state_columns(r_gcrf_m: np.ndarray, v_gcrf_m_s: np.ndarray) -> dict[str, np.ndarray]:
    """GCRF position and velocity as the columns x_m ... vz_m_s (`deorbit._layout.STATE_LAYOUT`, the native
    derivation P1's table uses)."""
    return dict(_state_table(r_gcrf_m, v_gcrf_m_s).derive(STATE_LAYOUT).items())


def element_columns(r_gcrf_m: np.ndarray, v_gcrf_m_s: np.ndarray) -> dict[str, np.ndarray]:
    """Osculating elements of a state series (km, deg), with perigee and apogee altitudes above R_E
    (`deorbit._layout.ELEMENT_LAYOUT` of `_native.elements_columns`, the native derivation P1's table uses)."""
    return dict(_native.elements_columns(_state_table(r_gcrf_m, v_gcrf_m_s)).derive(ELEMENT_LAYOUT).items())


def trajectory_columns(result: dict[str, Any]) -> dict[str, np.ndarray]:
    """Flat output columns (SI, plus km/deg where named) with osculating elements."""
    r, v = result["r_gcrf_m"], result["v_gcrf_m_s"]
    return {
        "t_s": np.asarray(result["t_s"]),
        **state_columns(r, v),
        "altitude_km": np.asarray(result["altitude_m"]) / 1000.0,
        "drag_work_j_kg": np.asarray(result["drag_work_J_kg"]),
        **element_columns(r, v),
    }


def __getattr__(name: str) -> Any:  # the orbit scenario's job moved to its kind; the old name still works
    if name == "run_orbit_scenario":
        from deorbit.sims.orbit.job import run

        return run
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
