"""The oracle's public face: ``oracle.__all__`` is exactly the list below, every name in it imports, and
``import oracle`` loads no OpenGL and no part of the conformance suite."""

from __future__ import annotations

import json
import subprocess
import sys

import oracle

PUBLIC = [
    "MAX_LIGHTS", "ColorMaterial", "ColorMaterialStage", "FaceShading", "Light", "LightModel", "Material",
    "Materials", "Problem", "Scene", "SceneError", "Shading", "Terms", "Vertices", "check_gl_ranges",
    "dumps_scene", "effective_material", "float32_scene", "gl_range_problems", "json_text", "scene_from_json",
    "scene_to_json", "shade", "structure_problems",
]


def test_all_is_the_public_list():
    assert oracle.__all__ == PUBLIC


def test_every_public_name_imports():
    namespace: dict[str, object] = {}
    exec("from oracle import *", namespace)
    missing = [name for name in PUBLIC if name not in namespace]
    assert not missing, f"listed in oracle.__all__ but not importable: {missing}"
    for name in PUBLIC:
        assert getattr(oracle, name) is namespace[name]


def test_import_oracle_loads_no_gl_and_no_conformance():
    # a fresh interpreter: this one has the conformance plugin loaded already
    code = "import json, sys; import oracle; print(json.dumps(sorted(sys.modules)))"
    loaded = json.loads(subprocess.run([sys.executable, "-c", code], check=True, capture_output=True,
                                       text=True).stdout)
    assert not [m for m in loaded if m.split(".")[0] in ("OpenGL", "conformance")]
    # the compiled fast path (and numba with it) loads on the first call that takes it, not on import
    assert "numba" not in loaded and "oracle.fast" not in loaded
