"""Tracking-data input (issue 20, item 1): TLE / 3LE and CCSDS OMM (KVN, XML), and one message naming the file
and the line for every kind of bad input."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from conftest import ROOT
from deorbit.lifetime import omm as omm_mod
from deorbit.lifetime import tle as tle_mod
from deorbit.lifetime.tle import TrackingDataError, read_tracking, tle_checksum, utc

PQ = ROOT / "data" / "tle" / "delfi-pq_51074.tle"
L1 = "1 51074U 22002CU  24006.49812863  .14378782  25543-5  45989-3 0  9998"
L2 = "2 51074  97.4031  91.8532 0011803 282.1666  77.8312 16.43820293110586"
E1 = "1 51074U 22002CU  24005.88590013  .06428701  24679-5  17824-2 0  9993"
E2 = "2 51074  97.4068  91.1407 0008956 287.4539  72.5774 16.27848290110484"
OTHER1 = "1 39428U 13066N   15292.74777348  .00001718  00000-0  28932-3 0  9992"
OTHER2 = "2 39428  97.7019 334.1891 0124856 134.5986 226.5489 14.65703509101987"


def _write(tmp_path, name, *lines):
    p = tmp_path / name
    p.write_text("\n".join(lines) + "\n")
    return p


def test_checksums_of_the_shipped_lines():
    for line in (L1, L2, E1, E2, OTHER1, OTHER2):
        assert tle_checksum(line) == int(line[68])


def test_shipped_histories_read_in_time_order():
    hist = read_tracking(PQ)
    assert hist.object_id == "51074"
    assert len(hist) + hist.duplicates_dropped == 1668  # the README's count of sets
    epochs = hist.epochs
    assert all(b > a for a, b in itertools.pairwise(epochs))
    assert epochs[-1] == utc("2024-01-06T11:57:18.313632Z")


def test_delfi_n3xt_history_with_reformatted_repeats():
    hist = read_tracking(ROOT / "data" / "tle" / "delfi-n3xt_39428.tle")
    assert hist.object_id == "39428"
    assert len(hist) + hist.duplicates_dropped == 7283  # the README's count; 566 repeats, some re-formatted
    assert hist.duplicates_dropped == 566
    assert hist.epochs[-1] == utc("2024-05-01T18:01:22.296000Z")


@pytest.mark.parametrize(
    ("name", "object_id", "sets", "last"),
    [
        ("delfi-c3_32789.tle", "32789", 312, "2023-11-12T14:34:00.637248Z"),
        ("cz5b-y2_48275.tle", "48275", 32, "2021-05-08T20:34:12.100800Z"),
        ("cz5b-y1_45601.tle", "45601", 32, "2020-05-11T13:31:00.765984Z"),
    ],
)
def test_added_real_decays_read_in_time_order(name, object_id, sets, last):
    """The histories of data/PROVENANCE.md: one object each, strictly increasing epochs, the final sets low."""
    hist = read_tracking(ROOT / "data" / "tle" / name)
    assert hist.object_id == object_id and len(hist) == sets
    assert all(b > a for a, b in itertools.pairwise(hist.epochs))
    assert hist.epochs[-1] == utc(last)
    n = hist.latest().mean_motion_rev_day
    a_km = (398600.4418 / (n * 2 * np.pi / 86400) ** 2) ** (1 / 3)
    assert a_km - 6378.137 < 250.0  # the last set's mean altitude: within two days of re-entry


def test_3le_names_blank_lines_and_repeats(tmp_path):
    p = _write(tmp_path, "x.tle", "", "0 DELFI-PQ", E1, E2, "", "DELFI-PQ", L1, L2, L1, L2, "")
    hist = read_tracking(p)
    assert len(hist) == 2 and hist.duplicates_dropped == 1
    assert hist.name == "DELFI-PQ"
    assert [s.line for s in hist.sets] == [3, 7]


@pytest.mark.parametrize(
    ("lines", "line", "words"),
    [
        ((E1, E2[:-1] + "0"), 2, "checksum error"),
        ((E1[:60], E2), 1, "must have 69 characters, this one has 60"),
        ((E1, E2, OTHER1, OTHER2), 3, "one object per file"),
        ((E1, E2, L1, L2, E1, E2), 5, "is before the epoch of the previous element set (line 3"),
        ((E2,), 1, "line 2 without the line 1"),
        ((E1, "DELFI"), 1, "not followed by its line 2"),
        (("NAME", "OTHER NAME"), 2, "expected line 1 of an element set after the name line"),
        (
            (E1, E2[:2] + "39428" + E2[7:-1] + str(tle_checksum(E2[:2] + "39428" + E2[7:]))),
            2,
            "line 2 is of object",
        ),
    ],
    ids=[
        "checksum",
        "length",
        "two-objects",
        "out-of-order",
        "orphan-line-2",
        "no-line-2",
        "name-name",
        "l1-l2",
    ],
)
def test_bad_tle_names_file_and_line(tmp_path, lines, line, words):
    p = _write(tmp_path, "bad.tle", *lines)
    with pytest.raises(TrackingDataError) as err:
        read_tracking(p)
    msg = str(err.value)
    assert msg.startswith(f"{p}: line {line}: "), msg
    assert words in msg


def test_same_epoch_reissued_set_supersedes(tmp_path):
    """A set re-issued with the previous one's epoch and other elements (as in the CZ-5B history) replaces it."""
    changed = E2[:28] + "1" + E2[29:-1]  # another eccentricity
    changed += str(tle_checksum(changed))
    p = _write(tmp_path, "dup.tle", E1, E2, E1, changed, L1, L2)
    hist = read_tracking(p)
    assert len(hist) == 2 and hist.superseded == 1 and hist.duplicates_dropped == 0
    assert [s.line for s in hist.sets] == [3, 5]
    assert hist.sets[0].satrec.ecco == pytest.approx(float("0." + changed[26:33]))


def test_real_cz5b_history_with_reissued_sets():
    """The shipped CZ-5B Y1 history holds a re-issue (two sets with epoch 20127.97163262)."""
    hist = read_tracking(ROOT / "data" / "tle" / "cz5b-y1_45601.tle")
    assert len(hist) == 32 and hist.superseded == 1
    assert all(b > a for a, b in itertools.pairwise(hist.epochs))


def test_no_set_at_or_before_the_epoch(tmp_path):
    hist = read_tracking(_write(tmp_path, "x.tle", E1, E2, L1, L2))
    assert len(hist.up_to(utc("2024-01-06T00:00:00Z"))) == 1
    with pytest.raises(
        TrackingDataError, match=r"x.tle: no element set at or before 2024-01-05T00:00:00.000Z .*line 1"
    ):
        hist.up_to(utc("2024-01-05T00:00:00Z"))


def test_file_size_is_bounded_before_reading(tmp_path, monkeypatch):
    p = _write(tmp_path, "big.tle", E1, E2)
    monkeypatch.setattr(tle_mod, "MAX_FILE_BYTES", 100)
    with pytest.raises(TrackingDataError, match=r"has 140 bytes; at most 100 are read"):
        read_tracking(p)


def test_missing_and_binary_files(tmp_path):
    with pytest.raises(TrackingDataError, match="cannot read it"):
        read_tracking(tmp_path / "none.tle")
    b = tmp_path / "bin.tle"
    b.write_bytes(b"1 2\n\xff\xfe")
    with pytest.raises(TrackingDataError, match=r"line 2: not ASCII/UTF-8"):
        read_tracking(b)


KVN = """CCSDS_OMM_VERS = 2.0
CREATION_DATE = 2024-01-06T20:00:00
ORIGINATOR = TEST
OBJECT_NAME = DELFI-PQ
OBJECT_ID = 2022-002CU
CENTER_NAME = EARTH
REF_FRAME = TEME
TIME_SYSTEM = UTC
MEAN_ELEMENT_THEORY = SGP4
COMMENT the last element set of the shipped history, written as an OMM
EPOCH = 2024-01-06T11:57:18.313632
MEAN_MOTION = 16.43820293 [rev/day]
ECCENTRICITY = 0.0011803
INCLINATION = 97.4031 [deg]
RA_OF_ASC_NODE = 91.8532 [deg]
ARG_OF_PERICENTER = 282.1666 [deg]
MEAN_ANOMALY = 77.8312 [deg]
EPHEMERIS_TYPE = 0
CLASSIFICATION_TYPE = U
NORAD_CAT_ID = 51074
ELEMENT_SET_NO = 999
REV_AT_EPOCH = 11058
BSTAR = 0.00045989 [1/ER]
MEAN_MOTION_DOT = 0.14378782 [rev/day**2]
MEAN_MOTION_DDOT = 0.0000025543 [rev/day**3]
"""


def _xml(fields: str, doctype: str = "") -> str:
    return f"""<?xml version="1.0" encoding="UTF-8"?>{doctype}
<ndm><omm id="CCSDS_OMM_VERS" version="2.0"><header><CREATION_DATE>2024-01-06T20:00:00</CREATION_DATE></header>
<body><segment><metadata><OBJECT_NAME>DELFI-PQ</OBJECT_NAME><REF_FRAME>TEME</REF_FRAME>
<TIME_SYSTEM>UTC</TIME_SYSTEM><MEAN_ELEMENT_THEORY>SGP4</MEAN_ELEMENT_THEORY></metadata>
<data><meanElements>{fields}
</meanElements></data></segment></body></omm></ndm>
"""


XML_FIELDS = """<EPOCH>2024-01-06T11:57:18.313632</EPOCH><MEAN_MOTION>16.43820293</MEAN_MOTION>
<ECCENTRICITY>0.0011803</ECCENTRICITY><INCLINATION>97.4031</INCLINATION><RA_OF_ASC_NODE>91.8532</RA_OF_ASC_NODE>
<ARG_OF_PERICENTER>282.1666</ARG_OF_PERICENTER><MEAN_ANOMALY>77.8312</MEAN_ANOMALY>
<NORAD_CAT_ID>51074</NORAD_CAT_ID><BSTAR>0.00045989</BSTAR><MEAN_MOTION_DOT>0.14378782</MEAN_MOTION_DOT>
<MEAN_MOTION_DDOT>0.0000025543</MEAN_MOTION_DDOT>"""


def _state_difference_m(a, b) -> float:
    t = utc("2024-01-06T13:00:00Z")
    return float(np.linalg.norm(a.sets[-1].teme_state(t)[0] - b.sets[-1].teme_state(t)[0]))


@pytest.mark.parametrize("fmt", ["kvn", "xml"])
def test_omm_gives_the_tle_state(tmp_path, fmt):
    tle = read_tracking(_write(tmp_path, "x.tle", L1, L2))
    p = tmp_path / f"x.{fmt}"
    p.write_text(KVN if fmt == "kvn" else _xml(XML_FIELDS))
    omm = read_tracking(p)
    assert omm.object_id == "51074" and omm.name == "DELFI-PQ"
    assert omm.sets[0].epoch_utc == tle.sets[0].epoch_utc
    # the same elements: the same SGP4 state an hour later (the TLE's 8-digit epoch differs by < 1 ms)
    assert _state_difference_m(tle, omm) < 10.0


def test_kvn_errors_name_the_line(tmp_path):
    p = tmp_path / "bad.kvn"
    p.write_text(KVN.replace("ECCENTRICITY = 0.0011803", "ECCENTRICITY = zero"))
    with pytest.raises(
        TrackingDataError, match=r"bad.kvn: line 13: ECCENTRICITY must be a number, got 'zero'"
    ):
        read_tracking(p)
    p.write_text(KVN.replace("BSTAR = 0.00045989 [1/ER]\n", ""))
    with pytest.raises(TrackingDataError, match=r"line 1: the OMM has no BSTAR"):
        read_tracking(p)
    p.write_text(KVN.replace("REF_FRAME = TEME", "REF_FRAME = GCRF"))
    with pytest.raises(TrackingDataError, match=r"line 7: REF_FRAME must be TEME, got 'GCRF'"):
        read_tracking(p)
    p.write_text(KVN + "this is not a keyword line\n")
    with pytest.raises(TrackingDataError, match=r"line 26: expected 'KEYWORD = value'"):
        read_tracking(p)


def test_omms_out_of_order(tmp_path):
    later = KVN
    earlier = KVN.replace("EPOCH = 2024-01-06T11:57:18.313632", "EPOCH = 2024-01-05T21:15:41.771232")
    p = tmp_path / "two.kvn"
    p.write_text(later + earlier)
    assert read_tracking(p).reversed_order  # newest first: read backwards
    p.write_text(earlier + later + earlier)
    with pytest.raises(
        TrackingDataError, match=r"two.kvn: line 51: epoch 2024-01-05T21:15:41.771Z is before"
    ):
        read_tracking(p)


def test_xml_errors(tmp_path):
    p = tmp_path / "bad.xml"
    p.write_text(_xml(XML_FIELDS, '<!DOCTYPE ndm [<!ENTITY x "y">]>'))
    with pytest.raises(TrackingDataError, match=r"document type declarations are not accepted"):
        read_tracking(p)
    p.write_text(_xml(XML_FIELDS).replace("</meanElements>", ""))
    with pytest.raises(TrackingDataError, match=r"bad.xml: line \d+: not well-formed XML"):
        read_tracking(p)
    p.write_text(
        _xml(XML_FIELDS.replace("<INCLINATION>97.4031</INCLINATION>", "<INCLINATION>x</INCLINATION>"))
    )
    with pytest.raises(TrackingDataError, match=r"bad.xml: line 6: INCLINATION must be a number"):
        read_tracking(p)


def test_omm_module_names():
    assert "BSTAR" in omm_mod.REQUIRED


def test_omm_sgp4_rejected_message_is_skipped(tmp_path):
    """An OMM whose orbit SGP4 finds inside the Earth (mean motion 17.5 rev/day) is skipped, as in a TLE file."""
    bad = KVN.replace("EPOCH = 2024-01-06T11:57:18.313632", "EPOCH = 2024-01-07T11:57:18.313632").replace(
        "MEAN_MOTION = 16.43820293", "MEAN_MOTION = 17.50000000"
    )
    p = tmp_path / "skip.kvn"
    p.write_text(KVN + bad)
    hist = read_tracking(p)
    assert len(hist) == 1 and len(hist.skipped) == 1 and hist.skipped[0][0] == 26
    p.write_text(bad)
    with pytest.raises(TrackingDataError, match=r"skip.kvn: no usable OMM: SGP4 rejects every one"):
        read_tracking(p)


def test_a_leap_second_is_taken_on_its_day_and_refused_on_others():
    from datetime import UTC, datetime

    from deorbit.errors import InputError
    from deorbit.lifetime.tle import utc

    assert utc("2016-12-31T23:59:60Z") == datetime(2017, 1, 1, tzinfo=UTC)  # the instant that ends it
    assert utc("2016-12-31T23:59:60.5Z") == datetime(2017, 1, 1, tzinfo=UTC)
    with pytest.raises(InputError, match="has no leap second"):
        utc("2017-06-30T23:59:60Z")
