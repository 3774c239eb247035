import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SCENARIOS = ROOT / "scenarios"


@pytest.fixture
def root() -> Path:
    return ROOT


def run_cli(*args: str, cwd: Path | None = None, timeout: float = 600) -> subprocess.CompletedProcess:
    """Runs `python -m deorbit.cli ARGS` and returns the completed process (text)."""
    env = dict(os.environ)
    env.setdefault("PYTHONUNBUFFERED", "1")
    return subprocess.run(
        [sys.executable, "-m", "deorbit.cli", *args],
        capture_output=True,
        text=True,
        check=False,
        cwd=cwd or ROOT,
        timeout=timeout,
        env=env,
    )


@pytest.fixture(scope="session")
def dummy_kind():
    """The test-only simulation kind ``test_dummy`` (tests/support/dummy_kind.py), registered while the
    tests that use it run."""
    from deorbit.sims import registry
    from support import dummy_kind as dummy

    previous = registry.register_kind(dummy.KIND, replace=True)
    yield dummy.KIND
    if previous is None:
        registry.unregister_kind(dummy.NAME)
    else:
        registry.register_kind(previous, replace=True)
