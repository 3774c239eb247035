"""Reference values for the Floquet analysis of P1's linearised tracker (P1 eqs 10-21;
docs/models.md#p1-floquet-analysis).

Independent oracle: scipy's DOP853 (rtol 1e-12, atol 1e-40, i.e. relative control for every entry above 1e-28) on the
16-dimensional state-transition ODE, with b_x(t) from the closed-form aligned-dipole magnitude
B0 (R/r)^3 sqrt(1 + 3 sin^2 i sin^2 u) (no sampling or interpolation), eigenvalues by numpy.
Only the dominant multiplier of each monodromy matrix is recorded: the others lie up to ~30 decades
below it and are rounding noise in any explicitly formed monodromy matrix.

Run:  python tests/validation/generate_floquet.py
Writes tests/validation/floquet_reference.json.
"""

import json
import pathlib

import numpy as np
import scipy
from scipy.integrate import solve_ivp

MU = 3.986004418e14  # m^3/s^2 (crate::constants::MU_EARTH_M3_S2)
R_REF = 6371.2e3  # dipole reference radius, m
B0 = 29.87e-6  # T
ALT = 900e3
A = R_REF + ALT  # orbit radius (the check period 6170.5 s of docs/models.md#p1-floquet-checks)
INC = np.radians(65.0)
J = (0.01, 0.0506, 0.0506)
K1, K2 = 0.5, 25.0
T = 2 * np.pi * np.sqrt(A**3 / MU)
WX_DEG = [0.0, 0.5, 1.0, -1.0, 2.0, -2.0, 3.0, 5.0, -5.0, 7.5, 10.0, -10.0]


def bx(t):
    u = 2 * np.pi * t / T
    return B0 * (R_REF / A) ** 3 * np.sqrt(1 + 3 * np.sin(INC) ** 2 * np.sin(u) ** 2)


def a_cl(t, wx, first_principles):
    s2 = (J[2] - J[0]) / J[1]
    s3 = (J[0] - J[1]) / J[2]
    w = -wx if first_principles else wx
    b = bx(t)
    return np.array(
        [
            [0, -w, -1, 0],
            [w, 0, 0, -1],
            [b * K1 / J[1], 0, -b * K2 / J[1], s2 * wx],
            [0, b * K1 / J[2], s3 * wx, -b * K2 / J[2]],
        ]
    )


def max_re_exponent(wx, fp):
    sol = solve_ivp(
        lambda t, y: (a_cl(t, wx, fp) @ y.reshape(4, 4)).ravel(),
        (0.0, T),
        np.eye(4).ravel(),
        method="DOP853",
        rtol=1e-12,
        atol=1e-40,
        first_step=0.5,
    )
    mono = sol.y[:, -1].reshape(4, 4)
    mu = np.linalg.eigvals(mono)
    return float(np.log(np.abs(mu)).max() / T)


def main():
    u = np.linspace(0, 2 * np.pi, 20000, endpoint=False)
    b = bx(u / (2 * np.pi) * T)
    rows = []
    for wd in WX_DEG:
        wx = np.radians(wd)
        rows.append(
            {
                "wx_deg_s": wd,
                "as_printed": max_re_exponent(wx, False),
                "first_principles": max_re_exponent(wx, True),
            }
        )
        print(rows[-1])
    out = {
        "generator": "tests/validation/generate_floquet.py",
        "scipy": scipy.__version__,
        "numpy": np.__version__,
        "orbit_radius_m": A,
        "period_s": T,
        "b_min_T": float(b.min()),
        "b_max_T": float(b.max()),
        "b_mean_T": float(b.mean()),
        "max_real_exponent_per_s": rows,
    }
    path = pathlib.Path(__file__).with_name("floquet_reference.json")
    path.write_text(json.dumps(out, indent=1) + "\n")
    print("wrote", path)


if __name__ == "__main__":
    main()
