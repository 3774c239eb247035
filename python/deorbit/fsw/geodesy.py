"""Geodetic altitude of a GPS position on the WGS-84 ellipsoid (stdlib only, for the flight software).

The flight software judges re-entry by the altitude of its GPS fix rather than by the semi-major axis: below
about 130 km the drag makes the osculating semi-major axis fall much faster than the altitude, so a
semi-major-axis threshold stops the tracking early (docs/conops.md, "Re-entry").

The fix is inertial (GCRF). The geodetic altitude depends only on the distance from the polar axis and the
height along it, and the Earth's rotation is about that axis, so no rotation to the Earth-fixed frame is
needed; taking the GCRF z axis as the rotation axis neglects the precession and nutation of the pole since
J2000 (a tenth of a degree over two decades), which moves a 120 km altitude by a few tens of metres at most.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

WGS84_A_M = 6378137.0
"""WGS-84 equatorial radius."""
WGS84_F = 1.0 / 298.257223563
"""WGS-84 flattening."""
WGS84_B_M = WGS84_A_M * (1.0 - WGS84_F)
WGS84_E2 = WGS84_F * (2.0 - WGS84_F)
"""First eccentricity squared."""
_EP2 = WGS84_E2 / (1.0 - WGS84_E2)
"""Second eccentricity squared."""


def geodetic_latitude_altitude(r_m: Sequence[float]) -> tuple[float, float]:
    """(geodetic latitude rad, altitude above the ellipsoid m) of a position (m) whose z axis is the polar axis.

    Bowring's parametric-latitude iteration: three rounds are below a millimetre from the ground to geostationary
    altitude. Raises ValueError for a non-finite position or one at the Earth's centre."""
    x, y, z = (float(c) for c in r_m)
    if not all(math.isfinite(c) for c in (x, y, z)):
        raise ValueError(f"position not finite: {r_m!r}")
    p = math.hypot(x, y)
    if p == 0.0 and z == 0.0:
        raise ValueError("position at the Earth's centre")
    beta = math.atan2(z, p * (1.0 - WGS84_F))
    lat = 0.0
    for _ in range(3):
        lat = math.atan2(z + _EP2 * WGS84_B_M * math.sin(beta) ** 3, p - WGS84_E2 * WGS84_A_M * math.cos(beta) ** 3)
        beta = math.atan2((1.0 - WGS84_F) * math.sin(lat), math.cos(lat))
    sin_lat, cos_lat = math.sin(lat), math.cos(lat)
    n = WGS84_A_M / math.sqrt(1.0 - WGS84_E2 * sin_lat * sin_lat)
    if abs(cos_lat) > 1e-3:
        h = p / cos_lat - n
    else:  # near a pole: from the height along the axis
        h = z / sin_lat - n * (1.0 - WGS84_E2)
    return lat, h


def geodetic_altitude_m(r_m: Sequence[float]) -> float:
    """Altitude above the WGS-84 ellipsoid of a position (m; see :func:`geodetic_latitude_altitude`)."""
    return geodetic_latitude_altitude(r_m)[1]


__all__ = ["WGS84_A_M", "WGS84_B_M", "WGS84_E2", "WGS84_F", "geodetic_altitude_m", "geodetic_latitude_altitude"]
