"""The probes on an OpenGL ES 1.1 context (worker side): point and image on 8-bit RGBA, state by glGet.

``GLES1Backend(name, calls="float")`` makes its context current (context.py: EGL, EGL_CONTEXT_CLIENT_VERSION
1, the libraries the spec chose), then binds the GLES 1 library's entry points (api.py). It runs each probe's
call stream (probes.py ``probe_stream``), rewritten into OpenGL ES 1.1's forms by calls.py, float or fixed
point as ``calls`` says, with the one executor (conformance/backends/desktop/stream_run.py). What stays here
is what ES has of its own: the framebuffer, the reset between scenes (ES 1.1 has no glPushAttrib) and the
state read back. OpenGL ES 1.1 has no feedback mode and, here, no float colour buffer: the point probe draws
its one-pixel points into an 8-bit GL_RGBA8_OES renderbuffer (GL_OES_framebuffer_object), so its colours come
quantised (``state["color_bits"]`` = 8, which the judge adds one step of to the tolerance), and clamped to
[0, 1].
"""

from __future__ import annotations

import ctypes
import time
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from conformance.backends.base import ProbeResult
from conformance.backends.gles1.calls import NotExpressible, translate
from conformance.backends.gles1.context import GLES1Context
from conformance.backends.gles1.fixed import NotFixed
from conformance.backends.gles1.spec import CALL_STYLES
from conformance.backends.probes import ProbeStream, probe_stream
from conformance.capabilities import GLES_11, capabilities_of
from oracle.calls import ENUMS, Call, CallStream, call
from oracle.gl_spec import enum
from oracle.scene import Scene
from oracle.scene_calls import light_enum

COLOR_BITS = 8
GL_RGBA8_OES = enum("GL_RGBA8_OES")
FRAMEBUFFER, RENDERBUFFER, COLOR_ATTACHMENT0, FRAMEBUFFER_COMPLETE = (enum(f"GL_{n}_OES") for n in (
    "FRAMEBUFFER", "RENDERBUFFER", "COLOR_ATTACHMENT0", "FRAMEBUFFER_COMPLETE"))
GL_RGBA, GL_UNSIGNED_BYTE, GL_PACK_ALIGNMENT = enum("GL_RGBA"), enum("GL_UNSIGNED_BYTE"), enum("GL_PACK_ALIGNMENT")
GL_VENDOR, GL_RENDERER, GL_VERSION, GL_EXTENSIONS = (enum(n) for n in ("GL_VENDOR", "GL_RENDERER", "GL_VERSION",
                                                                        "GL_EXTENSIONS"))
GL_MAX_LIGHTS, GL_MAX_MODELVIEW_STACK_DEPTH, GL_MAX_PROJECTION_STACK_DEPTH = (enum(n) for n in (
    "GL_MAX_LIGHTS", "GL_MAX_MODELVIEW_STACK_DEPTH", "GL_MAX_PROJECTION_STACK_DEPTH"))
LIGHT_VECTORS = ("ambient", "diffuse", "specular", "position", "spot_direction")
LIGHT_SCALARS = ("spot_exponent", "spot_cutoff", "constant_attenuation", "linear_attenuation",
                 "quadratic_attenuation")
MATERIAL_VECTORS = ("ambient", "diffuse", "specular", "emission")
_UINT = ctypes.c_uint
_UINT_P = ctypes.POINTER(ctypes.c_uint)


def _enum(name: str) -> int:
    return ENUMS[f"GL_{name.upper()}"]


class _Framebuffer:
    """One GL_RGBA8_OES colour renderbuffer per size through GL_OES_framebuffer_object's entry points."""

    def __init__(self, context: GLES1Context):
        p = context.proc
        self.gen = p("glGenFramebuffersOES", None, ctypes.c_int, _UINT_P)
        self.bind_fb = p("glBindFramebufferOES", None, _UINT, _UINT)
        self.gen_rb = p("glGenRenderbuffersOES", None, ctypes.c_int, _UINT_P)
        self.bind_rb = p("glBindRenderbufferOES", None, _UINT, _UINT)
        self.storage = p("glRenderbufferStorageOES", None, _UINT, _UINT, ctypes.c_int, ctypes.c_int)
        self.attach = p("glFramebufferRenderbufferOES", None, _UINT, _UINT, _UINT, _UINT)
        self.status = p("glCheckFramebufferStatusOES", _UINT, _UINT)
        self.delete_fb = p("glDeleteFramebuffersOES", None, ctypes.c_int, _UINT_P)
        self.delete_rb = p("glDeleteRenderbuffersOES", None, ctypes.c_int, _UINT_P)
        self.available = all((self.gen, self.bind_fb, self.gen_rb, self.bind_rb, self.storage, self.attach,
                              self.status))
        self.cache: dict[tuple[int, int], tuple[int, int] | None] = {}

    def bind(self, width: int, height: int) -> bool:
        if not self.available:
            return False
        key = (width, height)
        if key not in self.cache:
            if len(self.cache) > 8:
                self.release()
            fb, rb = (_UINT * 1)(), (_UINT * 1)()
            self.gen(1, fb)
            self.gen_rb(1, rb)
            self.bind_fb(FRAMEBUFFER, fb[0])
            self.bind_rb(RENDERBUFFER, rb[0])
            self.storage(RENDERBUFFER, GL_RGBA8_OES, width, height)
            self.attach(FRAMEBUFFER, COLOR_ATTACHMENT0, RENDERBUFFER, rb[0])
            complete = self.status(FRAMEBUFFER) == FRAMEBUFFER_COMPLETE
            self.cache[key] = (int(fb[0]), int(rb[0])) if complete else None
        entry = self.cache[key]
        self.bind_fb(FRAMEBUFFER, entry[0] if entry else 0)
        return entry is not None

    def release(self) -> None:
        if not self.available:
            return
        self.bind_fb(FRAMEBUFFER, 0)
        for entry in self.cache.values():
            if entry and self.delete_fb and self.delete_rb:
                self.delete_fb(1, (_UINT * 1)(entry[0]))
                self.delete_rb(1, (_UINT * 1)(entry[1]))
        self.cache.clear()


class GLES1Backend:
    """The Backend protocol on an OpenGL ES 1.1 context: point and image probes, glGet state, no feedback.

    ``calls``: the entry points lighting state goes through, "float" (glLightfv & co.) or "fixed" (the 16.16
    ``x`` forms, GL_FIXED arrays): the spec's ``calls=`` field (spec.py)."""

    def __init__(self, name: str = "egl-gles1", calls: str = "float"):
        if calls not in CALL_STYLES:
            raise ValueError(f"calls = {calls!r}: must be one of {', '.join(CALL_STYLES)}")
        self.name = name
        self.style = calls
        self.context = GLES1Context(name)
        import OpenGL

        OpenGL.ERROR_CHECKING = False  # every error is read after every call, and recorded
        from OpenGL import platform
        from OpenGL.raw.GLES1.VERSION import GLES1_1_0  # only now: bound to the library the context chose

        from conformance.backends.gles1.api import GLES1Api

        self.gl = GLES1_1_0
        self.api = GLES1Api(platform.PLATFORM.GLES1)
        self.fbo = _Framebuffer(self.context)
        self.max_lights = self._int(GL_MAX_LIGHTS)
        self.errors()

    # -- small GL helpers ---------------------------------------------------------------------------------

    def errors(self) -> list[int]:
        return self.api.error_codes()

    def _int(self, pname: int) -> int:
        return self.api.integer(pname)

    def _floats(self, getter: Callable[..., Any], *args: int) -> np.ndarray:
        out = np.zeros(16, dtype=np.float32)
        getter(*args, out)
        return out

    def _text(self, pname: int) -> str:
        value = ctypes.cast(self.gl.glGetString(pname), ctypes.c_char_p).value
        return value.decode(errors="replace") if value else ""

    # -- one probe stream ---------------------------------------------------------------------------------

    def dialect_calls(self, calls: Sequence[Call]) -> list[Call]:
        """A probe stream's calls in OpenGL ES 1.1's forms, this backend's style (NotExpressible / NotFixed
        where there are none)."""
        return translate(calls, self.style)

    def _execute(self, ps: ProbeStream) -> tuple[list[dict], dict[str, Any], list[dict]]:
        """Run the probe's stream in ES forms, every GL error after every call; the state is queried just
        before the arrays. (errors, state, skipped calls)."""
        from conformance.backends.desktop.stream_run import StreamExecutor

        head = self.dialect_calls(ps.stream.calls[:ps.query_at])
        tail = self.dialect_calls(ps.stream.calls[ps.query_at:])
        ex = StreamExecutor(CallStream((*head, *tail), name=ps.stream.name), feedback=False, api=self.api,
                            batch_points=True)
        ex.run(0, len(head))
        state = self.query_state(ps.lights)
        ex.run(len(head))
        return ex.errors, state, ex.skipped

    def query_state(self, indices: Sequence[int]) -> dict[str, Any]:
        """What OpenGL ES 1.1 reports back for the lights ``indices``, the materials and the light model; it
        has no local viewer or colour control to report."""
        gl = self.gl
        lights = {}
        for index in indices:
            if 0 <= index < self.max_lights:
                lt = ENUMS["GL_LIGHT0"] + int(index)
                entry: dict[str, Any] = {k: [float(v) for v in self._floats(gl.glGetLightfv, lt, _enum(k))[:4]]
                                         for k in LIGHT_VECTORS}
                entry["spot_direction"] = entry["spot_direction"][:3]
                entry.update({k: float(self._floats(gl.glGetLightfv, lt, _enum(k))[0]) for k in LIGHT_SCALARS})
                entry["enabled"] = bool(gl.glIsEnabled(lt))
                lights[int(index)] = entry
        material = {}
        for face in ("front", "back"):
            gl_face = _enum(face)
            m: dict[str, Any] = {k: [float(v) for v in self._floats(gl.glGetMaterialfv, gl_face, _enum(k))[:4]]
                                 for k in MATERIAL_VECTORS}
            m["shininess"] = float(self._floats(gl.glGetMaterialfv, gl_face, _enum("shininess"))[0])
            material[face] = m
        light_model = {"ambient": [float(v) for v in self._floats(gl.glGetFloatv, _enum("light_model_ambient"))[:4]],
                       "two_side": bool(self._int(_enum("light_model_two_side")))}
        state = {"max_lights": self.max_lights, "lights": lights, "material": material, "light_model": light_model,
                 "lighting": bool(gl.glIsEnabled(_enum("lighting"))), "color_bits": COLOR_BITS}
        leftover = self.errors()
        if leftover:
            state["query_errors"] = [hex(c) for c in leftover]
        return state

    def _reset(self) -> None:
        """Back to the initial state between scenes (ES 1.1 has no glPushAttrib)."""
        gl = self.gl
        self.errors()
        for cap in ("lighting", "color_material", "normalize", "rescale_normal", *(f"light{i}" for i in range(8))):
            gl.glDisable(_enum(cap) if not cap.startswith("light") or cap == "lighting"
                         else ENUMS["GL_LIGHT0"] + int(cap[5:]))
        for array in ("vertex_array", "normal_array", "color_array", "texture_coord_array"):
            gl.glDisableClientState(_enum(array))
        for mode in ("projection", "modelview"):
            gl.glMatrixMode(_enum(mode))
            gl.glLoadIdentity()
        self.errors()

    def _initial_state(self) -> None:
        """Every lighting value a scene may set, back to its default (no state leaks from scene to scene)."""
        from conformance.backends.desktop.stream_run import StreamExecutor

        StreamExecutor(CallStream(tuple(translate(_all_defaults(self.max_lights)))), feedback=False,
                       api=self.api).run()
        gl = self.gl
        gl.glShadeModel(_enum("smooth"))
        gl.glFrontFace(_enum("ccw"))
        gl.glColor4f(1.0, 1.0, 1.0, 1.0)
        gl.glNormal3f(0.0, 0.0, 1.0)
        self.errors()

    def _one(self, probe: str, work: Callable[[], ProbeResult]) -> ProbeResult:
        start = time.perf_counter()
        self._reset()
        self._initial_state()
        try:
            result = work()
        except (NotExpressible, NotFixed) as exc:
            result = ProbeResult("unsupported", probe, detail=str(exc))
        finally:
            if self.fbo.available:
                self.fbo.bind_fb(FRAMEBUFFER, 0)
        if result.gl_errors and result.status == "ok":
            result.status = "gl-error"
        result.elapsed_s = time.perf_counter() - start
        return result

    def _read(self, width: int, height: int) -> np.ndarray:
        pixels = np.zeros((height, width, 4), dtype=np.uint8)
        self.gl.glPixelStorei(GL_PACK_ALIGNMENT, 1)
        self.gl.glReadPixels(0, 0, width, height, GL_RGBA, GL_UNSIGNED_BYTE, pixels)  # the buffer is ours
        return pixels.astype(np.float64) / 255.0

    def _clear(self, color: tuple[float, float, float, float]) -> None:
        self.api.function("glClearColor")(*color)
        self.api.function("glClear")(ENUMS["GL_COLOR_BUFFER_BIT"])
        self.errors()

    def _point(self, ps: ProbeStream) -> ProbeResult:
        width, height = ps.size
        if not self.fbo.bind(width, height):
            return ProbeResult("unsupported", "point", detail=f"no complete GL_RGBA8_OES framebuffer object of "
                               f"{width}x{height} (GL_OES_framebuffer_object)")
        self._clear(ps.clear)  # clamped to 0: an undrawn pixel reads black
        errors, state, skipped = self._execute(ps)
        colors = self._read(width, height).reshape(-1, 4)[:ps.vertices]
        if skipped:
            return ProbeResult("error", "point", gl_errors=errors, state=state, detail=_skipped(skipped))
        return ProbeResult("ok", "point", colors=colors, gl_errors=errors, state=state,
                           detail=f"{ps.vertices} one-pixel points in a {width}x{height} GL_RGBA8_OES framebuffer "
                                  f"({self.style} entry points); front face; 8 bits per channel")

    def _image(self, ps: ProbeStream) -> ProbeResult:
        width, height = ps.size
        if not self.fbo.bind(width, height):
            return ProbeResult("unsupported", "image", detail=f"no complete GL_RGBA8_OES framebuffer of "
                               f"{width}x{height}")
        self._clear(ps.clear)
        errors, state, skipped = self._execute(ps)
        if skipped:
            return ProbeResult("error", "image", gl_errors=errors, state=state, detail=_skipped(skipped))
        return ProbeResult("ok", "image", image=self._read(width, height), gl_errors=errors, state=state,
                           detail="rows bottom-up (image[y, x] is window pixel (x, y)); GL_RGBA8_OES; no float "
                                  "image (no float colour buffer in OpenGL ES 1.1 here)")

    # -- the protocol -------------------------------------------------------------------------------------

    def describe(self) -> dict[str, Any]:
        from conformance.backends.desktop.glrun import mapped_libraries

        version = self._text(GL_VERSION)
        extensions = self._text(GL_EXTENSIONS).split()
        info = {"name": self.name, "api": GLES_11 if version.startswith(GLES_11) else version,
                "vendor": self._text(GL_VENDOR), "renderer": self._text(GL_RENDERER), "version": version,
                "extensions": extensions, "max_lights": self.max_lights,
                "max_modelview_depth": self._int(GL_MAX_MODELVIEW_STACK_DEPTH),
                "max_projection_depth": self._int(GL_MAX_PROJECTION_STACK_DEPTH), "call_style": self.style,
                "render_target": "GL_RGBA8_OES renderbuffer (GL_OES_framebuffer_object), 8 bits per channel"
                                 if self.fbo.available else "none: no GL_OES_framebuffer_object",
                "float_render_target": "none: no extension offers a float colour buffer",
                "libraries": {"PyOpenGL": __import__("OpenGL").__version__, "numpy": np.__version__,
                              **mapped_libraries()},
                "platform": self.context.describe()}
        info["unsupported"] = dict(capabilities_of(info).lacks)
        self.errors()
        return info

    def context_lost(self) -> str | None:
        return self.context.lost()

    def run_probe_streams(self, streams: Sequence[ProbeStream]) -> list[ProbeResult]:
        """The point or image probe from each scene's probe stream (probes.probe_stream); no feedback."""
        from conformance.capabilities import GLES_11_LACKS

        runs = {"point": self._point, "image": self._image}
        return [ProbeResult("unsupported", ps.probe, detail=GLES_11_LACKS["feedback"]) if ps.probe not in runs
                else self._one(ps.probe, lambda ps=ps: runs[ps.probe](ps)) for ps in streams]

    def feedback(self, scenes: Sequence[Scene], **opts: Any) -> list[ProbeResult]:
        return self.run_probe_streams([probe_stream("feedback", s) for s in scenes])

    def point_probe(self, scenes: Sequence[Scene]) -> list[ProbeResult]:
        return self.run_probe_streams([probe_stream("point", s) for s in scenes])

    def image(self, scenes: Sequence[Scene], size: tuple[int, int] | None = None) -> list[ProbeResult]:
        return self.run_probe_streams([probe_stream("image", s, size=size) for s in scenes])

    def close(self) -> None:
        self.fbo.release()
        self.context.destroy()


def _skipped(skipped: list[dict]) -> str:
    return "; ".join(f"call {s['index']} {s['call'][:80]}: {s['reason']}" for s in skipped[:3])


def _all_defaults(max_lights: int) -> list[Call]:
    """Calls that set every light's, material's and light model's value to GL's default, whatever it was."""
    from oracle.scene import Light, LightModel, Material

    out: list[Call] = []
    for index in range(max_lights):
        lt = light_enum(index)
        d = Light(index=index)
        out += [call("glLightfv", lt, f"GL_{k.upper()}", tuple(float(x) for x in getattr(d, k))) for k in LIGHT_VECTORS]
        out += [call("glLightf", lt, f"GL_{k.upper()}", float(getattr(d, k))) for k in LIGHT_SCALARS]
    m = Material()
    out += [call("glMaterialfv", "GL_FRONT_AND_BACK", f"GL_{k.upper()}", tuple(float(x) for x in getattr(m, k)))
            for k in MATERIAL_VECTORS]
    out.append(call("glMaterialf", "GL_FRONT_AND_BACK", "GL_SHININESS", 0.0))
    out.append(call("glLightModelfv", "GL_LIGHT_MODEL_AMBIENT", tuple(LightModel().ambient)))
    out.append(call("glLightModeli", "GL_LIGHT_MODEL_TWO_SIDE", 0))
    return out
