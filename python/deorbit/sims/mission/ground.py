"""``deorbit mission --ground``: the mission against a Yamcs ground station started with ``deorbit ground up``.

The spacecraft's radio is :class:`deorbit.fsw.udp_link.SpacecraftLink` (its own thread): housekeeping of the
simulated spacecraft goes to Yamcs over UDP every ``ground.hk_period_s`` of wall time, telecommands released in
Yamcs arrive on the telecommand port and go to the router of the flight software as booted at that moment (it
changes at every reset). The router and the state machine are used from two threads here, so each use holds the
simulation's lock; the simulation loop holds it while the software steps. Mission time is slowed to at most
``ground.time_scale`` mission seconds per wall-clock second, so that an operator can follow and command it.
"""

from __future__ import annotations

import threading
import time
from dataclasses import dataclass, field
from typing import Any

from deorbit.sims.mission.scenario import MissionScenario


class LockedRouter:
    """What :class:`~deorbit.fsw.udp_link.SpacecraftLink` needs of a router, forwarded under the simulation's
    lock to the router of the software running now."""

    def __init__(self, sim: Any) -> None:
        self.sim = sim

    @property
    def _router(self) -> Any:
        return self.sim.supervisor.software.router

    def handle(self, raw: bytes) -> list[bytes]:
        """The router's reply; the command and its outcome are counted and logged (events.jsonl,
        ``source: "simulator"``, kind ``ground_telecommand``) as the simulator's ground side saw them."""
        with self.sim.lock:
            replies = self._router.handle(raw)
            what, outcome = self.sim.ground.from_ground(raw, replies)
            self.sim._sim_event(self.sim.clock.now_s, "ground_telecommand", what, outcome)
            return replies

    def errors_sample(self) -> Any:
        with self.sim.lock:
            return self._router.errors_sample()

    def link_sample(self) -> Any:
        with self.sim.lock:
            return self._router.link_sample()

    @property
    def tm(self) -> Any:
        return self._router.tm

    def clock(self) -> float:
        return self.sim.unix_now()


SLICE_S = 0.05
"""The longest sleep of :class:`Pacer` between two looks at Ctrl-C."""


class Pacer:
    """``pace(t_s, dt_s)`` for :meth:`MissionSimulation.run`: each step of ``dt_s`` mission seconds takes at
    least ``dt_s / time_scale`` seconds of wall time. A step that took longer (a busy machine, a computation) is
    not made up by running the next ones faster: the mission never goes faster than ``time_scale``, so that a
    command sent from the ground after a slow stretch still finds the mission where the operator saw it."""

    def __init__(self, time_scale: float, clock: Any = time.monotonic, sleep: Any = time.sleep) -> None:
        self.time_scale = time_scale
        self.clock = clock
        self.sleep = sleep
        self.last = clock()

    def __call__(self, t_s: float, dt_s: float, interrupted: Any = None) -> None:
        """Waits out the step; with ``interrupted`` (a callable), in slices of at most ``SLICE_S``, returning
        as soon as it says so (Ctrl-C ends a long wait at once)."""
        until = self.last + dt_s / self.time_scale
        while (wait := until - self.clock()) > 0.0:
            if interrupted is not None and interrupted():
                break
            self.sleep(wait if interrupted is None else min(wait, SLICE_S))
        self.last = self.clock()


@dataclass
class GroundSession:
    scn: MissionScenario
    url: str
    tm_port: int
    tc_port: int
    link: Any = None
    stats: dict[str, Any] = field(default_factory=dict)

    @classmethod
    def from_args(cls, scn: MissionScenario, url: str | None = None, tm_port: int | None = None,
                  tc_port: int | None = None) -> GroundSession:
        """Checks that a Yamcs answers at ``url`` and that its archive holds no other run (before anything is
        computed)."""
        from deorbit.errors import InputError
        from deorbit.ground import ports
        from deorbit.ground.yamcs import GroundStationError, YamcsOperator
        from deorbit.ground.yamcs_mdb import RUN_ID

        url = url or f"http://127.0.0.1:{ports.DEFAULT_HTTP_PORT}/"
        try:
            state = YamcsOperator(url).instance_state()
        except GroundStationError as exc:
            raise InputError(f"--ground: {exc}; start the ground station first with `deorbit ground up`") from None
        if state.upper() != "RUNNING":
            raise InputError(f"--ground: the Yamcs instance at {url} is {state or 'not running'}")
        try:
            earlier = YamcsOperator(url).parameter_history(RUN_ID, limit=1)
        except GroundStationError as exc:
            raise InputError(f"--ground: {exc}") from None
        if earlier:  # one run per archive: reports, request ids and on-board times of two runs would mix
            raise InputError(f"--ground: the Yamcs archive at {url} already holds the telemetry of run "
                             f"{earlier[0]['value']}; every run gets its own archive: stop `deorbit ground up` "
                             "(Ctrl-C) and start it again (its archive is temporary unless --data-dir names one)")
        if scn.ground.key_file is None and scn.ground.key_hex is None:
            import warnings

            warnings.warn("the scenario names no [ground] key_file: it flies with a random key, so telecommands "
                          "from Yamcs will be refused (BAD_MAC); see scenarios/d3/mission.toml", stacklevel=2)
        return cls(scn, url, tm_port or ports.DEFAULT_TM_PORT, tc_port or ports.DEFAULT_TC_PORT)

    def run(self, sim: Any) -> Any:
        from deorbit.fsw.udp_link import SpacecraftLink

        sim.lock = threading.RLock()

        def housekeeping() -> list[Any]:
            with sim.lock:
                return sim.housekeeping()

        g = self.scn.ground
        self.link = SpacecraftLink(LockedRouter(sim), self.tm_port, tc_port=self.tc_port, housekeeping=housekeeping,
                                   hk_period_s=g.hk_period_s)
        with self.link:
            result = sim.run(pace=Pacer(g.time_scale))
            if not result.summary["interrupted"]:  # after Ctrl-C, stop at once
                time.sleep(2.0 * g.hk_period_s)  # the last housekeeping round goes out
        result.summary["ground"] = {"url": self.url, "tm_port": self.tm_port, "tc_port": self.tc_port,
                                    "time_scale": g.time_scale, "telecommands_from_yamcs": sim.ground.from_yamcs,
                                    "outcomes": dict(sorted(sim.ground.ground_outcomes.items())),
                                    "run_id": sim.run_id, "telemetry_packets_sent": self.link.sent_count}
        self.link = None  # it holds the simulation (whose core objects belong to this thread)
        sim.lock = None
        return result
