"""Imports flow one way (DESIGN "Layout"): every fwland module's imports, read with ``ast``.

Each package's ``__init__`` docstring declares what it may import, in a sentence of the form
``It may import fwland.core and fwland.detector.`` (or ``It may import no other fwland
package.``). This test reads those sentences and checks every import of every module against
them: top-level imports and imports inside functions, absolute and relative. It also fails on
any import cycle, between packages or between modules of one package, and checks the
third-party libraries each package may use (the pure stages: stdlib, numpy, scipy and filterpy
only; jsbsim only in ``fwland.sim``, pyulog only in ``fwland.logs``, dask only in ``fwland.study``,
click and tqdm only in ``fwland.cli``, matplotlib only in ``fwland.io.plotting``).

The checker itself is tested on small made-up trees, so a passing run means something.
"""

from __future__ import annotations

import ast
import re
import sys
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from pathlib import Path

import pytest

from tests.helpers import imported_after

ROOT = Path(__file__).resolve().parents[2] / "fwland"

#: Packages that make up the pure core: no files, no clocks, no printing (DESIGN house rules).
PURE = ("core", "detector", "sensing", "metrics")
#: Third-party libraries the pure packages may import.
PURE_THIRD_PARTY = frozenset({"numpy", "scipy", "filterpy"})
#: Third-party library -> the only module (or package) allowed to import it.
OWNERS = {
    "jsbsim": "fwland.sim.session",
    "pyulog": "fwland.logs",
    "dask": "fwland.study",
    "distributed": "fwland.study",
    "click": "fwland.cli",
    "tqdm": "fwland.cli",
    "matplotlib": "fwland.io.plotting",
}
_DECLARATION = re.compile(r"It\s+may\s+import\s+(.+?)\.(?:\s|$)", re.S)


@dataclass(frozen=True)
class Import:
    """One import statement: who imports what, where (line), and whether inside a function."""

    module: str
    target: str
    line: int
    lazy: bool


def module_name(root: Path, path: Path) -> str:
    rel = path.relative_to(root.parent).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def modules(root: Path) -> dict[str, Path]:
    """Every module of the package at ``root``: dotted name -> file."""
    return {module_name(root, p): p for p in sorted(root.rglob("*.py"))}


def _resolve(node: ast.ImportFrom, module: str, is_package: bool) -> str:
    if node.level == 0:
        return node.module or ""
    base = module.split(".")
    base = base if is_package else base[:-1]
    base = base[: len(base) - (node.level - 1)]
    return ".".join([*base, node.module] if node.module else base)


def imports(name: str, path: Path, known: Mapping[str, Path]) -> Iterator[Import]:
    """All imports of one module (``ast.walk`` reaches function bodies too)."""
    tree = ast.parse(path.read_text(encoding="utf-8"), str(path))
    lazy_lines: set[int] = set()
    for fn in ast.walk(tree):
        if isinstance(fn, ast.FunctionDef | ast.AsyncFunctionDef | ast.Lambda):
            lazy_lines.update(n.lineno for n in ast.walk(fn) if hasattr(n, "lineno"))
    for node in ast.walk(tree):
        lazy = node.lineno in lazy_lines if hasattr(node, "lineno") else False
        if isinstance(node, ast.Import):
            for alias in node.names:
                yield Import(name, alias.name, node.lineno, lazy)
        elif isinstance(node, ast.ImportFrom):
            base = _resolve(node, name, path.name == "__init__.py")
            for alias in node.names:
                sub = f"{base}.{alias.name}"
                yield Import(name, sub if sub in known else base, node.lineno, lazy)


def package_of(module: str, top: str) -> str:
    """``core`` for ``fwland.core.params``; ``root`` for ``fwland``; ``cli`` for ``__main__``."""
    parts = module.split(".")
    if module == top:
        return "root"
    if parts[1] == "__main__":
        return "cli"
    return parts[1]


def declared(root: Path) -> dict[str, frozenset[str]]:
    """Package -> the fwland packages its ``__init__`` docstring says it may import."""
    out: dict[str, frozenset[str]] = {}
    for init in sorted(root.glob("*/__init__.py")):
        doc = ast.get_docstring(ast.parse(init.read_text(encoding="utf-8"))) or ""
        match = _DECLARATION.search(doc)
        assert match, f"{init}: the docstring must say 'It may import ...' (see this test)"
        text = " ".join(match.group(1).split())
        names = re.findall(rf"\b{root.name}\.(\w+)", text)
        if not names:
            assert text == "no other fwland package", f"{init}: cannot read {text!r}"
        out[init.parent.name] = frozenset(names)
    return out


def violations(root: Path) -> list[str]:
    """Every import that breaks the declared order, names a missing module, or uses a
    third-party library outside the package that owns it."""
    top = root.name
    known = modules(root)
    allowed = declared(root)
    problems = []
    for name, path in known.items():
        pkg = package_of(name, top)
        for imp in imports(name, path, known):
            where = f"{path.relative_to(root.parent)}:{imp.line}"
            head = imp.target.split(".")[0]
            if head == top:
                problems += _check_internal(imp, pkg, allowed, known, top, where)
            elif head not in sys.stdlib_module_names and head != "__future__":
                problems += _check_third_party(imp, pkg, name, where)
    return problems


def _check_internal(
    imp: Import,
    pkg: str,
    allowed: Mapping[str, frozenset[str]],
    known: Mapping[str, Path],
    top: str,
    where: str,
) -> list[str]:
    if imp.target not in known:
        return [f"{where}: {imp.module} imports {imp.target}, which is not a module"]
    target_pkg = package_of(imp.target, top)
    if target_pkg == "root":
        return [] if pkg != "root" else [f"{where}: the root package imports {imp.target}"]
    if target_pkg == pkg or pkg == "cli":
        return []
    if pkg == "root" or target_pkg not in allowed.get(pkg, frozenset()):
        kind = "inside a function " if imp.lazy else ""
        return [
            f"{where}: {imp.module} ({pkg}) imports {imp.target} ({target_pkg}) {kind}but "
            f"{pkg} may import only {', '.join(sorted(allowed.get(pkg, ()))) or 'nothing'}"
        ]
    return []


def _check_third_party(imp: Import, pkg: str, module: str, where: str) -> list[str]:
    head = imp.target.split(".")[0]
    owner = OWNERS.get(head)
    if owner is not None and not (module == owner or module.startswith(owner + ".")):
        return [f"{where}: {module} imports {head}; only {owner} may"]
    if pkg in PURE and head not in PURE_THIRD_PARTY:
        return [f"{where}: {module} is pure ({pkg}) but imports {head}"]
    return []


def cycles(root: Path) -> list[list[str]]:
    """Strongly connected module groups of more than one module (or a self-import), sorted."""
    top = root.name
    known = modules(root)
    graph: dict[str, set[str]] = {m: set() for m in known}
    for name, path in known.items():
        for imp in imports(name, path, known):
            if imp.target in known and imp.target != top:
                graph[name].add(imp.target)
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[list[str]] = []

    def visit(v: str) -> None:  # Tarjan's algorithm
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph[v]):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            group = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                group.append(w)
                if w == v:
                    break
            if len(group) > 1 or v in graph[v]:
                found.append(sorted(group))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return sorted(found)


# --- the real tree ----------------------------------------------------------------------------


def test_every_package_declares_what_it_may_import() -> None:
    packages = {p.parent.name for p in ROOT.glob("*/__init__.py")}
    assert set(declared(ROOT)) == packages
    assert declared(ROOT)["core"] == frozenset()


def test_imports_follow_the_declared_order() -> None:
    assert violations(ROOT) == []


def test_no_import_cycles_between_or_within_packages() -> None:
    assert cycles(ROOT) == []


def test_importing_the_pure_stages_and_the_registries_loads_no_heavy_library() -> None:
    """At run time too, through every transitive import: the pure packages, and the airframe
    registry and scenario draws (which the CLI lists without flying), load none of the
    libraries only one stage may use."""
    pure = [m for m in modules(ROOT) if package_of(m, "fwland") in PURE]
    pure += ["fwland.sim.airframes", "fwland.sim.draws", "fwland.sim.scenarios"]
    heavy = ("jsbsim", "pyulog", "dask", "distributed", "click", "tqdm", "matplotlib")
    assert imported_after(f"import {', '.join(pure)}", heavy) == []


def test_the_declared_order_has_no_cycle_either() -> None:
    allowed = declared(ROOT)
    for pkg, deps in allowed.items():
        for dep in deps:
            assert pkg not in allowed.get(dep, frozenset()), f"{pkg} <-> {dep}"


# --- the checker on made-up trees -------------------------------------------------------------


def _tree(tmp_path: Path, files: Mapping[str, str]) -> Path:
    root = tmp_path / "pkg"
    for rel, text in files.items():
        p = root / rel
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_text(text)
    return root


_BASE = {
    "__init__.py": "",
    "low/__init__.py": '"""Low. It may import no other fwland package."""\n',
    "low/a.py": "import math\n",
    "low/b.py": "from pkg.low import a\n",
    "high/__init__.py": '"""High. It may import pkg.low."""\n',
    "high/c.py": "from pkg.low.a import x\n",
}


def test_checker_accepts_a_clean_tree(tmp_path: Path) -> None:
    root = _tree(tmp_path, _BASE)
    assert violations(root) == [] and cycles(root) == []


@pytest.mark.parametrize(
    ("source", "expected"),
    [
        ("from pkg.high import c\n", "pkg.low.a (low) imports pkg.high.c (high) but"),
        ("def f():\n    from pkg.high.c import g\n", "inside a function"),
        ("from ..high import c\n", "imports pkg.high.c (high)"),
        ("import pkg.nowhere\n", "pkg.nowhere, which is not a module"),
    ],
    ids=["top-level", "inside a function", "relative", "missing module"],
)
def test_checker_finds_an_import_climbing_back_up(
    tmp_path: Path, source: str, expected: str
) -> None:
    root = _tree(tmp_path, {**_BASE, "low/a.py": source})
    found = violations(root)
    assert len(found) == 1 and expected in found[0], found


def test_checker_finds_a_cycle_inside_one_package(tmp_path: Path) -> None:
    root = _tree(tmp_path, {**_BASE, "low/a.py": "def f():\n    from . import b\n"})
    assert cycles(root) == [["pkg.low.a", "pkg.low.b"]]


def test_checker_finds_third_party_outside_its_owner(tmp_path: Path) -> None:
    files = {**_BASE, "core/__init__.py": '"""It may import no other fwland package."""\n'}
    root = _tree(tmp_path, {**files, "core/x.py": "import pandas\nimport click\n"})
    found = violations(root)
    assert any("pure (core) but imports pandas" in f for f in found), found
    assert any("imports click; only fwland.cli may" in f for f in found), found
