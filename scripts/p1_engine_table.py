"""Reproduce the P1 engine table of docs/VALIDATION.md.

Runs every engine of P1 Table 1 with both thrust models for 20 days (or to 100 km) from the shipped
scenarios and writes one JSON record per engine/model (about 30 s on the 2-core dev machine):

    python scripts/p1_engine_table.py [--out docs/validation/p1_engines.json]
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np
from deorbit._io import write_json
from deorbit.scenario import load_scenario
from deorbit.sims.p1 import job as p1

ENGINES = ("electrospray", "uppt", "hall", "cat", "ucat")
THRUST_MODELS = ("physical", "anti_velocity")
ONE_DAY_S = 86400.0
ONE_HOUR_S = 3600.0


def engine_record(engine: str, thrust_model: str) -> dict:
    """Summary of one 20-day run plus the extra columns the validation table quotes."""
    scn = load_scenario(f"scenarios/p1/{engine}.toml")
    thruster = scn.thruster.model_copy(update={"thrust_model": thrust_model})
    scn = scn.model_copy(update={"thruster": thruster})
    t0 = time.perf_counter()
    res = p1.simulate(scn)
    record = p1.summary_dict(scn, res["summary"], time.perf_counter() - t0)

    cols = p1.series_columns(res["series"], scn.epoch)
    t = cols["t_s"]
    record["e_initial"] = float(cols["eccentricity"][0])
    record["e_final"] = float(cols["eccentricity"][-1])
    sma = cols["energy_semi_major_axis_km"]
    record["a_drop_km"] = float(sma[0] - sma[-1])

    rates = np.abs(np.degrees(np.c_[cols["wx_rad_s"], cols["wy_rad_s"], cols["wz_rad_s"]]))
    dipoles = np.abs(np.c_[cols["mx_A_m2"], cols["my_A_m2"], cols["mz_A_m2"]])
    after = t > ONE_DAY_S
    if after.any():
        record["max_rate_deg_s_after_1d"] = float(rates[after].max())
        record["dipole_median_A_m2_after_1d"] = [float(v) for v in np.median(dipoles[after], axis=0)]
    else:
        record["max_rate_deg_s_after_1d"] = None
        record["dipole_median_A_m2_after_1d"] = None
    first_hour = t < ONE_HOUR_S
    record["dipole_max_A_m2_first_hour"] = [float(v) for v in dipoles[first_hour].max(axis=0)]
    return record


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--out", type=Path, default=Path("docs/validation/p1_engines.json"))
    args = parser.parse_args()

    table = {}
    for engine in ENGINES:
        for model in THRUST_MODELS:
            rec = engine_record(engine, model)
            table[f"{engine}/{model}"] = rec
            print(
                f"{engine:13s} {model:13s} deorbited={rec['deorbited']!s:5s} "
                f"t={rec['deorbit_time_days']} perigee={rec['final_perigee_altitude_km']:.1f} km "
                f"drop={rec['perigee_drop_km']:.1f} km",
                flush=True,
            )
    write_json(args.out, table)
    print("wrote", args.out)


if __name__ == "__main__":
    main()
