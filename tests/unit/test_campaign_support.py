"""Shared fixtures of the campaign tests: a P1-like base scenario and campaign files in a temp dir."""

from __future__ import annotations

import os
from pathlib import Path

import deorbit.campaign

TESTS = Path(__file__).resolve().parents[1]

BASE_P1 = """
kind = "{kind}"

[spacecraft]
mass_kg = 3.5
inertia_kg_m2 = {{ xx = 0.01, yy = 0.0506, zz = 0.0506, xy = 0, xz = 0, yz = 0 }}

[orbit]
altitude_km = 900
eccentricity = 1e-3
inclination_deg = 65
raan_deg = 45
argp_deg = 90
mean_anomaly_deg = 45

[attitude]
quaternion = [0, 0, 0, 1]
rate_rad_s = [0, 0, 0]
"""

DISPERSIONS = """
[[dispersion]]
path = "spacecraft.mass_kg"
distribution = "uniform"
low = -0.1
high = 0.1
apply = "multiplicative"

[[dispersion]]
path = "orbit.altitude_km"
distribution = "truncated_normal"
mean = 0.0
std = 0.05
low = -0.1
high = 0.1
scale = 100.0
apply = "additive"

[[dispersion]]
path = "orbit.inclination_deg"
distribution = "choice"
values = [60.0, 65.0, 70.0]
weights = [1, 2, 1]
apply = "replace"

[[dispersion]]
path = "attitude.quaternion"
distribution = "random_quaternion"

[[dispersion]]
path = "attitude.rate_rad_s"
distribution = "normal"
mean = 0.0
std = 0.01
per_axis = true
apply = "replace"
"""


def write_campaign(
    folder: Path,
    dispersions: str = DISPERSIONS,
    runs: int = 24,
    seed: int = 7,
    kind: str = "test_dummy",
    dummy: str = "",
    extra: str = "",
) -> Path:
    """Write ``base.toml`` and ``campaign.toml`` into ``folder``; return the campaign path."""
    folder.mkdir(parents=True, exist_ok=True)
    base = BASE_P1.format(kind=kind) + (f"\n[dummy]\n{dummy}\n" if dummy else "")
    (folder / "base.toml").write_text(base, encoding="utf-8")
    path = folder / "campaign.toml"
    path.write_text(
        f'base = "base.toml"\nruns = {runs}\nseed = {seed}\n{extra}\n{dispersions}', encoding="utf-8"
    )
    return path


def python_path_env() -> dict[str, str]:
    """The environment for a child Python that must import this deorbit package."""
    root = str(Path(deorbit.campaign.__file__).resolve().parents[2])
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(
        [root] + [p for p in env.get("PYTHONPATH", "").split(os.pathsep) if p]
    )
    return env


def rows_without_timing(table) -> list[dict]:
    rows = table.to_pylist()
    for row in rows:
        row.pop("wall_time_s")
    return rows
