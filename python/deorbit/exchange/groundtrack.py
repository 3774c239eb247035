"""The ground track of the re-entry window: where the object can come down between the 5 % and 95 % epochs.

Months before re-entry, the along-track position at a given instant cannot be predicted (a fraction of a
percent in the lifetime is many revolutions), but the orbit plane can: the window's possible re-entry
points lie on the ground track of the decaying orbit between the two epochs. The track is drawn from mean
elements: a circular orbit at the nominal prediction's mean altitude (interpolated in time), the initial
inclination, the node drifting at the J2 secular rate, the argument of latitude advancing at the mean
motion (both integrated over the decay), turned into Earth-fixed longitudes by the Earth rotation angle
(IERS 2010 eq. 5.15; precession-nutation and polar motion are left out: a fraction of a degree, far below
the window's width). This is display geometry for maps and CZML, not a propagation: the core's
propagators give the lifetimes.
"""

from __future__ import annotations

import datetime as _dt
from dataclasses import dataclass

import numpy as np

from deorbit.orbit import R_EARTH_EQ_M
from deorbit.scenario.base import MU_EARTH_M3_S2
from deorbit.sims.units import DAY_S

J2_EARTH = 1.0826266835531513e-3  # EGM2008 C20 (unnormalised), as the core's J2 gravity
MAX_TRACK_POINTS = 20_000
J2000_UTC = _dt.datetime(2000, 1, 1, 12, tzinfo=_dt.UTC)


@dataclass(frozen=True)
class WindowTrack:
    t_days: np.ndarray  # days since the prediction epoch
    lat_deg: np.ndarray
    lon_deg: np.ndarray  # in [-180, 180)
    median_index: int  # the point of the median re-entry epoch
    start_days: float
    end_days: float
    median_days: float


def earth_rotation_angle_rad(t_utc: np.ndarray | float, epoch: _dt.datetime) -> np.ndarray:
    """ERA (UT1 taken as UTC) at ``epoch + t`` (t in days)."""
    du = (epoch - J2000_UTC).total_seconds() / DAY_S + np.asarray(t_utc, dtype=float)
    return 2.0 * np.pi * np.mod(0.7790572732640 + 0.00273781191135448 * du + du, 1.0)


def window_track(epoch: _dt.datetime, r_gcrf_m, v_gcrf_m_s, decay_t_days, decay_alt_km,
                 start_days: float, median_days: float, end_days: float, step_s: float = 30.0) -> WindowTrack:
    """The mean-element ground track between ``start_days`` and ``end_days`` (days since ``epoch``), from
    the initial state (inclination, node, argument of latitude) and the nominal decay curve."""
    from deorbit import _native

    _, _, inc, raan0, argp0, ta0 = _native.state_to_elements(list(r_gcrf_m), list(v_gcrf_m_s))
    td = np.asarray(decay_t_days, dtype=float)
    a = R_EARTH_EQ_M + 1000.0 * np.asarray(decay_alt_km, dtype=float)
    n = np.sqrt(MU_EARTH_M3_S2 / a**3)
    p = (R_EARTH_EQ_M / a) ** 2
    raan_rate = -1.5 * n * J2_EARTH * p * np.cos(inc)
    u_rate = n * (1.0 + 0.75 * J2_EARTH * p * (3.0 * np.cos(inc) ** 2 - 1.0)) + 0.75 * n * J2_EARTH * p * (
        5.0 * np.cos(inc) ** 2 - 1.0
    )  # mean anomaly + argument of perigee rates of a near-circular orbit

    def cumulative(rate: np.ndarray) -> np.ndarray:
        return np.concatenate([[0.0], np.cumsum(0.5 * (rate[1:] + rate[:-1]) * np.diff(td) * DAY_S)])

    if end_days > td[-1]:
        # A run that lives longer than the nominal one re-enters after the nominal curve ends (the 95 %
        # epoch is often past it): the track goes on at the curve's last (re-entry) altitude, its rates held,
        # so that the 95 % point lies where the window ends, not at the nominal re-entry.
        td = np.append(td, end_days)
        raan_rate, u_rate = np.append(raan_rate, raan_rate[-1]), np.append(u_rate, u_rate[-1])
    start_days = min(max(start_days, float(td[0])), end_days)
    span_s = (end_days - start_days) * DAY_S
    step = max(step_s, span_s / MAX_TRACK_POINTS)
    t = start_days + np.arange(0.0, span_s + step, step) / DAY_S
    t = np.clip(t, start_days, end_days)
    raan = raan0 + np.interp(t, td, cumulative(raan_rate))
    u = argp0 + ta0 + np.interp(t, td, cumulative(u_rate))
    x = np.cos(raan) * np.cos(u) - np.sin(raan) * np.sin(u) * np.cos(inc)
    y = np.sin(raan) * np.cos(u) + np.cos(raan) * np.sin(u) * np.cos(inc)
    z = np.sin(u) * np.sin(inc)
    lon = np.degrees(np.arctan2(y, x) - earth_rotation_angle_rad(t, epoch))
    lon = np.mod(lon + 180.0, 360.0) - 180.0
    lat = np.degrees(np.arctan2(z, np.hypot(x, y)))
    k = int(np.argmin(np.abs(t - median_days)))
    return WindowTrack(t, lat, lon, k, start_days, end_days, median_days)
