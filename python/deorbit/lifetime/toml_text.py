"""A small TOML writer for the files a lifetime prediction writes for the campaign engine (flat keys, tables
of scalars and lists, arrays of tables): enough for its base scenario and campaign file, nothing more."""

from __future__ import annotations

import json
import math
from typing import Any


def _value(x: Any) -> str:
    if isinstance(x, bool):
        return "true" if x else "false"
    if isinstance(x, int):
        return str(x)
    if isinstance(x, float):
        if not math.isfinite(x):
            raise ValueError(f"TOML cannot hold {x!r} here")
        return repr(x)
    if isinstance(x, str):
        return json.dumps(x)  # a JSON string is a valid TOML basic string
    if isinstance(x, (list, tuple)):
        return "[" + ", ".join(_value(v) for v in x) + "]"
    raise TypeError(f"cannot write {type(x).__name__} as TOML")


def toml_text(data: dict[str, Any]) -> str:
    """TOML text of ``data``: scalars and lists first, then tables (dicts), then arrays of tables."""
    lines = [f"{k} = {_value(v)}" for k, v in data.items() if not isinstance(v, dict) and not _tables(v)]
    for k, v in data.items():
        if isinstance(v, dict):
            lines += ["", f"[{k}]"] + [f"{kk} = {_value(vv)}" for kk, vv in v.items()]
    for k, v in data.items():
        if _tables(v):
            for item in v:
                lines += ["", f"[[{k}]]"] + [f"{kk} = {_value(vv)}" for kk, vv in item.items()]
    return "\n".join(lines) + "\n"


def _tables(v: Any) -> bool:
    return isinstance(v, list) and bool(v) and all(isinstance(i, dict) for i in v)


__all__ = ["toml_text"]
