"""16.16 fixed point (GLfixed), as OpenGL ES 1.1's ``x`` entry points take it: the value x / 65536.

A scene sent through the ``x`` entry points must hold only values that 16.16 represents exactly, so that the
oracle, which reads the scene, sees what GL receives: ``fixed_scene`` rounds every number of a scene to the
nearest 16.16 value (None when one is outside 16.16's range), ``to_fixed`` gives the GLfixed integers of
values already representable and refuses any other. No OpenGL here.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace

import numpy as np

from oracle.scene import ColorMaterial, Light, LightModel, Material, Materials, Scene, Vertices

ONE = 65536
FIXED_MIN = -(2**31)
FIXED_MAX = 2**31 - 1
LARGEST = FIXED_MAX / ONE  # 32767.99998...


class NotFixed(ValueError):
    """A value 16.16 cannot hold exactly (not a multiple of 1/65536, or out of range)."""


def representable(values: Sequence[float] | np.ndarray) -> bool:
    """Whether every value is exactly x / 65536 for a 32-bit x."""
    v = np.asarray(values, dtype=np.float64) * ONE
    return bool(np.all(np.isfinite(v) & (v == np.rint(v)) & (v >= FIXED_MIN) & (v <= FIXED_MAX)))


def to_fixed(values: Sequence[float] | np.ndarray) -> np.ndarray:
    """The GLfixed (int32) form of values that 16.16 represents exactly; NotFixed for any other."""
    v = np.asarray(values, dtype=np.float64)
    if not representable(v):
        bad = v.reshape(-1)[~np.array([representable([x]) for x in v.reshape(-1)])]
        raise NotFixed(f"{float(bad[0])!r} is not representable in 16.16 fixed point (a multiple of 1/65536 "
                       f"within +-{LARGEST:.5f})")
    return np.rint(v * ONE).astype(np.int32)


def _round(values: Sequence[float] | np.ndarray) -> np.ndarray:
    v = np.asarray(values, dtype=np.float64)
    if np.any(np.abs(v) > LARGEST):
        raise NotFixed(f"a value beyond +-{LARGEST:.5f} has no 16.16 form")
    return np.rint(v * ONE) / ONE


def _t(values: Sequence[float]) -> tuple[float, ...]:
    return tuple(float(x) for x in _round(values))


def _light(light: Light) -> Light:
    scalars = {k: float(_round([getattr(light, k)])[0]) for k in (
        "spot_exponent", "spot_cutoff", "constant_attenuation", "linear_attenuation", "quadratic_attenuation")}
    return replace(light, ambient=_t(light.ambient), diffuse=_t(light.diffuse), specular=_t(light.specular),
                   position=_t(light.position), spot_direction=_t(light.spot_direction),
                   modelview=_t(light.modelview), **scalars)


def _material(m: Material) -> Material:
    return replace(m, ambient=_t(m.ambient), diffuse=_t(m.diffuse), specular=_t(m.specular),
                   emission=_t(m.emission), shininess=float(_round([m.shininess])[0]))


def fixed_scene(scene: Scene) -> Scene | None:
    """The scene with every number rounded to the nearest 16.16 value; None when one is out of its range."""
    try:
        v = scene.vertices
        cm = scene.color_material
        history = tuple(replace(s, color=_t(s.color)) for s in cm.history)
        return replace(
            scene, lights=tuple(_light(lt) for lt in scene.lights),
            light_model=LightModel(_t(scene.light_model.ambient), scene.light_model.local_viewer,
                                   scene.light_model.two_side, scene.light_model.color_control),
            material=Materials(_material(scene.material.front), _material(scene.material.back)),
            color_material=ColorMaterial(cm.enabled, cm.face, cm.mode, history),
            modelview=_t(scene.modelview), projection=_t(scene.projection),
            vertices=Vertices(_round(v.position), _round(v.normal), _round(v.color)))
    except NotFixed:
        return None
