"""The ground sequence of docs/operations.md ("Sending a command"), run exactly as written: `deorbit ground up`,
`deorbit mission scenarios/d3/mission.toml -o out/ground --ground`, `deorbit ground send --key-file
scenarios/d3/dev-link.key set-target ...`, which must complete on board, and the Python example after it. The
mission is then ended with Ctrl-C (SIGINT, by its process id): exit 130 and what was simulated in its output, `interrupted: true`, the ground
command logged with its outcome. The lines use the default ports: the test is skipped when one is taken."""

from __future__ import annotations

import json
import os
import re
import shlex
import signal
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest
from deorbit.errors import InputError
from deorbit.ground import ports
from deorbit.ground.yamcs import YamcsOperator, find_java
from deorbit.ground.yamcs_mdb import RUN_ID

ROOT = Path(__file__).resolve().parents[2]
MARK = "<!-- ground-sequence -->"
PYTHON_MARK = "<!-- ground-python -->"
START_TIMEOUT_S = 180.0
TELEMETRY_TIMEOUT_S = 180.0
STOP_TIMEOUT_S = 60.0

try:
    find_java()
    JAVA_MISSING = None
except InputError as err:
    JAVA_MISSING = str(err)

pytestmark = pytest.mark.skipif(JAVA_MISSING is not None, reason=f"Yamcs needs Java 17: {JAVA_MISSING}")


def _block(mark: str, language: str) -> str:
    text = (ROOT / "docs" / "operations.md").read_text(encoding="utf-8")
    block = re.search(re.escape(mark) + r"\s*```" + language + r"\n(.*?)```", text, re.DOTALL)
    assert block, f"docs/operations.md has no {mark} block"
    return block.group(1)


def documented_sequence() -> list[list[str]]:
    """The command lines of the marked block of docs/operations.md."""
    return [shlex.split(line) for line in _block(MARK, "sh").splitlines() if line.strip()]


def _port_free(port: int, kind: int) -> bool:
    with socket.socket(socket.AF_INET, kind) as s:
        if kind == socket.SOCK_STREAM:  # as a server binds (a connection of the last run may be in TIME_WAIT)
            s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            s.bind(("127.0.0.1", port))
        except OSError:
            return False
    return True


def _deorbit(argv: list[str]) -> list[str]:
    assert argv[0] == "deorbit"
    return [sys.executable, "-m", "deorbit.cli", *argv[1:]]


def _wait(predicate, what: str, timeout_s: float):
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        try:
            value = predicate()
        except Exception:  # noqa: BLE001 - Yamcs still starting, or the archive busy: asked again
            value = None
        if value:
            return value
        time.sleep(0.5)
    pytest.fail(f"timed out waiting for {what}")


def _stop(proc: subprocess.Popen) -> int:
    if proc.poll() is None:
        proc.send_signal(signal.SIGINT)
    try:
        return proc.wait(timeout=STOP_TIMEOUT_S)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait()
        raise


def test_the_documented_ground_sequence_completes(tmp_path):
    up, mission, send = documented_sequence()
    assert up[:3] == ["deorbit", "ground", "up"] and mission[:2] == ["deorbit", "mission"]
    assert send[:3] == ["deorbit", "ground", "send"] and "set-target" in send
    if not all(_port_free(p, k) for p, k in ((ports.DEFAULT_HTTP_PORT, socket.SOCK_STREAM),
                                             (ports.DEFAULT_TM_PORT, socket.SOCK_DGRAM),
                                             (ports.DEFAULT_TC_PORT, socket.SOCK_DGRAM))):
        pytest.skip("a default ground-station port is in use")
    work = tmp_path / "checkout"  # the checkout's files, the outputs in a scratch directory
    work.mkdir()
    (work / "scenarios").symlink_to(ROOT / "scenarios")
    env = dict(os.environ, XDG_STATE_HOME=str(tmp_path / "state"))  # the sequence file: not the user's
    station = subprocess.Popen(_deorbit(up), cwd=work, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                               text=True)
    flight = None
    try:
        first: list[str] = []
        reader = threading.Thread(target=lambda: first.append(station.stdout.readline()), daemon=True)
        reader.start()
        reader.join(START_TIMEOUT_S)
        assert first and first[0].startswith("http://"), f"`{shlex.join(up)}` did not start"
        url = first[0].strip()
        flight = subprocess.Popen(_deorbit(mission), cwd=work, env=env, stdout=subprocess.PIPE,
                                  stderr=subprocess.PIPE, text=True)
        operator = YamcsOperator(url)
        _wait(lambda: operator.parameter_history(RUN_ID, limit=1), "the mission's telemetry in Yamcs",
              TELEMETRY_TIMEOUT_S)
        done = subprocess.run(_deorbit(send), check=False, cwd=work, env=env, capture_output=True, text=True,
                              timeout=STOP_TIMEOUT_S)
        assert done.returncode == 0, done.stdout + done.stderr
        assert done.stdout.splitlines()[-1] == "completion: ok"
        assert "released set-target as Yamcs command" in done.stdout
        # the Python example that follows it, as written
        example = subprocess.run([sys.executable, "-c", _block(PYTHON_MARK, "python")], check=False, cwd=work,
                                 env=env, capture_output=True, text=True, timeout=STOP_TIMEOUT_S)
        assert example.returncode == 0 and example.stdout.split() == ["completion", "ok"], example.stderr
        # Ctrl-C of the mission: exit 130, what was simulated so far written, the command in its log
        rc = _stop(flight)
        err = flight.stderr.read()
        assert rc == 130, err
        out = work / mission[mission.index("-o") + 1]
        summary = json.loads((out / "summary.json").read_text())
        assert summary["interrupted"] is True and 0.0 < summary["mission_elapsed_days"]
        assert summary["ground_commands"] == {"received": 2, "outcomes": {"executed": 2}}
        events = [json.loads(line) for line in (out / "events.jsonl").read_text().splitlines()]
        logged = [e for e in events if e["kind"] == "ground_telecommand"]
        assert [(e["cause"], e["detail"]) for e in logged] == [
            ("SetDeorbitTarget (ground sequence 1)", "executed"), ("RequestTelemetry (ground sequence 2)", "executed")]
        assert (out / summary["telemetry_file"]).exists()
    finally:
        if flight is not None and flight.poll() is None:
            _stop(flight)
        assert _stop(station) == 0
