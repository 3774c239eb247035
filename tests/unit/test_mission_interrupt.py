"""Ctrl-C during the mission's long core calls: a guidance generation stops at once (the core asks its
progress callback, which raises after Ctrl-C), and the run then ends before the step under way, with what was
simulated kept and ``interrupted: true`` (the loop's own Ctrl-C handling is in tests/unit/test_mission.py)."""

from __future__ import annotations

import math
import os
import signal
import time

import pytest

pytest.importorskip("deorbit._native")

from deorbit.sims.mission.services import GenerationInterrupted, MissionGnc
from deorbit.sims.mission.sim import MissionSimulation
from test_mission import DAY_S, EARLY, early


class Stop(Exception):
    pass


def test_a_generation_stops_at_the_first_call_of_its_progress():
    from deorbit import _native
    from deorbit.sims.p2.config import core_config

    sim = MissionSimulation(early())
    r_m = 6378137.0 + 300.0e3
    v_m_s = math.sqrt(3.986004418e14 / r_m)
    calls = []

    def stop(fraction: float) -> None:
        calls.append(fraction)
        raise Stop

    with pytest.raises(Stop):
        _native.MissionGuidance(core_config(sim.scn.p2(), None), 0.0, (r_m, 0.0, 0.0), (0.0, v_m_s, 0.0),
                                30.0, 45.0, progress=stop)
    assert len(calls) == 1


def test_the_services_stop_a_generation_only_after_ctrl_c():
    gnc = MissionGnc.__new__(MissionGnc)  # the check alone: no configuration needed
    gnc.interrupted = None
    gnc._go_on(0.5)
    gnc.interrupted = lambda: False
    gnc._go_on(0.5)
    gnc.interrupted = lambda: True
    with pytest.raises(GenerationInterrupted):
        gnc._go_on(0.5)
    assert issubclass(GenerationInterrupted, KeyboardInterrupt)  # past the software's `except Exception`


def test_ctrl_c_during_a_generation_ends_the_run_before_that_step(monkeypatch):
    """The generation is stood in for by a step that sees Ctrl-C and raises as the core's callback does."""
    steps = {"n": 0}
    real_step = MissionSimulation._fsw_step

    def step(self, t: float) -> None:
        steps["n"] += 1
        if steps["n"] == 50:
            os.kill(os.getpid(), signal.SIGINT)  # the run's handler notes it (a first Ctrl-C does not raise)
            deadline = time.monotonic() + 5.0
            while not self.gnc.interrupted() and time.monotonic() < deadline:
                time.sleep(0.001)
            self.gnc._go_on(0.3)
        real_step(self, t)

    monkeypatch.setattr(MissionSimulation, "_fsw_step", step)
    sim = MissionSimulation(early())
    res = sim.run()
    s = res.summary
    assert s["interrupted"] is True and 0.0 < s["mission_elapsed_days"] < EARLY["mission"]["max_days"]
    assert len({len(v) for v in res.rows.values()}) == 1  # every column has every row
    assert res.rows["t_s"][-1] == pytest.approx(s["mission_elapsed_days"] * DAY_S)
    assert sim.gnc.interrupted is None and signal.getsignal(signal.SIGINT) is signal.default_int_handler
