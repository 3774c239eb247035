"""`deorbit propagate` and `deorbit env` happy paths, and the Python API."""

import csv
import json
import math

import deorbit
import numpy as np
from conftest import run_cli

R_E_KM = 6378.137


def test_propagate_csv_and_json(tmp_path):
    out = tmp_path / "traj.csv"
    p = run_cli(
        "propagate",
        "--epoch",
        "2018-01-01T00:00:00Z",
        "--elements",
        str(R_E_KM + 400),
        "0",
        "51.6",
        "0",
        "0",
        "0",
        "--duration-days",
        "0.2",
        "--gravity",
        "j2",
        "--atmosphere",
        "nrlmsise00",
        "--f107",
        "150",
        "--f107a",
        "150",
        "--ap",
        "4",
        "--cd",
        "2.2",
        "--area-m2",
        "0.05",
        "--mass-kg",
        "2.6",
        "--step-s",
        "300",
        "--out",
        str(out),
        "--json",
    )
    assert p.returncode == 0, p.stderr
    d = json.loads(p.stdout)
    assert d["reentry_time_s"] is None
    assert math.isclose(d["final_t_s"], 0.2 * 86400)
    with out.open() as f:
        rows = list(csv.reader(f))
    assert rows[0] == ["t_s", "x_m", "y_m", "z_m", "vx_m_s", "vy_m_s", "vz_m_s", "altitude_km"]
    data = np.array(rows[1:], dtype=float)
    # every 300 s from 0, plus the final state at 17280 s (off the grid)
    assert data.shape[0] == int(0.2 * 86400 / 300) + 2
    assert data[-1, 0] == 0.2 * 86400
    assert np.all(np.diff(data[:, 0]) > 0)
    assert np.all((data[:, 7] > 380) & (data[:, 7] < 430))


def test_propagate_reentry_time_reported():
    p = run_cli(
        "propagate",
        "--epoch",
        "2018-01-01T00:00:00Z",
        "--elements",
        str(R_E_KM + 160),
        "0",
        "51.6",
        "0",
        "0",
        "0",
        "--duration-days",
        "5",
        "--atmosphere",
        "us76",
        "--cd",
        "2.2",
        "--area-m2",
        "0.3",
        "--mass-kg",
        "2.6",
        "--stop-altitude-km",
        "120",
        "--json",
    )
    assert p.returncode == 0, p.stderr
    d = json.loads(p.stdout)
    assert d["reentry_time_s"] is not None and 0 < d["reentry_time_s"] < 5 * 86400
    assert abs(d["final_altitude_km"] - 120.0) < 1e-3


def test_python_api_state_input_and_energy_drop():
    r, v = deorbit._native.elements_to_state((R_E_KM + 300) * 1e3, 0.001, math.radians(51.6), 0.0, 0.0, 0.0)
    res = deorbit.propagate(
        "2018-01-01T00:00:00Z",
        r,
        v,
        86400.0,
        atmosphere="nrlmsise00",
        f107=150,
        f107a=150,
        ap=4,
        area_m2=0.05,
        mass_kg=2.6,
    )
    w = res["drag_work_J_kg"]
    assert w[0] == 0.0 and w[-1] < 0 and np.all(np.diff(w) <= 0)


def test_env_density_matches_table_value():
    p = run_cli("env", "density", "--model", "us76", "--alt-km", "500", "--json")
    assert p.returncode == 0, p.stderr
    rho = json.loads(p.stdout)["density_kg_m3"]
    assert abs(rho / 5.215e-13 - 1) < 1e-3
