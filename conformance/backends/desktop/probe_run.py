"""The feedback, point and image probes on a desktop GL context (worker side): each scene's probe stream.

``run_probe_stream(backend, ps)`` executes ``probes.probe_stream``'s stream with the one executor
(stream_run.StreamExecutor, every GL error read after every call, the point loop as one batch) between the
backend's ``begin()`` and ``end()``, reads the scene's state back by glGet just before call ``ps.query_at``
(``query_state``), and reads back what ``ps.read`` names: the feedback buffer (the stream marked for
feedback, each vertex tagged with its index), a GL_RGBA32F framebuffer (point), or a GL_RGBA8 and then a
GL_RGBA32F framebuffer (image).
"""

from __future__ import annotations

import ctypes
import time
from collections.abc import Sequence
from typing import Any

import numpy as np
from OpenGL import GL
from OpenGL.raw.GL.VERSION import GL_1_0

from conformance.backends.base import ProbeResult
from conformance.backends.desktop.gl_errors import ERROR_NAMES, error_codes
from conformance.backends.desktop.stream_run import StreamExecutor, unchecked
from conformance.backends.probes import UNDRAWN, ProbeStream, parse_feedback

LIGHT_PARAMS = {"ambient": GL.GL_AMBIENT, "diffuse": GL.GL_DIFFUSE, "specular": GL.GL_SPECULAR,
                "position": GL.GL_POSITION, "spot_direction": GL.GL_SPOT_DIRECTION,
                "spot_exponent": GL.GL_SPOT_EXPONENT, "spot_cutoff": GL.GL_SPOT_CUTOFF,
                "constant_attenuation": GL.GL_CONSTANT_ATTENUATION, "linear_attenuation": GL.GL_LINEAR_ATTENUATION,
                "quadratic_attenuation": GL.GL_QUADRATIC_ATTENUATION}
MATERIAL_PARAMS = {"ambient": GL.GL_AMBIENT, "diffuse": GL.GL_DIFFUSE, "specular": GL.GL_SPECULAR,
                   "emission": GL.GL_EMISSION, "shininess": GL.GL_SHININESS}
LIGHT_SCALARS = ("spot_exponent", "spot_cutoff", "constant_attenuation", "linear_attenuation",
                 "quadratic_attenuation")


def _floats(v: Any) -> list[float]:
    return [float(x) for x in np.asarray(v, dtype=np.float64).reshape(-1)]


def query_state(lights: Sequence[int], max_lights: int) -> dict[str, Any]:
    """What GL reports back: eye-space light positions and spot directions of ``lights`` (those below
    ``max_lights``), both faces' materials, the light model."""
    out_lights = {}
    for index in lights:
        if 0 <= index < max_lights:
            gl_light = GL.GL_LIGHT0 + int(index)
            entry: dict[str, Any] = {name: _floats(GL.glGetLightfv(gl_light, p)) for name, p in LIGHT_PARAMS.items()}
            for name in LIGHT_SCALARS:
                entry[name] = entry[name][0]
            entry["enabled"] = bool(GL.glIsEnabled(gl_light))
            out_lights[int(index)] = entry
    material = {}
    for face, gl_face in (("front", GL.GL_FRONT), ("back", GL.GL_BACK)):
        m = {name: _floats(GL.glGetMaterialfv(gl_face, p)) for name, p in MATERIAL_PARAMS.items()}
        m["shininess"] = m["shininess"][0]
        material[face] = m
    control = int(GL.glGetIntegerv(GL.GL_LIGHT_MODEL_COLOR_CONTROL))
    light_model = {
        "ambient": _floats(GL.glGetFloatv(GL.GL_LIGHT_MODEL_AMBIENT)),
        "local_viewer": bool(GL.glGetIntegerv(GL.GL_LIGHT_MODEL_LOCAL_VIEWER)),
        "two_side": bool(GL.glGetIntegerv(GL.GL_LIGHT_MODEL_TWO_SIDE)),
        "color_control": "separate_specular" if control == GL.GL_SEPARATE_SPECULAR_COLOR else "single",
    }
    state = {"max_lights": max_lights, "lights": out_lights, "material": material, "light_model": light_model,
             "lighting": bool(GL.glIsEnabled(GL.GL_LIGHTING))}
    leftover = error_codes()
    if leftover:
        state["query_errors"] = [ERROR_NAMES.get(c, hex(c)) for c in leftover]
    return state


def execute(ps: ProbeStream, max_lights: int, feedback: bool = False,
            executor: type[StreamExecutor] = StreamExecutor) -> tuple[StreamExecutor, dict[str, Any]]:
    """Run the probe's stream, the state read back just before call ``ps.query_at``."""
    ex = executor(ps.stream, feedback=feedback, batch_points=not feedback)
    ex.run(0, ps.query_at)
    state = query_state(ps.lights, max_lights)
    ex.run(ps.query_at)
    return ex, state


def _skipped(ex: StreamExecutor) -> str:
    return "; ".join(f"call {s['index']} {s['call'][:80]}: {s['reason']}" for s in ex.skipped[:3])


def _clear(color: tuple[float, float, float, float]) -> None:
    GL_1_0.glClearColor(*color)
    GL_1_0.glClear(GL.GL_COLOR_BUFFER_BIT)
    error_codes()


def _read(width: int, height: int, fmt: int) -> np.ndarray:
    dtype, gl_type = (np.uint8, GL.GL_UNSIGNED_BYTE) if fmt == GL.GL_RGBA8 else (np.float32, GL.GL_FLOAT)
    out = np.empty((height, width, 4), dtype=dtype)
    if fmt == GL.GL_RGBA8:  # float rows are 4-aligned already; a pack alignment of 1 takes Mesa's slow path
        GL_1_0.glPixelStorei(GL.GL_PACK_ALIGNMENT, 1)
    GL_1_0.glReadPixels(0, 0, width, height, GL.GL_RGBA, gl_type, out.ctypes.data_as(ctypes.c_void_p))
    return out


def _feedback(backend: Any, ps: ProbeStream) -> ProbeResult:
    buf = np.zeros(ps.feedback_floats, dtype=np.float32)
    GL_1_0.glFeedbackBuffer(ps.feedback_floats, GL.GL_4D_COLOR_TEXTURE, buf.ctypes.data_as(ctypes.c_void_p))
    GL_1_0.glRenderMode(GL.GL_FEEDBACK)
    error_codes()
    ex, state = execute(ps, backend.max_lights, feedback=True)
    count = int(GL_1_0.glRenderMode(GL.GL_RENDER))
    if ex.skipped:
        return ProbeResult("error", "feedback", gl_errors=ex.errors, state=state, detail=_skipped(ex))
    if count < 0:
        return ProbeResult("error", "feedback", gl_errors=ex.errors, state=state,
                           detail=f"feedback buffer of {len(buf)} floats overflowed")
    parsed = parse_feedback(buf[:count], ps.vertices)
    detail = f"projection: {ps.note}"
    status = "ok"
    if parsed.problems:
        status = "error"
        detail += "; " + "; ".join(parsed.problems)
    return ProbeResult(status, "feedback", colors=parsed.colors, window=parsed.window,
                       vertex_index=parsed.vertex_index, polygon=parsed.polygon, tokens=parsed.tokens,
                       gl_errors=ex.errors, state=state, detail=detail)


def _point(backend: Any, ps: ProbeStream) -> ProbeResult:
    width, height = ps.size
    if not backend.fbos.bind(GL.GL_RGBA32F, width, height):
        return ProbeResult("unsupported", "point", detail="no complete GL_RGBA32F framebuffer object "
                           f"of {width}x{height}")
    _clear(ps.clear)
    ex, state = execute(ps, backend.max_lights)
    pixels = _read(width, height, GL.GL_RGBA32F)
    if ex.skipped:
        return ProbeResult("error", "point", gl_errors=ex.errors, state=state, detail=_skipped(ex))
    colors = pixels.reshape(-1, 4)[:ps.vertices].astype(np.float64)
    colors[np.all(colors == UNDRAWN, axis=1)] = np.nan
    return ProbeResult("ok", "point", colors=colors, gl_errors=ex.errors, state=state,
                       detail=f"{ps.vertices} one-pixel points in a {width}x{height} GL_RGBA32F framebuffer; "
                              "front face")


def _image(backend: Any, ps: ProbeStream) -> ProbeResult:
    width, height = ps.size
    if not backend.fbos.bind(GL.GL_RGBA8, width, height):
        return ProbeResult("unsupported", "image", detail=f"no complete GL_RGBA8 framebuffer of {width}x{height}")
    _clear(ps.clear)
    ex, state = execute(ps, backend.max_lights)
    img8 = _read(width, height, GL.GL_RGBA8)
    if ex.skipped:
        return ProbeResult("error", "image", gl_errors=ex.errors, state=state, detail=_skipped(ex))
    detail = "rows bottom-up (image[y, x] is window pixel (x, y))"
    image_float = None
    backend.end()
    backend.begin()
    if backend.fbos.bind(GL.GL_RGBA32F, width, height):
        _clear(ps.clear)
        StreamExecutor(ps.stream, feedback=False).run()
        image_float = _read(width, height, GL.GL_RGBA32F).astype(np.float64)
    else:
        detail += "; no GL_RGBA32F framebuffer: image_float left out"
    return ProbeResult("ok", "image", image=img8.astype(np.float64) / 255.0, image_float=image_float,
                       gl_errors=ex.errors, state=state, detail=detail)


_READS = {"feedback": _feedback, "float_pixels": _point, "pixels": _image}


def run_probe_stream(backend: Any, ps: ProbeStream) -> ProbeResult:
    """One scene's probe on ``backend`` (a GLBackend: its begin()/end(), framebuffers and max_lights)."""
    if not ps.supported:
        return ProbeResult("unsupported", ps.probe, detail=ps.note)
    start = time.perf_counter()
    with unchecked():
        backend.begin()
        try:
            result = _READS[ps.read](backend, ps)
        finally:
            backend.end()
    if result.gl_errors and result.status == "ok":
        result.status = "gl-error"
    result.elapsed_s = time.perf_counter() - start
    return result
