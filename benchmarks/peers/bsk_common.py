"""Set-up shared by the Basilisk peer cases (basilisk_case_a.py, basilisk_case_b.py): deorbit's
constants, a rigid hub integrated by RK4, point mass + J2 gravity from a degree-2 file, and the Earth's
rotation as a small Python module (GMST only: SPICE kernels are not available offline).

Basilisk is imported inside the functions so that `--help` works without it."""

import math
import os
import platform
import tempfile
import time

import numpy as np

MU = 3.986004418e14
RE = 6378137.0
J2 = 1.08262668355315e-3
W_EARTH = 7.292115146706979e-5
JD_EPOCH = 2458119.5  # 2018-01-01T00:00:00 (UT1 ~ UTC)
DAY_S = 86400.0


def gmst_rad(jd_ut1):
    t = (jd_ut1 - 2451545.0) / 36525.0
    g = 280.46061837 + 360.98564736629 * (jd_ut1 - 2451545.0) + 0.000387933 * t * t - t**3 / 38710000.0
    return math.radians(g % 360.0)


def write_j2_file(path):
    """Point mass + J2 in Basilisk's spherical-harmonics CSV format (C20bar = -J2/sqrt(5))."""
    c20 = -J2 / math.sqrt(5.0)
    with open(path, "w") as f:
        f.write(f"{RE},{MU},0.0,2,2,1,0.0,0.0\n")
        f.write("0,0,1.0,0.0\n1,0,0.0,0.0\n1,1,0.0,0.0\n")
        f.write(f"2,0,{c20!r},0.0\n2,1,0.0,0.0\n2,2,0.0,0.0\n")


def temp_j2_file():
    """A fresh temporary degree-2 gravity file (see write_j2_file); returns its path."""
    path = os.path.join(tempfile.mkdtemp(), "j2_only.csv")
    write_j2_file(path)
    return path


def run_meta(days, step_s, **case):
    """The versions, machine and integrator every Basilisk result records, plus the case's own keys."""
    from importlib.metadata import version

    return {
        "peer": "Basilisk",
        "bsk": version("bsk"),
        "numpy": np.__version__,
        "python": platform.python_version(),
        "machine": platform.machine(),
        **case,
        "days": days,
        "step_s": step_s,
        "integrator": f"svIntegratorRK4, fixed {step_s:g} s (task rate)",
    }


def new_sim(step_s):
    """A simulation with one dynamics task at `step_s` (the task rate is the RK4 step)."""
    from Basilisk.utilities import SimulationBaseClass, macros

    sim = SimulationBaseClass.SimBaseClass()
    proc = sim.CreateNewProcess("dyn")
    proc.addTask(sim.CreateNewTask("task", macros.sec2nano(step_s)))
    return sim


def rigid_spacecraft(mass_kg, inertia):
    from Basilisk.simulation import spacecraft, svIntegrators

    sc = spacecraft.Spacecraft()
    sc.ModelTag = "cubesat"
    sc.hub.mHub = mass_kg
    sc.hub.r_BcB_B = [[0.0], [0.0], [0.0]]
    sc.hub.IHubPntBc_B = inertia
    sc.setIntegrator(svIntegrators.svIntegratorRK4(sc))
    return sc


def add_j2_earth(sc, gravfile):
    """Earth as the central body with the degree-2 field of `gravfile`; returns (factory, earth)."""
    from Basilisk.utilities import simIncludeGravBody

    grav = simIncludeGravBody.gravBodyFactory()
    earth = grav.createEarth()
    earth.isCentralBody = True
    earth.mu = MU
    earth.radEquator = RE
    earth.useSphericalHarmonicsGravityModel(gravfile, 2)
    grav.addBodiesTo(sc)
    return grav, earth


def set_orbit(sc, a_m, e, i_deg, raan_deg, argp_deg, mean_anomaly_deg):
    """Initial position and velocity from Keplerian elements (mean anomaly); returns (r0, v0)."""
    from Basilisk.utilities import orbitalMotion

    el = orbitalMotion.ClassicElements()
    el.a, el.e = a_m, e
    el.i, el.Omega, el.omega = math.radians(i_deg), math.radians(raan_deg), math.radians(argp_deg)
    m = math.radians(mean_anomaly_deg)
    ecc_anomaly = m
    for _ in range(20):
        ecc_anomaly -= (ecc_anomaly - e * math.sin(ecc_anomaly) - m) / (1 - e * math.cos(ecc_anomaly))
    el.f = 2 * math.atan2(
        math.sqrt(1 + e) * math.sin(ecc_anomaly / 2), math.sqrt(1 - e) * math.cos(ecc_anomaly / 2)
    )
    r0, v0 = orbitalMotion.elem2rv(MU, el)
    sc.hub.r_CN_NInit = np.array(r0).reshape(3, 1)
    sc.hub.v_CN_NInit = np.array(v0).reshape(3, 1)
    return r0, v0


def earth_rotation_module(cpu_counter, slot):
    """A SysModel writing the Earth's SpicePlanetStateMsg, J20002Pfix = R3(GMST0 + w t), every call;
    its own CPU time is added to cpu_counter[slot]."""
    from Basilisk.architecture import messaging, sysModel

    theta0 = gmst_rad(JD_EPOCH)

    class EarthRotation(sysModel.SysModel):
        def __init__(self):
            super().__init__()
            self.planetOutMsg = messaging.SpicePlanetStateMsg()
            self.p = messaging.SpicePlanetStateMsgPayload()
            self.p.PlanetName = "earth_planet_data"

        def Reset(self, t):
            self.UpdateState(t)

        def UpdateState(self, t):
            c0 = time.process_time()
            th = theta0 + W_EARTH * t * 1e-9
            c, s = math.cos(th), math.sin(th)
            p = self.p
            p.J20002Pfix = [[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]]
            p.J20002Pfix_dot = [
                [-s * W_EARTH, c * W_EARTH, 0.0],
                [-c * W_EARTH, -s * W_EARTH, 0.0],
                [0.0, 0.0, 0.0],
            ]
            p.computeOrient = 1
            self.planetOutMsg.write(p, t, self.moduleID)
            cpu_counter[slot] += time.process_time() - c0

    module = EarthRotation()
    module.ModelTag = "earthRot"
    return module
