"""No import cycles among slt_cli's modules, counting every import in a file (function-local ones too).

A lazy import inside a function hides a cycle from Python but not from the reader: the two modules
still need each other.  This walks every module's AST, resolves relative imports, and fails on the
first cycle of slt_cli-internal imports, printing it.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "slt_cli"


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def modules() -> dict[str, Path]:
    return {_module_name(p): p for p in sorted(PACKAGE.rglob("*.py"))}


def _resolve(node: ast.ImportFrom, module: str, is_package: bool) -> str:
    if not node.level:
        return node.module or ""
    base = module.split(".") if is_package else module.split(".")[:-1]
    base = base[: len(base) - (node.level - 1)]
    return ".".join(base + ([node.module] if node.module else []))


def imports_of(module: str, path: Path, known: dict) -> set[str]:
    """The slt_cli modules that `module` imports anywhere in its file."""
    out: set[str] = set()
    is_package = path.name == "__init__.py"
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), str(path))):
        if isinstance(node, ast.Import):
            out.update(a.name for a in node.names if a.name in known)
        elif isinstance(node, ast.ImportFrom):
            target = _resolve(node, module, is_package)
            for a in node.names:
                sub = f"{target}.{a.name}"
                # `from pkg import sub` imports the submodule; any other name comes from pkg itself.
                # Python running a parent package's __init__ first is no edge: a package importing its
                # own child is a cycle only when that child imports names back from the __init__.
                if sub in known:
                    out.add(sub)
                elif target in known:
                    out.add(target)
    out.discard(module)
    return out


def import_graph() -> dict[str, set[str]]:
    known = modules()
    return {m: imports_of(m, p, known) for m, p in known.items()}


def find_cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """One cycle as [a, b, ..., a], or None (depth-first search, modules in sorted order)."""
    state: dict[str, int] = {}  # 1 on the current path, 2 finished
    stack: list[str] = []

    def visit(m: str) -> list[str] | None:
        state[m] = 1
        stack.append(m)
        for n in sorted(graph.get(m, ())):
            if state.get(n) == 1:
                return stack[stack.index(n):] + [n]
            if n not in state:
                found = visit(n)
                if found:
                    return found
        stack.pop()
        state[m] = 2
        return None

    for m in sorted(graph):
        if m not in state:
            found = visit(m)
            if found:
                return found
    return None


def test_graph_sees_local_and_relative_imports():
    graph = import_graph()
    assert "slt_cli.equations" in graph["slt_cli.engine.kinds"]         # `from .. import equations as eq`
    assert "slt_cli.engine.series" in graph["slt_cli.engine.kinds"]     # `from .series import ...`
    assert "slt_cli.units" in graph["slt_cli.engine.kinds"]             # inside a function
    assert "slt_cli.theory.modes" in graph["slt_cli.theory"]            # a package's own __init__


def test_find_cycle_reports_the_loop():
    assert find_cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert find_cycle({"a": {"b"}, "b": set()}) is None


def test_no_import_cycles():
    cycle = find_cycle(import_graph())
    if cycle:
        print("import cycle:", " -> ".join(cycle))
        pytest.fail("import cycle: " + " -> ".join(cycle))
