#!/usr/bin/env python3
"""Peer benchmark, case A: Basilisk (bsk 2.12.x) 14-day LEO propagation (J2 + NRLMSISE-00 drag).

Case (the same as deorbit's and orekit_case_a.py): a = 6378.137 + 400 km, e = 0, i = 51.6 deg,
RAAN = argp = anomaly = 0, epoch 2018-01-01T00:00:00 UTC, mass 2.6 kg, Cd 2.2, A = 0.05 m^2.

What is simulated (one fixed-step RK4 dynamics task; the task rate is the integrator step):
  * spacecraft.Spacecraft rigid hub (Basilisk always integrates the attitude too; the hub is given
    an isotropic inertia and no torques, so the attitude states are cheap passengers).
  * gravity: point mass + J2 as a degree-2 spherical-harmonics file written here in Basilisk's CSV
    format (C20bar = -J2/sqrt(5), deorbit's constants).
  * Earth rotation: a Python module writes the Earth SpicePlanetStateMsg every step
    (J20002Pfix = R3(GMST0 + w t)); SPICE kernels are not available offline.
  * msisAtmosphere (NRLMSISE-00) with 23 constant space-weather messages: the 21 Ap slots = 4,
    F10.7 (81-day mean and previous day) = 150; epoch message 2018-01-01.
  * zeroWindModel (air co-rotating with the Earth) + dragDynamicEffector (cannonball, Cd 2.2,
    projected area 0.05 m^2).
  * no recorder (the timing is the propagation alone); the final state is read from the message.

Timing: for each repeat a fresh simulation is built; InitializeSimulation() and ExecuteSimulation()
are timed separately with time.process_time() and perf_counter(). The Python Earth-rotation
module's own CPU is reported separately.

Usage:  python basilisk_case_a.py --days 14 --step-s 10 --repeats 3 --json out.json
"""

import argparse
import json
import math
import statistics
import time

import numpy as np
from bsk_common import (
    DAY_S,
    JD_EPOCH,
    RE,
    W_EARTH,
    add_j2_earth,
    earth_rotation_module,
    gmst_rad,
    new_sim,
    rigid_spacecraft,
    run_meta,
    set_orbit,
    temp_j2_file,
)

F107, F107A, AP = 150.0, 150.0, 4.0
N_AP_SLOTS = 21  # ap_24_0, ap_3_0, ap_3_-3, ..., ap_3_-57; then f107_1944_0, f107_24_-24
PYCPU = [0.0]


def build(days, step_s, gravfile):
    from Basilisk.architecture import messaging
    from Basilisk.simulation import dragDynamicEffector, msisAtmosphere, zeroWindModel
    from Basilisk.utilities import macros

    sim = new_sim(step_s)
    sc = rigid_spacecraft(2.6, [[0.01, 0, 0], [0, 0.01, 0], [0, 0, 0.01]])
    grav, earth = add_j2_earth(sc, gravfile)
    set_orbit(sc, RE + 400e3, 0.0, 51.6, 0.0, 0.0, 0.0)
    sim.AddModelToTask("task", sc, 10)

    erot = earth_rotation_module(PYCPU, 0)
    sim.AddModelToTask("task", erot, 100)
    earth.planetBodyInMsg.subscribeTo(erot.planetOutMsg)

    atm = msisAtmosphere.MsisAtmosphere()
    atm.ModelTag = "msis"
    atm.addSpacecraftToModel(sc.scStateOutMsg)
    atm.planetPosInMsg.subscribeTo(erot.planetOutMsg)
    epoch = messaging.EpochMsgPayload()
    epoch.year, epoch.month, epoch.day = 2018, 1, 1
    epoch.hours, epoch.minutes, epoch.seconds = 0, 0, 0.0
    epoch_msg = messaging.EpochMsg().write(epoch)
    atm.epochInMsg.subscribeTo(epoch_msg)
    sw_msgs = []
    for k in range(N_AP_SLOTS + 2):
        pl = messaging.SwDataMsgPayload()
        pl.dataValue = AP if k < N_AP_SLOTS else (F107A if k == N_AP_SLOTS else F107)
        msg = messaging.SwDataMsg().write(pl)
        atm.swDataInMsgs[k].subscribeTo(msg)
        sw_msgs.append(msg)
    sim.AddModelToTask("task", atm, 90)

    wind = zeroWindModel.ZeroWindModel()
    wind.ModelTag = "wind"
    wind.addSpacecraftToModel(sc.scStateOutMsg)
    wind.planetPosInMsg.subscribeTo(erot.planetOutMsg)
    sim.AddModelToTask("task", wind, 90)

    drag = dragDynamicEffector.DragDynamicEffector()
    drag.ModelTag = "drag"
    drag.coreParams.projectedArea = 0.05
    drag.coreParams.dragCoeff = 2.2
    drag.coreParams.comOffset = [0.0, 0.0, 0.0]
    drag.atmoDensInMsg.subscribeTo(atm.envOutMsgs[0])
    drag.windVelInMsg.subscribeTo(wind.envOutMsgs[0])
    sc.addDynamicEffector(drag)
    sim.AddModelToTask("task", drag, 70)

    sim.ConfigureStopTime(macros.sec2nano(days * DAY_S))
    keep = [sc, grav, earth, erot, atm, epoch_msg, sw_msgs, wind, drag]
    return sim, sc, keep


def one_run(days, step_s, gravfile):
    c0, w0 = time.process_time(), time.perf_counter()
    sim, sc, keep = build(days, step_s, gravfile)
    sim.InitializeSimulation()
    PYCPU[0] = 0.0
    c1, w1 = time.process_time(), time.perf_counter()
    sim.ExecuteSimulation()
    c2, w2 = time.process_time(), time.perf_counter()
    st = sc.scStateOutMsg.read()
    r = np.array(st.r_BN_N)
    theta = gmst_rad(JD_EPOCH) + W_EARTH * days * DAY_S
    r_f = (
        np.array(
            [[math.cos(theta), math.sin(theta), 0.0], [-math.sin(theta), math.cos(theta), 0.0], [0, 0, 1]]
        )
        @ r
    )
    rho_final = keep[4].envOutMsgs[0].read().neutralDensity
    # geodetic altitude (WGS-84) of the final position, rotation about z only (as simulated)
    a_e, f = RE, 1.0 / 298.257223563
    e2 = f * (2.0 - f)
    p = math.hypot(r[0], r[1])
    lat = math.atan2(r[2], p * (1.0 - e2))
    for _ in range(8):
        n = a_e / math.sqrt(1.0 - e2 * math.sin(lat) ** 2)
        h = p / math.cos(lat) - n
        lat = math.atan2(r[2], p * (1.0 - e2 * n / (n + h)))
    return {
        "init_cpu_s": c1 - c0,
        "init_wall_s": w1 - w0,
        "exec_cpu_s": c2 - c1,
        "exec_wall_s": w2 - w1,
        "exec_cpu_s_in_python_earthrot": PYCPU[0],
        "final_geodetic_alt_km": h / 1e3,
        "final_geodetic_lat_deg": math.degrees(lat),
        "final_lon_deg": math.degrees(math.atan2(r_f[1], r_f[0])),
        "final_density_kg_m3": rho_final,
    }


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--days", type=float, default=14.0)
    ap.add_argument("--step-s", type=float, default=10.0)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--json", default=None)
    args = ap.parse_args()

    gravfile = temp_j2_file()
    runs = []
    for k in range(args.repeats):
        r = one_run(args.days, args.step_s, gravfile)
        runs.append(r)
        print(
            f"run {k + 1}: exec cpu={r['exec_cpu_s']:.2f}s wall={r['exec_wall_s']:.2f}s "
            f"(py earthRot {r['exec_cpu_s_in_python_earthrot']:.2f}s); init cpu={r['init_cpu_s']:.2f}s; "
            f"final alt={r['final_geodetic_alt_km']:.3f} km",
            flush=True,
        )
    cpu = [r["exec_cpu_s"] for r in runs]
    out = {
        "meta": run_meta(args.days, args.step_s),
        "runs": runs,
        "cpu_s": {"min": min(cpu), "median": statistics.median(cpu)},
        "final_geodetic_alt_km": runs[-1]["final_geodetic_alt_km"],
    }
    print(json.dumps({k: out[k] for k in ["cpu_s", "final_geodetic_alt_km"]}))
    if args.json:
        with open(args.json, "w") as f:
            json.dump(out, f, indent=1)


if __name__ == "__main__":
    main()
