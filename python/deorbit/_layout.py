"""The output columns computed from a run's series by the native derivation (`_native.Columns.derive`),
defined once: the osculating-element and GCRF-state columns that every kind's table with an orbit holds
(P1's `OUTPUT_LAYOUT`, the orbit and P2 tables through `deorbit.orbit.element_columns` / `state_columns`).

No numpy here: a P1 run that only writes its table never imports it.
"""

from __future__ import annotations

import math

DEG_PER_RAD = 180.0 / math.pi
"""Degrees per radian, the factor of numpy's `degrees` (the same floats)."""

Column = tuple[str, str, int | None, float, float, str | None]
"""One output column of `Columns.derive`: (name, source, component, times, over, dtype)."""


def col(
    name: str, source: str, k: int | None = None, *, times: float = 1.0, over: float = 1.0, dtype: str | None = None
) -> Column:
    """One output column: ``source`` (its component ``k``) as ``x * times / over``."""
    return (name, source, k, times, over, dtype)


ELEMENT_LAYOUT: list[Column] = [
    col("semi_major_axis_km", "a_m", over=1000.0),
    col("eccentricity", "e"),
    col("inclination_deg", "i_rad", times=DEG_PER_RAD),
    col("raan_deg", "raan_rad", times=DEG_PER_RAD),
    col("argp_deg", "argp_rad", times=DEG_PER_RAD),
    col("perigee_altitude_km", "perigee_alt_m", over=1000.0),
    col("apogee_altitude_km", "apogee_alt_m", over=1000.0),
]
"""The osculating elements (km, deg) and the perigee and apogee altitudes above R_E, from the columns of
`_native.elements_columns`."""

STATE_LAYOUT: list[Column] = [
    *(col(n, "r_gcrf_m", k) for k, n in enumerate(("x_m", "y_m", "z_m"))),
    *(col(n, "v_gcrf_m_s", k) for k, n in enumerate(("vx_m_s", "vy_m_s", "vz_m_s"))),
]
"""The GCRF position and velocity, component by component."""

__all__ = ["DEG_PER_RAD", "ELEMENT_LAYOUT", "STATE_LAYOUT", "Column", "col"]
