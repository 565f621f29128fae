"""The product's import graph, read with `ast`, and the two rules it must keep.

Layers, lowest first: the language and compiler (`bndsl.*`), execution (`bndsl.runtime.*`,
from the `runtime/` folder), the command line (`bndsl.cli.*`), and the facade (`bndsl` itself
and `bndsl.__main__`, the documented entry points that re-export from every layer).  A
module may import its own layer and those below it, never one above; and no two modules may
import each other, directly or through others.  Every import counts, including the ones
inside functions that run lazily: a lazy import against the order is still a dependency.
"""

from __future__ import annotations

import ast
from dataclasses import dataclass
from pathlib import Path

from bndsl.graphs import strongly_connected_components

LAYERS = ("language", "runtime", "cli", "facade")
FACADE = frozenset({"bndsl", "bndsl.__main__"})


def layer_of(module: str) -> str:
    if module in FACADE:
        return "facade"
    if module == "bndsl.cli" or module.startswith("bndsl.cli."):
        return "cli"
    if module == "bndsl.runtime" or module.startswith("bndsl.runtime."):
        return "runtime"
    return "language"


def discover(roots: dict[str, Path]) -> dict[str, Path]:
    """Module name → file, for every ``.py`` under each root (root name → folder)."""
    modules: dict[str, Path] = {}
    for prefix, folder in roots.items():
        for path in sorted(folder.rglob("*.py")):
            parts = list(path.relative_to(folder).with_suffix("").parts)
            if parts[-1] == "__init__":
                parts.pop()
            modules[".".join([prefix, *parts])] = path
    return modules


def imports_of(module: str, path: Path, known: set[str]) -> set[str]:
    """The product modules ``module`` imports (``from pkg import sub`` counts as ``pkg.sub``)."""
    is_package = path.name == "__init__.py"
    found: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), str(path))):
        if isinstance(node, ast.Import):
            for alias in node.names:
                found.add(_closest(alias.name, known))
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                package = module.split(".") if is_package else module.split(".")[:-1]
                package = package[: len(package) - (node.level - 1)]
                base = ".".join(package + ([base] if base else []))
            for alias in node.names:
                candidate = f"{base}.{alias.name}"
                found.add(candidate if candidate in known else _closest(base, known))
    found.discard("")
    found.discard(module)
    return {name for name in found if name in known}


def _closest(name: str, known: set[str]) -> str:
    parts = name.split(".")
    while parts and ".".join(parts) not in known:
        parts.pop()
    return ".".join(parts)


@dataclass(frozen=True)
class Violation:
    importer: str
    imported: str
    why: str

    def __str__(self) -> str:
        return f"{self.importer} -> {self.imported}: {self.why}"


def violations(roots: dict[str, Path]) -> list[Violation]:
    """Every import against the layer order, then every import cycle (one line per cycle)."""
    modules = discover(roots)
    known = set(modules)
    graph = {name: imports_of(name, path, known) for name, path in modules.items()}
    found: list[Violation] = []
    for importer, targets in sorted(graph.items()):
        for imported in sorted(targets):
            if LAYERS.index(layer_of(imported)) > LAYERS.index(layer_of(importer)):
                found.append(Violation(importer, imported,
                                       f"{layer_of(importer)} imports {layer_of(imported)}, a layer above it"))
    for cycle in _cycles(graph):
        found.append(Violation(cycle[0], cycle[1], "import cycle " + " -> ".join(cycle + [cycle[0]])))
    return found


def _cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components of more than one module (the checker's Tarjan)."""
    components = strongly_connected_components(sorted(graph), {name: sorted(targets) for name, targets in graph.items()})
    return [sorted(component) for component in components if len(component) > 1]
