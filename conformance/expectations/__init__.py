"""Named, documented deviations of a backend from the spec, found by litmus (one JSON file per backend).

They are never hidden: each still fails in every run. The file gives each a name, its cause and its
minimal scene, which the suite also replays as an explicit example of the feature that owns it.
"""

from __future__ import annotations

import json
from functools import cache
from importlib.resources import files
from typing import Any

from oracle.scene import Scene
from oracle.scene_json import scene_from_json


@cache
def load_expectations(backend: str) -> dict[str, Any]:
    """The backend's expectation file, or an empty one when it has none."""
    path = files("conformance.expectations") / f"{backend}.json"
    if not path.is_file():
        return {"backend": backend, "deviations": []}
    return json.loads(path.read_text(encoding="utf-8"))


def deviation_scene(name: str, backend: str = "osmesa-llvmpipe") -> Scene:
    for d in load_expectations(backend)["deviations"]:
        if d["name"] == name:
            return scene_from_json(d["scene"])
    raise KeyError(f"no deviation named {name!r} for backend {backend!r}")
