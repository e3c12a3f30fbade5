"""The package's import graph: no cycle, and every import goes to the same layer or a lower one.

The graph is read statically with ``ast`` from every module of opener_cad, function-local
imports and ``if TYPE_CHECKING:`` imports included, so it holds whatever a run happens
to import. The layers are those of docs/developing.md.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "opener_cad"

#: Bottom first; a module may import from its own layer and the layers below it.
LAYERS = (
    ("base", ("opener_cad", "opener_cad.errors", "opener_cad.units", "opener_cad.tolerances",
              "opener_cad.materials", "opener_cad.tomlfile", "opener_cad.soil")),
    ("model", ("opener_cad.design", "opener_cad.frame", "opener_cad.layout", "opener_cad.design_arrays",
               "opener_cad.closed_forms")),
    ("kernel", ("opener_cad.parts", "opener_cad.mesh", "opener_cad.furrow", "opener_cad.plots",
                "opener_cad.exporters")),
    ("build", ("opener_cad.build",)),
    ("analysis", ("opener_cad.rules", "opener_cad.dem", "opener_cad.report", "opener_cad.review",
                  "opener_cad.forces", "opener_cad.workshop")),
    ("orchestration", ("opener_cad.pipeline", "opener_cad.helper")),
    ("study", ("opener_cad.doe", "opener_cad.space")),
    ("serve", ("opener_cad.serve",)),
    ("cli", ("opener_cad.cli",)),
)


def module_names() -> dict[str, Path]:
    out = {}
    for path in PACKAGE.rglob("*.py"):
        parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join(parts)] = path
    return out


MODULES = module_names()


def _resolve(module: str, path: Path, node: ast.ImportFrom) -> str:
    if node.level == 0:
        return node.module or ""
    package = module if path.name == "__init__.py" else module.rsplit(".", 1)[0]
    base = package.split(".")
    if node.level > 1:
        base = base[: -(node.level - 1)]
    return ".".join(base + ([node.module] if node.module else []))


def imports_of(module: str) -> set[str]:
    """The opener_cad modules ``module`` imports, anywhere in its text."""
    path = MODULES[module]
    found = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            target = _resolve(module, path, node)
            names = [target] + [f"{target}.{a.name}" for a in node.names]
        else:
            continue
        for name in names:
            while name and name not in MODULES:  # "pkg.mod.function" -> "pkg.mod"
                name = name.rpartition(".")[0]
            if name.startswith("opener_cad") and name != module:
                found.add(name)
    return found


GRAPH = {m: imports_of(m) for m in MODULES}


def layer_of(module: str) -> int:
    best = max(((len(prefix), i) for i, (_, prefixes) in enumerate(LAYERS) for prefix in prefixes
                if module == prefix or module.startswith(prefix + ".")))
    return best[1]


def find_cycle(graph: dict[str, set[str]]) -> list[str] | None:
    state: dict[str, int] = {}  # 1: on the path, 2: done
    stack: list[str] = []

    def visit(m: str) -> list[str] | None:
        state[m] = 1
        stack.append(m)
        for n in sorted(graph[m]):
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


def test_the_graph_is_read():
    """The reader sees the imports it must see (a test that could pass on an empty graph would not count)."""
    assert "opener_cad.mesh.remesh" in GRAPH["opener_cad.build"]  # a function-local import
    assert "opener_cad.rules.deck" in GRAPH["opener_cad.rules.checks"]  # a relative one
    assert "opener_cad.build" in GRAPH["opener_cad.rules.measures"]  # under TYPE_CHECKING
    assert find_cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert find_cycle({"a": {"b"}, "b": set()}) is None


def test_no_import_cycle():
    assert find_cycle(GRAPH) is None, " -> ".join(find_cycle(GRAPH))


def test_every_module_has_a_layer():
    for m in MODULES:
        layer_of(m)


@pytest.mark.parametrize("module", sorted(MODULES))
def test_imports_go_down_the_layers(module):
    up = sorted(n for n in GRAPH[module] if layer_of(n) > layer_of(module))
    assert not up, f"{module} ({LAYERS[layer_of(module)][0]}) imports from a higher layer: {up}"


def _top(module: str) -> str:
    """opener_cad.mesh.remesh -> mesh"""
    return (module.split(".") + [""])[1]


#: The build and the layers below it (the model's closed forms included).
BUILD_AND_BELOW = ("build", "mesh", "parts", "frame", "layout", "design_arrays", "closed_forms")


@pytest.mark.parametrize("module", sorted(m for m in MODULES if _top(m) in BUILD_AND_BELOW))
def test_the_build_and_its_layers_import_nothing_from_rules_dem_or_cli(module):
    forbidden = sorted(n for n in GRAPH[module] if _top(n) in ("rules", "dem", "cli", "report", "pipeline"))
    assert not forbidden, f"{module} imports {forbidden}"


# ----------------------------------------------------------------------------
# only the exporters write files, only the CLI prints

_WRITING_METHODS = {"write_text", "write_bytes", "mkdir", "touch", "unlink", "rmdir", "savefig", "export"}
_WRITING_MODULES = {"shutil", "tempfile"}


def _effects(module: str) -> tuple[list[str], list[str]]:
    """(file writes, prints) of a module: calls that write files and calls that print, with their lines."""
    writes, prints = [], []
    for node in ast.walk(ast.parse(MODULES[module].read_text(encoding="utf-8"))):
        if not isinstance(node, ast.Call):
            continue
        f = node.func
        if isinstance(f, ast.Name) and f.id == "print":
            prints.append(f"print at line {node.lineno}")
        if isinstance(f, ast.Name) and f.id == "open":
            mode = node.args[1] if len(node.args) > 1 else next((k.value for k in node.keywords if k.arg == "mode"), None)
            if isinstance(mode, ast.Constant) and set(str(mode.value)) & set("wax+"):
                writes.append(f"open(..., {mode.value!r}) at line {node.lineno}")
        if isinstance(f, ast.Attribute):
            owner = f.value.id if isinstance(f.value, ast.Name) else ""
            if f.attr in _WRITING_METHODS or owner in _WRITING_MODULES or (owner == "os" and f.attr in
                                                                           ("replace", "rename", "remove")):
                writes.append(f"{owner + '.' if owner else ''}{f.attr}() at line {node.lineno}")
            if (owner, f.attr) in (("typer", "echo"), ("click", "echo"), ("sys", "stdout")):
                prints.append(f"{owner}.{f.attr}() at line {node.lineno}")
    return writes, prints


def test_the_effect_reader_sees_writes_and_prints(tmp_path):
    assert _effects("opener_cad.exporters.atomic")[0]
    assert _effects("opener_cad.cli.build")[1]


@pytest.mark.parametrize("module", sorted(m for m in MODULES if _top(m) != "exporters"))
def test_only_the_exporters_write_files(module):
    writes, _ = _effects(module)
    assert not writes, f"{module} writes files itself: {writes}"


@pytest.mark.parametrize("module", sorted(m for m in MODULES if _top(m) != "cli"))
def test_only_the_cli_prints(module):
    _, prints = _effects(module)
    assert not prints, f"{module} prints: {prints}"
