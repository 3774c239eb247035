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
    assert set(STORE["runs"]) == set(qf.ALL_RUNS)
    for name, run in STORE["runs"].items():
        assert run["command"] and run["commit"] and run["date"], name
        if name in qf.RUNS:
            assert run["command"].startswith("deorbit "), name
        if name in qf.FILES:
            assert run["file"] == qf.FILES[name][0] and (ROOT / run["file"]).is_file(), name


def test_the_stored_quotes_are_the_templates_filled_from_the_stored_summaries():
    expected = [
        {"doc": doc, "run": run, "text": qf.render(run, template, qf.summary_of(STORE, run))}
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


def test_the_stored_stability_altitudes_and_lifetimes_are_what_the_code_computes_now():
    from deorbit.analysis.d3_stability import stability_table

    assert stability_table() == STORE["runs"]["d3_stability"]["summary"]["rows"]
    now = qf.r26_lifetimes()
    for key, stored in STORE["runs"]["r26_lifetime"]["summary"].items():
        assert now[key] == pytest.approx(stored, rel=1e-12), key


def test_one_engine_of_the_stored_p1_table_is_what_the_code_computes_now():
    """µPPT, physical thrust, 20 days (a few seconds): the engine table's file is of this code."""
    spec = importlib.util.spec_from_file_location("p1_engine_table", ROOT / "scripts/p1_engine_table.py")
    table = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(table)
    now = table.engine_record("uppt", "physical")
    stored = qf.summary_of(STORE, "p1_engines")["uppt/physical"]
    for key in ("perigee_drop_km", "a_drop_km", "e_final", "thruster_duty_fraction", "propellant_used_kg"):
        assert now[key] == pytest.approx(stored[key], rel=1e-6), key
