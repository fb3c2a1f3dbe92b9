"""litmus's own oracle wrapped as a Backend: what an exact GL would return to each probe.

It must pass every check the suite makes (the suite's sanity check), so it emulates the GL behaviour the
probes observe: GL_INVALID_VALUE / GL_INVALID_ENUM for out-of-range calls (the value is then left as it
was, GL's default), the feedback projection and primitive order, front/back selection by window-space
area, flat shading's provoking vertex, and a small rasteriser for the image probe (pixel centres,
perspective-correct interpolation; edge pixels are not modelled exactly, as the judges look at interior
pixels only). Pure Python: it also shows that a third-party backend needs no GL at all.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import replace
from typing import Any

import numpy as np

from conformance.backends.base import ProbeResult
from conformance.backends.probes import (
    LINE_PRIMITIVES,
    POLYGON_PRIMITIVES,
    feedback_calls,
    front_facing,
    image_calls,
    image_size,
    point_calls,
    primitives,
    provoking_vertex,
)
from conformance.glcalls import ENUMS, GLenum
from oracle.geometry import eye_light, window_coordinates
from oracle.lighting import shade
from oracle.matrices import matrix
from oracle.scene import MAX_LIGHTS, WHITE, Light, Material, Materials, Scene, effective_material
from oracle.shading import Shading

_LIGHT0 = ENUMS["GL_LIGHT0"]


def _light_of(arg: Any) -> int | None:
    is_light = isinstance(arg, GLenum) and (arg.text[8:9].isdigit() and arg.text.startswith("GL_LIGHT"))
    return arg.value - _LIGHT0 if is_light else None


def _call_error(call: Any, max_lights: int) -> str | None:
    """The error GL 2.1 raises for this call, for the calls glcalls emits."""
    name, args = getattr(call, "name", ""), getattr(call, "args", ())
    if name in ("glLightf", "glLightfv", "glEnable"):
        light = _light_of(args[0]) if args else None
        if light is not None and not 0 <= light < max_lights:
            return "GL_INVALID_ENUM"
    if name == "glLightf":
        pname, value = args[1].text, float(args[2])
        if pname == "GL_SPOT_EXPONENT" and not 0.0 <= value <= 128.0:
            return "GL_INVALID_VALUE"
        if pname == "GL_SPOT_CUTOFF" and not (0.0 <= value <= 90.0 or value == 180.0):
            return "GL_INVALID_VALUE"
        if pname.endswith("_ATTENUATION") and value < 0.0:
            return "GL_INVALID_VALUE"
    if name == "glMaterialf" and not 0.0 <= float(args[2]) <= 128.0:
        return "GL_INVALID_VALUE"
    if name == "glViewport" and (args[2] < 0 or args[3] < 0):
        return "GL_INVALID_VALUE"
    return None


def emulate_errors(scene: Scene, calls: Sequence[Any], max_lights: int = MAX_LIGHTS) -> tuple[Scene, list[dict]]:
    """The errors GL records for ``calls`` and the scene GL ends up with (rejected values left at default)."""
    errors = []
    for k, call in enumerate(calls):
        err = _call_error(call, max_lights)
        if err:
            errors.append({"call": str(call), "error": err, "index": k})
    lights = []
    for light in scene.lights:
        if not 0 <= light.index < max_lights:
            continue
        default = Light(index=light.index)
        fixes = {}
        if not 0.0 <= light.spot_exponent <= 128.0:
            fixes["spot_exponent"] = default.spot_exponent
        if not (0.0 <= light.spot_cutoff <= 90.0 or light.spot_cutoff == 180.0):
            fixes["spot_cutoff"] = default.spot_cutoff
        for name in ("constant_attenuation", "linear_attenuation", "quadratic_attenuation"):
            if getattr(light, name) < 0.0:
                fixes[name] = getattr(default, name)
        lights.append(replace(light, **fixes))
    faces = {}
    for face in ("front", "back"):
        m = getattr(scene.material, face)
        faces[face] = m if 0.0 <= m.shininess <= 128.0 else replace(m, shininess=Material().shininess)
    fixed = replace(scene, lights=tuple(lights), material=Materials(**faces))
    if any(v < 0 for v in scene.viewport[2:]):
        fixed = replace(fixed, viewport=(0, 0, 64, 64))
    return fixed, errors


def oracle_state(scene: Scene, max_lights: int = MAX_LIGHTS) -> dict[str, Any]:
    """What glGet* would return after the scene's state calls (before any vertex is drawn)."""
    lights = {}
    for light in scene.lights:
        el = eye_light(light)
        lights[int(light.index)] = {
            "ambient": list(light.ambient), "diffuse": list(light.diffuse), "specular": list(light.specular),
            "position": [float(x) for x in el.position], "spot_direction": [float(x) for x in el.spot_direction],
            "spot_exponent": light.spot_exponent, "spot_cutoff": light.spot_cutoff,
            "constant_attenuation": light.constant_attenuation, "linear_attenuation": light.linear_attenuation,
            "quadratic_attenuation": light.quadratic_attenuation, "enabled": bool(light.enabled)}
    material = {}
    history = scene.color_material.history
    current = history[-1].color if history else WHITE  # the current colour when the state is queried
    for face in ("front", "back"):
        m = effective_material(scene, face)
        entry = {name: list(getattr(m, name)) for name in ("ambient", "diffuse", "specular", "emission")}
        entry["shininess"] = m.shininess
        for name in ("ambient", "diffuse", "specular", "emission"):
            if scene.color_material.tracks(face, name):
                entry[name] = list(current)  # enabling or switching GL_COLOR_MATERIAL copies the current colour
        material[face] = entry
    lm = scene.light_model
    return {"max_lights": max_lights, "lights": lights, "material": material, "lighting": scene.lighting,
            "light_model": {"ambient": list(lm.ambient), "local_viewer": lm.local_viewer, "two_side": lm.two_side,
                            "color_control": lm.color_control}}


def _summed(shading: Shading, face: str) -> np.ndarray:
    """Primary + secondary RGB (the colour sum), primary alpha: what reaches a float framebuffer."""
    f = shading.face(face)
    out = f.primary.copy()
    out[:, :3] += f.secondary[:, :3]
    return out


class OracleBackend:
    name = "oracle"

    def __init__(self, name: str = "oracle", max_lights: int = MAX_LIGHTS):
        self.name = name
        self.max_lights = max_lights

    def describe(self) -> dict[str, Any]:
        return {"name": self.name, "vendor": "litmus", "renderer": "litmus float64 oracle",
                "version": "2.1 (fixed-function lighting only)", "extensions": [], "max_lights": self.max_lights,
                "libraries": {"numpy": np.__version__}}

    def _prepare(self, scene: Scene, calls: Sequence[Any]) -> tuple[Scene, list[dict], dict, Shading]:
        fixed, errors = emulate_errors(scene, calls, self.max_lights)
        return fixed, errors, oracle_state(fixed, self.max_lights), shade(fixed, terms=False)

    def _result(self, probe: str, errors: list[dict], start: float, **kw: Any) -> ProbeResult:
        r = ProbeResult("gl-error" if errors else "ok", probe, gl_errors=errors, **kw)
        r.elapsed_s = time.perf_counter() - start
        return r

    def _feedback_one(self, scene: Scene) -> ProbeResult:
        start = time.perf_counter()
        calls, plan = feedback_calls(scene)
        if not plan.supported:
            return ProbeResult("unsupported", "feedback", detail=plan.note)
        fixed, errors, state, s = self._prepare(scene, calls)
        window = window_coordinates(replace(fixed, projection=plan.projection))
        rows_idx, rows_col, rows_poly, tokens = [], [], [], []
        for p, prim in enumerate(primitives(fixed.primitive, len(fixed.vertices))):
            idx = list(prim)
            face = "front"
            if fixed.primitive in POLYGON_PRIMITIVES and fixed.lighting and fixed.light_model.two_side \
                    and not front_facing(fixed, window[idx, :2]):
                face = "back"
            colors = s.face(face).primary[idx]
            if fixed.shade_model == "flat":
                colors = np.repeat(s.face(face).primary[[provoking_vertex(fixed.primitive, prim)]], len(idx), 0)
            rows_idx += idx
            rows_col.append(colors)
            rows_poly += [p] * len(idx)
            if fixed.primitive in LINE_PRIMITIVES:
                tokens.append("line_reset" if p == 0 or fixed.primitive == "lines" else "line")
            else:
                tokens.append("point" if fixed.primitive == "points" else "polygon")
        index = np.asarray(rows_idx, dtype=np.int64)
        return self._result("feedback", errors, start, colors=np.concatenate(rows_col) if rows_col else
                            np.zeros((0, 4)), window=window[index], vertex_index=index,
                            polygon=np.asarray(rows_poly, dtype=np.int64), tokens=tokens, state=state,
                            detail=f"projection: {plan.note}")

    def _point_one(self, scene: Scene) -> ProbeResult:
        start = time.perf_counter()
        _, errors, state, s = self._prepare(scene, point_calls(scene))
        return self._result("point", errors, start, colors=_summed(s, "front"), state=state)

    def _image_one(self, scene: Scene, size: tuple[int, int] | None) -> ProbeResult:
        start = time.perf_counter()
        width, height = image_size(scene, size)
        fixed, errors, state, s = self._prepare(scene, image_calls(scene, size))
        if fixed.primitive not in POLYGON_PRIMITIVES:
            return ProbeResult("unsupported", "image", gl_errors=errors, state=state,
                               detail="the oracle rasterises polygons only")
        img = rasterise(replace(fixed, viewport=(0, 0, width, height)), s, width, height)
        return self._result("image", errors, start, image=np.round(np.clip(img, 0, 1) * 255) / 255,
                            image_float=img, state=state, detail="rows bottom-up; oracle rasteriser")

    def feedback(self, scenes: Sequence[Scene], **opts: Any) -> list[ProbeResult]:
        return [self._feedback_one(s) for s in scenes]

    def point_probe(self, scenes: Sequence[Scene]) -> list[ProbeResult]:
        return [self._point_one(s) for s in scenes]

    def image(self, scenes: Sequence[Scene], size: tuple[int, int] | None = None) -> list[ProbeResult]:
        return [self._image_one(s, size) for s in scenes]

    def close(self) -> None:
        pass


def rasterise(scene: Scene, s: Shading, width: int, height: int) -> np.ndarray:
    """(H, W, 4) colour-summed image of the scene's polygons at pixel centres, drawn in order, unclamped sum."""
    img = np.zeros((height, width, 4))
    window = window_coordinates(scene)
    clip_w = scene.vertices.position @ (matrix(scene.projection) @ matrix(scene.modelview))[3]
    colors = {"front": _summed(s, "front"), "back": _summed(s, "back")}
    ys, xs = np.mgrid[0:height, 0:width] + 0.5
    for prim in primitives(scene.primitive, len(scene.vertices)):
        idx = list(prim)
        face = "back" if scene.lighting and scene.light_model.two_side and not front_facing(scene, window[idx, :2]) \
            else "front"
        c = colors[face]
        flat = c[provoking_vertex(scene.primitive, prim)] if scene.shade_model == "flat" else None
        for j in range(1, len(idx) - 1):
            tri = [idx[0], idx[j], idx[j + 1]]
            (x0, y0), (x1, y1), (x2, y2) = window[tri, :2]
            area = (x1 - x0) * (y2 - y0) - (x2 - x0) * (y1 - y0)
            if area == 0:
                continue
            b0 = ((x1 - xs) * (y2 - ys) - (x2 - xs) * (y1 - ys)) / area
            b1 = ((x2 - xs) * (y0 - ys) - (x0 - xs) * (y2 - ys)) / area
            b2 = 1.0 - b0 - b1
            inside = (b0 >= 0) & (b1 >= 0) & (b2 >= 0)
            if not inside.any():
                continue
            if flat is not None:
                img[inside] = flat
                continue
            wts = np.stack([b0[inside], b1[inside], b2[inside]], axis=1) / clip_w[tri]
            wts /= wts.sum(axis=1, keepdims=True)
            img[inside] = wts @ c[tri]
    return img
