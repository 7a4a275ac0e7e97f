"""Import graphs of the checkout's Python packages, read with :mod:`ast`: the oracle of the layering tests.

Every import counts — at module level, inside functions, under ``if
TYPE_CHECKING`` — since a function-level import that closes a circle hides
the cycle without removing it.  ``from P import name`` is an edge to the
module ``P.name`` when that is a module, else to ``P``; relative imports are
resolved against the importing module's package.
"""

from __future__ import annotations

import ast
from pathlib import Path

#: The repository root (the folder holding ``ltlplan/``, ``benchmarks/`` and ``tests/``).
REPO = Path(__file__).resolve().parents[2]


def module_name(path: Path, root: Path = REPO) -> str:
    """``root/a/b.py`` -> ``a.b``; ``root/a/__init__.py`` -> ``a``."""
    parts = path.relative_to(root).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def modules(*packages: str, root: Path = REPO) -> dict[str, Path]:
    """Module name -> file, for every ``*.py`` of the ``packages`` (folders under ``root``)."""
    return {module_name(p, root): p for pkg in packages for p in sorted((root / pkg).rglob("*.py"))}


def imported_modules(name: str, files: dict[str, Path]) -> set[str]:
    """The modules of ``files`` that module ``name`` imports anywhere in its body (itself excluded)."""
    path = files[name]
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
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
            targets = [f"{source}.{alias.name}" if f"{source}.{alias.name}" in files else source for alias in node.names]
        else:
            continue
        for target in targets:
            while target and target not in files:  # import a.b.c of a name in a.b: the module a.b
                target = target.rpartition(".")[0]
            if target and target != name:
                out.add(target)
    return out


def import_graph(*packages: str, root: Path = REPO) -> dict[str, set[str]]:
    """Module -> the modules of ``packages`` it imports."""
    files = modules(*packages, root=root)
    return {name: imported_modules(name, files) for name in files}


def cycles(edges: dict[str, set[str]], nodes=None) -> list[list[str]]:
    """The strongly connected components with more than one node (Tarjan), each sorted; sorted.

    ``nodes`` defaults to the keys of ``edges``; a target that is no node is ignored.
    """
    nodes = set(edges) if nodes is None else set(nodes)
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
            if w not in nodes:
                continue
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
