"""One test per class of I/O fault: each ends in exit status 2 and one message naming the path, found
before any computation; a failure, Ctrl-C or kill leaves the previous state or the complete result, and
no temporary file survives the next run."""

from __future__ import annotations

import errno
import json
import os
import subprocess
import sys

import pytest
from conftest import ROOT, SCENARIOS
from deorbit.cli import main

ORBIT = str(SCENARIOS / "orbit/leo_400km_14d.toml")
P1 = str(SCENARIOS / "p1/electrospray.toml")
QUICK = ["--duration-days", "0.002", "--no-plots"]


def cli(capsys, *argv: str) -> tuple[int, str, str]:
    try:
        rc = main(list(argv))
    except SystemExit as exc:  # argparse
        rc = exc.code
    out, err = capsys.readouterr()
    assert "Traceback" not in err
    return rc, out, err


def error_line(err: str) -> str:
    lines = [line for line in err.splitlines() if line.startswith("deorbit")]
    assert len(lines) == 1, err
    return lines[0]


def siblings(path) -> list[str]:
    return sorted(p.name for p in path.parent.iterdir() if p.name.startswith(f".{path.name}."))


def test_output_dir_that_is_a_file(tmp_path, capsys):
    target = tmp_path / "out"
    target.write_text("mine")
    rc, _, err = cli(capsys, "run", ORBIT, "-o", str(target), *QUICK)
    assert rc == 2 and str(target) in error_line(err) and "existing file" in err
    assert target.read_text() == "mine"


def test_output_dir_below_a_file(tmp_path, capsys):
    (tmp_path / "f").write_text("x")
    rc, _, err = cli(capsys, "run", ORBIT, "-o", str(tmp_path / "f" / "out"), *QUICK)
    assert rc == 2 and "existing file, not a directory" in error_line(err)


def test_output_dir_not_writable(capsys):
    # /proc refuses new files even for root (a chmod would not stop root)
    rc, _, err = cli(capsys, "run", ORBIT, "-o", "/proc/deorbit-out", *QUICK)
    assert rc == 2 and "cannot write in /proc" in error_line(err)


def test_summary_json_that_is_a_directory(tmp_path, capsys):
    (tmp_path / "out" / "summary.json").mkdir(parents=True)
    rc, _, err = cli(capsys, "run", ORBIT, "-o", str(tmp_path / "out"), *QUICK)
    assert rc == 2 and "holds no deorbit result (summary.json)" in error_line(err)


def test_output_checked_before_computing(tmp_path, capsys, monkeypatch):
    from deorbit.sims.orbit import job

    def never(*a, **k):
        raise AssertionError("computed before the output was checked")

    monkeypatch.setattr(job, "simulate", never)
    (tmp_path / "out").write_text("x")
    rc, _, _ = cli(capsys, "run", ORBIT, "-o", str(tmp_path / "out"), *QUICK)
    assert rc == 2


def test_missing_scenario_file_and_a_directory_as_scenario(tmp_path, capsys):
    rc, _, err = cli(capsys, "run", str(tmp_path / "nope.toml"), "-o", str(tmp_path / "o"))
    assert rc == 2 and "No such file" in error_line(err)
    rc, _, err = cli(capsys, "run", str(tmp_path), "-o", str(tmp_path / "o"))
    assert rc == 2 and "is a directory" in error_line(err)
    assert not (tmp_path / "o").exists()


def test_scenario_not_utf8(tmp_path, capsys):
    f = tmp_path / "s.toml"
    f.write_bytes(b'kind = "orbit"\nname = "\xe9t\xe9"\n')
    rc, _, err = cli(capsys, "run", str(f), "-o", str(tmp_path / "o"))
    assert rc == 2 and "not UTF-8" in error_line(err) and "line 2" in err


def test_space_weather_file_not_utf8_or_missing(tmp_path, capsys):
    text = (SCENARIOS / "orbit/reentry_250km_history.toml").read_text()
    f = tmp_path / "s.toml"
    f.write_text(
        text.replace('space_weather = "table"', 'space_weather = "table"\nspace_weather_file = "sw.txt"')
    )
    rc, _, err = cli(capsys, "run", str(f), "-o", str(tmp_path / "o"), *QUICK)
    assert rc == 2 and "environment.space_weather_file" in error_line(err) and "No such file" in err
    (tmp_path / "sw.txt").write_bytes(b"\xff\xfe\x00")
    rc, _, err = cli(capsys, "run", str(f), "-o", str(tmp_path / "o"), *QUICK)
    assert rc == 2 and "not UTF-8" in error_line(err)


def test_result_appears_whole_and_replaces_a_previous_one(tmp_path, capsys):
    out = tmp_path / "out"
    rc, stdout, _ = cli(capsys, "run", ORBIT, "-o", str(out), *QUICK)
    assert rc == 0 and sorted(p.name for p in out.iterdir()) == ["scenario.toml", "summary.json", "trajectory.parquet"]
    assert json.loads((out / "summary.json").read_text())["name"] == json.loads(stdout)["name"]
    rc, _, _ = cli(capsys, "run", ORBIT, "-o", str(out), "--format", "csv", *QUICK)
    assert rc == 0 and sorted(p.name for p in out.iterdir()) == ["scenario.toml", "summary.json", "trajectory.csv"]
    assert siblings(out) == []


def test_a_directory_holding_other_files_is_refused_before_computing(tmp_path, capsys, monkeypatch):
    from deorbit.sims.orbit import job

    out = tmp_path / "out"
    out.mkdir()
    (out / "notes.md").write_text("mine")
    (out / "data").mkdir()
    monkeypatch.setattr(job, "simulate", lambda *a, **k: pytest.fail("computed before the check"))
    rc, _, err = cli(capsys, "run", ORBIT, "-o", str(out), *QUICK)
    assert rc == 2 and "holds no deorbit result (data, notes.md)" in error_line(err)
    assert sorted(p.name for p in out.iterdir()) == ["data", "notes.md"] and siblings(out) == []


def test_a_previous_result_is_replaced_as_a_whole(tmp_path, capsys):
    """A run with plots, then one without: none of the first run's files stays beside the second's."""
    out = tmp_path / "out"
    out.mkdir()
    for name in ("summary.json", "guidance.json", "ground_track.png", "events.jsonl"):
        (out / name).write_text("{}")  # a previous result of another kind
    rc, _, _ = cli(capsys, "run", ORBIT, "-o", str(out), *QUICK)
    assert rc == 0 and sorted(p.name for p in out.iterdir()) == ["scenario.toml", "summary.json", "trajectory.parquet"]
    assert siblings(out) == []


def test_a_compliance_result_with_its_runs_campaign_is_a_previous_result(tmp_path):
    """A lifetime/compliance result (its RDM, OEM, CZML, scenario, report and the runs' campaign) may be
    replaced by a rerun into the same -o (it used to be refused as not a deorbit result); a folder that
    only looks like one is not."""
    from deorbit._io import is_previous_result

    out = tmp_path / "out"
    (out / "runs" / "runs").mkdir(parents=True)
    (out / "runs" / "manifest.json").write_text("{}")
    (out / "runs" / "runs" / "chunk-000000.parquet").write_text("")
    for name in ("summary.json", "reentry.rdm", "trajectory.oem", "prediction.czml", "scenario.toml",
                 "report.html", "footprint.png", "decay.parquet"):
        (out / name).write_text("x")
    assert is_previous_result(out)
    (out / "summary.json").unlink()
    assert not is_previous_result(out)  # no summary: not ours
    (out / "summary.json").write_text("{}")
    (out / "runs" / "manifest.json").unlink()
    assert not is_previous_result(out)  # a sub-directory that is not a campaign
    (out / "runs" / "manifest.json").write_text("{}")
    (out / "mine").mkdir()
    assert not is_previous_result(out)
    (out / "mine").rmdir()
    (out / "notes.docx").write_text("x")
    assert not is_previous_result(out)


def test_a_symlink_to_a_previous_result_keeps_the_link_and_replaces_its_target(tmp_path, capsys):
    real, link = tmp_path / "runs" / "first", tmp_path / "latest"
    assert cli(capsys, "run", ORBIT, "-o", str(real), "--format", "csv", *QUICK)[0] == 0
    link.symlink_to(real, target_is_directory=True)
    rc, _, _ = cli(capsys, "run", ORBIT, "-o", str(link), *QUICK)
    assert rc == 0 and link.is_symlink() and link.resolve() == real.resolve()
    assert sorted(p.name for p in real.iterdir()) == ["scenario.toml", "summary.json", "trajectory.parquet"]
    assert siblings(link) == [] and siblings(real) == []
    (tmp_path / "dangling").symlink_to(tmp_path / "nowhere")
    rc, _, err = cli(capsys, "run", ORBIT, "-o", str(tmp_path / "dangling"), *QUICK)
    assert rc == 2 and "symbolic link" in error_line(err) and "does not exist" in error_line(err)


def test_no_staging_directory_exists_while_computing(tmp_path, capsys, monkeypatch):
    """The temporary directory is made by the first file written, after the computation: a process killed
    or out of memory while computing leaves nothing behind."""
    from deorbit.sims.orbit import job

    out = tmp_path / "out"
    seen: list[list[str]] = []
    real = job.simulate

    def spy(*a, **k):
        seen.append(sorted(p.name for p in tmp_path.iterdir()))
        return real(*a, **k)

    monkeypatch.setattr(job, "simulate", spy)
    assert cli(capsys, "run", ORBIT, "-o", str(out), *QUICK)[0] == 0
    assert seen == [[]] and sorted(p.name for p in tmp_path.iterdir()) == ["out"]


@pytest.mark.parametrize("fault", [OSError(errno.ENOSPC, "No space left on device"), KeyboardInterrupt()])
def test_a_failure_while_writing_leaves_the_previous_result(tmp_path, capsys, monkeypatch, fault):
    from deorbit.sims.orbit import job

    out = tmp_path / "out"
    assert cli(capsys, "run", ORBIT, "-o", str(out), *QUICK)[0] == 0
    before = {p.name: p.read_bytes() for p in out.iterdir()}

    def broken(*a, **k):
        raise fault

    monkeypatch.setattr(job, "write_json", broken)  # the trajectory is written, the summary fails
    rc, _, err = cli(capsys, "run", ORBIT, "-o", str(out), "--format", "csv", *QUICK)
    assert rc == (130 if isinstance(fault, KeyboardInterrupt) else 2)
    assert ("interrupted" if rc == 130 else "No space left") in error_line(err)
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before
    assert siblings(out) == []


def test_a_killed_run_leaves_nothing_and_its_temporary_files_go_at_the_next_run(tmp_path, capsys):
    out = tmp_path / "out"
    dead = subprocess.run(
        [sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True, text=True, check=False
    )
    pid = int(dead.stdout)
    stale_dir = tmp_path / f".out.tmp-{pid}-abc"
    stale_dir.mkdir()
    (stale_dir / "trajectory.parquet").write_text("half")
    (tmp_path / f".x.csv.tmp-{pid}-def").write_text("half")
    assert not out.exists()
    rc, _, _ = cli(capsys, "run", ORBIT, "-o", str(out), *QUICK)
    assert rc == 0 and siblings(out) == []
    rc, _, _ = cli(
        capsys, "propagate", "--epoch", "2018-01-01", "--elements", "6778", "0", "51.6", "0", "0", "0",
        "--duration-days", "0.001", "--out", str(tmp_path / "x.csv"),
    )  # fmt: skip
    assert rc == 0 and siblings(tmp_path / "x.csv") == []


def test_a_kill_during_a_run_leaves_no_output(tmp_path):
    """Killed (SIGKILL: no clean-up runs, as after an out-of-memory kill) while computing: nothing at all is
    left, not even an empty staging directory. The computation is held until the kill, so no timing."""
    out, computing = tmp_path / "out", tmp_path.parent / f"{tmp_path.name}.computing"
    held = (
        "import sys, time, pathlib; from deorbit.sims.p1 import job; "
        f"job.simulate = lambda *a, **k: (pathlib.Path({str(computing)!r}).touch(), time.sleep(600)); "
        "from deorbit.cli import main; sys.exit(main(sys.argv[1:]))"
    )
    proc = subprocess.Popen(
        [sys.executable, "-c", held, "run", P1, "-o", str(out), "--quiet"],
        cwd=ROOT,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    import time

    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and not computing.exists():
        time.sleep(0.05)
    assert computing.exists(), "the run never started computing"
    proc.kill()
    proc.wait()
    computing.unlink()
    assert list(tmp_path.iterdir()) == []


def test_propagate_out_that_is_a_directory_or_unwritable(tmp_path, capsys):
    args = ["propagate", "--epoch", "2018-01-01", "--elements", "6778", "0", "51.6", "0", "0", "0"]
    (tmp_path / "d.csv").mkdir()
    rc, _, err = cli(capsys, *args, "--duration-days", "0.001", "--out", str(tmp_path / "d.csv"))
    assert rc == 2 and "is a directory" in error_line(err)
    rc, _, err = cli(capsys, *args, "--duration-days", "0.001", "--out", "/proc/x.csv")
    assert rc == 2 and "cannot write in /proc" in error_line(err)


def test_floquet_out_that_is_a_file(tmp_path, capsys):
    (tmp_path / "o").write_text("x")
    rc, _, err = cli(capsys, "floquet", P1, "-o", str(tmp_path / "o"), "--wx-step-deg-s", "5")
    assert rc == 2 and "existing file" in error_line(err)


def test_an_unexpected_error_is_one_line_and_a_log_file(tmp_path, capsys, monkeypatch):
    import deorbit.runner

    def bug(*a, **k):
        raise ZeroDivisionError("a bug")

    monkeypatch.setenv("XDG_STATE_HOME", str(tmp_path / "state"))
    monkeypatch.setattr(deorbit.runner, "run_scenario_file", bug)
    rc, _, err = cli(capsys, "run", ORBIT, "-o", str(tmp_path / "o"))
    assert rc == 1
    line = error_line(err)
    assert "internal error: ZeroDivisionError: a bug" in line
    logs = list((tmp_path / "state" / "deorbit").glob("crash-*.log"))
    assert len(logs) == 1 and str(logs[0]) in line
    text = logs[0].read_text()
    assert "Traceback" in text and "ZeroDivisionError" in text and "'run'" in text


def test_a_closed_stdout_pipe_is_quiet():
    read_end, write_end = os.pipe()
    os.close(read_end)  # the reader is gone before anything is written (`deorbit ... | head -c 0`)
    try:
        p = subprocess.run(
            [sys.executable, "-m", "deorbit.cli", "env", "field", "--lat-deg", "1", "--lon-deg", "2"]
            + ["--alt-km", "400", "--date", "2018-01-01", "--json"],
            cwd=ROOT,
            stdout=write_end,
            stderr=subprocess.PIPE,
            text=True,
            check=False,
            timeout=120,
        )
    finally:
        os.close(write_end)
    assert p.returncode == 1
    assert "Traceback" not in p.stderr and "Exception" not in p.stderr, p.stderr


def test_ctrl_c_before_the_command_runs(capsys, monkeypatch):
    import deorbit.cli as cli_module

    def interrupted(argv):
        raise KeyboardInterrupt

    monkeypatch.setattr(cli_module, "build_parser", interrupted)
    assert main(["--version"]) == 130
    assert "interrupted" in capsys.readouterr().err
