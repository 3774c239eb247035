"""Property tests over campaign file contents, manifests and chunk bytes: whatever a field holds, loading
either succeeds or raises CampaignError naming the field (or file); never another exception."""

from __future__ import annotations

import json
import math
import shutil
import tempfile
from pathlib import Path

import pytest
from deorbit.campaign import CampaignError, load_campaign, resume_campaign, run_campaign, summarize
from deorbit.campaign.physical import check_campaign
from deorbit.campaign.store import chunk_files
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from test_campaign_support import write_campaign

pytestmark = pytest.mark.usefixtures("dummy_kind")

SETTINGS = settings(
    max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)

HEADER_FIELDS = ("runs", "seed", "chunk_size", "description", "base", "checks", "overrides")
DISPERSION_FIELDS = (
    "path",
    "distribution",
    "low",
    "high",
    "apply",
    "scale",
    "per_axis",
    "label",
    "mean",
    "std",
    "values",
    "weights",
)

scalars = st.one_of(
    st.booleans(),
    st.integers(min_value=-(2**63), max_value=2**63 - 1),
    st.floats(allow_nan=True, allow_infinity=True),
    st.text(max_size=12),
)
values = st.one_of(
    scalars,
    st.lists(scalars, max_size=4),
    st.dictionaries(st.from_regex(r"[a-z_]{1,6}", fullmatch=True), scalars, max_size=3),
)


def toml_value(value) -> str:
    """``value`` written as a TOML value (inline tables for dicts)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if math.isnan(value):
            return "nan"
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
        return repr(value)
    if isinstance(value, str):  # a TOML basic string: controls, quote and backslash escaped
        return (
            '"' + "".join(c if c >= " " and c not in '"\\\x7f' else f"\\u{ord(c):04x}" for c in value) + '"'
        )
    if isinstance(value, list):
        return "[" + ", ".join(toml_value(v) for v in value) + "]"
    return "{" + ", ".join(f"{k} = {toml_value(v)}" for k, v in value.items()) + "}"


def campaign_text(header: dict, dispersion: dict) -> str:
    lines = [f"{key} = {toml_value(value)}" for key, value in header.items()]
    lines.append("[[dispersion]]")
    lines += [f"{key} = {toml_value(value)}" for key, value in dispersion.items()]
    return "\n".join(lines) + "\n"


MAX_CHECKED_RUNS = 50
GOOD_HEADER = {"base": "base.toml", "runs": 4, "seed": 3}
GOOD_DISPERSIONS = {
    "uniform": {
        "path": "spacecraft.mass_kg",
        "distribution": "uniform",
        "low": -0.1,
        "high": 0.1,
        "apply": "multiplicative",
    },
    "normal": {
        "path": "attitude.rate_rad_s",
        "distribution": "normal",
        "mean": 0.0,
        "std": 0.01,
        "apply": "replace",
        "per_axis": True,
    },
    "choice": {
        "path": "orbit.inclination_deg",
        "distribution": "choice",
        "values": [60.0, 65.0],
        "weights": [1.0, 2.0],
        "apply": "replace",
    },
    "quaternion": {"path": "attitude.quaternion", "distribution": "random_quaternion"},
}


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    folder = tmp_path_factory.mktemp("props")
    write_campaign(folder)  # base.toml
    return folder


def _load(folder: Path, text: str):
    path = folder / "campaign.toml"
    path.write_text(text, encoding="utf-8")
    spec = load_campaign(path)
    if spec.runs <= MAX_CHECKED_RUNS:  # (every run's draw is checked: about 1 ms a run)
        check_campaign(spec)  # the physical checks of the corners and of every run's draw
    return spec


@SETTINGS
@given(field=st.sampled_from(HEADER_FIELDS), value=values, kind=st.sampled_from(sorted(GOOD_DISPERSIONS)))
def test_any_header_value_loads_or_is_refused_naming_the_field(folder, field, value, kind):
    header = dict(GOOD_HEADER, **{field: value})
    try:
        _load(folder, campaign_text(header, GOOD_DISPERSIONS[kind]))
    except CampaignError as exc:
        message = str(exc)
        assert field in message or (field == "base" and "base scenario" in message), message
    # any other exception fails the test


@SETTINGS
@given(kind=st.sampled_from(sorted(GOOD_DISPERSIONS)), field=st.sampled_from(DISPERSION_FIELDS), value=values)
def test_any_dispersion_value_loads_or_is_refused_naming_the_dispersion(folder, kind, field, value):
    dispersion = dict(GOOD_DISPERSIONS[kind], **{field: value})
    try:
        _load(folder, campaign_text(GOOD_HEADER, dispersion))
    except CampaignError as exc:
        message = str(exc)
        assert "dispersion[0]" in message or "dispersions involved" in message, message
        if "dispersions involved" not in message and field not in ("path", "distribution"):
            assert field in message or "Input tag" in message or "field" in message, message


@SETTINGS
@given(value=values)
def test_any_override_loads_or_is_refused_naming_it(folder, value):
    text = campaign_text(
        dict(GOOD_HEADER, overrides={"spacecraft": {"mass_kg": 0}}), GOOD_DISPERSIONS["quaternion"]
    ).replace(
        "overrides = {spacecraft = {mass_kg = 0}}",
        f'overrides = {{ "spacecraft.mass_kg" = {toml_value(value)} }}',
    )
    try:
        _load(folder, text)
    except CampaignError as exc:
        assert "spacecraft.mass_kg" in str(exc), str(exc)


@pytest.fixture(scope="module")
def finished(tmp_path_factory, dummy_kind):
    folder = tmp_path_factory.mktemp("props_finished")
    run_campaign(
        write_campaign(folder, runs=6), folder / "out", backend="serial", progress=False, chunk_size=2
    )
    return folder / "out"


MANIFEST_KEYS = ("format", "campaign_text", "base_text", "kind", "runner", "seed", "runs", "sessions")


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(key=st.sampled_from(MANIFEST_KEYS), value=values | st.none())
def test_any_manifest_value_summarizes_resumes_or_is_refused_naming_the_manifest(finished, key, value):
    with tempfile.TemporaryDirectory() as scratch:
        out = Path(scratch) / "out"
        shutil.copytree(finished, out)
        manifest = json.loads((out / "manifest.json").read_text(encoding="utf-8"))
        manifest[key] = value
        (out / "manifest.json").write_text(json.dumps(manifest), encoding="utf-8")
        for call in (lambda: summarize(out), lambda: resume_campaign(out, backend="serial", progress=False)):
            try:
                call()
            except CampaignError as exc:
                assert "manifest.json" in str(exc) or key == "runner", str(exc)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(data=st.data())
def test_any_damage_to_a_chunk_is_named_or_harmless(finished, data):
    with tempfile.TemporaryDirectory() as scratch:
        out = Path(scratch) / "out"
        shutil.copytree(finished, out)
        victim = chunk_files(out)[data.draw(st.integers(0, 2), label="chunk")]
        raw = bytearray(victim.read_bytes())
        if data.draw(st.booleans(), label="truncate"):
            raw = raw[: data.draw(st.integers(0, len(raw) - 1), label="length")]
        else:
            for _ in range(data.draw(st.integers(1, 4), label="flips")):
                raw[data.draw(st.integers(0, len(raw) - 1), label="at")] ^= data.draw(st.integers(1, 255))
        victim.write_bytes(bytes(raw))
        try:
            summary = summarize(out)
        except CampaignError as exc:
            assert victim.name in str(exc), str(exc)
        else:
            assert summary["finished"] == 6  # a change that does not touch the data read
