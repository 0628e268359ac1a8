"""fishmj's layers run one way: model -> plant -> task -> controller -> trainer -> study -> cli.

Walks every import statement of the package (module level, in functions, under TYPE_CHECKING)
and fails on an import from a lower layer of a higher one, and on any import cycle.
"""

from __future__ import annotations

import ast
from pathlib import Path

import fishmj

PACKAGE = Path(fishmj.__file__).parent

# the first matching prefix decides; "fishmj" alone is the package's __init__
LAYERS: dict[str, tuple[str, ...]] = {
    "model": (
        "fishmj.actuators",
        "fishmj.arguments",
        "fishmj.dynamics",
        "fishmj.energy",
        "fishmj.entrypoints",
        "fishmj.errors",
        "fishmj.features",
        "fishmj.files",
        "fishmj.geometry",
        "fishmj.jsonio",
        "fishmj.machine",
        "fishmj.metrics",
        "fishmj.paper",
        "fishmj.paths",
        "fishmj.params",
        "fishmj.resources",
        "fishmj.state",
        "fishmj.validation",
    ),
    "plant": (
        "fishmj.mjcf",
        "fishmj.mjstate",
        "fishmj.wake",
        "fishmj.plants",
        "fishmj.sysid",
        "fishmj.calibrate",
    ),
    "task": (
        "fishmj.suite",
        "fishmj.gym",
        "fishmj.multiagent",
        "fishmj.overlays",
        "fishmj.encoders",
        "fishmj.video",
    ),
    # the package's __init__ re-exports the model and run_episode
    "controller": ("fishmj", "fishmj.controllers", "fishmj.runner"),
    "trainer": ("fishmj.training",),
    "study": ("fishmj.studies", "fishmj.reproduce"),
    "cli": ("fishmj.cli", "fishmj.__main__"),
}
ORDER = list(LAYERS)


def _module_name(path: Path) -> str:
    parts = ("fishmj", *path.relative_to(PACKAGE).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


MODULES = {_module_name(p): p for p in PACKAGE.rglob("*.py")}


def layer(module: str) -> str | None:
    """The layer of ``module``: its longest listed prefix ("fishmj" alone names only the
    package's __init__); None for a module no layer lists."""
    matches = [
        p
        for prefixes in LAYERS.values()
        for p in prefixes
        if module == p or (p != "fishmj" and module.startswith(p + "."))
    ]
    if not matches:
        return None
    best = max(matches, key=len)
    return next(name for name, prefixes in LAYERS.items() if best in prefixes)


def imports(module: str) -> set[str]:
    """fishmj modules that ``module`` imports (a package's __init__ counts as the package)."""
    tree = ast.parse(MODULES[module].read_text())
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            if node.module.split(".")[0] != "fishmj":
                continue
            for alias in node.names:
                sub = f"{node.module}.{alias.name}"
                found.add(sub if sub in MODULES else node.module)
        elif isinstance(node, ast.Import):
            found |= {a.name for a in node.names if a.name.split(".")[0] == "fishmj"}
    return {m for m in found if m in MODULES} - {module}


GRAPH = {m: imports(m) for m in MODULES}


def test_every_module_has_a_layer():
    assert [m for m in MODULES if layer(m) is None] == []


def test_no_import_from_a_lower_layer_of_a_higher_one():
    upward = sorted(
        f"{m} ({layer(m)}) imports {d} ({layer(d)})"
        for m, deps in GRAPH.items()
        for d in deps
        if ORDER.index(layer(d)) > ORDER.index(layer(m))
    )
    assert not upward, "\n".join(upward)


def import_cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Depth-first search for back edges; the package's __init__ importing its own
    submodules is how packages re-export, so edges into a package's __init__ from inside the
    package are left out (scripts/structure.py prints these too)."""

    def edges(m: str) -> set[str]:
        return {d for d in graph[m] if not (m.startswith(d + ".") and d != "fishmj")} - (
            {"fishmj"} if m != "fishmj" else set()
        )

    state: dict[str, int] = {}
    cycles: list[list[str]] = []

    def visit(m: str, path: list[str]) -> None:
        state[m] = 1
        for d in sorted(edges(m)):
            if state.get(d) == 1:
                cycles.append([*path[path.index(d) :], d])
            elif d not in state:
                visit(d, [*path, d])
        state[m] = 2

    for m in sorted(graph):
        if m not in state:
            visit(m, [m])
    return cycles


def test_no_import_cycles():
    cycles = import_cycles(GRAPH)
    assert not cycles, "\n".join(" -> ".join(c) for c in cycles)
