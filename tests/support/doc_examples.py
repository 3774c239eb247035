"""The examples of README.md and docs/*.md, as the doc-example harness
(tests/integration/test_doc_examples.py) reads them: every fenced block, its language, the marker before it,
and the command lines in it.

A block is an example when its info string names a shell (``bash``, ``sh``, ``shell``, ``console``) or
Python, or, whatever its info string, when a line of it starts with ``deorbit`` or ``pip install`` (the
synopsis blocks of the user guide are ``text``).
Other blocks (trees, diagrams, TOML, output) are not examples.

A marker is an HTML comment on the lines just above the fence (other comments may sit between it and the
fence):

    <!-- doc-example: skip (why) -->                 the whole block is not run
    <!-- doc-example: skip deorbit ground (why) -->  its lines that start with "deorbit ground" are not run

A skipped ``deorbit`` line is still checked against the parser (every sub-command and flag it uses must
exist), and a skipped Python block is still compiled; the reason is required."""

from __future__ import annotations

import argparse
import contextlib
import io
import re
import shlex
from dataclasses import dataclass, field
from pathlib import Path

SHELL_LANGUAGES = frozenset({"bash", "sh", "shell", "console", "zsh"})
PYTHON_LANGUAGES = frozenset({"python", "py"})
COMMAND_START = re.compile(r"^(deorbit|pip install)(\s|$)")
FENCE = re.compile(r"^(?P<fence>`{3,}|~{3,})\s*(?P<info>[^`]*)$")
COMMENT = re.compile(r"^\s*<!--.*-->\s*$")
MARKER = re.compile(r"<!--\s*doc-example:\s*(?P<mode>\S+)(?P<what>[^(]*)\((?P<why>.+)\)\s*-->")
# synopsis tokens: placeholders (DIR, SCENARIO.toml, N, K=V, LINK_FILE) and the grammar of a usage line
PLACEHOLDER = re.compile(r"^[A-Z][A-Z0-9_]*(\.[a-z]+)?$|^[A-Z]+=[A-Z]+$")
SYNOPSIS_CHARS = re.compile(r"[\[\]|()]|\.\.\.")
FENCED = re.compile(r"^(`{3,}|~{3,}).*?^\1", re.MULTILINE | re.DOTALL)
INLINE_COMMAND = re.compile(r"(?<!`)`(deorbit(?: [^`]*)?)`(?!`)")


class DocExampleError(AssertionError):
    """A doc example the harness cannot accept (an unknown flag, a malformed marker, an unmarked program)."""


@dataclass(frozen=True)
class Marker:
    mode: str
    what: str  # "" for the whole block, else the start of the command lines it applies to
    why: str


@dataclass
class Block:
    path: Path
    line: int  # 1-based line of the opening fence
    info: str
    text: str
    markers: list[Marker] = field(default_factory=list)

    @property
    def language(self) -> str:
        return self.info.split()[0].lower() if self.info.split() else ""

    @property
    def where(self) -> str:
        return f"{self.path.name}:{self.line}"

    @property
    def is_python(self) -> bool:
        return self.language in PYTHON_LANGUAGES

    @property
    def is_shell(self) -> bool:
        return self.language in SHELL_LANGUAGES or (
            not self.is_python and any(COMMAND_START.match(c) for c in self.command_lines())
        )

    def command_lines(self) -> list[str]:
        """The logical lines (backslash continuations joined), stripped, blank lines left out."""
        lines, current = [], ""
        for raw in self.text.splitlines():
            current += raw.rstrip()
            if current.endswith("\\"):
                current = current[:-1] + " "
                continue
            if current.strip():
                lines.append(current.strip())
            current = ""
        if current.strip():
            lines.append(current.strip())
        return lines

    def commands(self) -> list[list[str]]:
        """The shell commands: every line of a shell block, the ``deorbit``/``pip install`` lines of another
        block; comments removed."""
        picked = [
            c for c in self.command_lines() if self.language in SHELL_LANGUAGES or COMMAND_START.match(c)
        ]
        return [words for c in picked if (words := shlex.split(c, comments=True))]

    def skip_reason(self, words: list[str] | None = None) -> str | None:
        """Why the block (or the command ``words`` in it) is not run, if a marker says so."""
        for m in self.markers:
            if m.mode == "skip" and (
                not m.what or (words is not None and " ".join(words).startswith(m.what))
            ):
                return m.why
        return None


def read_blocks(path: Path) -> list[Block]:
    """Every fenced block of the Markdown file ``path``, with the markers on the comment lines above it."""
    blocks: list[Block] = []
    lines = path.read_text(encoding="utf-8").splitlines()
    i = 0
    while i < len(lines):
        opening = FENCE.match(lines[i])
        if not opening:
            i += 1
            continue
        fence, start = opening.group("fence"), i
        markers, j = [], i - 1
        while j >= 0 and COMMENT.match(lines[j]):
            if "doc-example" in lines[j]:
                markers.append(_marker(lines[j], f"{path.name}:{j + 1}"))
            j -= 1
        i += 1
        while i < len(lines) and not lines[i].startswith(fence[0] * len(fence)):
            i += 1
        text = "\n".join(lines[start + 1 : i]) + "\n"
        blocks.append(Block(path, start + 1, opening.group("info").strip(), text, markers))
        i += 1
    return blocks


def inline_commands(path: Path) -> list[list[str]]:
    """The ``deorbit`` commands quoted in the text of ``path`` (inline code spans, outside the fenced blocks)."""
    prose = FENCED.sub("", path.read_text(encoding="utf-8"))
    return [shlex.split(m.group(1)) for m in INLINE_COMMAND.finditer(prose)]


def _marker(line: str, where: str) -> Marker:
    m = MARKER.search(line)
    if not m or m.group("mode") != "skip" or not m.group("why").strip():
        raise DocExampleError(
            f"{where}: a doc-example marker is `<!-- doc-example: skip [COMMAND] (why) -->`,"
            f" got {line.strip()!r}"
        )
    return Marker(m.group("mode"), " ".join(m.group("what").split()), m.group("why").strip())


def is_synopsis(words: list[str]) -> bool:
    """A usage line (brackets, alternatives, placeholders) rather than a command to run."""
    return any(SYNOPSIS_CHARS.search(w) or PLACEHOLDER.match(w) for w in words[1:])


def _subparsers(parser: argparse.ArgumentParser) -> dict[str, argparse.ArgumentParser]:
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            return dict(action.choices)
    return {}


def _options(parser: argparse.ArgumentParser) -> dict[str, argparse.Action]:
    return {s: a for a in parser._actions for s in a.option_strings}


def check_synopsis(words: list[str], parser: argparse.ArgumentParser) -> None:
    """Every sub-command and flag of the usage line ``words`` (``deorbit ...``) exists, and the alternatives
    written for a flag with fixed choices (``--gravity point|j2|j4``) are among them."""
    line = shlex.join(words)
    tokens = [t.strip("[]()") for t in words[1:]]
    tokens = [t for t in tokens if t and t not in ("|", "...")]
    path = ["deorbit"]  # options may come ahead of a sub-command (`ground send --key-file K set-target`)
    while tokens and _subparsers(parser):
        word = tokens[0]
        if word in _subparsers(parser):
            parser = _subparsers(parser)[tokens.pop(0)]
            path.append(word)
        elif word.startswith("-") and word.split("=", 1)[0] in _options(parser):
            action = _options(parser)[tokens.pop(0).split("=", 1)[0]]
            if action.nargs is None and "=" not in word and tokens:
                tokens.pop(0)
        else:
            break
    if _subparsers(parser) and tokens:
        raise DocExampleError(
            f"`{line}`: `{' '.join(path)}` has no sub-command {tokens[:1]}; it has "
            f"{sorted(_subparsers(parser))}"
        )
    options = _options(parser)
    for k, token in enumerate(tokens):
        for flag in token.split("|"):
            if not flag.startswith("-") or _is_number(flag):
                continue
            flag = flag.split("=", 1)[0]
            if flag not in options:
                raise DocExampleError(f"`{line}`: `{' '.join(path)}` has no option {flag}")
            choices = options[flag].choices
            value = tokens[k + 1] if k + 1 < len(tokens) else ""
            if choices and "|" in value and not PLACEHOLDER.match(value):
                unknown = [v for v in value.split("|") if v not in choices]
                if unknown:
                    raise DocExampleError(
                        f"`{line}`: {flag} does not accept {unknown}; it accepts {list(choices)}"
                    )


def check_command(words: list[str], build_parser) -> None:
    """The concrete command line ``words`` (``deorbit ...``) parses: its sub-command, flags, values and
    required arguments are accepted by the parser (nothing is run)."""
    argv = words[1:]
    err = io.StringIO()
    try:
        with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
            build_parser(argv).parse_args(argv)
    except SystemExit as exc:
        if exc.code not in (0, None):
            raise DocExampleError(f"`{shlex.join(words)}` is refused by the parser: {err.getvalue().strip()}")


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True
