"""From the machine's state to the Scene a draw is lit under, and a draw's shading over its segments.

A Scene holds only finite numbers and vertices with w != 0 (``oracle.scene.structure_problems``); GL state may
hold anything (a NaN the spec calls undefined, an infinity a float32 entry point rounded to). Where such a
value is in the state it is replaced by GL's default in the Scene, and, where the draw's output depends on
it, the draw's vertices and pixels are marked unjudged with the reason. Lights are given as the oracle takes
them: with the modelview of their glLight calls where position and spot direction were set under the same
one, else both in eye coordinates under the identity.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from oracle.glstate.state import FACE_NAMES, MATERIAL_COLOR_PARAMS, GLState, LightState, matrix_tuple
from oracle.glstate.types import Draw
from oracle.lighting import shade
from oracle.scene import (
    IDENTITY,
    MAX_LIGHTS,
    PRIMITIVES,
    ColorMaterial,
    Light,
    LightModel,
    Material,
    Materials,
    Scene,
    Vertices,
)
from oracle.shading import FaceShading, Shading, Terms


def fits(primitive: str, n: int) -> bool:
    """Whether n vertices are a valid count for a Scene of ``primitive``."""
    least, multiple = PRIMITIVES[primitive]
    return n == 0 or (n >= least and n % multiple == 0)


def judged_count(primitive: str, n: int) -> int:
    """How many of n vertices belong to complete primitives (2.6.1: an incomplete primitive is ignored)."""
    least, multiple = PRIMITIVES[primitive]
    if n < least:
        return 0
    return n - n % multiple


def _finite(x: Any) -> bool:
    return bool(np.all(np.isfinite(np.asarray(x, dtype=np.float64))))


@dataclass
class _Checker:
    """Collects why the vertices and pixels of a draw cannot be judged, from the state's non-finite values."""

    state: GLState
    vertex: list[str] = field(default_factory=list)
    pixel: list[str] = field(default_factory=list)

    def origin(self, key: str) -> str:
        if key in self.state.undefined:
            return self.state.undefined[key]
        call = self.state.provenance.get(key)
        return f"a non-finite value, set at call {call} (2.1.1: the result is unspecified)" if call is not None \
            else "a non-finite value (2.1.1: the result is unspecified)"

    def note(self, key: str, what: str, vertex: bool, pixel: bool) -> None:
        text = f"{what}: {self.origin(key)}"
        if vertex and text not in self.vertex:
            self.vertex.append(text)
        if pixel and text not in self.pixel:
            self.pixel.append(text)


def _light_scene(light: LightState, check: _Checker, matters: bool) -> Light | None:
    """The oracle's Light for a light's state (None for an untouched, disabled light)."""
    if light.index >= MAX_LIGHTS:
        if matters and light.enabled:
            check.vertex.append(f"GL_LIGHT{light.index} is enabled: the oracle lights with GL_LIGHT0..7 only")
        return None
    same = light.position_matrix == light.spot_matrix
    kwargs: dict[str, Any] = dict(
        index=light.index, enabled=light.enabled, ambient=light.ambient, diffuse=light.diffuse,
        specular=light.specular, spot_exponent=light.spot_exponent, spot_cutoff=light.spot_cutoff,
        constant_attenuation=light.constant_attenuation, linear_attenuation=light.linear_attenuation,
        quadratic_attenuation=light.quadratic_attenuation)
    if same:
        kwargs.update(modelview=light.position_matrix, position=light.position, spot_direction=light.spot_direction)
    else:
        kwargs.update(modelview=IDENTITY, position=light.eye_position, spot_direction=light.eye_spot_direction)
    result = Light(**kwargs)
    if result == Light(index=light.index, enabled=False):
        return None
    bad = [name for name, v in kwargs.items() if name not in ("index", "enabled") and not _finite(v)]
    if bad:
        for name in bad:
            key = f"GL_LIGHT{light.index} {_param_key(name)}"
            check.note(key, key, matters and light.enabled, matters and light.enabled)
        return Light(index=light.index, enabled=light.enabled)
    return result


def _param_key(name: str) -> str:
    return {"modelview": "GL_POSITION"}.get(name, f"GL_{name.upper()}")


def _material(state: GLState, face: str, material: Mapping[str, Any], color: np.ndarray | None,
              check: _Checker, matters: bool) -> Material:
    tracked = state.tracked()
    values: dict[str, Any] = {}
    default = Material()
    for prop in (*MATERIAL_COLOR_PARAMS, "shininess"):
        value = material[prop]
        if (face, prop) in tracked:
            # follows each vertex's colour: the scene's value is the first vertex's, and lighting reads the colours
            value = tuple(float(x) for x in color) if color is not None and _finite(color) else value
            if not _finite(value):
                value = getattr(default, prop)
        elif not _finite(value):
            key = f"{FACE_NAMES[face]} GL_{prop.upper()}"
            check.note(key, key, matters, matters)
            value = getattr(default, prop)
        values[prop] = value if prop == "shininess" else tuple(float(x) for x in value)
    return Material(**{k: (float(v) if k == "shininess" else v) for k, v in values.items()})


def _vertex_array(values: np.ndarray, fill: Sequence[float], key: str, what: str, check: _Checker,
                  vertex: bool, pixel: bool) -> np.ndarray:
    bad = ~np.isfinite(values)
    if bad.any():
        row = int(np.argwhere(bad)[0][0])
        check.note(key, f"{what} of vertex {row}", vertex, pixel)
        values = np.where(bad, np.asarray(fill, dtype=np.float64)[None, :], values)
    return values


def build_scene(state: GLState, primitive: str, positions: np.ndarray, normals: np.ndarray, colors: np.ndarray,
                material: Mapping[str, Mapping[str, Any]] | None = None) -> tuple[Scene, list[str], list[str]]:
    """The Scene of ``state`` with these vertices (and ``material``, a snapshot, instead of the current one),
    and the reasons its vertex colours and its pixels cannot be judged."""
    check = _Checker(state)
    lit = state.lighting
    colour_matters = not lit or state.color_material
    positions = _vertex_array(positions, (0.0, 0.0, 0.0, 1.0), "vertex", "the position", check, lit, True)
    zero_w = np.flatnonzero(positions[:, 3] == 0.0) if len(positions) else np.zeros(0, dtype=int)
    if zero_w.size:
        text = f"vertex {int(zero_w[0])} has w = 0 (the oracle lights vertices with w != 0 only)"
        check.vertex.append(text)
        check.pixel.append(text)
        positions = positions.copy()
        positions[zero_w, 3] = 1.0
    normals = _vertex_array(normals, (0.0, 0.0, 1.0), "GL_CURRENT_NORMAL", "the normal", check, lit, lit)
    colors = _vertex_array(colors, (1.0, 1.0, 1.0, 1.0), "GL_CURRENT_COLOR", "the colour", check,
                           colour_matters, colour_matters)
    mv = matrix_tuple(state.modelview)
    if not _finite(mv):
        check.note("modelview", "the modelview matrix", lit, True)
        mv = IDENTITY
    proj = matrix_tuple(state.projection)
    if not _finite(proj):
        check.note("projection", "the projection matrix", False, True)
        proj = IDENTITY
    ambient = state.light_model_ambient
    if not _finite(ambient):
        check.note("GL_LIGHT_MODEL_AMBIENT", "GL_LIGHT_MODEL_AMBIENT", lit, lit)
        ambient = LightModel().ambient
    lights = tuple(li for li in (_light_scene(light, check, lit) for light in state.lights) if li is not None)
    mat = material if material is not None else state.material
    first = colors[0] if len(colors) else None
    front = _material(state, "front", mat["front"], first, check, lit)
    back = _material(state, "back", mat["back"], first, check, lit and state.two_side)
    scene = Scene(
        lighting=lit, lights=lights,
        light_model=LightModel(ambient=tuple(float(x) for x in ambient), local_viewer=state.local_viewer,
                               two_side=state.two_side, color_control=state.color_control),
        material=Materials(front, back),
        color_material=ColorMaterial(state.color_material, state.color_material_face, state.color_material_mode),
        normalize=state.normalize, rescale_normal=state.rescale_normal, modelview=mv, projection=proj,
        viewport=state.viewport, shade_model=state.shade_model, front_face=state.front_face,
        primitive=primitive if fits(primitive, len(positions)) else "points",
        vertices=Vertices(positions, normals, colors))
    return scene, check.vertex, check.pixel


# ----------------------------------------------------------------------------------------------------------
# one Shading over a draw's segments


def _cat(arrays: Sequence[np.ndarray], axis: int = 0) -> np.ndarray:
    return np.concatenate(arrays, axis=axis)


def _cat_terms(parts: Sequence[Terms | None]) -> Terms | None:
    if any(p is None for p in parts):
        return None
    per_vertex = ("emission", "scene_ambient")
    return Terms(**{name: _cat([getattr(p, name) for p in parts], axis=0 if name in per_vertex else 1)
                    for name in Terms.__dataclass_fields__})


def _cat_face(parts: Sequence[FaceShading]) -> FaceShading:
    arrays = {name: _cat([getattr(p, name) for p in parts]) for name in FaceShading.__dataclass_fields__
              if name != "terms"}
    return FaceShading(**arrays, terms=_cat_terms([p.terms for p in parts]))


def _cat_masks(parts: Sequence[Shading], attr: str, keep_empty: bool) -> dict[str, np.ndarray]:
    names = list(dict.fromkeys(k for p in parts for k in getattr(p, attr)))
    out = {}
    for name in names:
        mask = _cat([getattr(p, attr).get(name, np.zeros(len(p.front.primary), dtype=bool)) for p in parts])
        if keep_empty or mask.any():
            out[name] = mask
    return out


def shade_draw(draw: Draw, **shade_kwargs: Any) -> Shading:
    """``oracle.lighting.shade`` of each segment's scene, concatenated over the draw's judged vertices in order
    (with one segment over every vertex, exactly ``shade(draw.scene)``)."""
    segments = draw.segments
    n = len(draw.scene.vertices)
    if len(segments) == 1 and segments[0].start == 0 and segments[0].stop == n:
        return shade(draw.scene, **shade_kwargs)
    if not segments:
        return shade(replace(draw.scene, primitive="points", vertices=Vertices()), **shade_kwargs)
    parts = [shade(s.scene, **shade_kwargs) for s in segments]
    front = _cat_face([p.front for p in parts])
    two_sided = any(p.back is not p.front for p in parts)
    back = _cat_face([p.back for p in parts]) if two_sided else front
    return Shading(front, back, parts[0].light_indices, _cat_masks(parts, "flags", True),
                   _cat_masks(parts, "undefined", False))
