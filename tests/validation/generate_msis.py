"""Reference values for the Rust NRLMSISE-00 (crates/deorbit-core/tests/msis_oracles.rs).

Two independent oracles evaluated on the same inputs:

* pymsis 0.13 (``pymsis.calculate(..., version=0)``): the NRL Fortran NRLMSISE-00 in single
  precision, called through ``gtd7d`` (total mass density includes anomalous oxygen). Its inputs
  pass through float32, its longitudes are folded into [0, 360) and its local solar time is
  ``utsec/3600 + lon/15`` in float32; we record exactly those effective inputs.
* nrlmsise00 0.1.2 (the C release of Dominik Brodowski, double precision) ``gtd7`` and
  ``gtd7d`` with the same effective inputs: a tight check of our double-precision code.

Run from the repository root with the project virtual environment:

    python tests/validation/generate_msis.py

Writes tests/validation/msis_reference.json.
"""

from __future__ import annotations

import json
from importlib.metadata import version
from pathlib import Path

import numpy as np
import pymsis
from nrlmsise00._nrlmsise00 import gtd7, gtd7d

OUT = Path(__file__).with_name("msis_reference.json")

# (date, f107 previous day, f107a, daily ap, ap history or None)
CONDITIONS = [
    ("2003-03-21T00:00:00", 150.0, 150.0, 4.0, None),
    ("2003-06-21T06:30:00", 70.0, 75.0, 7.0, None),
    ("2003-09-23T12:45:00", 250.0, 210.0, 48.0, None),
    ("2003-12-22T18:15:00", 120.0, 135.0, 27.0, None),
    ("2015-01-05T21:00:00", 180.0, 160.0, 15.0, [15.0, 9.0, 27.0, 32.0, 22.0, 12.5, 7.25]),
    ("2015-03-17T15:00:00", 113.0, 125.0, 108.0, [108.0, 179.0, 207.0, 154.0, 80.0, 39.5, 18.0]),
]
LATS = [-72.0, 0.0, 41.5, 85.0]
LONS = [-150.0, 75.0]
ALTS = [float(a) for a in range(0, 1001, 25)] + [32.5, 62.5, 72.5, 85.0, 95.0, 105.0, 115.0, 122.5]
HISTORY_ALTS = [float(a) for a in range(80, 121, 5)] + [150.0, 250.0, 400.0]


def f32(x: float) -> float:
    return float(np.float32(x))


def main() -> None:
    records = []
    for date, f107, f107a, ap, hist in CONDITIONS:
        dt = np.datetime64(date)
        alts = ALTS if hist is None else HISTORY_ALTS
        aps = hist if hist is not None else [ap] * 7
        kwargs = {"geomagnetic_activity": -1} if hist is not None else {}
        for lat in LATS:
            for lon in LONS:
                n = len(alts)
                out = pymsis.calculate(
                    np.full(n, dt),
                    np.full(n, lon),
                    np.full(n, lat),
                    np.array(alts),
                    np.full(n, f107),
                    np.full(n, f107a),
                    np.tile(np.array(aps, dtype=float), (n, 1)),
                    version=0,
                    **kwargs,
                )
                day = dt.astype("datetime64[D]")
                doy = float((day - dt.astype("datetime64[Y]")).astype(int) + 1)
                sec = float((dt - day).astype("timedelta64[s]").astype(int))
                lon_eff = f32(lon + 360.0 if lon < 0 else lon)
                lst = float(
                    np.float32(np.float32(sec) / np.float32(3600.0))
                    + np.float32(np.float32(lon_eff) / np.float32(15.0))
                )
                for alt, row in zip(alts, out):
                    alt = f32(alt)
                    flags = [0] + [1] * 23
                    kw = {"flags": flags}
                    if hist is not None:
                        flags[9] = -1
                        kw["ap_a"] = [f32(a) for a in aps]
                    args = (2003, int(doy), sec, alt, f32(lat), lon_eff, lst, f32(f107a), f32(f107), f32(ap))
                    dd, tt = gtd7d(*args, **kw)
                    d7, _ = gtd7(*args, **kw)
                    records.append(
                        {
                            "doy": doy,
                            "sec": sec,
                            "alt_km": alt,
                            "lat_deg": f32(lat),
                            "lon_deg": lon_eff,
                            "lst_h": lst,
                            "f107": f32(f107),
                            "f107a": f32(f107a),
                            "ap": f32(ap),
                            "ap_array": None if hist is None else [f32(a) for a in aps],
                            "rho_pymsis_kg_m3": float(f"{row[0]:.9g}"),  # float32 result
                            "t_pymsis_k": float(f"{row[10]:.9g}"),
                            "rho_c_gtd7d_kg_m3": dd[5] * 1e3,
                            "rho_c_gtd7_kg_m3": d7[5] * 1e3,
                            "d_c_m3": [v * 1e6 for v in dd[:5]] + [dd[5] * 1e3] + [v * 1e6 for v in dd[6:]],
                            "t_c_k": list(tt),
                        }
                    )
    meta = {
        "pymsis_version": version("pymsis"),
        "nrlmsise00_version": version("nrlmsise00"),
        "numpy_version": np.__version__,
        "note": "rho_pymsis: pymsis.calculate(version=0) = Fortran gtd7d (includes anomalous O); "
        "rho_c_*: nrlmsise00 C release; inputs are the effective (float32, lon in [0,360)) values",
        "count": len(records),
    }
    OUT.write_text(json.dumps({"meta": meta, "records": records}, separators=(",", ":")) + "\n")
    print(f"wrote {len(records)} records to {OUT}")


if __name__ == "__main__":
    main()
