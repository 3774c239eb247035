"""Housekeeping telemetry sets (TM[3,25] source data), one frozen dataclass per set.

Source data of every TM[3,25] is ``set_id u16 | set fields``; the sample time is the CDS time field of
the PUS secondary header (one packet per sample, so "multiple points in time" are several packets).
Fixed sets are described by ``FIELDS`` = (name, struct code, count); the layout is the fields in that
order, big-endian, with no padding. The items are those of the D3 mission paper's telemetry list
(Omar & Bevilacqua 2019, §5).
"""

from __future__ import annotations

import struct
from dataclasses import astuple, dataclass, fields
from typing import ClassVar, Self

from deorbit.fsw._codec import ArgumentError, Reader
from deorbit.fsw.ids import ErrorCode, HkSet

NO_SEGMENT = 0xFFFF
"""``active_segment`` value when no guidance segment is active."""
NO_TIME = 0
"""Unix-seconds value meaning "none" (no next switch, no prediction)."""
N_SOLAR_PANELS = 5
"""Four 2U side panels (+x, +y, -x, -y) and the 1U end panel (+z), in that order."""
N_BOOMS = 4
MAX_ERROR_ENTRIES = 255


@dataclass(frozen=True)
class HkSetBase:
    """Fixed-layout housekeeping set; subclasses define SET_ID and FIELDS."""

    SET_ID: ClassVar[HkSet]
    FIELDS: ClassVar[tuple[tuple[str, str, int], ...]]

    @classmethod
    def _format(cls) -> str:
        return "!" + "".join(f"{count}{code}" for _, code, count in cls.FIELDS)

    def pack(self) -> bytes:
        flat: list = []
        for (name, _code, count), value in zip(self.FIELDS, astuple(self), strict=True):
            if count == 1:
                flat.append(value)
            else:
                if len(value) != count:
                    raise ValueError(f"{name} needs {count} values, got {len(value)}")
                flat.extend(value)
        return struct.pack(self._format(), *flat)

    @classmethod
    def unpack(cls, data: bytes) -> Self:
        r = Reader(data, f"housekeeping set {cls.SET_ID.name.lower()}")
        values = r.take(cls._format())
        r.finish()
        out, i = [], 0
        for _name, _code, count in cls.FIELDS:
            out.append(values[i] if count == 1 else tuple(values[i:i + count]))
            i += count
        return cls(*out)


@dataclass(frozen=True)
class PowerHk(HkSetBase):
    SET_ID = HkSet.POWER
    FIELDS = (("battery_voltage_V", "f", 1), ("solar_panel_voltage_V", "f", N_SOLAR_PANELS),
              ("battery_charge_percent", "f", 1))
    battery_voltage_V: float
    solar_panel_voltage_V: tuple[float, ...]
    battery_charge_percent: float


@dataclass(frozen=True)
class DeployerHk(HkSetBase):
    """Boom deployment levels and motor usage (on-time since launch, s; running bits, bit i = boom i)."""

    SET_ID = HkSet.DEPLOYER
    FIELDS = (("boom_length_m", "f", N_BOOMS), ("motor_on_time_s", "I", N_BOOMS),
              ("encoder_counts", "i", N_BOOMS), ("motor_running_mask", "B", 1))
    boom_length_m: tuple[float, ...]
    motor_on_time_s: tuple[int, ...]
    encoder_counts: tuple[int, ...]
    motor_running_mask: int


@dataclass(frozen=True)
class AdcsHk(HkSetBase):
    """Magnetometer and gyro readings (body frame) and magnetorquer usage (on-time per axis, s)."""

    SET_ID = HkSet.ADCS
    FIELDS = (("magnetometer_body_nT", "f", 3), ("angular_rate_body_deg_s", "f", 3),
              ("torquer_dipole_body_A_m2", "f", 3), ("torquer_on_time_s", "I", 3))
    magnetometer_body_nT: tuple[float, ...]
    angular_rate_body_deg_s: tuple[float, ...]
    torquer_dipole_body_A_m2: tuple[float, ...]
    torquer_on_time_s: tuple[int, ...]


@dataclass(frozen=True)
class NavigationHk(HkSetBase):
    """GPS fix flag, satellites used, and the navigation filter's position/velocity estimate (ITRF)."""

    SET_ID = HkSet.NAVIGATION
    FIELDS = (("gps_fix", "B", 1), ("gps_satellites", "B", 1), ("position_itrf_m", "d", 3),
              ("velocity_itrf_m_s", "d", 3))
    gps_fix: int
    gps_satellites: int
    position_itrf_m: tuple[float, ...]
    velocity_itrf_m_s: tuple[float, ...]


@dataclass(frozen=True)
class GuidanceHk(HkSetBase):
    """Compact summary of the guidance being tracked (angles geodetic, deg; times Unix UTC s)."""

    SET_ID = HkSet.GUIDANCE
    FIELDS = (("mode", "B", 1), ("segment_count", "H", 1), ("active_segment", "H", 1),
              ("next_switch_unix_s", "I", 1), ("next_cb_m2_kg", "f", 1), ("target_latitude_deg", "f", 1),
              ("target_longitude_deg", "f", 1), ("predicted_reentry_latitude_deg", "f", 1),
              ("predicted_reentry_longitude_deg", "f", 1), ("predicted_reentry_unix_s", "I", 1))
    mode: int
    segment_count: int
    active_segment: int
    next_switch_unix_s: int
    next_cb_m2_kg: float
    target_latitude_deg: float
    target_longitude_deg: float
    predicted_reentry_latitude_deg: float
    predicted_reentry_longitude_deg: float
    predicted_reentry_unix_s: int


@dataclass(frozen=True)
class LinkHk(HkSetBase):
    """The telecommand link as the router sees it: the last accepted anti-replay sequence number of each
    source (:data:`deorbit.fsw.ids.SOURCES`), the commands accepted and refused since boot, and the id of
    the simulated run (0 when none; tells the runs of one ground archive apart)."""

    SET_ID = HkSet.LINK
    FIELDS = (("last_sequence_ground", "I", 1), ("last_sequence_schedule", "I", 1), ("commands_accepted", "I", 1),
              ("commands_refused", "I", 1), ("run_id", "I", 1))
    last_sequence_ground: int
    last_sequence_schedule: int
    commands_accepted: int
    commands_refused: int
    run_id: int


@dataclass(frozen=True)
class ErrorsHk:
    """Active error codes and refused-command counters by reason.

    Layout: ``n u8 | n x code u16 | m u8 | m x (code u16 | count u32)``.
    """

    SET_ID: ClassVar[HkSet] = HkSet.ERRORS
    active_codes: tuple[int, ...]
    refused_counts: tuple[tuple[int, int], ...]

    def pack(self) -> bytes:
        if len(self.active_codes) > MAX_ERROR_ENTRIES or len(self.refused_counts) > MAX_ERROR_ENTRIES:
            raise ValueError(f"at most {MAX_ERROR_ENTRIES} entries per list")
        out = bytearray(struct.pack("!B", len(self.active_codes)))
        for code in self.active_codes:
            out += struct.pack("!H", code)
        out += struct.pack("!B", len(self.refused_counts))
        for code, count in self.refused_counts:
            out += struct.pack("!HI", code, count)
        return bytes(out)

    @classmethod
    def unpack(cls, data: bytes) -> Self:
        r = Reader(data, "housekeeping set errors")
        (n,) = r.take("!B")
        active = tuple(r.take("!H")[0] for _ in range(n))
        (m,) = r.take("!B")
        counts = tuple(r.take("!HI") for _ in range(m))
        r.finish()
        return cls(active, counts)

    def count_for(self, code: ErrorCode) -> int:
        return dict(self.refused_counts).get(int(code), 0)


HkSample = PowerHk | DeployerHk | AdcsHk | NavigationHk | GuidanceHk | ErrorsHk | LinkHk
SET_TYPES: dict[HkSet, type] = {t.SET_ID: t for t in (PowerHk, DeployerHk, AdcsHk, NavigationHk, ErrorsHk,
                                                     GuidanceHk, LinkHk)}
ROUTER_SETS = frozenset({HkSet.ERRORS, HkSet.LINK})
"""Sets the router fills itself (the rest come from the spacecraft's devices)."""


def pack_hk(sample: HkSample) -> bytes:
    """TM[3,25] source data: set id then the set's fields."""
    return struct.pack("!H", int(sample.SET_ID)) + sample.pack()


def unpack_hk(source_data: bytes) -> HkSample:
    """Inverse of :func:`pack_hk`; raises :class:`ArgumentError` (malformed) on bad data."""
    r = Reader(source_data[:2], "housekeeping set id")
    (set_id,) = r.take("!H")
    try:
        set_type = SET_TYPES[HkSet(set_id)]
    except ValueError:
        raise ArgumentError("set_id", "a known housekeeping set", set_id, ErrorCode.MALFORMED_ARGUMENTS) from None
    return set_type.unpack(source_data[2:])


def field_names(sample_type: type) -> list[str]:
    return [f.name for f in fields(sample_type)]
