"""Reproduces the P1 engine table of docs/VALIDATION.md: every engine of P1 Table 1 with both thrust
models, 20 days (or to 100 km). Usage: python scripts/p1_engine_table.py [OUT.json]  (about 30 s)."""

import json
import time

import numpy as np
from deorbit import p1
from deorbit.scenario import load_scenario

out = {}
for eng in ["electrospray", "uppt", "hall", "cat", "ucat"]:
    for model in ["physical", "anti_velocity"]:
        scn = load_scenario(f"scenarios/p1/{eng}.toml")
        scn = scn.model_copy(update={"thruster": scn.thruster.model_copy(update={"thrust_model": model})})
        t0 = time.perf_counter()
        res = p1.simulate(scn)
        dt = time.perf_counter() - t0
        s = p1.summary_dict(scn, res["summary"], dt)
        cols = p1.series_columns(res["series"], scn.epoch)
        s["e_initial"] = float(cols["eccentricity"][0])
        s["e_final"] = float(cols["eccentricity"][-1])
        s["a_drop_km"] = float(cols["energy_semi_major_axis_km"][0] - cols["energy_semi_major_axis_km"][-1])
        w = np.abs(np.degrees(np.c_[cols["wx_rad_s"], cols["wy_rad_s"], cols["wz_rad_s"]]))
        after = cols["t_s"] > 86400
        s["max_rate_deg_s_after_1d"] = float(w[after].max()) if after.any() else None
        m = np.abs(np.c_[cols["mx_A_m2"], cols["my_A_m2"], cols["mz_A_m2"]])
        s["dipole_median_A_m2_after_1d"] = (
            [float(np.median(m[after, k])) for k in range(3)] if after.any() else None
        )
        s["dipole_max_A_m2_first_hour"] = [float(m[cols["t_s"] < 3600, k].max()) for k in range(3)]
        out[f"{eng}/{model}"] = s
        print(
            eng,
            model,
            s["deorbited"],
            s["deorbit_time_days"],
            round(s["final_perigee_altitude_km"], 1),
            round(s["perigee_drop_km"], 1),
            flush=True,
        )
import sys
from pathlib import Path

dest = Path(sys.argv[1]) if len(sys.argv) > 1 else Path("docs/validation/p1_engines.json")
dest.write_text(json.dumps(out, indent=1) + "\n")
print("wrote", dest)
