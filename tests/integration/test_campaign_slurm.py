"""Campaigns on a real (single-node, loopback) SLURM cluster through dask-jobqueue.

The module's fixture starts the daemons on 127.0.0.1 and stops them afterwards. It installs nothing:
`.ci/run` installs the Debian SLURM and munge packages (as it installs Java); where they are absent, or
this is not root, the cluster tests are skipped with that reason. A short P1 campaign then runs on SLURM worker jobs, through the Python API and the command
line, and must give the local backend's results exactly.
"""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from deorbit.campaign import CampaignError, CampaignWarning, load_results, read_manifest, run_campaign
from deorbit.campaign.backends import make_backend
from slurm_cluster import SlurmCluster, unavailable

_SIGINT_BEFORE = signal.getsignal(signal.SIGINT)
pytest.importorskip("dask_jobqueue")
# its import replaces the process's SIGINT handler (see campaign.backends._import_job_queue): put back the one
# pytest had, so that the Ctrl-C tests collected after this module see the default handler
signal.signal(signal.SIGINT, _SIGINT_BEFORE)

ROOT = Path(__file__).resolve().parents[2]
RUNS = 4
DURATION_DAYS = 0.01  # ~0.1 s of simulation per run: this is about where the runs execute, not the physics
TIMING_COLUMNS = ("wall_time_s", "compute_s")
WORKER_TIMEOUT_S = 120.0
QUEUE_EMPTY_TIMEOUT_S = 120.0  # a generous deadline on an event, not a speed check
CLI_TIMEOUT_S = 300.0

pytestmark = pytest.mark.filterwarnings(f"ignore::{CampaignWarning.__module__}.CampaignWarning")


@pytest.fixture(scope="module")
def slurm():
    reason = unavailable()
    if reason is not None:
        pytest.skip(f"no SLURM for the tests: {reason}")
    started = time.monotonic()
    cluster = SlurmCluster.start()
    print(f"\nSLURM node idle {time.monotonic() - started:.1f} s after start ({cluster.root})")
    try:
        with pytest.MonkeyPatch.context() as mp:
            mp.setenv("SLURM_CONF", str(cluster.conf))  # sbatch, squeue, scancel of dask-jobqueue
            yield cluster
    finally:
        cluster.stop()
    assert not cluster.running(), f"daemons left running: {cluster.running()}"
    assert not cluster.root.exists()


def cluster_options(slurm: SlurmCluster, logs: Path, jobs: int) -> dict:
    return {
        "queue": slurm.partition,
        "cores": 1,
        "processes": 1,
        "memory": "1GB",
        "walltime": "00:10:00",
        "interface": "lo",  # scheduler and workers on loopback only
        "log_directory": str(logs),
        "jobs": jobs,
        "startup_timeout_s": WORKER_TIMEOUT_S,
    }


def wait_for_empty_queue(slurm: SlurmCluster) -> None:
    deadline = time.monotonic() + QUEUE_EMPTY_TIMEOUT_S
    while slurm.jobs():
        assert time.monotonic() < deadline, f"jobs left in the queue: {slurm.jobs()}"
        time.sleep(0.2)


def short_p1_campaign(folder: Path) -> Path:
    """The shipped P1 Monte Carlo campaign, cut to a few runs of a few minutes of flight."""
    text = (ROOT / "scenarios" / "p1" / "montecarlo.toml").read_text(encoding="utf-8")
    edits = {
        "runs = 1000": f"runs = {RUNS}",
        'base = "electrospray.toml"': f'base = "{ROOT / "scenarios" / "p1" / "electrospray.toml"}"',
        "[overrides]\n": f'[overrides]\n"simulation.duration_days" = {DURATION_DAYS}\n',
    }
    for old, new in edits.items():
        assert text.count(old) == 1, f"the shipped campaign changed: {old!r}"
        text = text.replace(old, new)
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / "campaign.toml"
    path.write_text(text, encoding="utf-8")
    return path


def rows(out: Path) -> list[dict]:
    table = load_results(out)
    result = table.drop_columns([c for c in TIMING_COLUMNS if c in table.column_names]).to_pylist()
    assert [r["run_index"] for r in result] == list(range(RUNS))
    return result


@pytest.fixture(scope="module")
def local_reference(tmp_path_factory):
    folder = tmp_path_factory.mktemp("campaign")
    campaign = short_p1_campaign(folder)
    report = run_campaign(campaign, folder / "local", backend="local", workers=2, progress=False)
    assert report.complete and report.ok == RUNS
    return campaign, rows(folder / "local")


def test_workers_are_slurm_jobs_and_leave_with_the_backend(slurm, tmp_path):
    started = time.monotonic()
    backend = make_backend("dask", cluster="slurm", cluster_options=cluster_options(slurm, tmp_path, 2))
    with backend:
        backend._client.wait_for_workers(2, timeout=WORKER_TIMEOUT_S)
        connected_s = time.monotonic() - started
        print(f"\ntwo SLURM workers connected {connected_s:.1f} s after the backend started")
        queued = set(slurm.jobs())
        job_ids = backend._client.run(lambda: os.environ.get("SLURM_JOB_ID"))  # on every worker
        squares = sorted(backend.execute(lambda x: x * x, range(6)))
    assert len(queued) == 2 and set(job_ids.values()) == queued  # each worker inside its own job
    assert all(a.startswith("tcp://127.0.0.1:") for a in job_ids) and squares == [0, 1, 4, 9, 16, 25]
    assert sorted(p.suffix for p in tmp_path.iterdir()) == [".err", ".err", ".out", ".out"]
    wait_for_empty_queue(slurm)


def test_campaign_on_slurm_gives_the_local_results(slurm, local_reference, tmp_path):
    campaign, expected = local_reference
    report = run_campaign(
        campaign,
        tmp_path / "slurm",
        backend="dask",
        cluster="slurm",
        cluster_options=cluster_options(slurm, tmp_path / "logs", 2),
        progress=False,
        chunk_size=1,
    )
    assert report.complete and report.ran == RUNS and report.ok == RUNS
    assert rows(tmp_path / "slurm") == expected
    backend = read_manifest(tmp_path / "slurm")["backend"]
    assert backend["cluster"] == "slurm" and backend["cluster_options"]["queue"] == slurm.partition
    assert len(list((tmp_path / "logs").glob("*.err"))) == 2  # two worker jobs ran
    wait_for_empty_queue(slurm)


def test_cli_campaign_on_slurm_gives_the_local_results(slurm, local_reference, tmp_path):
    campaign, expected = local_reference
    deorbit = shutil.which("deorbit", path=str(Path(sys.executable).parent))
    assert deorbit, "the deorbit command is not installed next to this Python"
    options = cluster_options(slurm, tmp_path / "logs", 1)
    options["host"] = "127.0.0.1"  # a scheduler option, accepted flat on the command line
    command = [deorbit, "campaign", "run", str(campaign), "-o", str(tmp_path / "cli"), "--cluster", "slurm"]
    for key, value in options.items():
        command += ["--cluster-opt", f"{key}={value}"]
    done = subprocess.run(
        [*command, "--quiet"],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=CLI_TIMEOUT_S,
        check=False,
    )
    assert done.returncode == 0, done.stderr[-3000:]
    assert rows(tmp_path / "cli") == expected
    assert len(list((tmp_path / "logs").glob("*.err"))) == 1
    wait_for_empty_queue(slurm)


def test_a_job_slurm_refuses_is_a_clean_error(slurm, tmp_path):
    options = cluster_options(slurm, tmp_path, 1) | {"queue": "no-such-partition"}
    backend = make_backend("dask", cluster="slurm", cluster_options=options)
    with pytest.raises(CampaignError, match="SLURM refuses the worker job .*invalid partition"), backend:
        pass
    assert not slurm.jobs()


def test_missing_sbatch_is_a_clean_error(monkeypatch, tmp_path):
    pytest.importorskip("distributed")
    monkeypatch.setenv("PATH", str(tmp_path))
    backend = make_backend("dask", cluster="slurm", cluster_options={"cores": 1, "memory": "1GB"})
    with pytest.raises(CampaignError, match="'sbatch', which is not on PATH"), backend:
        pass


def test_ctrl_c_still_interrupts_once_the_job_queue_backend_ran(tmp_path):
    """dask_jobqueue replaces the SIGINT handler on import (Ctrl-C would exit silently with status 0)."""
    pytest.importorskip("distributed")
    code = (
        "import signal\n"
        "from deorbit.campaign import CampaignError\n"
        "from deorbit.campaign.backends import make_backend\n"
        "try:\n"
        "    with make_backend('dask', cluster='slurm', cluster_options={'cores': 1, 'memory': '1GB'}):\n"
        "        pass\n"
        "except CampaignError:\n"
        "    pass\n"
        "import dask_jobqueue\n"
        "print(signal.getsignal(signal.SIGINT) is signal.default_int_handler)\n"
    )
    env = dict(os.environ, PATH=str(tmp_path))  # no sbatch: the backend stops after importing dask_jobqueue
    done = subprocess.run(
        [sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=120, check=False
    )
    assert done.returncode == 0, done.stderr[-2000:]
    assert done.stdout.split() == ["True"]
