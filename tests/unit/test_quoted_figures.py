"""The figures README, VALIDATION, mission.md and BENCHMARKS quote from the cheap shipped runs are those
`scripts/quoted_figures.py` stored (docs/validation/quoted_figures.json), rendered from the stored runs' own
summaries; and the cheapest part of those runs (the P2 guidance of the targeting scenario, a few seconds)
re-run now gives the stored values, so the store is of this code."""

from __future__ import annotations

import importlib.util
import json

import pytest
from conftest import ROOT, run_cli

SPEC = importlib.util.spec_from_file_location("quoted_figures", ROOT / "scripts/quoted_figures.py")
qf = importlib.util.module_from_spec(SPEC)
SPEC.loader.exec_module(qf)
STORE = json.loads(qf.STORE.read_text(encoding="utf-8"))


def test_every_run_is_stored_with_its_commit_and_date():
    assert set(STORE["runs"]) == set(qf.RUNS)
    for name, run in STORE["runs"].items():
        assert run["command"].startswith("deorbit ") and run["commit"] and run["date"], name


def test_the_stored_quotes_are_the_templates_filled_from_the_stored_summaries():
    expected = [
        {"doc": doc, "run": run, "text": qf.render(run, template, STORE["runs"][run]["summary"])}
        for doc, run, template in qf.QUOTES
    ]
    assert STORE["quotes"] == expected


def test_the_docs_quote_the_stored_figures():
    assert qf.missing_quotes(STORE) == []


def test_the_stored_targeting_guidance_is_what_the_code_computes_now(tmp_path):
    out = tmp_path / "g"
    p = run_cli("guidance", "scenarios/p2/targeting.toml", "-o", str(out), "--no-plots", "--quiet")
    assert p.returncode == 0, p.stderr
    now = json.loads((out / "summary.json").read_text())
    stored = STORE["runs"]["p2_targeting"]["summary"]
    for key in (
        "guidance_propagations",
        "start_altitude_km",
        "guidance_reentry_lat_deg",
        "guidance_reentry_lon_deg",
    ):
        assert now[key] == pytest.approx(stored[key], rel=1e-9, abs=1e-9), key
    assert now["guidance_error_km"] == pytest.approx(stored["guidance_error_km"], abs=1e-6)
