"""The flight software's GNC services for the mission (:class:`deorbit.fsw.conops.Services`): onboard guidance
generation, guidance tracking and the detumble law, each a thin adapter over the core's P2 guidance, EKF + LQR
tracker and B-dot (``deorbit._native``).

Profiles are kept by the id the state machine assigns (as they would be in flash: they survive a reset); the
tracker's filter and the B-dot memory are volatile (:meth:`on_reset`). With a boom excluded after a fault, the
guidance and the tracker use the C_b range the healthy booms can still reach, and the tracker's C_b is spread
over the healthy booms (the excluded ones stay where they stopped).
"""

from __future__ import annotations

import copy
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

from deorbit.fsw.deployer import EXCLUDING
from deorbit.fsw.hardware import (
    BOOM_COUNT,
    BoomDeployers,
    GuidanceRequest,
    GuidanceResult,
    Vector3,
)


@dataclass
class GuidanceRecord:
    profile_id: int
    guidance: Any
    """``_native.MissionGuidance``."""
    info: dict[str, Any]
    config: dict[str, Any]
    """The P2 configuration it was generated with (the effective device after a boom fault)."""
    kept_from: int | None = None
    """Set when a refresh kept the previous profile (too little lifetime left to generate)."""


@dataclass
class BoomMap:
    """The core's C_b map of the four booms, made linear in the mean length: C_b = c0 + c1 mean(L)."""

    c0: float
    c1: float
    length_max_m: float

    @classmethod
    def of(cls, device: dict[str, Any]) -> BoomMap:
        from deorbit import _native

        lmax = float(device["boom_length_max_m"])
        c0 = _native.cb_from_boom_lengths_m2_kg([0.0] * BOOM_COUNT, device)
        c1 = (_native.cb_from_boom_lengths_m2_kg([lmax] * BOOM_COUNT, device) - c0) / lmax
        return cls(c0, c1, lmax)

    def mean_length_m(self, cb_m2_kg: float) -> float:
        return min(max((cb_m2_kg - self.c0) / self.c1, 0.0), self.length_max_m)


def effective_device(device: dict[str, Any], excluded: dict[int, float]) -> dict[str, Any]:
    """The device as the healthy booms see it: the excluded booms' area (at the length they stopped at) is
    part of the bus, the healthy booms carry their share of the device area (``excluded``: boom -> length)."""
    if not excluded:
        return dict(device)
    d = dict(device)
    lmax, area = float(device["boom_length_max_m"]), float(device["device_area_m2"])
    stuck = sum(min(max(length, 0.0), lmax) for length in excluded.values())
    d["bus_area_m2"] = float(device["bus_area_m2"]) + area * stuck / (BOOM_COUNT * lmax)
    d["device_area_m2"] = area * (BOOM_COUNT - len(excluded)) / BOOM_COUNT
    return d


class GenerationInterrupted(KeyboardInterrupt):
    """A guidance generation stopped by Ctrl-C (not a failed attempt: the flight software never sees it; the
    mission's run ends before the step under way)."""


@dataclass
class MissionGnc:
    """Guidance, tracking and detumble for one mission (one object, the three service roles)."""

    config: dict[str, Any]
    """The P2 core configuration (mission epoch, truth, navigation, tracking, device, ...)."""
    booms: Callable[[], BoomDeployers]
    """The deployers as the software sees them (status: reported lengths and fault flags)."""
    bdot_gain: float
    bdot_period_s: float
    max_dipole_A_m2: float
    gps_fix: Callable[[], Any]
    """The GPS as the software reads it (a :class:`~deorbit.fsw.hardware.GpsFix` or None)."""
    profiles: dict[int, GuidanceRecord] = field(default_factory=dict)
    tracker: Any = None
    tracked: GuidanceRecord | None = None
    last_command: dict[str, Any] = field(default_factory=dict)
    _bdot: Any = None
    _prev_lengths: list[float] | None = None
    generations: int = 0
    kept: int = 0
    guidance_compute_s: float = 0.0
    interrupted: Callable[[], bool] | None = None
    """True once Ctrl-C was pressed (set by the mission's run): a guidance generation under way then stops."""

    def __post_init__(self) -> None:
        self.full_map = BoomMap.of(self.config["device"])
        self.on_reset()

    # -- shared ----------------------------------------------------------------------------------------

    def on_reset(self) -> None:
        """A processor reset: the filter and the B-dot memory are lost (the profiles are in flash)."""
        from deorbit import _native

        self.tracker, self.tracked, self._prev_lengths = None, None, None
        gain = self._bdot.gain if self._bdot is not None else self.bdot_gain
        self._bdot = _native.BDotLaw(gain, self.bdot_period_s, self.max_dipole_A_m2)

    def excluded(self) -> dict[int, float]:
        out = {}
        for i in range(BOOM_COUNT):
            st = self.booms().status(i)
            if st.faults & EXCLUDING:
                out[i] = st.reported_length_m
        return out

    def config_now(self) -> dict[str, Any]:
        cfg = copy.deepcopy(self.config)
        cfg["device"] = effective_device(self.config["device"], self.excluded())
        return cfg

    # -- GuidanceService -------------------------------------------------------------------------------

    def generate(self, request: GuidanceRequest) -> GuidanceResult:
        from deorbit import _native

        if request.fix is None:
            return GuidanceResult(False, "no GPS fix")
        if request.target_latitude_deg is None or request.target_longitude_deg is None:
            return GuidanceResult(False, "no target")
        current = self.profiles.get(max(self.profiles)) if self.profiles else None
        min_left_s = float(self.config["refresh"]["min_lifetime_s"])
        if current is not None and current.info["reentry_s"] - request.met_s < min_left_s \
                and not self.excluded_changed(current):
            self.profiles[request.profile_id] = GuidanceRecord(request.profile_id, current.guidance, current.info,
                                                               current.config, kept_from=current.profile_id)
            self.kept += 1
            return GuidanceResult(True, "kept: less than the refresh minimum lifetime left")
        if len(self.excluded()) == BOOM_COUNT:
            return GuidanceResult(False, "no healthy boom")
        cfg = self.config_now()
        fix = request.fix
        guidance = _native.MissionGuidance(cfg, fix.time_s, fix.r_gcrf_m, fix.v_gcrf_m_s,
                                           request.target_latitude_deg, request.target_longitude_deg,
                                           progress=self._go_on)
        info = guidance.info()
        self.generations += 1
        self.guidance_compute_s += info["compute_s"]
        if not math.isfinite(info["error_m"]):
            return GuidanceResult(False, "guidance has no re-entry point")
        stop_m = float(self.config["guidance"]["stop_error_m"])
        if current is not None and not self.excluded_changed(current) \
                and info["error_m"] > max(stop_m, current.info["error_m"]):
            # a refresh that reaches the target less well than the profile being flown: keep flying that one
            self.profiles[request.profile_id] = GuidanceRecord(request.profile_id, current.guidance, current.info,
                                                               current.config, kept_from=current.profile_id)
            self.kept += 1
            return GuidanceResult(True, f"kept: the new guidance misses by {info['error_m'] / 1e3:.1f} km")
        self.profiles[request.profile_id] = GuidanceRecord(request.profile_id, guidance, info, cfg)
        return GuidanceResult(True, f"error {info['error_m'] / 1e3:.1f} km")

    def _go_on(self, fraction: float) -> None:
        """Called by the core during a generation (seconds of it): after Ctrl-C the generation stops."""
        if self.interrupted is not None and self.interrupted():
            raise GenerationInterrupted

    def excluded_changed(self, record: GuidanceRecord) -> bool:
        return record.config["device"] != effective_device(self.config["device"], self.excluded())

    # -- TrackingService -------------------------------------------------------------------------------

    def start(self, profile_id: int, met_s: float) -> None:
        from deorbit import _native

        record = self.profiles[profile_id]
        carry = self.tracker if self.tracked is not None else None
        self.tracker = _native.MissionTracker(record.config, carry)
        self.tracked = record
        self.map = BoomMap.of(record.config["device"])

    def boom_lengths_m(self, met_s: float) -> Sequence[float]:
        from deorbit import _native

        if self.tracker is None or self.tracked is None:
            raise RuntimeError("tracking not started")
        booms = self.booms()
        reported = [booms.status(i).reported_length_m for i in range(BOOM_COUNT)]
        prev = self._prev_lengths or reported
        lmax = self.config["device"]["boom_length_max_m"]  # (an encoder may read past either end)
        mean = [min(max(0.5 * (a + b), 0.0), lmax) for a, b in zip(prev, reported, strict=True)]
        cb_actual = _native.cb_from_boom_lengths_m2_kg(mean, self.config["device"])
        self._prev_lengths = reported
        fix = self.gps_fix()
        if fix is None:
            raise RuntimeError("no GPS fix for tracking")
        cmd = self.tracker.command(self.tracked.guidance, met_s, fix.r_gcrf_m, fix.v_gcrf_m_s, cb_actual)
        self.last_command = dict(cmd, cb_actual_m2_kg=cb_actual)
        excluded = self.excluded()
        # the effective map of the healthy booms: mean healthy length 0..Lmax spans the reduced C_b range
        healthy_mean = self.map.mean_length_m(cmd["cb_command_m2_kg"])
        return [excluded.get(i, healthy_mean) for i in range(BOOM_COUNT)]

    # -- DetumbleLaw -----------------------------------------------------------------------------------

    def dipole_A_m2(self, field_body_T: Vector3, met_s: float) -> Vector3:
        return self._bdot.dipole(tuple(field_body_T))

    def set_bdot_gain(self, gain: float) -> None:
        self._bdot.gain = gain

    def set_lqr_weights(self, q_diag: Sequence[float], r: float) -> None:
        """UPDATE_LQR_WEIGHTS: the weights of every tracker from now on; the one tracking now is rebuilt with
        them (its filter state carried over), so the gain is recomputed at once. Raises ValueError (the
        previous weights are kept) when the core cannot compute a gain from them."""
        from deorbit import _native

        weights = {"q_diag": [float(q) for q in q_diag], "r": float(r)}
        if self.tracker is not None and self.tracked is not None:
            config = copy.deepcopy(self.tracked.config)
            config["tracking"].update(weights)
            self.tracker = _native.MissionTracker(config, self.tracker)  # raises before anything changes
            self.tracked.config["tracking"].update(weights)
        self.config["tracking"].update(weights)
        for record in self.profiles.values():
            record.config["tracking"].update(weights)
