"""CCSDS Orbit Mean-Elements Messages (CCSDS 502.0-B-3) with SGP4 mean elements, in KVN and in XML.

One file may hold several messages (KVN: each begins with ``CCSDS_OMM_VERS``; XML: several ``<omm>`` in an
``<ndm>``, or several ``<segment>``s). Each message must give the SGP4 mean elements and the TLE parameters
(``MEAN_MOTION`` in rev/day, ``ECCENTRICITY``, ``INCLINATION``, ``RA_OF_ASC_NODE``, ``ARG_OF_PERICENTER``,
``MEAN_ANOMALY`` in degrees, ``NORAD_CAT_ID``, ``BSTAR`` in 1/ER; ``MEAN_MOTION_DOT`` and ``MEAN_MOTION_DDOT``
default to 0), with ``TIME_SYSTEM = UTC``, ``REF_FRAME = TEME`` and ``MEAN_ELEMENT_THEORY = SGP4`` where they
are given. Errors name the file and the line. The XML reader refuses document type declarations (no
entities are expanded).
"""

from __future__ import annotations

import math
import re
from datetime import UTC, datetime

from deorbit.lifetime.tle import LOG, ElementSet, TrackingDataError, _Rejected, element_set, utc
from deorbit.sims.units import DAY_S

REQUIRED = (
    "EPOCH",
    "MEAN_MOTION",
    "ECCENTRICITY",
    "INCLINATION",
    "RA_OF_ASC_NODE",
    "ARG_OF_PERICENTER",
    "MEAN_ANOMALY",
    "NORAD_CAT_ID",
    "BSTAR",
)
MAX_NORAD_CAT_ID = 999_999_999
"""The largest catalogue number read (nine digits: CCSDS 502.0-B-3 gives NORAD_CAT_ID as an integer; SGP4 holds
it in a C long)."""
_EXPECTED = {"TIME_SYSTEM": ("UTC",), "REF_FRAME": ("TEME",), "MEAN_ELEMENT_THEORY": ("SGP4", "SGP/SGP4")}
_EPOCH0 = datetime(1949, 12, 31, tzinfo=UTC)
_NDOT_UNITS = 1036800.0 / math.pi  # rev/day² -> rad/min² as SGP4 takes them (SGP4.cpp)
_NDDOT_UNITS = 2985984000.0 / 2.0 / math.pi
_KVN_LINE = re.compile(r"^\s*([A-Z0-9_]+)\s*=\s*(.*?)\s*(\[[^\]]*\])?\s*$")

Fields = dict[str, tuple[str, int]]  # name -> (value text, line)


def _number(path: str, fields: Fields, name: str, default: float | None = None) -> float:
    if name not in fields:
        if default is not None:
            return default
        raise TrackingDataError(f"{path}: line {fields['__start__'][1]}: the OMM has no {name}")
    text, line = fields[name]
    try:
        value = float(text)
    except ValueError:
        raise TrackingDataError(f"{path}: line {line}: {name} must be a number, got {text!r}") from None
    if not math.isfinite(value):
        raise TrackingDataError(f"{path}: line {line}: {name} must be finite, got {text!r}")
    return value


def _element_set(path: str, fields: Fields) -> tuple[str, ElementSet, str]:
    from sgp4.api import WGS72, Satrec

    start = fields["__start__"][1]
    for name in REQUIRED:
        if name not in fields:
            raise TrackingDataError(
                f"{path}: line {start}: the OMM has no {name} (SGP4 mean elements needed)"
            )
    for name, allowed in _EXPECTED.items():
        if name in fields and fields[name][0].upper() not in allowed:
            raise TrackingDataError(
                f"{path}: line {fields[name][1]}: {name} must be {' or '.join(allowed)}, got {fields[name][0]!r}"
            )
    text, line = fields["EPOCH"]
    try:
        epoch = utc(text)
    except Exception:  # noqa: BLE001 (the message is ours, naming the line)
        raise TrackingDataError(f"{path}: line {line}: EPOCH {text!r} is not an ISO 8601 UTC time") from None
    num = {n: _number(path, fields, n) for n in REQUIRED if n != "EPOCH"}
    ndot = _number(path, fields, "MEAN_MOTION_DOT", 0.0)
    nddot = _number(path, fields, "MEAN_MOTION_DDOT", 0.0)
    norad_text, norad_line = fields["NORAD_CAT_ID"]
    if not (0 <= num["NORAD_CAT_ID"] <= MAX_NORAD_CAT_ID and num["NORAD_CAT_ID"] == int(num["NORAD_CAT_ID"])):
        raise TrackingDataError(
            f"{path}: line {norad_line}: NORAD_CAT_ID must be a whole number from 0 to {MAX_NORAD_CAT_ID}, "
            f"got {norad_text!r}"
        )
    for name, low, high in (("ECCENTRICITY", 0.0, 1.0), ("MEAN_MOTION", 0.0, 20.0)):
        if not low <= num[name] < high:
            raise TrackingDataError(
                f"{path}: line {fields[name][1]}: {name} must be in [{low:g}, {high:g}), got {fields[name][0]!r}"
            )
    for name, low, high in (("INCLINATION", 0.0, 180.0), ("RA_OF_ASC_NODE", -360.0, 360.0),
                            ("ARG_OF_PERICENTER", -360.0, 360.0), ("MEAN_ANOMALY", -360.0, 360.0)):
        if not low <= num[name] <= high:
            raise TrackingDataError(
                f"{path}: line {fields[name][1]}: {name} must be from {low:g} to {high:g} degrees, "
                f"got {fields[name][0]!r}"
            )
    deg = math.pi / 180.0
    sat = Satrec()
    sat.sgp4init(
        WGS72,
        "i",
        int(num["NORAD_CAT_ID"]),
        (epoch - _EPOCH0).total_seconds() / DAY_S,
        num["BSTAR"],
        ndot / _NDOT_UNITS,
        nddot / _NDDOT_UNITS,
        num["ECCENTRICITY"],
        num["ARG_OF_PERICENTER"] * deg,
        num["INCLINATION"] * deg,
        num["MEAN_ANOMALY"] * deg,
        num["MEAN_MOTION"] / 720.0 * math.pi,
        num["RA_OF_ASC_NODE"] * deg,
    )
    if sat.error != 0:
        raise _Rejected(f"{path}: line {start}: SGP4 rejects this OMM (error {sat.error})")
    name = fields.get("OBJECT_NAME", ("", 0))[0] or None
    es = element_set(sat, str(int(num["NORAD_CAT_ID"])), start, name)
    key = repr(sorted((k, v[0]) for k, v in fields.items() if k != "__start__"))
    return key, es, es.object_id


def parse_omm_kvn(
    text: str, path: str, skipped: list[tuple[int, str]] | None = None
) -> list[tuple[str, ElementSet, str]]:
    """The element sets of a KVN file of one or more OMMs."""
    messages: list[Fields] = []
    current: Fields | None = None
    for number, raw in enumerate(text.splitlines(), start=1):
        line = raw.strip()
        if not line or line.startswith("COMMENT"):
            continue
        if line in ("META_START", "META_STOP", "DATA_START", "DATA_STOP"):
            continue
        m = _KVN_LINE.match(line)
        if m is None:
            raise TrackingDataError(f"{path}: line {number}: expected 'KEYWORD = value', got {line[:60]!r}")
        key, value = m.group(1), m.group(2)
        if key == "CCSDS_OMM_VERS":
            current = {"__start__": ("", number)}
            messages.append(current)
        if current is None:
            raise TrackingDataError(f"{path}: line {number}: {key} before the first CCSDS_OMM_VERS line")
        if key in current:
            raise TrackingDataError(
                f"{path}: line {number}: {key} given twice in one OMM (also line {current[key][1]})"
            )
        current[key] = (value, number)
    return _usable(path, messages, skipped)


def _usable(
    path: str, messages: list, skipped: list[tuple[int, str]] | None
) -> list[tuple[str, ElementSet, str]]:
    """The element sets of the messages; one SGP4 rejects is an error, or, when ``skipped`` is a list,
    appended to it (line, message) and left out."""
    out = []
    for fields in messages:
        try:
            out.append(_element_set(path, fields))
        except _Rejected as exc:
            if skipped is None:
                raise
            LOG.warning("%s: skipped", exc)
            skipped.append((int(fields["__start__"][1]), str(exc)))
    return out


def parse_omm_xml(
    text: str, path: str, skipped: list[tuple[int, str]] | None = None
) -> list[tuple[str, ElementSet, str]]:
    """The element sets of an XML file of OMMs (``<omm>`` or ``<segment>`` elements, namespaces ignored)."""
    from xml.parsers import expat

    messages: list[Fields] = []
    stack: list[str] = []
    buffer: list[str] = []
    current: list[Fields | None] = [None]
    parser = expat.ParserCreate()

    def refuse(*_args: object) -> None:
        raise TrackingDataError(
            f"{path}: line {parser.CurrentLineNumber}: document type declarations are not accepted in an OMM"
        )

    def start(tag: str, _attrs: dict[str, str]) -> None:
        local = tag.rsplit(":", 1)[-1].rsplit("}", 1)[-1]
        if local in ("omm", "segment"):  # a new message (an <omm>'s header lines go with nothing)
            current[0] = {"__start__": ("", parser.CurrentLineNumber)}
            messages.append(current[0])
        stack.append(local)
        buffer.clear()

    def end(_tag: str) -> None:
        local = stack.pop()
        value = "".join(buffer).strip()
        buffer.clear()
        fields = current[0]
        if fields is not None and value and local.upper() == local:
            if local in fields:
                raise TrackingDataError(
                    f"{path}: line {parser.CurrentLineNumber}: {local} given twice in one OMM "
                    f"(also line {fields[local][1]})"
                )
            fields[local] = (value, parser.CurrentLineNumber)

    parser.StartElementHandler = start
    parser.EndElementHandler = end
    parser.CharacterDataHandler = buffer.append
    parser.StartDoctypeDeclHandler = refuse
    parser.EntityDeclHandler = refuse
    try:
        parser.Parse(text, True)
    except expat.ExpatError as exc:
        raise TrackingDataError(
            f"{path}: line {exc.lineno}: not well-formed XML ({expat.ErrorString(exc.code)})"
        ) from None
    messages = [m for m in messages if any(k in m for k in REQUIRED)]
    return _usable(path, messages, skipped)


__all__ = ["REQUIRED", "parse_omm_kvn", "parse_omm_xml"]
