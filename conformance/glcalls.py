"""One translation: Scene -> the ordered GL calls that set its state and draw its vertices.

The list is plain data (``GLCall``: a function name and its arguments), so the same list is executed by the
backends (conformance/backends/desktop/glrun.py maps each call onto PyOpenGL) and printed in the reports as a small
C function (``to_c``) or Python (``to_python``) that reproduces the scene on any GL.

Only state that differs from GL's initial state is emitted, with one exception: ``glViewport`` is always
emitted, because GL's initial viewport is the size of whatever drawable the context first meets, not a
constant. Enum values are the spec's numbers (kept here so this module never imports OpenGL).

Order of the state calls: viewport, projection, then each light (its colours and factors, then its own
modelview loaded just before GL_POSITION / GL_SPOT_DIRECTION, which GL transforms by the modelview current at
that moment), then the scene's modelview, light model, materials, colour material, the remaining enables.
Vertices are drawn either with client arrays (what the backends execute: one call per array) or with
glBegin/glNormal3f/glColor4f/glVertex4f (readable for small scenes); the state calls before them are the same.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from oracle.calls import ENUMS as STREAM_ENUMS
from oracle.calls import CallStream, enum_arg
from oracle.calls import call as stream_call
from oracle.scene import (
    DEFAULT_COLOR,
    DEFAULT_NORMAL,
    IDENTITY,
    ColorMaterial,
    Light,
    LightModel,
    Material,
    Scene,
)

ENUMS: dict[str, int] = {
    "GL_POINTS": 0x0000, "GL_LINES": 0x0001, "GL_LINE_LOOP": 0x0002, "GL_LINE_STRIP": 0x0003,
    "GL_TRIANGLES": 0x0004, "GL_TRIANGLE_STRIP": 0x0005, "GL_TRIANGLE_FAN": 0x0006, "GL_QUADS": 0x0007,
    "GL_QUAD_STRIP": 0x0008, "GL_POLYGON": 0x0009,
    "GL_FRONT": 0x0404, "GL_BACK": 0x0405, "GL_FRONT_AND_BACK": 0x0408,
    "GL_CW": 0x0900, "GL_CCW": 0x0901,
    "GL_LIGHTING": 0x0B50, "GL_LIGHT_MODEL_LOCAL_VIEWER": 0x0B51, "GL_LIGHT_MODEL_TWO_SIDE": 0x0B52,
    "GL_LIGHT_MODEL_AMBIENT": 0x0B53, "GL_COLOR_MATERIAL": 0x0B57, "GL_NORMALIZE": 0x0BA1,
    "GL_RESCALE_NORMAL": 0x803A, "GL_LIGHT_MODEL_COLOR_CONTROL": 0x81F8, "GL_SINGLE_COLOR": 0x81F9,
    "GL_SEPARATE_SPECULAR_COLOR": 0x81FA,
    "GL_AMBIENT": 0x1200, "GL_DIFFUSE": 0x1201, "GL_SPECULAR": 0x1202, "GL_POSITION": 0x1203,
    "GL_SPOT_DIRECTION": 0x1204, "GL_SPOT_EXPONENT": 0x1205, "GL_SPOT_CUTOFF": 0x1206,
    "GL_CONSTANT_ATTENUATION": 0x1207, "GL_LINEAR_ATTENUATION": 0x1208, "GL_QUADRATIC_ATTENUATION": 0x1209,
    "GL_EMISSION": 0x1600, "GL_SHININESS": 0x1601, "GL_AMBIENT_AND_DIFFUSE": 0x1602,
    "GL_MODELVIEW": 0x1700, "GL_PROJECTION": 0x1701,
    "GL_FLAT": 0x1D00, "GL_SMOOTH": 0x1D01,
    "GL_FLOAT": 0x1406,
    "GL_VERTEX_ARRAY": 0x8074, "GL_NORMAL_ARRAY": 0x8075, "GL_COLOR_ARRAY": 0x8076,
    "GL_TEXTURE_COORD_ARRAY": 0x8078,
    "GL_RENDER": 0x1C00, "GL_FEEDBACK": 0x1C01, "GL_3D_COLOR": 0x0602, "GL_4D_COLOR_TEXTURE": 0x0604,
    "GL_LIGHT0": 0x4000, "GL_COLOR_BUFFER_BIT": 0x4000,
}


@dataclass(frozen=True)
class GLenum:
    """An enum argument: the C spelling and its value (GL_LIGHT0 + 9 has no name of its own)."""

    text: str
    value: int

    @classmethod
    def named(cls, name: str) -> GLenum:
        return cls(name, ENUMS[name])

    @classmethod
    def light(cls, index: int) -> GLenum:
        return cls(f"GL_LIGHT{index}" if 0 <= index < 8 else f"GL_LIGHT0 + {index}", ENUMS["GL_LIGHT0"] + index)

    def __str__(self) -> str:
        return self.text


@dataclass(frozen=True)
class ArrayRef:
    """A client-side array argument (vertex data, matrices): a name for the C/Python text, and the data."""

    name: str
    data: np.ndarray  # float32, C-contiguous

    def __eq__(self, other: object) -> bool:
        return isinstance(other, ArrayRef) and self.name == other.name and bool(np.array_equal(self.data,
                                                                                                 other.data))

    def __hash__(self) -> int:
        return hash((self.name, self.data.shape))


@dataclass(frozen=True)
class OutBuffer:
    """A buffer GL writes into (the feedback buffer): a name and its length in floats."""

    name: str
    size: int


Arg = GLenum | float | int | bool | tuple[float, ...] | ArrayRef | OutBuffer


@dataclass(frozen=True)
class GLCall:
    """One GL call. Float tuples are the ``v`` forms' arrays; ints are GLint / GLsizei arguments."""

    name: str
    args: tuple[Arg, ...] = ()

    def c(self) -> str:
        return f"{self.name}({', '.join(_c_arg(a) for a in self.args)});"

    def python(self) -> str:
        return f"{self.name}({', '.join(_py_arg(a) for a in self.args)})"

    def __str__(self) -> str:
        return self.c()[:-1]


def _float(x: float) -> str:
    """The shortest text that reads back as the same float32 (what GL receives)."""
    s = str(np.float32(x))
    return s if any(ch in s for ch in ".en") else s + ".0"


def _arg_text(a: Arg, c: bool) -> str:
    """One argument as C (``c``) or as Python source: the two differ only in float arrays and suffixes."""
    if isinstance(a, GLenum):
        return a.text
    if isinstance(a, ArrayRef | OutBuffer):
        return a.name
    if isinstance(a, bool):
        return "GL_TRUE" if a else "GL_FALSE"
    if isinstance(a, int):
        return str(a)
    suffix = "f" if c else ""
    if isinstance(a, tuple):
        inner = ", ".join(_float(x) + suffix for x in a)
        return f"(const GLfloat[]){{{inner}}}" if c else f"({inner})"
    return _float(a) + suffix


def _c_arg(a: Arg) -> str:
    return _arg_text(a, c=True)


def _py_arg(a: Arg) -> str:
    return _arg_text(a, c=False)


def _e(name: str) -> GLenum:
    return GLenum.named(name)


def _f4(c: Sequence[float]) -> tuple[float, ...]:
    return tuple(float(x) for x in c)


class _Matrices:
    """Tracks the current matrix mode and modelview so that only changes are emitted."""

    def __init__(self, out: list[GLCall]):
        self.out = out
        self.modelview: tuple[float, ...] = IDENTITY

    def load_modelview(self, m: Sequence[float]) -> None:
        m = tuple(float(x) for x in m)
        if m != self.modelview:
            self.out.append(GLCall("glLoadIdentity") if m == IDENTITY else GLCall("glLoadMatrixf", (m,)))
            self.modelview = m


def _light_calls(light: Light, mats: _Matrices, out: list[GLCall]) -> None:
    lt = GLenum.light(int(light.index))
    default = Light(index=light.index)
    for name in ("ambient", "diffuse", "specular"):
        value = getattr(light, name)
        if value != getattr(default, name):
            out.append(GLCall("glLightfv", (lt, _e(f"GL_{name.upper()}"), _f4(value))))
    for name in ("spot_exponent", "spot_cutoff", "constant_attenuation", "linear_attenuation",
                 "quadratic_attenuation"):
        value = getattr(light, name)
        if value != getattr(default, name):
            out.append(GLCall("glLightf", (lt, _e(f"GL_{name.upper()}"), float(value))))
    moved = tuple(light.modelview) != IDENTITY
    if moved or light.position != default.position or light.spot_direction != default.spot_direction:
        mats.load_modelview(light.modelview)
    if moved or light.position != default.position:
        out.append(GLCall("glLightfv", (lt, _e("GL_POSITION"), _f4(light.position))))
    if moved or light.spot_direction != default.spot_direction:
        out.append(GLCall("glLightfv", (lt, _e("GL_SPOT_DIRECTION"), _f4(light.spot_direction))))
    if light.enabled:
        out.append(GLCall("glEnable", (lt,)))


def _light_model_calls(lm: LightModel, out: list[GLCall]) -> None:
    default = LightModel()
    if lm.ambient != default.ambient:
        out.append(GLCall("glLightModelfv", (_e("GL_LIGHT_MODEL_AMBIENT"), _f4(lm.ambient))))
    if lm.local_viewer:
        out.append(GLCall("glLightModeli", (_e("GL_LIGHT_MODEL_LOCAL_VIEWER"), 1)))
    if lm.two_side:
        out.append(GLCall("glLightModeli", (_e("GL_LIGHT_MODEL_TWO_SIDE"), 1)))
    if lm.separate_specular:
        out.append(GLCall("glLightModeli", (_e("GL_LIGHT_MODEL_COLOR_CONTROL"), _e("GL_SEPARATE_SPECULAR_COLOR"))))


def _material_calls(front: Material, back: Material, out: list[GLCall]) -> None:
    default = Material()
    for name in ("ambient", "diffuse", "specular", "emission", "shininess"):
        f, b, d = getattr(front, name), getattr(back, name), getattr(default, name)
        faces = ["GL_FRONT_AND_BACK"] if f == b and f != d else \
            [face for face, v in (("GL_FRONT", f), ("GL_BACK", b)) if v != d]
        for face in faces:
            value = f if face != "GL_BACK" else b
            if name == "shininess":
                out.append(GLCall("glMaterialf", (_e(face), _e("GL_SHININESS"), float(value))))
            else:
                out.append(GLCall("glMaterialfv", (_e(face), _e(f"GL_{name.upper()}"), _f4(value))))


def _color_material_calls(cm: ColorMaterial, out: list[GLCall]) -> None:
    """Each earlier stage made current and fed its colour, then the final face and mode (see ColorMaterial)."""
    default = ColorMaterial()

    def select(face: str, mode: str) -> GLCall:
        return GLCall("glColorMaterial", (_e(f"GL_{face.upper()}"), _e(f"GL_{mode.upper()}")))

    for k, stage in enumerate(cm.history):
        out.append(select(stage.face, stage.mode))
        if k == 0:
            out.append(GLCall("glEnable", (_e("GL_COLOR_MATERIAL"),)))
        out.append(GLCall("glColor4fv", (_f4(stage.color),)))
    if cm.history or (cm.face, cm.mode) != (default.face, default.mode):
        out.append(select(cm.face, cm.mode))
    if cm.enabled and not cm.history:
        out.append(GLCall("glEnable", (_e("GL_COLOR_MATERIAL"),)))


def state_calls(scene: Scene, *, viewport: Sequence[int] | None = None,
                projection: Sequence[float] | None = None) -> list[GLCall]:
    """The calls that set every non-default piece of the scene's state (no drawing).

    ``viewport`` / ``projection`` override the scene's (the probes choose their own; lighting does not
    depend on either).
    """
    out: list[GLCall] = [GLCall("glViewport", tuple(int(v) for v in (viewport or scene.viewport)))]
    proj = tuple(float(x) for x in (projection if projection is not None else scene.projection))
    if proj != IDENTITY:
        out += [GLCall("glMatrixMode", (_e("GL_PROJECTION"),)), GLCall("glLoadMatrixf", (proj,)),
                GLCall("glMatrixMode", (_e("GL_MODELVIEW"),))]
    mats = _Matrices(out)
    for light in scene.lights:
        _light_calls(light, mats, out)
    mats.load_modelview(scene.modelview)
    _light_model_calls(scene.light_model, out)
    _material_calls(scene.material.front, scene.material.back, out)
    _color_material_calls(scene.color_material, out)
    if scene.normalize:
        out.append(GLCall("glEnable", (_e("GL_NORMALIZE"),)))
    if scene.rescale_normal:
        out.append(GLCall("glEnable", (_e("GL_RESCALE_NORMAL"),)))
    if scene.shade_model == "flat":
        out.append(GLCall("glShadeModel", (_e("GL_FLAT"),)))
    if scene.front_face == "cw":
        out.append(GLCall("glFrontFace", (_e("GL_CW"),)))
    if scene.lighting:
        out.append(GLCall("glEnable", (_e("GL_LIGHTING"),)))
    return out


def primitive_enum(primitive: str) -> GLenum:
    return _e(f"GL_{primitive.upper()}")


def vertex_arrays(scene: Scene) -> dict[str, np.ndarray]:
    """The float32 arrays GL receives; normal and colour only where they differ from the current defaults."""
    v = scene.vertices
    out = {"positions": np.ascontiguousarray(v.position, dtype=np.float32)}
    if not np.all(v.normal == DEFAULT_NORMAL):
        out["normals"] = np.ascontiguousarray(v.normal, dtype=np.float32)
    if not np.all(v.color == DEFAULT_COLOR) or scene.color_material.history:
        # after colour-material stages the current colour is the last stage's: the vertices must set theirs
        out["colors"] = np.ascontiguousarray(v.color, dtype=np.float32)
    return out


def array_setup_calls(scene: Scene, extra: dict[str, np.ndarray] | None = None) -> list[GLCall]:
    """glEnableClientState + gl*Pointer for each vertex array (``extra``: e.g. probe texture coordinates)."""
    arrays = vertex_arrays(scene)
    out = [GLCall("glEnableClientState", (_e("GL_VERTEX_ARRAY"),)),
           GLCall("glVertexPointer", (4, _e("GL_FLOAT"), 0, ArrayRef("positions", arrays["positions"])))]
    if "normals" in arrays:
        out += [GLCall("glEnableClientState", (_e("GL_NORMAL_ARRAY"),)),
                GLCall("glNormalPointer", (_e("GL_FLOAT"), 0, ArrayRef("normals", arrays["normals"])))]
    if "colors" in arrays:
        out += [GLCall("glEnableClientState", (_e("GL_COLOR_ARRAY"),)),
                GLCall("glColorPointer", (4, _e("GL_FLOAT"), 0, ArrayRef("colors", arrays["colors"])))]
    for name, data in (extra or {}).items():
        if name == "texcoords":
            out += [GLCall("glEnableClientState", (_e("GL_TEXTURE_COORD_ARRAY"),)),
                    GLCall("glTexCoordPointer", (4, _e("GL_FLOAT"), 0, ArrayRef(name, data)))]
    return out


def draw_calls(scene: Scene, style: str = "arrays") -> list[GLCall]:
    """The calls that draw the scene's vertices: client arrays + glDrawArrays, or glBegin ... glEnd."""
    n = len(scene.vertices)
    if style == "arrays":
        return [*array_setup_calls(scene), GLCall("glDrawArrays", (primitive_enum(scene.primitive), 0, n))]
    if style != "immediate":
        raise ValueError(f"style = {style!r}: must be 'arrays' or 'immediate'")
    v = scene.vertices
    out = [GLCall("glBegin", (primitive_enum(scene.primitive),))]
    normal = tuple(DEFAULT_NORMAL)
    # after colour-material stages the current colour is the last stage's, so the first vertex sets its own
    color = None if scene.color_material.history else tuple(DEFAULT_COLOR)
    for i in range(n):
        ni = tuple(float(np.float32(x)) for x in v.normal[i])
        ci = tuple(float(np.float32(x)) for x in v.color[i])
        if ni != normal:
            out.append(GLCall("glNormal3f", ni))
            normal = ni
        if ci != color:
            out.append(GLCall("glColor4f", ci))
            color = ci
        out.append(GLCall("glVertex4f", tuple(float(np.float32(x)) for x in v.position[i])))
    out.append(GLCall("glEnd"))
    return out


def gl_calls(scene: Scene, style: str = "arrays") -> list[GLCall]:
    """Everything: the scene's state, then its draw."""
    return [*state_calls(scene), *draw_calls(scene, style)]


# ----------------------------------------------------------------------------------------------------------
# Rendering as source text


def _c_array(ref: ArrayRef) -> str:
    rows = ref.data.reshape(ref.data.shape[0], -1) if ref.data.ndim > 1 else ref.data.reshape(-1, 1)
    body = ",\n    ".join("{" + ", ".join(_float(x) + "f" for x in row) + "}" for row in rows)
    return f"static const GLfloat {ref.name}[{rows.shape[0]}][{rows.shape[1]}] = {{\n    {body}\n}};"


def _arrays_of(calls: Sequence[Any]) -> dict[str, ArrayRef | OutBuffer]:
    out: dict[str, ArrayRef | OutBuffer] = {}
    for call in calls:
        for a in getattr(call, "args", ()):
            if isinstance(a, ArrayRef | OutBuffer):
                out.setdefault(a.name, a)
    return out


def to_c(calls: Sequence[Any], name: str = "litmus_scene", comment: str = "") -> str:
    """A compilable C function (with its static arrays) that makes the calls, in order, on the current context."""
    arrays = _arrays_of(calls)
    lines = ["#include <GL/gl.h>", ""]
    if comment:
        lines += ["/* " + comment.replace("*/", "* /") + " */"]
    lines += [_c_array(a) if isinstance(a, ArrayRef) else f"static GLfloat {a.name}[{a.size}];"
              for a in arrays.values()]
    lines += [f"void {name}(void)", "{"]
    lines += ["    " + line for call in calls for line in call.c().splitlines()]
    lines += ["}", ""]
    return "\n".join(lines)


def to_python(calls: Sequence[Any], name: str = "litmus_scene") -> str:
    """The same calls as a PyOpenGL function; arrays become numpy literals."""
    arrays = _arrays_of(calls)
    lines = ["import numpy as np", "from OpenGL.GL import *  # noqa: F403", ""]
    for a in arrays.values():
        if isinstance(a, ArrayRef):
            lines.append(f"{a.name} = np.array({a.data.tolist()!r}, dtype=np.float32)")
        else:
            lines.append(f"{a.name} = np.zeros({a.size}, dtype=np.float32)")
    lines += ["", "", f"def {name}():"]
    lines += ["    " + line for call in calls for line in call.python().splitlines()]
    if not calls:
        lines.append("    pass")
    return "\n".join(lines) + "\n"


@dataclass(frozen=True)
class PointLoop:
    """The point probe's draw: vertex i alone as a GL_POINT under projection matrices[i] (see probes.py)."""

    matrices: ArrayRef  # (N, 16) float32, column-major each

    @property
    def args(self) -> tuple[Arg, ...]:
        return (self.matrices,)

    def c(self) -> str:
        n = self.matrices.data.shape[0]
        return (f"for (int i = 0; i < {n}; ++i) {{\n"
                f"    glLoadMatrixf({self.matrices.name}[i]);\n    glDrawArrays(GL_POINTS, i, 1);\n}}")

    def python(self) -> str:
        return (f"for i in range({self.matrices.data.shape[0]}):\n"
                f"    glLoadMatrixf({self.matrices.name}[i])\n    glDrawArrays(GL_POINTS, i, 1)")

    def __str__(self) -> str:
        return f"glLoadMatrixf({self.matrices.name}[i]) + glDrawArrays(GL_POINTS, i, 1) for each vertex i"


# ----------------------------------------------------------------------------------------------------------
# As a call stream (oracle.calls): the form the GL state machine (oracle.glstate) and stream files take


def _stream_arg(a: Any) -> Any:
    if isinstance(a, GLenum):
        return a.text if STREAM_ENUMS.get(a.text) == a.value else enum_arg(a.value)
    if isinstance(a, ArrayRef):
        data = np.asarray(a.data, dtype=np.float64)
        rows = data.reshape(data.shape[0], -1) if data.ndim > 1 else data.reshape(-1, 1)
        return tuple(tuple(float(x) for x in row) for row in rows)
    if isinstance(a, OutBuffer):
        raise ValueError(f"{a.name}: an output buffer has no call-stream form")
    if isinstance(a, tuple):
        return tuple(float(x) for x in a)
    return a


def to_stream(calls: Sequence[GLCall | PointLoop], name: str = "", comment: str = "") -> CallStream:
    """The calls as an ``oracle.calls.CallStream``: enums by their spec names (hex where the name is not the
    spec's, as "GL_LIGHT0 + 9"), client arrays as tuples of rows. A PointLoop (the point probe's per-vertex
    loop) has no stream form: ValueError."""
    out = []
    for c in calls:
        if isinstance(c, PointLoop):
            raise ValueError("a PointLoop (the point probe's per-vertex draw loop) has no call-stream form")
        out.append(stream_call(c.name, *(_stream_arg(a) for a in c.args)))
    return CallStream(tuple(out), name=name, comment=comment)
