"""The package tree is the architecture: each layer imports only the layers below it, and Warp
is imported only by the device layers (the kernels and the solver)."""

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[2] / "warpsonar"

#: Each layer's rank: a module may import modules of its own layer or of a lower rank.
RANK = {"errors": 0, "checks": 0, "grid.stencils": 0, "scene": 1, "grid": 2, "coupling": 3, "kernels": 4,
        "solver": 5, "output": 6, "destination": 6, "termination": 6, "processing": 7, "studies": 7, "plotting": 8, "plan": 9, "runner": 9,
        "sonar": 9, "cli": 10, "__init__": 11}
WARP_LAYERS = {"kernels", "solver"}


def layer(module: str) -> str:
    """The layer of a dotted module name below ``warpsonar`` (the most specific in RANK)."""
    parts = module.split(".")
    for n in range(len(parts), 0, -1):
        if ".".join(parts[:n]) in RANK:
            return ".".join(parts[:n])
    raise KeyError(module)


def modules():
    for path in sorted(PACKAGE.rglob("*.py")):
        rel = path.relative_to(PACKAGE).with_suffix("")
        parts = [p for p in rel.parts if p != "__init__"] or ["__init__"]
        yield ".".join(parts), path


def imports(path: Path):
    """Every module an import statement in ``path`` names (function-level ones too)."""
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            yield from (a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                raise AssertionError(f"{path}: a relative import (the package uses absolute imports)")
            yield node.module
            for a in node.names:                      # from warpsonar.x import module_y
                yield f"{node.module}.{a.name}"


@pytest.mark.parametrize("name, path", list(modules()), ids=lambda v: v if isinstance(v, str) else "")
def test_imports_flow_one_way(name, path):
    own = layer(name)
    for target in imports(path):
        if target == "warp" or target.startswith("warp."):
            assert own in WARP_LAYERS, f"warpsonar.{name} imports Warp, which only {sorted(WARP_LAYERS)} may"
        elif target.startswith("warpsonar.") and target != "warpsonar.__version__":
            try:
                other = layer(target.removeprefix("warpsonar."))
            except KeyError:
                continue                              # a name imported from a module, not a module
            assert RANK[other] <= RANK[own] or other == own, \
                f"warpsonar.{name} ({own}) imports {target} ({other}), a layer above it"


def test_every_module_has_a_layer():
    for name, _ in modules():
        assert layer(name) in RANK
