"""Every shipped scenario validates and runs (short horizons), writing its files."""

import json
import math
from pathlib import Path

import pytest
from conftest import ROOT, run_cli
from deorbit.scenario import load_scenario, read_toml

# Analysis inputs (`deorbit link`, `deorbit power`) are not simulation scenarios:
# tests/integration/test_d3_analysis_cli.py and tests/unit/test_power.py run those.
ANALYSIS_KINDS = {"link", "power"}
ALL = sorted(
    p
    for p in (ROOT / "scenarios").rglob("*.toml")
    if "montecarlo" not in p.name and read_toml(p).get("kind") not in ANALYSIS_KINDS
    and "base" not in read_toml(p)  # a campaign file (scenarios/d3/faults.toml): its test runs it
)
SIM_KINDS = ("orbit", "p1", "p2", "d3_faults", "d3_attitude", "mission", "lifetime", "compliance")


def _toml_value(v) -> str:
    if isinstance(v, bool):
        return str(v).lower()
    if isinstance(v, float) and math.isinf(v):
        return "inf" if v > 0 else "-inf"
    if isinstance(v, (int, float)):
        return repr(v)
    if isinstance(v, str):
        return json.dumps(v)
    return "[" + ", ".join(_toml_value(x) for x in v) + "]"


def _toml(data: dict) -> str:
    """A scenario dict (top-level keys and one level of tables) as TOML."""
    lines = [f"{k} = {_toml_value(v)}" for k, v in data.items() if not isinstance(v, dict)]
    for name, table in data.items():
        if isinstance(table, dict):
            lines += [f"[{name}]", *(f"{k} = {_toml_value(v)}" for k, v in table.items())]
    return "\n".join(lines) + "\n"


@pytest.mark.parametrize("path", ALL, ids=lambda p: str(p.relative_to(ROOT)))
def test_scenario_validates(path: Path):
    scn = load_scenario(path)
    assert scn.kind in SIM_KINDS


@pytest.mark.parametrize("path", ALL, ids=lambda p: str(p.relative_to(ROOT)))
def test_scenario_runs_short(path: Path, tmp_path: Path):
    out = tmp_path / "out"
    data = read_toml(path)
    if data.get("kind") == "p2":  # no duration: it runs to re-entry, so a copy starts low (hours of lifetime)
        data["orbit"].update(altitude_km=200.0, epoch_offset_days=0.0)
        data["orbit"].pop("lifetime_days", None)
        data.setdefault("guidance", {}).update(min_lifetime_days=0.05, step_hours=1.0)
        data.setdefault("refresh", {}).update(min_lifetime_days=0.05)
        copy = tmp_path / path.name
        copy.write_text(_toml(data))
        p = run_cli("run", str(copy), "-o", str(out), "--quiet")
    else:
        p = run_cli("run", str(path), "-o", str(out), "--duration-days", "0.05", "--quiet")
    assert p.returncode == 0, p.stderr
    summary = json.loads((out / "summary.json").read_text())
    assert summary["kind"] in SIM_KINDS
    files = {f.name for f in out.iterdir()}
    assert any(f.endswith(".parquet") for f in files)
    assert any(f.endswith(".png") for f in files)
    assert not any(f.endswith(".tmp") for f in files)
