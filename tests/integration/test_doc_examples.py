"""Every example of README.md and docs/*.md, found by tests/support/doc_examples.py (a new block is covered
without touching this file):

* a ``deorbit`` line is checked against the parser: a usage line (brackets, ``|``, placeholders such as DIR)
  must name only sub-commands and flags that exist, a concrete line must parse as written;
* a concrete ``deorbit`` line is then run verbatim, and must exit 0, unless a marker above its block says why
  not (``<!-- doc-example: skip [COMMAND] (why) -->``);
* a ``pip install`` line must install the checkout (``.`` or ``".[extra]"``) with extras that pyproject.toml
  defines (.ci/run runs the installs themselves);
* a Python block is run as a script (so that an ``if __name__ == "__main__":`` guard works), unless marked;
  a marked one is still compiled;
* any other program in a shell block must be marked.

Everything runs in one scratch checkout (the repository's files linked, ``out/`` empty), in document order.
Its ``scenarios/`` is a copy in which the long runs are shortened (SHORTER below: the P1 electrospray run to
0.02 days, the D3 attitude runs to 10 minutes, the mission to 0.05 days, the Monte Carlo campaigns to 2 runs):
the commands are the documents' own, only the scenario files they read are shorter."""

from __future__ import annotations

import re
import shlex
import shutil
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest
from deorbit.cli import build_parser
from support.doc_examples import (
    Block,
    DocExampleError,
    check_command,
    check_synopsis,
    inline_commands,
    is_synopsis,
    read_blocks,
)

ROOT = Path(__file__).resolve().parents[2]
DOCS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
RUN_TIMEOUT_S = 120.0
# scenario file -> (section or "" for the top level, key, shorter value): the environment-level shortening
SHORTER = {
    "p1/electrospray.toml": [("simulation", "duration_days", "0.02")],
    "p1/montecarlo.toml": [("", "runs", "2")],
    "d3/detumble.toml": [("simulation", "duration_s", "600.0")],
    "d3/passive.toml": [("simulation", "duration_s", "600.0")],
    "d3/mission.toml": [("mission", "max_days", "0.05")],
}
NOT_EXAMPLES = "not an example (a tree, a diagram, a file format or an output)"

BLOCKS = [b for path in DOCS for b in read_blocks(path)]


def _shorten(text: str, section: str, key: str, value: str, where: str) -> str:
    """``key = value`` in ``[section]`` of the TOML ``text`` (the line rewritten, its comment kept)."""
    start = 0
    if section:
        header = re.search(rf"^\[{re.escape(section)}\]\s*$", text, re.MULTILINE)
        assert header, f"{where} has no [{section}] (update SHORTER in {Path(__file__).name})"
        start = header.end()
    end = next((m.start() + start for m in re.finditer(r"^\[", text[start:], re.MULTILINE)), len(text))
    line = re.compile(rf"^{re.escape(key)}\s*=\s*[^#\n]*", re.MULTILINE)
    body, n = line.subn(f"{key} = {value} ", text[start:end], count=1)
    assert n == 1, f"{where} has no {key} in [{section}] (update SHORTER in {Path(__file__).name})"
    return text[:start] + body + text[end:]


@pytest.fixture(scope="module")
def checkout(tmp_path_factory) -> Path:
    """One scratch checkout for every example: the repository's files linked, scenarios/ copied and
    shortened, out/ empty."""
    work = tmp_path_factory.mktemp("doc-examples")
    for entry in ROOT.iterdir():
        if entry.name not in ("scenarios", "out", ".git", ".venv", "target") and not entry.name.startswith(
            "."
        ):
            (work / entry.name).symlink_to(entry)
    shutil.copytree(ROOT / "scenarios", work / "scenarios")
    for name, changes in SHORTER.items():
        path = work / "scenarios" / name
        text = path.read_text(encoding="utf-8")
        for section, key, value in changes:
            text = _shorten(text, section, key, value, f"scenarios/{name}")
        path.write_text(text, encoding="utf-8")
        tomllib.loads(text)  # still TOML
    return work


def _extras() -> set[str]:
    return set(tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["optional-dependencies"])


def _check_pip(words: list[str], where: str) -> None:
    targets = [w for w in words[2:] if not w.startswith("-")]
    assert targets, f"{where}: `{shlex.join(words)}` installs nothing"
    for target in targets:
        m = re.fullmatch(r"\.(?:\[(?P<extras>[\w,-]+)\])?", target)
        assert m, (
            f'{where}: `{shlex.join(words)}`: install from the checkout (`.` or `".[extra]"`), not {target}'
        )
        unknown = set((m.group("extras") or "").split(",")) - {""} - _extras()
        assert not unknown, f"{where}: `{shlex.join(words)}`: pyproject.toml has no extra {sorted(unknown)}"


def _run(argv: list[str], cwd: Path, what: str) -> None:
    done = subprocess.run(argv, cwd=cwd, capture_output=True, text=True, timeout=RUN_TIMEOUT_S, check=False)
    assert done.returncode == 0, (
        f"{what} exited {done.returncode}:\n{done.stdout[-2000:]}\n{done.stderr[-4000:]}"
    )


def _shell(block: Block, checkout: Path) -> None:
    for words in block.commands():
        line, skipped = shlex.join(words), block.skip_reason(words)
        if words[0] == "deorbit":
            if is_synopsis(words):
                check_synopsis(words, build_parser())
                continue
            check_command(words, build_parser)
            if skipped is None:
                _run([sys.executable, "-m", "deorbit.cli", *words[1:]], checkout, f"{block.where}: `{line}`")
        elif words[:2] == ["pip", "install"]:
            _check_pip(words, block.where)
        elif skipped is None:
            raise DocExampleError(
                f"{block.where}: `{line}` is neither run nor marked: add "
                "`<!-- doc-example: skip COMMAND (why) -->` above the block"
            )


def _python(block: Block, checkout: Path) -> None:
    compile(block.text, block.where, "exec")
    if block.skip_reason() is None:
        script = checkout / f"doc_example_{block.path.stem}_{block.line}.py"
        script.write_text(block.text, encoding="utf-8")
        _run([sys.executable, script.name], checkout, f"{block.where} (Python)")


@pytest.mark.parametrize("block", BLOCKS, ids=[b.where for b in BLOCKS])
def test_doc_example(block: Block, checkout: Path):
    if block.is_python:
        _python(block, checkout)
    elif block.is_shell:
        _shell(block, checkout)
    else:
        assert not block.markers, f"{block.where}: a marker above a block that is {NOT_EXAMPLES}"


@pytest.mark.parametrize("path", DOCS, ids=[p.name for p in DOCS])
def test_inline_commands_exist(path: Path):
    """A command quoted in the text (`` `deorbit campaign resume DIR --repair` ``) names sub-commands and
    flags that exist."""
    parser = build_parser()
    for words in inline_commands(path):
        check_synopsis(words, parser)


def test_the_documents_have_examples():
    kinds = [(b.path.name, b.is_python, b.is_shell) for b in BLOCKS]
    assert ("README.md", False, True) in kinds and ("campaigns.md", True, False) in kinds


def test_the_checks_refuse_what_the_cli_does_not_have():
    parser = build_parser()
    with pytest.raises(DocExampleError, match="no option --no-such-flag"):
        check_synopsis(shlex.split("deorbit run SCENARIO -o DIR [--no-such-flag]"), parser)
    with pytest.raises(DocExampleError, match="no sub-command"):
        check_synopsis(shlex.split("deorbit env windspeed --alt-km [--json]"), parser)
    with pytest.raises(DocExampleError, match="does not accept"):
        check_synopsis(shlex.split("deorbit propagate [--gravity point|j2|j9]"), parser)
    with pytest.raises(DocExampleError, match="refused by the parser"):
        check_command(shlex.split("deorbit env field --lat-deg 45 --lon-deg 10 --altitude 400"), build_parser)
    with pytest.raises(DocExampleError, match="no sub-command"):
        check_synopsis(shlex.split("deorbit ground send --key-file KEY set-targe 28.6 -80.6"), parser)
    check_synopsis(shlex.split("deorbit ground send --key-file KEY set-target 28.6 -80.6"), parser)
    check_synopsis(shlex.split("deorbit run SCENARIO -o DIR [--format csv] [--duration-days D]"), parser)
    check_command(shlex.split("deorbit run scenarios/p1/electrospray.toml -o out/x --no-plots"), build_parser)


def test_markers_are_read_and_malformed_ones_refused(tmp_path):
    doc = tmp_path / "doc.md"
    doc.write_text(
        "<!-- doc-example: skip deorbit ground (needs Yamcs) -->\n<!-- other -->\n```bash\n"
        "deorbit ground up\ndeorbit run a.toml -o b \\\n  --no-plots  # a comment\n```\n"
    )
    (block,) = read_blocks(doc)
    assert block.commands() == [
        ["deorbit", "ground", "up"],
        ["deorbit", "run", "a.toml", "-o", "b", "--no-plots"],
    ]
    assert block.skip_reason(["deorbit", "ground", "up"]) == "needs Yamcs"
    assert block.skip_reason(["deorbit", "run", "a.toml"]) is None
    doc.write_text(
        "Run `deorbit campaign resume DIR --repair`, then ``deorbit``.\n```sh\ndeorbit run X\n```\n"
    )
    assert inline_commands(doc) == [["deorbit", "campaign", "resume", "DIR", "--repair"]]
    doc.write_text("<!-- doc-example: skip -->\n```python\npass\n```\n")
    with pytest.raises(DocExampleError, match="doc-example marker"):
        read_blocks(doc)
