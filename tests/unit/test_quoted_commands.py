"""Every `deorbit ...` command quoted in a shipped scenario's comments parses (the CLI would accept it), and
names a file that exists: a reader who copies it gets a run, not a usage error."""

from __future__ import annotations

import re
import shlex

import pytest
from conftest import ROOT, SCENARIOS
from deorbit.cli import build_parser

COMMAND = re.compile(r"\bdeorbit ([a-z][^()`\[;#]*)")
"""A quoted command: up to prose in brackets, a closing backquote, optional arguments or a semicolon."""


def _commands() -> list[tuple[str, str]]:
    out = []
    for path in sorted(SCENARIOS.rglob("*.toml")):
        for line in path.read_text(encoding="utf-8").splitlines():
            if not line.lstrip().startswith("#"):
                continue
            for m in COMMAND.finditer(line):
                for part in m.group(1).split("&&"):
                    words = shlex.split(part.strip().removeprefix("deorbit "))
                    if words and words != ["..."] and words[-1] != "...":
                        out.append((str(path.relative_to(ROOT)), " ".join(words)))
    return out


COMMANDS = _commands()


def test_the_scenarios_quote_commands():
    assert len(COMMANDS) >= 10


@pytest.mark.parametrize(("source", "command"), COMMANDS)
def test_a_quoted_command_parses_and_names_a_shipped_file(source, command):
    words = shlex.split(command)
    try:
        build_parser(words).parse_args(words)
    except SystemExit as exc:
        pytest.fail(f"{source}: `deorbit {command}` is refused by the CLI (exit {exc.code})")
    for w in words:
        if w.startswith("scenarios/"):
            assert (ROOT / w).is_file(), f"{source}: `deorbit {command}` names {w}, which does not exist"
