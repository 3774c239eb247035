"""Reference values for the gnc attitude helpers (crates/deorbit-core/tests/gnc_attitude.rs).

Oracle: scipy.spatial.transform.Rotation and scipy.integrate.solve_ivp (DOP853).

* `dcm_cases`: random unit quaternions [x, y, z, w] (scalar last) and the attitude matrix
  A = R.as_matrix().T (scipy's matrix rotates body vectors into the reference frame, so its
  transpose is the GCRF->body matrix A(q) of docs/models.md#p1-attitude-kinematics), plus scipy's
  quaternion recovered from A.T.
* `torque_free`: an asymmetric rigid body integrated by DOP853 (rtol 1e-12, atol 1e-14) in a
  DIFFERENT parametrisation from the Rust code: the 9 entries of A with dA/dt = -[w x] A together
  with Euler's equations. Rust integrates the quaternion and must reproduce A(t) and w(t).

Run:  python tests/validation/generate_gnc.py
"""

import json
from pathlib import Path

import numpy as np
import scipy
from scipy.integrate import solve_ivp
from scipy.spatial.transform import Rotation

OUT = Path(__file__).with_name("gnc_attitude_reference.json")


def skew(a):
    return np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])


def main():
    rng = np.random.default_rng(20180101)
    cases = []
    for _ in range(25):
        q = rng.normal(size=4)
        q /= np.linalg.norm(q)
        rot = Rotation.from_quat(q)  # scalar-last
        a = rot.as_matrix().T
        q_back = Rotation.from_matrix(a.T).as_quat()
        if q_back[3] < 0:
            q_back = -q_back
        cases.append({"q": q.tolist(), "dcm_body_gcrf": a.tolist(), "q_from_dcm": q_back.tolist()})

    j = np.diag([0.012, 0.0506, 0.0455])
    j[0, 1] = j[1, 0] = -0.0006
    j[1, 2] = j[2, 1] = -0.0003
    j_inv = np.linalg.inv(j)
    w0 = np.array([0.08, -0.15, 0.11])
    q0 = np.array([0.2, -0.4, 0.1, 0.0])
    q0[3] = np.sqrt(1.0 - np.sum(q0[:3] ** 2))
    a0 = Rotation.from_quat(q0).as_matrix().T

    def rhs(_t, y):
        a = y[:9].reshape(3, 3)
        w = y[9:]
        a_dot = -skew(w) @ a
        w_dot = j_inv @ (-np.cross(w, j @ w))
        return np.concatenate([a_dot.ravel(), w_dot])

    t_out = [0.0, 50.0, 200.0, 600.0]
    sol = solve_ivp(
        rhs,
        (0.0, t_out[-1]),
        np.concatenate([a0.ravel(), w0]),
        method="DOP853",
        rtol=1e-12,
        atol=1e-14,
        t_eval=t_out,
    )
    traj = [
        {
            "t_s": float(t),
            "dcm_body_gcrf": sol.y[:9, k].reshape(3, 3).tolist(),
            "omega_body_rad_s": sol.y[9:, k].tolist(),
        }
        for k, t in enumerate(sol.t)
    ]

    ref = {
        "generator": "tests/validation/generate_gnc.py",
        "scipy_version": scipy.__version__,
        "numpy_version": np.__version__,
        "dcm_cases": cases,
        "torque_free": {
            "inertia_kg_m2": j.tolist(),
            "q0": q0.tolist(),
            "omega0_body_rad_s": w0.tolist(),
            "trajectory": traj,
        },
    }
    OUT.write_text(json.dumps(ref, indent=1) + "\n")
    print(f"wrote {OUT}")


if __name__ == "__main__":
    main()
