"""A P1 run that deorbits ends at its stop-altitude crossing: the last row of the series is the spacecraft
at the crossing time (the loop's end is the crossing inside the last step, its state interpolated there),
not the end of the step with the crossing's time."""

from __future__ import annotations

import json

import pyarrow.parquet as pq
import pytest
from conftest import ROOT, run_cli

STOP_KM = 100.0
DAY_S = 86400.0


def test_the_last_row_is_the_spacecraft_at_the_crossing(tmp_path):
    out = tmp_path / "p1"
    p = run_cli(
        "run", str(ROOT / "scenarios/p1/electrospray_ideal.toml"), "-o", str(out), "--no-plots", "--quiet"
    )
    assert p.returncode == 0, p.stderr
    summary = json.loads((out / "summary.json").read_text())
    assert summary["deorbited"]
    rows = pq.read_table(out / "timeseries.parquet").to_pydict()
    t, alt = rows["t_s"], rows["altitude_km"]
    assert t[-1] == pytest.approx(summary["deorbit_time_days"] * DAY_S, abs=1e-6)
    assert t[-2] < t[-1]
    assert alt[-2] > STOP_KM and alt[-1] == pytest.approx(STOP_KM, abs=0.01)  # ≈ 1 m off: linear in the step
    assert summary["final_perigee_altitude_km"] == pytest.approx(rows["perigee_altitude_km"][-1], abs=1e-6)
