"""Property-based, table-driven: every field of every scenario kind (the registry's kinds, and the power
and link files), enumerated from the pydantic models themselves, so a new field or a new kind is covered
without a new test. Whatever a field is given, validation accepts the scenario or raises one
ScenarioError whose problem names the field (or the section whose check the value broke); never another
exception, never "pydantic" or a traceback.

The shipped scenario of each kind is the base; a field it does not set is added (so optional fields are
fuzzed too). Example counts are small: the suite's cost is the number of fields, not the examples."""

from __future__ import annotations

import copy
import math
import tomllib
import types
import typing
from typing import Any, Literal, get_args, get_origin

import pytest
from conftest import SCENARIOS
from deorbit.errors import ScenarioError
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from pydantic import BaseModel

FEW = settings(max_examples=8, deadline=None, suppress_health_check=[HealthCheck.too_slow])

BASES = {  # kind -> the shipped scenario it is fuzzed from
    "orbit": "orbit/leo_400km_14d.toml",
    "p1": "p1/electrospray.toml",
    "p2": "p2/targeting.toml",
    "d3_faults": "d3/deployer.toml",
    "d3_attitude": "d3/detumble.toml",
    "mission": "d3/mission.toml",
    "power": "d3/power_worst.toml",
    "link": "d3/link.toml",
    "lifetime": "lifetime/delfi_pq_last_days.toml",
    "compliance": "compliance/d3_12u_700km.toml",
}


def _models() -> dict[str, type[BaseModel]]:
    from deorbit.analysis.link import LinkScenario
    from deorbit.analysis.power import PowerScenario
    from deorbit.sims.registry import find_kind, kind_names

    out = {name: find_kind(name).scenario_model for name in kind_names()}
    out.update(power=PowerScenario, link=LinkScenario)
    return out


MODELS = _models()


def _validate(kind: str, data: dict) -> None:
    """Validates ``data`` as the file of ``kind`` would be (ScenarioError on a problem)."""
    from deorbit.scenario import format_errors, scenario_from_dict
    from pydantic import ValidationError

    if kind in ("power", "link"):
        try:
            MODELS[kind].model_validate(data)
        except ValidationError as exc:
            raise ScenarioError(format_errors(exc, "fuzz.toml")) from None
        return
    scenario_from_dict(data, source="fuzz.toml")


def _leaf_type(annotation: Any) -> tuple[str, Any]:
    """What a field holds: ("model", cls), ("number", float|int), ("bool", None), ("literal", values),
    ("text", None), ("numbers", item type) for a list of numbers, ("other", annotation)."""
    args = [a for a in get_args(annotation) if a is not type(None)]
    origin = get_origin(annotation)
    if origin in (typing.Union, types.UnionType) and len(args) == 1:
        return _leaf_type(args[0])
    if origin is typing.Annotated:
        return _leaf_type(args[0])
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return "model", annotation
    if annotation is bool:
        return "bool", None
    if annotation in (int, float):
        return "number", annotation
    if annotation is str:
        return "text", None
    if origin is Literal:
        return "literal", get_args(annotation)
    if origin is list and args:
        what, detail = _leaf_type(args[0])
        if what == "number":
            return "numbers", detail
        if what == "model":
            return "items", detail
        if what == "literal":
            return "literals", detail
    return "other", annotation


def _fields(model: type[BaseModel], prefix: tuple = ()) -> list[tuple[tuple, str, Any]]:
    """Every leaf field of ``model`` as (path, what, detail), nested models followed."""
    out = []
    for name, info in model.model_fields.items():
        what, detail = _leaf_type(info.annotation)
        if what == "model":
            out += _fields(detail, (*prefix, name))
        elif what == "items":  # a list of tables: the fields of its first item
            out += _fields(detail, (*prefix, name, 0))
        else:
            out.append(((*prefix, name), what, detail))
    return out


def _base(kind: str) -> dict:
    return tomllib.loads((SCENARIOS / BASES[kind]).read_text())


def _set(data: dict, path: tuple, value: Any) -> dict:
    data = copy.deepcopy(data)
    node = data
    for key in path[:-1]:
        if isinstance(key, int):
            if not (isinstance(node, list) and len(node) > key):
                pytest.skip(f"the base has no {_dotted(path[:-1])}")
            node = node[key]
            continue
        node = node.setdefault(key, {})
        if not isinstance(node, (dict, list)):
            pytest.skip(f"{_dotted(path[:-1])} is not a table in the base")
    node[path[-1]] = value
    return data


def _dotted(path: tuple) -> str:
    return ".".join(map(str, path))


FIELDS = [
    (kind, path, what, detail)
    for kind, model in sorted(MODELS.items())
    for path, what, detail in _fields(model)
    if path != ("kind",)
]
NUMBER_FIELDS = [f for f in FIELDS if f[2] == "number"]
ENUM_FIELDS = [f for f in FIELDS if f[2] in ("literal", "bool")]
LIST_FIELDS = [f for f in FIELDS if f[2] == "numbers"]
TEXT_FIELDS = [f for f in FIELDS if f[2] == "text"]
CHOICE_LIST_FIELDS = [f for f in FIELDS if f[2] == "literals"]


def _one_problem(kind: str, data: dict, path: tuple) -> str:
    """The one problem line of the refusal of ``data``, which must name ``path`` or its section."""
    with pytest.raises(ScenarioError) as info:
        _validate(kind, data)
    return _check_problem(str(info.value), path)


def _check_problem(text: str, path: tuple, many: bool = False) -> str:
    """The problem lines of a refusal: one (or, for a list, one per bad item), each naming the field (as
    its place or in its sentence) or a check of a section above it."""
    assert "Traceback" not in text and "pydantic" not in text and "Value error" not in text, text
    lines = text.split("\n")  # (not splitlines: a control character in a quoted value is no line break)
    assert lines[0].endswith("1 problem(s)") or (many and lines[0].endswith("problem(s)")), text
    field = _dotted(path)
    for problem in (line.strip() for line in lines[1:]):
        name = problem.split(":", 1)[0]
        named = (
            name == field
            or name.startswith((field + "[", field + "."))
            or field in problem
            or path[-1] in problem.split(":", 1)[-1]
            or field.startswith(name.split("[")[0].rsplit(".", 1)[0])
            or name.split(".")[0] in _section_checks(path)
        )
        assert named, (path, text)
    return lines[1].strip()


def _section_checks(path: tuple) -> set[str]:
    """Sections whose cross-field checks a value of ``path`` may break (they name their own field)."""
    return {"orbit", "guidance", "simulation", "target", "mission", "propagation", "output", "control",
            "deployer", "profile", "truth", "refresh", "passes", "geometry", "noise", "battery", "device",
            "spacecraft", "attitude", "environment"}


def test_every_kind_has_a_base_and_the_bases_are_valid():
    assert set(BASES) == set(MODELS), "give each new kind a shipped scenario to fuzz from (BASES)"
    for kind in MODELS:
        _validate(kind, _base(kind))


def test_the_fields_are_found():
    assert len(NUMBER_FIELDS) > 150 and ENUM_FIELDS and LIST_FIELDS, (len(NUMBER_FIELDS), len(FIELDS))
    unknown = [(k, _dotted(p), d) for k, p, w, d in FIELDS if w == "other"]
    assert not unknown, f"fields of a type the harness cannot fuzz (teach _leaf_type): {unknown}"


INFINITY_MEANS_NONE = {"max_lifetime_change_days"}  # fields where inf is a documented value (no cap)
NON_NUMBERS = st.sampled_from([True, False, "2.6", "", "nan", "abc", [1.0], {"x": 1}])
NON_FINITE = st.sampled_from([math.nan, math.inf, -math.inf])
ANY_NUMBER = st.one_of(
    st.floats(allow_nan=False, allow_infinity=False),
    st.floats(min_value=-1e-300, max_value=1e-300),
    st.integers(min_value=-(10**20), max_value=10**20),
    st.sampled_from([0, 0.0, -0.0, 1e-9, 1e300, -1e300, 2**63, -1]),
)


@pytest.mark.parametrize("kind,path,what,detail", NUMBER_FIELDS, ids=lambda x: _dotted(x) if isinstance(x, tuple) else None)
def test_a_number_field_refuses_non_numbers_and_non_finite(kind, path, what, detail):
    base = _base(kind)
    for value in (True, "2.6", [1.0], math.nan, math.inf):
        if value == math.inf and path[-1] in INFINITY_MEANS_NONE:
            continue
        line = _one_problem(kind, _set(base, path, value), path)
        if isinstance(value, float) and detail is float:
            assert "finite" in line or "inf" in line, line


@pytest.mark.parametrize("kind,path,what,detail", NUMBER_FIELDS, ids=lambda x: _dotted(x) if isinstance(x, tuple) else None)
@FEW
@given(value=ANY_NUMBER)
def test_any_number_is_accepted_or_refused_naming_the_field(kind, path, what, detail, value):
    data = _set(_base(kind), path, value)
    try:
        scn = _validate(kind, data)
    except ScenarioError as exc:
        _check_problem(str(exc), path)
        return
    del scn


@pytest.mark.parametrize("kind,path,what,detail", ENUM_FIELDS, ids=lambda x: _dotted(x) if isinstance(x, tuple) else None)
@FEW
@given(value=st.one_of(st.text(max_size=12), st.integers(), st.floats(), st.none()))
def test_a_choice_or_switch_refuses_anything_else(kind, path, what, detail, value):
    allowed = (True, False) if what == "bool" else detail
    if value in allowed and type(value) is type(allowed[0]):
        return
    if value is None and path[-1] in {"terminal_cb_m2_kg"}:
        return
    data = _set(_base(kind), path, value)
    try:
        _validate(kind, data)
    except ScenarioError as exc:
        _check_problem(str(exc), path)
        return
    assert value is None, (path, value)  # only an optional field may be left out (None: the default)


@pytest.mark.parametrize("kind,path,what,detail", LIST_FIELDS, ids=lambda x: _dotted(x) if isinstance(x, tuple) else None)
@FEW
@given(value=st.lists(st.one_of(ANY_NUMBER, NON_FINITE, NON_NUMBERS), max_size=20))
def test_a_list_of_numbers_is_accepted_or_refused_naming_the_field(kind, path, what, detail, value):
    data = _set(_base(kind), path, value)
    try:
        _validate(kind, data)
    except ScenarioError as exc:
        _check_problem(str(exc), path, many=True)
        return
    assert all(isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) for v in value)


@pytest.mark.parametrize("kind,path,what,detail", TEXT_FIELDS, ids=lambda x: _dotted(x) if isinstance(x, tuple) else None)
@FEW
@given(value=st.one_of(st.text(max_size=40), st.integers(), st.booleans()))
def test_a_text_field_is_accepted_or_refused_naming_the_field(kind, path, what, detail, value):
    data = _set(_base(kind), path, value)
    try:
        _validate(kind, data)
    except ScenarioError as exc:
        _check_problem(str(exc), path)
        return
    assert isinstance(value, str)


@pytest.mark.parametrize("kind,path,what,detail", CHOICE_LIST_FIELDS, ids=lambda x: _dotted(x) if isinstance(x, tuple) else None)
@FEW
@given(value=st.lists(st.one_of(st.text(max_size=10), st.integers()), max_size=5))
def test_a_list_of_choices_is_accepted_or_refused_naming_the_field(kind, path, what, detail, value):
    data = _set(_base(kind), path, value)
    try:
        _validate(kind, data)
    except ScenarioError as exc:
        _check_problem(str(exc), path, many=True)
        return
    assert all(v in detail for v in value), value
