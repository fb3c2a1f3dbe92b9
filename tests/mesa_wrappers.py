"""Mesa's llvmpipe through OSMesa, wrapped: as it is, with an extra error added, or with a deviation repaired.

They test known-deviation recognition end to end against the real Mesa: used as
``litmus run --backend tests.mesa_wrappers:MesaAsIs --expectations
conformance/deviations/expectations/osmesa-llvmpipe.json``
(their names are not Mesa's, so the expectations are given explicitly, as a user wrapping a built-in would).
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from dataclasses import replace
from typing import Any

import numpy as np

os.environ.setdefault("PYOPENGL_PLATFORM", "osmesa")  # before OpenGL is imported, in the worker process
os.environ.setdefault("GALLIUM_DRIVER", "llvmpipe")

from conformance.deviations.variants import shading_variant
from oracle.lighting import shade
from oracle.scene import Scene, Vertices

EXTRA_ERROR = 0.02


class MesaAsIs:
    """Mesa unchanged: with Mesa's expectations, every deviation it has is known."""

    def __init__(self, name: str = "mesa-as-is"):
        from conformance.backends.desktop.glrun import GLBackend
        from conformance.backends.desktop.osmesa import OSMesaContext

        self.name = name
        self.gl = GLBackend(OSMesaContext(name), name)

    def describe(self) -> dict[str, Any]:
        return {**self.gl.describe(), "name": self.name}

    def sent(self, scene: Scene) -> Scene:
        """The scene the wrapper gives Mesa."""
        return scene

    def altered(self, scene: Scene, result: Any) -> Any:
        """What the wrapper reports for what Mesa returned."""
        return result

    def _run(self, probe: str, scenes: Sequence[Scene], **opts: Any) -> list[Any]:
        from conformance.backends.base import run_probe

        results = run_probe(self.gl, probe, [self.sent(s) for s in scenes], **opts)
        return [self.altered(s, r) for s, r in zip(scenes, results, strict=True)]

    def feedback(self, scenes: Sequence[Scene], **opts: Any) -> list[Any]:
        return self._run("feedback", scenes, **opts)

    def point_probe(self, scenes: Sequence[Scene]) -> list[Any]:
        return self._run("point", scenes)

    def image(self, scenes: Sequence[Scene], size: tuple[int, int] | None = None) -> list[Any]:
        return self._run("image", scenes, size=size)

    def close(self) -> None:
        self.gl.close()

    def context_lost(self) -> str | None:
        return self.gl.context_lost()


def _shifted(result: Any, rows: np.ndarray) -> Any:
    """The result with the RGB of the given colour rows moved by EXTRA_ERROR (down where above 0.5)."""
    if result.status != "ok" or result.colors is None or not rows.any():
        return result
    colors = np.array(result.colors, dtype=np.float64)
    rgb = colors[rows, :3]
    colors[rows, :3] = np.where(rgb > 0.5, rgb - EXTRA_ERROR, rgb + EXTRA_ERROR)
    return replace(result, colors=colors)


def _rows(result: Any, per_vertex: np.ndarray) -> np.ndarray:
    """Per scene vertex -> per returned colour row (feedback returns rows by vertex_index)."""
    if result.probe == "feedback" and result.vertex_index is not None:
        return per_vertex[np.asarray(result.vertex_index, dtype=np.int64)]
    return per_vertex


class MesaPlusErrorInDeviation1(MesaAsIs):
    """Mesa with a second error exactly where deviation 1 (shininess 0 under an attenuated light) applies:
    a known-deviation baseline by name would miss it; the model must not."""

    def altered(self, scene: Scene, result: Any) -> Any:
        if result.probe == "image" or not scene.lighting:
            return result
        exact = shade(scene)  # the general path for both, so only the deviation tells them apart
        model = shade(scene, variant=shading_variant(("attenuated_zero_shininess_lit",)))
        applies = np.any(exact.front.primary != model.front.primary, axis=1) | \
            np.any(exact.front.secondary != model.front.secondary, axis=1)
        return _shifted(result, _rows(result, applies))


class MesaPlusErrorElsewhere(MesaAsIs):
    """Mesa with an error no known deviation covers: colours off wherever the material has an emission."""

    def altered(self, scene: Scene, result: Any) -> Any:
        emissive = any(np.any(np.asarray(m.emission[:3]) != 0.0) for m in (scene.material.front,))
        if result.probe == "image" or not emissive or not scene.lighting:
            return result
        return _shifted(result, np.ones(len(result.colors), dtype=bool))


class MesaRepairedW(MesaAsIs):
    """Mesa with deviation 2 (vertex w not divided) repaired: each vertex sent as (x/w, y/w, z/w, 1), which
    is the same point to GL, so its lighting is right and the deviation's replay matches GL 2.1: fixed."""

    def sent(self, scene: Scene) -> Scene:
        pos = np.asarray(scene.vertices.position, dtype=np.float64)
        w = pos[:, 3:4]
        if np.all(w == 1.0) or np.any(w == 0.0):
            return scene
        v = scene.vertices
        return replace(scene, vertices=Vertices(np.concatenate([pos[:, :3] / w, np.ones_like(w)], axis=1), v.normal,
                                                v.color))
