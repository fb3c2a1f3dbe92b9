"""The scene: every piece of GL state that fixed-function lighting reads, as frozen plain data.

A Scene knows no GL enum and no GL call. It carries GL's defaults (GL 2.1, table 2.10), so that a scene
states only what differs from them. Building one checks the format's own rules (``structure_problems``: wrong
shapes, unknown names, non-finite numbers, arrays of different lengths) and raises SceneError listing every
problem found.

What GL itself rejects with GL_INVALID_VALUE / GL_INVALID_ENUM is a separate set of rules, in
``oracle.gl_ranges``: a Scene may break those on purpose (the conformance suite must send such state to GL to
test its errors). The JSON form is in ``oracle.scene_json``, the float32 rounding GL applies on input in
``oracle.float32``.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from oracle import gl_spec as spec

FORMAT_VERSION = 1
MAX_LIGHTS = 8  # GL 2.1 guarantees at least 8; Mesa exposes exactly 8

Color = tuple[float, float, float, float]
Vec3 = tuple[float, float, float]
Vec4 = tuple[float, float, float, float]
Matrix = tuple[float, ...]  # 16 numbers, column-major as glLoadMatrixf takes them

IDENTITY: Matrix = spec.IDENTITY
BLACK: Color = spec.BLACK
WHITE: Color = spec.WHITE

COLOR_CONTROLS = ("single", "separate_specular")
COLOR_MATERIAL_FACES = ("front", "back", "front_and_back")
COLOR_MATERIAL_MODES = ("emission", "ambient", "diffuse", "specular", "ambient_and_diffuse")
SHADE_MODELS = ("smooth", "flat")
FRONT_FACES = ("ccw", "cw")
# primitive -> (minimum vertex count, vertices must be a multiple of this)
PRIMITIVES: dict[str, tuple[int, int]] = {
    "points": (1, 1),
    "lines": (2, 2),
    "line_strip": (2, 1),
    "line_loop": (2, 1),
    "triangles": (3, 3),
    "triangle_strip": (3, 1),
    "triangle_fan": (3, 1),
    "quads": (4, 4),
    "quad_strip": (4, 2),
    "polygon": (3, 1),
}


@dataclass(frozen=True)
class Problem:
    """One thing wrong with a scene: where, the value found there, and what is allowed."""

    path: str
    value: Any
    allowed: str

    def __str__(self) -> str:
        return f"{self.path} = {self.value!r}: {self.allowed}"


class SceneError(ValueError):
    """A scene that breaks the format's rules or GL's ranges; lists every problem found."""

    def __init__(self, problems: Sequence[Problem]):
        self.problems = tuple(problems)
        lines = "\n  ".join(str(p) for p in self.problems)
        super().__init__(f"invalid scene ({len(self.problems)} problem(s)):\n  {lines}")


@dataclass(frozen=True)
class Light:
    """One of GL_LIGHT0..7. ``modelview`` is the matrix current when position and spot direction were set."""

    index: int = 0
    enabled: bool = True
    ambient: Color = spec.LIGHT_AMBIENT
    diffuse: Color | None = None  # None: the index's default (spec.light_color: white for light 0, else black)
    specular: Color | None = None
    position: Vec4 = spec.LIGHT_POSITION
    spot_direction: Vec3 = spec.LIGHT_SPOT_DIRECTION
    spot_exponent: float = spec.LIGHT_SPOT_EXPONENT
    spot_cutoff: float = spec.LIGHT_SPOT_CUTOFF
    constant_attenuation: float = spec.LIGHT_CONSTANT_ATTENUATION
    linear_attenuation: float = spec.LIGHT_LINEAR_ATTENUATION
    quadratic_attenuation: float = spec.LIGHT_QUADRATIC_ATTENUATION
    modelview: Matrix = IDENTITY

    def __post_init__(self) -> None:
        if isinstance(self.index, int) and not isinstance(self.index, bool):
            default = spec.light_color(self.index)
            if self.diffuse is None:
                object.__setattr__(self, "diffuse", default)
            if self.specular is None:
                object.__setattr__(self, "specular", default)

    @property
    def is_directional(self) -> bool:
        return self.position[3] == 0.0

    @property
    def is_spot(self) -> bool:
        return self.spot_cutoff != 180.0

    @property
    def attenuation(self) -> tuple[float, float, float]:
        return (self.constant_attenuation, self.linear_attenuation, self.quadratic_attenuation)


@dataclass(frozen=True)
class Material:
    ambient: Color = spec.MATERIAL_AMBIENT
    diffuse: Color = spec.MATERIAL_DIFFUSE
    specular: Color = spec.MATERIAL_SPECULAR
    emission: Color = spec.MATERIAL_EMISSION
    shininess: float = spec.MATERIAL_SHININESS


@dataclass(frozen=True)
class Materials:
    front: Material = field(default_factory=Material)
    back: Material = field(default_factory=Material)


@dataclass(frozen=True)
class LightModel:
    ambient: Color = spec.LIGHT_MODEL_AMBIENT
    local_viewer: bool = spec.LIGHT_MODEL_LOCAL_VIEWER
    two_side: bool = spec.LIGHT_MODEL_TWO_SIDE
    color_control: str = spec.LIGHT_MODEL_COLOR_CONTROL

    @property
    def separate_specular(self) -> bool:
        return self.color_control == "separate_specular"


@dataclass(frozen=True)
class ColorMaterialStage:
    """An earlier glColorMaterial(face, mode), made current with GL_COLOR_MATERIAL enabled, then glColor(color):
    the material colours it tracked keep ``color`` after the switch to the next stage."""

    face: str = "front_and_back"
    mode: str = "ambient_and_diffuse"
    color: Color = WHITE


@dataclass(frozen=True)
class ColorMaterial:
    """glColorMaterial(face, mode) and GL_COLOR_MATERIAL: which material colours track the current colour.

    ``history`` lists the colour-material states switched through before this one (oldest first).
    """

    enabled: bool = False
    face: str = spec.COLOR_MATERIAL_FACE
    mode: str = spec.COLOR_MATERIAL_MODE
    history: tuple[ColorMaterialStage, ...] = ()

    def tracks(self, face: str, prop: str) -> bool:
        """Whether material property ``prop`` of ``face`` ('front' or 'back') follows the vertex colour."""
        if not self.enabled or self.face not in (face, "front_and_back"):
            return False
        return self.mode == prop or (self.mode == "ambient_and_diffuse" and prop in ("ambient", "diffuse"))


MATERIAL_COLORS = ("emission", "ambient", "diffuse", "specular")


def effective_material(scene: Scene, face: str) -> Material:
    """The material GL holds for ``face`` when drawing starts: the glMaterial values, then the colour each
    colour-material stage switched away from left in the properties it tracked."""
    mat = getattr(scene.material, face)
    for stage in scene.color_material.history:
        tracker = ColorMaterial(True, stage.face, stage.mode)
        mat = replace(mat, **{p: tuple(stage.color) for p in MATERIAL_COLORS if tracker.tracks(face, p)})
    return mat


DEFAULT_NORMAL: Vec3 = spec.CURRENT_NORMAL  # GL's initial current normal
DEFAULT_COLOR: Color = spec.CURRENT_COLOR  # GL's initial current colour


def _as_array(value: Any, width: int, fill: float | None) -> np.ndarray:
    arr = np.array(value, dtype=np.float64)
    if arr.ndim == 1 and arr.size == 0:
        arr = arr.reshape(0, width)
    if fill is not None and arr.ndim == 2 and arr.shape[1] == width - 1:
        arr = np.concatenate([arr, np.full((arr.shape[0], 1), fill)], axis=1)
    arr.setflags(write=False)
    return arr


class Vertices:
    """Per-vertex position (x, y, z, w), normal and current colour, as read-only float64 arrays.

    Positions given with 3 numbers get w = 1, colours with 3 get alpha = 1 (as glVertex3f / glColor3f).
    Normals and colours left out take GL's current-normal / current-colour defaults.
    """

    __slots__ = ("color", "normal", "position")

    def __init__(self, position: Any = (), normal: Any = None, color: Any = None):
        pos = _as_array(position, 4, 1.0)
        n = pos.shape[0] if pos.ndim == 2 else 0
        self.position = pos
        self.normal = _as_array(np.tile(DEFAULT_NORMAL, (n, 1)) if normal is None else normal, 3, None)
        self.color = _as_array(np.tile(DEFAULT_COLOR, (n, 1)) if color is None else color, 4, 1.0)

    def __len__(self) -> int:
        return self.position.shape[0] if self.position.ndim == 2 else 0

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Vertices):
            return NotImplemented
        return all(
            a.shape == b.shape and bool(np.array_equal(a, b))
            for a, b in ((self.position, other.position), (self.normal, other.normal), (self.color, other.color))
        )

    def __hash__(self) -> int:
        return hash((self.position.tobytes(), self.normal.tobytes(), self.color.tobytes()))

    def __repr__(self) -> str:
        return f"Vertices(n={len(self)})"


@dataclass(frozen=True)
class Scene:
    """The whole state lighting depends on. Lighting is on unless ``lighting=False``."""

    lighting: bool = True
    lights: tuple[Light, ...] = ()
    light_model: LightModel = field(default_factory=LightModel)
    material: Materials = field(default_factory=Materials)
    color_material: ColorMaterial = field(default_factory=ColorMaterial)
    normalize: bool = False
    rescale_normal: bool = False
    modelview: Matrix = IDENTITY
    projection: Matrix = IDENTITY
    viewport: tuple[int, int, int, int] = (0, 0, 64, 64)
    shade_model: str = "smooth"
    front_face: str = "ccw"
    primitive: str = "triangles"
    vertices: Vertices = field(default_factory=Vertices)

    def __post_init__(self) -> None:
        object.__setattr__(self, "lights", tuple(self.lights))
        problems = structure_problems(self)
        if problems:
            raise SceneError(problems)

    def light(self, index: int) -> Light | None:
        for light in self.lights:
            if light.index == index:
                return light
        return None

    @property
    def enabled_lights(self) -> tuple[Light, ...]:
        return tuple(sorted((light for light in self.lights if light.enabled), key=lambda li: li.index))

    def with_vertices(self, position: Any, normal: Any = None, color: Any = None) -> Scene:
        return replace(self, vertices=Vertices(position, normal, color))


# ----------------------------------------------------------------------------------------------------------
# The format's rules (GL's value ranges are in oracle.gl_ranges)


def _is_number(x: Any) -> bool:
    return isinstance(x, (int, float, np.floating, np.integer)) and not isinstance(x, bool)


def _check_numbers(path: str, value: Any, length: int, out: list[Problem]) -> None:
    if not isinstance(value, (tuple, list)) or len(value) != length:
        out.append(Problem(path, value, f"must be a list of {length} numbers"))
        return
    for i, x in enumerate(value):
        if not _is_number(x) or not math.isfinite(float(x)):
            out.append(Problem(f"{path}[{i}]", x, "must be a finite number"))


def _check_number(path: str, value: Any, out: list[Problem]) -> None:
    if not _is_number(value) or not math.isfinite(float(value)):
        out.append(Problem(path, value, "must be a finite number"))


def _check_bool(path: str, value: Any, out: list[Problem]) -> None:
    if not isinstance(value, (bool, np.bool_)):
        out.append(Problem(path, value, "must be true or false"))


def _check_choice(path: str, value: Any, choices: Iterable[str], out: list[Problem]) -> None:
    choices = tuple(choices)
    if value not in choices:
        out.append(Problem(path, value, "must be one of " + ", ".join(repr(c) for c in choices)))


def _check_array(path: str, arr: np.ndarray, widths: str, n: int | None, out: list[Problem]) -> None:
    width = len(widths.split(","))
    if arr.ndim != 2 or arr.shape[1] != width:
        out.append(Problem(path, f"array of shape {arr.shape}", f"must be a list of [{widths}] numbers per vertex"))
        return
    if n is not None and arr.shape[0] != n:
        out.append(Problem(path, f"{arr.shape[0]} rows", f"must have one row per vertex ({n})"))
    finite = np.isfinite(arr)
    if not finite.all():  # argwhere only on failure: on 10^6 vertices it costs more than the check
        i, j = np.argwhere(~finite)[0]
        out.append(Problem(f"{path}[{i}][{j}]", float(arr[i, j]), "must be a finite number"))


def structure_problems(scene: Scene) -> list[Problem]:
    """The format's own rules: types, shapes, names, finiteness. GL's value ranges are not checked here."""
    out: list[Problem] = []
    _check_bool("lighting", scene.lighting, out)
    seen: set[int] = set()
    for k, light in enumerate(scene.lights):
        p = f"lights[{k}]"
        if not isinstance(light, Light):
            out.append(Problem(p, light, "must be a Light"))
            continue
        if not isinstance(light.index, (int, np.integer)) or isinstance(light.index, bool) or light.index < 0:
            out.append(Problem(f"{p}.index", light.index, "must be a non-negative integer"))
        elif light.index in seen:
            out.append(Problem(f"{p}.index", light.index, "must be unique: each light appears at most once"))
        else:
            seen.add(int(light.index))
        _check_bool(f"{p}.enabled", light.enabled, out)
        for name in ("ambient", "diffuse", "specular"):
            _check_numbers(f"{p}.{name}", getattr(light, name), 4, out)
        _check_numbers(f"{p}.position", light.position, 4, out)
        _check_numbers(f"{p}.spot_direction", light.spot_direction, 3, out)
        _check_numbers(f"{p}.modelview", light.modelview, 16, out)
        for name in ("spot_exponent", "spot_cutoff", "constant_attenuation", "linear_attenuation",
                     "quadratic_attenuation"):
            _check_number(f"{p}.{name}", getattr(light, name), out)
    lm = scene.light_model
    _check_numbers("light_model.ambient", lm.ambient, 4, out)
    _check_bool("light_model.local_viewer", lm.local_viewer, out)
    _check_bool("light_model.two_side", lm.two_side, out)
    _check_choice("light_model.color_control", lm.color_control, COLOR_CONTROLS, out)
    for face in ("front", "back"):
        m = getattr(scene.material, face)
        for name in ("ambient", "diffuse", "specular", "emission"):
            _check_numbers(f"material.{face}.{name}", getattr(m, name), 4, out)
        _check_number(f"material.{face}.shininess", m.shininess, out)
    cm = scene.color_material
    _check_bool("color_material.enabled", cm.enabled, out)
    _check_choice("color_material.face", cm.face, COLOR_MATERIAL_FACES, out)
    _check_choice("color_material.mode", cm.mode, COLOR_MATERIAL_MODES, out)
    if not isinstance(cm.history, tuple):
        out.append(Problem("color_material.history", cm.history, "must be a list of {face, mode, color} objects"))
    else:
        if cm.history and not cm.enabled:
            out.append(Problem("color_material.history", f"{len(cm.history)} stage(s)",
                               "needs color_material.enabled = true (stages are switched while enabled)"))
        for k, stage in enumerate(cm.history):
            p = f"color_material.history[{k}]"
            if not isinstance(stage, ColorMaterialStage):
                out.append(Problem(p, stage, "must be a {face, mode, color} object"))
                continue
            _check_choice(f"{p}.face", stage.face, COLOR_MATERIAL_FACES, out)
            _check_choice(f"{p}.mode", stage.mode, COLOR_MATERIAL_MODES, out)
            _check_numbers(f"{p}.color", stage.color, 4, out)
    _check_bool("normalize", scene.normalize, out)
    _check_bool("rescale_normal", scene.rescale_normal, out)
    _check_numbers("modelview", scene.modelview, 16, out)
    _check_numbers("projection", scene.projection, 16, out)
    vp = scene.viewport
    if not isinstance(vp, (tuple, list)) or len(vp) != 4 or not all(
        isinstance(x, (int, np.integer)) and not isinstance(x, bool) for x in vp
    ):
        out.append(Problem("viewport", vp, "must be 4 integers [x, y, width, height]"))
    _check_choice("shade_model", scene.shade_model, SHADE_MODELS, out)
    _check_choice("front_face", scene.front_face, FRONT_FACES, out)
    _check_choice("primitive", scene.primitive, PRIMITIVES, out)
    v = scene.vertices
    if not isinstance(v, Vertices):
        out.append(Problem("vertices", v, "must be Vertices"))
        return out
    _check_array("vertices.position", v.position, "x, y, z, w", None, out)
    n = len(v)
    _check_array("vertices.normal", v.normal, "x, y, z", n, out)
    _check_array("vertices.color", v.color, "r, g, b, a", n, out)
    if v.position.ndim == 2 and v.position.shape[1] == 4:
        zero_w = np.flatnonzero(v.position[:, 3] == 0.0)
        if zero_w.size:
            out.append(Problem(f"vertices.position[{zero_w[0]}][3]", 0.0,
                               "w must be non-zero (a vertex at infinity has no eye position to light)"))
    if scene.primitive in PRIMITIVES and n:
        least, multiple = PRIMITIVES[scene.primitive]
        if n < least or n % multiple:
            out.append(Problem("vertices", f"{n} vertices",
                               f"{scene.primitive} needs at least {least} vertices, a multiple of {multiple}"))
    return out


def colour_array_sent(scene: Scene) -> bool:
    """Whether GL's calls send per-vertex colours (oracle/scene_calls.py): where they are not all white, or after
    colour-material stages. Without them the colour is constant, and colour material reads the material state."""
    return bool(scene.color_material.history) or not np.all(scene.vertices.color == DEFAULT_COLOR)
