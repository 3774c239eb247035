"""Generate GCRS -> ITRS reference values for the frames validation tests.

Oracle: astropy (with pyerfa), using the same IERS finals2000A file the core ships
(data/eop/finals2000A.all), automatic downloads disabled. For each epoch it writes

* the rotation matrix ITRS <- GCRS, formed by astropy's own GCRS->CIRS and CIRS->ITRS matrices,
* GCRS positions and the ITRS positions astropy's frame graph gives for them (SkyCoord transform),
  which must agree with the matrix (checked here),
* the UT1-UTC and polar motion astropy interpolates from the table.

Run:  python tests/validation/generate_frames.py   (writes tests/validation/frames_astropy_reference.json)
"""

from __future__ import annotations

import json
import pathlib

import astropy
import erfa
import numpy as np
from astropy import units as u
from astropy.coordinates import GCRS, ITRS, CartesianRepresentation
from astropy.coordinates.builtin_frames.intermediate_rotation_transforms import (
    cirs_to_itrs_mat,
    gcrs_to_cirs_mat,
)
from astropy.time import Time
from astropy.utils import iers

ROOT = pathlib.Path(__file__).resolve().parents[2]
OUT = ROOT / "tests" / "validation" / "frames_astropy_reference.json"

EPOCHS = [
    "2004-04-06T07:51:28.386009",  # Vallado example 3-15 epoch
    "1990-07-15T10:20:30.000000",
    "2000-01-01T12:00:00.000000",
    "2010-03-03T03:03:03.300000",
    "2016-12-31T23:00:00.000000",  # hour before a leap second
    "2017-01-01T00:00:30.000000",  # just after it
    "2018-01-01T00:00:00.000000",  # P1 epoch
    "2018-04-15T18:45:12.125000",
    "2020-02-29T06:00:00.000000",
    "2024-06-10T03:14:15.926535",
    "2026-09-01T00:00:00.000000",  # inside the predictions
]

POSITIONS_KM = [
    [5102.508958, 6123.011401, 6378.136928],
    [-6678.0, 1234.5, -512.25],
    [0.0, 0.0, 7000.0],
    [42164.0, 0.0, 0.0],
]


def main() -> None:
    iers.conf.auto_download = False
    iers.conf.auto_max_age = None
    table = iers.IERS_A.open(str(ROOT / "data" / "eop" / "finals2000A.all"))
    iers.earth_orientation_table.set(table)

    cases = []
    for iso in EPOCHS:
        t = Time(iso, scale="utc", precision=9)
        m = cirs_to_itrs_mat(t) @ gcrs_to_cirs_mat(t)
        dut1 = float(t.delta_ut1_utc)
        xp, yp = table.pm_xy(t)
        pos = []
        for r_km in POSITIONS_KM:
            g = GCRS(CartesianRepresentation(np.array(r_km) * u.km), obstime=t)
            it = g.transform_to(ITRS(obstime=t)).cartesian.xyz.to_value(u.m)
            via_matrix = m @ (np.array(r_km) * 1e3)
            assert np.max(np.abs(it - via_matrix)) < 1e-6, (iso, it - via_matrix)
            pos.append({"r_gcrf_m": [x * 1e3 for x in r_km], "r_itrf_m": it.tolist()})
        cases.append(
            {
                "utc": iso,
                "dcm_itrf_gcrf": m.tolist(),
                "ut1_minus_utc_s": dut1,
                "xp_arcsec": float(xp.to_value(u.arcsec)),
                "yp_arcsec": float(yp.to_value(u.arcsec)),
                "positions": pos,
            }
        )

    out = {
        "oracle": f"astropy {astropy.__version__}, pyerfa {erfa.__version__}, numpy {np.__version__}",
        "eop": "data/eop/finals2000A.all (IERS_A.open), auto_download disabled",
        "matrix": "cirs_to_itrs_mat(t) @ gcrs_to_cirs_mat(t): erfa c2i06a, era00, pom00(sp00)",
        "cases": cases,
    }
    OUT.write_text(json.dumps(out, indent=1) + "\n")
    print(f"wrote {OUT} ({len(cases)} epochs)")


if __name__ == "__main__":
    main()
