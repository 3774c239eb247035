"""What real tracking archives contain (issue 20, item 1): each case a small file made from the shipped Delfi-PQ
history (the real lines, re-arranged or re-encoded as archives deliver them), read to the same sets as the
clean file, or refused with one message naming the file and the line."""

from __future__ import annotations

import pytest
from conftest import ROOT
from deorbit.lifetime.tle import TrackingDataError, read_tracking, tle_checksum

PQ = ROOT / "data" / "tle" / "delfi-pq_51074.tle"


def _pq_sets(n: int, start: int = -40) -> list[tuple[str, str]]:
    lines = [x.strip() for x in PQ.read_text().splitlines() if x.strip()]
    pairs = list(zip(lines[0::2], lines[1::2], strict=True))
    out: list[tuple[str, str]] = []
    for pair in pairs[start:]:
        if not out or out[-1] != pair:
            out.append(pair)
    return out[:n]


def _epochs(hist):
    return [s.epoch_utc for s in hist.sets]


@pytest.fixture
def clean(tmp_path):
    sets = _pq_sets(12)
    p = tmp_path / "clean.tle"
    p.write_text("".join(f"{a}\n{b}\n" for a, b in sets))
    return sets, read_tracking(p)


def test_space_track_3le_crlf_bom_and_blanks(tmp_path, clean):
    """'0 NAME' lines, CRLF line ends, a byte-order mark, blanks after (and before) lines, blank lines."""
    sets, ref = clean
    body = "".join(f"0 DELFI-PQ   \r\n  {a}  \r\n{b}\t\r\n\r\n" for a, b in sets)
    p = tmp_path / "st.3le"
    p.write_bytes(b"\xef\xbb\xbf" + body.encode())
    hist = read_tracking(p)
    assert _epochs(hist) == _epochs(ref)
    assert hist.name == "DELFI-PQ"
    assert hist.sets[0].line == 2


def test_old_mac_line_ends(tmp_path, clean):
    sets, ref = clean
    p = tmp_path / "cr.tle"
    p.write_bytes("".join(f"{a}\r{b}\r" for a, b in sets).encode())
    assert _epochs(read_tracking(p)) == _epochs(ref)


def test_newest_first_file_is_read_in_time_order(tmp_path, clean):
    sets, ref = clean
    p = tmp_path / "desc.tle"
    p.write_text("".join(f"{a}\n{b}\n" for a, b in reversed(sets)))
    hist = read_tracking(p)
    assert hist.reversed_order
    assert _epochs(hist) == _epochs(ref)


def test_repeats_and_reissues_in_the_last_days(tmp_path, clean):
    """Each set published twice, and one re-issued with other elements at the same epoch (the later wins)."""
    sets, ref = clean
    a, b = sets[5]
    b2 = b[:52] + f"{float(b[52:63]) + 1e-6:11.8f}" + b[63:68]
    b2 += str(tle_checksum(b2))
    text = ""
    for k, (x, y) in enumerate(sets):
        text += f"{x}\n{y}\n{x}\n{y}\n"
        if k == 5:
            text += f"{a}\n{b2}\n"
    p = tmp_path / "rep.tle"
    p.write_text(text)
    hist = read_tracking(p)
    assert _epochs(hist) == _epochs(ref)
    assert hist.duplicates_dropped == len(sets) and hist.superseded == 1
    assert hist.sets[5].line == 4 * 6 + 1  # the re-issue's line 1 (after the twelve lines of sets 0-5)
    assert hist.sets[5].mean_motion_rev_day == pytest.approx(float(b2[52:63]))


def test_a_set_sgp4_rejects_is_skipped_and_logged(tmp_path, clean, caplog):
    """A set whose orbit SGP4 finds inside the Earth (error 6, decayed) is skipped, the rest kept."""
    sets, ref = clean
    a, b = sets[-1]
    bad2 = b[:52] + "17.50000000" + b[63:68]  # a mean motion that puts the orbit inside the Earth
    bad2 += str(tle_checksum(bad2))
    p = tmp_path / "dec.tle"
    p.write_text("".join(f"{x}\n{y}\n" for x, y in sets[:-1]) + f"{a}\n{bad2}\n")
    with caplog.at_level("WARNING", logger="deorbit.lifetime"):
        hist = read_tracking(p)
    assert _epochs(hist) == _epochs(ref)[:-1]
    assert len(hist.skipped) == 1 and hist.skipped[0][0] == 2 * len(sets) - 1
    assert "SGP4 rejects" in caplog.text and f"line {2 * len(sets) - 1}" in caplog.text


def test_only_rejected_sets_is_one_message(tmp_path, clean):
    sets, _ = clean
    a, b = sets[0]
    bad2 = b[:52] + "17.50000000" + b[63:68]
    bad2 += str(tle_checksum(bad2))
    p = tmp_path / "all.tle"
    p.write_text(f"{a}\n{bad2}\n")
    with pytest.raises(
        TrackingDataError, match=r"all.tle: no usable element set: SGP4 rejects every one .*line 1"
    ):
        read_tracking(p)


def test_mixed_order_is_refused_naming_the_line(tmp_path, clean):
    sets, _ = clean
    order = [0, 1, 2, 4, 3, 5]
    p = tmp_path / "mix.tle"
    p.write_text("".join(f"{sets[k][0]}\n{sets[k][1]}\n" for k in order))
    with pytest.raises(
        TrackingDataError, match=r"mix.tle: line 9: epoch .* is before the epoch of the previous"
    ):
        read_tracking(p)
