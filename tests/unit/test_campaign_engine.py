"""Running, persisting and resuming campaigns on every backend."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from deorbit.campaign import (
    CampaignError,
    load_results,
    plot_histograms,
    read_manifest,
    resume_campaign,
    run_campaign,
    summarize,
)
from deorbit.campaign.store import chunk_files
from support.dummy_kind import RUNNER as DUMMY_RUNNER
from support.dummy_kind import standing_in_for
from test_campaign_support import TESTS, python_path_env, rows_without_timing, write_campaign

pytestmark = pytest.mark.usefixtures("dummy_kind")

FAIL = 'fail_path = "spacecraft.mass_kg"\nfail_above = 3.75'


@pytest.fixture(scope="module")
def serial_reference(tmp_path_factory, dummy_kind):
    folder = tmp_path_factory.mktemp("reference")
    campaign = write_campaign(folder, runs=24, dummy=FAIL)
    report = run_campaign(campaign, folder / "out", backend="serial", progress=False, chunk_size=5)
    assert report.complete and report.ran == 24
    return campaign, folder / "out"


def test_results_layout_and_failures(serial_reference):
    _, out = serial_reference
    table = load_results(out)
    assert table.num_rows == 24 and table.column("run_index").to_pylist() == list(range(24))
    assert table.column_names[:5] == ["run_index", "seed", "status", "error", "wall_time_s"]
    assert (
        "input.spacecraft.mass_kg" in table.column_names
        and "input.attitude.quaternion[3]" in table.column_names
    )
    rows = table.to_pylist()
    failed = [r for r in rows if r["status"] == "error"]
    assert failed and len(failed) < 24  # some masses exceed 3.75 kg (3.5 kg ± 10 %)
    for row in rows:
        heavy = row["input.spacecraft.mass_kg"] > 3.75
        assert (row["status"] == "error") == heavy
        if heavy:
            assert row["error"].startswith("RuntimeError: spacecraft.mass_kg = ") and row["value_sum"] is None
        else:
            assert row["error"] is None and row["value_sum"] is not None
    assert len(chunk_files(out)) == 5  # 24 runs in chunks of 5
    manifest = read_manifest(out)
    assert manifest["seed"] == 7 and manifest["runs"] == 24 and manifest["kind"] == "test_dummy"
    assert "fail_above = 3.75" in manifest["base_text"] and 'base = "base.toml"' in manifest["campaign_text"]
    assert manifest["backend"] == {"name": "serial"} and manifest["code_version"]
    assert manifest["sessions"][0]["ran"] == 24 and not (out / ".lock").exists()


def test_serial_local_and_dask_give_identical_results(serial_reference, tmp_path):
    campaign, reference = serial_reference
    expected = rows_without_timing(load_results(reference))
    run_campaign(campaign, tmp_path / "local", backend="local", workers=2, progress=False, chunk_size=3)
    assert rows_without_timing(load_results(tmp_path / "local")) == expected

    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(
        n_workers=2, processes=True, host="127.0.0.1", dashboard_address=None, threads_per_worker=1
    ) as cluster:
        run_campaign(
            campaign,
            tmp_path / "dask",
            backend="dask",
            scheduler=cluster.scheduler_address,
            progress=False,
            chunk_size=4,
        )
    assert rows_without_timing(load_results(tmp_path / "dask")) == expected
    assert read_manifest(tmp_path / "dask")["backend"]["scheduler"].startswith("tcp://127.0.0.1")


def test_summary_and_histograms(serial_reference, tmp_path):
    _, out = serial_reference
    summary = summarize(out)
    assert summary["runs"] == 24 and summary["finished"] == 24 and summary["missing"] == 0
    assert summary["ok"] + summary["error"] == 24 and summary["error"] == len(summary["errors"])
    days = summary["metrics"]["deorbit_time_days"]
    values = [r["deorbit_time_days"] for r in load_results(out).to_pylist() if r["status"] == "ok"]
    assert days["count"] == len(values) and days["max"] == max(values) and days["min"] == min(values)
    assert days["min"] <= days["p05"] <= days["median"] <= days["p95"] <= days["max"]
    assert summary["metrics"]["deorbited"]["share_true"] == 1.0
    assert summary["metrics"]["label"]["count"] == summary["ok"]
    assert summary["inputs"]["spacecraft.mass_kg"]["max"] <= 3.75
    assert "p1" not in summary
    json.dumps(summary)
    png = plot_histograms(out, tmp_path / "hist.png")
    assert png.stat().st_size > 5000
    with pytest.raises(CampaignError, match="not numeric metrics"):
        plot_histograms(out, tmp_path / "x.png", metrics=["label"])


def test_p1_summary(tmp_path):
    from deorbit.campaign import register_runner
    from deorbit.campaign.runners import runner_path

    # the fixture carries a [dummy] table the real P1 schema would refuse: the stand-in drops the validator
    with standing_in_for("p1"):
        campaign = write_campaign(tmp_path, runs=30, kind="p1", dummy="deorbit_days = 18.0")
        run_campaign(campaign, tmp_path / "out", backend="serial", progress=False)
        register_runner("p1", DUMMY_RUNNER)  # (same mapping: exercising the public call)
        assert runner_path("p1") == DUMMY_RUNNER
    assert runner_path("p1") == "deorbit.sims.p1.campaign:run"  # restored
    p1 = summarize(tmp_path / "out")["p1"]
    days = [r["deorbit_time_days"] for r in load_results(tmp_path / "out").to_pylist()]
    within = sum(d <= 20.0 for d in days)
    assert p1["deorbited"] == 30 and p1["max_deorbit_time_days"] == max(days)
    assert p1["within_deadline"] == within and p1["share_within_deadline"] == within / 30
    assert p1["all_runs_within_deadline"] == (within == 30)
    assert sum(p1["histogram"]["counts"]) == 30
    assert summarize(tmp_path / "out", deadline_days=100.0)["p1"]["all_runs_within_deadline"] is True


def test_existing_directory_is_refused_and_complete_resume_is_a_no_op(serial_reference, tmp_path):
    campaign, out = serial_reference
    with pytest.raises(CampaignError, match="already holds a campaign"):
        run_campaign(campaign, out, backend="serial", progress=False)
    (tmp_path / "busy").mkdir()
    (tmp_path / "busy" / "x").write_text("x")
    with pytest.raises(CampaignError, match="not an empty directory"):
        run_campaign(campaign, tmp_path / "busy", backend="serial", progress=False)
    before = [p.stat().st_mtime_ns for p in chunk_files(out)]
    report = resume_campaign(out, backend="serial", progress=False)
    assert report.ran == 0 and report.finished_before == 24 and report.complete
    assert [p.stat().st_mtime_ns for p in chunk_files(out)] == before
    with pytest.raises(CampaignError, match="not a campaign directory"):
        resume_campaign(tmp_path / "busy", backend="serial", progress=False)
    with pytest.raises(CampaignError, match="unknown backend"):
        resume_campaign(out, backend="mpi", progress=False)


def test_resume_after_kill_9_matches_an_uninterrupted_run(tmp_path):
    campaign = write_campaign(tmp_path, runs=40, seed=11, dummy=FAIL + "\nsleep_s = 0.05")
    reference = tmp_path / "reference"
    run_campaign(campaign, reference, backend="serial", progress=False, chunk_size=3)
    out = tmp_path / "killed"
    code = (
        f"import sys\nsys.path.insert(0, {str(TESTS)!r})\n"
        "from support.dummy_kind import register\nregister()\n"
        "from deorbit.campaign import run_campaign\n"
        f"run_campaign({str(campaign)!r}, {str(out)!r}, backend='serial', progress=False, chunk_size=2)\n"
    )
    child = subprocess.Popen([sys.executable, "-c", code], env=python_path_env())
    try:
        deadline = time.monotonic() + 30.0
        while len(chunk_files(out)) < 4:
            assert child.poll() is None, "the campaign ended before it could be killed"
            assert time.monotonic() < deadline, "no chunks appeared"
            time.sleep(0.02)
        os.kill(child.pid, signal.SIGKILL)
    finally:
        child.wait(timeout=30)
    assert child.returncode == -signal.SIGKILL
    survived = {p.name: p.read_bytes() for p in chunk_files(out)}
    finished = load_results(out).num_rows
    assert 4 <= len(survived) and finished < 40 and (out / ".lock").exists()

    report = resume_campaign(out, backend="local", workers=2, progress=False)
    assert report.finished_before == finished and report.ran == 40 - finished  # nothing recomputed
    for name, data in survived.items():  # nothing finished was rewritten or lost
        assert (out / "runs" / name).read_bytes() == data
    assert rows_without_timing(load_results(out)) == rows_without_timing(load_results(reference))
    sessions = read_manifest(out)["sessions"]
    assert (
        len(sessions) == 2
        and sessions[1]["finished_before"] == finished
        and "completed_utc" not in sessions[0]
    )


def test_live_lock_refuses_a_second_writer(serial_reference, tmp_path):
    _, out = serial_reference
    lock = out / ".lock"
    lock.write_text(json.dumps({"host": os.uname().nodename, "pid": os.getpid()}))
    try:
        with pytest.raises(CampaignError, match="in use by another process"):
            resume_campaign(out, backend="serial", progress=False)
    finally:
        lock.unlink()


def test_runner_returning_bad_metrics_is_an_error_row(tmp_path, monkeypatch):
    from deorbit.campaign.engine import run_one

    base = {"kind": "x"}
    row = run_one(lambda s, seed: [1, 2], base, (), 1, 0)
    assert row["status"] == "error" and "expected a dict" in row["error"]
    row = run_one(lambda s, seed: {"seed": 1.0}, base, (), 1, 0)
    assert row["status"] == "error" and "reserved" in row["error"]
    row = run_one(lambda s, seed: {"a": object()}, base, (), 1, 0)
    assert row["status"] == "error" and "has type object" in row["error"]
    import numpy as np

    row = run_one(lambda s, seed: {"a": np.float64(2.5), "b": np.bool_(True)}, base, (), 1, 0)
    assert row["status"] == "ok" and row["a"] == 2.5 and row["b"] is True


def test_shipped_p1_campaign_runs_with_a_stand_in_runner(tmp_path):
    from pathlib import Path

    from deorbit.campaign import CampaignWarning

    shipped = Path(__file__).resolve().parents[2] / "scenarios" / "p1" / "montecarlo.toml"
    (tmp_path / "montecarlo.toml").write_text(shipped.read_text(encoding="utf-8"), encoding="utf-8")
    write_campaign(tmp_path / "scratch", kind="p1")
    (tmp_path / "electrospray.toml").write_text(
        (tmp_path / "scratch" / "base.toml").read_text(encoding="utf-8"), encoding="utf-8"
    )
    with (
        standing_in_for("p1", keep_validators=True),
        pytest.warns(CampaignWarning, match="triangle inequality"),
    ):
        run_campaign(
            tmp_path / "montecarlo.toml", tmp_path / "out", backend="serial", progress=False, chunk_size=250
        )
    summary = summarize(tmp_path / "out")
    assert summary["finished"] == 1000 and summary["error"] == 0
    assert summary["inputs"]["orbit.inclination_deg"]["min"] >= 58.5
    assert summary["p1"]["deorbited"] == 1000


def test_backend_options_are_checked():
    from deorbit.campaign.backends import make_backend

    with pytest.raises(CampaignError, match="unknown cluster type 'lsf'"):
        make_backend("dask", cluster="lsf")
    with pytest.raises(CampaignError, match="not both"):
        make_backend("dask", scheduler="tcp://127.0.0.1:1", cluster="slurm")
    with pytest.raises(CampaignError, match="need backend 'dask'"):
        make_backend("local", scheduler="tcp://127.0.0.1:1")
    with pytest.raises(CampaignError, match="workers must be >= 1"):
        make_backend("local", workers=0)
    assert (
        make_backend("dask", cluster="pbs", cluster_options={"cores": 4, "jobs": 2}).describe()["cluster"]
        == "pbs"
    )


def test_p1_schema_validator_refuses_a_dispersion_leaving_the_allowed_range(tmp_path):
    """A P1 campaign whose draws push a field outside the scenario schema is refused before any run."""
    from deorbit.campaign import CampaignError, run_campaign

    root = Path(__file__).resolve().parents[2]
    text = (root / "scenarios/p1/montecarlo.toml").read_text()
    text = text.replace("runs = 1000", "runs = 5").replace(
        'base = "electrospray.toml"', f'base = "{root / "scenarios/p1/electrospray.toml"}"'
    )
    # inclination 65 deg * (1 + U(1.5, 2)) > 180 deg: outside orbit.inclination_deg's range
    text = text.replace(
        'path = "orbit.inclination_deg"\ndistribution = "uniform"\nlow = -0.1\nhigh = 0.1',
        'path = "orbit.inclination_deg"\ndistribution = "uniform"\nlow = 1.5\nhigh = 2.0',
    )
    f = tmp_path / "c.toml"
    f.write_text(text)
    with pytest.raises(CampaignError, match="inclination_deg"):
        run_campaign(f, tmp_path / "out", backend="serial", progress=False)
    assert not (tmp_path / "out").exists()
