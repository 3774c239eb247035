"""Yamcs mission database (XTCE 1.2) of the D3 link, generated from the flight software's own definitions.

The telemetry side is derived from :mod:`deorbit.fsw.housekeeping` (every set's ``FIELDS``), the
enumerations from :mod:`deorbit.fsw.ids`, the header layouts from :mod:`deorbit.fsw.packets`; nothing is
typed twice, so the database cannot drift from the code (``tests/unit/test_yamcs_mdb.py`` regenerates it
and compares it with the shipped file). Regenerate after changing a packet definition::

    python -m deorbit.ground.yamcs_mdb          # rewrites python/deorbit/ground/yamcs_config/d3.xtce.xml

Layout of what Yamcs receives (one UDP datagram per packet, from the ground front-end of
:mod:`deorbit.ground.yamcs`)::

    annotation (12)    generation time, ms since 1970 UTC (u64, decoded by the front-end from the packet's
                       CDS time field) | front-end packet count (u32)
    space packet       CCSDS primary header, PUS-C TM header, source data, CRC-16 (deorbit.fsw.packets)

Yamcs takes the packet time from the annotation (its CCSDS preprocessors read CUC time codes only, our
packets carry CDS), so every parameter is archived at its on-board time tag. Fixed-size arrays of a
set are flattened into one parameter per element (``_x/_y/_z`` for 3-vectors, ``_0 ... _n-1``
otherwise); the variable-length errors set decodes into two arrays.

Telecommands: one command, ``/D3/AUTHENTICATED_TC(packet)``, whose only argument is the complete
authenticated space packet built by :class:`deorbit.ground.commands.GroundLink`; Yamcs records it in
its command history and sends its bytes unchanged (see docs/operations.md, "Ground station").
"""

from __future__ import annotations

import enum
import struct
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

from deorbit.fsw.housekeeping import N_BOOMS, SET_TYPES, DeployerHk, ErrorsHk, HkSetBase
from deorbit.fsw.ids import (
    APID_CDH,
    SERVICE_EVENT,
    SERVICE_HOUSEKEEPING,
    SERVICE_VERIFICATION,
    SUBTYPE_HK_REPORT,
    ErrorCode,
    EventId,
    HkSet,
    Mode,
    Severity,
)
from deorbit.fsw.packets import TIMESTAMP_LEN

SPACE_SYSTEM = "D3"
XTCE_NS = "http://www.omg.org/spec/XTCE/20180204"
MDB_FILE = Path(__file__).with_name("yamcs_config") / "d3.xtce.xml"
ANNOTATION_FORMAT = "!QI"
"""Ground annotation in front of every packet Yamcs receives: generation time (ms since 1970 UTC), count."""
ANNOTATION_LEN = struct.calcsize(ANNOTATION_FORMAT)
ROOT_CONTAINER = f"/{SPACE_SYSTEM}/frame"
ERRORS_ACTIVE_DECODED = 8
"""Active fault codes of the errors set decoded into parameters (``active_code_0 ...``)."""
ERRORS_REFUSED_DECODED = 16
"""(reason, count) pairs of the errors set decoded into parameters (``refused_reason_0 ...``)."""
COMMAND_NAME = f"/{SPACE_SYSTEM}/AUTHENTICATED_TC"
LAST_SEQUENCE_GROUND = f"/{SPACE_SYSTEM}/link/last_sequence_ground"
"""The spacecraft's last accepted anti-replay number of the operator's commands (link set)."""
RUN_ID = f"/{SPACE_SYSTEM}/link/run_id"
VERIFICATION_REPORTS = (  # (container, subtype, parameters: request id first)
    ("acceptance_success", 1, ("acceptance_ok_request_id",)),
    ("acceptance_failure", 2, ("acceptance_failed_request_id", "acceptance_error")),
    ("start_success", 3, ("start_ok_request_id",)),
    ("start_failure", 4, ("start_failed_request_id", "start_error")),
    ("completion_success", 7, ("completion_ok_request_id",)),
    ("completion_failure", 8, ("completion_failed_request_id", "completion_error")),
)
"""The TM[1,x] reports of the link (the flight router sends 1, 2, 3, 7 and 8)."""
_REQUEST_ID_FIELDS = (  # the request id of a verification report, field by field (ECSS-E-ST-70-41C 5.4.11.2.2)
    ("verified_tc_header", 5, "version, type and secondary-header flag of the telecommand concerned"),
    ("verified_tc_apid", 11, "APID of the telecommand concerned"),
    ("verified_tc_seq_flags", 2, "sequence flags of the telecommand concerned"),
    ("verified_tc_seq_count", 14, "CCSDS sequence count of the telecommand concerned"),
)
VERIFIERS = (  # (XTCE verifier, Yamcs stage, PUS success subtype, error-code parameter, time to stop checking)
    ("AcceptedVerifier", 1, "acceptance_error", "PT120S", "commandRelease"),
    ("ExecutionVerifier", 3, "start_error", "PT30S", "timeLastVerifierPassed"),
    ("CompleteVerifier", 7, "completion_error", "PT120S", "timeLastVerifierPassed"),
)
"""Yamcs's own matching of the PUS service 1 reports to the command it released (shown in its command
history): ``org.yamcs.pus.Pus1Verifier`` compares the sequence count of the report's request id with the
command's ``seq_count`` argument (not sent: :meth:`deorbit.ground.yamcs.YamcsOperator.release` sets it from
the packet), the report's request-id APID with its own (one APID carries both directions), and its subtype
with the stage's (success) and the next (failure)."""
BITS_PER_BYTE = 8
_VECTOR_AXES = ("x", "y", "z")

# struct code -> (kind, bits, signed)
_STRUCT_CODES = {
    "B": ("int", 8, False), "H": ("int", 16, False), "I": ("int", 32, False), "Q": ("int", 64, False),
    "b": ("int", 8, True), "h": ("int", 16, True), "i": ("int", 32, True), "q": ("int", 64, True),
    "f": ("float", 32, True), "d": ("float", 64, True),
}
# unit suffix of a field name -> unit shown by Yamcs (longest suffix first)
_UNIT_SUFFIXES = (
    ("_deg_s", "deg/s"), ("_m2_kg", "m^2/kg"), ("_A_m2", "A*m^2"), ("_unix_s", "s"), ("_percent", "%"),
    ("_m_s", "m/s"), ("_deg", "deg"), ("_nT", "nT"), ("_V", "V"), ("_m", "m"), ("_s", "s"),
)
_ELEMENT_NOTES: dict[str, tuple[str, ...]] = {
    "solar_panel_voltage_V": ("+x 2U side panel", "+y 2U side panel", "-x 2U side panel", "-y 2U side panel",
                              "+z 1U end panel"),
}
"""Descriptions of array elements (panel order as in deorbit.fsw.housekeeping.N_SOLAR_PANELS)."""
_FIELD_ENUMS: dict[str, type[enum.IntEnum]] = {"mode": Mode}
"""Housekeeping fields whose values are one of the flight software's enumerations."""


def unit_of(name: str) -> str | None:
    for suffix, unit in _UNIT_SUFFIXES:
        if name.endswith(suffix):
            return unit
    return None


def element_names(name: str, count: int) -> list[str]:
    """Parameter names of one housekeeping field (one per array element)."""
    if count == 1:
        return [name]
    if count == len(_VECTOR_AXES):
        return [f"{name}_{axis}" for axis in _VECTOR_AXES]
    return [f"{name}_{i}" for i in range(count)]


def set_space_system(set_id: HkSet) -> str:
    return set_id.name.lower()


def parameter_path(set_id: HkSet, name: str) -> str:
    """Fully qualified Yamcs name of a housekeeping parameter, e.g. ``/D3/power/battery_voltage_V``."""
    return f"/{SPACE_SYSTEM}/{set_space_system(set_id)}/{name}"


class _Builder:
    """Collects the parameter types of one space system (one type per encoding, unit and enumeration)."""

    def __init__(self, space_system: ET.Element) -> None:
        tm = ET.SubElement(space_system, "TelemetryMetaData")
        self.types = ET.SubElement(tm, "ParameterTypeSet")
        self.params = ET.SubElement(tm, "ParameterSet")
        self.containers = ET.SubElement(tm, "ContainerSet")
        self._known: set[str] = set()

    def scalar_type(self, code: str, unit: str | None) -> str:
        kind, bits, signed = _STRUCT_CODES[code]
        prefix = ("int" if signed else "uint") if kind == "int" else "float"
        name = f"{prefix}{bits}" + ("" if unit is None else "_" + _unit_tag(unit))
        if name in self._known:
            return name
        self._known.add(name)
        if kind == "int":
            t = ET.SubElement(self.types, "IntegerParameterType", name=name, signed=str(signed).lower(),
                              sizeInBits=str(_engineering_bits(bits)))
            _unit_set(t, unit)
            ET.SubElement(t, "IntegerDataEncoding", sizeInBits=str(bits),
                          encoding="twosComplement" if signed else "unsigned")
        else:
            t = ET.SubElement(self.types, "FloatParameterType", name=name, sizeInBits=str(bits))
            _unit_set(t, unit)
            ET.SubElement(t, "FloatDataEncoding", sizeInBits=str(bits), encoding="IEEE754_1985")
        return name

    def enum_type(self, enum_type: type[enum.IntEnum], bits: int) -> str:
        name = f"{_snake(enum_type.__name__)}_t"
        if name in self._known:
            return name
        self._known.add(name)
        t = ET.SubElement(self.types, "EnumeratedParameterType", name=name)
        _unit_set(t, None)
        ET.SubElement(t, "IntegerDataEncoding", sizeInBits=str(bits), encoding="unsigned")
        values = ET.SubElement(t, "EnumerationList")
        for member in enum_type:
            ET.SubElement(values, "Enumeration", value=str(int(member)), label=member.name)
        return name

    def parameter(self, name: str, type_name: str, description: str | None = None) -> None:
        p = ET.SubElement(self.params, "Parameter", name=name, parameterTypeRef=type_name)
        if description:
            p.set("shortDescription", description)


def _engineering_bits(raw_bits: int) -> int:
    """Yamcs holds integers as 32- or 64-bit values."""
    return 64 if raw_bits > 32 else 32


def _unit_tag(unit: str) -> str:
    return unit.replace("/", "_per_").replace("^", "").replace("*", "").replace("%", "percent")


def _snake(camel: str) -> str:
    return "".join("_" + c.lower() if c.isupper() and i else c.lower() for i, c in enumerate(camel))


def _unit_set(parent: ET.Element, unit: str | None) -> None:
    units = ET.SubElement(parent, "UnitSet")
    if unit is not None:
        ET.SubElement(units, "Unit").text = unit


def _container(parent: ET.Element, name: str, base: str | None, criteria: list[tuple[str, int]],
               entries: list[str], *, abstract: bool = False, description: str | None = None) -> None:
    c = ET.SubElement(parent, "SequenceContainer", name=name)
    if abstract:
        c.set("abstract", "true")
    if description:
        c.set("shortDescription", description)
    entry_list = ET.SubElement(c, "EntryList")
    for ref in entries:
        ET.SubElement(entry_list, "ParameterRefEntry", parameterRef=ref)
    if base is not None:
        b = ET.SubElement(c, "BaseContainer", containerRef=base)
        if criteria:
            rc = ET.SubElement(b, "RestrictionCriteria")
            holder = ET.SubElement(rc, "ComparisonList") if len(criteria) > 1 else rc
            for ref, value in criteria:
                ET.SubElement(holder, "Comparison", parameterRef=ref, value=str(value), useCalibratedValue="false")


def _headers(b: _Builder) -> None:
    """Ground annotation, CCSDS primary header, PUS-C TM secondary header, trailer."""
    header_fields = [
        ("generation_time_unix_ms", "Q", "ms", "on-board time tag of the packet (ground annotation)"),
        ("frontend_count", "I", None, "packets forwarded by the ground front-end (ground annotation)"),
    ]
    for name, code, unit, text in header_fields:
        b.parameter(name, b.scalar_type(code, unit), text)
    bit_fields = [  # CCSDS primary header, then PUS-C TM header (name, bits, description)
        ("ccsds_version", 3, None), ("ccsds_type", 1, "0 = telemetry"), ("ccsds_sec_header_flag", 1, None),
        ("ccsds_apid", 11, None), ("ccsds_seq_flags", 2, None), ("ccsds_seq_count", 14, None),
        ("ccsds_length", 16, "packet length - 7"), ("pus_version", 4, "2 = PUS-C"),
        ("pus_time_ref_status", 4, None), ("pus_service", 8, None), ("pus_subtype", 8, None),
        ("pus_message_counter", 16, None), ("pus_destination_id", 16, None),
        ("cds_p_field", 8, "CDS short time code: preamble"), ("cds_day", 16, "days since 1958-01-01"),
        ("cds_ms_of_day", 32, "milliseconds of the day"),
    ]
    for name, bits, text in bit_fields:
        b.parameter(name, _bits_type(b, bits), text)
    assert sum(bits for _, bits, _ in bit_fields[-3:]) == TIMESTAMP_LEN * BITS_PER_BYTE
    b.parameter("packet_crc", b.scalar_type("H", None), "packet error control (CRC-16)")
    _container(b.containers, "frame", None, [],
               [name for name, *_ in header_fields] + [name for name, *_ in bit_fields], abstract=True,
               description="every D3 telemetry packet as forwarded by the ground front-end")


def _bits_type(b: _Builder, bits: int) -> str:
    type_name = f"bits{bits}"
    if type_name not in b._known:
        b._known.add(type_name)
        t = ET.SubElement(b.types, "IntegerParameterType", name=type_name, signed="false",
                          sizeInBits=str(_engineering_bits(bits)))
        _unit_set(t, None)
        ET.SubElement(t, "IntegerDataEncoding", sizeInBits=str(bits), encoding="unsigned")
    return type_name


def _verification_and_events(b: _Builder) -> None:
    code_t = b.enum_type(ErrorCode, 16)
    u32 = b.scalar_type("I", None)
    for name, bits, text in _REQUEST_ID_FIELDS:
        b.parameter(name, _bits_type(b, bits), text)
    for _, subtype, names in VERIFICATION_REPORTS:
        for name in names:
            b.parameter(name, code_t if name.endswith("_error") else u32,
                        "error code" if name.endswith("_error") else
                        "request id (first four bytes) of the telecommand concerned")
    for container, subtype, names in VERIFICATION_REPORTS:
        c = ET.SubElement(b.containers, "SequenceContainer", name=container,
                          shortDescription=f"TM[{SERVICE_VERIFICATION},{subtype}]")
        entries = ET.SubElement(c, "EntryList")
        ET.SubElement(entries, "ParameterRefEntry", parameterRef=names[0])
        for k, (field, _, _) in enumerate(_REQUEST_ID_FIELDS):  # the same 32 bits again, field by field
            e = ET.SubElement(entries, "ParameterRefEntry", parameterRef=field)
            if k == 0:
                loc = ET.SubElement(e, "LocationInContainerInBits", referenceLocation="previousEntry")
                ET.SubElement(loc, "FixedValue").text = str(-32)
        for name in [*names[1:], "packet_crc"]:
            ET.SubElement(entries, "ParameterRefEntry", parameterRef=name)
        base = ET.SubElement(c, "BaseContainer", containerRef=ROOT_CONTAINER)
        holder = ET.SubElement(ET.SubElement(base, "RestrictionCriteria"), "ComparisonList")
        for ref, value in (("ccsds_apid", APID_CDH), ("pus_service", SERVICE_VERIFICATION), ("pus_subtype", subtype)):
            ET.SubElement(holder, "Comparison", parameterRef=ref, value=str(value), useCalibratedValue="false")
    event_t = b.enum_type(EventId, 16)
    b.parameter("event_id", event_t)
    b.parameter("event_code", code_t)
    b.parameter("event_request_id", u32, "request id of the telecommand concerned (0 for faults)")
    b.parameter("event_aux", u32, "event specific (boom index, new mode, ...)")
    for severity in Severity:
        _container(b.containers, f"event_{severity.name.lower()}", ROOT_CONTAINER,
                   [("ccsds_apid", APID_CDH), ("pus_service", SERVICE_EVENT), ("pus_subtype", int(severity))],
                   ["event_id", "event_code", "event_request_id", "event_aux", "packet_crc"],
                   description=f"TM[{SERVICE_EVENT},{int(severity)}] {severity.name.lower()} severity event")
    b.parameter("hk_set_id", b.enum_type(HkSet, 16))
    _container(b.containers, "housekeeping", ROOT_CONTAINER,
               [("ccsds_apid", APID_CDH), ("pus_service", SERVICE_HOUSEKEEPING), ("pus_subtype", SUBTYPE_HK_REPORT)],
               ["hk_set_id"], abstract=True, description=f"TM[{SERVICE_HOUSEKEEPING},{SUBTYPE_HK_REPORT}]")


def _fixed_set(root: ET.Element, set_type: type[HkSetBase]) -> None:
    ss = ET.SubElement(root, "SpaceSystem", name=set_space_system(set_type.SET_ID))
    b = _Builder(ss)
    entries = []
    for name, code, count in set_type.FIELDS:
        field_enum = _FIELD_ENUMS.get(name)
        if field_enum is not None:
            type_name = b.enum_type(field_enum, _STRUCT_CODES[code][1])
        else:
            type_name = b.scalar_type(code, unit_of(name))
        notes = _ELEMENT_NOTES.get(name, ())
        if set_type is DeployerHk and count == N_BOOMS:
            notes = tuple(f"boom {i}" for i in range(N_BOOMS))
        if notes and len(notes) != count:
            raise ValueError(f"{set_type.__name__}.{name}: {count} elements but {len(notes)} descriptions")
        for i, element in enumerate(element_names(name, count)):
            b.parameter(element, type_name, notes[i] if notes else None)
            entries.append(element)
    entries.append(f"/{SPACE_SYSTEM}/packet_crc")
    _container(b.containers, "report", f"/{SPACE_SYSTEM}/housekeeping",
               [(f"/{SPACE_SYSTEM}/hk_set_id", int(set_type.SET_ID))], entries,
               description=_set_description(set_type))


def _set_description(set_type: type) -> str:
    doc = (set_type.__doc__ or "").strip()
    if not doc or doc.startswith(set_type.__name__ + "("):  # the dataclass's generated signature
        return f"{set_space_system(set_type.SET_ID)} housekeeping set"
    return doc.split("\n")[0]


def _errors_set(root: ET.Element) -> None:
    """The variable-length errors set (layout in :class:`deorbit.fsw.housekeeping.ErrorsHk`).

    Entries past each count are left out by include conditions; the first
    :data:`ERRORS_ACTIVE_DECODED` active codes and :data:`ERRORS_REFUSED_DECODED` refusal reasons are
    decoded (the complete set is in the archived packet).
    """
    ss = ET.SubElement(root, "SpaceSystem", name=set_space_system(ErrorsHk.SET_ID))
    b = _Builder(ss)
    code_t = b.enum_type(ErrorCode, 16)
    count_t = b.scalar_type("B", None)
    u32 = b.scalar_type("I", None)
    entries: list[tuple[str, tuple[str, int] | None]] = [("active_count", None)]
    b.parameter("active_count", count_t, "number of active fault codes")
    for i in range(ERRORS_ACTIVE_DECODED):
        b.parameter(f"active_code_{i}", code_t, f"active fault code {i}")
        entries.append((f"active_code_{i}", ("active_count", i)))
    b.parameter("refused_reason_count", count_t, "number of (reason, count) pairs that follow")
    entries.append(("refused_reason_count", None))
    for i in range(ERRORS_REFUSED_DECODED):
        b.parameter(f"refused_reason_{i}", code_t, f"reason {i} of refused or failed commands")
        b.parameter(f"refused_count_{i}", u32, f"commands refused or failed for reason {i}")
        entries += [(f"refused_reason_{i}", ("refused_reason_count", i)),
                    (f"refused_count_{i}", ("refused_reason_count", i))]
    c = ET.SubElement(b.containers, "SequenceContainer", name="report",
                      shortDescription="active error codes and refused-command counters by reason")
    entry_list = ET.SubElement(c, "EntryList")
    for name, condition in entries:
        e = ET.SubElement(entry_list, "ParameterRefEntry", parameterRef=name)
        if condition is not None:
            count_ref, index = condition
            ET.SubElement(ET.SubElement(e, "IncludeCondition"), "Comparison", parameterRef=count_ref,
                          comparisonOperator=">", value=str(index), useCalibratedValue="false")
    base = ET.SubElement(c, "BaseContainer", containerRef=f"/{SPACE_SYSTEM}/housekeeping")
    ET.SubElement(ET.SubElement(base, "RestrictionCriteria"), "Comparison",
                  parameterRef=f"/{SPACE_SYSTEM}/hk_set_id", value=str(int(ErrorsHk.SET_ID)),
                  useCalibratedValue="false")


def _commands(root: ET.Element) -> None:
    cmd = ET.SubElement(root, "CommandMetaData")
    types = ET.SubElement(cmd, "ArgumentTypeSet")
    t = ET.SubElement(types, "BinaryArgumentType", name="space_packet_t")
    ET.SubElement(t, "UnitSet")
    ET.SubElement(t, "BinaryDataEncoding")  # no size: the argument's own length
    mc = ET.SubElement(ET.SubElement(cmd, "MetaCommandSet"), "MetaCommand", name="AUTHENTICATED_TC",
                       shortDescription="release one authenticated D3 telecommand (built by GroundLink)")
    ET.SubElement(mc, "LongDescription").text = (
        "The argument is the complete CCSDS space packet (primary header, PUS-C header, security header, "
        "function id and arguments, HMAC, CRC-16), sent unchanged. Build it with "
        "deorbit.ground.commands.GroundLink or `deorbit ground send`.")
    t = ET.SubElement(types, "IntegerArgumentType", name="seq_count_t", signed="true", sizeInBits="32")
    ET.SubElement(t, "UnitSet")
    ET.SubElement(t, "IntegerDataEncoding", sizeInBits="32", encoding="twosComplement")
    ET.SubElement(ET.SubElement(t, "ValidRangeSet"), "ValidRange", minInclusive="0",
                  maxInclusive=str(2**14 - 1))
    args = ET.SubElement(mc, "ArgumentList")
    ET.SubElement(args, "Argument", name="packet", argumentTypeRef="space_packet_t")
    ET.SubElement(args, "Argument", name="seq_count", argumentTypeRef="seq_count_t",
                  shortDescription="CCSDS sequence count of the packet (not sent: Yamcs matches the verification "
                                   "reports with it)")
    cc = ET.SubElement(mc, "CommandContainer", name="AUTHENTICATED_TC")
    ET.SubElement(ET.SubElement(cc, "EntryList"), "ArgumentRefEntry", argumentRef="packet")
    verifiers = ET.SubElement(mc, "VerifierSet")
    for tag, stage, error_param, stop, relative_to in VERIFIERS:
        v = ET.SubElement(verifiers, tag)
        algo = ET.SubElement(v, "CustomAlgorithm", name=f"verify_{tag.removesuffix('Verifier').lower()}")
        ET.SubElement(algo, "AlgorithmText", language="java").text = (
            f'org.yamcs.pus.Pus1Verifier({{stage: {stage}, template: "failed: {{errorCode}}"}})')
        inputs = ET.SubElement(algo, "InputSet")
        for ref, name in ((f"/{SPACE_SYSTEM}/ccsds_apid", "sentApid"), ("/yamcs/cmd/arg/seq_count", "sentSeq"),
                          (f"/{SPACE_SYSTEM}/verified_tc_apid", "rcvdApid"),
                          (f"/{SPACE_SYSTEM}/verified_tc_seq_count", "rcvdSeq"),
                          (f"/{SPACE_SYSTEM}/pus_subtype", "subtype"), (f"/{SPACE_SYSTEM}/{error_param}", "errorCode")):
            ET.SubElement(inputs, "InputParameterInstanceRef", parameterRef=ref, inputName=name)
        ET.SubElement(v, "CheckWindow", timeToStopChecking=stop, timeWindowIsRelativeTo=relative_to)


def generate() -> str:
    """The XTCE document (deterministic text)."""
    root = ET.Element("SpaceSystem", name=SPACE_SYSTEM, xmlns=XTCE_NS)
    b = _Builder(root)
    _headers(b)
    _verification_and_events(b)
    _commands(root)
    for set_id in HkSet:
        set_type = SET_TYPES[set_id]
        if set_type is ErrorsHk:
            _errors_set(root)
        else:
            _fixed_set(root, set_type)
    ET.indent(root, space="  ")
    note = ET.Comment(" generated by deorbit.ground.yamcs_mdb from the flight software's packet definitions; "
                      "do not edit ")
    return ('<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(note, encoding="unicode") + "\n"
            + ET.tostring(root, encoding="unicode") + "\n")


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    out = Path(argv[0]) if argv else MDB_FILE
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(generate(), encoding="utf-8")
    print(out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
