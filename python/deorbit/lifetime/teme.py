"""TEME (SGP4 output) -> GCRF / ITRF through the core's frames.

The reduction of Vallado, Crawford, Hujsak & Kelso (2006, AIAA 2006-6753): TEME is turned into the
pseudo-Earth-fixed frame by the IAU 1982 Greenwich mean sidereal time of UT1, polar motion then gives
ITRF, and GCRF follows from ITRF through the core's IAU 2006/2000A rotation, all with the shipped IERS
Earth-orientation table (docs/models.md#teme). Positions in m, velocities in m/s.
"""

from __future__ import annotations

from collections.abc import Sequence
from datetime import UTC, datetime

import numpy as np

from deorbit import _native
from deorbit.errors import InputError

__all__ = ["teme_to_gcrf", "teme_to_itrf"]


def _epoch_text(epoch_utc: str | datetime, name: str = "epoch_utc") -> str:
    """An ISO UTC string of a str or datetime (a naive datetime is taken as UTC)."""
    if isinstance(epoch_utc, datetime):
        if epoch_utc.tzinfo is not None:
            epoch_utc = epoch_utc.astimezone(UTC).replace(tzinfo=None)
        return epoch_utc.strftime("%Y-%m-%dT%H:%M:%S.%fZ")
    if not isinstance(epoch_utc, str):
        raise InputError(f"invalid {name}: expected an ISO UTC string or a datetime, got {epoch_utc!r}")
    return epoch_utc


def _vector(name: str, value: Sequence[float] | np.ndarray) -> list[float]:
    arr = np.asarray(value, dtype=float)
    if arr.shape != (3,):
        raise InputError(f"invalid {name}: expected 3 components, got shape {arr.shape}")
    return [float(x) for x in arr]


def teme_to_gcrf(
    epoch_utc: str | datetime,
    r_teme_m: Sequence[float] | np.ndarray,
    v_teme_m_s: Sequence[float] | np.ndarray,
    *,
    use_eop: bool = True,
) -> tuple[np.ndarray, np.ndarray]:
    """A TEME state in GCRF: ``(r_gcrf_m, v_gcrf_m_s)``."""
    r, v = _native.teme_to_gcrf(
        _epoch_text(epoch_utc), _vector("r_teme_m", r_teme_m), _vector("v_teme_m_s", v_teme_m_s),
        use_eop=use_eop,
    )
    return np.array(r), np.array(v)


def teme_to_itrf(
    epoch_utc: str | datetime,
    r_teme_m: Sequence[float] | np.ndarray,
    v_teme_m_s: Sequence[float] | np.ndarray,
    *,
    use_eop: bool = True,
) -> tuple[np.ndarray, np.ndarray]:
    """A TEME state in ITRF (Earth-fixed velocity): ``(r_itrf_m, v_itrf_m_s)``."""
    r, v = _native.teme_to_itrf(
        _epoch_text(epoch_utc), _vector("r_teme_m", r_teme_m), _vector("v_teme_m_s", v_teme_m_s),
        use_eop=use_eop,
    )
    return np.array(r), np.array(v)
