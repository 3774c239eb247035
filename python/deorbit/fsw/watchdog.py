"""Heartbeat watchdog, retained state across resets, and the reset-loop guard (D3 paper §7, Table 3 "SEU").

The paper's C&DH module pulses a hardware watchdog that resets the processor when the pulses stop; a radio
DTMF line can force the same reset from the ground. We model one level of it in software: every module of
the flight software that is active in the current phase must send a heartbeat before its deadline; a
module that misses it causes a (simulated) reset. The software then restarts from the retained-state record
(the mode, boom commands, guidance profile id, counters, the telecommand anti-replay state), which the state
machine saves atomically on every event and on every accepted sequence number, so it resumes where it was
instead of starting the concept of operations again, and a telecommand captured before a reset cannot be
replayed after it.

Stdlib only. :class:`Supervisor` is generic: it restarts whatever its ``start`` callable builds, so this
module does not import the state machine.
"""

from __future__ import annotations

import dataclasses
import json
import os
import tempfile
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Protocol

from deorbit.fsw.auth import DEFAULT_WINDOW

RECORD_VERSION = 3
"""Layout version of the retained-state record (bumped when a field changes meaning or is added;
2: the anti-replay fields; 3: one anti-replay counter per telecommand source).
:meth:`RetainedState.from_record` refuses a record of any other version."""

DEFAULT_DEADLINES_S: dict[str, float] = {
    "cdh": 120.0,  # command & data handling: the main loop itself
    "comms": 300.0,  # beacon, downlink, uplink polling
    "attitude": 120.0,  # detumble (B-dot) and torquer control
    "deployer": 120.0,  # boom deployer control
    "guidance": 1800.0,  # onboard guidance generation may compute for many minutes
    "tracking": 300.0,  # guidance tracking
}
"""Heartbeat deadline of each flight-software module (s); our choice, a few loop periods each."""


@dataclass
class RetainedState:
    """Everything the software needs to continue after a reset (saved on every event).

    Enum-valued fields hold the enum *names* (``phase="DETUMBLE"``) so the record is plain JSON.
    """

    phase: str = "DEPLOYED"
    phase_entered_s: float = 0.0
    resume_phase: str | None = None
    """The phase SAFE interrupted (where SAFE returns to)."""
    safe_reason: str | None = None
    operating_mode: str = "NORMAL"
    power_on_s: float | None = None
    antenna_attempts: int = 0
    last_antenna_try_s: float | None = None
    boom_commanded_m: list[float] = field(default_factory=lambda: [0.0] * 4)
    boom_faults: list[int] = field(default_factory=lambda: [0] * 4)
    """Latched :class:`~deorbit.fsw.hardware.BoomFault` flags per boom."""
    boom_excluded: list[bool] = field(default_factory=lambda: [False] * 4)
    booms_at_length_s: float | None = None
    guidance_profile_id: int = 0
    """Id of the guidance being tracked (0: none yet); ids are assigned by the state machine."""
    profile_seq: int = 0
    """Last guidance profile id handed out (ids are never reused, even after a failed generation)."""
    guidance_attempts: int = 0
    next_guidance_try_s: float | None = None
    last_guidance_s: float | None = None
    next_refresh_s: float | None = None
    refresh_requested: bool = False
    target_latitude_deg: float | None = None
    target_longitude_deg: float | None = None
    shedding: bool = False
    last_uplink_s: float | None = None
    uplink_lost: bool = False
    event_seq: int = 0
    beacon_seq: int = 0
    fault_counts: dict[str, int] = field(default_factory=dict)
    reset_count: int = 0
    reset_times_s: list[float] = field(default_factory=list)
    replay_last_accepted: dict[str, int] = field(default_factory=dict)
    """Last telecommand sequence number the router committed, by source name (``deorbit.fsw.ids.SOURCES``;
    anti-replay; saved before the command runs; a source absent has accepted nothing yet)."""
    replay_window: int = DEFAULT_WINDOW
    """Width of the anti-replay acceptance window the router was built with."""
    version: int = RECORD_VERSION

    def to_record(self) -> dict[str, object]:
        """A JSON-ready copy (every field is a scalar or a flat list/dict of scalars; copied one level)."""
        out: dict[str, object] = {}
        for name in _RETAINED_FIELDS:
            value = getattr(self, name)
            out[name] = list(value) if isinstance(value, list) else dict(value) if isinstance(value, dict) else value
        return out

    @classmethod
    def from_record(cls, record: Mapping[str, object]) -> RetainedState:
        """Rebuilds the state from a saved record; unknown keys are ignored, missing ones take defaults."""
        if record.get("version") != RECORD_VERSION:
            raise ValueError(f"retained-state record version {record.get('version')!r}, expected {RECORD_VERSION}")
        return cls(**{k: v for k, v in record.items() if k in _RETAINED_FIELDS})  # type: ignore[arg-type]


@dataclass(frozen=True)
class Event:
    """One structured log entry: a transition (``source`` → ``target``), fault, command, reset, load change."""

    seq: int
    time_s: float
    kind: str
    source: str | None
    target: str | None
    cause: str
    detail: str = ""

    def to_dict(self) -> dict[str, object]:
        return {"seq": self.seq, "time_s": self.time_s, "kind": self.kind, "from": self.source,
                "to": self.target, "cause": self.cause, "detail": self.detail}


@dataclass
class EventLog:
    """The structured event log; kept by the caller so that it spans resets (like a log file in flash)."""

    events: list[Event] = field(default_factory=list)

    def transitions(self) -> list[Event]:
        return [e for e in self.events if e.kind == "transition"]

    def to_jsonl(self) -> str:
        return "".join(json.dumps(e.to_dict(), sort_keys=True) + "\n" for e in self.events)

    def write_jsonl(self, path: str | Path) -> None:
        Path(path).write_text(self.to_jsonl(), encoding="utf-8")


_RETAINED_FIELDS = tuple(f.name for f in dataclasses.fields(RetainedState))


class MemoryStore:
    """In-memory retained storage (for tests and simulations); keeps the JSON text, as flash would."""

    def __init__(self) -> None:
        self._text: str | None = None
        self.saves = 0

    def save(self, record: Mapping[str, object]) -> None:
        self._text = json.dumps(record, sort_keys=True)
        self.saves += 1

    def load(self) -> dict[str, object] | None:
        return None if self._text is None else json.loads(self._text)


class FileStore:
    """Retained storage in one JSON file, replaced atomically (temporary file, fsync, ``os.replace``)."""

    def __init__(self, path: str | os.PathLike[str]) -> None:
        self.path = Path(path)

    def save(self, record: Mapping[str, object]) -> None:
        self.path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp_name = tempfile.mkstemp(prefix=self.path.name + ".", suffix=".tmp", dir=self.path.parent)
        try:
            with os.fdopen(fd, "w", encoding="utf-8") as fh:
                json.dump(record, fh, sort_keys=True)
                fh.flush()
                os.fsync(fh.fileno())
            os.replace(tmp_name, self.path)
        except BaseException:
            Path(tmp_name).unlink(missing_ok=True)
            raise

    def load(self) -> dict[str, object] | None:
        """The saved record; None when there is none or it cannot be read (then the software cold-starts)."""
        try:
            text = self.path.read_text(encoding="utf-8")
            record = json.loads(text)
        except (FileNotFoundError, json.JSONDecodeError, UnicodeDecodeError):
            return None
        return record if isinstance(record, dict) else None


def reset_loop_tripped(reset_times_s: Iterable[float], now_s: float, max_resets: int, window_s: float) -> bool:
    """True when more than ``max_resets`` resets happened within the last ``window_s`` (inclusive)."""
    return sum(1 for t in reset_times_s if now_s - t <= window_s) > max_resets


class Watchdog:
    """Per-module heartbeat deadlines; only the modules active in the current phase are supervised."""

    def __init__(self, deadlines_s: Mapping[str, float] | None = None) -> None:
        self.deadlines_s = dict(DEFAULT_DEADLINES_S if deadlines_s is None else deadlines_s)
        self._last_beat_s: dict[str, float] = {}

    def heartbeat(self, module: str, now_s: float) -> None:
        if module not in self.deadlines_s:
            raise KeyError(f"no heartbeat deadline for module {module!r}")
        if module in self._last_beat_s:
            self._last_beat_s[module] = now_s

    def supervise(self, active: Iterable[str], now_s: float) -> None:
        """Starts supervising newly active modules (counting from ``now_s``) and drops inactive ones."""
        wanted = set(active)
        for module in list(self._last_beat_s):
            if module not in wanted:
                del self._last_beat_s[module]
        for module in sorted(wanted):
            if module not in self.deadlines_s:
                raise KeyError(f"no heartbeat deadline for module {module!r}")
            self._last_beat_s.setdefault(module, now_s)

    def overdue(self, now_s: float) -> list[str]:
        """Modules whose last heartbeat is older than their deadline, in deadline-table order."""
        return [m for m in self.deadlines_s if m in self._last_beat_s
                and now_s - self._last_beat_s[m] > self.deadlines_s[m]]

    def clear(self) -> None:
        self._last_beat_s.clear()


class Supervised(Protocol):
    """What the supervisor needs of the software it restarts (the ConOps state machine)."""

    def step(self, now_s: float) -> None: ...

    def active_modules(self) -> frozenset[str]: ...


Heartbeat = Callable[[str, float], None]
StartFn = Callable[[float, str | None, Heartbeat], Supervised]
"""Builds (boots) the software: ``start(now_s, reset_cause or None at first power-on, heartbeat)``."""


class Supervisor:
    """Steps the software and plays the hardware watchdog: a missed heartbeat restarts it via ``start``.

    ``start`` is expected to resume from the retained state (``ConopsMachine.boot`` does). Heartbeats of a
    module can be suppressed for a while to simulate a lock-up (fault injection).
    """

    def __init__(self, start: StartFn, watchdog: Watchdog | None = None, now_s: float = 0.0) -> None:
        self.watchdog = Watchdog() if watchdog is None else watchdog
        self._start = start
        self._suppressed_until_s: dict[str, float] = {}
        self.resets = 0
        self.software = start(now_s, None, self._heartbeat)

    def _heartbeat(self, module: str, now_s: float) -> None:
        if now_s < self._suppressed_until_s.get(module, float("-inf")):
            return
        self.watchdog.heartbeat(module, now_s)

    def suppress(self, module: str, until_s: float) -> None:
        """Drops the heartbeats of ``module`` until ``until_s`` (a simulated lock-up of that module)."""
        self._suppressed_until_s[module] = until_s

    def step(self, now_s: float) -> None:
        self.software.step(now_s)
        self.watchdog.supervise(self.software.active_modules(), now_s)
        late = self.watchdog.overdue(now_s)
        if late:
            self.reset(now_s, "watchdog: no heartbeat from " + ", ".join(late))

    def reset(self, now_s: float, cause: str) -> None:
        """A processor reset (watchdog expiry or the ground's DTMF reset line): reboot from retained state."""
        self.resets += 1
        self.watchdog.clear()
        self.software = self._start(now_s, cause, self._heartbeat)
