"""Faults of campaign directories, backends and options: each is one clear error naming the file or option
(exit status 2 from the command line, no traceback), nothing is left half-written, and a damaged chunk can be
recomputed. Campaigns of the test-only dummy kind, run serially (each takes well under a second)."""

from __future__ import annotations

import contextlib
import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import threading
import time
import warnings
from pathlib import Path

import pyarrow as pa
import pyarrow.parquet as pq
import pytest
from deorbit.campaign import (
    CampaignError,
    CampaignWarning,
    load_results,
    plot_histograms,
    read_manifest,
    resume_campaign,
    run_campaign,
    summarize,
)
from deorbit.campaign.store import chunk_files
from deorbit.cli import main
from test_campaign_support import TESTS, python_path_env, rows_without_timing, write_campaign

pytestmark = pytest.mark.usefixtures("dummy_kind")

RUNS = 12
CHUNK = 3


@pytest.fixture(scope="module")
def finished(tmp_path_factory, dummy_kind):
    """A complete campaign (12 runs in 4 chunks of 3) and the campaign file it came from."""
    folder = tmp_path_factory.mktemp("finished")
    campaign = write_campaign(folder, runs=RUNS)
    run_campaign(campaign, folder / "out", backend="serial", progress=False, chunk_size=CHUNK)
    return campaign, folder / "out"


@pytest.fixture
def copy(finished, tmp_path):
    """A fresh copy of the complete campaign directory."""
    out = tmp_path / "copy"
    shutil.copytree(finished[1], out)
    return out


def cli(capsys, *args: str, show_warnings: bool = False) -> tuple[int, str]:
    """Runs `deorbit ARGS` in this process (the dummy kind is registered here); returns (status, stderr)."""
    with warnings.catch_warnings():  # (also restores the warning printer that main() installs)
        warnings.simplefilter("always" if show_warnings else "ignore", CampaignWarning)
        code = main(list(args))
    err = capsys.readouterr().err
    assert "Traceback" not in err
    return code, err


def assert_refused_everywhere(out: Path, capsys, *expected: str) -> None:
    """`summary` and `resume` (API and command line) refuse ``out`` with a message holding ``expected``."""
    for call in (lambda: summarize(out), lambda: resume_campaign(out, backend="serial", progress=False)):
        with pytest.raises(CampaignError) as info:
            call()
        for text in expected:
            assert text in str(info.value)
    for command in (
        ["campaign", "summary", str(out), "--no-plots"],
        ["campaign", "resume", str(out), "--serial"],
    ):
        code, err = cli(capsys, *command)
        assert code == 2 and err.startswith("deorbit: error: ")
        for text in expected:
            assert text in err


# ---- chunk files ----------------------------------------------------------------------------------------


def _truncate(path: Path) -> None:
    path.write_bytes(path.read_bytes()[:300])


def _empty(path: Path) -> None:
    path.write_bytes(b"")


def _not_parquet(path: Path) -> None:
    path.write_text("run_index,seed\n0,1\n", encoding="utf-8")


def _flip_a_data_byte(path: Path) -> None:
    """Flips the last byte of the first column's data: caught by the page checksum."""
    column = pq.ParquetFile(path).metadata.row_group(0).column(0)
    end = (column.dictionary_page_offset or column.data_page_offset) + column.total_compressed_size - 1
    data = bytearray(path.read_bytes())
    data[end] ^= 0xFF
    path.write_bytes(bytes(data))


@pytest.mark.parametrize(
    ("damage", "expected"),
    [
        (_truncate, "is not a readable Parquet file"),
        (_empty, "is not a readable Parquet file"),
        (_not_parquet, "is not a readable Parquet file"),
        (_flip_a_data_byte, "is damaged"),
    ],
)
def test_damaged_chunk_is_named_and_repair_recomputes_it(finished, copy, capsys, damage, expected):
    reference = rows_without_timing(load_results(finished[1]))
    victim = chunk_files(copy)[1]
    damage(victim)
    assert_refused_everywhere(copy, capsys, "chunk-000001.parquet", expected, "--repair")

    with pytest.warns(
        CampaignWarning, match=r"chunk-000001\.parquet .*moved it aside as chunk-000001\.parquet\.damaged"
    ):
        report = resume_campaign(copy, backend="serial", progress=False, repair=True)
    assert report.moved_aside == ["chunk-000001.parquet.damaged"] and report.ran == CHUNK and report.complete
    assert (copy / "runs" / "chunk-000001.parquet.damaged").exists()
    assert rows_without_timing(load_results(copy)) == reference  # the same runs, recomputed
    assert read_manifest(copy)["sessions"][-1]["moved_aside"] == ["chunk-000001.parquet.damaged"]
    assert summarize(copy)["finished"] == RUNS


def test_repair_from_the_command_line_says_what_it_moved(copy, capsys):
    _truncate(chunk_files(copy)[0])
    code, err = cli(
        capsys, "campaign", "resume", str(copy), "--serial", "--quiet", "--repair", show_warnings=True
    )
    assert code == 0
    assert "deorbit: warning: chunk-000000.parquet is not a readable Parquet file" in err
    assert "moved it aside as chunk-000000.parquet.damaged" in err
    assert summarize(copy)["finished"] == RUNS
    # a second damage of the same chunk number does not overwrite the first file moved aside
    _truncate(chunk_files(copy)[-1])
    number = chunk_files(copy)[-1].name
    with pytest.warns(CampaignWarning, match="moved it aside"):
        resume_campaign(copy, backend="serial", progress=False, repair=True)
    assert (copy / "runs" / f"{number}.damaged").exists() and summarize(copy)["finished"] == RUNS


def test_chunk_of_another_campaign_is_named(finished, copy, tmp_path, capsys):
    other = write_campaign(tmp_path / "other", runs=RUNS, seed=8)
    run_campaign(other, tmp_path / "other_out", backend="serial", progress=False, chunk_size=CHUNK)
    shutil.copy(chunk_files(tmp_path / "other_out")[0], copy / "runs" / "chunk-000009.parquet")
    assert_refused_everywhere(
        copy, capsys, "chunk-000009.parquet", "belongs to another campaign", "seed is 8"
    )
    with pytest.warns(CampaignWarning, match="belongs to another campaign"):
        report = resume_campaign(copy, backend="serial", progress=False, repair=True)
    assert report.ran == 0 and rows_without_timing(load_results(copy)) == rows_without_timing(
        load_results(finished[1])
    )


def test_chunk_of_a_campaign_with_another_base_scenario_is_named(copy, tmp_path, capsys):
    other = write_campaign(tmp_path / "other", runs=RUNS, dummy="deorbit_days = 9.0")  # same seed, other base
    run_campaign(other, tmp_path / "other_out", backend="serial", progress=False, chunk_size=CHUNK)
    shutil.copy(chunk_files(tmp_path / "other_out")[2], copy / "runs" / "chunk-000002.parquet")
    assert_refused_everywhere(copy, capsys, "chunk-000002.parquet", "base scenario text differs")


def test_chunk_without_metadata_from_another_seed_and_foreign_tables_are_named(copy, capsys):
    """Chunks written before chunks carried their campaign are still checked row by row."""
    path = chunk_files(copy)[3]
    table = pq.read_table(path).replace_schema_metadata(None)
    seeds = pa.array([s + 1 for s in table.column("seed").to_pylist()], type=pa.int64())
    pq.write_table(table.set_column(1, "seed", seeds), path)
    assert_refused_everywhere(copy, capsys, "chunk-000003.parquet", "belongs to another campaign", "has seed")
    pq.write_table(pa.table({"x": [1.0, 2.0]}), path)
    assert_refused_everywhere(copy, capsys, "chunk-000003.parquet", "has no 'run_index' column")
    pq.write_table(table.slice(0, 0), path)
    assert_refused_everywhere(copy, capsys, "chunk-000003.parquet", "holds no runs")


def test_copied_chunk_repeating_runs_is_named(copy, capsys):
    shutil.copy(chunk_files(copy)[0], copy / "runs" / "chunk-000007.parquet")
    assert_refused_everywhere(copy, capsys, "chunk-000007.parquet", "repeats run 0 of chunk-000000.parquet")


def test_runs_folder_that_is_a_file_is_named(copy, capsys):
    shutil.rmtree(copy / "runs")
    (copy / "runs").write_text("not a folder", encoding="utf-8")
    assert_refused_everywhere(copy, capsys, str(copy / "runs"), "is not a directory")


# ---- the manifest ---------------------------------------------------------------------------------------


def _manifest(out: Path) -> dict:
    return json.loads((out / "manifest.json").read_text(encoding="utf-8"))


def _write_manifest(out: Path, manifest) -> None:
    (out / "manifest.json").write_text(json.dumps(manifest), encoding="utf-8")


@pytest.mark.parametrize(
    "key", ["format", "campaign_text", "base_text", "kind", "runner", "seed", "runs", "sessions"]
)
def test_manifest_missing_a_key_is_named(copy, capsys, key):
    manifest = _manifest(copy)
    del manifest[key]
    _write_manifest(copy, manifest)
    expected = "has no 'format'" if key == "format" else f"missing key(s) {key!r}"
    assert_refused_everywhere(copy, capsys, "manifest.json", expected)


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ('{"format": "deorbit-campaign/1", ', "not valid JSON"),
        ("", "not valid JSON"),
        ("[1, 2]", "a JSON object was expected"),
        ("\udcff", "not UTF-8"),
    ],
)
def test_manifest_that_is_not_json_is_named(copy, capsys, text, expected):
    (copy / "manifest.json").write_bytes(text.encode("utf-8", "surrogateescape"))
    assert_refused_everywhere(copy, capsys, "manifest.json", expected)


@pytest.mark.parametrize(
    ("key", "value", "expected"),
    [
        ("seed", "7", "'seed' must be an integer >= 0"),
        ("seed", True, "'seed' must be an integer >= 0"),
        ("runs", 0, "'runs' must be an integer from 1"),
        ("runs", 10**15, "'runs' must be an integer from 1"),
        ("sessions", {}, "'sessions' must be a list"),
        ("campaign_text", None, "'campaign_text' must be a string"),
        ("runs", 13, "'runs' is 13 but the campaign text it holds says 12"),
        ("campaign_text", "runs = [", "the campaign stored in it is invalid"),
    ],
)
def test_manifest_with_a_wrong_value_is_named(copy, capsys, key, value, expected):
    manifest = _manifest(copy)
    manifest[key] = value
    _write_manifest(copy, manifest)
    assert_refused_everywhere(copy, capsys, "manifest.json", expected)


def test_manifest_that_is_a_directory_and_a_missing_directory(copy, tmp_path, capsys):
    (copy / "manifest.json").unlink()
    (copy / "manifest.json").mkdir()
    assert_refused_everywhere(copy, capsys, "manifest.json", "is a directory")
    assert_refused_everywhere(tmp_path / "nowhere", capsys, "nowhere", "does not exist")
    (tmp_path / "plain").write_text("x", encoding="utf-8")
    assert_refused_everywhere(tmp_path / "plain", capsys, "plain", "is not a directory")


# ---- the scheduler: connected before anything is written -------------------------------------------------


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_unreachable_scheduler_fails_fast_and_writes_nothing(finished, tmp_path, capsys):
    pytest.importorskip("distributed")
    campaign, _ = finished
    out = tmp_path / "out"
    address = f"tcp://127.0.0.1:{_free_port()}"
    code, err = cli(
        capsys, "campaign", "run", str(campaign), "-o", str(out), "--scheduler", address, "--quiet"
    )
    assert code == 2 and f"cannot reach the Dask scheduler at '{address}' within 10 s" in err
    assert not out.exists()  # no manifest blocks a new run in that directory
    run_campaign(campaign, out, backend="serial", progress=False)
    assert summarize(out)["finished"] == RUNS


def test_scheduler_that_never_answers_times_out_and_writes_nothing(finished, copy, tmp_path, monkeypatch):
    pytest.importorskip("distributed")
    from deorbit.campaign import backends

    monkeypatch.setattr(backends, "SCHEDULER_CONNECT_TIMEOUT_S", 1.0)
    listener = socket.socket()
    listener.bind(("127.0.0.1", 0))
    listener.listen(8)
    accepted: list = []
    threading.Thread(
        target=lambda: [accepted.append(listener.accept()) for _ in range(8)], daemon=True
    ).start()
    address = f"tcp://127.0.0.1:{listener.getsockname()[1]}"
    try:
        with pytest.raises(CampaignError, match=r"within 1 s.*Nothing was written \(no answer\)"):
            run_campaign(finished[0], tmp_path / "out", backend="dask", scheduler=address, progress=False)
        assert not (tmp_path / "out").exists()
        # resume of an unfinished campaign: the manifest and the chunks stay as they were
        chunk_files(copy)[-1].unlink()
        before = (copy / "manifest.json").read_bytes()
        with pytest.raises(CampaignError, match="within 1 s"):
            resume_campaign(copy, backend="dask", scheduler=address, progress=False)
        assert (copy / "manifest.json").read_bytes() == before and len(chunk_files(copy)) == 3
        assert not (copy / ".lock").exists()
    finally:
        listener.close()
        for conn, _ in accepted:
            conn.close()


@pytest.mark.parametrize(
    ("address", "expected"),
    [("nonsense", "needs a host and a port"), ("xyz://host:1", "unknown protocol 'xyz'")],
)
def test_malformed_scheduler_address_is_refused_before_anything(finished, tmp_path, address, expected):
    with pytest.raises(CampaignError, match=expected):
        run_campaign(finished[0], tmp_path / "out", backend="dask", scheduler=address, progress=False)
    assert not (tmp_path / "out").exists()


# ---- bounded work and strict numbers --------------------------------------------------------------------


@pytest.mark.parametrize(
    ("runs", "expected"),
    [
        ("1000000000000", "at most 1,000,000 runs per campaign, got 1,000,000,000,000"),
        ("1000001", "at most 1,000,000 runs per campaign"),
        ("1e12", "runs: Input should be a valid integer (got 1000000000000.0, a float)"),
        ("true", "runs: Input should be a valid integer (got True, a boolean)"),
        ('"10"', "runs: Input should be a valid integer (got '10', a string)"),
        ("nan", "runs: Input should be a valid integer"),
    ],
)
def test_huge_or_mistyped_run_count_is_refused_at_once(tmp_path, capsys, runs, expected):
    campaign = write_campaign(tmp_path)
    text = campaign.read_text(encoding="utf-8").replace(f"runs = {24}", f"runs = {runs}")
    campaign.write_text(text, encoding="utf-8")
    code, err = cli(capsys, "campaign", "run", str(campaign), "-o", str(tmp_path / "out"), "--serial")
    assert code == 2 and expected in err
    assert not (tmp_path / "out").exists()  # refused before any run or file


@pytest.mark.parametrize(
    ("option", "value", "expected"),
    [
        ("--chunk-size", "-3", "invalid --chunk-size: must be an integer from 1 to 10,000"),
        ("--chunk-size", "0", "invalid --chunk-size: must be an integer from 1 to 10,000"),
        ("--chunk-size", "1000000000", "invalid --chunk-size: must be an integer from 1 to 10,000"),
        ("--workers", "0", "invalid --workers: must be >= 1 and <="),
        ("--workers", "-1", "invalid --workers: must be >= 1 and <="),
        ("--workers", "100000", "invalid --workers: must be >= 1 and <="),
    ],
)
def test_bad_backend_numbers_are_refused_naming_the_option(
    finished, copy, tmp_path, capsys, option, value, expected
):
    out = tmp_path / "new"
    code, err = cli(capsys, "campaign", "run", str(finished[0]), "-o", str(out), option, value)
    assert code == 2 and expected in err and not out.exists()
    before = {p.name: p.stat().st_mtime_ns for p in copy.rglob("*")}
    code, err = cli(capsys, "campaign", "resume", str(copy), option, value)
    assert code == 2 and expected in err
    assert {p.name: p.stat().st_mtime_ns for p in copy.rglob("*")} == before


@pytest.mark.parametrize(
    ("value", "expected"),
    [("nan", "finite"), ("inf", "finite"), ("-1", "> 0 and <= 36525"), ("0", "> 0"), ("1e9", "<= 36525")],
)
def test_bad_deadline_is_refused_naming_the_option(copy, capsys, value, expected):
    code, err = cli(capsys, "campaign", "summary", str(copy), "--deadline-days", value)
    assert code == 2 and "invalid --deadline-days: must be a number of days" in err and expected in err
    assert not (copy / "fig11_histograms.png").exists()
    with pytest.raises(CampaignError, match="deadline_days must be"):
        summarize(copy, deadline_days=float(value) if value != "0" else 0)


def test_api_numbers_are_strict(finished, copy, tmp_path):
    for bad in (True, 2.0, "3", 0, 10**6):
        with pytest.raises(CampaignError, match="chunk_size must be an integer from 1 to 10,000"):
            run_campaign(finished[0], tmp_path / "x", backend="serial", progress=False, chunk_size=bad)
        with pytest.raises(CampaignError, match="chunk_size must be"):
            resume_campaign(copy, backend="serial", progress=False, chunk_size=bad)
    with pytest.raises(CampaignError, match="workers must be >= 1"):
        run_campaign(finished[0], tmp_path / "x", backend="local", workers=True, progress=False)
    with pytest.raises(CampaignError, match="bins must be"):
        plot_histograms(copy, tmp_path / "h.png", bins=0)
    assert not (tmp_path / "x").exists()


# ---- nothing half-written -------------------------------------------------------------------------------


def test_failed_chunk_write_keeps_earlier_chunks_and_leaves_no_temporary(finished, tmp_path, monkeypatch):
    from deorbit.campaign import store

    real = store.pq.write_table
    calls = {"n": 0}

    def full_disk(table, where, **kwargs):
        calls["n"] += 1
        if calls["n"] == 3:
            real(table.slice(0, 1), where, **kwargs)  # part of the file is written, then the disk is full
            raise OSError(28, "No space left on device")
        return real(table, where, **kwargs)

    monkeypatch.setattr(store.pq, "write_table", full_disk)
    out = tmp_path / "out"
    with pytest.raises(CampaignError, match=r"cannot write .*chunk-000002\.parquet.*No space left on device"):
        run_campaign(finished[0], out, backend="serial", progress=False, chunk_size=CHUNK)
    assert sorted(p.name for p in (out / "runs").iterdir()) == [
        "chunk-000000.parquet",
        "chunk-000001.parquet",
    ]
    assert not (out / ".lock").exists()
    monkeypatch.setattr(store.pq, "write_table", real)
    report = resume_campaign(out, backend="serial", progress=False, chunk_size=CHUNK)
    assert report.finished_before == 2 * CHUNK and report.complete
    assert rows_without_timing(load_results(out)) == rows_without_timing(load_results(finished[1]))


def test_resume_removes_temporaries_of_a_killed_write(copy):
    chunk_files(copy)[-1].unlink()
    ended = subprocess.Popen([sys.executable, "-c", "pass"])
    ended.wait()
    dead = ended.pid  # a process that is gone (as a killed writer is)
    leftovers = [
        copy / f".manifest.json.tmp-{dead}",
        copy / "runs" / f".chunk-000003.parquet.tmp-{dead}",
        copy / f".fig11_histograms.png.tmp-{dead}-k2j3h4",
        copy / ".fig11_histograms.png.k2j3h4.tmp",  # (the name an earlier version gave)
    ]
    for path in leftovers:
        path.write_bytes(b"half")
    (copy / ".keep").write_text("a user's file", encoding="utf-8")
    live = copy / f".fig11_histograms.png.tmp-{os.getppid()}-x"  # a live process's write is left alone
    live.write_bytes(b"in progress")
    report = resume_campaign(copy, backend="serial", progress=False)
    assert report.ran == CHUNK and not any(p.exists() for p in leftovers)
    assert (copy / ".keep").exists() and live.exists()


def test_histograms_where_a_directory_stands_and_nothing_partial(copy, tmp_path):
    (tmp_path / "h.png").mkdir()
    with pytest.raises(CampaignError, match="it is a directory"):
        plot_histograms(copy, tmp_path / "h.png")
    png = plot_histograms(copy, tmp_path / "fresh" / "h.png")
    assert png.stat().st_size > 1000 and [p.name for p in png.parent.iterdir()] == ["h.png"]


def test_output_directory_that_cannot_be_created_is_refused_before_any_run(finished, tmp_path):
    (tmp_path / "file").write_text("x", encoding="utf-8")
    with pytest.raises(CampaignError, match="is a file"):
        run_campaign(finished[0], tmp_path / "file" / "out", backend="serial", progress=False)
    with pytest.raises(CampaignError, match="exists and is not an empty directory"):
        run_campaign(finished[0], tmp_path / "file", backend="serial", progress=False)


# ---- Ctrl-C ---------------------------------------------------------------------------------------------


def test_ctrl_c_on_local_processes_exits_130_and_keeps_finished_chunks(tmp_path):
    campaign = write_campaign(tmp_path, runs=40, dummy="sleep_s = 0.2")
    out = tmp_path / "out"
    code = (
        f"import sys\nsys.path.insert(0, {str(TESTS)!r})\n"
        "from support.dummy_kind import register\nregister()\n"
        "from deorbit.cli import main\n"
        f"sys.exit(main(['campaign', 'run', {str(campaign)!r}, '-o', {str(out)!r}, '--workers', '2', "
        "'--chunk-size', '1', '--quiet']))\n"
    )
    child = subprocess.Popen(
        [sys.executable, "-c", code],
        env=python_path_env(),
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,  # its own process group: the signal reaches it and its workers, as Ctrl-C does
    )
    try:
        deadline = time.monotonic() + 60.0
        while len(chunk_files(out)) < 3:
            assert child.poll() is None, child.stderr.read() if child.stderr else ""
            assert time.monotonic() < deadline, "no chunks appeared"
            time.sleep(0.02)
        os.killpg(child.pid, signal.SIGINT)
        _, err = child.communicate(timeout=120)  # a generous deadline on the exit, not a speed check
    finally:
        if child.poll() is None:
            child.kill()
    assert child.returncode == 130 and "deorbit: interrupted" in err and "Traceback" not in err
    kept = {p.name: p.read_bytes() for p in chunk_files(out)}
    assert 3 <= len(kept) < 40 and not (out / ".lock").exists()
    report = resume_campaign(out, backend="serial", progress=False)
    assert report.complete and report.finished_before == len(kept)
    assert all((out / "runs" / name).read_bytes() == data for name, data in kept.items())


def test_stopping_a_pool_quiets_only_the_cancelled_future_race(monkeypatch):
    """CPython before 3.12 (gh-107219): after Ctrl-C stops the workers, the pool's manager thread may set an
    exception on a future already cancelled and die with InvalidStateError, a traceback on stderr (seen
    once in CI, 2026-12-25). stop_workers installs a hook that drops exactly that; any other exception
    of a thread, of that one or another, still reaches the previous hook."""
    from concurrent.futures import InvalidStateError, ProcessPoolExecutor

    from deorbit.campaign import backends

    seen: list[tuple[type, str]] = []
    monkeypatch.setattr(threading, "excepthook", lambda args: seen.append((args.exc_type, args.thread.name)))
    monkeypatch.setattr(backends, "_previous_excepthook", None)
    with ProcessPoolExecutor(max_workers=1) as pool:
        pool.submit(int, 1).result()
        backends.stop_workers(pool)
    assert threading.excepthook is backends._abandoned_future_hook

    class _ExecutorManagerThread(threading.Thread):  # (the name the pool's manager thread has)
        pass

    def die_with(exc: BaseException, cls: type = _ExecutorManagerThread) -> None:
        def run() -> None:
            raise exc

        t = cls(target=run, name=f"{cls.__name__}-{type(exc).__name__}")
        t.start()
        t.join()

    die_with(InvalidStateError("CANCELLED: <Future state=cancelled>"))
    die_with(RuntimeError("a real failure"))
    die_with(InvalidStateError("elsewhere"), threading.Thread)
    assert seen == [
        (RuntimeError, "_ExecutorManagerThread-RuntimeError"),
        (InvalidStateError, "Thread-InvalidStateError"),
    ]


def test_ctrl_c_stops_workers_busy_in_a_long_run_at_once(tmp_path):
    """Workers inside a run that does not see Ctrl-C (a p2 run in the core takes tens of seconds) are
    stopped, not waited for: the command exits 130 long before the run would end, and no process of it
    is left behind (it printed "interrupted" and kept running for 54 s before)."""
    marks = tmp_path / "marks"
    marks.mkdir()
    campaign = write_campaign(
        tmp_path, runs=4, dummy=f"sleep_s = 60.0\nignore_sigint = true\nmark_dir = {str(marks)!r}"
    )
    out = tmp_path / "out"
    code = (
        f"import sys\nsys.path.insert(0, {str(TESTS)!r})\n"
        "from support.dummy_kind import register\nregister()\n"
        "from deorbit.cli import main\n"
        f"sys.exit(main(['campaign', 'run', {str(campaign)!r}, '-o', {str(out)!r}, '--workers', '2', "
        "'--chunk-size', '1', '--quiet']))\n"
    )
    child = subprocess.Popen(
        [sys.executable, "-c", code], env=python_path_env(), stdout=subprocess.PIPE, stderr=subprocess.PIPE,
        text=True, start_new_session=True,
    )
    try:
        deadline = time.monotonic() + 120.0
        while not any(marks.iterdir()):  # (until a worker is inside its first run)
            assert child.poll() is None, child.stderr.read() if child.stderr else ""
            assert time.monotonic() < deadline, "no run started"
            time.sleep(0.05)
        time.sleep(0.2)
        os.killpg(child.pid, signal.SIGINT)
        _, err = child.communicate(timeout=30)  # (the runs would take 60 s)
    finally:
        if child.poll() is None:
            child.kill()
    assert child.returncode == 130 and "deorbit: interrupted" in err and "Traceback" not in err, err
    left = _group_members(child.pid)
    deadline = time.monotonic() + 5.0  # (the multiprocessing resource tracker exits once it sees EOF)
    while left and time.monotonic() < deadline:
        time.sleep(0.1)
        left = _group_members(child.pid)
    assert not left, f"processes outlived the interrupted campaign: {left}"


def _group_members(pgid: int) -> list[str]:
    """The command lines of the live processes in process group ``pgid`` (Linux /proc)."""
    out = []
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        with contextlib.suppress(OSError, IndexError, ValueError):
            stat = (entry / "stat").read_text()
            fields = stat.rsplit(")", 1)[1].split()
            if int(fields[2]) == pgid and fields[0] != "Z":
                out.append((entry / "cmdline").read_bytes().replace(b"\0", b" ").decode()[:120])
    return out


@pytest.mark.parametrize("no_plots", [False, True])
def test_a_campaign_that_completes_on_the_command_line_comes_with_its_figures(
    finished, tmp_path, capsys, no_plots
):
    out = tmp_path / "cli"
    extra = ["--no-plots"] if no_plots else []
    code, _ = cli(capsys, "campaign", "run", str(finished[0]), "-o", str(out), "--serial", "--quiet", *extra)
    assert code == 0
    assert (out / "fig11_histograms.png").is_file() is not no_plots
    # an interrupted campaign gets them from the resume that completes it
    partial = tmp_path / "partial"
    shutil.copytree(out, partial)
    for chunk in chunk_files(partial)[:2]:
        chunk.unlink()
    (partial / "fig11_histograms.png").unlink(missing_ok=True)
    code, _ = cli(capsys, "campaign", "resume", str(partial), "--serial", "--quiet", *extra)
    assert code == 0 and len(load_results(partial)) == RUNS
    assert (partial / "fig11_histograms.png").is_file() is not no_plots
