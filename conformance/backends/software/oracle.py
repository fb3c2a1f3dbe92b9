"""litmus's own oracle wrapped as a Backend: what an exact GL would return to each probe.

It must pass every check the suite makes (the suite's sanity check). Every probe runs its calls on the
oracle's state machine (``oracle.glstate.machine.execute``), which gives the GL errors the calls raise (an
erroneous call leaves its state as it was), the state glGet* reads, and each draw's Scene and shading
(``shade_draw``). A scene probe's stream is the one the GL backends run (``probes.probe_stream``). On top of
the machine the backend models what the probes observe: the feedback projection and primitive order,
front/back selection by window-space area, culling, flat shading's provoking vertex, and a small rasteriser
for the image probe (pixel centres, perspective-correct interpolation; edge pixels are not modelled exactly,
as the judges look at interior pixels only). Pure Python: it also shows that a third-party backend needs no
GL at all.

The calls probe answers what stream_run.py reads from a GL: each draw's feedback (the draw's own shading,
faces by window-space area, culling, flat shading; no clipping), the queries' values, the errors where the
probe reads them.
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
    ProbeStream,
    feedback_plan,
    front_facing,
    image_size,
    primitives,
    probe_stream,
    provoking_vertex,
)
from conformance.backends.stream_feedback import error_read_points
from conformance.vocabulary import STREAM_PROBE
from oracle.calls import Call, CallStream, point_loop_at
from oracle.geometry import window_coordinates
from oracle.glstate.machine import Draw, Execution, GLState, execute, shade_draw
from oracle.matrices import matrix
from oracle.scene import MAX_LIGHTS, Scene, Vertices
from oracle.scene_calls import scene_stream
from oracle.shading import Shading


def machine_stream(ps: ProbeStream) -> CallStream:
    """A probe's stream as the state machine runs it: the point probe's per-vertex loop (glLoadMatrixf +
    glDrawArrays(GL_POINTS, i, 1) per vertex) as one glDrawArrays(GL_POINTS, 0, n) at the loop's first call,
    since the loop loads a projection per vertex to place it on a pixel of its own, which moves where a vertex
    lands, never its colour; the calls before the loop keep their indices."""
    calls = ps.stream.calls
    for k in range(len(calls)):
        pairs = point_loop_at(calls, k)
        if pairs >= 1 and calls[k + 1].args[1] == 0:
            return replace(ps.stream, calls=(*calls[:k], Call("glDrawArrays", ("GL_POINTS", 0, pairs)),
                                             *calls[k + 2 * pairs:]))
    return ps.stream


def scene_as_drawn(scene: Scene, max_lights: int = MAX_LIGHTS) -> Scene:
    """The Scene GL lights after the scene's own calls (``scene_stream``): a call GL rejects leaves its state at
    GL's default, as the state machine's draw of them says."""
    (draw,) = execute(scene_stream(scene), max_lights=max_lights).draws
    return draw.scene


def probe_state(state: GLState) -> dict[str, Any]:
    """What glGet* returns after a probe's calls, from the state machine's final state: every light's
    parameters (position and spot direction in eye coordinates), both faces' material, the light model."""
    lights = {}
    for light in state.lights:
        lights[light.index] = {
            "ambient": list(light.ambient), "diffuse": list(light.diffuse), "specular": list(light.specular),
            "position": [float(x) for x in light.eye_position],
            "spot_direction": [float(x) for x in light.eye_spot_direction],
            "spot_exponent": light.spot_exponent, "spot_cutoff": light.spot_cutoff,
            "constant_attenuation": light.constant_attenuation, "linear_attenuation": light.linear_attenuation,
            "quadratic_attenuation": light.quadratic_attenuation, "enabled": bool(light.enabled)}
    material = {face: {name: list(values[name]) if name != "shininess" else values[name]
                       for name in ("ambient", "diffuse", "specular", "emission", "shininess")}
                for face, values in state.material.items()}
    return {"max_lights": state.max_lights, "lights": lights, "material": material, "lighting": state.lighting,
            "light_model": {"ambient": list(state.light_model_ambient), "local_viewer": state.local_viewer,
                            "two_side": state.two_side, "color_control": state.color_control}}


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

    def probe_shading(self, scene: Scene, draw: Draw, rejected: bool) -> Shading:
        """The colours a scene probe lights ``scene`` with, given the state machine's ``draw`` of the probe's
        calls (``rejected``: GL rejected one of them): the machine's ``shade_draw``."""
        return shade_draw(draw, terms=False)

    def _scene_run(self, probe: str, scene: Scene, size: tuple[int, int] | None = None) \
            -> tuple[Draw, list[dict], dict]:
        """The probe's one draw on the state machine, the GL errors its calls raise, the state glGet* reads."""
        stream = machine_stream(probe_stream(probe, scene, size=size))
        ex = execute(stream, max_lights=self.max_lights)
        errors = [{"call": str(stream.calls[e.call]), "error": e.error, "index": e.call} for e in ex.errors]
        (draw,) = ex.draws
        return draw, errors, probe_state(ex.state)

    def _result(self, probe: str, errors: list[dict], start: float, **kw: Any) -> ProbeResult:
        r = ProbeResult("gl-error" if errors else "ok", probe, gl_errors=errors, **kw)
        r.elapsed_s = time.perf_counter() - start
        return r

    def _feedback_one(self, scene: Scene) -> ProbeResult:
        start = time.perf_counter()
        plan = feedback_plan(scene)
        if not plan.supported:
            return ProbeResult("unsupported", "feedback", detail=plan.note)
        draw, errors, state = self._scene_run("feedback", scene)
        s, drawn = self.probe_shading(scene, draw, bool(errors)), draw.scene
        window = window_coordinates(drawn)
        rows_idx, rows_col, rows_poly, tokens = [], [], [], []
        for p, prim in enumerate(primitives(drawn.primitive, len(drawn.vertices))):
            idx = list(prim)
            face = "front"
            if drawn.primitive in POLYGON_PRIMITIVES and drawn.lighting and drawn.light_model.two_side \
                    and not front_facing(drawn, window[idx, :2]):
                face = "back"
            colors = s.face(face).primary[idx]
            if drawn.shade_model == "flat":
                colors = np.repeat(s.face(face).primary[[provoking_vertex(drawn.primitive, prim)]], len(idx), 0)
            rows_idx += idx
            rows_col.append(colors)
            rows_poly += [p] * len(idx)
            if drawn.primitive in LINE_PRIMITIVES:
                tokens.append("line_reset" if p == 0 or drawn.primitive == "lines" else "line")
            else:
                tokens.append("point" if drawn.primitive == "points" else "polygon")
        index = np.asarray(rows_idx, dtype=np.int64)
        return self._result("feedback", errors, start, colors=np.concatenate(rows_col) if rows_col else
                            np.zeros((0, 4)), window=window[index], vertex_index=index,
                            polygon=np.asarray(rows_poly, dtype=np.int64), tokens=tokens, state=state,
                            detail=f"projection: {plan.note}")

    def _point_one(self, scene: Scene) -> ProbeResult:
        start = time.perf_counter()
        draw, errors, state = self._scene_run("point", scene)
        s = self.probe_shading(scene, draw, bool(errors))
        return self._result("point", errors, start, colors=_summed(s, "front"), state=state)

    def _image_one(self, scene: Scene, size: tuple[int, int] | None) -> ProbeResult:
        start = time.perf_counter()
        width, height = image_size(scene, size)
        draw, errors, state = self._scene_run("image", scene, size)
        if draw.primitive not in POLYGON_PRIMITIVES:
            return ProbeResult("unsupported", "image", gl_errors=errors, state=state,
                               detail="the oracle rasterises polygons only")
        img = rasterise(draw.scene, self.probe_shading(scene, draw, bool(errors)), width, height)
        return self._result("image", errors, start, image=np.round(np.clip(img, 0, 1) * 255) / 255,
                            image_float=img, state=state, detail="rows bottom-up; oracle rasteriser")

    def _calls_one(self, stream: CallStream, size: tuple[int, int] | None) -> ProbeResult:
        start = time.perf_counter()
        try:
            ex = execute(stream, max_lights=self.max_lights)
        except ValueError as exc:  # a modelled call whose arguments do not parse
            return ProbeResult("error", STREAM_PROBE, detail=str(exc))
        parts = [_draw_feedback(d, self._draw_shading(d)) for d in ex.draws]
        rows = [p for p in parts if p is not None]
        tokens: list[str] = []
        polygon = []
        for p in rows:
            polygon.append(p["polygon"] + len(tokens))
            tokens += p["tokens"]

        def cat(key: str, width: int, dtype: type = np.float64) -> np.ndarray:
            got = [p[key] for p in rows]
            return np.concatenate(got).astype(dtype) if got else np.zeros((0, width) if width else 0, dtype)

        state = _stream_state(stream, ex)
        r = ProbeResult("ok", STREAM_PROBE, colors=cat("colors", 4), window=cat("window", 3),
                        vertex_index=cat("vertex_index", 0, np.int64), polygon=np.concatenate(polygon) if polygon
                        else np.zeros(0, np.int64), draw=cat("draw", 0, np.int64), tokens=tokens,
                        gl_errors=_stream_errors(stream, ex), state=state,
                        detail=f"{len(stream.calls)} calls, {len(ex.draws)} draws; oracle state machine")
        if size is not None:
            width, height = int(size[0]), int(size[1])
            img = np.zeros((height, width, 4))
            for d in ex.draws:
                s = self._draw_shading(d)
                if s is not None and d.primitive in POLYGON_PRIMITIVES and d.judged:
                    v, j = d.scene.vertices, d.judged
                    judged = Vertices(v.position[:j], v.normal[:j], v.color[:j])
                    rasterise(replace(d.scene, vertices=judged, primitive=d.primitive), s, width, height, into=img,
                              cull=d.cull)
            r.image, r.image_float = np.round(np.clip(img, 0, 1) * 255) / 255, img
            r.detail += "; image: the oracle rasteriser, polygons only"
        r.elapsed_s = time.perf_counter() - start
        return r

    def _draw_shading(self, d: Draw) -> Shading | None:
        """The draw's shading, None where the oracle cannot light it (the draw is then not judged)."""
        if not d.judged:
            return None
        try:
            return shade_draw(d, terms=False)
        except (ValueError, ArithmeticError):
            return None

    def calls(self, streams: Sequence[CallStream], size: tuple[int, int] | None = None) -> list[ProbeResult]:
        return [self._calls_one(s, size) for s in streams]

    def feedback(self, scenes: Sequence[Scene], **opts: Any) -> list[ProbeResult]:
        return [self._feedback_one(s) for s in scenes]

    def point_probe(self, scenes: Sequence[Scene]) -> list[ProbeResult]:
        return [self._point_one(s) for s in scenes]

    def image(self, scenes: Sequence[Scene], size: tuple[int, int] | None = None) -> list[ProbeResult]:
        return [self._image_one(s, size) for s in scenes]

    def close(self) -> None:
        pass


def _draw_feedback(d: Draw, s: Shading | None) -> dict[str, Any] | None:
    """What GL's feedback holds for one draw of a stream: its complete primitives, each vertex's colour from
    the face GL lights it with, culled polygons left out (the stream's own projection: nothing is clipped)."""
    if s is None:
        return None
    scene = d.scene
    window = window_coordinates(replace(scene, primitive="points"))
    rows_idx, rows_col, rows_poly, tokens = [], [], [], []
    polygons = d.primitive in POLYGON_PRIMITIVES
    for prim in primitives(d.primitive, d.judged):
        idx = list(prim)
        front = front_facing(scene, window[idx, :2]) if polygons else True
        if polygons and d.cull is not None and (d.cull == "front_and_back" or d.cull == ("front" if front else "back")):
            continue
        face = "back" if polygons and scene.lighting and scene.light_model.two_side and not front else "front"
        colors = s.face(face).primary[idx]
        if scene.shade_model == "flat":
            colors = np.repeat(s.face(face).primary[[provoking_vertex(d.primitive, prim)]], len(idx), 0)
        rows_idx += idx
        rows_col.append(colors)
        rows_poly += [len(tokens)] * len(idx)
        if d.primitive in LINE_PRIMITIVES:
            tokens.append("line_reset" if not tokens or d.primitive == "lines" else "line")
        else:
            tokens.append("point" if d.primitive == "points" else "polygon")
    index = np.asarray(rows_idx, dtype=np.int64)
    elements = np.asarray(d.elements, dtype=np.int64) if d.elements else None
    return {"colors": np.concatenate(rows_col) if rows_col else np.zeros((0, 4)), "window": window[index],
            "vertex_index": elements[index] if elements is not None else index,
            "polygon": np.asarray(rows_poly, dtype=np.int64), "draw": np.full(len(index), d.ordinal, np.int64),
            "tokens": tokens}


def _stream_errors(stream: CallStream, ex: Execution) -> list[dict[str, Any]]:
    """The execution's errors where the calls probe reads them (inside glBegin/glEnd: at its glEnd)."""
    read_at = error_read_points(stream)
    out = []
    for e in ex.errors:
        at, span = read_at[e.call] if 0 <= e.call < len(read_at) else (e.call, None)
        entry: dict[str, Any] = {"index": at, "call": str(stream.calls[at]), "error": e.error}
        if span is not None:
            entry["span"] = list(span)
        out.append(entry)
    return out


def _stream_state(stream: CallStream, ex: Execution) -> dict[str, Any]:
    """The calls probe's ``state``: draws, queries, the stream's glGetError calls (never executed)."""
    queries = [{"index": q.call, "call": str(stream.calls[q.call]), "value": [float(v) for v in q.value]}
               for q in ex.queries if q.name != "glGetError"]
    reads = [q.call for q in ex.queries if q.name == "glGetError"]
    return {"draws": len(ex.draws), "queries": queries, "error_reads": reads, "skipped": []}


def rasterise(scene: Scene, s: Shading, width: int, height: int, into: np.ndarray | None = None,
              cull: str | None = None) -> np.ndarray:
    """(H, W, 4) colour-summed image of the scene's polygons at pixel centres, drawn in order, unclamped sum
    (drawn over ``into`` when given); ``cull``: the face GL_CULL_FACE discards, as in glstate's Draw."""
    img = np.zeros((height, width, 4)) if into is None else into
    window = window_coordinates(scene)
    clip_w = scene.vertices.position @ (matrix(scene.projection) @ matrix(scene.modelview))[3]
    colors = {"front": _summed(s, "front"), "back": _summed(s, "back")}
    ys, xs = np.mgrid[0:height, 0:width] + 0.5
    for prim in primitives(scene.primitive, len(scene.vertices)):
        idx = list(prim)
        front = front_facing(scene, window[idx, :2])
        if cull is not None and (cull == "front_and_back" or cull == ("front" if front else "back")):
            continue
        face = "back" if scene.lighting and scene.light_model.two_side and not front else "front"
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
