"""Reference solution of the Van der Pol oscillator for the integrator validation tests.

Oracle: scipy.integrate.solve_ivp, method DOP853 (Hairer's coefficients, scipy's own controller),
rtol = atol = 1e-13, sampled with t_eval. Writes integrate_vanderpol.json next to this script.
Run: python tests/validation/generate_integrate.py
"""

import json
from pathlib import Path

import numpy as np
import scipy
from scipy.integrate import solve_ivp

MU = 5.0
Y0 = [2.0, 0.0]
T_END = 20.0


def van_der_pol(_t, y):
    return [y[1], MU * (1.0 - y[0] ** 2) * y[1] - y[0]]


def main():
    t_eval = np.linspace(0.0, T_END, 81)
    sol = solve_ivp(van_der_pol, (0.0, T_END), Y0, method="DOP853", rtol=1e-13, atol=1e-13, t_eval=t_eval)
    assert sol.success
    # Estimate of the reference's own error: the same run at 100x looser tolerance.
    loose = solve_ivp(van_der_pol, (0.0, T_END), Y0, method="DOP853", rtol=1e-11, atol=1e-11, t_eval=t_eval)
    out = {
        "problem": "van der Pol: x'' - mu (1 - x^2) x' + x = 0, y = (x, x')",
        "mu": MU,
        "y0": Y0,
        "oracle": f"scipy {scipy.__version__} solve_ivp DOP853 rtol=atol=1e-13",
        "max_abs_diff_vs_rtol_1e-11": float(np.abs(sol.y - loose.y).max()),
        "t": sol.t.tolist(),
        "y": sol.y.T.tolist(),
    }
    path = Path(__file__).with_name("integrate_vanderpol.json")
    path.write_text(json.dumps(out, indent=1) + "\n")
    print(
        f"wrote {path}: {len(sol.t)} samples, nfev {sol.nfev}, "
        f"self-consistency {out['max_abs_diff_vs_rtol_1e-11']:.2e}"
    )


if __name__ == "__main__":
    main()
