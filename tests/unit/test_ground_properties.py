"""Property tests of every `deorbit ground` input: whatever the text of a flag or the bytes of a key or
sequence file, it is taken (and then well formed) or refused with the flag's name, never anything else."""

from __future__ import annotations

import argparse
import math
import urllib.parse

import pytest
from deorbit.cli_helpers import port
from deorbit.errors import InputError
from deorbit.ground import cli
from deorbit.ground.commands import read_key_file
from hypothesis import given, settings
from hypothesis import strategies as st

TEXT = st.text(max_size=60) | st.sampled_from(["http://127.0.0.1:8090/", "http://[::1]:8090/", "https://x/",
                                                "http://[::1", "notaurl", "", "0", "-1", "1e400", "nan", "inf",
                                                "/D3/power/battery_voltage_V", "3600", "3600.5", "65536"])


def _takes(parse, text):
    try:
        return parse(text), None
    except argparse.ArgumentTypeError as err:
        return None, str(err)


@settings(max_examples=150, deadline=None)
@given(TEXT)
def test_url(text):
    value, err = _takes(cli.url, text)
    if err is None:
        parts = urllib.parse.urlsplit(value)
        assert parts.scheme in ("http", "https") and parts.hostname and (parts.port is None or parts.port > 0)
    else:
        assert "allowed: an http:// address" in err


@settings(max_examples=150, deadline=None)
@given(TEXT)
def test_parameter(text):
    value, err = _takes(cli._parameter, text)
    assert (err is None and value.startswith("/") and set(value) <= cli._PARAMETER_CHARS) or "parameter name" in err


@settings(max_examples=150, deadline=None)
@given(TEXT, st.sampled_from(["_timeout", "_limit", "_key_id", "_port"]))
def test_numbers(text, parse):
    value, err = _takes(port if parse == "_port" else getattr(cli, parse), text)  # (--port: the shared parser)
    if err is None:
        bounds = {"_timeout": (0.0, cli.MAX_TIMEOUT_S), "_limit": (1, cli.MAX_TM_LIMIT), "_key_id": (0, 0xFFFF),
                  "_port": (1, 65535)}[parse]
        assert math.isfinite(value) and bounds[0] <= value <= bounds[1] and (value > 0 or parse != "_timeout")
    else:
        assert "must be" in err


@settings(max_examples=100, deadline=None)
@given(st.binary(max_size=200) | st.text(alphabet="0123456789abcdefABCDEF \n#x", max_size=200).map(str.encode))
def test_key_file(tmp_path_factory, data):
    path = tmp_path_factory.mktemp("key") / "key"
    path.write_bytes(data)
    try:
        key = read_key_file(path)
    except InputError as err:
        assert "--key-file" in str(err)
    else:
        assert len(key) >= 16


@settings(max_examples=100, deadline=None)
@given(st.binary(max_size=100) | st.sampled_from([b'{"next_sequence": 5}', b'{"next_sequence": "5"}',
                                                  b'{"next_sequence": 1e400}', b'{"next_sequence": true}',
                                                  b'{"next_sequence": -1}', b'[]', b'{"next_sequence": 4294967295}']))
def test_sequence_file(tmp_path_factory, data):
    path = tmp_path_factory.mktemp("seq") / "seq"
    path.write_bytes(data)
    try:
        value = cli._read_sequence(path)
    except InputError as err:
        assert "--sequence-file" in str(err)
    else:
        assert type(value) is int and 1 <= value <= 2**32 - 1


@pytest.mark.parametrize("text", ["http://127.0.0.1:8090/", "http://[::1]:8090/", "http://localhost/"])
def test_good_addresses_are_taken(text):
    assert cli.url(text) == text
