"""The import structure of ``ltlplan``: stages import only earlier stages, and no modules import each other in a circle.

Every module of ``ltlplan/`` is parsed with :mod:`ast` and every import in it
counts — at module level, inside functions, under ``if TYPE_CHECKING`` — since
a function-level import that closes a circle hides the cycle without removing
it.  ``from P import name`` is an edge to the module ``P.name`` when that is a
module, else to ``P`` itself.

The stage order is the pipeline of ``docs/design.md`` (spec → world →
abstraction → discrete → continuous → planner → plot → cli), with the error
tree below everything and ``ltlplan.batch`` (batch runs of the planner) just
under the command line that calls it.  The benchmarks are not a stage: the
library imports no benchmark code.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent / "ltlplan"

#: The stages in pipeline order: a module may import its own stage and earlier ones only.
STAGES = ("errors", "spec", "world", "abstraction", "discrete", "continuous", "planner", "plot", "batch", "cli")
#: Not part of the library's pipeline: nothing in the library may import it.
BENCHMARKS = "bench"


def module_name(path: Path) -> str:
    """``ltlplan/a/b.py`` -> ``ltlplan.a.b``; ``ltlplan/a/__init__.py`` -> ``ltlplan.a``."""
    parts = path.relative_to(ROOT.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


MODULES: dict[str, Path] = {module_name(p): p for p in sorted(ROOT.rglob("*.py"))}


def is_package(name: str) -> bool:
    return MODULES[name].name == "__init__.py"


def imported_modules(name: str) -> set[str]:
    """The ``ltlplan`` modules that module ``name`` imports anywhere in its body."""
    tree = ast.parse(MODULES[name].read_text(), filename=str(MODULES[name]))
    package = name if is_package(name) else name.rpartition(".")[0]
    out: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            targets = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[: len(base) - (node.level - 1)]
                source = ".".join(base + ([node.module] if node.module else []))
            else:
                source = node.module or ""
            targets = [f"{source}.{alias.name}" if f"{source}.{alias.name}" in MODULES else source for alias in node.names]
        else:
            continue
        for target in targets:
            while target and target not in MODULES:  # import a.b.c of a name in a.b: the module a.b
                target = target.rpartition(".")[0]
            if target.startswith("ltlplan") and target != name:
                out.add(target)
    return out


IMPORTS: dict[str, set[str]] = {name: imported_modules(name) for name in MODULES}


def stage(name: str) -> str | None:
    """The top-level part of ``ltlplan`` a module belongs to (None for the ``ltlplan`` package itself)."""
    parts = name.split(".")
    return parts[1] if len(parts) > 1 else None


def cycles(nodes, edges: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components with more than one node (Tarjan), each sorted; sorted."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(edges.get(v, ())):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    for v in sorted(nodes):
        if v not in index:
            visit(v)
    return sorted(found)


def test_the_parser_sees_the_library():
    """A guard against a vacuous pass: the modules and some known imports are found."""
    assert "ltlplan.planner.search" in MODULES and "ltlplan.abstraction" in MODULES
    assert "ltlplan.abstraction.graph" in IMPORTS["ltlplan.abstraction"]
    assert "ltlplan.errors" in IMPORTS["ltlplan.planner.search"]
    assert set(filter(None, map(stage, MODULES))) <= set(STAGES) | {BENCHMARKS}


def test_every_stage_imports_only_earlier_stages():
    order = {s: k for k, s in enumerate(STAGES)}
    wrong = []
    for name, targets in sorted(IMPORTS.items()):
        here = stage(name)
        if here is None or here == BENCHMARKS:
            continue
        for target in sorted(targets):
            there = stage(target)
            if there == BENCHMARKS:
                wrong.append(f"{name} -> {target} (the library imports benchmark code)")
            elif there is not None and order[there] > order[here]:
                wrong.append(f"{name} -> {target} ({here} comes before {there})")
    assert not wrong, "imports against the stage order:\n" + "\n".join(wrong)


def test_no_cycle_between_packages():
    edges: dict[str, set[str]] = {}
    for name, targets in IMPORTS.items():
        here = stage(name)
        for target in targets:
            there = stage(target)
            if here and there and here != there:
                edges.setdefault(here, set()).add(there)
    found = cycles({stage(n) for n in MODULES if stage(n)}, edges)
    assert not found, "packages that import each other in a circle: " + "; ".join(" <-> ".join(c) for c in found)


#: The packages below ``ltlplan`` (``ltlplan`` itself is the package graph above).
PACKAGES = sorted(n for n in MODULES if is_package(n) and n != "ltlplan")


@pytest.mark.parametrize("package", PACKAGES)
def test_no_cycle_between_the_modules_of_a_package(package):
    """Inside ``package``, its modules and subpackages (each subpackage one node) import no circle."""
    depth = package.count(".") + 1

    def member(name: str) -> str | None:
        if name == package:
            return package
        if name.startswith(package + "."):
            return ".".join(name.split(".")[: depth + 1])
        return None

    edges: dict[str, set[str]] = {}
    nodes = set()
    for name, targets in IMPORTS.items():
        here = member(name)
        if here is None:
            continue
        nodes.add(here)
        for target in targets:
            there = member(target)
            if there is not None and there != here:
                edges.setdefault(here, set()).add(there)
    found = cycles(nodes, edges)
    assert not found, f"modules of {package} that import each other in a circle: " + "; ".join(
        " <-> ".join(c) for c in found)
