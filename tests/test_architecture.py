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
    ("conformance.strategies", "conformance.deviations", "conformance.backends",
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


# Other packages' private names litmus must use, each for a reason the package gives no public way around.
FOREIGN_PRIVATE = {
    ("conformance.backends.desktop.stream_run", "_currentChecker"):
        "PyOpenGL's per-call error checker, switched off around a stream's calls (no public switch per call)",
    ("conformance.plugin", "_get_local_constants"):
        "hypothesis's module-literal provider, frozen so a first run draws what later runs draw",
    ("conformance.backends.isolation.worker", "_exit"): "os._exit: the documented way out of a forked child",
    ("oracle.reference", "_mpf_"): "mpmath's exact (sign, mantissa, exponent) of an mpf, documented as public",
}


def own_private_names(tree: ast.Module) -> set[str]:
    """The private names a module defines itself: functions, methods, classes, module names, self attributes."""
    names: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef | ast.ClassDef):
            names.add(node.name)
        elif isinstance(node, ast.Name) and isinstance(node.ctx, ast.Store):
            names.add(node.id)
        elif isinstance(node, ast.Attribute) and isinstance(node.ctx, ast.Store):
            names.add(node.attr)
    return {n for n in names if n.startswith("_") and not n.startswith("__")}


def private_reaches(name: str, path: Path) -> list[str]:
    """`from m import _x` of a litmus module, `obj._x` where this module defines no `_x`, and `super()._x` where
    the class it comes from is another module's."""
    tree = ast.parse(path.read_text(), str(path))
    own = own_private_names(tree)
    local_classes = {n.name for n in ast.walk(tree) if isinstance(n, ast.ClassDef)}
    out = []
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and (node.module or "").split(".")[0] in PACKAGES:
            out += [f"{name}:{node.lineno} from {node.module} import {a.name}" for a in node.names
                    if a.name.startswith("_") and not a.name.startswith("__")]
        elif isinstance(node, ast.ClassDef):
            for item in node.body:
                bases = {b.id for b in node.bases if isinstance(b, ast.Name)}
                overrides = isinstance(item, ast.FunctionDef) and item.name.startswith("_") and not \
                    item.name.startswith("__") and bases and not bases <= local_classes
                if overrides and any(isinstance(c, ast.Attribute) and c.attr == item.name and isinstance(
                        c.value, ast.Call) and getattr(c.value.func, "id", "") == "super" for c in ast.walk(item)):
                    out.append(f"{name}:{item.lineno} {node.name}.{item.name} overrides a private method of "
                               f"{sorted(bases - local_classes)}")
        elif isinstance(node, ast.Attribute) and node.attr.startswith("_") and not node.attr.startswith("__"):
            base = node.value
            if isinstance(base, ast.Name) and base.id in ("self", "cls"):
                continue
            if node.attr in own and not (isinstance(base, ast.Call) and getattr(base.func, "id", "") == "super"):
                continue
            if (name, node.attr) not in FOREIGN_PRIVATE:
                out.append(f"{name}:{node.lineno} {ast.unparse(node)}")
    return out


def test_no_module_reaches_into_another_modules_private_names():
    reaches = [r for name, path in module_files().items() for r in private_reaches(name, path)]
    assert not reaches, "\n".join(reaches)


def test_the_private_name_rule_sees_a_reach(tmp_path):
    # a reach into another module is seen; a module's own private names, and self's, are not
    path = tmp_path / "probe.py"
    path.write_text("import m\nfrom m import B\nclass A(B):\n    def _h(self):\n        return super()._h()\n"
                    "def _f():\n    return m._g() + _f() + A()._h()\n")
    assert private_reaches("probe", path) == ["probe:4 A._h overrides a private method of ['B']",
                                              "probe:5 super()._h", "probe:7 m._g"]


# ----------------------------------------------------------------------------------------------------------
# GL's numbers have one home, oracle/gl_spec.py: the enums, the error codes and names, table 2.10's defaults

GL_SPEC = ROOT / "oracle" / "gl_spec.py"
# table 2.10's values no other number of GL's lighting state has: a tuple of them outside gl_spec.py is a copy
DISTINCT_DEFAULTS = ("MATERIAL_AMBIENT", "MATERIAL_DIFFUSE", "LIGHT_MODEL_AMBIENT")


def _gl_spec():
    import oracle.gl_spec as spec

    return spec


def _source_files() -> dict[str, Path]:
    """oracle/ and conformance/ modules by path; left out: gl_spec.py itself, and the scenes written as data
    (the suite's tests, which state the spec's numbers as expected values, and the measurements' workloads)."""
    out = {}
    for path in module_files().values():
        rel = path.relative_to(ROOT).as_posix()
        if path != GL_SPEC and not rel.startswith(("conformance/suite/", "conformance/measure/")):
            out[rel] = path
    return out


def _enum_literals(path: Path) -> list[str]:
    """Hex literals of four digits whose value is an enum gl_spec names (0x0B50, 0x4000...): a GL constant
    written as a number."""
    import io
    import tokenize

    spec = _gl_spec()
    known = set(spec.ENUMS.values()) | set(spec.MORE_ENUMS.values())
    out = []
    for tok in tokenize.generate_tokens(io.StringIO(path.read_text()).readline):
        text = tok.string.lower()
        if tok.type == tokenize.NUMBER and text.startswith("0x") and len(text) == 6 and int(text, 16) in known:
            out.append(f"{tok.string} at line {tok.start[0]}")
    return out


def _gl_name_tables(path: Path) -> list[str]:
    """Dict literals pairing GL names with hex numbers ({"GL_FRONT": 0x0404} or {0x500: "GL_INVALID_ENUM"}): a
    second table of enum or error names."""
    source = path.read_text()
    out = []
    for node in ast.walk(ast.parse(source, str(path))):
        if not isinstance(node, ast.Dict):
            continue
        for key, value in zip(node.keys, node.values, strict=True):
            pair = (key, value)
            names = [n for n in pair if isinstance(n, ast.Constant) and isinstance(n.value, str)
                     and n.value.startswith("GL_")]
            numbers = [n for n in pair if isinstance(n, ast.Constant) and type(n.value) is int
                       and (ast.get_source_segment(source, n) or "").lower().startswith("0x")]
            if names and numbers:
                out.append(f"{names[0].value!r}: {numbers[0].value} at line {node.lineno}")
                break
    return out


def _default_copies(path: Path) -> list[str]:
    spec = _gl_spec()
    wanted = {getattr(spec, name): name for name in DISTINCT_DEFAULTS}
    out = []
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Tuple) and all(isinstance(e, ast.Constant) for e in node.elts):
            value = tuple(e.value for e in node.elts)
            if value in wanted:
                out.append(f"{wanted[value]} {value} at line {node.lineno}")
    return out


def _second_homes() -> dict[str, dict[str, list[str]]]:
    found: dict[str, dict[str, list[str]]] = {}
    for rel, path in _source_files().items():
        kinds = {"enum": _enum_literals(path) + _gl_name_tables(path), "default": _default_copies(path)}
        kinds = {kind: where for kind, where in kinds.items() if where}
        if kinds:
            found[rel] = kinds
    return found


def test_gl_numbers_have_one_home():
    """No module but oracle/gl_spec.py writes a GL enum as a number, pairs GL names with numbers in a table of
    its own, or copies table 2.10's defaults: they take them from gl_spec by name."""
    found = _second_homes()
    assert not found, f"GL numbers outside oracle/gl_spec.py (name them from it): {found}"


def test_the_scan_finds_a_second_home(tmp_path):
    """The three scans see each kind of copy (so the test above can fail)."""
    copy = tmp_path / "copy.py"
    copy.write_text('FRONT = 0x0404\nNAMES = {0x500: "GL_INVALID_ENUM"}\nAMBIENT = (0.2, 0.2, 0.2, 1.0)\n')
    assert _enum_literals(copy) == ["0x0404 at line 1"]
    assert _gl_name_tables(copy) == ["'GL_INVALID_ENUM': 1280 at line 2"]
    assert [found.split(" (")[1] for found in _default_copies(copy)] == ["0.2, 0.2, 0.2, 1.0) at line 3"]


def test_one_enum_table_object():
    """oracle.calls.ENUMS (what streams, traces and the suite import) is gl_spec's table itself, and the error
    tables of the state machine and the GL error reader are gl_spec's."""
    import oracle.calls
    import oracle.glstate.errors

    spec = _gl_spec()
    assert oracle.calls.ENUMS is spec.ENUMS and oracle.calls.ENUM_NAMES is spec.ENUM_NAMES
    assert oracle.glstate.errors.ERROR_CODES is spec.ERROR_CODES
    source = (ROOT / "conformance" / "backends" / "desktop" / "gl_errors.py").read_text()
    assert "from oracle.gl_spec import" in source and "ERROR_NAMES =" not in source


def test_stream_rules_name_only_known_enums():
    """The stateful suite's rules name enums by string: every GL_ name they use is in the table."""
    spec = _gl_spec()
    path = ROOT / "conformance" / "stream_machine.py"
    tree = ast.parse(path.read_text())
    parts = {id(v) for node in ast.walk(tree) if isinstance(node, ast.JoinedStr) for v in node.values}  # f"GL_LIGHT{i}"
    names = {n.value for n in ast.walk(tree) if isinstance(n, ast.Constant) and id(n) not in parts
             and isinstance(n.value, str) and n.value.startswith("GL_") and " " not in n.value}
    assert names and not names - set(spec.ENUMS), sorted(names - set(spec.ENUMS))


def test_scene_and_state_machine_start_from_the_table():
    """The scene's dataclass defaults and the state machine's initial state are table 2.10, both from gl_spec."""
    from oracle.glstate.state import GLState, LightState, initial_material
    from oracle.scene import ColorMaterial, Light, LightModel, Material

    spec = _gl_spec()
    for index in (0, 1, 7):
        light, state = Light(index=index), LightState.initial(index)
        for name in ("ambient", "diffuse", "specular", "position", "spot_direction", "spot_exponent", "spot_cutoff",
                     "constant_attenuation", "linear_attenuation", "quadratic_attenuation"):
            assert getattr(light, name) == getattr(state, name), (index, name)
        assert light.diffuse == spec.light_color(index) and light.position == spec.LIGHT_POSITION
    for face in initial_material().values():
        assert {k: face[k] for k in ("ambient", "diffuse", "specular", "emission", "shininess")} == \
            {k: getattr(Material(), k) for k in ("ambient", "diffuse", "specular", "emission", "shininess")}
    gl, lm, cm = GLState(), LightModel(), ColorMaterial()
    assert (gl.light_model_ambient, gl.local_viewer, gl.two_side, gl.color_control) == \
        (lm.ambient, lm.local_viewer, lm.two_side, lm.color_control) == \
        (spec.LIGHT_MODEL_AMBIENT, False, False, "single")
    assert (gl.color_material_face, gl.color_material_mode) == (cm.face, cm.mode)
    assert Material().ambient == spec.MATERIAL_AMBIENT == (0.2, 0.2, 0.2, 1.0)
