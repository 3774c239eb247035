"""Synthetic-but-realistic TLE histories for the robustness tests: element sets derived from a real set of the
shipped histories, advanced in time with that set's own mean-motion derivative (n(t) = n0 + 2 (ṅ/2) t,
M(t) = M0 + n0 t + (ṅ/2) t²), re-initialised with `sgp4` and written with its own TLE exporter (valid lines and
checksums). They decay smoothly as the real object did at that time; RAAN and perigee drift are not
modelled (the fit observes the mean semi-major axis only)."""

from __future__ import annotations

import math
from datetime import UTC, datetime, timedelta
from pathlib import Path

_EPOCH0 = datetime(1949, 12, 31, tzinfo=UTC)


def derived_sets(base, times_days, *, ecc=None, no_scale=1.0, bstar=None, ndot_scale=1.0):
    """(line1, line2) pairs of sets at ``base.epoch + t`` for t in ``times_days`` (days)."""
    from sgp4 import exporter
    from sgp4.api import WGS72, Satrec

    s = base.satrec
    n0 = s.no_kozai * no_scale
    ndot = s.ndot * ndot_scale
    out = []
    for t in times_days:
        tm = t * 1440.0
        epoch = base.epoch_utc + timedelta(days=float(t))
        days = (epoch - _EPOCH0).total_seconds() / 86400.0
        sat = Satrec()
        sat.sgp4init(
            WGS72,
            "i",
            s.satnum,
            days,
            s.bstar if bstar is None else bstar,
            ndot,
            0.0,
            s.ecco if ecc is None else ecc,
            s.argpo,
            s.inclo,
            math.fmod(s.mo + n0 * tm + ndot * tm * tm, 2 * math.pi),
            n0 + 2.0 * ndot * tm,
            s.nodeo,
        )
        l1, l2 = exporter.export_tle(sat)
        out.append((l1, l2))
    return out


def write_sets(path: Path, pairs, name: str | None = None) -> Path:
    head = f"0 {name}\n" if name else ""
    path.write_text("".join(f"{head}{a}\n{b}\n" for a, b in pairs))
    return path
