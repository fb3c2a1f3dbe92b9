"""The scene as GL receives it through the ``f``/``fv`` entry points: every number rounded to float32.

Both the oracle (``oracle.lighting``) and the mpmath reference (``oracle.reference``) start from this rounding:
it is part of the setup, not of the equation.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import replace
from typing import Any

import numpy as np

from oracle.scene import Materials, Scene, Vertices


def _f32(value: Any) -> Any:
    if isinstance(value, tuple):
        return tuple(float(np.float32(x)) for x in value)
    return float(np.float32(value))


def _f32_fields(obj: Any, names: Iterable[str]) -> Any:
    return replace(obj, **{name: _f32(getattr(obj, name)) for name in names})


def float32_scene(scene: Scene) -> Scene:
    """The scene as GL receives it through the ``f``/``fv`` entry points: every number rounded to float32."""
    colors = ("ambient", "diffuse", "specular")
    lights = tuple(
        _f32_fields(light, (*colors, "position", "spot_direction", "spot_exponent", "spot_cutoff",
                            "constant_attenuation", "linear_attenuation", "quadratic_attenuation", "modelview"))
        for light in scene.lights
    )
    mat = ("ambient", "diffuse", "specular", "emission", "shininess")
    v = scene.vertices
    history = tuple(_f32_fields(stage, ("color",)) for stage in scene.color_material.history)
    return replace(
        scene,
        lights=lights,
        light_model=_f32_fields(scene.light_model, ("ambient",)),
        color_material=replace(scene.color_material, history=history),
        material=Materials(_f32_fields(scene.material.front, mat), _f32_fields(scene.material.back, mat)),
        modelview=_f32(scene.modelview),
        projection=_f32(scene.projection),
        vertices=Vertices(*(a.astype(np.float32).astype(np.float64) for a in (v.position, v.normal, v.color))),
    )
