"""`deorbit link -o DIR` and `deorbit thermal -o DIR`: the summary and the figure (the link margin over the
day's passes, the boom temperatures), the figure's numbers those of the budget and the table."""

from __future__ import annotations

import json

import numpy as np
import pytest
from conftest import SCENARIOS
from deorbit.analysis import link, link_plots, thermal
from deorbit.cli import main

LINK = str(SCENARIOS / "d3/link.toml")


def _png(path) -> bool:
    return path.is_file() and path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and path.stat().st_size > 5000


def test_link_writes_its_summary_and_the_margin_over_the_passes(tmp_path, capsys):
    out = tmp_path / "link"
    assert main(["link", LINK, "-o", str(out), "--json"]) == 0
    printed = json.loads(capsys.readouterr().out)
    summary = json.loads((out / "summary.json").read_text())
    assert summary["kind"] == "link" and summary["margin_dB"] == pytest.approx(printed["margin_dB"])
    assert _png(out / link_plots.LINK_FIGURE)
    assert main(["link", LINK, "-o", str(out), "--no-passes"]) == 0  # replaces the result as a whole
    assert sorted(p.name for p in out.iterdir()) == ["summary.json"]


def test_the_margin_over_a_pass_is_the_budget_at_each_range():
    scn = link.load_link(LINK)
    at_point = link.slant_range_km(scn.geometry.altitude_km, scn.geometry.elevation_deg)
    m = link_plots.margin_dB(scn, np.array([at_point, at_point / 2.0]))
    assert m[0] == pytest.approx(link.budget(scn)["margin_dB"], abs=1e-9)
    assert m[1] - m[0] == pytest.approx(20.0 * np.log10(2.0), abs=1e-9)  # half the range: +6.02 dB
    series = link_plots.pass_series(scn)
    assert len(series["passes"]) == link.run_link(scn)["n_passes"] > 0


def test_thermal_writes_its_table_and_the_boom_temperatures(tmp_path, capsys):
    out = tmp_path / "thermal"
    assert main(["thermal", "-o", str(out), "--altitude-km", "500"]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["kind"] == "thermal" and summary["altitude_km"] == 500.0
    assert summary["rows"] == thermal.thermal_table(500.0)["rows"]
    assert _png(out / "boom_temperatures.png")
    (tmp_path / "file").write_text("x")
    assert main(["thermal", "-o", str(tmp_path / "file")]) == 2  # checked before computing
