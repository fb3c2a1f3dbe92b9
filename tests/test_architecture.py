"""The shape of the code, read from the source with ast: no import cycles, no import that climbs a layer,
the oracle free of GL and of conformance, the report free of GL, the judge's maths and the plugin, and each
shared word defined in one place."""

from __future__ import annotations

import ast
import graphlib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("oracle", "conformance")

# Lowest first: a module may import its own layer and those below it, never one above.
LAYERS = (
    ("oracle",),
    ("conformance.vocabulary", "conformance.versions", "conformance.capabilities"),
    ("conformance.glcalls", "conformance.strategies", "conformance.deviations", "conformance.backends",
     "conformance.trace", "conformance.stream_machine"),
    ("conformance.verdict", "conformance.feature_scenes", "conformance.defects", "conformance.report"),
    ("conformance.harness",),
    ("conformance.plugin", "conformance.suite", "conformance.fixtures", "conformance.trace.check"),
    ("conformance.measure",),
    ("conformance.commands",),
)


def module_files() -> dict[str, Path]:
    found = {}
    for package in PACKAGES:
        for path in sorted((ROOT / package).rglob("*.py")):
            parts = path.relative_to(ROOT).with_suffix("").parts
            name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
            found[name] = path
    return found


def imports_of(name: str, path: Path, known: set[str]) -> set[str]:
    """Every module ``name`` imports, anywhere in its source (lazy imports in functions too): litmus modules
    by their full name, other packages by their top-level name. ``from package import submodule`` is an
    import of the submodule; ``from package import name`` one of the package."""
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    out: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            out.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                source = ".".join([*base, node.module] if node.module else base)
            else:
                source = node.module or ""
            for alias in node.names:
                sub = f"{source}.{alias.name}"
                out.add(sub if sub in known else source)
    return {m if m.split(".")[0] in PACKAGES else m.split(".")[0] for m in out if m != "__future__"}


@pytest.fixture(scope="module")
def graph() -> dict[str, set[str]]:
    files = module_files()
    known = set(files)
    return {name: {m for m in imports_of(name, path, known) if m != name} for name, path in files.items()}


def internal(graph: dict[str, set[str]], name: str) -> set[str]:
    return {m for m in graph[name] if m in graph}


def closure(graph: dict[str, set[str]], roots: set[str]) -> set[str]:
    seen: set[str] = set()
    todo = list(roots)
    while todo:
        name = todo.pop()
        for dep in graph.get(name, ()):
            if dep not in seen:
                seen.add(dep)
                todo.append(dep)
    return seen


def layer_of(name: str) -> int:
    best = (-1, -1)  # (length of the matching prefix, layer)
    for k, prefixes in enumerate(LAYERS):
        for prefix in prefixes:
            if (name == prefix or name.startswith(prefix + ".")) and len(prefix) > best[0]:
                best = (len(prefix), k)
    assert best[1] >= 0, f"{name} is in no layer: add it to LAYERS"
    return best[1]


def test_graph_is_read_from_the_source(graph):
    # the test means nothing if it reads no edges: a few that must exist
    assert "oracle.scene" in graph["oracle.lighting"]
    assert "conformance.vocabulary" in graph["conformance.verdict.scene"]
    assert "conformance.harness" in graph["conformance.plugin"]  # a lazy import, inside a fixture
    assert "numpy" in graph["oracle.lighting"]


def test_no_import_cycles(graph):
    sorter = graphlib.TopologicalSorter({name: internal(graph, name) for name in graph})
    try:
        sorter.prepare()
    except graphlib.CycleError as exc:
        pytest.fail(f"import cycle: {' -> '.join(exc.args[1])}")


def test_no_import_climbs_a_layer(graph):
    climbs = [f"{name} (layer {layer_of(name)}) imports {dep} (layer {layer_of(dep)})"
              for name in sorted(graph) for dep in sorted(internal(graph, name)) if layer_of(dep) > layer_of(name)]
    assert not climbs, "\n".join(climbs)


def test_oracle_imports_no_conformance_and_no_gl(graph):
    oracle = {name for name in graph if name.split(".")[0] == "oracle"}
    reached = closure(graph, oracle)
    assert not {m for m in reached if m.split(".")[0] == "conformance"}
    assert "OpenGL" not in reached


def test_the_float64_reference_knows_no_deviation_model(graph):
    # the oracle exposes variation points (oracle.shading_variant, oracle.glstate.variant); the models of the
    # implementations that fill them in are in conformance.deviations, which no oracle module may reach
    oracle = {name for name in graph if name.split(".")[0] == "oracle"}
    reached = closure(graph, oracle) | oracle
    assert "oracle.shading_variant" in graph["conformance.deviations.variants"]  # the check reads real edges
    assert not {m for m in reached if m == "conformance.deviations" or m.startswith("conformance.deviations.")}
    assert not {m for m in graph if m.split(".")[0] == "oracle" and "deviation" in m}


def test_vocabulary_depends_on_nothing_of_litmus(graph):
    assert not internal(graph, "conformance.vocabulary")


def test_report_imports_no_gl_no_judge_maths_and_no_plugin(graph):
    report = {name for name in graph if name.startswith("conformance.report")}
    reached = closure(graph, report)
    forbidden = {"OpenGL", "conformance.verdict.scene", "conformance.plugin", "conformance.harness", "oracle.lighting",
                 "oracle.bounds", "oracle.tracked", "conformance.backends", "conformance.deviations.variants"}
    assert "conformance.deviations.expectations" in reached  # it reads the expectations, and through them the models
    assert not reached & forbidden, f"the report reaches {sorted(reached & forbidden)}"


def assigned_names(path: Path) -> set[str]:
    tree = ast.parse(path.read_text(), str(path))
    names = set()
    for node in tree.body:
        targets = node.targets if isinstance(node, ast.Assign) else [node.target] if isinstance(
            node, ast.AnnAssign) else []
        names.update(t.id for t in targets if isinstance(t, ast.Name))
        if isinstance(node, ast.ClassDef):
            names.add(node.name)
    return names


@pytest.mark.parametrize("word", ["PROBES", "VERTEX_PROBES", "FEATURES", "Status", "DEFAULT_BACKEND", "PROFILES",
                                  "TOLERANCE_FLOOR"])
def test_shared_words_are_defined_once(word):
    homes = [name for name, path in module_files().items() if word in assigned_names(path)]
    assert homes == ["conformance.vocabulary"], f"{word} is defined in {homes}"
