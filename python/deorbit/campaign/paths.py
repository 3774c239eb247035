"""Typed dotted paths into a scenario dictionary (``spacecraft.inertia_kg_m2.xx``).

A path is written as text once, in the campaign TOML; it is parsed into a :class:`ParameterPath` when the
file is loaded and resolved against the base scenario before any run, so a misspelt field is reported up
front. Segments are TOML bare keys; a segment made only of digits indexes a list (``thrusters.0.thrust_mN``).
"""

from __future__ import annotations

import difflib
import re
from dataclasses import dataclass
from typing import Any

_SEGMENT = re.compile(r"^[A-Za-z0-9_-]+$")


class PathError(LookupError):
    """A path does not resolve in a scenario; the message says where it stopped."""


@dataclass(frozen=True)
class ParameterPath:
    """A parsed dotted path: a tuple of dictionary keys (or list indices for digit-only segments)."""

    keys: tuple[str, ...]

    @classmethod
    def parse(cls, text: str) -> ParameterPath:
        """Parse ``a.b.c``; raise ``ValueError`` on an empty or malformed path."""
        if not isinstance(text, str) or not text.strip():
            raise ValueError("a parameter path must be a non-empty dotted name such as 'spacecraft.mass_kg'")
        keys = tuple(text.strip().split("."))
        for key in keys:
            if not _SEGMENT.match(key):
                raise ValueError(
                    f"path {text!r}: segment {key!r} is not a bare TOML key "
                    "(letters, digits, '_' and '-', separated by '.')"
                )
        return cls(keys)

    def __str__(self) -> str:
        return ".".join(self.keys)

    def startswith(self, other: ParameterPath) -> bool:
        """Whether ``other`` is this path or one of its ancestors."""
        return self.keys[: len(other.keys)] == other.keys

    def get(self, scenario: Any) -> Any:
        """The value at this path; :class:`PathError` naming the failing segment if absent."""
        node = scenario
        for depth, key in enumerate(self.keys):
            node = _step(node, key, self.keys[:depth])
        return node

    def find(self, scenario: Any, default: Any = None) -> Any:
        """The value at this path, or ``default`` where it does not resolve (no message is built: for the
        per-run checks, which look up fields that most kinds do not have)."""
        node = scenario
        for key in self.keys:
            if isinstance(node, dict):
                if key not in node:
                    return default
                node = node[key]
            elif isinstance(node, list) and key.isdigit() and int(key) < len(node):
                node = node[int(key)]
            else:
                return default
        return node

    def set(self, scenario: Any, value: Any) -> None:
        """Replace the value at this path in place (the path must already resolve)."""
        parent = ParameterPath(self.keys[:-1]).get(scenario) if len(self.keys) > 1 else scenario
        last = self.keys[-1]
        if isinstance(parent, list):
            parent[int(last)] = value
        else:
            parent[last] = value


def _step(node: Any, key: str, where: tuple[str, ...]) -> Any:
    here = ".".join(where) or "<scenario root>"
    if isinstance(node, dict):
        if key in node:
            return node[key]
        known = sorted(str(k) for k in node)
        close = difflib.get_close_matches(key, known, n=1)
        hint = f"; did you mean {close[0]!r}?" if close else ""
        raise PathError(f"{here!r} has no field {key!r} (fields: {', '.join(known) or 'none'}){hint}")
    if isinstance(node, list):
        if key.isdigit() and int(key) < len(node):
            return node[int(key)]
        raise PathError(
            f"{here!r} is a list of {len(node)} items; {key!r} is not an index in 0..{len(node) - 1}"
        )
    raise PathError(f"{here!r} is a value ({type(node).__name__}), it has no field {key!r}")


__all__ = ["ParameterPath", "PathError"]
