"""`deorbit report`: one self-contained HTML page, checked in a real headless Chromium (console, requests,
images, text), and its content for a run, a rule table and a campaign directory."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from browser_support import find_chromium, visit
from conftest import ROOT, run_cli
from deorbit.report import build_report, display_number, headline_rows

CHROMIUM = find_chromium()
needs_chromium = pytest.mark.skipif(
    CHROMIUM is None, reason="no chromium on PATH (.ci/run installs Debian's chromium; apt-get install chromium)"
)
LOCAL_SCHEMES = ("file:", "data:", "about:")


@pytest.fixture(scope="module")
def orbit_dir(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("orbit") / "out"
    rc = run_cli("run", str(ROOT / "scenarios/orbit/leo_400km_14d.toml"), "-o", str(out), "--duration-days", "1")
    assert rc.returncode == 0, rc.stderr
    return out


def _summary_numbers(summary: dict) -> list[str]:
    """Every number of the summary (nested sections too) as the page shows it."""
    shown = []
    for value in summary.values():
        values = value.values() if isinstance(value, dict) else [value]
        for v in values:
            if isinstance(v, int | float) and not isinstance(v, bool):
                shown.append(display_number(v))
    return shown


@needs_chromium
def test_report_of_a_run_renders_offline_in_chromium_with_the_summary_numbers(orbit_dir, tmp_path):
    page = tmp_path / "r.html"
    rc = run_cli("report", str(orbit_dir), "-o", str(page), "--scenario", str(ROOT / "scenarios/orbit/leo_400km_14d.toml"))
    assert rc.returncode == 0, rc.stderr
    seen = visit(page, CHROMIUM)
    assert seen.console == [] and seen.exceptions == []
    assert [e for e in seen.log_entries if e.get("level") in ("error", "warning")] == []
    assert all(url.startswith(LOCAL_SCHEMES) for url in seen.requests), seen.requests
    pngs = sorted(p.name for p in orbit_dir.glob("*.png"))
    assert len(pngs) >= 2 and seen.n_images == len(pngs) and seen.images_ok
    summary = json.loads((orbit_dir / "summary.json").read_text())
    numbers = _summary_numbers(summary)
    assert len(numbers) > 8
    for text in numbers:
        assert text in seen.text, text
    assert f"{summary['final_altitude_km']:.3f}" in seen.text  # an independent spelling of one figure
    assert "[propagation]" in seen.text or "[spacecraft]" in seen.text  # the scenario shown
    from deorbit import __version__

    assert f"deorbit {__version__}" in seen.text


@needs_chromium
def test_the_browser_check_sees_console_errors_and_external_requests(tmp_path):
    """The harness itself: a page that logs an error, throws and asks a (local, refused) host for an image
    is caught on each count."""
    bad = tmp_path / "bad.html"
    bad.write_text(
        '<!DOCTYPE html><html><body><p>x</p><img src="http://127.0.0.1:9/x.png">'
        "<script>console.error('boom'); throw new Error('thrown');</script></body></html>",
        encoding="utf-8",
    )
    seen = visit(bad, CHROMIUM)
    assert seen.console and seen.console[0]["type"] == "error"
    assert seen.exceptions
    assert any(u.startswith("http://127.0.0.1:9/") for u in seen.requests)
    assert not seen.images_ok


def test_rule_table_and_headline_rows(tmp_path):
    summary = {
        "kind": "compliance",
        "name": "sat",
        "lifetime_days": 1234.5678,
        "models": {"atmosphere": "nrlmsise00"},
        "windows": [1, 2, 3],
        "series": list(range(100)),
        "rules": [
            {"name": "FCC 47 CFR 25.283(e)", "limit_years": 5.0, "probability": 0.91,
             "required_probability": 0.5, "compliant": True, "margin_days": 12.25},
            {"name": "ESA ESSB-ST-U-007", "limit_years": 5.0, "probability": 0.4,
             "required_probability": 0.9, "compliant": False, "margin_days": -3.5},
        ],
    }
    (tmp_path / "summary.json").write_text(json.dumps(summary))
    text, _ = build_report(tmp_path)
    rows = dict(headline_rows(summary))
    assert rows["lifetime_days"] == "1234.57" and rows["models.atmosphere"] == "nrlmsise00"
    assert rows["windows"] == "1, 2, 3" and rows["series"] == "(100 values)" and "rules" not in rows
    assert text.count("NOT COMPLIANT") == 1 and text.count(">COMPLIANT<") == 1
    assert "ESA ESSB-ST-U-007" in text and "-3.5" in text and "0.91" in text
    assert "http://" not in text.replace("http-equiv", "") and "<script" not in text
    assert "This directory holds no plot." in text


def test_report_of_a_campaign_directory_shows_its_summary_and_texts(tmp_path):
    from deorbit.campaign import run_campaign, summarize
    from test_campaign_kinds import _orbit_campaign

    run_campaign(_orbit_campaign(tmp_path, runs=2), tmp_path / "c", backend="serial", progress=False)
    text, summary = build_report(tmp_path / "c")
    assert summary == {**summarize(tmp_path / "c"), "kind": summary["kind"]}
    assert "<h3>campaign</h3>" in text and "<h3>base scenario</h3>" in text and "[[dispersion]]" in text
    assert display_number(summary["orbit"]["max_lifetime_days"]) in text
    # a campaign says so in its title; its statistics are tables (a row per metric), not flat rows
    assert summary["kind"] == "campaign (orbit)" and "<h1>campaign (orbit):" in text
    assert "<h2>metrics</h2>" in text and "metrics.lifetime_days.median" not in text
    med = summary["metrics"]["lifetime_days"]["median"]
    row = text[text.index("<th>lifetime_days</th>", text.index("<h2>metrics</h2>")):]
    assert f'<td class="num">{display_number(med)}</td>' in row[: row.index("</tr>")]


def test_report_errors_name_the_argument(tmp_path):
    rc = run_cli("report", str(tmp_path / "none"))
    assert rc.returncode == 2 and "invalid DIR" in rc.stderr and "Traceback" not in rc.stderr
    rc = run_cli("report", str(tmp_path))
    assert rc.returncode == 2 and "no summary.json" in rc.stderr
    (tmp_path / "summary.json").write_text("{not json")
    rc = run_cli("report", str(tmp_path))
    assert rc.returncode == 2 and "not valid JSON" in rc.stderr
    assert not (tmp_path / "report.html").exists()


def test_a_run_keeps_its_scenario_and_the_report_shows_it_without_being_told(orbit_dir):
    """`deorbit run` keeps scenario.toml (the file's text, its path and the overrides), so that the report
    of the directory alone shows the scenario the run came from."""
    kept = (orbit_dir / "scenario.toml").read_text()
    original = (ROOT / "scenarios/orbit/leo_400km_14d.toml").read_text()
    assert kept.endswith(original) and "leo_400km_14d.toml" in kept.splitlines()[0]
    assert "duration_days = 1.0" in kept.splitlines()[1]
    text, _ = build_report(orbit_dir)
    assert "<h3>scenario.toml</h3>" in text and "[spacecraft]" in text and "keeps no scenario file" not in text
