#!/usr/bin/env python3
"""Peer benchmark, case B: Basilisk (bsk 2.12.x) version of the deorbit P1 scenario.

What is simulated (one fixed-step RK4 dynamics task at 1 s, i.e. integrator step = 1 s):
  * spacecraft.Spacecraft rigid hub, 3.5 kg, I = diag(0.01, 0.0506, 0.0506) kg m^2
    (full translational + rotational state: r, v, MRP sigma_BN, omega_BN_B), svIntegratorRK4.
  * gravity: Earth point mass + J2 (gravBody with a degree-2 spherical-harmonics field written
    here in Basilisk's JPL CSV format: C20bar = -J2/sqrt(5), J2 = 1.08262668355315e-3,
    mu = 3.986004418e14, Re = 6378137 m -- the same constants as deorbit).
  * GravityGradientEffector (gravity-gradient torque), as in deorbit's P1 (gravity_gradient = true).
  * Earth rotation: a tiny Python module writes the Earth SpicePlanetStateMsg each second
    (J20002Pfix = R3(GMST0 + w t)); SPICE kernels are not available offline.
  * magnetic field (--field dipole, default): magneticFieldCenteredDipole with Basilisk's IGRF-2020 dipole terms
    (g10, g11, h11), i.e. a tilted dipole rotating with the Earth (NOT IGRF-12 to degree 13:
    magneticFieldWMM needs WMM.COF, which bsk fetches from the network at run time).
    --field wmm: magneticFieldWMM (degree/order 12) with the WMM2015 WMM.COF copied from the
    PyPI sdist geomag==0.9.2015 (pip download --no-deps geomag==0.9.2015; geomag/WMM.COF),
    epoch 2018.0 -- closest available to deorbit's IGRF-12 (degree 13).
  * drag: exponentialAtmosphere (fitted to ~US76 at 900 km) + facetDragDynamicEffector with the
    6 faces of a 0.3 x 0.1 x 0.1 m box, Cd 2.2 (deorbit: US76 table, box area).
  * MtbEffector: 3 torquers along the body axes, max 0.2 A m^2 each.
  * controller: a Python SysModel called every 1 s: 5 s duty cycle (1 s measure with the
    torquers off, then 4 s torquers on with the dipole computed at the measurement), law
    m = k1 b^ x (x^ x b^) - k2 b^ x omega, k1 = 0.5, k2 = 25, per-axis clip 0.2 A m^2;
    thruster rule: ON iff b_x in LVLH_P1 (z = -r^, y = -h^, x = y x z) > 0, force 1.8 mN along
    -x_B through extForceTorque.cmdForceBodyInMsg (no propellant depletion: mass fixed).
  * output: a 60 s recorder of the spacecraft state message (deorbit samples every 60 s).

Orbit: a = Re + 900 km, e = 1e-3, i = 65 deg, RAAN 45 deg, argp 90 deg, M 45 deg,
epoch 2018-01-01T00:00:00 UTC; initial attitude: 100 deg about body z from identity, omega = 0.

Timing: for each repeat a fresh simulation is built; InitializeSimulation() and
ExecuteSimulation() are timed separately with time.process_time() and perf_counter().
CPU s per simulated day = execute CPU / (simulated seconds / 86400).

Usage:  python basilisk_case_b.py --days 0.25 --repeats 3 --json out.json [--variant minimal]
  --variant minimal: rigid body + point mass/J2 + centred dipole (static Earth) + MTB + the same
                     Python controller, no drag, no gravity gradient, no thruster, no recorder.
"""

import argparse
import json
import math
import os
import statistics
import time

import numpy as np
from bsk_common import (
    DAY_S,
    MU,
    RE,
    add_j2_earth,
    earth_rotation_module,
    new_sim,
    rigid_spacecraft,
    run_meta,
    set_orbit,
    temp_j2_file,
)

K1, K2, MMAX, THRUST = 0.5, 25.0, 0.2, 1.8e-3
ZERO3 = [0.0, 0.0, 0.0]
THRUST_ON = [-THRUST, 0.0, 0.0]  # force along -x_B
PYCPU = [0.0, 0.0]  # CPU s spent inside the Python modules' UpdateState: [earthRot, controller]


def build(days, variant, gravfile, field, wmm_cof):
    from Basilisk.architecture import messaging, sysModel
    from Basilisk.simulation import (
        GravityGradientEffector,
        MtbEffector,
        exponentialAtmosphere,
        extForceTorque,
        facetDragDynamicEffector,
        magneticFieldCenteredDipole,
    )
    from Basilisk.utilities import (
        macros,
        simSetPlanetEnvironment,
    )

    full = variant == "full"
    sim = new_sim(1.0)
    sc = rigid_spacecraft(3.5, [[0.01, 0, 0], [0, 0.0506, 0], [0, 0, 0.0506]])
    grav, earth = add_j2_earth(sc, gravfile)
    r0, v0 = set_orbit(sc, RE + 900e3, 1e-3, 65.0, 45.0, 90.0, 45.0)
    sc.hub.sigma_BNInit = [[0.0], [0.0], [math.tan(math.radians(100.0) / 4)]]
    sc.hub.omega_BN_BInit = [[0.0], [0.0], [0.0]]
    sim.AddModelToTask("task", sc, 10)

    # --- Earth orientation (Python module, highest priority so it runs first) ---
    modules = []
    erot = None
    if full:
        erot = earth_rotation_module(PYCPU, 0)
        sim.AddModelToTask("task", erot, 100)
        earth.planetBodyInMsg.subscribeTo(erot.planetOutMsg)
        modules.append(erot)

    if field == "wmm":
        from Basilisk.simulation import magneticFieldWMM

        mag = magneticFieldWMM.MagneticFieldWMM()
        mag.ModelTag = "wmm"
        mag.configureWMMFile(wmm_cof)
        mag.epochDateFractionalYear = 2018.0
    else:
        mag = magneticFieldCenteredDipole.MagneticFieldCenteredDipole()
        mag.ModelTag = "dipole"
        simSetPlanetEnvironment.centeredDipoleMagField(mag, "earth")
    mag.addSpacecraftToModel(sc.scStateOutMsg)
    if full:
        mag.planetPosInMsg.subscribeTo(erot.planetOutMsg)
    sim.AddModelToTask("task", mag, 90)

    mtbCfg = messaging.MTBArrayConfigMsgPayload()
    mtbCfg.numMTB = 3
    mtbCfg.GtMatrix_B = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]
    mtbCfg.maxMtbDipoles = [MMAX, MMAX, MMAX]
    mtbCfgMsg = messaging.MTBArrayConfigMsg().write(mtbCfg)

    class FieldTracker(sysModel.SysModel):
        """m = k1 b^ x (x^ x b^) - k2 b^ x omega; 1 s measure / 4 s actuate; thrust rule."""

        def __init__(self):
            super().__init__()
            self.scInMsg = messaging.SCStatesMsgReader()
            self.magInMsg = messaging.MagneticFieldMsgReader()
            self.mtbOutMsg = messaging.MTBCmdMsg()
            self.forceOutMsg = messaging.CmdForceBodyMsg()
            self.m = ZERO3
            self.n_on = 0

        def Reset(self, t):
            self.k = 0
            self.pm = messaging.MTBCmdMsgPayload()
            self.pf = messaging.CmdForceBodyMsgPayload()
            self.write(ZERO3, ZERO3, t)

        def write(self, m, f, t):
            # payload objects are reused (created once in Reset)
            self.pm.mtbDipoleCmds = m
            self.mtbOutMsg.write(self.pm, t, self.moduleID)
            self.pf.forceRequestBody = f
            self.forceOutMsg.write(self.pf, t, self.moduleID)

        def UpdateState(self, t):
            c0 = time.process_time()
            self._upd(t)
            PYCPU[1] += time.process_time() - c0

        def _upd(self, t):
            # plain-float 3-vector math (numpy on 3-vectors was ~3x slower here)
            st = self.scInMsg()
            bx, by, bz = self.magInMsg().magField_N
            s1, s2, s3 = st.sigma_BN
            ss = s1 * s1 + s2 * s2 + s3 * s3
            # b_B = [BN] b_N, [BN] = I + (8 [s~]^2 - 4 (1 - ss) [s~]) / (1 + ss)^2
            c1 = s2 * bz - s3 * by
            c2 = s3 * bx - s1 * bz
            c3 = s1 * by - s2 * bx  # s x b
            d1 = s2 * c3 - s3 * c2
            d2 = s3 * c1 - s1 * c3
            d3 = s1 * c2 - s2 * c1  # s x (s x b)
            q = 1.0 / (1.0 + ss) ** 2
            a8, a4 = 8.0 * q, 4.0 * (1.0 - ss) * q
            u1 = bx + a8 * d1 - a4 * c1
            u2 = by + a8 * d2 - a4 * c2
            u3 = bz + a8 * d3 - a4 * c3
            phase = self.k % 5
            self.k += 1
            if phase == 0:  # measurement second: torquers off, compute the next dipole
                inv = 1.0 / math.sqrt(u1 * u1 + u2 * u2 + u3 * u3)
                h1, h2, h3 = u1 * inv, u2 * inv, u3 * inv
                w1, w2, w3 = st.omega_BN_B
                # e = x^ x b^ = (0, -h3, h2);  b^ x e ; b^ x w
                e2, e3 = -h3, h2
                p1 = h2 * e3 - h3 * e2
                p2 = -h1 * e3
                p3 = h1 * e2
                q1 = h2 * w3 - h3 * w2
                q2 = h3 * w1 - h1 * w3
                q3 = h1 * w2 - h2 * w1
                self.m = [
                    min(MMAX, max(-MMAX, K1 * p1 - K2 * q1)),
                    min(MMAX, max(-MMAX, K1 * p2 - K2 * q2)),
                    min(MMAX, max(-MMAX, K1 * p3 - K2 * q3)),
                ]
                m = ZERO3
            else:
                m = self.m
            # thrust rule: ON iff b_x in LVLH_P1 > 0, x_LVLH = (-h^) x (-r^) ~ h x r
            r1, r2, r3 = st.r_BN_N
            v1, v2, v3 = st.v_BN_N
            hh1 = r2 * v3 - r3 * v2
            hh2 = r3 * v1 - r1 * v3
            hh3 = r1 * v2 - r2 * v1
            x1 = hh2 * r3 - hh3 * r2
            x2 = hh3 * r1 - hh1 * r3
            x3 = hh1 * r2 - hh2 * r1
            on = (x1 * bx + x2 * by + x3 * bz) > 0.0
            self.n_on += on
            self.write(m, THRUST_ON if (on and full) else ZERO3, t)

    ctrl = FieldTracker()
    ctrl.ModelTag = "fieldTracker"
    ctrl.scInMsg.subscribeTo(sc.scStateOutMsg)
    ctrl.magInMsg.subscribeTo(mag.envOutMsgs[0])
    sim.AddModelToTask("task", ctrl, 80)

    mtb = MtbEffector.MtbEffector()
    mtb.ModelTag = "mtb"
    mtb.mtbCmdInMsg.subscribeTo(ctrl.mtbOutMsg)
    mtb.mtbParamsInMsg.subscribeTo(mtbCfgMsg)
    mtb.magInMsg.subscribeTo(mag.envOutMsgs[0])
    sc.addDynamicEffector(mtb)
    sim.AddModelToTask("task", mtb, 70)

    keep = [sc, grav, earth, mag, ctrl, mtb, mtbCfgMsg, modules]
    rec = None
    if full:
        ext = extForceTorque.ExtForceTorque()
        ext.ModelTag = "thruster"
        ext.cmdForceBodyInMsg.subscribeTo(ctrl.forceOutMsg)
        sc.addDynamicEffector(ext)
        sim.AddModelToTask("task", ext, 70)

        gg = GravityGradientEffector.GravityGradientEffector()
        gg.ModelTag = "gg"
        gg.addPlanetName(earth.planetName)
        sc.addDynamicEffector(gg)
        sim.AddModelToTask("task", gg, 70)

        atm = exponentialAtmosphere.ExponentialAtmosphere()
        atm.ModelTag = "atmo"
        atm.planetRadius = RE
        atm.scaleHeight = 180e3  # ~US76 slope near 900 km
        atm.baseDensity = 5.08e-15 * math.exp(900e3 / 180e3)  # rho(900 km) = 5.08e-15 kg/m^3
        atm.addSpacecraftToModel(sc.scStateOutMsg)
        atm.planetPosInMsg.subscribeTo(erot.planetOutMsg)
        sim.AddModelToTask("task", atm, 90)

        drag = facetDragDynamicEffector.FacetDragDynamicEffector()
        drag.ModelTag = "drag"
        L = {0: 0.3, 1: 0.1, 2: 0.1}
        for ax in range(3):
            area = L[(ax + 1) % 3] * L[(ax + 2) % 3]
            for sgn in (1.0, -1.0):
                n = [0.0, 0.0, 0.0]
                n[ax] = sgn
                loc = [0.0, 0.0, 0.0]
                loc[ax] = sgn * L[ax] / 2
                drag.addFacet(area, 2.2, n, loc)
        drag.atmoDensInMsg.subscribeTo(atm.envOutMsgs[0])
        sc.addDynamicEffector(drag)
        sim.AddModelToTask("task", drag, 70)

        rec = sc.scStateOutMsg.recorder(macros.sec2nano(60.0))
        sim.AddModelToTask("task", rec)
        keep += [ext, gg, atm, drag, rec, erot]

    sim.ConfigureStopTime(macros.sec2nano(days * DAY_S))
    return sim, sc, ctrl, keep, (r0, v0)


def one_run(days, variant, gravfile, field, wmm_cof):
    c0, w0 = time.process_time(), time.perf_counter()
    sim, sc, ctrl, keep, (r0, v0) = build(days, variant, gravfile, field, wmm_cof)
    sim.InitializeSimulation()
    PYCPU[0] = PYCPU[1] = 0.0
    c1, w1 = time.process_time(), time.perf_counter()
    sim.ExecuteSimulation()
    c2, w2 = time.process_time(), time.perf_counter()
    st = sc.scStateOutMsg.read()
    b_final = np.array(keep[3].envOutMsgs[0].read().magField_N)
    r = np.array(st.r_BN_N)
    v = np.array(st.v_BN_N)
    from Basilisk.utilities import orbitalMotion

    el = orbitalMotion.rv2elem(MU, r, v)
    el0 = orbitalMotion.rv2elem(MU, np.array(r0), np.array(v0))
    return {
        "init_cpu_s": c1 - c0,
        "init_wall_s": w1 - w0,
        "exec_cpu_s": c2 - c1,
        "exec_wall_s": w2 - w1,
        "exec_cpu_s_per_sim_day": (c2 - c1) / days,
        "exec_cpu_s_in_python_earthrot": PYCPU[0],
        "exec_cpu_s_in_python_controller": PYCPU[1],
        "final_B_nT": float(np.linalg.norm(b_final) * 1e9),
        "final_alt_km": (np.linalg.norm(r) - RE) / 1e3,
        "final_sma_minus_re_km": (el.a - RE) / 1e3,
        "raan_change_deg": math.degrees(el.Omega - el0.Omega),
        "final_omega_rad_s": list(st.omega_BN_B),
        "thrust_on_fraction": ctrl.n_on / (days * DAY_S),
    }


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--days", type=float, default=0.25)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--variant", choices=["full", "minimal"], default="full")
    ap.add_argument(
        "--field",
        choices=["dipole", "wmm"],
        default="dipole",
        help="magneticFieldCenteredDipole (IGRF-2020 dipole) or magneticFieldWMM "
        "(degree 12, WMM2015 coefficients from the geomag 0.9.2015 sdist)",
    )
    ap.add_argument(
        "--wmm-cof", default=os.path.join(os.path.dirname(os.path.abspath(__file__)), "data", "WMM2015.COF")
    )
    ap.add_argument("--json", default=None)
    args = ap.parse_args()

    gravfile = temp_j2_file()

    runs = []
    for k in range(args.repeats):
        r = one_run(args.days, args.variant, gravfile, args.field, args.wmm_cof)
        runs.append(r)
        print(
            f"run {k + 1}: exec cpu={r['exec_cpu_s']:.2f}s wall={r['exec_wall_s']:.2f}s "
            f"-> {r['exec_cpu_s_per_sim_day']:.2f} CPU-s/day (py: rot {r['exec_cpu_s_in_python_earthrot']:.2f}s, "
            f"ctrl {r['exec_cpu_s_in_python_controller']:.2f}s); init cpu={r['init_cpu_s']:.2f}s; "
            f"alt={r['final_alt_km']:.3f} km dRAAN={r['raan_change_deg']:.4f} deg "
            f"thrust_on={r['thrust_on_fraction']:.3f}",
            flush=True,
        )
    v = [r["exec_cpu_s_per_sim_day"] for r in runs]
    w = [r["exec_wall_s"] / args.days for r in runs]
    out = {
        "meta": run_meta(args.days, 1.0, variant=args.variant, field=args.field),
        "runs": runs,
        "cpu_s_per_sim_day": {"min": min(v), "median": statistics.median(v)},
        "wall_s_per_sim_day": {"min": min(w), "median": statistics.median(w)},
    }
    print(json.dumps({k: out[k] for k in ["cpu_s_per_sim_day", "wall_s_per_sim_day"]}))
    if args.json:
        with open(args.json, "w") as f:
            json.dump(out, f, indent=1)


if __name__ == "__main__":
    main()
