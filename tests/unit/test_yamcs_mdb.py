"""The Yamcs mission database is generated from the flight software's definitions and shipped; the
shipped file must be what the generator writes now, and it must describe every housekeeping field."""

from __future__ import annotations

import struct
import time
import xml.etree.ElementTree as ET

import pytest
from deorbit.fsw.housekeeping import SET_TYPES, ErrorsHk
from deorbit.fsw.ids import ErrorCode, HkSet
from deorbit.fsw.packets import cds_time
from deorbit.ground import yamcs_mdb
from deorbit.ground.yamcs import annotate

NS = {"x": yamcs_mdb.XTCE_NS}


def _root() -> ET.Element:
    return ET.fromstring(yamcs_mdb.generate())


def test_shipped_database_is_the_generated_one():
    shipped = yamcs_mdb.MDB_FILE.read_text(encoding="utf-8")
    assert shipped == yamcs_mdb.generate(), "run `python -m deorbit.ground.yamcs_mdb` and commit the result"


def test_generation_is_deterministic():
    assert yamcs_mdb.generate() == yamcs_mdb.generate()


def _space_system(root: ET.Element, name: str) -> ET.Element:
    found = [s for s in root.findall("x:SpaceSystem", NS) if s.get("name") == name]
    assert len(found) == 1, name
    return found[0]


@pytest.mark.parametrize("set_id", [s for s in HkSet if SET_TYPES[s] is not ErrorsHk], ids=lambda s: s.name)
def test_every_field_of_a_fixed_set_is_a_parameter_in_layout_order(set_id):
    set_type = SET_TYPES[set_id]
    ss = _space_system(_root(), yamcs_mdb.set_space_system(set_id))
    params = {p.get("name") for p in ss.iter(f"{{{yamcs_mdb.XTCE_NS}}}Parameter")}
    expected = [e for name, _code, count in set_type.FIELDS for e in yamcs_mdb.element_names(name, count)]
    assert set(expected) == params
    (container,) = ss.iter(f"{{{yamcs_mdb.XTCE_NS}}}SequenceContainer")
    entries = [e.get("parameterRef") for e in container.iter(f"{{{yamcs_mdb.XTCE_NS}}}ParameterRefEntry")]
    assert entries[:-1] == expected and entries[-1].endswith("/packet_crc")
    comparison = container.find("x:BaseContainer/x:RestrictionCriteria/x:Comparison", NS)
    assert comparison.get("value") == str(int(set_id))


def _bits(root: ET.Element, ss: ET.Element, type_name: str) -> int:
    for t in list(ss.find("x:TelemetryMetaData/x:ParameterTypeSet", NS)) + list(
            root.find("x:TelemetryMetaData/x:ParameterTypeSet", NS)):
        if t.get("name") == type_name:
            return int(t.find("x:*[@sizeInBits]", NS).get("sizeInBits"))
    raise AssertionError(type_name)


@pytest.mark.parametrize("set_id", [s for s in HkSet if SET_TYPES[s] is not ErrorsHk], ids=lambda s: s.name)
def test_encoded_sizes_add_up_to_the_packed_set(set_id):
    root = _root()
    ss = _space_system(root, yamcs_mdb.set_space_system(set_id))
    types = {p.get("name"): p.get("parameterTypeRef") for p in ss.iter(f"{{{yamcs_mdb.XTCE_NS}}}Parameter")}
    total_bits = sum(_bits(root, ss, t) for t in types.values())
    assert total_bits == 8 * struct.calcsize(SET_TYPES[set_id]._format())


def test_error_codes_are_an_enumeration_with_every_code():
    root = _root()
    labels = {e.get("label"): int(e.get("value")) for e in root.iter(f"{{{yamcs_mdb.XTCE_NS}}}Enumeration")}
    for code in ErrorCode:
        assert labels[code.name] == int(code)


def test_annotation_carries_the_packets_own_time_tag():
    t_unix_s = 1_700_000_000.25
    packet = bytes(13) + cds_time(t_unix_s) + b"\x00\x00"
    out = annotate(packet, 7, received_unix_s=time.time())
    ms, count = struct.unpack_from(yamcs_mdb.ANNOTATION_FORMAT, out)
    assert (ms, count) == (round(t_unix_s * 1000), 7)
    assert out[yamcs_mdb.ANNOTATION_LEN:] == packet


def test_annotation_falls_back_to_reception_time_for_a_garbled_packet():
    out = annotate(b"\x01\x02", 0, received_unix_s=12.5)
    assert struct.unpack_from(yamcs_mdb.ANNOTATION_FORMAT, out) == (12_500, 0)


def test_every_stage_has_a_verifier_on_parameters_that_exist():
    """Acceptance, start and completion are verified by Yamcs from the service 1 reports: each verifier's
    inputs are parameters of the database (or the command's own argument), and the stages it checks are the
    subtypes the flight router sends."""
    from deorbit.fsw.router import Router

    root = _root()
    names = {f"/{yamcs_mdb.SPACE_SYSTEM}/{p.get('name')}" for p in root.iter(f"{{{yamcs_mdb.XTCE_NS}}}Parameter")}
    command = next(root.iter(f"{{{yamcs_mdb.XTCE_NS}}}MetaCommand"))
    args = {f"/yamcs/cmd/arg/{a.get('name')}" for a in command.iter(f"{{{yamcs_mdb.XTCE_NS}}}Argument")}
    verifiers = list(command.find("x:VerifierSet", NS))
    assert [v.tag.split("}")[1] for v in verifiers] == ["AcceptedVerifier", "ExecutionVerifier", "CompleteVerifier"]
    for verifier in verifiers:
        refs = [i.get("parameterRef") for i in verifier.iter(f"{{{yamcs_mdb.XTCE_NS}}}InputParameterInstanceRef")]
        assert refs and all(r in names or r in args for r in refs), refs
        # error codes: a parameter of a container of the failure report of that stage
        assert any(r.endswith("_error") for r in refs)
    # the router's verification reports of an accepted command are the stages' success subtypes
    from deorbit.fsw.commands import ChangeMode
    from deorbit.ground.commands import GroundLink
    from spacepackets.ecss.tm import PusTm

    router = Router({1: bytes(16)})
    router.register(ChangeMode, lambda c: None)
    packets = router.handle(GroundLink(bytes(16)).change_mode(0))
    subtypes = [PusTm.unpack(p, timestamp_len=7).message_subtype for p in packets
                if PusTm.unpack(p, timestamp_len=7).service == 1]
    assert subtypes == [stage for _, stage, _, _, _ in yamcs_mdb.VERIFIERS]
