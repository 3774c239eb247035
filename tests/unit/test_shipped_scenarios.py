"""Every shipped scenario validates and runs (short horizons), writing its files."""

import json
from pathlib import Path

import pytest
from conftest import ROOT, run_cli
from deorbit.scenario import load_scenario

ALL = sorted(p for p in (ROOT / "scenarios").rglob("*.toml") if "montecarlo" not in p.name)


@pytest.mark.parametrize("path", ALL, ids=lambda p: str(p.relative_to(ROOT)))
def test_scenario_validates(path: Path):
    scn = load_scenario(path)
    assert scn.kind in ("orbit", "p1")


@pytest.mark.parametrize("path", ALL, ids=lambda p: str(p.relative_to(ROOT)))
def test_scenario_runs_short(path: Path, tmp_path: Path):
    out = tmp_path / "out"
    p = run_cli("run", str(path), "-o", str(out), "--duration-days", "0.05", "--quiet")
    assert p.returncode == 0, p.stderr
    summary = json.loads((out / "summary.json").read_text())
    assert summary["kind"] in ("orbit", "p1")
    files = {f.name for f in out.iterdir()}
    assert any(f.endswith(".parquet") for f in files)
    assert any(f.endswith(".png") for f in files)
    assert not any(f.endswith(".tmp") for f in files)
