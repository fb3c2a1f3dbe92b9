"""The three probes on a real GL context, in this process (the worker's side; never imported by litmus's own).

``GLBackend(context)`` takes any object that has made a GL context current (osmesa.py, egl.py, or a
third-party one) and runs the calls of conformance/glcalls.py + probes.py on it through PyOpenGL. The
platform module (OpenGL.osmesa / OpenGL.EGL) must be imported before this one: PyOpenGL's EGL bindings
break when error checking is off at their import, and litmus turns it off here to read glGetError itself
after every call.
"""

from __future__ import annotations

import ctypes
import os
import time
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
import OpenGL

OpenGL.ERROR_CHECKING = False  # litmus calls glGetError itself, after every call, and records what it says
from OpenGL import GL  # noqa: E402
from OpenGL import error as gl_error  # noqa: E402
from OpenGL.raw.GL.VERSION import GL_1_0 as raw10  # noqa: E402
from OpenGL.raw.GL.VERSION import GL_1_1 as raw11  # noqa: E402

from conformance.backends.base import ProbeResult  # noqa: E402
from conformance.backends.desktop.gl_errors import ERROR_NAMES, error_codes  # noqa: E402
from conformance.backends.probes import (  # noqa: E402
    UNDRAWN,
    feedback_calls,
    image_calls,
    image_size,
    parse_feedback,
    point_calls,
    point_layout,
)
from conformance.glcalls import ArrayRef, GLCall, GLenum, OutBuffer, PointLoop  # noqa: E402
from oracle.calls import CallStream  # noqa: E402
from oracle.scene import Scene  # noqa: E402

LIGHT_PARAMS = {"ambient": GL.GL_AMBIENT, "diffuse": GL.GL_DIFFUSE, "specular": GL.GL_SPECULAR,
                "position": GL.GL_POSITION, "spot_direction": GL.GL_SPOT_DIRECTION,
                "spot_exponent": GL.GL_SPOT_EXPONENT, "spot_cutoff": GL.GL_SPOT_CUTOFF,
                "constant_attenuation": GL.GL_CONSTANT_ATTENUATION, "linear_attenuation": GL.GL_LINEAR_ATTENUATION,
                "quadratic_attenuation": GL.GL_QUADRATIC_ATTENUATION}
MATERIAL_PARAMS = {"ambient": GL.GL_AMBIENT, "diffuse": GL.GL_DIFFUSE, "specular": GL.GL_SPECULAR,
                   "emission": GL.GL_EMISSION, "shininess": GL.GL_SHININESS}
_POINTERS = {"glVertexPointer", "glNormalPointer", "glColorPointer", "glTexCoordPointer"}
_FLOAT_P = ctypes.POINTER(ctypes.c_float)


class Executor:
    """Runs a list of GLCall / PointLoop, recording every glGetError after every call."""

    def __init__(self) -> None:
        self.keep: list[Any] = []  # arrays GL holds pointers to, alive until the scene is done
        self.buffers: dict[str, np.ndarray] = {}
        self.returns: dict[str, Any] = {}
        self.errors: list[dict] = []

    def _arg(self, a: Any) -> Any:
        if isinstance(a, GLenum):
            return a.value
        if isinstance(a, tuple):
            return np.asarray(a, dtype=np.float32)
        return a

    def _call(self, call: GLCall | PointLoop) -> None:
        if isinstance(call, PointLoop):
            mats = np.ascontiguousarray(call.matrices.data, dtype=np.float32)
            self.keep.append(mats)
            base = mats.ctypes.data
            load, draw, points = raw10.glLoadMatrixf, raw11.glDrawArrays, GL.GL_POINTS
            for i in range(mats.shape[0]):
                load(ctypes.cast(base + 64 * i, _FLOAT_P))
                draw(points, i, 1)
            return
        name, args = call.name, call.args
        if name == "glFeedbackBuffer":
            size, kind, out = args
            assert isinstance(out, OutBuffer)
            buf = np.zeros(out.size, dtype=np.float32)
            self.keep.append(buf)
            self.buffers[out.name] = buf
            raw10.glFeedbackBuffer(int(size), self._arg(kind), buf.ctypes.data_as(_FLOAT_P))
        elif name == "glRenderMode":  # OpenGL.GL.glRenderMode is broken in PyOpenGL 3.1.10
            self.returns[name] = int(raw10.glRenderMode(self._arg(args[0])))
        elif name in _POINTERS:
            *head, ref = args
            assert isinstance(ref, ArrayRef)
            data = np.ascontiguousarray(ref.data, dtype=np.float32)
            self.keep.append(data)
            getattr(raw11, name)(*(self._arg(a) for a in head), ctypes.c_void_p(data.ctypes.data))
        else:
            getattr(GL, name)(*(self._arg(a) for a in args))

    def run(self, calls: Sequence[GLCall | PointLoop], before: Callable[[int], None] | None = None,
            offset: int = 0) -> None:
        """``before(k)`` is called ahead of call k (used to query state between setup and drawing)."""
        for k, call in enumerate(calls):
            if before is not None:
                before(k)
            codes: list[int] = []
            try:
                self._call(call)
            except gl_error.GLError as exc:  # error checking left on by someone else's earlier import
                codes.append(int(exc.err))
            codes += error_codes()
            for code in codes:
                self.errors.append({"call": str(call), "error": ERROR_NAMES.get(code, hex(code)),
                                    "index": offset + k})


def _floats(v: Any) -> list[float]:
    return [float(x) for x in np.asarray(v, dtype=np.float64).reshape(-1)]


def query_state(scene: Scene, max_lights: int) -> dict[str, Any]:
    """What GL reports back: eye-space light positions and spot directions, materials, light model."""
    lights = {}
    for light in scene.lights:
        if 0 <= light.index < max_lights:
            gl_light = GL.GL_LIGHT0 + int(light.index)
            entry: dict[str, Any] = {name: _floats(GL.glGetLightfv(gl_light, p)) for name, p in LIGHT_PARAMS.items()}
            for name in ("spot_exponent", "spot_cutoff", "constant_attenuation", "linear_attenuation",
                         "quadratic_attenuation"):
                entry[name] = entry[name][0]
            entry["enabled"] = bool(GL.glIsEnabled(gl_light))
            lights[int(light.index)] = entry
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
    state = {"max_lights": max_lights, "lights": lights, "material": material, "light_model": light_model,
             "lighting": bool(GL.glIsEnabled(GL.GL_LIGHTING))}
    leftover = error_codes()
    if leftover:
        state["query_errors"] = [ERROR_NAMES.get(c, hex(c)) for c in leftover]
    return state


class _Framebuffers:
    """Framebuffer objects by (colour format, width, height), so that 8-bit readback never meets RGB565; each
    with a GL_DEPTH_COMPONENT24 renderbuffer, so that a depth test has a buffer to test against (without one
    it always passes, GL 2.1 4.1.6)."""

    def __init__(self) -> None:
        self.cache: dict[tuple[int, int, int], tuple[int, int, int] | None] = {}

    def bind(self, fmt: int, width: int, height: int) -> bool:
        key = (fmt, width, height)
        if key not in self.cache:
            if len(self.cache) > 8:
                self.release()
            fbo, color, depth = int(GL.glGenFramebuffers(1)), int(GL.glGenRenderbuffers(1)), \
                int(GL.glGenRenderbuffers(1))
            GL.glBindFramebuffer(GL.GL_FRAMEBUFFER, fbo)
            for rb, internal, attachment in ((color, fmt, GL.GL_COLOR_ATTACHMENT0),
                                             (depth, GL.GL_DEPTH_COMPONENT24, GL.GL_DEPTH_ATTACHMENT)):
                GL.glBindRenderbuffer(GL.GL_RENDERBUFFER, rb)
                GL.glRenderbufferStorage(GL.GL_RENDERBUFFER, internal, width, height)
                GL.glFramebufferRenderbuffer(GL.GL_FRAMEBUFFER, attachment, GL.GL_RENDERBUFFER, rb)
            complete = GL.glCheckFramebufferStatus(GL.GL_FRAMEBUFFER) == GL.GL_FRAMEBUFFER_COMPLETE
            error_codes()
            self.cache[key] = (fbo, color, depth) if complete else None
        entry = self.cache[key]
        GL.glBindFramebuffer(GL.GL_FRAMEBUFFER, entry[0] if entry else 0)
        return entry is not None

    def release(self) -> None:
        GL.glBindFramebuffer(GL.GL_FRAMEBUFFER, 0)
        for entry in self.cache.values():
            if entry:
                GL.glDeleteFramebuffers(1, [entry[0]])
                GL.glDeleteRenderbuffers(2, [entry[1], entry[2]])
        self.cache.clear()


def _mapped_libraries() -> dict[str, str]:
    """The GL-side shared libraries this process has loaded, by file name (their names carry versions)."""
    out: dict[str, str] = {}
    keys = ("OSMesa", "EGL", "GL", "gallium", "LLVM", "glapi", "dri", "nvidia", "vulkan", "swrast")
    try:
        with open("/proc/self/maps") as fh:
            for line in fh:
                path = line.split()[-1]
                base = os.path.basename(path)
                if ".so" in base and any(k in base for k in keys):
                    out.setdefault(base, os.path.realpath(path))
    except OSError:
        pass
    return out


def _first_query(calls: Sequence[Any]) -> int:
    for k, call in enumerate(calls):
        if getattr(call, "name", "") == "glEnableClientState":
            return k
    return len(calls)


class GLBackend:
    """The Backend protocol on whatever GL context ``context`` made current in this process."""

    def __init__(self, context: Any, name: str = "gl"):
        self.context = context
        self.name = name
        self.fbos = _Framebuffers()
        self.max_lights = int(GL.glGetIntegerv(GL.GL_MAX_LIGHTS))
        error_codes()

    def describe(self) -> dict[str, Any]:
        def text(e: int) -> str:
            v = GL.glGetString(e)
            return v.decode(errors="replace") if isinstance(v, bytes) else str(v or "")

        count = int(GL.glGetIntegerv(GL.GL_NUM_EXTENSIONS))
        ext = [GL.glGetStringi(GL.GL_EXTENSIONS, i).decode() for i in range(count)] if count else \
            text(GL.GL_EXTENSIONS).split()
        error_codes()
        libs = {"PyOpenGL": OpenGL.__version__, "numpy": np.__version__, **_mapped_libraries()}
        info = {"name": self.name, "vendor": text(GL.GL_VENDOR), "renderer": text(GL.GL_RENDERER),
                "version": text(GL.GL_VERSION), "extensions": ext, "max_lights": self.max_lights,
                "max_modelview_depth": int(GL.glGetIntegerv(GL.GL_MAX_MODELVIEW_STACK_DEPTH)),
                "max_projection_depth": int(GL.glGetIntegerv(GL.GL_MAX_PROJECTION_STACK_DEPTH)),
                "libraries": libs}
        extra = getattr(self.context, "describe", None)
        if callable(extra):
            info["platform"] = extra()
        return info

    def context_lost(self) -> str | None:
        check = getattr(self.context, "lost", None)
        reason = check() if callable(check) else None
        if reason:
            return reason
        if bool(GL.glGetGraphicsResetStatus) and int(GL.glGetGraphicsResetStatus()) != GL.GL_NO_ERROR:
            return "glGetGraphicsResetStatus reports a reset"
        return None

    # -- one scene ---------------------------------------------------------------------------------------

    def _begin(self) -> None:
        error_codes()
        GL.glPushAttrib(GL.GL_ALL_ATTRIB_BITS)
        GL.glPushClientAttrib(GL.GL_CLIENT_ALL_ATTRIB_BITS)
        for mode in (GL.GL_PROJECTION, GL.GL_MODELVIEW):
            GL.glMatrixMode(mode)
            GL.glLoadIdentity()

    def _end(self) -> None:
        raw10.glRenderMode(GL.GL_RENDER)
        GL.glPopClientAttrib()
        GL.glPopAttrib()
        for mode in (GL.GL_PROJECTION, GL.GL_MODELVIEW):
            GL.glMatrixMode(mode)
            GL.glLoadIdentity()
        GL.glBindFramebuffer(GL.GL_FRAMEBUFFER, 0)
        error_codes()

    def _execute(self, scene: Scene, calls: Sequence[Any]) -> tuple[Executor, dict[str, Any]]:
        ex = Executor()
        state: dict[str, Any] = {}
        query_at = _first_query(calls)

        def before(k: int) -> None:
            if k == query_at:
                state.update(query_state(scene, self.max_lights))

        ex.run(calls, before)
        if not state:
            state.update(query_state(scene, self.max_lights))
        return ex, state

    def _one(self, probe: str, scene: Scene, work: Callable[[], ProbeResult]) -> ProbeResult:
        start = time.perf_counter()
        self._begin()
        try:
            result = work()
        finally:
            self._end()
        if result.gl_errors and result.status == "ok":
            result.status = "gl-error"
        result.elapsed_s = time.perf_counter() - start
        return result

    def _feedback(self, scene: Scene) -> ProbeResult:
        calls, plan = feedback_calls(scene)
        if not plan.supported:
            return ProbeResult("unsupported", "feedback", detail=plan.note)
        ex, state = self._execute(scene, calls)
        count = ex.returns.get("glRenderMode", 0)
        buf = ex.buffers["feedback"]
        if count < 0:
            return ProbeResult("error", "feedback", gl_errors=ex.errors, state=state,
                               detail=f"feedback buffer of {len(buf)} floats overflowed")
        parsed = parse_feedback(buf[:count], len(scene.vertices))
        detail = f"projection: {plan.note}"
        status = "ok"
        if parsed.problems:
            status = "error"
            detail += "; " + "; ".join(parsed.problems)
        return ProbeResult(status, "feedback", colors=parsed.colors, window=parsed.window,
                           vertex_index=parsed.vertex_index, polygon=parsed.polygon, tokens=parsed.tokens,
                           gl_errors=ex.errors, state=state, detail=detail)

    def _point(self, scene: Scene) -> ProbeResult:
        n = len(scene.vertices)
        width, height = point_layout(n)
        if not self.fbos.bind(GL.GL_RGBA32F, width, height):
            return ProbeResult("unsupported", "point", detail="no complete GL_RGBA32F framebuffer object "
                               f"of {width}x{height}")
        ex, state = self._execute(scene, point_calls(scene))
        pixels = np.empty((height, width, 4), dtype=np.float32)
        GL.glReadPixels(0, 0, width, height, GL.GL_RGBA, GL.GL_FLOAT, pixels)
        colors = pixels.reshape(-1, 4)[:n].astype(np.float64)
        colors[np.all(colors == UNDRAWN, axis=1)] = np.nan
        return ProbeResult("ok", "point", colors=colors, gl_errors=ex.errors, state=state,
                           detail=f"{n} one-pixel points in a {width}x{height} GL_RGBA32F framebuffer; front face")

    def _image(self, scene: Scene, size: tuple[int, int] | None) -> ProbeResult:
        width, height = image_size(scene, size)
        calls = image_calls(scene, size)
        if not self.fbos.bind(GL.GL_RGBA8, width, height):
            return ProbeResult("unsupported", "image", detail=f"no complete GL_RGBA8 framebuffer of {width}x{height}")
        ex, state = self._execute(scene, calls)
        img8 = np.empty((height, width, 4), dtype=np.uint8)
        GL.glPixelStorei(GL.GL_PACK_ALIGNMENT, 1)
        GL.glReadPixels(0, 0, width, height, GL.GL_RGBA, GL.GL_UNSIGNED_BYTE, img8)
        detail = "rows bottom-up (image[y, x] is window pixel (x, y))"
        image_float = None
        self._end()
        self._begin()
        if self.fbos.bind(GL.GL_RGBA32F, width, height):
            Executor().run(calls)
            image_float = np.empty((height, width, 4), dtype=np.float32)
            GL.glReadPixels(0, 0, width, height, GL.GL_RGBA, GL.GL_FLOAT, image_float)
            image_float = image_float.astype(np.float64)
        else:
            detail += "; no GL_RGBA32F framebuffer: image_float left out"
        return ProbeResult("ok", "image", image=img8.astype(np.float64) / 255.0, image_float=image_float,
                           gl_errors=ex.errors, state=state, detail=detail)

    # -- the protocol -----------------------------------------------------------------------------------

    def feedback(self, scenes: Sequence[Scene], **opts: Any) -> list[ProbeResult]:
        return [self._one("feedback", s, lambda s=s: self._feedback(s)) for s in scenes]

    def point_probe(self, scenes: Sequence[Scene]) -> list[ProbeResult]:
        return [self._one("point", s, lambda s=s: self._point(s)) for s in scenes]

    def image(self, scenes: Sequence[Scene], size: tuple[int, int] | None = None) -> list[ProbeResult]:
        return [self._one("image", s, lambda s=s: self._image(s, size)) for s in scenes]

    def calls(self, streams: Sequence[CallStream], size: tuple[int, int] | None = None) -> list[ProbeResult]:
        """The call-stream probe (conformance/backends/desktop/stream_run.py): one result per CallStream."""
        from conformance.backends.desktop.stream_run import run_streams

        return run_streams(self, streams, size)

    def close(self) -> None:
        self.fbos.release()
        destroy = getattr(self.context, "destroy", None)
        if callable(destroy):
            destroy()
