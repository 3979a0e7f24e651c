"""The package's layering, read from its modules' imports: nothing imports upward (a layer
only uses its own and lower ones), no two modules import each other in a cycle, and no
module of ``hullcad/`` is longer than MAX_LINES."""

from __future__ import annotations

import ast
from pathlib import Path

import networkx as nx
import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "hullcad"
#: the pipeline's layers, lowest first: a module may import from its own layer and below
LAYERS: tuple[tuple[str, ...], ...] = (
    # the package's own __init__ holds only its version
    (
        "__init__",
        "errors",
        "tolerance",
        "options",
        "atomic",
        "formats",
        "threads",
        "highs",
        "finite",
    ),
    ("interop",),
    ("outputs", "figures"),
    ("network",),
    ("partition", "plot"),
    ("surface",),
    # the fixtures' parametric hulls, sampled where the network's own splines need it
    ("hulls",),
    ("exchange", "importer", "slicing"),
    ("check",),
    ("intent", "convert"),
    ("mesh", "repatch", "cli_support", "demo", "batch"),
    ("commands", "cli", "__main__"),
)
LAYER = {name: k for k, names in enumerate(LAYERS) for name in names}
MAX_LINES = 400


def module_name(path: Path) -> str:
    parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def top(module: str) -> str:
    """The first name under ``hullcad`` of a dotted module name (its layer's key)."""
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else "__init__"


def _type_only(node: ast.AST) -> bool:
    return isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test)


def imports(path: Path) -> list[tuple[str, bool]]:
    """The hullcad modules ``path`` imports, each with whether at the top (not in a
    function); imports only for type checkers are left out."""
    found: list[tuple[str, bool]] = []

    def visit(node: ast.AST, at_top: bool) -> None:
        for child in ast.iter_child_nodes(node):
            if _type_only(child):
                continue
            if isinstance(child, ast.ImportFrom) and child.module:
                if child.module.startswith("hullcad"):
                    found.append((child.module, at_top))
            elif isinstance(child, ast.Import):
                found.extend((a.name, at_top) for a in child.names if a.name.startswith("hullcad"))
            inner = not isinstance(child, ast.FunctionDef | ast.AsyncFunctionDef | ast.Lambda)
            visit(child, at_top and inner)

    visit(ast.parse(path.read_text(encoding="utf-8")), True)
    return found


MODULES = sorted(PACKAGE.rglob("*.py"))


def test_every_package_has_a_layer() -> None:
    assert {top(module_name(p)) for p in MODULES} <= set(LAYER)


@pytest.mark.parametrize("path", MODULES, ids=lambda p: str(p.relative_to(PACKAGE)))
def test_nothing_imports_upward(path: Path) -> None:
    own = LAYER[top(module_name(path))]
    upward = [m for m, _ in imports(path) if LAYER[top(m)] > own]
    assert not upward, f"{module_name(path)} imports {upward} from a higher layer"


def test_no_import_cycle() -> None:
    graph = nx.DiGraph()
    known = {module_name(p) for p in MODULES}
    for path in MODULES:
        here = module_name(path)
        for target, at_top in imports(path):
            # `from hullcad.x import name` may import the submodule hullcad.x.name
            name = target if target in known else target.rsplit(".", 1)[0]
            if at_top and name != here and name in known:
                graph.add_edge(here, name)
    cycles = list(nx.simple_cycles(graph))
    assert not cycles, cycles[:3]


@pytest.mark.parametrize("path", MODULES, ids=lambda p: str(p.relative_to(PACKAGE)))
def test_no_module_is_too_long(path: Path) -> None:
    lines = len(path.read_text(encoding="utf-8").splitlines())
    assert lines <= MAX_LINES, f"{path.relative_to(PACKAGE)} has {lines} lines"
