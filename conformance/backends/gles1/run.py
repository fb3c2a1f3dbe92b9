"""The probes on an OpenGL ES 1.1 context (worker side): point and image on 8-bit RGBA, state by glGet.

``GLES1Backend`` makes its context current (gles1.py: EGL, EGL_CONTEXT_CLIENT_VERSION 1, the libraries the
spec chose), then imports PyOpenGL's GLES1 bindings, so that they bind the chosen library. It runs the same
call lists as the desktop backends (probes.py), rewritten into OpenGL ES 1.1's forms by gles1_calls.py, float
or fixed point as LITMUS_GLES1_CALLS says. OpenGL ES 1.1 has no feedback mode and, here, no float colour
buffer: the point probe draws its one-pixel points into an 8-bit GL_RGBA8_OES renderbuffer
(GL_OES_framebuffer_object), so its colours come quantised (``state["color_bits"]`` = 8, which the judge
adds one step of to the tolerance), and clamped to [0, 1].
"""

from __future__ import annotations

import ctypes
import os
import time
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from conformance.backends.base import ProbeResult
from conformance.backends.gles1.calls import NotExpressible, translate
from conformance.backends.gles1.context import GLES1Context
from conformance.backends.gles1.fixed import NotFixed
from conformance.backends.gles1.spec import CALLS_ENV
from conformance.backends.probes import image_calls, image_size, point_calls, point_layout
from conformance.capabilities import GLES_11, capabilities_of
from conformance.glcalls import ENUMS, ArrayRef, GLCall, GLenum, PointLoop
from oracle.scene import Scene

COLOR_BITS = 8
GL_RGBA8_OES = 0x8058
FRAMEBUFFER, RENDERBUFFER, COLOR_ATTACHMENT0, FRAMEBUFFER_COMPLETE = 0x8D40, 0x8D41, 0x8CE0, 0x8CD5
GL_RGBA, GL_UNSIGNED_BYTE, GL_PACK_ALIGNMENT = 0x1908, 0x1401, 0x0D05
GL_VENDOR, GL_RENDERER, GL_VERSION, GL_EXTENSIONS = 0x1F00, 0x1F01, 0x1F02, 0x1F03
GL_MAX_LIGHTS, GL_MAX_MODELVIEW_STACK_DEPTH, GL_MAX_PROJECTION_STACK_DEPTH = 0x0D31, 0x0D36, 0x0D38
LIGHT_VECTORS = ("ambient", "diffuse", "specular", "position", "spot_direction")
LIGHT_SCALARS = ("spot_exponent", "spot_cutoff", "constant_attenuation", "linear_attenuation",
                 "quadratic_attenuation")
MATERIAL_VECTORS = ("ambient", "diffuse", "specular", "emission")
_UINT = ctypes.c_uint
_UINT_P = ctypes.POINTER(ctypes.c_uint)
_FLOAT_P = ctypes.POINTER(ctypes.c_float)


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
    """The Backend protocol on an OpenGL ES 1.1 context: point and image probes, glGet state, no feedback."""

    def __init__(self, name: str = "egl-gles1"):
        self.name = name
        self.style = os.environ.get(CALLS_ENV, "float")
        self.context = GLES1Context(name)
        import OpenGL

        OpenGL.ERROR_CHECKING = False  # every error is read after every call, and recorded
        from OpenGL.raw.GLES1.VERSION import GLES1_1_0  # only now: bound to the library the context chose

        self.gl = GLES1_1_0
        self.direct = _direct_functions()
        self.fbo = _Framebuffer(self.context)
        self.max_lights = self._int(GL_MAX_LIGHTS)
        self.errors()

    # -- small GL helpers ---------------------------------------------------------------------------------

    def errors(self) -> list[int]:
        out = []
        for _ in range(16):
            code = int(self.gl.glGetError())
            if code == 0:
                break
            out.append(code)
        return out

    def _int(self, pname: int) -> int:
        out = np.zeros(16, dtype=np.int32)
        self.gl.glGetIntegerv(pname, out)
        return int(out[0])

    def _floats(self, getter: Callable[..., Any], *args: int) -> list[float]:
        out = np.zeros(16, dtype=np.float32)
        getter(*args, out)
        return out

    def _text(self, pname: int) -> str:
        value = ctypes.cast(self.gl.glGetString(pname), ctypes.c_char_p).value
        return value.decode(errors="replace") if value else ""

    # -- the run of one call list -------------------------------------------------------------------------

    def _arg(self, a: Any) -> Any:
        if isinstance(a, GLenum):
            return a.value
        if isinstance(a, tuple):
            return np.asarray(a, dtype=np.int32 if all(isinstance(x, int) for x in a) else np.float32)
        return a

    def _call(self, call: GLCall | PointLoop, keep: list[Any]) -> None:
        gl = self.gl
        if isinstance(call, PointLoop):
            mats = np.ascontiguousarray(call.matrices.data, dtype=np.float32)
            keep.append(mats)
            for i in range(mats.shape[0]):
                gl.glLoadMatrixf(ctypes.cast(mats.ctypes.data + 64 * i, _FLOAT_P))
                gl.glDrawArrays(0x0000, i, 1)
            return
        if call.name in self.direct:
            *head, last = call.args
            data = np.ascontiguousarray(last.data if isinstance(last, ArrayRef) else self._arg(last))
            keep.append(data)
            self.direct[call.name](*(self._arg(a) for a in head), ctypes.c_void_p(data.ctypes.data))
            return
        getattr(gl, call.name)(*(self._arg(a) for a in call.args))

    def _execute(self, scene: Scene, calls: Sequence[GLCall | PointLoop]) -> tuple[list[dict], dict[str, Any]]:
        """Run the calls, every GL error after every call; the state is queried just before the arrays."""
        from OpenGL.error import GLError

        from conformance.backends.desktop.gl_errors import ERROR_NAMES

        keep: list[Any] = []
        errors: list[dict] = []
        state: dict[str, Any] = {}
        for k, call in enumerate(calls):
            if not state and getattr(call, "name", "") in ("glEnableClientState", "glNormal3x", "glColor4x"):
                state = self.query_state(scene)
            codes = []
            try:
                self._call(call, keep)
            except GLError as exc:  # PyOpenGL's own check, where an earlier import left it on
                codes.append(int(exc.err))
            codes += self.errors()
            errors += [{"call": str(call), "error": ERROR_NAMES.get(c, hex(c)), "index": k} for c in codes]
        return errors, state or self.query_state(scene)

    def query_state(self, scene: Scene) -> dict[str, Any]:
        """What OpenGL ES 1.1 reports back; it has no local viewer or colour control to report."""
        gl = self.gl
        lights = {}
        for light in scene.lights:
            if 0 <= light.index < self.max_lights:
                lt = ENUMS["GL_LIGHT0"] + int(light.index)
                entry: dict[str, Any] = {k: [float(v) for v in self._floats(gl.glGetLightfv, lt, _enum(k))[:4]]
                                         for k in LIGHT_VECTORS}
                entry["spot_direction"] = entry["spot_direction"][:3]
                entry.update({k: float(self._floats(gl.glGetLightfv, lt, _enum(k))[0]) for k in LIGHT_SCALARS})
                entry["enabled"] = bool(gl.glIsEnabled(lt))
                lights[int(light.index)] = entry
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
        keep: list[Any] = []
        for call in translate(_all_defaults(self.max_lights)):
            self._call(call, keep)
        gl = self.gl
        gl.glShadeModel(_enum("smooth"))
        gl.glFrontFace(_enum("ccw"))
        gl.glColor4f(1.0, 1.0, 1.0, 1.0)
        gl.glNormal3f(0.0, 0.0, 1.0)
        self.errors()

    def _one(self, probe: str, scene: Scene, work: Callable[[], ProbeResult]) -> ProbeResult:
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

    def _point(self, scene: Scene) -> ProbeResult:
        n = len(scene.vertices)
        width, height = point_layout(n)
        calls = translate(point_calls(scene), self.style)
        if not self.fbo.bind(width, height):
            return ProbeResult("unsupported", "point", detail=f"no complete GL_RGBA8_OES framebuffer object of "
                               f"{width}x{height} (GL_OES_framebuffer_object)")
        errors, state = self._execute(scene, calls)
        colors = self._read(width, height).reshape(-1, 4)[:n]
        return ProbeResult("ok", "point", colors=colors, gl_errors=errors, state=state,
                           detail=f"{n} one-pixel points in a {width}x{height} GL_RGBA8_OES framebuffer "
                                  f"({self.style} entry points); front face; 8 bits per channel")

    def _image(self, scene: Scene, size: tuple[int, int] | None) -> ProbeResult:
        width, height = image_size(scene, size)
        calls = translate(image_calls(scene, size), self.style)
        if not self.fbo.bind(width, height):
            return ProbeResult("unsupported", "image", detail=f"no complete GL_RGBA8_OES framebuffer of "
                               f"{width}x{height}")
        errors, state = self._execute(scene, calls)
        return ProbeResult("ok", "image", image=self._read(width, height), gl_errors=errors, state=state,
                           detail="rows bottom-up (image[y, x] is window pixel (x, y)); GL_RGBA8_OES; no float "
                                  "image (no float colour buffer in OpenGL ES 1.1 here)")

    # -- the protocol -------------------------------------------------------------------------------------

    def describe(self) -> dict[str, Any]:
        from conformance.backends.desktop.glrun import _mapped_libraries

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
                              **_mapped_libraries()},
                "platform": self.context.describe()}
        info["unsupported"] = dict(capabilities_of(info).lacks)
        self.errors()
        return info

    def context_lost(self) -> str | None:
        return self.context.lost()

    def feedback(self, scenes: Sequence[Scene], **opts: Any) -> list[ProbeResult]:
        from conformance.capabilities import GLES_11_LACKS

        return [ProbeResult("unsupported", "feedback", detail=GLES_11_LACKS["feedback"]) for _ in scenes]

    def point_probe(self, scenes: Sequence[Scene]) -> list[ProbeResult]:
        return [self._one("point", s, lambda s=s: self._point(s)) for s in scenes]

    def image(self, scenes: Sequence[Scene], size: tuple[int, int] | None = None) -> list[ProbeResult]:
        return [self._one("image", s, lambda s=s: self._image(s, size)) for s in scenes]

    def close(self) -> None:
        self.fbo.release()
        self.context.destroy()


_DIRECT = {"glVertexPointer": (ctypes.c_int, ctypes.c_uint, ctypes.c_int, ctypes.c_void_p),
           "glColorPointer": (ctypes.c_int, ctypes.c_uint, ctypes.c_int, ctypes.c_void_p),
           "glTexCoordPointer": (ctypes.c_int, ctypes.c_uint, ctypes.c_int, ctypes.c_void_p),
           "glNormalPointer": (ctypes.c_uint, ctypes.c_int, ctypes.c_void_p),
           "glLightxv": (ctypes.c_uint, ctypes.c_uint, ctypes.c_void_p),
           "glMaterialxv": (ctypes.c_uint, ctypes.c_uint, ctypes.c_void_p),
           "glLightModelxv": (ctypes.c_uint, ctypes.c_void_p), "glLoadMatrixx": (ctypes.c_void_p,)}
"""Entry points called straight from the GLES 1 library: PyOpenGL's array handling knows no GLfixed arrays."""


def _direct_functions() -> dict[str, Any]:
    from OpenGL import platform

    out = {}
    for name, argtypes in _DIRECT.items():
        fn = getattr(platform.PLATFORM.GLES1, name)
        fn.restype = None
        fn.argtypes = list(argtypes)
        out[name] = fn
    return out


def _all_defaults(max_lights: int) -> list[GLCall]:
    """Calls that set every light's, material's and light model's value to GL's default, whatever it was."""
    from oracle.scene import Light, LightModel, Material

    out: list[GLCall] = []
    for index in range(max_lights):
        lt = GLenum.light(index)
        d = Light(index=index)
        for k in LIGHT_VECTORS:
            value = getattr(d, k)
            out.append(GLCall("glLightfv", (lt, GLenum.named(f"GL_{k.upper()}"), tuple(float(x) for x in value))))
        out += [GLCall("glLightf", (lt, GLenum.named(f"GL_{k.upper()}"), float(getattr(d, k)))) for k in LIGHT_SCALARS]
    m = Material()
    out += [GLCall("glMaterialfv", (GLenum.named("GL_FRONT_AND_BACK"), GLenum.named(f"GL_{k.upper()}"),
                                    tuple(float(x) for x in getattr(m, k)))) for k in MATERIAL_VECTORS]
    out.append(GLCall("glMaterialf", (GLenum.named("GL_FRONT_AND_BACK"), GLenum.named("GL_SHININESS"), 0.0)))
    out.append(GLCall("glLightModelfv", (GLenum.named("GL_LIGHT_MODEL_AMBIENT"), tuple(LightModel().ambient))))
    out.append(GLCall("glLightModeli", (GLenum.named("GL_LIGHT_MODEL_TWO_SIDE"), 0)))
    return out
