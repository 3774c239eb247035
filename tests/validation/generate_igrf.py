"""Reference IGRF field values for crates/deorbit-core/tests/env_igrf.rs.

Run with the project venv:  python tests/validation/generate_igrf.py
Writes tests/validation/igrf_reference.json.

Oracles (independent implementations, not used at test time):
  * ppigrf 2.1.0   ppigrf.igrf(lon, lat, h_km, datetime, coeff_fn)  geodetic in, (Be, Bn, Bu) out.
                   Run with its own IGRF14.shc and IGRF13.shc, and with an SHC file converted here
                   from data/igrf/igrf12coeffs.txt (IGRF-12: checks our IAGA-table parser).
  * pyIGRF14 1.0.4 pyIGRF14.igrf_value(lat, lon, alt_km, decimal_year) -> (D, I, H, X, Y, Z, F),
                   IGRF-14 only, geodetic WGS-84, X north, Y east, Z down.
Time arguments: ppigrf interpolates in calendar time between its epochs (pandas 'time'
interpolation of datetimes); pyIGRF14 and deorbit use the decimal year
year + (day_of_year - 1 + seconds/86400) / days_in_year. Both are recorded.
"""

import datetime as dt
import json
import math
import os
import tempfile

import numpy as np
import ppigrf
import pyIGRF14

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
SEED = 20240611
N_POINTS = 40


def decimal_year(t: dt.datetime) -> float:
    start = dt.datetime(t.year, 1, 1)
    ndays = 366 if (t.year % 4 == 0 and (t.year % 100 != 0 or t.year % 400 == 0)) else 365
    return t.year + (t - start).total_seconds() / 86400.0 / ndays


def table12_to_shc(path_in: str, path_out: str) -> None:
    """Rewrites the IAGA IGRF-12 table as SHC with a 2020 column = 2015 + 5 * SV."""
    rows, epochs = [], None
    with open(path_in) as fh:
        lines = fh.readlines()
    for line in lines:
        cols = line.split()
        if cols and cols[0] == "g/h":
            epochs = [float(c) for c in cols[3:-1]]
        elif cols and cols[0] in ("g", "h"):
            n, m = int(cols[1]), int(cols[2])
            vals = [float(c) for c in cols[3:]]
            vals = vals[:-1] + [vals[-2] + 5.0 * vals[-1]]
            rows.append((n, m if cols[0] == "g" else -m, vals))
    epochs = epochs + [epochs[-1] + 5.0]
    with open(path_out, "w") as f:
        f.write(f"# IGRF-12 converted\n1 13 {len(epochs)} 2 1 {epochs[0]} {epochs[-1]}\n")
        f.write(" ".join(f"{e:.1f}" for e in epochs) + "\n")
        for n, m, vals in rows:
            f.write(f"{n} {m} " + " ".join(repr(v) for v in vals) + "\n")


def random_points(rng, n, y0, y1):
    pts = []
    for _ in range(n):
        lat = math.degrees(math.asin(rng.uniform(-1.0, 1.0)))
        lon = rng.uniform(-180.0, 180.0)
        alt = rng.uniform(0.0, 1000.0)
        sec = rng.uniform(0.0, (dt.datetime(y1, 1, 1) - dt.datetime(y0, 1, 1)).total_seconds())
        t = dt.datetime(y0, 1, 1) + dt.timedelta(seconds=round(sec))
        pts.append((lat, lon, alt, t))
    # fixed extra points: poles, equator, surface, 1000 km, epoch nodes, last interval
    pts += [
        (89.9999, 0.0, 0.0, dt.datetime(2020, 1, 1)),
        (-89.9999, 45.0, 400.0, dt.datetime(2015, 1, 1)),
        (0.0, 0.0, 0.0, dt.datetime(2000, 1, 1)),
        (45.0, -100.0, 1000.0, dt.datetime(2029, 12, 1)),
        (-30.0, 330.0, 550.0, dt.datetime(2026, 7, 2, 12)),
    ]
    return pts


def ppigrf_ned(lat, lon, alt, t, shc):
    be, bn, bu = ppigrf.igrf(lon, lat, alt, t, coeff_fn=shc)
    return [float(bn.ravel()[0]), float(be.ravel()[0]), -float(bu.ravel()[0])]


def main():
    rng = np.random.default_rng(SEED)
    sitepk = os.path.dirname(ppigrf.__file__)
    shc14 = os.path.join(sitepk, "IGRF14.shc")
    shc13 = os.path.join(sitepk, "IGRF13.shc")
    tmp = tempfile.mkdtemp()
    shc12 = os.path.join(tmp, "IGRF12.shc")
    table12_to_shc(os.path.join(ROOT, "data", "igrf", "igrf12coeffs.txt"), shc12)

    cases = []
    for gen, shc, (y0, y1) in (
        ("igrf14", shc14, (1950, 2030)),
        ("igrf13", shc13, (1950, 2025)),
        ("igrf12", shc12, (1950, 2020)),
    ):
        pts = random_points(rng, N_POINTS, y0, y1)
        if gen != "igrf14":
            pts = [p for p in pts if p[3] < dt.datetime(y1, 1, 1)]
        for lat, lon, alt, t in pts:
            case = {
                "generation": gen,
                "iso_utc": t.strftime("%Y-%m-%dT%H:%M:%SZ"),
                "decimal_year": decimal_year(t),
                "lat_deg": lat,
                "lon_deg": lon,
                "alt_km": alt,
                "ppigrf_ned_nt": ppigrf_ned(lat, lon, alt, t, shc),
            }
            if gen == "igrf14":
                _, _, _, x, y, z, _ = pyIGRF14.igrf_value(lat, lon % 360.0, alt, decimal_year(t))
                case["pyigrf14_ned_nt"] = [x, y, z]
            cases.append(case)
    out = {
        "generator": "tests/validation/generate_igrf.py",
        "seed": SEED,
        "oracles": {
            "ppigrf": ppigrf.__version__ if hasattr(ppigrf, "__version__") else "2.1.0",
            "pyIGRF14": pyIGRF14.__version__,
        },
        "cases": cases,
    }
    with open(os.path.join(HERE, "igrf_reference.json"), "w") as f:
        json.dump(out, f, indent=1)
    print(f"wrote {len(cases)} cases")


if __name__ == "__main__":
    main()
