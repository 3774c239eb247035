"""`deorbit lifetime` and `deorbit hindcast` end to end on a short cut of a real history (issue 20, item 6):
the summary's keys, the files and plots, the runs through the campaign engine, and bad input."""

from __future__ import annotations

import json

import pytest
from conftest import ROOT, run_cli
from deorbit.lifetime.job import SUMMARY_KEYS
from deorbit.lifetime.tle import utc

PQ = ROOT / "data" / "tle" / "delfi-pq_51074.tle"


@pytest.fixture(scope="module")
def last_days(tmp_path_factory):
    """The last 30 sets (60 lines, repeats included) of the Delfi-PQ history: 2023-12-30 to 2024-01-06."""
    p = tmp_path_factory.mktemp("tle") / "pq_last.tle"
    p.write_text("\n".join(PQ.read_text().splitlines()[-60:]) + "\n")
    return p


def test_lifetime_end_to_end(last_days, tmp_path):
    out = tmp_path / "out"
    p = run_cli(
        "lifetime",
        "--tle",
        str(last_days),
        "--at",
        "2024-01-05T12:00:00Z",
        "--runs",
        "4",
        "--workers",
        "1",
        "--seed",
        "7",
        "-o",
        str(out),
        "--json",
        "--quiet",
    )
    assert p.returncode == 0, p.stderr
    s = json.loads(p.stdout)
    assert set(SUMMARY_KEYS) <= set(s)
    on_disk = json.loads((out / "summary.json").read_text())
    assert set(SUMMARY_KEYS) <= set(on_disk)
    assert s["at_utc"] == "2024-01-05T12:00:00.000Z" and s["runs"] == 4 and s["runs_ok"] == 4
    assert utc(s["at_utc"]) < utc(s["reentry_utc_p05"]) <= utc(s["reentry_utc"]) <= utc(s["reentry_utc_p95"])
    assert s["lifetime_days_p05"] <= s["lifetime_days"] <= s["lifetime_days_p95"] < 5.0
    assert s["fit_method"] == "decay fit" and s["fit_sets_used"] >= 3
    # auto predicted this last day and a half with the numerical propagator, so it was fitted with it too
    assert s["method"] == "numerical" and s["fit_propagator"] == "numerical"
    assert 0 < s["ballistic_coefficient_sigma_m2_kg"] < s["ballistic_coefficient_m2_kg"]
    for name in ("decay.png", "space_weather.png", "reentry_histogram.png", "fit_residuals.png"):
        assert (out / name).stat().st_size > 10_000
    assert (out / "runs" / "manifest.json").exists()
    assert {"fit.parquet", "decay.parquet"} <= {f.name for f in out.iterdir()}
    # the exchange files of issue 21 come with every prediction, as with `deorbit compliance`
    assert {"reentry.rdm", "trajectory.oem", "prediction.czml"} <= set(on_disk["files"])
    assert "footprint.png" in on_disk["plots"] and (out / "footprint.png").stat().st_size > 10_000
    rdm = (out / "reentry.rdm").read_text()
    assert "NOMINAL_REENTRY_EPOCH" in rdm and s["reentry_utc"].rstrip("Z") in rdm
    assert s["international_designator"] == "2022-002CU"  # from the TLE's 22002CU
    assert "INTERNATIONAL_DESIGNATOR = 2022-002CU" in " ".join(rdm.split())
    # the runs are a campaign like any other: a lost chunk is run again, identically, by `campaign resume`
    from deorbit.campaign import load_results

    before = [r["lifetime_days"] for r in load_results(out / "runs").to_pylist()]
    min((out / "runs" / "runs").glob("chunk-*.parquet")).unlink()
    p = run_cli("campaign", "resume", str(out / "runs"), "--serial", "--quiet")
    assert p.returncode == 0, p.stderr
    assert json.loads(p.stdout)["ran"] >= 1
    assert [r["lifetime_days"] for r in load_results(out / "runs").to_pylist()] == before


def test_elements_input_and_the_horizon(tmp_path):
    p = run_cli(
        "lifetime",
        "--epoch",
        "2023-06-01T00:00:00Z",
        "--elements",
        "6778",
        "0.001",
        "97",
        "0",
        "0",
        "0",
        "--mass-kg",
        "1",
        "--area-m2",
        "0.01",
        "--cd",
        "2.2",
        "--runs",
        "1",
        "--space-weather",
        "constant",
        "--f107",
        "150",
        "--f107a",
        "150",
        "--ap",
        "15",
        "--max-years",
        "0.01",
        "-o",
        str(tmp_path / "out"),
        "--json",
        "--quiet",
    )
    assert p.returncode == 0, p.stderr
    s = json.loads(p.stdout)
    assert set(SUMMARY_KEYS) <= set(s)
    assert s["reentered"] is False and s["lifetime_days"] is None and s["reentry_utc"] is None
    assert "beyond 0.01 years" in s["lifetime"]
    assert s["ballistic_coefficient_m2_kg"] == pytest.approx(0.022)
    assert s["fit_method"] == "given" and s["fit_propagator"] is None
    # nothing was fitted: no residual figure (rather than an empty one)
    assert "decay.png" in s["plots"] and "fit_residuals.png" not in s["plots"]
    assert not (tmp_path / "out" / "fit_residuals.png").exists()


@pytest.mark.parametrize(
    ("args", "words"),
    [
        (["--tle", "{bad}"], "bad.tle: line 2: checksum error"),
        (
            [
                "--tle",
                "{tle}",
                "--epoch",
                "2024-01-01T00:00:00Z",
                "--elements",
                "7000",
                "0",
                "0",
                "0",
                "0",
                "0",
            ],
            "give --tle, or --epoch with --elements, not both",
        ),
        (["--tle", "{tle}", "--mass-kg", "1"], "--area-m2"),
        (
            ["--tle", "{tle}", "--at", "2020-01-01T00:00:00Z"],
            "no element set at or before 2020-01-01T00:00:00.000Z",
        ),
        (["--tle", "{tle}", "--space-weather", "sunny"], "--space-weather"),
        (["--tle", "{tle}", "--at", "yesterday"], "--at must be an ISO 8601 UTC time"),
        ([], "give --tle FILE, or --epoch UTC with --elements"),
    ],
    ids=["checksum", "both-inputs", "partial-body", "no-set-before", "bad-mode", "bad-at", "no-input"],
)
def test_bad_input_exits_2_with_one_message(last_days, tmp_path, args, words):
    bad = tmp_path / "bad.tle"
    lines = last_days.read_text().splitlines()[:2]
    bad.write_text(lines[0] + "\n" + lines[1][:-1] + str((int(lines[1][-1]) + 1) % 10) + "\n")
    argv = [a.format(bad=bad, tle=last_days) for a in args]
    p = run_cli("lifetime", *argv, "--runs", "1", "--quiet", "-o", str(tmp_path / "never"))
    assert p.returncode == 2, p.stderr
    assert words in p.stderr
    assert len(p.stderr.strip().splitlines()) == 1
    assert not (tmp_path / "never").exists()


def test_hindcast_short_case(last_days, tmp_path):
    out = tmp_path / "hc"
    p = run_cli(
        "hindcast",
        "--tle",
        str(last_days),
        "--reentry-utc",
        "2024-01-06T14:46:00Z",
        "--horizons-days",
        "1.5,30",
        "--runs",
        "3",
        "--workers",
        "1",
        "--space-weather",
        "observed",
        "-o",
        str(out),
        "--json",
        "--quiet",
    )
    assert p.returncode == 0, p.stderr
    res = json.loads(p.stdout)
    rows = {r["horizon_days"]: r for r in res["rows"]}
    assert rows[30.0]["status"].startswith("no element set at or before the cut")
    ok = rows[1.5]
    assert ok["status"] == "ok" and ok["at_utc"] == "2024-01-05T02:46:00.000Z"
    assert ok["error_days"] == pytest.approx(ok["predicted_lifetime_days"] - 1.5)
    assert ok["error_pct"] == pytest.approx(100 * ok["error_days"] / 1.5)
    assert ok["window_holds_truth"] == (ok["p05_days"] <= 1.5 <= ok["p95_days"])
    assert res["stats"]["predictions"] == 1
    assert (out / "hindcast.csv").exists() and (out / "hindcast.json").exists()
