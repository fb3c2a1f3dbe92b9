"""Scene -> the call stream (oracle/calls.py) that sets its state and draws its vertices.

One translation, used by every probe (conformance/backends/probes.py builds each probe's stream from these
pieces), by the C replay text of a scene (``oracle.calls.to_c``) and by the oracle's state machine, which
runs the same stream (``oracle.glstate.execute``). Values are the scene's own (float64); GL receives them as
float32, as a C program passing them would.

Only state that differs from GL's initial state is emitted, with one exception: ``glViewport`` is always
emitted, because GL's initial viewport is the size of whatever drawable the context first meets, not a
constant.

Order of the state calls: viewport, projection, then each light (its colours and factors, then its own
modelview loaded just before GL_POSITION / GL_SPOT_DIRECTION, which GL transforms by the modelview current at
that moment), then the scene's modelview, light model, materials, colour material, the remaining enables.
Vertices are drawn either with client arrays (one glEnableClientState + gl*Pointer per array, then
glDrawArrays) or with glBegin/glNormal3f/glColor4f/glVertex4f (readable for small scenes).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from oracle.calls import Call, CallStream, call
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

DRAW_STYLES = ("arrays", "immediate")


def light_enum(index: int) -> str:
    """GL_LIGHTi as an enum argument; beyond GL_LIGHT7 the C expression "GL_LIGHT0 + i" (no name of its own)."""
    return f"GL_LIGHT{index}" if 0 <= index < 8 else f"GL_LIGHT0 + {index}"


def primitive_enum(primitive: str) -> str:
    return f"GL_{primitive.upper()}"


def _f(c: Sequence[float]) -> tuple[float, ...]:
    return tuple(float(x) for x in c)


class _Modelview:
    """Tracks the modelview so that only changes are emitted."""

    def __init__(self, out: list[Call]):
        self.out = out
        self.current: tuple[float, ...] = IDENTITY

    def load(self, m: Sequence[float]) -> None:
        m = _f(m)
        if m != self.current:
            self.out.append(call("glLoadIdentity") if m == IDENTITY else call("glLoadMatrixf", m))
            self.current = m


def _light_calls(light: Light, modelview: _Modelview, out: list[Call]) -> None:
    lt = light_enum(int(light.index))
    default = Light(index=light.index)
    for name in ("ambient", "diffuse", "specular"):
        value = getattr(light, name)
        if value != getattr(default, name):
            out.append(call("glLightfv", lt, f"GL_{name.upper()}", _f(value)))
    for name in ("spot_exponent", "spot_cutoff", "constant_attenuation", "linear_attenuation",
                 "quadratic_attenuation"):
        value = getattr(light, name)
        if value != getattr(default, name):
            out.append(call("glLightf", lt, f"GL_{name.upper()}", float(value)))
    moved = tuple(light.modelview) != IDENTITY
    if moved or light.position != default.position or light.spot_direction != default.spot_direction:
        modelview.load(light.modelview)
    if moved or light.position != default.position:
        out.append(call("glLightfv", lt, "GL_POSITION", _f(light.position)))
    if moved or light.spot_direction != default.spot_direction:
        out.append(call("glLightfv", lt, "GL_SPOT_DIRECTION", _f(light.spot_direction)))
    if light.enabled:
        out.append(call("glEnable", lt))


def _light_model_calls(lm: LightModel, out: list[Call]) -> None:
    default = LightModel()
    if lm.ambient != default.ambient:
        out.append(call("glLightModelfv", "GL_LIGHT_MODEL_AMBIENT", _f(lm.ambient)))
    if lm.local_viewer:
        out.append(call("glLightModeli", "GL_LIGHT_MODEL_LOCAL_VIEWER", 1))
    if lm.two_side:
        out.append(call("glLightModeli", "GL_LIGHT_MODEL_TWO_SIDE", 1))
    if lm.separate_specular:
        out.append(call("glLightModeli", "GL_LIGHT_MODEL_COLOR_CONTROL", "GL_SEPARATE_SPECULAR_COLOR"))


def _material_calls(front: Material, back: Material, out: list[Call]) -> None:
    default = Material()
    for name in ("ambient", "diffuse", "specular", "emission", "shininess"):
        f, b, d = getattr(front, name), getattr(back, name), getattr(default, name)
        faces = ["GL_FRONT_AND_BACK"] if f == b and f != d else \
            [face for face, v in (("GL_FRONT", f), ("GL_BACK", b)) if v != d]
        for face in faces:
            value = f if face != "GL_BACK" else b
            if name == "shininess":
                out.append(call("glMaterialf", face, "GL_SHININESS", float(value)))
            else:
                out.append(call("glMaterialfv", face, f"GL_{name.upper()}", _f(value)))


def _color_material_calls(cm: ColorMaterial, out: list[Call]) -> None:
    """Each earlier stage made current and fed its colour, then the final face and mode (see ColorMaterial)."""
    default = ColorMaterial()

    def select(face: str, mode: str) -> Call:
        return call("glColorMaterial", f"GL_{face.upper()}", f"GL_{mode.upper()}")

    for k, stage in enumerate(cm.history):
        out.append(select(stage.face, stage.mode))
        if k == 0:
            out.append(call("glEnable", "GL_COLOR_MATERIAL"))
        out.append(call("glColor4fv", _f(stage.color)))
    if cm.history or (cm.face, cm.mode) != (default.face, default.mode):
        out.append(select(cm.face, cm.mode))
    if cm.enabled and not cm.history:
        out.append(call("glEnable", "GL_COLOR_MATERIAL"))


def state_calls(scene: Scene, *, viewport: Sequence[int] | None = None,
                projection: Sequence[float] | None = None) -> list[Call]:
    """The calls that set every non-default piece of the scene's state (no drawing).

    ``viewport`` / ``projection`` override the scene's (the probes choose their own; lighting depends on
    neither).
    """
    out: list[Call] = [call("glViewport", *(int(v) for v in (viewport or scene.viewport)))]
    proj = _f(projection if projection is not None else scene.projection)
    if proj != IDENTITY:
        out += [call("glMatrixMode", "GL_PROJECTION"), call("glLoadMatrixf", proj),
                call("glMatrixMode", "GL_MODELVIEW")]
    modelview = _Modelview(out)
    for light in scene.lights:
        _light_calls(light, modelview, out)
    modelview.load(scene.modelview)
    _light_model_calls(scene.light_model, out)
    _material_calls(scene.material.front, scene.material.back, out)
    _color_material_calls(scene.color_material, out)
    if scene.normalize:
        out.append(call("glEnable", "GL_NORMALIZE"))
    if scene.rescale_normal:
        out.append(call("glEnable", "GL_RESCALE_NORMAL"))
    if scene.shade_model == "flat":
        out.append(call("glShadeModel", "GL_FLAT"))
    if scene.front_face == "cw":
        out.append(call("glFrontFace", "GL_CW"))
    if scene.lighting:
        out.append(call("glEnable", "GL_LIGHTING"))
    return out


def vertex_arrays(scene: Scene) -> dict[str, np.ndarray]:
    """The vertex arrays the draw sends; normal and colour only where they differ from the current defaults."""
    v = scene.vertices
    out = {"positions": np.asarray(v.position, dtype=np.float64)}
    if not np.all(v.normal == DEFAULT_NORMAL):
        out["normals"] = np.asarray(v.normal, dtype=np.float64)
    if not np.all(v.color == DEFAULT_COLOR) or scene.color_material.history:
        # after colour-material stages the current colour is the last stage's: the vertices must set theirs
        out["colors"] = np.asarray(v.color, dtype=np.float64)
    return out


def _rows(a: np.ndarray) -> tuple[tuple[float, ...], ...]:
    return tuple(tuple(row) for row in a.reshape(len(a), -1).tolist()) if len(a) else ()


def array_calls(scene: Scene) -> list[Call]:
    """glEnableClientState + gl*Pointer for each vertex array (float, tightly packed)."""
    arrays = vertex_arrays(scene)
    out = [call("glEnableClientState", "GL_VERTEX_ARRAY"),
           Call("glVertexPointer", (4, "GL_FLOAT", 0, _rows(arrays["positions"])))]
    if "normals" in arrays:
        out += [call("glEnableClientState", "GL_NORMAL_ARRAY"),
                Call("glNormalPointer", ("GL_FLOAT", 0, _rows(arrays["normals"])))]
    if "colors" in arrays:
        out += [call("glEnableClientState", "GL_COLOR_ARRAY"),
                Call("glColorPointer", (4, "GL_FLOAT", 0, _rows(arrays["colors"])))]
    return out


def draw_calls(scene: Scene, style: str = "arrays") -> list[Call]:
    """The calls that draw the scene's vertices: client arrays + glDrawArrays, or glBegin ... glEnd."""
    n = len(scene.vertices)
    if style == "arrays":
        return [*array_calls(scene), call("glDrawArrays", primitive_enum(scene.primitive), 0, n)]
    if style != "immediate":
        raise ValueError(f"style = {style!r}: must be one of {DRAW_STYLES}")
    v = scene.vertices
    out = [call("glBegin", primitive_enum(scene.primitive))]
    normal = tuple(DEFAULT_NORMAL)
    # after colour-material stages the current colour is the last stage's, so the first vertex sets its own
    color = None if scene.color_material.history else tuple(DEFAULT_COLOR)
    for i in range(n):
        ni = tuple(float(np.float32(x)) for x in v.normal[i])
        ci = tuple(float(np.float32(x)) for x in v.color[i])
        if ni != normal:
            out.append(call("glNormal3f", *ni))
            normal = ni
        if ci != color:
            out.append(call("glColor4f", *ci))
            color = ci
        out.append(call("glVertex4f", *(float(np.float32(x)) for x in v.position[i])))
    out.append(call("glEnd"))
    return out


def scene_stream(scene: Scene, style: str = "arrays", name: str = "", comment: str = "") -> CallStream:
    """Everything, as one stream: the scene's state, then its draw."""
    return CallStream((*state_calls(scene), *draw_calls(scene, style)), name=name, comment=comment)
