"""The licence page (docs/licences.md) against what is installed: every runtime requirement of the
`deorbit` distribution, transitively, is named there and none declares only a GPL-family licence; every
crate of Cargo.lock is named there too."""

from __future__ import annotations

import re
from importlib import metadata
from pathlib import Path

import pytest
from packaging.requirements import Requirement

ROOT = Path(__file__).resolve().parents[2]
PAGE = ROOT / "docs" / "licences.md"
COPYLEFT = re.compile(r"\b(?:A|L)?GPL|General Public License", re.IGNORECASE)


def canonical(name: str) -> str:
    return re.sub(r"[-_.]+", "-", name).lower()


def runtime_closure(root: str = "deorbit") -> dict[str, metadata.Distribution]:
    """The installed distributions `root` needs at run time (no extras), by canonical name."""
    found: dict[str, metadata.Distribution] = {}
    todo = [root]
    while todo:
        name = todo.pop()
        if canonical(name) in found:
            continue
        try:
            dist = metadata.distribution(name)
        except metadata.PackageNotFoundError:
            pytest.fail(f"{root} needs {name!r} at run time but it is not installed")
        found[canonical(name)] = dist
        for text in dist.requires or []:
            req = Requirement(text)
            if req.marker is None or req.marker.evaluate({"extra": ""}):
                todo.append(req.name)
    return found


def declared_licences(dist: metadata.Distribution) -> list[str]:
    """The licence choices a distribution declares (expression alternatives, else classifiers, else the
    short `License` field)."""
    meta = dist.metadata
    expression = meta.get("License-Expression")
    if expression:
        return [part.strip(" ()") for part in re.split(r"\s+OR\s+", expression)]
    classifiers = [
        c.split("::")[-1].strip() for c in meta.get_all("Classifier") or [] if c.startswith("License ::")
    ]
    classifiers = [c for c in classifiers if c != "OSI Approved"]
    if classifiers:
        return classifiers
    text = (meta.get("License") or "").strip()
    return [text.splitlines()[0]] if text else []


def only_copyleft(choices: list[str]) -> bool:
    return bool(choices) and all(COPYLEFT.search(c) for c in choices)


def named_on_page() -> set[str]:
    return {canonical(n) for n in re.findall(r"`([A-Za-z0-9_.\-]+)`", PAGE.read_text(encoding="utf-8"))}


def test_every_runtime_dependency_is_on_the_page_and_none_is_gpl_only():
    deps = {k: d for k, d in runtime_closure().items() if k != "deorbit"}
    assert {"numpy", "pydantic", "pyarrow", "matplotlib", "tqdm", "spacepackets"} <= set(deps)
    missing = sorted(set(deps) - named_on_page())
    assert not missing, f"runtime dependencies not listed in docs/licences.md: {missing}"
    undeclared = sorted(k for k, d in deps.items() if not declared_licences(d))
    assert not undeclared, f"runtime dependencies that declare no licence: {undeclared}"
    copyleft = {k: declared_licences(d) for k, d in deps.items() if only_copyleft(declared_licences(d))}
    assert not copyleft, f"GPL-family runtime dependencies (not allowed in an MIT package): {copyleft}"


def test_the_copyleft_check_can_fail():
    assert only_copyleft(["GNU General Public License v2 (GPLv2)"])
    assert only_copyleft(["AGPL-3.0-only"]) and only_copyleft(["LGPL-3.0-or-later"])
    assert not only_copyleft(["MIT", "LGPL-2.1-or-later"]) and not only_copyleft(["MPL-2.0 AND MIT"])
    assert not only_copyleft([])


def test_the_installed_gpl_oracle_is_seen_as_gpl():
    """nrlmsise00 (a test-only oracle) is GPL: the check recognises it where it is installed."""
    try:
        dist = metadata.distribution("nrlmsise00")
    except metadata.PackageNotFoundError:
        pytest.skip("nrlmsise00 (test extra) is not installed")
    assert only_copyleft(declared_licences(dist))
    assert "nrlmsise00" not in runtime_closure()


def test_every_crate_of_the_lock_file_is_on_the_page():
    lock = (ROOT / "Cargo.lock").read_text(encoding="utf-8")
    crates = {canonical(n) for n in re.findall(r'^name = "([^"]+)"$', lock, flags=re.MULTILINE)}
    crates -= {"deorbit-core", "deorbit-io", "deorbit-py"}
    missing = sorted(crates - named_on_page())
    assert not missing, f"crates of Cargo.lock not listed in docs/licences.md: {missing}"


def test_the_licence_file_is_mit():
    text = (ROOT / "LICENSE").read_text(encoding="utf-8")
    assert text.startswith("MIT License") and "deorbit contributors" in text
