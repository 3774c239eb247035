"""Tracking data: a history of SGP4 element sets of one object, read from TLE / 3LE files or CCSDS OMM
(:mod:`deorbit.lifetime.omm`), and evaluated with the `sgp4` package (Vallado's SGP4, MIT licence).

Every problem in a file is one :class:`TrackingDataError` naming the file and the line: a line of the wrong
length, a checksum error, a line 2 that does not follow its line 1, two objects mixed in one file, epochs out
of time order. What real archives contain is accepted: blank lines and name lines (3LE, with or without the
``0 `` prefix), CRLF line ends, blanks around a line, a UTF-8 byte-order mark; an element set repeated verbatim
is dropped (and counted); a set re-issued with the epoch of the previous one but other elements replaces it
(the later publication supersedes; counted and logged); a whole file in reverse time order (newest first, as
some catalogue queries give it) is read backwards; a set SGP4 rejects at its own epoch (e.g. a decayed orbit
after the last good set) is skipped with the reason logged, unless no set is left.
"""

from __future__ import annotations

import itertools
import logging
import math
import os
import re
from dataclasses import dataclass, field
from datetime import UTC, datetime, timedelta
from pathlib import Path

import numpy as np

from deorbit.errors import InputError
from deorbit.sims.units import DAY_S

MAX_FILE_BYTES = 64 * 1024 * 1024
"""The largest tracking file read (64 MiB ≈ 450 000 element sets): larger is refused before it is read."""
TLE_LINE_CHARS = 69
SGP4_ERRORS = {
    1: "mean eccentricity out of [0, 1)",
    2: "mean motion below zero",
    3: "perturbed eccentricity out of [0, 1]",
    4: "semi-latus rectum below zero",
    5: "the orbit has decayed (radius below one Earth radius)",
    6: "the orbit has decayed",
}
_JD_UNIX = 2440587.5
LOG = logging.getLogger("deorbit.lifetime")
_DAY_S = DAY_S
_UNIX_EPOCH = datetime(1970, 1, 1, tzinfo=UTC)


class TrackingDataError(InputError):
    """A tracking-data file (TLE, 3LE, OMM) that cannot be used; the message names the file and line."""


def utc(value: str | datetime) -> datetime:
    """A timezone-aware UTC datetime from an ISO text (``Z`` or an offset; naive means UTC) or a datetime."""
    if isinstance(value, datetime):
        return value.replace(tzinfo=UTC) if value.tzinfo is None else value.astimezone(UTC)
    text = str(value).strip()
    try:
        parsed = datetime.fromisoformat(text.replace("Z", "+00:00").replace("z", "+00:00"))
    except ValueError:
        leap = _leap_second(text)
        if leap is None:
            raise InputError(f"invalid UTC time {text!r}: expected ISO 8601, e.g. 2023-06-01T12:00:00Z") from None
        return leap
    return parsed.replace(tzinfo=UTC) if parsed.tzinfo is None else parsed.astimezone(UTC)


_LEAP = re.compile(r"^(\d{4}-\d{2}-\d{2}[T ]23:59:)60(\.\d+)?([Zz]|\+00:00)?$")


def _leap_second(text: str) -> datetime | None:
    """A leap second (``23:59:60[.fff]`` UTC on a day the core's leap-second table gives one) as the instant
    that ends it, 00:00:00 of the next day: Python's datetime has no 61st second, and a lifetime is not
    predicted to the second. None for any other text; InputError for a 61st second on a day without one."""
    m = _LEAP.match(text)
    if m is None:
        return None
    from deorbit import _native

    try:
        _native.check_epoch(text)  # the core knows the leap seconds: refuses 23:59:60 on other days
    except Exception:  # noqa: BLE001 (its InputError: not a leap-second day)
        raise InputError(
            f"invalid UTC time {text!r}: {text[:10]} has no leap second (23:59:60 exists only on the days the "
            "leap-second table gives one)"
        ) from None
    return datetime.fromisoformat(m.group(1) + "59+00:00") + timedelta(seconds=1)


def iso(t: datetime) -> str:
    """``2023-06-01T12:00:00.000Z`` (milliseconds)."""
    return t.astimezone(UTC).strftime("%Y-%m-%dT%H:%M:%S.%f")[:-3] + "Z"


def jd_pair(t: datetime) -> tuple[float, float]:
    """Julian date of ``t`` (UTC) split as SGP4 takes it: whole part + .5, and the fraction of the day."""
    days = (t - datetime(1970, 1, 1, tzinfo=UTC)) / timedelta(days=1)
    whole = math.floor(days)
    return _JD_UNIX + whole, days - whole


@dataclass(frozen=True)
class ElementSet:
    """One SGP4 element set: its epoch, the `sgp4` satellite record, and where it came from."""

    epoch_utc: datetime
    satrec: object = field(repr=False)
    object_id: str
    line: int
    name: str | None = None

    @property
    def international_designator(self) -> str | None:
        """COSPAR designator as the RDM spells it (``2022-002CU``) from the TLE's (``22002CU``); None when the
        set has none (an OMM without OBJECT_ID, a blank field)."""
        d = str(getattr(self.satrec, "intldesg", "") or "").strip()
        if len(d) < 6 or not d[:5].isdigit() or not d[5:].isalpha():
            return None
        yy = int(d[:2])
        return f"{1900 + yy if yy >= 57 else 2000 + yy}-{d[2:5]}{d[5:].upper()}"

    @property
    def bstar_per_er(self) -> float:
        return float(self.satrec.bstar)  # type: ignore[attr-defined]

    @property
    def mean_motion_rev_day(self) -> float:
        return float(self.satrec.no_kozai) * 1440.0 / (2.0 * math.pi)  # type: ignore[attr-defined]

    def teme_states(self, t_utc: np.ndarray | list[datetime]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """SGP4 states at the given UTC times: r (N×3, m), v (N×3, m/s) in TEME, and SGP4's error codes."""
        pairs = np.array([jd_pair(t) for t in t_utc], dtype=float).reshape(-1, 2)
        err, r_km, v_km_s = self.satrec.sgp4_array(pairs[:, 0], pairs[:, 1])  # type: ignore[attr-defined]
        return np.asarray(r_km) * 1e3, np.asarray(v_km_s) * 1e3, np.asarray(err)

    def teme_state(self, t_utc: datetime) -> tuple[np.ndarray, np.ndarray]:
        """The SGP4 state at ``t_utc`` (TEME, m and m/s); :class:`TrackingDataError` if SGP4 fails there."""
        r, v, err = self.teme_states([t_utc])
        if err[0] != 0:
            raise TrackingDataError(
                f"{self.where}: SGP4 cannot evaluate this element set at {iso(t_utc)} "
                f"(error {int(err[0])}: {SGP4_ERRORS.get(int(err[0]), 'unknown')})"
            )
        return r[0], v[0]

    @property
    def where(self) -> str:
        return f"element set at line {self.line} (epoch {iso(self.epoch_utc)})"


@dataclass(frozen=True)
class TrackingHistory:
    """The element sets of one object in time order (strictly increasing epochs)."""

    path: str
    object_id: str
    sets: tuple[ElementSet, ...]
    name: str | None = None
    duplicates_dropped: int = 0
    superseded: int = 0
    """Sets replaced by a later publication with the same epoch and other elements."""
    skipped: tuple[tuple[int, str], ...] = ()
    """(line, reason) of the sets SGP4 rejects at their own epoch."""
    reversed_order: bool = False
    """The file listed its sets newest first."""

    def __len__(self) -> int:
        return len(self.sets)

    @property
    def epochs(self) -> list[datetime]:
        return [s.epoch_utc for s in self.sets]

    def up_to(self, at_utc: datetime) -> TrackingHistory:
        """The sets with epoch at or before ``at_utc``; :class:`TrackingDataError` if there is none."""
        kept = tuple(s for s in self.sets if s.epoch_utc <= at_utc)
        if not kept:
            raise TrackingDataError(
                f"{self.path}: no element set at or before {iso(at_utc)} (the first set, line "
                f"{self.sets[0].line}, has epoch {iso(self.sets[0].epoch_utc)})"
            )
        return TrackingHistory(
            self.path,
            self.object_id,
            kept,
            self.name,
            self.duplicates_dropped,
            self.superseded,
            self.skipped,
            self.reversed_order,
        )

    def latest(self) -> ElementSet:
        return self.sets[-1]


def read_text_bounded(path: str | os.PathLike[str], what: str = "--tle") -> str:
    """The file's text, refusing (before reading) a missing file, a non-file, or one above
    :data:`MAX_FILE_BYTES`; the text must be ASCII/UTF-8."""
    p = Path(path)
    try:
        st = p.stat()
    except OSError as exc:
        raise TrackingDataError(f"{what} {str(p)!r}: cannot read it: {exc.strerror or exc}") from None
    if not p.is_file():
        raise TrackingDataError(f"{what} {str(p)!r} is not a file")
    if st.st_size > MAX_FILE_BYTES:
        raise TrackingDataError(
            f"{what} {str(p)!r} has {st.st_size:,} bytes; at most {MAX_FILE_BYTES:,} are read "
            "(split the history or keep the sets the prediction needs)"
        )
    with open(p, "rb") as f:
        raw = f.read(MAX_FILE_BYTES + 1)
    try:
        return raw.decode("utf-8-sig")  # a byte-order mark, if any, is dropped
    except UnicodeDecodeError as exc:
        line = raw[: exc.start].count(b"\n") + 1
        raise TrackingDataError(f"{p}: line {line}: not ASCII/UTF-8 text (byte {exc.start})") from None


# each byte's value in the checksum: a digit its own value, a minus sign 1, anything else 0
_CHECKSUM_VALUE = bytes(
    int(chr(b)) if chr(b).isdigit() else 1 if chr(b) == "-" else 0 for b in range(128)
) + bytes(128)


def tle_checksum(line: str) -> int:
    """The TLE checksum of a line: the sum of its first 68 characters' digits, minus signs counting 1, mod 10."""
    # the characters mapped to their values in C (a 10k-set archive is 20k lines); a character beyond
    # ASCII counts 0 (encoded as "?")
    return sum(line[:68].encode("ascii", "replace").translate(_CHECKSUM_VALUE)) % 10


def _check_line(path: str, number: int, text: str, which: str) -> None:
    if len(text) != TLE_LINE_CHARS:
        raise TrackingDataError(
            f"{path}: line {number}: TLE line {which} must have {TLE_LINE_CHARS} characters, "
            f"this one has {len(text)}"
        )
    last = text[68]
    if not last.isdigit():
        raise TrackingDataError(
            f"{path}: line {number}: the checksum (column 69) must be a digit, got {last!r}"
        )
    if tle_checksum(text) != int(last):
        raise TrackingDataError(
            f"{path}: line {number}: checksum error: column 69 says {last}, the line's characters give "
            f"{tle_checksum(text)}"
        )


class _Rejected(TrackingDataError):
    """An element set SGP4 rejects at its own epoch (skipped by :func:`read_tracking`)."""


_SATREC = None


def _satrec():
    """sgp4's Satrec class (imported on first use)."""
    global _SATREC
    if _SATREC is None:
        from sgp4.api import Satrec

        _SATREC = Satrec
    return _SATREC


def _set_from_lines(path: str, n1: int, l1: str, l2: str, name: str | None) -> ElementSet:
    try:
        sat = _satrec().twoline2rv(l1, l2)
    except (ValueError, IndexError) as exc:
        raise TrackingDataError(f"{path}: line {n1}: not a valid element set ({exc})") from None
    if sat.error != 0:
        raise _Rejected(
            f"{path}: line {n1}: SGP4 rejects this element set "
            f"(error {sat.error}: {SGP4_ERRORS.get(sat.error, 'unknown')})"
        )
    epochdays, inclo = float(sat.epochdays), float(sat.inclo)  # type: ignore[attr-defined]
    fields = (epochdays, sat.bstar, sat.ndot, inclo, sat.nodeo, sat.argpo, sat.mo, sat.no_kozai)  # type: ignore[attr-defined]
    if not all(map(math.isfinite, fields)):
        _name_the_field(path, n1, sat)
    if not 1.0 <= epochdays < 367.0:
        raise TrackingDataError(
            f"{path}: line {n1}: the epoch's day of the year (columns 21-32) must be from 1 to 366.99999999, "
            f"got {l1[20:32].strip()!r}"
        )
    if not 0.0 <= math.degrees(inclo) <= 180.0:
        raise TrackingDataError(
            f"{path}: line {n1 + 1}: the inclination (columns 9-16) must be from 0 to 180 degrees, "
            f"got {l2[8:16].strip()!r}"
        )
    return element_set(sat, l1[2:7].strip(), n1, name)


def _name_the_field(path: str, n1: int, sat: object) -> None:
    """Raises the error naming the first field of ``sat`` that is not a number."""
    for line_no, field_name, cols, value in (
        (n1, "the epoch's day of the year", "21-32", sat.epochdays),  # type: ignore[attr-defined]
        (n1, "B*", "54-61", sat.bstar),  # type: ignore[attr-defined]
        (n1, "the first derivative of the mean motion", "34-43", sat.ndot),  # type: ignore[attr-defined]
        (n1 + 1, "the inclination", "9-16", sat.inclo),  # type: ignore[attr-defined]
        (n1 + 1, "the right ascension of the node", "18-25", sat.nodeo),  # type: ignore[attr-defined]
        (n1 + 1, "the argument of perigee", "35-42", sat.argpo),  # type: ignore[attr-defined]
        (n1 + 1, "the mean anomaly", "44-51", sat.mo),  # type: ignore[attr-defined]
        (n1 + 1, "the mean motion", "53-63", sat.no_kozai),  # type: ignore[attr-defined]
    ):
        if not math.isfinite(float(value)):
            raise TrackingDataError(f"{path}: line {line_no}: {field_name} (columns {cols}) is not a number")


def element_set(sat: object, object_id: str, line: int, name: str | None) -> ElementSet:
    """An :class:`ElementSet` of an initialised `sgp4` record (epoch rounded to the microsecond)."""
    jd = float(sat.jdsatepoch) - _JD_UNIX  # type: ignore[attr-defined]
    days = jd + float(sat.jdsatepochF)  # type: ignore[attr-defined]
    epoch = _UNIX_EPOCH + timedelta(microseconds=round(days * _DAY_S * 1e6))
    return ElementSet(epoch, sat, object_id, line, name)


def parse_tle_text(
    text: str, path: str, skipped: list[tuple[int, str]] | None = None
) -> list[tuple[str, ElementSet, str]]:
    """The element sets of a TLE/3LE text, each with its two lines joined (to spot verbatim repeats). A set
    SGP4 rejects is an error, or, when ``skipped`` is a list, appended to it as (line, message) and left out."""
    out: list[tuple[str, ElementSet, str]] = []
    lines = text.splitlines()  # \n, \r\n and \r alike
    name: tuple[int, str] | None = None
    i = 0
    while i < len(lines):
        number, raw = i + 1, lines[i].strip()
        i += 1
        if not raw.strip():
            if name is not None:
                raise TrackingDataError(
                    f"{path}: line {name[0]}: name line {name[1]!r} is not followed by a set"
                )
            continue
        if raw.startswith("2 "):
            raise TrackingDataError(f"{path}: line {number}: a TLE line 2 without the line 1 before it")
        if not raw.startswith("1 "):
            if name is not None:
                raise TrackingDataError(
                    f"{path}: line {number}: expected line 1 of an element set after the name line "
                    f"{name[0]}, got {raw[:40]!r}"
                )
            name = (number, raw[2:].strip() if raw.startswith("0 ") else raw.strip())
            continue
        _check_line(path, number, raw, "1")
        if i >= len(lines) or not lines[i].strip().startswith("2 "):
            raise TrackingDataError(f"{path}: line {number}: TLE line 1 is not followed by its line 2")
        l2 = lines[i].strip()
        i += 1
        _check_line(path, number + 1, l2, "2")
        if l2[2:7] != raw[2:7]:
            raise TrackingDataError(
                f"{path}: line {number + 1}: line 2 is of object {l2[2:7].strip()}, its line 1 of "
                f"{raw[2:7].strip()}"
            )
        try:
            es = _set_from_lines(path, number, raw, l2, name[1] if name else None)
        except _Rejected as exc:
            if skipped is None:
                raise
            LOG.warning("%s: skipped", exc)
            skipped.append((number, str(exc)))
            name = None
            continue
        out.append((raw + "\n" + l2, es, es.object_id))
        name = None
    if name is not None:
        raise TrackingDataError(f"{path}: line {name[0]}: name line {name[1]!r} is not followed by a set")
    return out


def history_from_sets(
    path: str,
    parsed: list[tuple[str, ElementSet, str]],
    what: str = "element set",
    skipped: list[tuple[int, str]] | None = None,
) -> TrackingHistory:
    """One object's history in time order: checks one object and increasing epochs; drops a set that repeats
    the previous one's epoch and elements (republished, perhaps formatted differently); a set with the
    previous one's epoch and other elements replaces it (a re-issue); a file entirely newest-first is read
    backwards."""
    if not parsed:
        if skipped:
            raise TrackingDataError(
                f"{path}: no usable {what}: SGP4 rejects every one (first: {skipped[0][1]})"
            )
        raise TrackingDataError(f"{path}: no {what} in the file")
    first = parsed[0][1]
    for _, es, obj in parsed:
        if obj != first.object_id:
            raise TrackingDataError(
                f"{path}: line {es.line}: {what} of object {obj} in a file of object {first.object_id} "
                f"(line {first.line}): one object per file"
            )
    epochs = [es.epoch_utc for _, es, _ in parsed]
    backwards = (
        len(epochs) > 1 and epochs[-1] < epochs[0] and all(b <= a for a, b in itertools.pairwise(epochs))
    )
    if backwards:
        LOG.info("%s: the sets are newest first; read in time order", path)
        # the latest publication of an epoch stays the one read last among equal epochs
        parsed = [parsed[k] for k in sorted(range(len(parsed)), key=lambda k: (epochs[k], -k))]
    kept: list[ElementSet] = []
    last_key = None
    dropped = superseded = 0
    for _, es, _obj in parsed:
        key = _values(es)
        if kept:
            prev = kept[-1]
            if key == last_key:  # the same set published again (perhaps formatted differently)
                dropped += 1
                continue
            if es.epoch_utc == prev.epoch_utc:  # re-issued with other elements: the later one supersedes
                LOG.info(
                    "%s: line %d re-issues the %s of line %d (epoch %s) with other elements: line %d used",
                    path,
                    es.line,
                    what,
                    prev.line,
                    iso(es.epoch_utc),
                    es.line,
                )
                kept[-1] = es
                last_key = key
                superseded += 1
                continue
            if es.epoch_utc < prev.epoch_utc:
                raise TrackingDataError(
                    f"{path}: line {es.line}: epoch {iso(es.epoch_utc)} is before the epoch of the previous "
                    f"{what} (line {prev.line}, {iso(prev.epoch_utc)}): sets must be in time order"
                )
        kept.append(es)
        last_key = key
    names = [es.name for es in kept if es.name]
    return TrackingHistory(
        path,
        first.object_id,
        tuple(kept),
        names[-1] if names else None,
        dropped,
        superseded,
        tuple(skipped or ()),
        backwards,
    )


def _values(es: ElementSet) -> tuple[float, ...]:
    r = es.satrec
    return (r.jdsatepoch, r.jdsatepochF, r.ecco, r.inclo, r.nodeo, r.argpo, r.mo, r.no_kozai, r.bstar)  # type: ignore[attr-defined]


def read_tracking(path: str | os.PathLike[str], what: str = "--tle") -> TrackingHistory:
    """Reads a TLE/3LE or CCSDS OMM (KVN or XML) file into one object's :class:`TrackingHistory`."""
    text = read_text_bounded(path, what)
    p = str(path)
    head = text.lstrip()[:4096]
    skipped: list[tuple[int, str]] = []
    if head.startswith("<"):
        from deorbit.lifetime.omm import parse_omm_xml

        return history_from_sets(p, parse_omm_xml(text, p, skipped), "OMM", skipped)
    if "CCSDS_OMM_VERS" in head:
        from deorbit.lifetime.omm import parse_omm_kvn

        return history_from_sets(p, parse_omm_kvn(text, p, skipped), "OMM", skipped)
    return history_from_sets(p, parse_tle_text(text, p, skipped), skipped=skipped)


__all__ = [
    "MAX_FILE_BYTES",
    "ElementSet",
    "TrackingDataError",
    "TrackingHistory",
    "element_set",
    "history_from_sets",
    "iso",
    "jd_pair",
    "parse_tle_text",
    "read_text_bounded",
    "read_tracking",
    "tle_checksum",
    "utc",
]
