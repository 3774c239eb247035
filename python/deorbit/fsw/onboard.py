"""The flight software as booted: the ConOps state machine and the telecommand router built together.

:meth:`FlightSoftware.boot` is what a (re)start runs, and what a :class:`~deorbit.fsw.watchdog.Supervisor`
calls after a reset: it boots :class:`~deorbit.fsw.conops.ConopsMachine` from the retained state, then
builds the :class:`~deorbit.fsw.router.Router` from the same record, with

* the anti-replay state restored (``replay_last_accepted``, one counter per telecommand source, and
  ``replay_window``), so a telecommand captured before the reset and replayed after it is refused with
  ``SEQUENCE_NOT_NEWER``;
* every newly committed sequence number written back to the retained state before the command runs
  (:meth:`ConopsMachine.record_sequence`);
* the machine's mode gate (:meth:`ConopsMachine.command_refusal`, the data of ``COMMAND_RULES``);
* every accepted telecommand reported to the machine as uplink contact (:meth:`ConopsMachine.uplink_contact`),
  whichever module handles it (telemetry requests, space weather and gain uploads included): the
  uplink-loss timer watches the link, not the commands that reach the state machine. A refused packet
  (bad MAC, replay, malformed, not allowed in the mode) does not count.

The router itself stays independent of the state machine: it only sees the callables.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping

from deorbit.fsw.auth import DEFAULT_WINDOW
from deorbit.fsw.commands import ChangeMode, Command, SetDeorbitTarget
from deorbit.fsw.conops import ConopsConfig, ConopsMachine, Services
from deorbit.fsw.hardware import CommandKind, GroundCommand, Hardware, RetainedStore
from deorbit.fsw.router import Handler, Outcome, Router
from deorbit.fsw.watchdog import EventLog, Heartbeat


class FlightSoftware:
    """One boot of the flight software: ``machine`` (the ConOps) and ``router`` (C&DH) sharing one state."""

    def __init__(self, machine: ConopsMachine, router: Router, now_s: float) -> None:
        self.machine = machine
        self.router = router
        self.now_s = now_s
        """Mission elapsed time of the latest step (the time given to commands executed by the router)."""

    @classmethod
    def boot(cls, hw: Hardware, services: Services, config: ConopsConfig, store: RetainedStore,
             keys: Mapping[int, bytes], now_s: float, reset_cause: str | None = None,
             heartbeat: Heartbeat | None = None, log: EventLog | None = None, *, window: int | None = None,
             handlers: Mapping[type[Command], Handler] | None = None,
             clock: Callable[[], float] = time.time) -> FlightSoftware:
        """Boots the machine (cold start or resume) and builds the router from the retained anti-replay state.

        ``window`` is used only at a cold start (default 64); after a reset the retained window is kept.
        ``handlers`` add or replace command handlers; mode change and de-orbit target act on the machine.
        """
        machine = ConopsMachine.boot(hw, services, config, store, now_s, reset_cause, heartbeat, log)
        state = machine.state
        if state.reset_count == 0:  # cold start: no retained record, the window is configuration
            state.replay_window = DEFAULT_WINDOW if window is None else window
            for source, last in machine.replay_counters().items():
                machine.record_sequence(source, last)
        router = Router(keys, window=state.replay_window, last_accepted=machine.replay_counters(), clock=clock,
                        mode_gate=machine.command_refusal, on_sequence_committed=machine.record_sequence)
        software = cls(machine, router, now_s)
        router.on_accepted = software._uplink_contact
        router.register(ChangeMode, software._change_mode)
        router.register(SetDeorbitTarget, software._set_target)
        for command_type, handler in (handlers or {}).items():
            router.register(command_type, handler)
        return software

    # -- what the supervisor needs ---------------------------------------------------------------------

    def step(self, now_s: float) -> None:
        self.now_s = now_s
        self.machine.step(now_s)

    def active_modules(self) -> frozenset[str]:
        return self.machine.active_modules()

    def handle(self, raw: bytes) -> list[bytes]:
        """One received telecommand packet in, the telemetry to send out (never raises)."""
        return self.router.handle(raw)

    # -- the built-in handlers -------------------------------------------------------------------------

    def _uplink_contact(self, command_type: type[Command]) -> None:
        self.machine.uplink_contact(self.now_s, command_type.__name__)

    def _change_mode(self, command: Command) -> Outcome | None:
        assert isinstance(command, ChangeMode)
        self.machine.ground_command(self.now_s, GroundCommand(CommandKind.SET_OPERATING_MODE,
                                                              {"mode": command.mode.name}))
        return None

    def _set_target(self, command: Command) -> Outcome | None:
        assert isinstance(command, SetDeorbitTarget)
        self.machine.ground_command(self.now_s, GroundCommand(
            CommandKind.SET_TARGET, {"latitude_deg": command.latitude_deg, "longitude_deg": command.longitude_deg}))
        return None
