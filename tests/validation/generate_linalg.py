"""Reference solutions of the continuous algebraic Riccati equation for the LQR of the drag re-entry
guidance tracking (Omar & Bevilacqua 2019, eqs 14-15): the Schweighart-Sedwick in-plane relative
motion with one input, the differential ballistic coefficient acting along track.

Oracle: scipy.linalg.solve_continuous_are (a Schur-vector method, independent of the Rust solver's
matrix-sign-function iteration). Test oracle only; nothing in the package imports scipy.

Run:  python tests/validation/generate_linalg.py
Writes tests/validation/linalg_reference.json (the matrices A, B, Q, R are written out in full, so
the Rust test uses exactly the numbers solved here).
"""

import json
import pathlib

import numpy as np
import scipy
from scipy.linalg import solve_continuous_are

MU = 3.986004418e14  # m^3/s^2 (crate::constants::MU_EARTH_M3_S2)
R_E = 6378137.0  # m (crate::constants::R_EARTH_EQ_M)
J2 = 1.08262668355315e-3  # (crate::constants::J2)
INC = np.radians(51.6)
LENGTH_M = 1000.0  # non-dimensional length unit (1 km); time unit 1/n
Q_SI = np.diag([0.0, 1.0, 0.0, 0.0])  # m^-2: along-track error only
R_SI = np.array([[1e8]])  # (m^2/kg)^-2
# (altitude, density): orders of magnitude along a drag re-entry, B = -rho v^2 grows 1000-fold.
CASES = [(300e3, 2.0e-11), (200e3, 3.0e-10), (150e3, 2.0e-9), (120e3, 2.0e-8)]


def ss_system(alt_m, rho):
    a = R_E + alt_m
    n = np.sqrt(MU / a**3)
    c = np.sqrt(1 + 3 * J2 * R_E**2 / (8 * a**2) * (1 + 3 * np.cos(2 * INC)))
    d = 2 * n * c
    b = (5 * c**2 - 2) * n**2
    v2 = MU / a
    A = np.array([[0, 0, 1, 0], [0, 0, 0, 1], [b, 0, 0, d], [0, 0, -d, 0]], dtype=float)
    B = np.array([[0.0], [0.0], [0.0], [-rho * v2]])
    return n, A, B


def solve(A, B, Q, R):
    X = solve_continuous_are(A, B, Q, R)
    K = np.linalg.solve(R, B.T @ X)
    res = A.T @ X + X @ A - X @ B @ np.linalg.solve(R, B.T @ X) + Q
    denom = np.linalg.norm(Q) + 2 * np.linalg.norm(A.T @ X) + np.linalg.norm(X @ B @ K)
    return X, K, float(np.linalg.norm(res) / denom)


def main():
    cases = []
    for alt, rho in CASES:
        n, A, B = ss_system(alt, rho)
        # Non-dimensional form: x_si = T x_nd, t = tau / n; cost scaled by n (K unchanged).
        T = np.diag([LENGTH_M, LENGTH_M, LENGTH_M * n, LENGTH_M * n])
        Ti = np.linalg.inv(T)
        A_nd = Ti @ A @ T / n
        B_nd = Ti @ B / n
        Q_nd = T @ Q_SI @ T
        for units, (a_, b_, q_, r_) in [("si", (A, B, Q_SI, R_SI)), ("nondim", (A_nd, B_nd, Q_nd, R_SI))]:
            X, K, rel = solve(a_, b_, q_, r_)
            cases.append(
                {
                    "altitude_m": alt,
                    "rho_kg_m3": rho,
                    "units": units,
                    "mean_motion_rad_s": n,
                    "length_unit_m": LENGTH_M,
                    "A": a_.tolist(),
                    "B": b_.tolist(),
                    "Q": q_.tolist(),
                    "R": r_.tolist(),
                    "X": X.tolist(),
                    "K": K.tolist(),
                    "scipy_residual_rel": rel,
                    "closed_loop_max_re": float(np.max(np.linalg.eigvals(a_ - b_ @ K).real)),
                }
            )
    out = {
        "generator": "tests/validation/generate_linalg.py",
        "scipy": scipy.__version__,
        "numpy": np.__version__,
        "inclination_deg": 51.6,
        "cases": cases,
    }
    path = pathlib.Path(__file__).with_name("linalg_reference.json")
    path.write_text(json.dumps(out, indent=1) + "\n")
    for c in cases:
        print(
            f"{c['altitude_m'] / 1e3:5.0f} km {c['units']:6s} residual {c['scipy_residual_rel']:.1e} "
            f"K = {np.array(c['K']).ravel()} max Re(A-BK) = {c['closed_loop_max_re']:.3e}"
        )


if __name__ == "__main__":
    main()
