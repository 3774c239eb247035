"""`deorbit link`, `deorbit thermal` and `deorbit score` end to end (a few seconds in all)."""

from __future__ import annotations

import json
import math

import pytest
from conftest import ROOT, run_cli

LINK = str(ROOT / "scenarios" / "d3" / "link.toml")


def _json(*args: str) -> dict:
    p = run_cli(*args, "--json")
    assert p.returncode == 0, p.stderr
    return json.loads(p.stdout)


def test_link_budget_and_passes():
    one = _json("link", LINK)
    for key in ("snr_dB", "ber", "slant_range_km", "path_loss_dB", "eb_n0_dB", "passes", "n_passes"):
        assert key in one
    assert one["slant_range_km"] == pytest.approx(2329.0, abs=1.0)  # 600 km at 5 deg
    assert one["n_passes"] == len(one["passes"]) > 0
    two = _json("link", LINK, "--rf-power-W", "2", "--no-passes")
    assert "passes" not in two
    assert two["snr_dB"] - one["snr_dB"] == pytest.approx(10 * math.log10(2), abs=1e-9)
    assert two["ber"] < one["ber"]
    text = run_cli("link", LINK, "--no-passes")
    assert text.returncode == 0 and "SNR" in text.stdout and "BER" in text.stdout


@pytest.mark.parametrize(
    ("args", "field"),
    [
        (("--rf-power-W", "-1"), "--rf-power-W"),
        (("--elevation-mask-deg", "95"), "--elevation-mask-deg"),
        (("--elevation-deg", "-5"), "--elevation-deg"),
    ],
)
def test_link_bad_options_exit_2_with_one_line(args, field):
    p = run_cli("link", LINK, *args)
    assert p.returncode == 2
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and field in lines[0] and "must be" in lines[0]
    assert p.stdout == ""


def test_link_bad_file_exits_2(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text('kind = "link"\n[noise]\nreceiver_noise_figure_dB = 2.0\nsky_K = 10.0\n')
    p = run_cli("link", str(bad))
    assert p.returncode == 2
    assert len(p.stderr.strip().splitlines()) == 1 and "noise.sky_K: unknown field" in p.stderr
    bad.write_text("[losses]\npolarisation_dB = -3.0\n")
    p = run_cli("link", str(bad))
    assert p.returncode == 2 and "losses.polarisation_dB: must be >= 0" in p.stderr


def test_thermal_table():
    out = _json("thermal", "--altitude-km", "600")
    assert out["altitude_km"] == 600.0 and len(out["rows"]) == 3
    for row in out["rows"]:
        assert row["hot_C"] > row["cold_C"] > row["cold_edge_on_C"]
    p = run_cli("thermal", "--albedo", "1.5")
    assert p.returncode == 2 and "--albedo" in p.stderr and len(p.stderr.strip().splitlines()) == 1


def test_score_of_result_directories(tmp_path):
    run, att = tmp_path / "run", tmp_path / "att"
    run.mkdir()
    att.mkdir()
    summary = {
        "kind": "p2",
        "deorbited": True,
        "max_position_error_km": 4.0,
        "tracking_error_km_at_120km": 0.2,
        "tracking_error_km_at_90km": 9.0,
        "miss_target_km_at_90km": 15.0,
        "cb_max_m2_kg": 0.215,
    }
    (run / "summary.json").write_text(json.dumps(summary))
    p2_only = _json("score", str(run))
    assert p2_only["total_pct"] == 55.0
    (att / "d3_results.json").write_text(
        json.dumps({"cb_max_achieved_m2_kg": 0.214, "detumbled": True, "velocity_alignment_error_deg": 7.0,
                    "nadir_error_deg": 10.0, "tracking_lost_altitude_km": 110.0})
    )  # fmt: skip
    both = _json("score", str(run), str(att))
    assert both["total_pct"] == 95.0
    assert [o["score_pct"] for o in both["objectives"]] == [30.0, 20.0, 20.0, 25.0]
    printed = _json("score", str(run), str(att), "--rpm-as-printed")
    assert printed["total_pct"] == 93.0
    text = run_cli("score", str(run), str(att))
    assert text.returncode == 0 and text.stdout.strip().endswith("total: 95 %")
    p = run_cli("score", str(tmp_path / "nothing"))
    assert p.returncode == 2 and "RESULTS_DIR" in p.stderr
