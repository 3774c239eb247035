"""TEME -> GCRF / ITRF (deorbit.lifetime.teme, Vallado et al. 2006) against astropy's TEME frame.

Oracle: astropy (test-only dependency, `test` extra), its ``TEME`` frame transformed to ``GCRS`` and ``ITRS``
at the same epoch, with the very EOP table the core ships (data/eop/finals2000A.all read by
``astropy.utils.iers.IERS_A.open``; automatic downloads off). astropy's TEME -> ITRS is ``gmst82`` of UT1 and
``pom00(x_p, y_p, 0)`` (the reduction of Vallado et al. 2006), its ITRS -> GCRS the IAU 2006/2000A rotation
of ERFA; velocities by its finite differences. Tolerances: 1 m in position (the issue's goal; measured
differences are at the mm level), 1 mm/s in velocity.
"""

from __future__ import annotations

import pathlib

import numpy as np
import pytest
from astropy import units as u
from astropy.coordinates import GCRS, ITRS, TEME, CartesianDifferential, CartesianRepresentation
from astropy.time import Time
from astropy.utils import iers

from deorbit.lifetime.teme import teme_to_gcrf, teme_to_itrf

ROOT = pathlib.Path(__file__).resolve().parents[2]

EPOCHS = [
    "2004-04-06T07:51:28.386009",  # Vallado's example epoch
    "2012-07-01T00:00:10.000000",  # just after a leap second
    "2019-03-01T12:34:56.789000",
    "2023-11-20T06:00:00.000000",  # Delfi-PQ's last months
    "2025-05-05T05:05:05.000000",
]
STATES = [  # TEME, m and m/s: LEO at three inclinations, one eccentric
    ([5094.18016210e3, 6127.64465950e3, 6380.34453270e3], [-4746.131487, 785.818041, 5531.931288]),
    ([6778.0e3, 0.0, 0.0], [0.0, 4780.0, 5990.0]),
    ([-2500.0e3, 6300.0e3, 0.0], [-1000.0, -400.0, 7500.0]),
    ([0.0, -7200.0e3, 300.0e3], [7100.0, 0.0, 1500.0]),
]


@pytest.fixture(scope="module", autouse=True)
def _shipped_eop():
    iers.conf.auto_download = False
    iers.conf.auto_max_age = None
    table = iers.IERS_A.open(str(ROOT / "data" / "eop" / "finals2000A.all"))
    with iers.earth_orientation_table.set(table):
        yield


def _astropy(epoch: str, r: list[float], v: list[float], frame: type) -> tuple[np.ndarray, np.ndarray]:
    t = Time(epoch, scale="utc")
    rep = CartesianRepresentation(np.array(r) * u.m, differentials=CartesianDifferential(np.array(v) * u.m / u.s))
    out = TEME(rep, obstime=t).transform_to(frame(obstime=t)).cartesian
    return out.xyz.to_value(u.m), out.differentials["s"].d_xyz.to_value(u.m / u.s)


@pytest.mark.parametrize("epoch", EPOCHS)
def test_teme_to_gcrf_and_itrf_match_astropy(epoch: str) -> None:
    worst_r = worst_v = 0.0
    for r, v in STATES:
        for ours, frame in ((teme_to_gcrf, GCRS), (teme_to_itrf, ITRS)):
            r_ours, v_ours = ours(epoch + "Z", r, v)
            r_ref, v_ref = _astropy(epoch, r, v, frame)
            dr = float(np.linalg.norm(r_ours - r_ref))
            dv = float(np.linalg.norm(v_ours - v_ref))
            worst_r, worst_v = max(worst_r, dr), max(worst_v, dv)
            assert dr < 1.0, f"{frame.__name__} position differs by {dr:.3f} m"
            assert dv < 1e-3, f"{frame.__name__} velocity differs by {dv:.2e} m/s"
    print(f"{epoch}: worst {worst_r * 1e3:.2f} mm, {worst_v * 1e6:.2f} um/s")


def test_bad_inputs_name_the_argument() -> None:
    from deorbit.errors import InputError

    with pytest.raises(InputError, match="r_teme_m"):
        teme_to_gcrf("2020-01-01T00:00:00Z", [1.0, 2.0], [0.0, 0.0, 0.0])
    with pytest.raises(InputError, match="v_teme_m_s"):
        teme_to_itrf("2020-01-01T00:00:00Z", [7e6, 0.0, 0.0], [float("nan"), 0.0, 0.0])
    with pytest.raises(InputError, match="epoch"):
        teme_to_gcrf("not a date", [7e6, 0.0, 0.0], [0.0, 7e3, 0.0])
