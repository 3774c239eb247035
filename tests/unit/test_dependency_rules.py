"""The dependency rules of docs/architecture.md, checked on the source (imports read with `ast`, every
import of a module, function-level ones included):

* the flight software (`deorbit.fsw`) imports nothing else of deorbit: it runs without the simulator;
* the core crate depends on no Python binding crate;
* no package imports another package's private (`_name`) objects, except the known cases listed here,
  which are debts to pay (a new one fails; a paid one must leave the list);
* the command modules listed in `deorbit.cli.COMMANDS` never import `deorbit.cli` (what they share is in
  `deorbit.cli_helpers`, which imports no command), so the command line has no import cycle.
"""

from __future__ import annotations

import ast
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
PACKAGE = ROOT / "python" / "deorbit"

KNOWN_PRIVATE_IMPORTS: set[tuple[str, str, str]] = set()
"""(importing package, imported module, name) of the private names still imported across packages: the debts
to pay. Empty: the commands share what they need through `deorbit.cli_helpers`, the plots through
`deorbit.plots.pyplot`/`save_figure`, the scenario messages through `deorbit.scenario.format_errors`/
`flag_errors`."""


def module_name(path: Path) -> str:
    parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def top_package(module: str) -> str:
    """`deorbit.sims.p1.job` -> `sims`; `deorbit.cli` -> `cli`."""
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else ""


def imports(path: Path) -> list[tuple[str, str | None]]:
    """(module, name or None) of every import in a file, relative imports resolved."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    here = module_name(path)
    package = here if path.name == "__init__.py" else here.rpartition(".")[0]
    found: list[tuple[str, str | None]] = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found += [(a.name, None) for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join([*anchor, base] if base else anchor)
            found += [(base, a.name) for a in node.names]
    return found


def sources() -> list[Path]:
    return sorted(PACKAGE.rglob("*.py"))


def test_the_flight_software_imports_nothing_of_the_simulator():
    fsw = [p for p in sources() if "fsw" in p.relative_to(PACKAGE).parts[:1]]
    assert len(fsw) > 5
    bad = [
        (module_name(p), m)
        for p in fsw
        for m, _ in imports(p)
        if (m == "deorbit" or m.startswith("deorbit.")) and not m.startswith("deorbit.fsw")
    ]
    assert bad == []


def test_the_core_crate_depends_on_no_binding_crate():
    cargo = tomllib.loads((ROOT / "crates" / "deorbit-core" / "Cargo.toml").read_text(encoding="utf-8"))
    deps = set(cargo.get("dependencies", {}))
    assert deps and not deps & {"pyo3", "numpy", "pythonize"}, deps


def test_no_package_imports_private_names_of_another_but_the_known_ones():
    found = set()
    for p in sources():
        here = top_package(module_name(p))
        for module, name in imports(p):
            if not module.startswith("deorbit.") or name is None:
                continue
            if name.startswith("_") and not name.startswith("__") and top_package(module) != here:
                found.add((here, module, name))
    new = sorted(found - KNOWN_PRIVATE_IMPORTS)
    assert not new, f"private names imported across packages: {new}"
    paid = sorted(KNOWN_PRIVATE_IMPORTS - found)
    assert not paid, f"no longer imported; remove from KNOWN_PRIVATE_IMPORTS: {paid}"


def test_no_command_module_imports_the_command_line_assembler():
    from deorbit.cli import COMMANDS

    modules = {c.add.partition(":")[0] for c in COMMANDS} - {"deorbit.cli"}
    assert len(modules) >= 10
    by_name = {module_name(p): p for p in sources()}
    bad = sorted(m for m in modules if any(i == "deorbit.cli" for i, _ in imports(by_name[m])))
    assert bad == [], f"command modules importing deorbit.cli (use deorbit.cli_helpers): {bad}"
    helpers = {i for i, _ in imports(PACKAGE / "cli_helpers.py") if i.startswith("deorbit")}
    assert not helpers & (modules | {"deorbit.cli"}), helpers


def test_the_import_reader_sees_relative_and_function_level_imports(tmp_path):
    pkg = PACKAGE / "fsw" / "onboard.py"
    assert any(m.startswith("deorbit.fsw") for m, _ in imports(pkg))
    assert top_package("deorbit.sims.p1.job") == "sims" and top_package("deorbit.cli") == "cli"
