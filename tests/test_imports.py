"""The import structure of ``ltlplan``: stages import only earlier stages, and no modules import each other in a circle.

Every module of ``ltlplan/`` is parsed with :mod:`ast` and every import in it
counts — at module level, inside functions, under ``if TYPE_CHECKING`` — since
a function-level import that closes a circle hides the cycle without removing
it.  ``from P import name`` is an edge to the module ``P.name`` when that is a
module, else to ``P`` itself.

The stage order is the pipeline of ``docs/design.md`` (spec → world →
abstraction → discrete → continuous → plans → verify → planner → plot → cli), with the error
tree below everything, the option vocabulary (``ltlplan.options``: the
choices' enums, which every stage may use) on it, the output files
(``ltlplan.io``, which every stage that writes a file uses) just above, and ``ltlplan.batch`` (batch runs of
the planner) just under the command line that calls it.  That the library imports no benchmark
or test code is tests/test_packaging.py's.
"""

from __future__ import annotations

import importlib
import types

import pytest

from tests.support.imports import cycles, import_graph, modules

#: The stages in pipeline order: a module may import its own stage and earlier ones only.
STAGES = ("errors", "options", "highs", "io", "spec", "world", "abstraction", "discrete", "continuous", "plans", "verify", "planner",
          "plot", "batch", "cli")

MODULES = modules("ltlplan")
IMPORTS: dict[str, set[str]] = import_graph("ltlplan")


def is_package(name: str) -> bool:
    return MODULES[name].name == "__init__.py"


def stage(name: str) -> str | None:
    """The top-level part of ``ltlplan`` a module belongs to (None for the ``ltlplan`` package itself)."""
    parts = name.split(".")
    return parts[1] if len(parts) > 1 else None


def test_the_parser_sees_the_library():
    """A guard against a vacuous pass: the modules and some known imports are found."""
    assert "ltlplan.planner.search" in MODULES and "ltlplan.abstraction" in MODULES
    assert "ltlplan.abstraction.graph" in IMPORTS["ltlplan.abstraction"]
    assert "ltlplan.errors" in IMPORTS["ltlplan.planner.exact"]
    assert set(filter(None, map(stage, MODULES))) <= set(STAGES)


def test_every_stage_imports_only_earlier_stages():
    order = {s: k for k, s in enumerate(STAGES)}
    wrong = []
    for name, targets in sorted(IMPORTS.items()):
        here = stage(name)
        if here is None:
            continue
        for target in sorted(targets):
            there = stage(target)
            if there is not None and order[there] > order[here]:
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
    found = cycles(edges, {stage(n) for n in MODULES if stage(n)})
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
    found = cycles(edges, nodes)
    assert not found, f"modules of {package} that import each other in a circle: " + "; ".join(
        " <-> ".join(c) for c in found)


#: The packages whose ``__init__`` re-exports names that could hide a module of the same name.
REEXPORTING = ("ltlplan.planner", "ltlplan.plans", "ltlplan.verify")


@pytest.mark.parametrize("name", sorted(n for n in MODULES if n.startswith(REEXPORTING) and not is_package(n)))
def test_each_module_is_reachable_as_a_module(name):
    """``import ltlplan.planner.X as m`` gives the module: no name the package re-exports shadows one of its modules."""
    module = importlib.import_module(name)
    parent, _, child = name.rpartition(".")
    assert isinstance(module, types.ModuleType)
    assert getattr(importlib.import_module(parent), child) is module, f"{parent}.{child} is not the module {name}"
